"""Frame sizes that follow the link: the one adaptive frame-size controller of the host.

A frame of ``L`` bytes crosses a link that damages each byte with probability ``p`` whole with
probability about ``(1 - p) ** L``. Long frames waste little on headers on a clean link and
almost everything on a noisy one (at 2e-3 damaged bytes per byte a full 1,033-byte RAYS frame
gets through about one time in nine), so the best size depends on the error rate, which the
host does not know and which may change. :class:`FrameSizer` finds it from the frames' fates:
it halves the size when a frame fails and grows it by ``step`` after ``grow_after`` good frames
in a row (additive increase, multiplicative decrease), so it settles where about one frame in
``grow_after * size / (2 * step)`` fails, near the goodput optimum at any error rate.

Every stream of frames the host sizes goes through it: ``Device.trace`` sizes its RAYS frames
(rays per frame) and its ray window (rays outstanding, which bounds the device's HITS frames:
the protocol has no field by which the host could ask for shorter HITS frames, but a HITS frame
never holds more results than rays outstanding), ``Device.write_mem`` its WRITE chunks (words
per frame). A later link (pixel lines from the chip, USB) sizes its frames with one more
instance.

The controller is deterministic: its state depends only on the sequence of ``good``/``bad``
reports, not on time.
"""

from __future__ import annotations

__all__ = ["FrameSizer"]


class FrameSizer:
    """Units (rays, words, results) per frame, adapted to the frames' fates.

    Parameters
    ----------
    hi : int
        Largest size (what fits ``max_payload``, or a credit limit), >= ``lo``.
    lo : int
        Smallest size (one unit), >= 1.
    start : int, optional
        First size (default ``hi``: a clean link loses nothing by starting big).
    grow_after : int
        Good frames in a row after which the size grows by ``step``.
    step : int, optional
        Growth step (default: a sixteenth of ``hi``, at least 1).

    Attributes
    ----------
    size : int
        The size the next frame should have (``lo <= size <= hi``).
    frames, units : int
        Frames sized with :meth:`take` and the units they held (``mean`` = units / frames).
    good_frames, bad_frames : int
        Reports received.
    smallest : int
        The smallest size reached.
    """

    def __init__(self, hi: int, lo: int = 1, *, start: int | None = None, grow_after: int = 4,
                 step: int | None = None) -> None:
        lo, hi = int(lo), int(hi)
        if lo < 1 or hi < lo:
            raise ValueError(f"FrameSizer needs 1 <= lo <= hi, got lo={lo}, hi={hi}")
        if grow_after < 1:
            raise ValueError(f"grow_after must be >= 1, got {grow_after}")
        self.lo, self.hi = lo, hi
        self.grow_after = int(grow_after)
        self.step = max(1, int(step) if step is not None else hi // 16)
        self.size = hi if start is None else min(hi, max(lo, int(start)))
        self.smallest = self.size
        self._run = 0
        self.frames = self.units = 0
        self.good_frames = self.bad_frames = 0

    def take(self, available: int) -> int:
        """The units for the next frame: ``min(size, available)`` (0 if none are available);
        counted in ``frames`` and ``units``."""
        n = max(0, min(self.size, int(available)))
        if n:
            self.frames += 1
            self.units += n
        return n

    def good(self) -> None:
        """A frame got through (and was answered)."""
        self.good_frames += 1
        self._run += 1
        if self._run >= self.grow_after:
            self._run = 0
            self.size = min(self.hi, self.size + self.step)

    def bad(self, units: int | None = None) -> None:
        """A frame of ``units`` failed (damaged, refused as damaged, or never answered).

        The size halves, unless the frame was longer than the current size: it was sent
        before an earlier failure halved the size, and one burst of damage that takes
        several frames in flight halves the size once, not once per frame.
        """
        self.bad_frames += 1
        self._run = 0
        if units is not None and int(units) > self.size:
            return
        self.size = max(self.lo, self.size // 2)
        self.smallest = min(self.smallest, self.size)

    @property
    def at_floor(self) -> bool:
        """True when the size cannot shrink further (a failure now is not the frame's length)."""
        return self.size <= self.lo

    @property
    def mean(self) -> float:
        """Mean units per frame sized so far (0.0 before the first)."""
        return self.units / self.frames if self.frames else 0.0

    def summary(self) -> dict:
        """The figures a report gives: mean, final and smallest size, frames, failures."""
        return {"mean": round(self.mean, 2), "final": self.size, "smallest": self.smallest,
                "hi": self.hi, "frames": self.frames, "bad": self.bad_frames}

    def __repr__(self) -> str:
        return (f"FrameSizer(size={self.size}, lo={self.lo}, hi={self.hi}, "
                f"mean={self.mean:.2f}, bad={self.bad_frames})")

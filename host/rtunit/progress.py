"""A dependency-free progress bar on stderr.

Shown only when stderr is a terminal or the environment sets ``RTUNIT_PROGRESS=1``
(``RTUNIT_PROGRESS=0`` silences it even on a terminal); otherwise every call is a no-op.

Example
-------
>>> with Progress(n_rays, "rays") as bar:      # doctest: +SKIP
...     for chunk in chunks:
...         ...
...         bar.update(len(chunk))
"""

from __future__ import annotations

import os
import sys
import time


def _enabled(stream) -> bool:
    env = os.environ.get("RTUNIT_PROGRESS")
    if env is not None and env.strip() != "":
        return env.strip() not in ("0", "no", "false", "off")
    try:
        return stream.isatty()
    except Exception:
        return False


def _fmt_time(s: float) -> str:
    if s != s or s == float("inf"):
        return "--:--"
    s = int(round(s))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


def _fmt_rate(r: float) -> str:
    for scale, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if r >= scale:
            return f"{r / scale:.1f}{suffix}"
    return f"{r:.1f}"


class Progress:
    """Progress bar: count, percent, rate and ETA.

    Parameters
    ----------
    total : int
        Expected number of items (0 or None: unknown, no percent/ETA).
    desc : str
        Label in front of the bar.
    stream : file, optional
        Default ``sys.stderr``.
    min_interval : float
        Seconds between redraws.
    """

    def __init__(self, total: int | None, desc: str = "", stream=None, min_interval: float = 0.1):
        self.total = int(total) if total else 0
        self.desc = desc
        self.stream = sys.stderr if stream is None else stream
        self.enabled = _enabled(self.stream)
        self.n = 0
        self.min_interval = min_interval
        self._t0 = time.monotonic()
        self._last = 0.0
        self._width = 0

    def __enter__(self) -> "Progress":
        self._t0 = time.monotonic()
        self._draw(force=True)
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` items."""
        self.n += int(n)
        self._draw()

    def line(self) -> str:
        """The current progress text (also available when the bar is disabled)."""
        el = max(time.monotonic() - self._t0, 1e-9)
        rate = self.n / el
        head = f"{self.desc}: " if self.desc else ""
        if self.total:
            frac = min(self.n / self.total, 1.0)
            bar_w = 24
            fill = int(frac * bar_w)
            bar = "#" * fill + "-" * (bar_w - fill)
            eta = (self.total - self.n) / rate if rate > 0 else float("inf")
            return (f"{head}[{bar}] {self.n}/{self.total} {100 * frac:5.1f}% "
                    f"{_fmt_rate(rate)}/s ETA {_fmt_time(eta)}")
        return f"{head}{self.n} {_fmt_rate(rate)}/s {_fmt_time(el)}"

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < self.min_interval and self.n < self.total:
            return
        self._last = now
        text = self.line()
        pad = max(self._width - len(text), 0)
        self._width = len(text)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()

    def close(self) -> None:
        """Draw the final state and end the line."""
        if self.enabled:
            self._draw(force=True)
            self.stream.write("\n")
            self.stream.flush()
            self.enabled = False

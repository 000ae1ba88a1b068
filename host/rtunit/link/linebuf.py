"""The device's line buffer: how a frame's rows leave the chip, exactly once (a model).

docs/frame.md "Line buffer, LINE frames, exactly once" and docs/protocol.md "Frames on the
chip" define it; ``rtl/link/rt_linebuf.v`` is the hardware and this class its model, without
cycles: the fake device (tests/fakedev.py) answers FRAME and LINE with it, and
tests/rtl/test_linebuf.py checks the RTL's frames against the same rules.

The buffer holds ``window`` rows (``[frame_caps] line_window``) of up to ``max_width`` pixels:
rows ``[base, base + window)``. Pixels are written by (x, y), each once, only for a row in
the window (:attr:`row_limit`: the writer waits for anything at or beyond it). At a frame
boundary the buffer picks what it sends next (:meth:`next_frame`):

1. a pending LINE request (one at a time, in arrival order): its ``ack`` first releases the
   rows below it (clamped to the rows sent: a row not yet sent cannot have arrived; an ``ack``
   at or below ``base`` changes nothing), then

   - ``want`` = 0xFFFF: LINE_ACK [OK];
   - ``want`` a row of the window already sent: that row again as LINE frames (a resend);
   - ``want`` a row of the window not sent yet: LINE_ACK [OK] (it leaves in order);
   - anything else (below the window, beyond it or the frame, no frame active): ERROR
     [OUT_OF_RANGE];

   every answer echoes the request's seq;
2. else the next row not yet sent, once it is complete and inside the window: its LINE
   frames, split at ``x0`` every :func:`pixels_per_line` pixels.

A frame ends when every row is acknowledged (``frames`` counts it). LINE frames carry a
running 8-bit count as seq; ``line_hdr.frame`` is the FRAME's seq and ``line_hdr.flags`` the
FRAME's flags (RGB565: two bytes a pixel, else three).
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .. import protocol as P
from ..model.frame import rgb565

__all__ = ["LineBuffer", "pixels_per_line", "pixel_bytes", "line_body", "NO_WANT"]

NO_WANT = 0xFFFF
"""``line_req.want`` when no row is asked for again."""


def pixel_bytes(flags: int) -> int:
    """Bytes per pixel in a LINE frame: 2 with FRAME flag RGB565, else 3."""
    return 2 if flags & P.FRAME_FLAGS["RGB565"] else 3


def pixels_per_line(flags: int, max_payload: int = P.MAX_PAYLOAD) -> int:
    """Pixels in one LINE frame at most: what fits a payload after ``line_hdr``."""
    return (max_payload - P.LINE_HDR_DTYPE.itemsize) // pixel_bytes(flags)


def encode_pixels(rgb: np.ndarray, flags: int) -> bytes:
    """(n, 3) uint8 codes as LINE pixel bytes (r g b, or u16 LE RGB565)."""
    rgb = np.asarray(rgb, dtype=np.uint8).reshape(-1, 3)
    if flags & P.FRAME_FLAGS["RGB565"]:
        return rgb565(rgb).astype("<u2").tobytes()
    return rgb.tobytes()


def line_body(seq: int, frame: int, y: int, x0: int, flags: int, pix: bytes) -> tuple:
    """One LINE frame as ``(cmd, seq, payload)``: ``line_hdr`` then the pixel bytes."""
    hdr = np.zeros(1, P.LINE_HDR_DTYPE)
    hdr["frame"], hdr["y"], hdr["x0"] = frame & 0xFF, y, x0
    hdr["n"], hdr["flags"] = len(pix) // pixel_bytes(flags), flags
    return P.FRAME_RESP["LINE"], seq & 0xFF, hdr.tobytes() + bytes(pix)


class LineBuffer:
    """The line buffer of the frame unit (see the module docstring).

    Parameters
    ----------
    window : int
        Rows kept until acknowledged.
    max_width : int
        Pixels per row at most.
    max_payload : int
        The device's frame payload limit.

    Attributes
    ----------
    active : bool
        A frame is in progress (started, not every row acknowledged).
    base : int
        The oldest row not acknowledged.
    sent : int
        Rows sent at least once (they leave in order).
    pixels_out, lines_resent, frames : int
        The FSTATS counters the buffer keeps.
    """

    def __init__(self, window: int = P.FRAME_CAPS["line_window"],
                 max_width: int = P.FRAME_CAPS["max_width"],
                 max_payload: int = P.MAX_PAYLOAD) -> None:
        self.window, self.max_width, self.max_payload = int(window), int(max_width), max_payload
        self.active = False
        self.frame = self.width = self.height = self.flags = 0
        self.base = self.sent = 0
        self.seq = 0
        self.pixels_out = self.lines_resent = self.frames = 0
        self.requests: deque = deque()
        self._rows: dict[int, np.ndarray] = {}
        self._count: dict[int, int] = {}

    def start(self, frame: int, width: int, height: int, flags: int) -> None:
        """A FRAME (seq ``frame``): forget any frame in progress, and any LINE request not
        yet answered (the host asks again: LINE is idempotent), and start this one."""
        if not (1 <= width <= self.max_width and height >= 1):
            raise ValueError(f"{width}x{height} does not fit a line buffer of {self.max_width}")
        self.active = True
        self.frame, self.width, self.height, self.flags = frame & 0xFF, width, height, flags
        self.base = self.sent = 0
        self.requests.clear()
        self._rows.clear()
        self._count.clear()

    def abort(self) -> None:
        """ABORT: no frame, no request pending."""
        self.active = False
        self.requests.clear()
        self._rows.clear()
        self._count.clear()

    @property
    def row_limit(self) -> int:
        """Rows below this may be written now (the window's end; 0 without a frame)."""
        return min(self.height, self.base + self.window) if self.active else 0

    def write(self, x: int, y: int, rgb) -> None:
        """Pixel (x, y) of the frame in progress (its row must be in the window)."""
        if not (self.active and self.base <= y < self.row_limit and 0 <= x < self.width):
            raise ValueError(f"pixel ({x}, {y}) is outside the window rows "
                             f"[{self.base}, {self.row_limit}) x [0, {self.width})")
        row = self._rows.setdefault(y, np.zeros((self.width, 3), np.uint8))
        row[x] = rgb
        self._count[y] = self._count.get(y, 0) + 1

    def write_row(self, y: int, rgb) -> None:
        """Every pixel of row ``y`` at once ((width, 3) codes)."""
        if not (self.active and self.base <= y < self.row_limit):
            raise ValueError(f"row {y} is outside the window [{self.base}, {self.row_limit})")
        self._rows[y] = np.array(rgb, dtype=np.uint8).reshape(self.width, 3)
        self._count[y] = self.width

    def complete(self, y: int) -> bool:
        """Every pixel of row ``y`` was written (and it is still held)."""
        return self._count.get(y, 0) >= self.width

    def request(self, seq: int, ack: int, want: int) -> None:
        """A LINE request arrived (answered by a later :meth:`next_frame`)."""
        self.requests.append((seq & 0xFF, int(ack), int(want)))

    def _row_frames(self, y: int) -> list[tuple]:
        per = pixels_per_line(self.flags, self.max_payload)
        out = []
        for x0 in range(0, self.width, per):
            pix = encode_pixels(self._rows[y][x0:x0 + per], self.flags)
            out.append(line_body(self.seq, self.frame, y, x0, self.flags, pix))
            self.seq = (self.seq + 1) & 0xFF
            self.pixels_out += min(per, self.width - x0)
        return out

    def _release(self, ack: int) -> None:
        nb = min(ack, self.sent)
        while self.base < nb:
            self._rows.pop(self.base, None)
            self._count.pop(self.base, None)
            self.base += 1
        if self.base >= self.height:
            self.active = False
            self.frames += 1

    def next_frame(self) -> list[tuple]:
        """What leaves next, as a list of ``(cmd, seq, payload)`` frames (a row's LINE frames,
        or one LINE_ACK or ERROR), or [] when there is nothing to send now."""
        if self.requests:
            seq, ack, want = self.requests.popleft()
            if self.active:
                self._release(ack)
            if want == NO_WANT:
                return [(P.FRAME_RESP["LINE_ACK"], seq, bytes([P.STATUS["OK"]]))]
            if self.active and self.base <= want < self.sent:
                self.lines_resent += 1
                return self._row_frames(want)
            if self.active and self.sent <= want < self.row_limit:
                return [(P.FRAME_RESP["LINE_ACK"], seq, bytes([P.STATUS["OK"]]))]
            return [(P.RESP["ERROR"], seq, bytes([P.STATUS["OUT_OF_RANGE"]]))]
        if self.active and self.sent < self.row_limit and self.complete(self.sent):
            self.sent += 1
            return self._row_frames(self.sent - 1)
        return []

"""The host's side of a frame made on the chip: FRAME out, LINE frames in, exactly once.

:class:`rtunit.link.device.Device` calls this module for :meth:`Device.frame`; the protocol
is docs/protocol.md "Frames on the chip", the device's side :mod:`rtunit.link.linebuf` (its
model) and ``rtl/link/rt_linebuf.v``.

The host keeps the first copy of every (row, x0) and drops the rest; it acknowledges
cumulatively (``line_req.ack``: every row below it arrived), which moves the device's window
on, and asks for a row again (``want``) when

- a later row (or a later part of the same row) arrived while it is missing: a LINE frame
  was lost or damaged on the way (the device sends rows in order);
- nothing new arrived for a while (a lost last row, lost acknowledgements): then it asks for
  the first row it misses, which the device resends or, if it is still being rendered,
  answers LINE_ACK; these probes back off while nothing new comes.

A FRAME the device did not get is found the same way: the probe's row is then outside any
frame (ERROR [OUT_OF_RANGE]) and the FRAME is sent again (the rows already received are kept:
a frame renders to the same bits every time). A LINE frame is a sign of a live device;
``Device.timeout`` seconds without one (or an ERROR naming a damaged frame) raise
:class:`DeviceError`.
"""

from __future__ import annotations

import time

import numpy as np

from .. import protocol as P
from .linebuf import NO_WANT, pixel_bytes

__all__ = ["FrameRun", "table_images", "decode_pixels", "frame_summary"]

_HDR = P.LINE_HDR_DTYPE
_RETRY = (P.STATUS["BAD_CRC"], P.STATUS["TOO_LONG"])


def _status_name(code: int) -> str:
    return P.STATUS_NAME.get(code, f"status {code}")


def table_images(lights=None, materials=None, tri_mat=None) -> list[tuple[int, np.ndarray]]:
    """The frame unit's tables as memory images ``(mem code, uint32 words)``.

    Parameters
    ----------
    lights : LIGHT_DTYPE array, optional
    materials : MATERIAL_DTYPE array, optional
    tri_mat : (n_tris,) uint8 array, optional
        The material index of each triangle record, packed four to a word (record j in bits
        ``8 * (j % 4)`` of word ``j // 4``).

    Returns
    -------
    list of (int, (n,) uint32), the tables given (an empty table is left out).
    """
    out = []
    for mem, arr, dt in (("LIGHT", lights, P.LIGHT_DTYPE), ("MAT", materials, P.MATERIAL_DTYPE)):
        if arr is None or len(arr) == 0:
            continue
        a = np.asarray(arr)
        if a.dtype != dt:
            raise TypeError(f"{mem.lower()} table must be of dtype protocol."
                            f"{'LIGHT' if mem == 'LIGHT' else 'MATERIAL'}_DTYPE")
        out.append((P.FRAME_MEM[mem], np.frombuffer(a.tobytes(), "<u4").astype(np.uint32)))
    if tri_mat is not None and len(tri_mat):
        b = np.asarray(tri_mat).reshape(-1)
        if b.dtype.kind not in "ui" or b.min() < 0 or b.max() > 255:
            raise ValueError("tri_mat must hold material indices 0..255")
        pad = np.zeros(-len(b) % 4, np.uint8)
        out.append((P.FRAME_MEM["TMAT"],
                    np.frombuffer(np.concatenate([b.astype(np.uint8), pad]).tobytes(),
                                  "<u4").astype(np.uint32)))
    return out


def decode_pixels(raw: np.ndarray, width: int, flags: int) -> np.ndarray:
    """LINE pixel bytes of whole rows ((H, W * bytes per pixel) uint8) -> (H, W, 3) uint8.

    RGB888 as it is; RGB565 widened with bit replication (``r5 -> r5 << 3 | r5 >> 2``), so
    the image is RGB888 either way and re-encoding it gives the device's RGB565 back.
    """
    raw = np.ascontiguousarray(raw, dtype=np.uint8)
    h = raw.shape[0]
    if not flags & P.FRAME_FLAGS["RGB565"]:
        return raw.reshape(h, width, 3)
    v = raw.view("<u2").reshape(h, width).astype(np.uint16)
    r5, g6, b5 = v >> 11, (v >> 5) & 0x3F, v & 0x1F
    out = np.stack([(r5 << 3) | (r5 >> 2), (g6 << 2) | (g6 >> 4), (b5 << 3) | (b5 >> 2)],
                   axis=-1)
    return out.astype(np.uint8)


def frame_summary(req) -> str:
    """``WxH, spp S, L lights, M materials`` of a FRAME_REQ record (for messages)."""
    r = np.asarray(req).reshape(-1)[0]
    return (f"{int(r['width'])}x{int(r['height'])}, spp {int(r['spp'])}, "
            f"{int(r['n_lights'])} lights, {int(r['n_materials'])} materials")


class FrameRun:
    """One :meth:`Device.frame`: FRAME sent, LINE frames collected, acknowledged, asked again.

    Parameters
    ----------
    dev : rtunit.link.device.Device
    req : FRAME_REQ_DTYPE record
    camera : CAMERA_DTYPE record
    tick : callable ``f(n)``, given the pixels each new LINE frame brought

    Attributes
    ----------
    report : dict
        After :meth:`run`: ``lines`` (LINE frames of this frame received intact),
        ``duplicates`` (of them, copies of what had arrived), ``wants`` (rows asked for
        again), ``probes`` (of them, asked after a quiet spell), ``frames_sent`` (FRAME
        commands sent: more than 1 when one was lost), ``damaged`` (frames from the device
        that failed their CRC meanwhile), ``wall_s``.
    """

    def __init__(self, dev, req, camera, tick) -> None:
        self.dev = dev
        self.req = np.asarray(req, dtype=P.FRAME_REQ_DTYPE).reshape(-1)[:1]
        self.camera = np.asarray(camera, dtype=P.CAMERA_DTYPE).reshape(-1)[:1]
        r = self.req[0]
        self.W, self.H = int(r["width"]), int(r["height"])
        self.flags = int(r["flags"])
        if not (1 <= self.W and 1 <= self.H):
            raise ValueError(f"FRAME {self.W}x{self.H}: width and height must be at least 1")
        self.bpp = pixel_bytes(self.flags)
        self.tick = tick
        self.raw = np.zeros((self.H, self.W * self.bpp), np.uint8)
        self.have = np.zeros((self.H, self.W), bool)
        self.done = np.zeros(self.H, bool)
        self.ack = 0                     # rows below it all arrived
        self.ack_sent = 0                # the largest ack sent so far
        self.seen = (-1, 0)              # (row, pixel end) of the latest LINE frame
        self.want_at: dict[int, float] = {}
        self.reqs: dict[int, int] = {}   # LINE request seq -> want
        self.frame_seq = -1
        self.frame_ok = False            # a LINE frame of this FRAME arrived: it was received
        self.report = dict(lines=0, duplicates=0, wants=0, probes=0, frames_sent=0, damaged=0)
        self.why = ""

    # ------------------------------------------------------------------ timing
    def want_timeout(self) -> float:
        """How long a row asked for may take to come: a few measured round trips plus two
        rows' worth of link time (the device finishes the frame it is sending first)."""
        row = P.HEADER_BYTES + P.CRC_BYTES + P.LINE_HDR_DTYPE.itemsize + self.W * self.bpp
        return max(0.15, self.dev._rto(P.CMD["INFO"]) + 4.0 * self.dev._link_seconds(2 * row))

    # ------------------------------------------------------------------ sending
    def send_frame(self) -> None:
        self.frame_seq = self.dev._send(P.FRAME_CMD["FRAME"],
                                        self.req.tobytes() + self.camera.tobytes())
        self.report["frames_sent"] += 1
        self.frame_ok = False
        self.reqs.clear()
        self.want_at.clear()
        self.seen = (-1, 0)

    def send_line(self, want: int = NO_WANT) -> None:
        rec = np.zeros(1, P.LINE_REQ_DTYPE)
        rec["ack"], rec["want"] = self.ack, want
        seq = self.dev._send(P.FRAME_CMD["LINE"], rec.tobytes())
        self.reqs[seq] = want
        self.ack_sent = max(self.ack_sent, self.ack)
        if want != NO_WANT:
            self.report["wants"] += 1
            self.want_at[want] = time.monotonic()

    # ------------------------------------------------------------------ receiving
    def on_line(self, seq: int, pay: bytes) -> bool:
        """A LINE frame; True if it belongs to this frame (new pixels or not)."""
        hb = _HDR.itemsize
        if len(pay) < hb:
            self.why = f"LINE frame of {len(pay)} bytes"
            return False
        h = np.frombuffer(pay[:hb], _HDR)[0]
        y, x0, n = int(h["y"]), int(h["x0"]), int(h["n"])
        if int(h["frame"]) != self.frame_seq & 0xFF:
            return False                           # an earlier frame's (or FRAME's) row
        if (y >= self.H or n < 1 or x0 + n > self.W or len(pay) != hb + n * self.bpp
                or int(h["flags"]) != self.flags):
            self.why = (f"LINE frame row {y} x0 {x0} n {n} flags {int(h['flags'])} "
                        f"({len(pay)} bytes) does not fit the {self.W}x{self.H} frame")
            return False
        self.report["lines"] += 1
        self.frame_ok = True
        if self.have[y, x0:x0 + n].all():
            self.report["duplicates"] += 1
        else:
            new = ~self.have[y, x0:x0 + n]
            pix = np.frombuffer(pay[hb:], np.uint8).reshape(n, self.bpp)
            seg = self.raw[y, x0 * self.bpp:(x0 + n) * self.bpp].reshape(n, self.bpp)
            seg[new] = pix[new]                     # the first copy of every pixel is kept
            self.have[y, x0:x0 + n] = True
            self.tick(int(new.sum()))
            if self.have[y].all():
                self.done[y] = True
                while self.ack < self.H and self.done[self.ack]:
                    self.ack += 1
        if (y, x0 + n) > self.seen:
            self.seen = (y, x0 + n)
        return True

    def gaps(self) -> list[int]:
        """Rows missing something that the device has sent since (LINE frames leave in
        order: a later one arrived)."""
        y_seen, x_end = self.seen
        out = []
        for y in range(self.ack, min(y_seen, self.H - 1) + 1):
            if self.done[y]:
                continue
            if y < y_seen or not self.have[y, :x_end].all():
                out.append(y)
        return out

    # ------------------------------------------------------------------ the loop
    def run(self) -> np.ndarray:
        """Render: returns the (H, W, 3) uint8 image (RGB565 widened to RGB888)."""
        dev = self.dev
        t0 = time.monotonic()
        bad0 = dev.bad_frames
        dev._frames.clear()
        alive = t0                       # the last sign of a live device for this frame
        last_new = t0                    # the last time something new arrived
        probe_wait = 2.0 * self.want_timeout()
        self.send_frame()
        while self.ack < self.H:
            if not dev._frames:
                dev._pump(0.01)
            while dev._frames:
                rcmd, rseq, rpay = dev._frames.popleft()
                if rcmd == P.FRAME_RESP["LINE"]:
                    n_new = self.report["lines"] - self.report["duplicates"]
                    if self.on_line(rseq, rpay):
                        alive = time.monotonic()
                        if self.report["lines"] - self.report["duplicates"] > n_new:
                            last_new = alive
                            probe_wait = 2.0 * self.want_timeout()
                    else:
                        dev._stray(rcmd, rseq, rpay)
                elif rcmd == P.FRAME_RESP["LINE_ACK"]:
                    if self.reqs.pop(rseq, None) is None:
                        dev._stray(rcmd, rseq, rpay)
                elif rcmd == P.RESP["ERROR"]:
                    status = rpay[0] if rpay else -1
                    if rseq == self.frame_seq & 0xFF and not self.frame_ok:
                        if status in _RETRY:
                            alive = time.monotonic()
                            self.why = f"device reported {_status_name(status)} for FRAME"
                            dev.retried += 1
                            self.send_frame()
                            continue
                        self.refused(status)
                    want = self.reqs.pop(rseq, None)
                    if want is None:
                        dev._stray(rcmd, rseq, rpay)
                    elif status in _RETRY:
                        alive = time.monotonic()
                        self.why = f"device reported {_status_name(status)} for LINE"
                        self.want_at.pop(want, None)       # ask again at once
                    elif status == P.STATUS["OUT_OF_RANGE"] and want != NO_WANT:
                        # the row is outside any frame the device holds: it never got the
                        # FRAME (or lost it); the rows here are kept, the frame starts again
                        self.why = f"device holds no frame (LINE want {want}: OUT_OF_RANGE)"
                        if self.report["frames_sent"] > dev.retries:
                            raise dev._error(f"FRAME {frame_summary(self.req)}: the device "
                                             f"lost the frame {self.report['frames_sent']} "
                                             f"times ({self.why})")
                        dev.retried += 1
                        self.send_frame()
                    elif status == P.STATUS["UNKNOWN_CMD"]:
                        self.refused(status)
                    else:
                        raise dev._error(f"LINE refused by device: {_status_name(status)}")
                elif rcmd is None:
                    self.why = "a frame from the device failed its CRC"
                else:
                    dev._stray(rcmd, rseq, rpay)
            if self.ack >= self.H:
                break
            now = time.monotonic()
            if self.ack > self.ack_sent:
                self.send_line()
            wto = self.want_timeout()
            for y in self.gaps():
                if now - self.want_at.get(y, -1e9) > wto:
                    dev.retried += 1
                    self.send_line(y)
            if now - max(last_new, self.want_at.get(self.ack, -1e9)) > probe_wait:
                self.report["probes"] += 1
                self.send_line(self.ack)
                probe_wait = min(2.0 * probe_wait, max(wto, dev.timeout / 4))
            if now - alive > dev.timeout:
                raise dev._error(f"FRAME {frame_summary(self.req)}: {dev.url} went quiet: no "
                                 f"LINE frame for --timeout {dev.timeout:g} s; {self.ack}/"
                                 f"{self.H} rows arrived"
                                 + (f" (last problem: {self.why})" if self.why else ""))
        # the last acknowledgement ends the frame on the device (LINE is idempotent)
        rec = np.zeros(1, P.LINE_REQ_DTYPE)
        rec["ack"], rec["want"] = self.H, NO_WANT
        dev._transact(P.FRAME_CMD["LINE"], rec.tobytes(), answer=P.FRAME_RESP["LINE_ACK"])
        self.report["damaged"] = dev.bad_frames - bad0
        self.report["wall_s"] = time.monotonic() - t0
        return decode_pixels(self.raw, self.W, self.flags)

    def refused(self, status: int) -> None:
        """Raise the one-line error of a FRAME the device refused with ``status``."""
        err, what = self.dev._error, f"FRAME {frame_summary(self.req)}"
        if status == P.STATUS["UNKNOWN_CMD"]:
            raise err(f"{self.dev.url} has no frame unit (FRAME answered UNKNOWN_CMD): render "
                      f"on the host", status)
        if status == P.STATUS["OUT_OF_RANGE"]:
            raise err(f"{what} refused by device: OUT_OF_RANGE (beyond its frame unit's "
                      f"capacities, [frame_caps])", status)
        raise err(f"{what} refused by device: {_status_name(status)}", status)

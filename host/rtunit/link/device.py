"""The host's link to an rtunit device: one transport for the board and the simulator alike.

``Device(url)`` opens ``url`` with ``serial.serial_for_url``, so a board's ``/dev/ttyUSB1`` and
the simulator's ``socket://127.0.0.1:PORT`` take exactly the same code path::

    with Device("/dev/ttyUSB1") as dev:
        info = dev.info()
        dev.upload(node_words, tri_words, n_records, n_tris)
        hits = dev.trace(rays)            # RAY_DTYPE array in, HIT_DTYPE array out, same order

Protocol (fw/protocol.toml): every frame carries an 8-bit sequence number that increments per
frame; answers echo it and are matched by it. Every command except RAYS gets one answer
(``cmd | 0x80``) or an ERROR frame (``[status]``). Answers to WRITE and SCENE carry a
``[status u8]`` payload. RAYS are answered by HITS frames, matched to rays by id; the host keeps
at most ``info.ray_queue`` rays outstanding (rays sent minus results received: the credits).

Error handling (docs/protocol.md "Guarantees"): every failure raises :class:`DeviceError` (or
:class:`SceneTooBig`) with a one-line message. The link may drop, corrupt, duplicate or insert
bytes in both directions; every command is retried until it is answered:

- INFO, WRITE, SCENE, STATS, MEMCRC are idempotent and are resent when the device reports the
  frame damaged (BAD_CRC, TOO_LONG), when the answer fails its CRC, or when no answer comes
  within the retransmission timeout (a few measured round trips); a chunk of a WRITE stream is
  charged only for its own failures, and chunks shrink while the link is bad;
- ``trace`` resends a RAYS frame the device reported damaged (by seq -> ray range) and re-traces
  the rays whose results did not come back (a result is a function of the ray and the scene,
  so a repeated ray is harmless); duplicate results are dropped, ray credits of lost rays are
  recovered, and the ray window shrinks while frames are being lost.

Frame lengths follow the link (rtunit.link.adaptive.FrameSizer, one controller per stream:
WRITE words, RAYS rays, the ray window that bounds HITS frames): halved on a failure, grown
after a run of good frames, so a noisy link gets short frames that get through.

``timeout`` is the time without any sign of a live device (a good frame of any kind, or an
ERROR naming a damaged frame) after which the device is declared gone; a live device on a
bad link makes a trace slower, never fail. There is no hidden multiplier.
"""

from __future__ import annotations

import dataclasses
import re
import select
import time
from collections import deque

import numpy as np
import serial

from .. import protocol as P
from .adaptive import FrameSizer

__all__ = ["Device", "DeviceError", "SceneTooBig", "DeviceInfo"]

_RESP_OF = {cmd: P.RESP[name] for name, cmd in P.CMD.items() if name in P.RESP}
_RESP_OF[P.FRAME_CMD["FSTATS"]] = P.FRAME_RESP["FSTATS"]
_CMD_NAME = {v: k for k, v in {**P.CMD, **P.FRAME_CMD}.items()}
_RETRY_STATUS = (P.STATUS["BAD_CRC"], P.STATUS["TOO_LONG"])
_RESYNC_BYTES = P.HEADER_BYTES + P.MAX_PAYLOAD + P.CRC_BYTES
_MEMS = {**P.MEM, **P.FRAME_MEM}          # scene memories and the frame unit's tables
_MEM_NAME = {v: k.lower() for k, v in _MEMS.items()}


class DeviceError(RuntimeError):
    """The device refused a command, reported an error, or stopped answering."""


class SceneTooBig(DeviceError):
    """The scene does not fit the device's node or triangle memory."""


def _open_reason(url: str, e: Exception) -> str:
    """pyserial's open error without the repetitions ("could not open port X: ... 'X'")."""
    msg = str(e)
    msg = re.sub(r"\[Errno \d+\]\s*", "", msg)
    msg = re.sub(r"(?i)^could not open port\s+" + re.escape(url) + r":\s*", "", msg)
    msg = msg.replace(f": '{url}'", "").strip()
    if re.fullmatch(r"[\w.-]+:\d{1,5}", url) and not url.startswith("/"):
        msg += f" (a TCP device needs a URL: socket://{url})"
    return msg or type(e).__name__


def _status_name(code: int) -> str:
    return P.STATUS_NAME.get(code, f"status {code}")


DeviceInfo = dataclasses.make_dataclass(
    "DeviceInfo",
    [(n, str if n == "name" else int) for n in P.INFO_DTYPE.names] + [("rays_per_frame", int)],
    frozen=True,
    namespace={"__doc__": "The device's INFO record (fields of protocol.INFO_DTYPE; ``name`` as "
                          "str) plus ``rays_per_frame``: rays that fit one RAYS payload."},
)
DeviceInfo.__module__ = __name__


def decode_info(payload: bytes) -> DeviceInfo:
    """Decode an INFO answer payload into a :class:`DeviceInfo`."""
    if len(payload) != P.INFO_DTYPE.itemsize:
        raise DeviceError(f"INFO answer has {len(payload)} bytes, expected {P.INFO_DTYPE.itemsize}"
                          " (protocol version mismatch?)")
    rec = np.frombuffer(payload, P.INFO_DTYPE)[0]
    vals = {}
    for n in P.INFO_DTYPE.names:
        if n == "name":
            vals[n] = bytes(rec[n]).split(b"\0", 1)[0].decode("ascii", errors="replace")
        else:
            vals[n] = int(rec[n])
    max_payload = min(vals.get("max_payload", P.MAX_PAYLOAD), P.MAX_PAYLOAD)
    vals["rays_per_frame"] = max_payload // P.RAY_DTYPE.itemsize
    return DeviceInfo(**vals)


def _make_progress(progress):
    """Normalise ``progress``: None, an object with ``update(n)``, or a callable ``f(n)``."""
    if progress is None:
        return lambda n: None
    if hasattr(progress, "update"):
        return progress.update
    if callable(progress):
        return progress
    raise TypeError("progress must be None, a callable f(n) or an object with update(n)")


def scene_images(info, node_words, tri_words, n_records: int, n_tris: int):
    """The memory images an upload writes to a device reporting ``info``, and the vertex count.

    With the record layout: the node and triangle words as given. On a device whose INFO
    reports ``tri_layout`` indexed: the triangle records become index records plus a
    vertex memory (:func:`rtunit.model.bvh.index_triangles`; watertight records).

    Returns
    -------
    images : list of (mem code, (n,) uint32)
    n_vtx : int
    prim : (n_tris,) int64 or None
        Record index -> primitive (the records' ``prim`` words) for an indexed device.

    Raises
    ------
    ValueError
        The word counts do not match the record counts.
    """
    nodes = np.asarray(node_words, dtype=np.uint32).reshape(-1)
    tris = np.asarray(tri_words, dtype=np.uint32).reshape(-1)
    n_records, n_tris = int(n_records), int(n_tris)
    layouts = (n_records * P.NODE_WORDS,                          # float boxes
               P.QHEADER_WORDS + n_records * P.QNODE_WORDS)       # quantized (q16)
    if nodes.size not in layouts:
        raise ValueError(f"{nodes.size} node words for {n_records} records "
                         f"(expected {layouts[0]}, or {layouts[1]} quantized)")
    if tris.size != n_tris * P.TRI_WORDS:
        raise ValueError(f"{tris.size} triangle words for {n_tris} triangles "
                         f"(expected {n_tris * P.TRI_WORDS})")
    if info.tri_layout != P.TRI_LAYOUT["indexed"]:
        return [(P.MEM["NODE"], nodes), (P.MEM["TRI"], tris)], 0, None
    from ..model.bvh import index_triangles

    idx, vtx, prim = index_triangles(tris)
    return ([(P.MEM["NODE"], nodes), (P.MEM["TRI"], idx), (P.MEM["VTX"], vtx)],
            vtx.size // P.VTX_WORDS, prim)


class Device:
    """A connected rtunit device (board or simulator).

    Parameters
    ----------
    url : str
        Anything ``serial.serial_for_url`` opens: ``/dev/ttyUSB1``, ``socket://127.0.0.1:PORT``.
    baud : int
        Line rate for a real serial port (ignored by ``socket://``).
    timeout : float
        Seconds without a sign of a live device (a good frame of any kind, an ERROR naming
        a damaged frame) before giving up with DeviceError.
    retries : int
        Extra attempts for one damaged or unanswered INFO/WRITE/SCENE/STATS frame (a WRITE
        chunk: failures at the smallest frame, one word) before giving up, on top of the
        ``timeout`` rule.
    write_window : int
        Full-size WRITE frames' worth of words kept in flight before waiting for answers
        (hides the link's turnaround; while the link is bad the frames are shorter and more
        of them are in flight, at most 64).

    Attributes
    ----------
    last_info : DeviceInfo or None
        The most recent INFO answer (``upload`` and ``trace`` query INFO once if None).
    bad_frames : int
        Frames from the device that failed their CRC.
    stray_frames : int
        Well-formed frames that answered nothing pending (late answers after a retry).
    strays : deque
        The latest of them (at most 256) as ``(response code, seq, payload)``.
    retried : int
        Frames sent again after a damaged or missing answer (and, during ``trace``, RAYS
        frames resent or rays re-traced).
    duplicates : int
        Results that arrived for a ray that already had one (dropped).
    tx_bytes : int
        Bytes of every frame sent (sync byte to CRC).
    rx_bytes : int
        Bytes received from the device (everything read, damaged or not).
    corrupt_blocks : int
        Scene memory blocks whose device CRC (MEMCRC) differed after upload (rewritten).
    prim_map : (n_tris,) int64 or None
        After ``upload`` to an indexed device: the primitive of each triangle record (hits
        report the record index; :meth:`trace` maps it through this).
    verified : bool or None
        After ``upload``: True if the device's MEMCRC confirmed the scene, False if the device
        has no MEMCRC command (built with ``MEMCRC = 0``).
    max_outstanding : int
        The largest number of rays outstanding during the last ``trace``.
    verified_tables : bool or None
        After ``upload_tables``: as ``verified``, for the frame unit's tables.
    last_frame : dict or None
        The figures of the last :meth:`frame` (``lines``, ``duplicates``, ``wants``,
        ``probes``, ``frames_sent``, ``damaged``, ``wall_s``).
    """

    def __init__(self, url: str, baud: int = 3_000_000, timeout: float = 5.0, *,
                 retries: int = 8, write_window: int = 4) -> None:
        self.url = url
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.write_window = max(1, int(write_window))
        try:
            self.port = serial.serial_for_url(url, baudrate=baud, timeout=timeout)
        except (serial.SerialException, OSError, ValueError) as e:
            raise DeviceError(f"cannot open {url}: {_open_reason(url, e)}") from None
        self._seq = 0
        self._dec = P.FrameDecoder()
        self._frames: deque = deque()
        self.last_info = None
        self.bad_frames = 0
        self.stray_frames = 0
        self.strays: deque = deque(maxlen=256)
        self.retried = 0
        self.tx_bytes = 0                    # bytes of every frame sent
        self.rx_bytes = 0                    # bytes read from the device
        self.max_outstanding = 0
        self.rays_sent = 0                   # rays of every RAYS frame sent, resends included
        self.duplicates = 0
        self.corrupt_blocks = 0
        self.verified = None
        self.prim_map = None                 # indexed scene: record index -> primitive
        self._frame_unit = None              # has_frame_unit(), once asked
        self.verified_tables = None
        self.last_frame: dict | None = None
        self._rtts: dict[int, deque] = {}    # command -> recent round trips (s)
        self._last_rx = time.monotonic()
        self._alive = 0.0                    # last sign of a live device (monotonic)
        self.sizers: dict[str, FrameSizer] = {}
        try:
            self.port.reset_input_buffer()
        except (serial.SerialException, OSError):
            pass

    # ------------------------------------------------------------------ link layer
    @staticmethod
    def _error(msg: str, status: int | None = None) -> DeviceError:
        """A one-line :class:`DeviceError` (``status``: the device's, if it named one)."""
        e = DeviceError(msg)
        e.status = status
        return e

    def _lost(self, e: Exception) -> DeviceError:
        return DeviceError(f"lost the connection to {self.url} ({_open_reason(self.url, e)}); "
                           f"is the device still there?")

    def _send(self, cmd: int, payload: bytes = b"") -> int:
        seq = self._seq
        self._seq = (seq + 1) & 0xFF
        frame = P.encode_frame(cmd, seq, payload)
        self.tx_bytes += len(frame)
        try:
            self.port.write(frame)
        except (serial.SerialException, OSError) as e:
            raise self._lost(e) from None
        return seq

    def _pump(self, wait: float) -> bool:
        """Read whatever has arrived (waiting up to ``wait`` s if nothing has); decode frames."""
        try:
            self.port.timeout = 0
            data = self.port.read(65536)
            if not data and wait > 0:
                self._wait_readable(wait)
                data = self.port.read(65536)
        except (serial.SerialException, OSError) as e:
            raise self._lost(e) from None
        now = time.monotonic()
        if not data:
            # the line went quiet: a half-received frame will not be completed
            if self._dec.pending() and now - self._last_rx > self._quiet():
                self._decoded(self._dec.flush())
            return False
        self._last_rx = now
        self.rx_bytes += len(data)
        self._decoded(self._dec.feed(data))
        return True

    def _decoded(self, frames) -> None:
        for cmd, seq, payload, ok in frames:
            if ok:
                # a good frame is a sign of a live device, except an ERROR the link cannot
                # explain (BAD_LENGTH, UNKNOWN_CMD: the host and device disagree; repeating
                # the frame will not help)
                if cmd != P.RESP["ERROR"] or (payload and payload[0] in _RETRY_STATUS):
                    self._alive = time.monotonic()
                self._frames.append((cmd, seq, payload))
            else:
                self.bad_frames += 1
                self._frames.append((None, seq, payload))  # marker: a frame was damaged

    def _quiet(self) -> float:
        """Silence after which a half-received frame is given up: a quarter of INFO's
        retransmission timeout, at least 20 ms. It follows the measured round trip (40 ms at
        a board's line rate), so the frames of a slow device, whose bytes come seconds apart
        (a simulated gate-level netlist), are not given up half-received; before the first
        answer it is ``timeout / 16``."""
        return max(0.02, self._rto(P.CMD["INFO"]) / 4)

    def _rto(self, cmd: int) -> float:
        """Retransmission timeout for ``cmd``: four times its slowest recent round trip;
        before any was measured a quarter of ``timeout`` (a slow device, such as a simulated
        gate-level netlist, must not be flooded with retries and resyncs it cannot keep up
        with before its first answer)."""
        r = self._rtts.get(cmd)
        if not r:
            return self.timeout / 4
        return min(self.timeout / 2, max(0.15, 4.0 * max(r)))

    def _rtt(self, cmd: int, seconds: float) -> None:
        self._rtts.setdefault(cmd, deque(maxlen=16)).append(seconds)

    def _sizer(self, name: str, hi: int, **kw) -> FrameSizer:
        """The connection's frame-size controller ``name`` (kept across calls: the link's
        state outlives one upload or trace), made anew if its largest size changed."""
        z = self.sizers.get(name)
        if z is None or z.hi != hi:
            z = self.sizers[name] = FrameSizer(hi, **kw)
        return z

    @property
    def frame_sizes(self) -> dict:
        """What the adaptive frame sizes settled on (rtunit.link.adaptive.FrameSizer.summary
        per stream: ``write`` words per WRITE chunk, ``rays`` rays per RAYS frame, ``window``
        rays outstanding, which bounds the results per HITS frame)."""
        return {k: z.summary() for k, z in self.sizers.items()}

    def _quiet_for(self, since: float) -> float:
        """Seconds without a sign of a live device (a good frame of any kind, an ERROR
        naming a damaged frame), counted from ``since`` at the earliest."""
        return time.monotonic() - max(since, self._alive)

    def _link_seconds(self, n_bytes: int) -> float:
        """Seconds ``n_bytes`` take on the link at the rate INFO's slowest measured round trip
        shows (its request and answer bytes in that time; latency counted as link time, so
        an upper estimate); 0 before INFO was answered."""
        r = self._rtts.get(P.CMD["INFO"])
        if not r:
            return 0.0
        info_bytes = 2 * (P.HEADER_BYTES + P.CRC_BYTES) + P.INFO_DTYPE.itemsize
        return max(r) * n_bytes / info_bytes

    def flush_input(self) -> None:
        """Give up on any half-received frame in the host's decoder (after a timeout)."""
        self._decoded(self._dec.flush())

    def _wait_readable(self, wait: float) -> None:
        try:
            fd = self.port.fileno()
        except (AttributeError, serial.SerialException, OSError, NotImplementedError):
            fd = None
        if fd is None:
            time.sleep(min(wait, 0.002))
        else:
            select.select([fd], [], [], wait)

    def _next_frame(self, deadline: float):
        """The next decoded frame ``(cmd, seq, payload)`` (cmd None: failed CRC), or None."""
        while not self._frames:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self._pump(min(left, 0.1))
        return self._frames.popleft()

    def resync(self) -> None:
        """Flush the host's decoder and complete any frame the device's parser is stuck in."""
        self.flush_input()
        try:
            self.port.write(bytes(_RESYNC_BYTES))
        except (serial.SerialException, OSError) as e:
            raise self._lost(e) from None

    def _stray(self, rcmd: int, rseq: int, rpay: bytes) -> None:
        self.stray_frames += 1
        self.strays.append((rcmd, rseq, bytes(rpay)))

    def _transact(self, cmd: int, payload: bytes = b"", give_up: float | None = None,
                  answer: int | None = None) -> bytes:
        """Send an idempotent command and return its answer's payload (with retries).

        ``answer`` is the response code expected (default: the command's own). Gives up
        after ``timeout`` seconds without a sign of a live device, after ``retries``
        resends, or at ``give_up`` (monotonic).
        """
        name = _CMD_NAME.get(cmd, hex(cmd))
        want = _RESP_OF[cmd] if answer is None else answer
        why = ""
        t_start = time.monotonic()

        def limit() -> float:      # --timeout counts from the last sign of a live device
            t = max(t_start, self._alive) + self.timeout
            return t if give_up is None else min(t, give_up)

        for attempt in range(self.retries + 1):
            if attempt:
                self.retried += 1
            seq = self._send(cmd, payload)
            t0 = time.monotonic()
            # exponential backoff: a device (or simulator) slower than the first estimate of
            # its round trip is still reached within --timeout, whatever the retry count
            deadline = min(t0 + self._rto(cmd) * 2.0 ** attempt, limit())
            while True:
                f = self._next_frame(deadline)
                if f is None:
                    why = f"no answer within {time.monotonic() - t0:.2g} s"
                    self.resync()
                    break
                rcmd, rseq, rpay = f
                if rcmd is None:
                    why = "answer failed its CRC"
                    continue  # wait out the deadline: it may have been ours
                if rseq != seq or rcmd not in (want, P.RESP["ERROR"]):
                    self._stray(rcmd, rseq, rpay)
                    continue
                if rcmd == want:
                    self._rtt(cmd, time.monotonic() - t0)
                    return rpay
                status = rpay[0] if rpay else -1
                if status in _RETRY_STATUS:
                    why = f"device reported {_status_name(status)}"
                    break
                e = DeviceError(f"{name} refused by device: {_status_name(status)}")
                e.status = status
                raise e
            if time.monotonic() >= limit():
                raise DeviceError(f"{name}: {self.url} went quiet: no frame from it for "
                                  f"--timeout {self.timeout:g} s ({attempt + 1} attempts; "
                                  f"last: {why})")
        raise DeviceError(f"{name} failed after {self.retries + 1} attempts: {why}")

    # ------------------------------------------------------------------ commands
    def info(self) -> DeviceInfo:
        """Query the device's INFO record.

        Returns
        -------
        DeviceInfo
            Raises DeviceError if the device speaks another protocol version.
        """
        info = decode_info(self._transact(P.CMD["INFO"]))
        if info.version != P.VERSION:
            raise DeviceError(f"device speaks protocol version {info.version}, host {P.VERSION}")
        self.last_info = info
        return info

    def abort(self, give_up: float | None = None) -> None:
        """ABORT: clear the device's ray path (core, ray and hit queues, transmitter).

        After the answer no result of a ray sent before it will arrive, and the device holds
        no rays: the credits are whole again. Scene memory and counters are kept.
        ``give_up`` (monotonic time) bounds the attempts besides ``timeout``.
        """
        pay = self._transact(P.CMD["ABORT"], give_up=give_up)
        if (pay[0] if pay else -1) != P.STATUS["OK"]:
            raise DeviceError(f"ABORT refused by device: {_status_name(pay[0] if pay else -1)}")
        self._frames.clear()

    def memcrc(self, mem, addr: int, end: int) -> int:
        """The frame CRC (``protocol.crc32``) the device computes over its memory words addr..end-1.

        Raises DeviceError if the range is outside the memory (OUT_OF_RANGE).
        """
        mem = _MEMS[mem.upper()] if isinstance(mem, str) else int(mem)
        rec = np.zeros(1, P.MEMCRC_DTYPE)
        rec["mem"], rec["addr"], rec["end"] = mem, int(addr), int(end)
        pay = self._transact(P.CMD["MEMCRC"], rec.tobytes())
        if len(pay) != P.MEMCRC_ANS_DTYPE.itemsize:
            raise DeviceError(f"MEMCRC answer has {len(pay)} bytes, expected "
                              f"{P.MEMCRC_ANS_DTYPE.itemsize}")
        ans = np.frombuffer(pay, P.MEMCRC_ANS_DTYPE)[0]
        if int(ans["status"]) != P.STATUS["OK"]:
            raise DeviceError(f"MEMCRC {_MEM_NAME.get(mem, mem)}[{addr}..{end - 1}] refused by "
                              f"device: {_status_name(int(ans['status']))}")
        return int(ans["crc"])

    def verify_mem(self, mem, addr: int, words, block: int = 8192) -> list[tuple[int, int]]:
        """Compare device memory with ``words`` (at ``addr``) block by block via MEMCRC.

        Returns
        -------
        list of (first, end) word offsets (relative to ``addr``) of the blocks that differ.
        """
        w = np.ascontiguousarray(np.asarray(words).reshape(-1), dtype="<u4")
        bad = []
        for a in range(0, w.size, block):
            e = min(w.size, a + block)
            if self.memcrc(mem, addr + a, addr + e) != P.crc32(w[a:e].tobytes()):
                bad.append((a, e))
        return bad

    def _info(self) -> DeviceInfo:
        return self.last_info if self.last_info is not None else self.info()

    def stats(self, clear: bool = False) -> dict:
        """Read the device counters (fields of ``protocol.STATS_DTYPE``) as a dict of ints.

        ``clear=True`` zeroes them after reporting.
        """
        pay = self._transact(P.CMD["STATS"], bytes([1 if clear else 0]))
        if len(pay) != P.STATS_DTYPE.itemsize:
            raise DeviceError(f"STATS answer has {len(pay)} bytes, expected {P.STATS_DTYPE.itemsize}")
        rec = np.frombuffer(pay, P.STATS_DTYPE)[0]
        return {n: int(rec[n]) for n in P.STATS_DTYPE.names}

    def write_mem(self, mem, addr: int, words, progress=None) -> None:
        """Write 32-bit words into node or triangle memory starting at word ``addr``.

        Parameters
        ----------
        mem : int or str
            ``protocol.MEM`` id, or "node"/"tri".
        addr : int
            First word address.
        words : array_like of uint32, shape (n,) (any shape; flattened)
        progress : optional
            Callable ``f(n)`` or object with ``update(n)``, given the words each answered
            frame wrote.

        Frames hold at most MAX_PAYLOAD bytes, fewer while the link damages them (the
        ``write`` frame-size controller, :attr:`frame_sizes`); up to ``write_window`` full
        frames' worth are in flight at once. Each is answered with a status; BAD_CRC/TOO_LONG
        or a missing answer resends it (in shorter pieces), any other non-OK status raises
        DeviceError.
        """
        if isinstance(mem, str):
            try:
                mem = _MEMS[mem.upper()]
            except KeyError:
                raise ValueError(f"unknown memory {mem!r}; choose from "
                                 f"{', '.join(k.lower() for k in _MEMS)}") from None
        mem = int(mem)
        arr = np.asarray(words)
        if arr.size and (arr.dtype.kind not in "ui" or arr.min() < 0 or arr.max() > 0xFFFFFFFF):
            raise ValueError("words must be integers in 0..2**32-1")
        w = np.ascontiguousarray(arr.reshape(-1), dtype="<u4")
        tick = _make_progress(progress)
        max_pl = min(int(self.last_info.max_payload), P.MAX_PAYLOAD) if self.last_info else P.MAX_PAYLOAD
        per = (max_pl - P.WRITE_HDR_DTYPE.itemsize) // 4
        self._write_words(mem, int(addr), w, per, tick)

    def _write_words(self, mem: int, addr: int, w: np.ndarray, per: int, tick) -> None:
        """WRITE ``w`` at ``addr``: a window of chunks, each retried on its own failures only.

        Chunk sizes come from the connection's ``write`` :class:`FrameSizer` (1 to ``per``
        words): a failed chunk halves the size and is resent in pieces of the new size,
        good answers grow it back. Up to ``write_window`` full chunks' worth of words are in
        flight (more, shorter frames while the link is bad, so short frames do not leave the
        link idle between answers). A chunk is charged an attempt only for failures at the
        smallest size (one word), where its length is not the cause, and waits twice as long
        for its answer after each; after ``retries`` of those, or ``timeout`` seconds without
        a sign of a live device, it raises.
        """
        memname = _MEM_NAME.get(mem, str(mem))
        sizer = self._sizer("write", per, step=max(1, per // 16))
        todo: deque = deque()          # (first word offset, words, floor attempts so far)
        off0 = 0
        pending: dict[int, tuple[int, int, int, float, float]] = {}  # seq -> (off, n, tries, t0, dl)
        in_flight = 0                  # words in pending chunks
        max_words = self.write_window * per
        hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
        hdr["mem"] = mem
        t_begin = time.monotonic()
        why = ""

        def span(off: int, k: int) -> str:
            return f"WRITE {memname}[{addr + off}..{addr + off + k - 1}]"

        def again(off: int, k: int, tries: int, reason: str) -> None:
            nonlocal why
            why = reason
            self.retried += 1
            if k <= sizer.lo:
                tries += 1
                if tries > self.retries:
                    raise DeviceError(f"{span(off, k)} failed after {tries} attempts at the "
                                      f"smallest frame ({k} word): {reason}")
            sizer.bad(k)
            h = sizer.size
            for o in reversed(range(off, off + k, h)):
                todo.appendleft((o, min(h, off + k - o), tries))

        while todo or pending or off0 < w.size:
            while (len(pending) < 64 and in_flight < max_words and (todo or off0 < w.size)):
                if todo:
                    off, k, tries = todo.popleft()
                else:
                    off, k, tries = off0, sizer.take(w.size - off0), 0
                    off0 += k
                hdr["addr"] = addr + off
                seq = self._send(P.CMD["WRITE"], hdr.tobytes() + w[off:off + k].tobytes())
                if seq in pending:   # seq wrapped onto a chunk still waiting: give that one up
                    o2, k2, t2, _, _ = pending.pop(seq)
                    in_flight -= k2
                    again(o2, k2, t2, "answer overtaken")
                now = time.monotonic()
                # a chunk that already failed at the smallest size waits twice as long each
                # time (as _transact does): a device or simulator stalled for a few seconds
                # is waited out instead of being given up after retries quick attempts
                pending[seq] = (off, k, tries, now,
                                now + self._rto(P.CMD["WRITE"]) * 2.0 ** min(tries, 6))
                in_flight += k
            if self._quiet_for(t_begin) > self.timeout:
                raise DeviceError(f"WRITE {memname}: {self.url} went quiet: no frame from it "
                                  f"for --timeout {self.timeout:g} s "
                                  f"(last problem: {why or 'none'})")
            f = self._next_frame(min(min(p[4] for p in pending.values()),
                                     max(t_begin, self._alive) + self.timeout))
            if f is None:   # only the chunks whose own deadline passed are charged
                now = time.monotonic()
                late = [q for q, p in pending.items() if p[4] <= now]
                if late:
                    self.flush_input()
                for q in sorted(late, key=lambda q: pending[q][0], reverse=True):
                    off, k, tries, t0, _ = pending.pop(q)
                    in_flight -= k
                    again(off, k, tries, f"no answer within {now - t0:.2g} s")
                continue
            rcmd, rseq, rpay = f
            if rcmd is None:
                continue    # damaged answer; its chunk times out and is resent
            if rseq not in pending or rcmd not in (P.RESP["WRITE"], P.RESP["ERROR"]):
                self._stray(rcmd, rseq, rpay)
                continue
            off, k, tries, t0, _ = pending.pop(rseq)
            in_flight -= k
            status = rpay[0] if rpay else P.STATUS["OK"]
            if status == P.STATUS["OK"] and rcmd == P.RESP["WRITE"]:
                self._rtt(P.CMD["WRITE"], time.monotonic() - t0)
                sizer.good()
                tick(int(k))
            elif status in _RETRY_STATUS:
                again(off, k, tries, f"device reported {_status_name(status)}")
            else:
                raise DeviceError(f"{span(off, k)} refused by device: {_status_name(status)}")

    def scene_images(self, node_words, tri_words, n_records: int, n_tris: int):
        """The memory images ``upload`` writes for this device, and the vertex count
        (:func:`scene_images` for this device's INFO)."""
        return scene_images(self._info(), node_words, tri_words, n_records, n_tris)

    def upload(self, node_words, tri_words, n_records: int, n_tris: int, progress=None) -> None:
        """Check capacity, write the scene memories, then declare the scene (SCENE).

        Parameters
        ----------
        node_words : array_like of uint32, shape (n_records * NODE_WORDS,) or (n_records, 14),
            or (QHEADER_WORDS + n_records * QNODE_WORDS,) for a quantized (q16) device
        tri_words : array_like of uint32, shape (n_tris * TRI_WORDS,) or (n_tris, 13)
            Triangle records; a device with indexed triangles (INFO ``tri_layout``) gets
            them as index records and vertices (:meth:`scene_images`), and :meth:`trace`
            maps its record indices back to these records' ``prim`` words.
        n_records, n_tris : int
            Node records and triangle records in the scene.
        progress : optional
            Callable ``f(n)`` or object with ``update(n)``; total = all words written.

        After writing, the device's CRC of each memory (MEMCRC, in blocks) is compared with
        the host's; a block that differs is written again.

        Raises
        ------
        SceneTooBig
            Before writing anything, if the scene exceeds the device's capacity (or if the
            device answers SCENE with TOO_BIG).
        """
        n_records, n_tris = int(n_records), int(n_tris)
        images, n_vtx, prim = self.scene_images(node_words, tri_words, n_records, n_tris)
        info = self._info()
        vneed = f" / {n_vtx} vertices" if prim is not None else ""
        vhold = f" / {info.vtx_capacity} vertices" if prim is not None else ""
        too_big = SceneTooBig(f"scene needs {n_tris} triangles / {n_records} nodes{vneed}; "
                              f"device holds {info.tri_capacity} triangles / "
                              f"{info.node_capacity} nodes{vhold}")
        if (n_tris > info.tri_capacity or n_records > info.node_capacity
                or n_vtx > info.vtx_capacity):
            raise too_big
        self.prim_map = None
        self.verified = None
        self.verified = self.write_images(images, progress)
        self.declare_scene(n_records, n_tris, n_vtx)
        self.prim_map = prim

    def write_images(self, images, progress=None) -> bool:
        """Write memory images and check them with MEMCRC; rewrite the blocks that differ.

        Parameters
        ----------
        images : list of (mem code, (n,) uint32), each written from word 0
        progress : optional, as for :meth:`write_mem`

        Returns
        -------
        bool
            True if the device's MEMCRC confirmed every image, False if the device has no
            MEMCRC command (built with ``MEMCRC = 0``).

        The device's CRC of what it holds must match: a WRITE damaged on the way that still
        passed its frame CRC (about 1 in 2^32 damaged frames) is found and rewritten here.
        """
        for mem, words in images:
            self.write_mem(mem, 0, words, progress)
        for mem, words in images:
            for attempt in range(self.retries + 1):
                try:
                    bad = self.verify_mem(mem, 0, words)
                except DeviceError as e:
                    if getattr(e, "status", None) != P.STATUS["UNKNOWN_CMD"]:
                        raise
                    return False                # a device built without MEMCRC
                if not bad:
                    break
                self.corrupt_blocks += len(bad)
                for a, e in bad:
                    self.write_mem(mem, a, words[a:e])
            else:
                raise DeviceError(f"{_MEM_NAME[mem]} memory still differs from what was "
                                  f"written after {self.retries + 1} rewrites (MEMCRC)")
        return True

    def declare_scene(self, n_records: int, n_tris: int, n_vtx: int = 0) -> None:
        """Send SCENE: the first ``n_records`` node, ``n_tris`` triangle records (and
        ``n_vtx`` vertices of an indexed scene) are the scene.

        The device checks the counts against its capacity itself (``upload`` has already
        checked them against INFO before writing).

        Raises
        ------
        SceneTooBig
            The device answered TOO_BIG.
        DeviceError
            Any other non-OK answer.
        """
        n_records, n_tris = int(n_records), int(n_tris)
        rec = np.zeros(1, P.SCENE_DTYPE)
        rec["nodes"] = n_records
        rec["tris"] = n_tris
        rec["vtx"] = int(n_vtx)
        pay = self._transact(P.CMD["SCENE"], rec.tobytes())
        status = pay[0] if pay else P.STATUS["OK"]
        if status == P.STATUS["TOO_BIG"]:
            info = self.last_info
            cap = (f" (INFO said it holds {info.tri_capacity} triangles / "
                   f"{info.node_capacity} nodes / {info.vtx_capacity} vertices)"
                   if info is not None else "")
            raise SceneTooBig(f"scene needs {n_tris} triangles / {n_records} nodes / {n_vtx} "
                              f"vertices; the device answered TOO_BIG{cap}")
        if status != P.STATUS["OK"]:
            raise DeviceError(f"SCENE refused by device: {_status_name(status)}")

    # ------------------------------------------------------------------ frames on the chip
    def frame_stats(self, clear: bool = False) -> dict:
        """Read the frame unit's counters (FSTATS: fields of ``protocol.FRAME_STATS_DTYPE``)
        as a dict of ints; ``clear=True`` zeroes them after reporting.

        Raises
        ------
        DeviceError
            The device has no frame unit (FSTATS answered UNKNOWN_CMD; ``status`` set).
        """
        try:
            pay = self._transact(P.FRAME_CMD["FSTATS"], bytes([1 if clear else 0]))
        except DeviceError as e:
            if getattr(e, "status", None) == P.STATUS["UNKNOWN_CMD"]:
                e2 = DeviceError(f"{self.url} has no frame unit (FSTATS answered UNKNOWN_CMD)")
                e2.status = e.status
                raise e2 from None
            raise
        if len(pay) != P.FRAME_STATS_DTYPE.itemsize:
            raise DeviceError(f"FSTATS answer has {len(pay)} bytes, expected "
                              f"{P.FRAME_STATS_DTYPE.itemsize}")
        rec = np.frombuffer(pay, P.FRAME_STATS_DTYPE)[0]
        return {n: int(rec[n]) for n in P.FRAME_STATS_DTYPE.names}

    def has_frame_unit(self) -> bool:
        """True if the device has the frame unit (it answers FSTATS); asked once."""
        if self._frame_unit is None:
            try:
                self.frame_stats()
                self._frame_unit = True
            except DeviceError as e:
                if getattr(e, "status", None) != P.STATUS["UNKNOWN_CMD"]:
                    raise
                self._frame_unit = False
        return self._frame_unit

    def upload_tables(self, lights=None, materials=None, tri_mat=None, progress=None) -> None:
        """Write the frame unit's light, material and triangle-material tables (MEM LIGHT,
        MAT, TMAT) and check them with MEMCRC as :meth:`upload` checks the scene.

        Parameters
        ----------
        lights : LIGHT_DTYPE array, optional
        materials : MATERIAL_DTYPE array, optional
        tri_mat : (n_tris,) uint8, optional
            Material index per triangle record (record order).
        progress : optional, as for :meth:`write_mem`
        """
        from .frames import table_images

        images = table_images(lights, materials, tri_mat)
        if images:
            self.verified_tables = self.write_images(images, progress)

    def frame(self, req, camera, lights=None, materials=None, tri_mat=None,
              progress=None) -> np.ndarray:
        """Render one frame on the device's frame unit (docs/frame.md): FRAME, then LINE
        frames until every row has arrived once.

        Parameters
        ----------
        req : FRAME_REQ_DTYPE record
            Size, spp, flags (JITTER, RGB565), seed, counts, ambient, background, offset.
        camera : CAMERA_DTYPE record
        lights, materials, tri_mat : optional
            Tables to write first (:meth:`upload_tables`); left out, the device's are used.
        progress : optional
            Callable ``f(n)`` or object with ``update(n)``, given the new pixels each LINE
            frame brought (total width x height).

        Returns
        -------
        (height, width, 3) uint8
            The sRGB codes, row-major from the top-left pixel; an RGB565 frame widened to
            RGB888 (:func:`rtunit.link.frames.decode_pixels`). Every pixel is the first copy
            that arrived intact, so the image is the same under any link damage.
            :attr:`last_frame` holds the run's figures (:class:`rtunit.link.frames.FrameRun`).

        Raises
        ------
        DeviceError
            One line: the device has no frame unit, refused the frame (OUT_OF_RANGE: beyond
            its ``[frame_caps]``), or went quiet for ``timeout`` seconds.
        """
        from .frames import FrameRun

        if lights is not None or materials is not None or tri_mat is not None:
            self.upload_tables(lights, materials, tri_mat)
        run = FrameRun(self, req, camera, _make_progress(progress))
        try:
            return run.run()
        finally:
            self.last_frame = run.report

    def trace(self, rays, progress=None) -> np.ndarray:
        """Trace rays on the device.

        Parameters
        ----------
        rays : numpy structured array, shape (n,), dtype ``protocol.RAY_DTYPE`` (or any
            structured dtype with the same field names)
        progress : optional
            Callable ``f(n)`` or object with ``update(n)``, given the results each HITS frame
            brought.

        Returns
        -------
        numpy structured array, shape (n,), dtype ``protocol.HIT_DTYPE``
            Result ``i`` belongs to ``rays[i]`` (its ``id`` is ``rays[i]["id"]``). On the wire
            the rays carry their index as id, so caller ids need not be unique.

        Streams RAYS frames while at most ``info.ray_queue`` rays are outstanding and reads
        HITS frames as they arrive. Every ray gets exactly one result, whatever the link
        loses: a RAYS frame the device reports damaged is resent, rays whose results do not
        come back within a few measured latencies are traced again, duplicate results are
        dropped (counted in ``duplicates``) and their credits recovered. RAYS frames and the ray
        window shrink while frames fail (:attr:`frame_sizes`). Raises DeviceError after
        ``timeout`` seconds without a sign of a live device (the device went quiet).
        """
        rays = np.asarray(rays)
        if rays.dtype.names is None or set(rays.dtype.names) != set(P.RAY_DTYPE.names):
            raise TypeError(f"rays must be a structured array with fields {P.RAY_DTYPE.names}")
        rays = rays.reshape(-1)
        n = rays.size
        wire = np.empty(n, P.RAY_DTYPE)
        for name in P.RAY_DTYPE.names:
            wire[name] = rays[name]
        wire["id"] = np.arange(n, dtype=np.uint32)
        hits = np.zeros(n, P.HIT_DTYPE)
        if n == 0:
            return hits
        info = self._info()
        credits = int(info.ray_queue)
        per = int(info.rays_per_frame)
        if credits < 1 or per < 1:
            raise DeviceError(f"device offers {credits} ray credits and {per} rays per frame")
        _TraceRun(self, wire, hits, credits, per, _make_progress(progress)).run()
        hits["id"] = rays["id"]
        if self.prim_map is not None:           # indexed scene: record index -> primitive
            hit = (hits["flags"] & P.HIT_FLAG) != 0
            rec = hits["prim"][hit].astype(np.int64)
            if rec.size and rec.max() >= self.prim_map.size:
                raise DeviceError(f"device hit triangle record {int(rec.max())} of "
                                  f"{self.prim_map.size}")
            hits["prim"][hit] = self.prim_map[rec]
        return hits

    def trace_chunks(self, chunks, progress=None):
        """Trace an iterable of ray arrays one after another; yield each one's results.

        Memory stays bounded by the largest chunk (the host keeps about 75 bytes per ray of
        a chunk in flight), whatever the total: a caller that generates rays chunk by chunk
        (an image row band at a time) and consumes each result before asking for the next
        never holds all rays at once.

        Parameters
        ----------
        chunks : iterable of numpy structured arrays, dtype ``protocol.RAY_DTYPE``
        progress : optional
            As for :meth:`trace`, over all chunks.

        Yields
        ------
        numpy structured array, dtype ``protocol.HIT_DTYPE``, one per chunk, in order.
        """
        for rays in chunks:
            yield self.trace(rays, progress=progress)

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Close the port (idempotent)."""
        try:
            self.port.close()
        except (serial.SerialException, OSError):
            pass

    def __enter__(self) -> "Device":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Device({self.url!r})"


class _TraceRun:
    """One ``Device.trace``: the exactly-once bookkeeping between RAYS sent and HITS received.

    ``copies[i]`` counts the copies of ray i sent and not yet resolved (by a result or by
    being written off as lost); their sum is the host's estimate of the rays the device holds,
    which the credit rule keeps within ``window`` (at most the device's ray queue). A RAYS
    frame is remembered by seq with its ray ids; it is written off (its unanswered rays queued
    to be sent again) when the device reports it damaged or when it is older than a few
    measured result latencies.
    """

    def __init__(self, dev: "Device", wire, hits, credits: int, per: int, tick) -> None:
        self.dev, self.wire, self.hits = dev, wire, hits
        self.credits, self.per, self.tick = credits, per, tick
        n = wire.size
        self.n = n
        self.got = np.zeros(n, bool)
        self.copies = np.zeros(n, np.int32)
        self.sent_at = np.zeros(n)
        self.frames: dict[int, tuple[np.ndarray, float]] = {}
        # RAYS frame length and ray window (rays outstanding: a HITS frame holds no more
        # results than that) follow the link, kept per connection (rtunit.link.adaptive)
        self.rays = dev._sizer("rays", per, step=1)
        self.win = dev._sizer("window", credits, grow_after=1, step=1)
        self.credited: set[int] = set()   # frames fully answered, reported good to ``rays``
        self.redo: deque = deque()
        self.next_new = 0
        self.out = 0
        self.received = 0
        self.lat: deque = deque(maxlen=64)
        self.last_shrink = 0.0
        self.aborted_at = -1.0
        self.last_result = self.started = self.alive = time.monotonic()
        self.answered_upto = -1.0      # latest send time of a ray that has been answered
        self.backoff = 1
        self.why = ""
        # before the first result: four times what a full RAYS frame and its HITS answer take
        # on the link, at the rate INFO's round trip measured - a simulated gate-level netlist
        # carries a few dozen bytes a second, and giving its first frame up earlier (ABORT,
        # then the rays again behind it) queues more than it ever drains
        over = P.HEADER_BYTES + P.CRC_BYTES
        self.first_wait = 4.0 * dev._link_seconds(
            per * (P.RAY_DTYPE.itemsize + P.HIT_DTYPE.itemsize) + 2 * over)

    # -- bookkeeping
    def stale_after(self) -> float:
        if not self.lat:
            return min(self.dev.timeout / 2, max(min(self.dev.timeout / 4, 0.25),
                                                 self.first_wait))
        return min(self.dev.timeout / 2, max(0.15, 4.0 * max(self.lat)))

    def shrink(self, why: str) -> None:
        if why != "results overdue" or not self.why:
            self.why = why
        now = time.monotonic()
        if now - self.last_shrink > self.stale_after() / 4:
            self.win.bad()
            self.last_shrink = now

    def write_off(self, seq: int, failed: bool = True) -> None:
        """Forget RAYS frame ``seq``; its rays without a result are sent again. ``failed``:
        it was lost or damaged (not all its rays were answered), which the RAYS frame-size
        controller hears of."""
        ids, _ = self.frames.pop(seq)
        if failed and not self.got[ids].all():
            self.rays.bad(ids.size)
        live = ids[self.copies[ids] > 0]
        self.copies[live] -= 1
        self.out -= live.size
        lost = ids[~self.got[ids] & (self.copies[ids] == 0)]
        if lost.size:
            self.redo.append(lost)
            self.dev.retried += int(lost.size)

    def take(self, k: int) -> np.ndarray:
        parts, have = [], 0
        while self.redo and have < k:
            r = self.redo.popleft()
            r = r[~self.got[r] & (self.copies[r] == 0)]
            if have + r.size > k:
                self.redo.appendleft(r[k - have:])
                r = r[:k - have]
            parts.append(r)
            have += r.size
        if have < k and self.next_new < self.n:
            m = min(k - have, self.n - self.next_new)
            parts.append(np.arange(self.next_new, self.next_new + m))
            self.next_new += m
        return np.concatenate(parts) if parts else np.zeros(0, np.int64)

    def backlog(self) -> int:
        return sum(int(r.size) for r in self.redo) + (self.n - self.next_new)

    def recover(self, give_up: float) -> None:
        """No result for a while: ABORT, after which the device holds no rays."""
        try:
            self.dev.abort(give_up=give_up)
        except DeviceError:
            return          # the timeout rule reports it
        for q in list(self.frames):
            self.write_off(q)
        self.copies[:] = 0
        self.out = 0
        self.win.bad()

    # -- the loop
    def send(self) -> None:
        size, window = self.rays.size, self.win.size
        batch = max(1, min(size, window // 4))
        while True:
            free = window - self.out
            todo = self.backlog()
            if todo == 0 or free < 1 or (free < min(batch, todo) and self.out > 0):
                return
            ids = self.take(min(size, free))
            if ids.size == 0:
                return
            self.rays.take(ids.size)
            seq = self.dev._seq
            if seq in self.frames:
                self.write_off(seq, failed=False)
            self.credited.discard(seq)
            self.dev._send(P.CMD["RAYS"], self.wire[ids].tobytes())
            self.dev.rays_sent += int(ids.size)
            now = time.monotonic()
            self.frames[seq] = (ids, now)
            self.copies[ids] += 1
            self.sent_at[ids] = now
            self.out += ids.size
            self.dev.max_outstanding = max(self.dev.max_outstanding, self.out)

    def on_hits(self, rpay: bytes) -> bool:
        if len(rpay) % P.HIT_DTYPE.itemsize:
            self.shrink(f"HITS frame of {len(rpay)} bytes is not a whole number of results")
            return False
        h = np.frombuffer(rpay, P.HIT_DTYPE)
        idx = h["id"].astype(np.int64)
        if idx.size == 0:
            return False
        if idx.max() >= self.n or np.unique(idx).size != idx.size:
            self.shrink(f"HITS frame has ids not outstanding (max id {int(idx.max())}, "
                        f"{self.n} rays)")
            return False
        now = time.monotonic()
        self.last_result = self.alive = now
        self.answered_upto = max(self.answered_upto, float(self.sent_at[idx].max()))
        live = self.copies[idx] > 0
        self.copies[idx[live]] -= 1
        self.out -= int(live.sum())
        single = live & (self.copies[idx] == 0)
        if single.any():
            self.lat.append(float(now - self.sent_at[idx[single]].min()))
        new = ~self.got[idx]
        self.dev.duplicates += int((~new).sum())
        fresh = idx[new]
        if fresh.size:
            self.hits[fresh] = h[new]
            self.got[fresh] = True
            self.received += int(fresh.size)
            self.tick(int(fresh.size))
            self.win.good()
            self.backoff = 1
            return True
        return False

    def run(self) -> None:
        dev = self.dev
        hits_cmd, err_cmd = P.RESP["HITS"], P.RESP["ERROR"]
        dev.max_outstanding = 0
        last_scan = 0.0
        while self.received < self.n:
            self.send()
            if not dev._frames:
                dev._pump(0.01)
            while dev._frames:
                rcmd, rseq, rpay = dev._frames.popleft()
                if rcmd == hits_cmd:
                    self.on_hits(rpay)
                elif rcmd == err_cmd:
                    status = rpay[0] if rpay else -1
                    if status in _RETRY_STATUS:      # the device names a damaged frame
                        self.alive = time.monotonic()
                    self.shrink(f"device reported {_status_name(status)} for frame {rseq}")
                    if rseq in self.frames:
                        self.credited.discard(rseq)
                        self.write_off(rseq)
                elif rcmd is None:
                    self.shrink("a frame from the device failed its CRC")
                else:
                    dev._stray(rcmd, rseq, rpay)
            now = time.monotonic()
            if now - last_scan > 0.005:
                last_scan = now
                stale = self.stale_after()
                for q, (ids, _) in self.frames.items():     # RAYS frames fully answered
                    if q not in self.credited and self.got[ids].all():
                        self.credited.add(q)
                        self.rays.good()
                # overdue frames are lost only if rays sent after them were answered (the
                # device got past them); otherwise the device may still hold them
                for q in [q for q, (_, t) in self.frames.items() if t < now - stale]:
                    ids, t = self.frames[q]
                    done = self.got[ids].all()
                    if done or t < self.answered_upto:
                        if not done:
                            self.shrink("results overdue")
                        self.credited.discard(q)
                        # not counted against the RAYS frame size: on a loaded host a late
                        # answer looks the same, and a damaged frame is named by an ERROR
                        self.write_off(q, failed=False)
                # nothing at all comes back: ABORT, then the device holds no rays (backing
                # off, so that a ray slower than the estimate still finishes eventually, but
                # never beyond half of --timeout: a live device is asked again in time)
                quiet = now - max(self.last_result, self.aborted_at)
                if self.out > 0 and quiet > min(stale * self.backoff, dev.timeout / 2):
                    self.shrink("results overdue")
                    self.credited.clear()
                    self.recover(self.alive + dev.timeout)
                    self.aborted_at = time.monotonic()
                    self.backoff = min(64, self.backoff * 2)
            # --timeout: time without any sign of a live device (a HITS frame of this trace,
            # new results or not, or an ERROR naming a damaged frame), not without a new
            # result; answers to ABORT do not count (a device whose core never answers rays
            # must not keep a trace waiting forever)
            if self.received < self.n and time.monotonic() - self.alive > dev.timeout:
                raise DeviceError(f"trace: {dev.url} went quiet: no results and no answer "
                                  f"naming a damaged frame for --timeout {dev.timeout:g} s; "
                                  f"{self.received}/{self.n} "
                                  "results arrived"
                                  + (f" (last problem: {self.why})" if self.why else ""))

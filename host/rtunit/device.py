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

Error handling: every failure raises :class:`DeviceError` (or :class:`SceneTooBig`) with a
one-line message. INFO, WRITE, SCENE and STATS are idempotent and are retried (up to
``retries`` times) when the device reports the frame damaged (BAD_CRC, TOO_LONG), when the
answer fails its CRC, or when no answer comes within ``timeout``; after a timeout the link is
resynchronised first (a frame's worth of zero bytes completes any frame the device's parser is
stuck in). RAYS are not retried: an ERROR frame or a stall during ``trace`` raises.
"""

from __future__ import annotations

import dataclasses
import select
import time
from collections import deque

import numpy as np
import serial

from . import protocol as P

__all__ = ["Device", "DeviceError", "SceneTooBig", "DeviceInfo"]

_RESP_OF = {cmd: P.RESP[name] for name, cmd in P.CMD.items() if name in P.RESP}
_CMD_NAME = {v: k for k, v in P.CMD.items()}
_RETRY_STATUS = (P.STATUS["BAD_CRC"], P.STATUS["TOO_LONG"])
_RESYNC_BYTES = P.HEADER_BYTES + P.MAX_PAYLOAD + P.CRC_BYTES
_MEM_NAME = {v: k.lower() for k, v in P.MEM.items()}


class DeviceError(RuntimeError):
    """The device refused a command, reported an error, or stopped answering."""


class SceneTooBig(DeviceError):
    """The scene does not fit the device's node or triangle memory."""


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


class Device:
    """A connected rtunit device (board or simulator).

    Parameters
    ----------
    url : str
        Anything ``serial.serial_for_url`` opens: ``/dev/ttyUSB1``, ``socket://127.0.0.1:PORT``.
    baud : int
        Line rate for a real serial port (ignored by ``socket://``).
    timeout : float
        Seconds to wait for an answer, and during ``trace`` the longest stretch without a
        single result before giving up.
    retries : int
        Extra attempts for a damaged or unanswered INFO/WRITE/SCENE/STATS frame.
    write_window : int
        WRITE frames kept in flight before waiting for answers (hides the link's turnaround).

    Attributes
    ----------
    last_info : DeviceInfo or None
        The most recent INFO answer (``upload`` and ``trace`` query INFO once if None).
    bad_frames : int
        Frames from the device that failed their CRC.
    stray_frames : int
        Well-formed frames that answered nothing pending (late answers after a retry).
    retried : int
        Frames sent again after a damaged or missing answer.
    max_outstanding : int
        The largest number of rays outstanding during the last ``trace``.
    """

    def __init__(self, url: str, baud: int = 3_000_000, timeout: float = 5.0, *,
                 retries: int = 3, write_window: int = 4) -> None:
        self.url = url
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.write_window = max(1, int(write_window))
        try:
            self.port = serial.serial_for_url(url, baudrate=baud, timeout=timeout)
        except (serial.SerialException, OSError, ValueError) as e:
            raise DeviceError(f"cannot open {url}: {e}") from None
        self._seq = 0
        self._dec = P.FrameDecoder()
        self._frames: deque = deque()
        self.last_info = None
        self.bad_frames = 0
        self.stray_frames = 0
        self.retried = 0
        self.max_outstanding = 0
        try:
            self.port.reset_input_buffer()
        except (serial.SerialException, OSError):
            pass

    # ------------------------------------------------------------------ link layer
    def _send(self, cmd: int, payload: bytes = b"") -> int:
        seq = self._seq
        self._seq = (seq + 1) & 0xFF
        try:
            self.port.write(P.encode_frame(cmd, seq, payload))
        except (serial.SerialException, OSError) as e:
            raise DeviceError(f"write to {self.url} failed: {e}") from None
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
            raise DeviceError(f"read from {self.url} failed: {e}") from None
        if not data:
            return False
        for cmd, seq, payload, ok in self._dec.feed(data):
            if ok:
                self._frames.append((cmd, seq, payload))
            else:
                self.bad_frames += 1
                self._frames.append((None, seq, payload))  # marker: a frame was damaged
        return True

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
        """Complete any frame the device's parser is stuck in, then drop what comes back."""
        try:
            self.port.write(bytes(_RESYNC_BYTES))
        except (serial.SerialException, OSError) as e:
            raise DeviceError(f"write to {self.url} failed: {e}") from None

    def _transact(self, cmd: int, payload: bytes = b"") -> bytes:
        """Send an idempotent command and return its answer's payload (with retries)."""
        name = _CMD_NAME.get(cmd, hex(cmd))
        want = _RESP_OF[cmd]
        why = ""
        for attempt in range(self.retries + 1):
            if attempt:
                self.retried += 1
            seq = self._send(cmd, payload)
            deadline = time.monotonic() + self.timeout
            while True:
                f = self._next_frame(deadline)
                if f is None:
                    why = f"no answer within {self.timeout:g} s"
                    self.resync()
                    break
                rcmd, rseq, rpay = f
                if rcmd is None:
                    why = "answer failed its CRC"
                    continue  # wait out the deadline: it may have been ours
                if rseq != seq or rcmd not in (want, P.RESP["ERROR"]):
                    self.stray_frames += 1
                    continue
                if rcmd == want:
                    return rpay
                status = rpay[0] if rpay else -1
                if status in _RETRY_STATUS:
                    why = f"device reported {_status_name(status)}"
                    break
                raise DeviceError(f"{name} refused by device: {_status_name(status)}")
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

        Frames hold at most MAX_PAYLOAD bytes; up to ``write_window`` are in flight at once.
        Each is answered with a status; BAD_CRC/TOO_LONG or a missing answer resends it (up to
        ``retries`` times), any other non-OK status raises DeviceError.
        """
        if isinstance(mem, str):
            try:
                mem = P.MEM[mem.upper()]
            except KeyError:
                raise ValueError(f"unknown memory {mem!r}; choose from "
                                 f"{', '.join(k.lower() for k in P.MEM)}") from None
        mem = int(mem)
        arr = np.asarray(words)
        if arr.size and (arr.dtype.kind not in "ui" or arr.min() < 0 or arr.max() > 0xFFFFFFFF):
            raise ValueError("words must be integers in 0..2**32-1")
        w = np.ascontiguousarray(arr.reshape(-1), dtype="<u4")
        tick = _make_progress(progress)
        max_pl = min(int(self.last_info.max_payload), P.MAX_PAYLOAD) if self.last_info else P.MAX_PAYLOAD
        per = (max_pl - P.WRITE_HDR_DTYPE.itemsize) // 4
        chunks = [(addr + i, w[i:i + per]) for i in range(0, w.size, per)]
        todo = deque(range(len(chunks)))
        tries = [0] * len(chunks)
        pending: dict[int, tuple[int, float]] = {}   # seq -> (chunk, deadline)
        hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
        hdr["mem"] = mem
        memname = _MEM_NAME.get(mem, str(mem))

        def again(i: int, why: str) -> None:
            tries[i] += 1
            if tries[i] > self.retries:
                a, c = chunks[i]
                raise DeviceError(f"WRITE {memname}[{a}..{a + c.size - 1}] failed after "
                                  f"{self.retries + 1} attempts: {why}")
            self.retried += 1
            todo.appendleft(i)

        while todo or pending:
            while todo and len(pending) < self.write_window:
                i = todo.popleft()
                a, c = chunks[i]
                hdr["addr"] = a
                seq = self._send(P.CMD["WRITE"], hdr.tobytes() + c.tobytes())
                pending[seq] = (i, time.monotonic() + self.timeout)
            f = self._next_frame(min(d for _, d in pending.values()))
            if f is None:   # oldest timed out: resync and resend everything in flight
                self.resync()
                for i, _ in sorted(pending.values(), reverse=True):
                    again(i, f"no answer within {self.timeout:g} s")
                pending.clear()
                continue
            rcmd, rseq, rpay = f
            if rcmd is None:
                continue    # damaged answer; its chunk times out and is resent
            if rseq not in pending or rcmd not in (P.RESP["WRITE"], P.RESP["ERROR"]):
                self.stray_frames += 1
                continue
            i, _ = pending.pop(rseq)
            status = rpay[0] if rpay else P.STATUS["OK"]
            if status == P.STATUS["OK"] and rcmd == P.RESP["WRITE"]:
                tick(int(chunks[i][1].size))
            elif status in _RETRY_STATUS:
                again(i, f"device reported {_status_name(status)}")
            else:
                a, c = chunks[i]
                raise DeviceError(f"WRITE {memname}[{a}..{a + c.size - 1}] refused by device: "
                                  f"{_status_name(status)}")

    def upload(self, node_words, tri_words, n_records: int, n_tris: int, progress=None) -> None:
        """Check capacity, write node and triangle memory, then declare the scene (SCENE).

        Parameters
        ----------
        node_words : array_like of uint32, shape (n_records * NODE_WORDS,) or (n_records, 14),
            or (QHEADER_WORDS + n_records * QNODE_WORDS,) for a quantized (q16) device
        tri_words : array_like of uint32, shape (n_tris * TRI_WORDS,) or (n_tris, 13)
        n_records, n_tris : int
            Node records and triangle records in the scene.
        progress : optional
            Callable ``f(n)`` or object with ``update(n)``; total = all words written.

        Raises
        ------
        SceneTooBig
            Before writing anything, if the scene exceeds the device's capacity (or if the
            device answers SCENE with TOO_BIG).
        """
        nodes = np.asarray(node_words).reshape(-1)
        tris = np.asarray(tri_words).reshape(-1)
        n_records, n_tris = int(n_records), int(n_tris)
        layouts = (n_records * P.NODE_WORDS,                          # float boxes
                   P.QHEADER_WORDS + n_records * P.QNODE_WORDS)       # quantized (q16)
        if nodes.size not in layouts:
            raise ValueError(f"{nodes.size} node words for {n_records} records "
                             f"(expected {layouts[0]}, or {layouts[1]} quantized)")
        if tris.size != n_tris * P.TRI_WORDS:
            raise ValueError(f"{tris.size} triangle words for {n_tris} triangles "
                             f"(expected {n_tris * P.TRI_WORDS})")
        info = self._info()
        too_big = SceneTooBig(f"scene needs {n_tris} triangles / {n_records} nodes; device holds "
                              f"{info.tri_capacity} triangles / {info.node_capacity} nodes")
        if n_tris > info.tri_capacity or n_records > info.node_capacity:
            raise too_big
        self.write_mem(P.MEM["NODE"], 0, nodes, progress)
        self.write_mem(P.MEM["TRI"], 0, tris, progress)
        self.declare_scene(n_records, n_tris)

    def declare_scene(self, n_records: int, n_tris: int) -> None:
        """Send SCENE: the first ``n_records`` node and ``n_tris`` triangle records are the scene.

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
        pay = self._transact(P.CMD["SCENE"], rec.tobytes())
        status = pay[0] if pay else P.STATUS["OK"]
        if status == P.STATUS["TOO_BIG"]:
            info = self.last_info
            cap = (f" (INFO said it holds {info.tri_capacity} triangles / "
                   f"{info.node_capacity} nodes)" if info is not None else "")
            raise SceneTooBig(f"scene needs {n_tris} triangles / {n_records} nodes; the device "
                              f"answered TOO_BIG{cap}")
        if status != P.STATUS["OK"]:
            raise DeviceError(f"SCENE refused by device: {_status_name(status)}")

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
        HITS frames as they arrive. Raises DeviceError on an ERROR frame, a damaged or
        inconsistent HITS frame, or ``timeout`` seconds without any result.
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
        # Do not send tiny frames the moment one credit frees up: wait for a quarter queue.
        batch = max(1, min(per, credits // 4))
        raw = wire.tobytes()
        rb = P.RAY_DTYPE.itemsize
        tick = _make_progress(progress)
        got = np.zeros(n, dtype=bool)
        sent = received = 0
        self.max_outstanding = 0
        last = time.monotonic()
        hits_cmd, err_cmd = P.RESP["HITS"], P.RESP["ERROR"]
        while received < n:
            free = credits - (sent - received)
            while sent < n and free >= min(batch, n - sent):
                k = min(per, n - sent, free)
                self._send(P.CMD["RAYS"], raw[sent * rb:(sent + k) * rb])
                sent += k
                free -= k
            self.max_outstanding = max(self.max_outstanding, sent - received)
            if not self._frames:
                self._pump(0.05)
            while self._frames:
                rcmd, rseq, rpay = self._frames.popleft()
                if rcmd == hits_cmd:
                    if len(rpay) % P.HIT_DTYPE.itemsize:
                        raise DeviceError(f"HITS frame of {len(rpay)} bytes is not a whole number "
                                          f"of results; {received}/{n} results arrived")
                    h = np.frombuffer(rpay, P.HIT_DTYPE)
                    idx = h["id"].astype(np.int64)
                    if idx.size and (idx.max() >= sent or got[idx].any()
                                     or np.unique(idx).size != idx.size):
                        raise DeviceError(f"HITS frame has ids not outstanding (max id "
                                          f"{int(idx.max())}, {sent} rays sent); "
                                          f"{received}/{n} results arrived")
                    hits[idx] = h
                    got[idx] = True
                    received += idx.size
                    last = time.monotonic()
                    if idx.size:
                        tick(int(idx.size))
                elif rcmd == err_cmd:
                    status = rpay[0] if rpay else -1
                    raise DeviceError(f"device reported {_status_name(status)} for frame "
                                      f"{rseq} during trace; {received}/{n} results arrived")
                elif rcmd is None:
                    raise DeviceError(f"a frame from the device failed its CRC during trace; "
                                      f"{received}/{n} results arrived")
                else:
                    self.stray_frames += 1
            if received < n and time.monotonic() - last > self.timeout:
                raise DeviceError(f"trace stalled: no result for {self.timeout:g} s; "
                                  f"{received}/{n} results arrived, {sent} rays sent")
        hits["id"] = rays["id"]
        return hits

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

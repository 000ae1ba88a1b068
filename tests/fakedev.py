"""A pure-Python fake rtunit device on a TCP socket, for testing the host without Verilator.

It speaks the device's side of the protocol (fw/protocol.toml) on ``socket://127.0.0.1:PORT``
from a background thread, one client at a time, keeping its state across reconnects like a
board. Rays are traced by a pluggable ``trace_fn(ray_records) -> hit_records`` (numpy
RAY_DTYPE in, HIT_DTYPE out; default :func:`miss_all`); to trace against the uploaded scene,
close over the fake: ``fake.trace_fn = lambda r: golden.trace(*fake.scene()[:2], r, fmt)``.

What it checks and records (for tests):

- frame parsing like the RTL's frame_rx: hunt for SYNC; a LEN above ``max_payload`` is
  answered ``ERROR [TOO_LONG]``; a CRC mismatch ``ERROR [BAD_CRC]`` (either way the bytes
  after the sync byte are scanned again, as frame_rx does); a wrong length for the
  command ``ERROR [BAD_LENGTH]``; an unknown command ``ERROR [UNKNOWN_CMD]`` (each echoing seq);
- WRITE outside the memory -> ``[OUT_OF_RANGE]``; SCENE beyond capacity -> ``[TOO_BIG]``
  (WRITE and SCENE answers carry ``[status u8]``);
- ray credits: ``outstanding`` = rays accepted minus results sent; ``max_outstanding`` is the
  largest value seen and ``credit_violations`` counts RAYS frames that pushed it above
  ``ray_queue`` (the real queue would have lost bytes);
- ``frames`` counts good frames per command name; ``errors`` lists ``(status, seq)`` sent;
  ``max_payload_seen`` is the longest good payload received.

Faults (``inject``): corrupt or drop one byte of the next frame(s) of a command, on the way in
("rx": as line noise to the device) or out ("tx": noise to the host), or answer the next frame
of a command with an ERROR frame. ``link_faults`` damages the byte streams themselves, both
ways, seeded, as the simulated board's ``--link-faults`` does (drop, flip, dup, garbage per
byte; :func:`rtunit.link.simulator.link_fault_spec`); ``injected`` counts what it put in.

The frame unit (``frame_unit=True``, the default): FRAME, LINE and FSTATS and the tables MEM
LIGHT/MAT/TMAT (docs/protocol.md "Frames on the chip"). A FRAME is rendered by the golden model
(:func:`rtunit.model.frame.render_frame` on the declared scene and tables) and its rows are
written into the line buffer's model (:class:`rtunit.link.linebuf.LineBuffer`, window
``frame_caps["line_window"]``) as the window admits them, one row every ``row_latency``
seconds; the buffer answers LINE requests and sends the LINE frames. ``frame_caps`` overrides
``[frame_caps]`` (a FRAME beyond them is answered OUT_OF_RANGE). Without the unit the three
commands are answered UNKNOWN_CMD and the tables are not there (WRITE OUT_OF_RANGE).
"""

from __future__ import annotations

import collections
import select
import socket
import threading
import time

import numpy as np

from rtunit import protocol as P
from rtunit.link.linebuf import LineBuffer

__all__ = ["FakeDevice", "miss_all", "default_info", "ByteFaults"]

_ST = P.STATUS
_CMD_NAME = {v: k for k, v in P.CMD.items()}
_FRAME_CMD_NAME = {v: k for k, v in P.FRAME_CMD.items()}
_RESP_NAME = {v: k for k, v in P.RESP.items()}
INF_BITS = 0x7F800000


def miss_all(rays: np.ndarray) -> np.ndarray:
    """Default trace function: every ray misses (t = +inf, prim = 0xFFFFFFFF, 1 node visit)."""
    hits = np.zeros(len(rays), P.HIT_DTYPE)
    hits["id"] = rays["id"]
    hits["t"] = INF_BITS
    hits["prim"] = 0xFFFFFFFF
    hits["nodes"] = 1
    return hits


def default_info(**overrides) -> dict:
    """INFO fields of the fake (ints, ``name`` a str); keyword arguments override them."""
    info = dict(version=P.VERSION, exp_w=8, man_w=23, intersector=P.INTERSECTOR["mt"],
                stack_depth=32, node_capacity=2000, tri_capacity=2700, clock_hz=12_000_000,
                baud=3_000_000, ray_queue=32, hit_queue=32, max_payload=P.MAX_PAYLOAD,
                name="fake", vtx_capacity=0, tri_layout=P.TRI_LAYOUT["records"])
    unknown = set(overrides) - set(info)
    if unknown:
        raise ValueError(f"unknown INFO fields {sorted(unknown)}; known: {sorted(info)}")
    info.update(overrides)
    return info


class ByteFaults:
    """Seeded damage of one direction's byte stream, per byte as sim/sim_main.cpp decides it:
    drop (lost), garbage (1..16 random bytes inserted before it), flip (one random bit
    inverted), dup (delivered twice). ``counts`` holds what was put in."""

    KINDS = ("drop", "flip", "dup", "garbage")

    def __init__(self, spec: dict, stream: int) -> None:
        self.p = {k: float(spec.get(k, 0.0)) for k in self.KINDS}
        self.rng = np.random.default_rng([int(spec.get("seed", 1)), stream])
        self.counts = dict.fromkeys(self.KINDS + ("bytes",), 0)

    def active(self) -> bool:
        return any(self.p.values())

    def apply(self, data: bytes) -> bytes:
        if not self.active() or not data:
            return bytes(data)
        n = len(data)
        self.counts["bytes"] += n
        r = self.rng.random((n, 4))
        out = bytearray()
        for i, b in enumerate(data):
            drop, garbage, flip, dup = r[i] < (self.p["drop"], self.p["garbage"],
                                                self.p["flip"], self.p["dup"])
            if drop:
                self.counts["drop"] += 1
                continue
            if garbage:
                self.counts["garbage"] += 1
                out += self.rng.integers(0, 256, int(self.rng.integers(1, 17)),
                                         dtype=np.uint8).tobytes()
            if flip:
                self.counts["flip"] += 1
                b ^= 1 << int(self.rng.integers(0, 8))
            out.append(b)
            if dup:
                self.counts["dup"] += 1
                out.append(b)
        return bytes(out)


def _parse_faults(link_faults) -> dict:
    from rtunit.link.simulator import link_fault_spec

    spec = link_fault_spec(link_faults)
    out = {}
    for part in filter(None, spec.split(",")):
        k, v = part.split("=", 1)
        out[k] = float(v)
    if set(out) - set(ByteFaults.KINDS) - {"seed"}:
        raise ValueError(f"the fake device damages bytes with {ByteFaults.KINDS} only, "
                         f"not {sorted(set(out) - set(ByteFaults.KINDS) - {'seed'})}")
    return out


class FakeDevice:
    """A fake device serving the rtunit protocol on 127.0.0.1 (context manager).

    Parameters
    ----------
    info : dict, optional
        INFO overrides (see :func:`default_info`), e.g. ``{"ray_queue": 8}``.
    trace_fn : callable, optional
        ``trace_fn(rays: RAY_DTYPE array) -> HIT_DTYPE array`` of the same length, results
        carrying the rays' ids. Default :func:`miss_all`.
    ray_latency : float
        Seconds between a ray's arrival and its result (so rays pile up to the credit limit).
    shuffle : bool
        Send each batch of results in random order, in HITS frames of random sizes.
    seed : int
        Seed for ``shuffle``.
    slow_tx : float
        Seconds between the 16-byte pieces of every frame sent (0: at once): a device whose
        answer trickles in, as a gate-level simulation's does (tests/system/test_postsynth.py).
    frame_unit : bool
        The device has the frame unit (FRAME, LINE, FSTATS, MEM LIGHT/MAT/TMAT).
    frame_caps : dict, optional
        ``[frame_caps]`` overrides (``max_width``, ``line_window``, ...).
    row_latency : float
        Seconds the frame unit takes per row (rows are written into the line buffer one at a
        time as the window admits them).
    link_faults : str or dict, optional
        Byte damage in both directions (``"drop=1e-3,flip=1e-3,seed=5"``; drop, flip, dup,
        garbage, seed).

    Attributes
    ----------
    url : str
        ``socket://127.0.0.1:PORT`` (after ``start()``).
    node_mem, tri_mem, vtx_mem : numpy.ndarray of uint32
        Scene memories, ``node_capacity * NODE_WORDS`` and ``tri_capacity * TRI_WORDS`` words
        (INFO ``tri_layout`` indexed: ``tri_capacity * TRI_IWORDS``, and the vertex memory of
        ``vtx_capacity * VTX_WORDS`` words; empty otherwise).
    scene_nodes, scene_tris : int
        What the last accepted SCENE declared.
    light_mem, mat_mem, tmat_mem : numpy.ndarray of uint32
        The frame unit's tables (``max_lights``, ``max_materials`` records; a byte per
        triangle record).
    linebuf : rtunit.link.linebuf.LineBuffer
        The line buffer's model (its counters are FSTATS').
    last_frame : rtunit.model.frame.FrameResult or None
        The last frame rendered.
    injected : dict
        ``{"rx": counts, "tx": counts}`` of the byte damage ``link_faults`` put in.
    """

    def _mems(self) -> dict:
        mems = {P.MEM["NODE"]: self.node_mem, P.MEM["TRI"]: self.tri_mem}
        if self.vtx_mem.size:                       # indexed triangles: the vertex memory
            mems[P.MEM["VTX"]] = self.vtx_mem
        if self.frame_unit:
            mems.update({P.FRAME_MEM["LIGHT"]: self.light_mem, P.FRAME_MEM["MAT"]: self.mat_mem,
                         P.FRAME_MEM["TMAT"]: self.tmat_mem})
        return mems

    def __init__(self, info: dict | None = None, trace_fn=None, *, ray_latency: float = 0.0,
                 shuffle: bool = False, seed: int = 0, slow_tx: float = 0.0,
                 frame_unit: bool = True, frame_caps: dict | None = None,
                 row_latency: float = 0.0, link_faults=None) -> None:
        self.info = default_info(**(info or {}))
        self.frame_unit = bool(frame_unit)
        unknown = set(frame_caps or {}) - set(P.FRAME_CAPS)
        if unknown:
            raise ValueError(f"unknown frame_caps {sorted(unknown)}")
        self.frame_caps = {**P.FRAME_CAPS, **(frame_caps or {})}
        self.row_latency = float(row_latency)
        spec = _parse_faults(link_faults)
        self._faults_rx, self._faults_tx = ByteFaults(spec, 0), ByteFaults(spec, 1)
        fc = self.frame_caps
        self.light_mem = np.zeros(fc["max_lights"] * P.LIGHT_WORDS, np.uint32)
        self.mat_mem = np.zeros(fc["max_materials"] * P.MAT_WORDS, np.uint32)
        self.tmat_mem = np.zeros(-(-self.info["tri_capacity"] // 4), np.uint32)
        self.linebuf = LineBuffer(fc["line_window"], fc["max_width"],
                                  int(self.info["max_payload"]))
        self.fcounters = {"primary_rays": 0, "shadow_rays": 0}
        self.last_frame = None
        self._codes = None                 # the frame being sent: (H, W, 3) codes
        self._next_row = 0                 # the next row the frame unit writes
        self._row_due = 0.0
        self.slow_tx = float(slow_tx)
        self.trace_fn = trace_fn or miss_all
        self.ray_latency = float(ray_latency)
        self.shuffle = shuffle
        self._rng = np.random.default_rng(seed)
        self.node_mem = np.zeros(self.info["node_capacity"] * P.NODE_WORDS, np.uint32)
        indexed = self.info["tri_layout"] == P.TRI_LAYOUT["indexed"]
        self.tri_mem = np.zeros(self.info["tri_capacity"]
                                * (P.TRI_IWORDS if indexed else P.TRI_WORDS), np.uint32)
        self.vtx_mem = np.zeros(self.info["vtx_capacity"] * P.VTX_WORDS, np.uint32)
        self.scene_nodes = 0
        self.scene_tris = 0
        self.outstanding = 0
        self.max_outstanding = 0
        self.credit_violations = 0
        self.frames: collections.Counter = collections.Counter()
        self.errors: list[tuple[int, int]] = []
        self.connections = 0
        self.max_payload_seen = 0
        self.counters = {n: 0 for n in P.STATS_DTYPE.names}
        self._t_clear = time.monotonic()
        self._faults: list[dict] = []
        self._lock = threading.Lock()
        self._rx = bytearray()
        self._queue: collections.deque = collections.deque()   # (due time, RAY record bytes)
        self._client: socket.socket | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._listen: socket.socket | None = None
        self.url: str | None = None
        self.thread_error: BaseException | None = None

    # ------------------------------------------------------------------ control
    def start(self) -> "FakeDevice":
        """Bind 127.0.0.1 on a free port and serve from a daemon thread."""
        self._listen = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listen.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._listen.bind(("127.0.0.1", 0))
        self._listen.listen(4)
        self.url = f"socket://127.0.0.1:{self._listen.getsockname()[1]}"
        self._thread = threading.Thread(target=self._serve, name="fakedev", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the sockets; re-raises an error from the server thread."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5)
            self._thread = None
        for s in (self._client, self._listen):
            if s is not None:
                s.close()
        self._client = self._listen = None
        if self.thread_error is not None:
            raise RuntimeError(f"fake device thread failed: {self.thread_error!r}")

    def __enter__(self) -> "FakeDevice":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def scene(self):
        """``(node_words, tri_words, n_nodes, n_tris)`` of the declared scene (views)."""
        return (self.node_mem[:self.scene_nodes * P.NODE_WORDS],
                self.tri_mem[:self.scene_tris * P.TRI_WORDS], self.scene_nodes, self.scene_tris)

    @property
    def injected(self) -> dict:
        return {"rx": dict(self._faults_rx.counts), "tx": dict(self._faults_tx.counts)}

    def inject(self, kind: str, cmd: str, direction: str = "rx", count: int = 1,
               status: str = "BAD_CRC", match=None) -> None:
        """Arm a fault for the next ``count`` frames whose command is ``cmd``.

        Parameters
        ----------
        kind : {"corrupt", "drop", "error"}
            "corrupt" flips the bits of one payload byte (the CRC byte for an empty payload);
            "drop" removes one byte; "error" answers with ``ERROR [status]`` instead of
            executing the command (``direction`` must be "rx").
        cmd : str
            Command name ("INFO", "WRITE", "SCENE", "RAYS", "STATS"); for direction "tx" the
            answer of that name ("HITS" for RAYS results).
        direction : {"rx", "tx"}
            Host-to-device ("rx") or device-to-host ("tx").
        match : callable, optional
            ``match(payload) -> bool``: only frames it accepts are damaged (and counted).
        """
        if kind not in ("corrupt", "drop", "error"):
            raise ValueError(f"unknown fault kind {kind!r}")
        if direction not in ("rx", "tx") or (kind == "error" and direction != "rx"):
            raise ValueError(f"bad fault direction {direction!r} for {kind!r}")
        table = ({**P.CMD, **P.FRAME_CMD} if direction == "rx" else {**P.RESP, **P.FRAME_RESP})
        if cmd not in table:
            raise ValueError(f"unknown {'command' if direction == 'rx' else 'answer'} {cmd!r}")
        with self._lock:
            self._faults.append(dict(kind=kind, code=table[cmd], direction=direction,
                                     left=int(count), status=_ST[status], match=match))

    def _take_fault(self, direction: str, code: int, payload: bytes = b""):
        with self._lock:
            for f in self._faults:
                if (f["direction"] == direction and f["code"] == code and f["left"] > 0
                        and (f["match"] is None or f["match"](bytes(payload)))):
                    f["left"] -= 1
                    if f["left"] == 0:
                        self._faults.remove(f)
                    return f
        return None

    # ------------------------------------------------------------------ server thread
    def _serve(self) -> None:
        try:
            while not self._stop.is_set():
                if self._client is None:
                    r, _, _ = select.select([self._listen], [], [], 0.02)
                    if r:
                        self._client, _ = self._listen.accept()
                        self._client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                        self.connections += 1
                    self._run_rays()
                    self._run_frame(write=True)
                    continue
                timeout = 0.02
                if self._queue:
                    timeout = min(timeout, max(0.0, self._queue[0][0] - time.monotonic()))
                r, _, _ = select.select([self._client], [], [], timeout)
                if r:
                    try:
                        data = self._client.recv(65536)
                    except OSError:
                        data = b""
                    if not data:
                        self._client.close()
                        self._client = None
                        continue
                    self._rx += self._faults_rx.apply(data)
                    self._parse()
                self._run_rays()
                # rows are rendered only while no command waits: a LINE request that arrived
                # while a FRAME was being rendered is handled before the rows it overtook
                self._run_frame(write=not r)
        except BaseException as e:  # surfaced by stop()
            self.thread_error = e

    def _send(self, code: int, seq: int, payload: bytes = b"") -> None:
        frame = bytearray(P.encode_frame(code, seq, payload))
        f = self._take_fault("tx", code, payload)
        if f is not None:
            pos = P.HEADER_BYTES if payload else len(frame) - 1
            if f["kind"] == "corrupt":
                frame[pos] ^= 0xFF
            else:
                del frame[pos]
        frame = self._faults_tx.apply(frame)
        if self._client is None:
            return   # like a TX pin with nobody listening
        try:
            step = 16 if self.slow_tx > 0 else len(frame)
            for i in range(0, len(frame), step):
                if i:
                    time.sleep(self.slow_tx)
                self._client.sendall(bytes(frame[i:i + step]))
        except OSError:
            pass

    def _error(self, status: int, seq: int) -> None:
        self.errors.append((status, seq))
        self._send(P.RESP["ERROR"], seq, bytes([status]))

    def _parse(self) -> None:
        buf = self._rx
        max_pl = int(self.info["max_payload"])
        while True:
            i = buf.find(bytes([P.SYNC]))
            if i < 0:
                buf.clear()
                return
            del buf[:i]
            if len(buf) < P.HEADER_BYTES:
                return
            cmd, seq = buf[1], buf[2]
            n = buf[3] | (buf[4] << 8)
            if n > max_pl:
                self._error(_ST["TOO_LONG"], seq)
                del buf[:1]
                continue
            total = P.HEADER_BYTES + n + P.CRC_BYTES
            if len(buf) < total:
                return
            known = cmd in _CMD_NAME or (self.frame_unit and cmd in _FRAME_CMD_NAME)
            f = (self._take_fault("rx", cmd, buf[P.HEADER_BYTES:total - P.CRC_BYTES])
                 if known else None)
            if f is not None and f["kind"] in ("corrupt", "drop"):
                pos = P.HEADER_BYTES if n else total - 1
                if f["kind"] == "corrupt":
                    buf[pos] ^= 0xFF
                else:
                    del buf[pos]
                    continue   # the frame is now one byte short: wait for more
            body = bytes(buf[1:P.HEADER_BYTES + n])
            crc = int.from_bytes(buf[total - P.CRC_BYTES:total], "little")
            if P.crc32(body) != crc:    # like frame_rx: rescan from the byte after the sync
                del buf[:1]
                self._error(_ST["BAD_CRC"], seq)
                continue
            del buf[:total]
            self.max_payload_seen = max(self.max_payload_seen, n)
            if f is not None:   # kind "error"
                self._error(f["status"], seq)
                continue
            self._execute(cmd, seq, body[4:])

    def _execute(self, cmd: int, seq: int, pay: bytes) -> None:
        if self.frame_unit and cmd in _FRAME_CMD_NAME:
            return self._execute_frame(_FRAME_CMD_NAME[cmd], seq, pay)
        name = _CMD_NAME.get(cmd)
        if name is None:
            self._error(_ST["UNKNOWN_CMD"], seq)
            return
        n = len(pay)
        if name == "INFO":
            if n:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            rec = np.zeros(1, P.INFO_DTYPE)
            for k, v in self.info.items():
                if k == "name":
                    rec["name"][0] = np.frombuffer(v.encode("ascii")[:16].ljust(16, b"\0"), np.uint8)
                else:
                    rec[k] = v
            self._send(P.RESP["INFO"], seq, rec.tobytes())
        elif name == "WRITE":
            hb = P.WRITE_HDR_DTYPE.itemsize
            if n <= hb or (n - hb) % 4:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            hdr = np.frombuffer(pay[:hb], P.WRITE_HDR_DTYPE)[0]
            words = np.frombuffer(pay[hb:], "<u4")
            mems = self._mems()
            mem = mems.get(int(hdr["mem"]))
            addr = int(hdr["addr"])
            if mem is None or addr + words.size > mem.size:
                status = _ST["OUT_OF_RANGE"]
            else:
                mem[addr:addr + words.size] = words
                status = _ST["OK"]
            self._send(P.RESP["WRITE"], seq, bytes([status]))
        elif name == "SCENE":
            if n != P.SCENE_DTYPE.itemsize:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            rec = np.frombuffer(pay, P.SCENE_DTYPE)[0]
            nodes, tris = int(rec["nodes"]), int(rec["tris"])
            if (nodes > self.info["node_capacity"] or tris > self.info["tri_capacity"]
                    or int(rec["vtx"]) > self.info["vtx_capacity"]):
                status = _ST["TOO_BIG"]
            else:
                self.scene_nodes, self.scene_tris = nodes, tris
                status = _ST["OK"]
            self._send(P.RESP["SCENE"], seq, bytes([status]))
        elif name == "RAYS":
            rb = P.RAY_DTYPE.itemsize
            if n == 0 or n % rb:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            k = n // rb
            self.outstanding += k
            self.counters["rays_in"] += k
            if self.outstanding > self.info["ray_queue"]:
                self.credit_violations += 1
            self.max_outstanding = max(self.max_outstanding, self.outstanding)
            due = time.monotonic() + self.ray_latency
            self._queue.append((due, pay))
        elif name == "STATS":
            if n != 1:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            rec = np.zeros(1, P.STATS_DTYPE)
            self.counters["cycles"] = int((time.monotonic() - self._t_clear)
                                          * self.info["clock_hz"])
            for k, v in self.counters.items():
                rec[k] = v & 0xFFFFFFFF
            self._send(P.RESP["STATS"], seq, rec.tobytes())
            if pay[0]:
                self.counters = {k: 0 for k in self.counters}
                self._t_clear = time.monotonic()
        elif name == "ABORT":
            if n:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            self.outstanding -= sum(len(p) // P.RAY_DTYPE.itemsize for _, p in self._queue)
            self._queue.clear()
            self.linebuf.abort()
            self._codes = None
            self._send(P.RESP["ABORT"], seq, bytes([_ST["OK"]]))
        elif name == "MEMCRC":
            if n != P.MEMCRC_DTYPE.itemsize:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            rec = np.frombuffer(pay, P.MEMCRC_DTYPE)[0]
            mem = self._mems().get(int(rec["mem"]))
            a, e = int(rec["addr"]), int(rec["end"])
            ans = np.zeros(1, P.MEMCRC_ANS_DTYPE)
            if mem is None or (a < e and e > mem.size) or (a > e):
                # like cmd_exec: the CRC of the words read before the memory's end
                ans["status"] = _ST["OUT_OF_RANGE"]
                ans["crc"] = P.crc32(mem[a:].astype("<u4").tobytes()) if mem is not None else 0
            else:
                ans["crc"] = P.crc32(mem[a:e].astype("<u4").tobytes())
            self._send(P.RESP["MEMCRC"], seq, ans.tobytes())

    def _run_rays(self) -> None:
        now = time.monotonic()
        chunks = []
        while self._queue and self._queue[0][0] <= now:
            chunks.append(self._queue.popleft()[1])
        if not chunks:
            return
        rays = np.frombuffer(b"".join(chunks), P.RAY_DTYPE)
        hits = np.asarray(self.trace_fn(rays.copy()))
        if hits.dtype != P.HIT_DTYPE or hits.shape != rays.shape:
            raise TypeError(f"trace_fn returned {hits.dtype} {hits.shape}, expected HIT_DTYPE "
                            f"{rays.shape}")
        self.counters["node_visits"] += int(hits["nodes"].astype(np.int64).sum())
        self.counters["tri_tests"] += int(hits["tris"].astype(np.int64).sum())
        if self.shuffle:
            hits = hits[self._rng.permutation(hits.size)]
        i = 0
        while i < hits.size:
            k = P.HITS_PER_FRAME
            if self.shuffle:
                k = int(self._rng.integers(1, P.HITS_PER_FRAME + 1))
            part = hits[i:i + k]
            self.outstanding -= part.size
            self.counters["hits_out"] += part.size
            self._send(P.RESP["HITS"], 0, part.tobytes())
            i += part.size

    # ------------------------------------------------------------------ the frame unit
    def frame_precision(self):
        """The precision the frame unit renders in: INFO's float format and intersector."""
        from rtunit import config as cfg

        isect = {v: k for k, v in P.INTERSECTOR.items()}[self.info["intersector"]]
        for p in cfg.PRECISIONS.values():
            if (p.exp_w, p.man_w) == (self.info["exp_w"], self.info["man_w"]) and not p.quantized:
                return p.with_intersector(isect)
        raise ValueError(f"no precision with exp_w {self.info['exp_w']}, man_w "
                         f"{self.info['man_w']}")

    def _execute_frame(self, name: str, seq: int, pay: bytes) -> None:
        n = len(pay)
        if name == "FRAME":
            rb, cb = P.FRAME_REQ_DTYPE.itemsize, P.CAMERA_DTYPE.itemsize
            if n != rb + cb:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            req = np.frombuffer(pay[:rb], P.FRAME_REQ_DTYPE).copy()
            cam = np.frombuffer(pay[rb:], P.CAMERA_DTYPE).copy()
            r, fc = req[0], self.frame_caps
            W, H, spp = int(r["width"]), int(r["height"]), int(r["spp"])
            nl, nm = int(r["n_lights"]), int(r["n_materials"])
            if not (1 <= W <= fc["max_width"] and 1 <= H <= fc["max_height"]
                    and 1 <= spp <= fc["max_spp"] and nl <= fc["max_lights"]
                    and 1 <= nm <= fc["max_materials"]):
                return self._error(_ST["OUT_OF_RANGE"], seq)
            from rtunit.model.frame import render_frame

            prec = self.frame_precision()
            nodes, tris, _, n_tris = self.scene()
            lights = np.frombuffer(self.light_mem[:nl * P.LIGHT_WORDS].tobytes(), P.LIGHT_DTYPE)
            mats = np.frombuffer(self.mat_mem[:nm * P.MAT_WORDS].tobytes(), P.MATERIAL_DTYPE)
            tmat = np.frombuffer(self.tmat_mem.tobytes(), np.uint8)[:n_tris]
            try:
                res = render_frame(nodes, tris, req, cam, lights, mats, tmat, prec.fmt,
                                   intersector=prec.intersector,
                                   stack_depth=self.info["stack_depth"])
            except ValueError:               # e.g. a light kind without a program
                return self._error(_ST["OUT_OF_RANGE"], seq)
            self.last_frame = res
            for k in self.fcounters:
                self.fcounters[k] += int(res.stats[k])
            self.linebuf.start(seq, W, H, int(r["flags"]))
            self._codes = res.codes
            self._next_row = 0
            self._row_due = time.monotonic() + self.row_latency
        elif name == "LINE":
            if n != P.LINE_REQ_DTYPE.itemsize:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            rec = np.frombuffer(pay, P.LINE_REQ_DTYPE)[0]
            self.linebuf.request(seq, int(rec["ack"]), int(rec["want"]))
        elif name == "FSTATS":
            if n != 1:
                return self._error(_ST["BAD_LENGTH"], seq)
            self.frames[name] += 1
            lb = self.linebuf
            rec = np.zeros(1, P.FRAME_STATS_DTYPE)
            vals = dict(self.fcounters, pixels_out=lb.pixels_out, lines_resent=lb.lines_resent,
                        frames=lb.frames)
            for k, v in vals.items():
                rec[k] = v & 0xFFFFFFFF
            self._send(P.FRAME_RESP["FSTATS"], seq, rec.tobytes())
            if pay[0]:
                self.fcounters = dict.fromkeys(self.fcounters, 0)
                lb.pixels_out = lb.lines_resent = lb.frames = 0
        self._run_frame(write=False)

    def _run_frame(self, write: bool) -> None:
        """The frame unit's rows into the line buffer as the window admits them (``write``),
        and what the line buffer sends."""
        lb = self.linebuf
        if write and self._codes is not None and lb.active:
            while self._next_row < lb.row_limit and time.monotonic() >= self._row_due:
                lb.write_row(self._next_row, self._codes[self._next_row])
                self._next_row += 1
                self._row_due = time.monotonic() + self.row_latency
        while True:
            out = lb.next_frame()
            if not out:
                break
            for code, seq, payload in out:
                if code == P.RESP["ERROR"]:
                    self.errors.append((payload[0], seq))
                self._send(code, seq, payload)

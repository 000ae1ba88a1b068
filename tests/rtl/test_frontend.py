"""rt_frontend as a unit: host frames in on the UART pin, everything that comes out checked.

The testbench (tests/tb/tb_rt_frontend.v) serializes a host script of bytes built here with
protocol.encode_frame, models the core side (ray queue, a toy core computing each result from
its ray, hit queue) and logs the TX line, the scene-memory writes and the ray words. Python
decodes the TX line (8N1) with protocol.FrameDecoder and checks:

* every answer frame: command, seq and payload, both against explicit expectations written
  next to each request and against tests/fakedev.py (the host-side model of the device's
  protocol behaviour) fed the same byte stream; INFO fields equal the RTL parameters;
* the memory writes, word for word, and that refused WRITEs write nothing;
* the ray words and the results (ids, order, every field), HITS framing and seq;
* STATS counters against what the testbench counted, and clearing;
* credit flow: the script never has more than RAY_QUEUE rays outstanding and the RX FIFO
  never overflows, even with the core stalled until the ray queue is full; sending far beyond
  the credit with the core stalled does raise rx_overflow_o.

Also frame_crc against protocol.crc32.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
import fakedev
from rtunit import protocol as P
from rtunit.link import linebuf as linebuf_mod
from test_uart import line_levels

SOURCES = ["tests/tb/tb_rt_frontend.v", "rtl/link/rt_frontend.v", "rtl/link/uart_rx.v", "rtl/link/uart_tx.v", "rtl/link/uart_bit_timer.v",
           "rtl/lib/sync_fifo.v", "rtl/link/rewind_fifo.v", "rtl/link/frame_crc.v", "rtl/link/frame_rx.v", "rtl/link/frame_tx.v",
           "rtl/link/cmd_exec.v"]

# testbench defaults (tb_rt_frontend.v) and a second configuration
CONF_A = dict(CLKS_PER_BIT=4, CLOCK_HZ=48000000, BAUD=12000000, EXP_W=8, MAN_W=23,
              INTERSECTOR=0, STACK_DEPTH=24, NODE_CAP=20, TRI_CAP=30, RAY_QUEUE=32,
              HIT_QUEUE=8, NAME="tb-frontend")
CONF_B = dict(CLKS_PER_BIT=5, CLOCK_HZ=25000000, BAUD=5000000, EXP_W=5, MAN_W=10,
              INTERSECTOR=0, STACK_DEPTH=7, NODE_CAP=3, TRI_CAP=2, RAY_QUEUE=8,
              HIT_QUEUE=2, NAME="b")

ERR = P.RESP["ERROR"]
ST = P.STATUS


class Script:
    """A host script for the testbench plus the answers each request must get.

    ``items`` are the testbench's 32-bit script words; ``stream`` the bytes sent;
    ``expect`` a list of (resp cmd, seq, payload or None) in answer order (None: checked
    elsewhere, i.e. INFO/STATS records).
    """

    def __init__(self, conf: dict) -> None:
        self.conf = conf
        self.items: list[int] = []
        self.stream = bytearray()
        self.expect: list[tuple[int, int, bytes | None]] = []
        self.seq = 0
        self.rays: list[np.ndarray] = []
        self.n_rays = 0
        self.writes: list[tuple[int, int, np.ndarray]] = []   # accepted WRITEs

    def raw(self, data: bytes) -> None:
        self.items += list(data)
        self.stream += data

    def frame(self, cmd: int, payload: bytes = b"", answer=None, status: int | None = None,
              seq: int | None = None) -> int:
        """Send a frame; ``answer`` = expected resp cmd (payload [status] if ``status``)."""
        s = self.seq if seq is None else seq
        self.seq = (self.seq + 1) & 0xFF
        self.raw(P.encode_frame(cmd, s, payload))
        if answer is not None:
            self.expect.append((answer, s, None if status is None else bytes([status])))
        return s

    def write(self, mem: int, addr: int, words: np.ndarray, status: int = ST["OK"]) -> None:
        hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
        hdr["mem"], hdr["addr"] = mem, addr
        w = np.asarray(words, dtype="<u4")
        self.frame(P.CMD["WRITE"], hdr.tobytes() + w.tobytes(), P.RESP["WRITE"], status)
        if status == ST["OK"]:
            self.writes.append((mem, addr, w))

    def scene(self, nodes: int, tris: int, status: int, vtx: int = 0) -> None:
        rec = np.zeros(1, P.SCENE_DTYPE)
        rec["nodes"], rec["tris"], rec["vtx"] = nodes, tris, vtx
        self.frame(P.CMD["SCENE"], rec.tobytes(), P.RESP["SCENE"], status)

    def info(self) -> None:
        self.frame(P.CMD["INFO"], b"", P.RESP["INFO"])

    def stats(self, clear: int) -> None:
        self.frame(P.CMD["STATS"], bytes([clear]), P.RESP["STATS"])

    def send_rays(self, rays: np.ndarray, rng: np.random.Generator, max_k: int) -> None:
        """RAYS frames of random size, each sent only when within the credit."""
        credits = self.conf["RAY_QUEUE"]
        i = 0
        while i < len(rays):
            k = int(min(rng.integers(1, max_k + 1), len(rays) - i))
            need = self.n_rays + k - credits
            if need > 0:
                self.wait_hits(need)
            part = rays[i:i + k]
            self.frame(P.CMD["RAYS"], part.tobytes())
            self.rays.append(part)
            self.n_rays += k
            i += k

    def wait_hits(self, n: int) -> None:
        self.items.append(0x1000_0000 | n)

    def wait(self, cycles: int) -> None:
        self.items.append(0x2000_0000 | cycles)

    def quiet(self) -> None:
        self.items.append(0x3000_0000)

    def stall(self, on: bool) -> None:
        self.items.append(0x4000_0000 | int(on))


def random_rays(rng: np.random.Generator, n: int, first_id: int) -> np.ndarray:
    """RAY_DTYPE records with random words (the front end never looks inside the floats)."""
    r = np.zeros(n, P.RAY_DTYPE)
    for name in P.RAY_DTYPE.names:
        hi = 256 if name == "flags" else 1 << 32
        r[name] = rng.integers(0, hi, n, dtype=np.uint64)
    r["id"] = np.arange(first_id, first_id + n, dtype=np.uint32)
    return r


def toy_results(rays: np.ndarray) -> np.ndarray:
    """What the testbench's toy core returns for ``rays`` (RAY_DTYPE, shape (n,))."""
    u = lambda a: rays[a].astype(np.uint64)  # noqa: E731
    m = np.uint64(0xFFFFFFFF)
    h = np.zeros(len(rays), P.HIT_DTYPE)
    h["id"] = rays["id"]
    h["flags"] = (rays["flags"] & 1) ^ (rays["id"] & 1)
    h["t"] = rays["ox"] ^ rays["dx"]
    h["u"] = (u("oy") + u("dy")) & m
    h["v"] = (u("oz") - u("dz") + np.uint64(1 << 32)) & m
    h["prim"] = rays["tmin"] ^ rays["tmax"] ^ rays["id"]
    h["nodes"] = (u("id") + np.uint64(1)) & np.uint64(0xFFFF)
    h["tris"] = u("flags") * np.uint64(3)
    return h


def expected_info(conf: dict) -> bytes:
    rec = np.zeros(1, P.INFO_DTYPE)
    rec["version"] = P.VERSION
    for f, k in (("exp_w", "EXP_W"), ("man_w", "MAN_W"), ("intersector", "INTERSECTOR"),
                 ("stack_depth", "STACK_DEPTH"), ("node_capacity", "NODE_CAP"),
                 ("tri_capacity", "TRI_CAP"), ("clock_hz", "CLOCK_HZ"), ("baud", "BAUD"),
                 ("ray_queue", "RAY_QUEUE"), ("hit_queue", "HIT_QUEUE")):
        rec[f] = conf[k]
    rec["max_payload"] = P.MAX_PAYLOAD
    rec["name"][0] = np.frombuffer(conf["NAME"].encode().ljust(16, b"\0"), np.uint8)
    return rec.tobytes()


def decode_uart(levels: np.ndarray, cpb: int) -> bytes:
    """8N1 bytes on a per-cycle line (sampled mid-bit); asserts every stop bit is high."""
    out = bytearray()
    i = 0
    n = len(levels)
    falls = np.nonzero((levels[1:] == 0) & (levels[:-1] == 1))[0] + 1
    for f in falls:
        if f < i:
            continue
        mids = f + cpb // 2 + cpb * np.arange(10)
        assert mids[-1] < n, "line ends inside a character"
        bits = levels[mids]
        assert bits[0] == 0 and bits[9] == 1, f"bad character at cycle {f}"
        out.append(int(sum(int(b) << k for k, b in enumerate(bits[1:9]))))
        i = f + 10 * cpb - cpb // 2   # after the middle of the stop bit
    return bytes(out)


def run_frontend(tmp_path: Path, conf: dict, script: Script, *, seed: int = 1, corebp: int = 0,
                 lat: int = 1, tag: str = "") -> dict:
    params = {k: (f'"{v}"' if k == "NAME" else v) for k, v in conf.items()}
    binary = vsim.build("rt_frontend", "tb_rt_frontend", SOURCES, params=params)
    inp = tmp_path / f"script{tag}.hex"
    out = tmp_path / f"events{tag}.txt"
    vsim.write_hex(inp, script.items, 32)
    vsim.run(binary, {"in": inp, "out": out, "n": len(script.items), "seed": seed,
                      "corebp": corebp, "lat": lat}, timeout=300)
    ev: dict = {"tx": [], "mem": [], "ray": [], "ovf": [], "end": None, "timeout": None}
    for ln in out.read_text().split("\n"):
        f = ln.split()
        if not f:
            continue
        if f[0] == "tx":
            ev["tx"].append((int(f[1]), int(f[2])))
        elif f[0] == "mem":
            ev["mem"].append((int(f[2]), int(f[3], 16), int(f[4], 16)))
        elif f[0] == "ray":
            ev["ray"].append(int(f[2], 16))
        elif f[0] == "ovf":
            ev["ovf"].append(int(f[1]))
        elif f[0] in ("end", "timeout"):
            ev[f[0]] = [int(x) for x in f[1:]]
    assert ev["timeout"] is None, f"testbench timed out at cycle {ev['timeout']}"
    end = ev["end"][0] + 1
    ev["bytes"] = decode_uart(line_levels(ev["tx"], end), conf["CLKS_PER_BIT"])
    dec = P.FrameDecoder()
    ev["frames"] = dec.feed(ev["bytes"])
    ev["skipped"] = dec.skipped
    ev["leftover"] = bytes(dec.buf)
    return ev


def fake_answers(conf: dict, stream: bytes) -> tuple[list, fakedev.FakeDevice]:
    """The answers tests/fakedev.py gives to ``stream`` (RAYS are queued there, not answered)."""
    info = dict(exp_w=conf["EXP_W"], man_w=conf["MAN_W"], intersector=conf["INTERSECTOR"],
                stack_depth=conf["STACK_DEPTH"], node_capacity=conf["NODE_CAP"],
                tri_capacity=conf["TRI_CAP"], clock_hz=conf["CLOCK_HZ"], baud=conf["BAUD"],
                ray_queue=conf["RAY_QUEUE"], hit_queue=conf["HIT_QUEUE"], name=conf["NAME"])
    # the fake device has the frame unit exactly when the RTL front end does
    fake = fakedev.FakeDevice(info=info, frame_unit=bool(conf.get("FRAME_UNIT", 0)))
    sent = []
    fake._send = lambda code, seq, payload=b"": sent.append((code, seq, bytes(payload)))
    fake._rx += stream
    fake._parse()
    return sent, fake


def check_common(ev: dict, script: Script, conf: dict) -> list:
    """Checks every run shares; returns the non-HITS frames."""
    assert not ev["ovf"], "RX FIFO overflowed within the credit"
    assert ev["skipped"] == 0 and ev["leftover"] == b"", "stray bytes on TX"
    assert all(ok for *_, ok in ev["frames"]), "a device frame failed its CRC"
    hits_f = [f for f in ev["frames"] if f[0] == P.RESP["HITS"]]
    other = [f[:3] for f in ev["frames"] if f[0] != P.RESP["HITS"]]
    # answers: explicit expectations
    assert len(other) == len(script.expect), (other, script.expect)
    for (cmd, seq, pay), (wcmd, wseq, wpay) in zip(other, script.expect):
        assert (cmd, seq) == (wcmd, wseq), ((cmd, seq, pay), (wcmd, wseq, wpay))
        if wpay is not None:
            assert pay == wpay, (cmd, seq, pay, wpay)
        if cmd == P.RESP["INFO"]:
            assert pay == expected_info(conf)
        if cmd == P.RESP["STATS"]:
            assert len(pay) == P.STATS_DTYPE.itemsize
    # answers: same as the host's model of the device (STATS values differ: counters)
    fake, fk = fake_answers(conf, bytes(script.stream))
    assert [f[:2] for f in fake] == [f[:2] for f in other]
    for a, b in zip(fake, other):
        if a[0] != P.RESP["STATS"]:
            assert a[2] == b[2], (a, b)
    # memory writes, in order, exactly the accepted WRITEs
    want = [(mem, addr + i, int(x)) for mem, addr, w in script.writes for i, x in enumerate(w)]
    assert ev["mem"] == want
    node = np.zeros_like(fk.node_mem)
    tri = np.zeros_like(fk.tri_mem)
    for sel, a, d in ev["mem"]:
        (tri if sel else node)[a] = d
    np.testing.assert_array_equal(node, fk.node_mem)
    np.testing.assert_array_equal(tri, fk.tri_mem)
    # rays and results
    rays = np.concatenate(script.rays) if script.rays else np.zeros(0, P.RAY_DTYPE)
    assert ev["ray"] == [int.from_bytes(r.tobytes(), "little") for r in rays]
    got = np.frombuffer(b"".join(f[2] for f in hits_f), P.HIT_DTYPE)
    assert all(len(f[2]) % P.HIT_DTYPE.itemsize == 0 and 0 < len(f[2]) <= P.MAX_PAYLOAD
               for f in hits_f)
    np.testing.assert_array_equal(got, toy_results(rays))
    assert [f[1] for f in hits_f] == [i & 0xFF for i in range(len(hits_f))]
    n_rays, n_hits, n_nodes, n_tris, idle = ev["end"][1:]
    assert n_rays == n_hits == n_nodes == len(rays) and idle == 1
    assert n_tris == int((rays["id"] & 1).sum())
    return other


def stats_of(pay: bytes) -> dict:
    rec = np.frombuffer(pay, P.STATS_DTYPE)[0]
    return {n: int(rec[n]) for n in P.STATS_DTYPE.names}


def build_main_script(conf: dict, rng: np.random.Generator) -> Script:
    s = Script(conf)
    nw = conf["NODE_CAP"] * P.NODE_WORDS        # 280 words
    tw = conf["TRI_CAP"] * P.TRI_WORDS          # 390 words
    per = (P.MAX_PAYLOAD - P.WRITE_HDR_DTYPE.itemsize) // 4
    w = lambda n: rng.integers(0, 1 << 32, n, dtype=np.uint64).astype(np.uint32)  # noqa: E731
    node_m, tri_m = P.MEM["NODE"], P.MEM["TRI"]

    s.raw(bytes([0x00, 0x13, 0x5A]))                      # line noise before the first sync
    s.info()
    s.stats(0)                                            # counters after reset
    s.frame(P.CMD["INFO"], b"\x00", ERR, ST["BAD_LENGTH"])
    # scene upload in chunks, boundaries exact
    s.write(node_m, 0, w(per))                            # a full 1024-byte payload
    s.write(node_m, per, w(nw - per))                     # ends exactly at the capacity
    s.write(tri_m, 0, w(per))
    s.write(tri_m, per, w(tw - per - 1))
    s.write(tri_m, tw - 1, w(1))
    s.write(tri_m, tw - 1, w(2), ST["OUT_OF_RANGE"])      # one word past the end
    s.write(node_m, nw, w(1), ST["OUT_OF_RANGE"])
    s.write(node_m, 0xFFFFFFFF, w(2), ST["OUT_OF_RANGE"])  # addr + count wraps 32 bits
    s.write(2, 0, w(1), ST["OUT_OF_RANGE"])               # no such memory
    s.frame(P.CMD["WRITE"], bytes(5), ERR, ST["BAD_LENGTH"])       # no words
    s.frame(P.CMD["WRITE"], bytes(5 + 6), ERR, ST["BAD_LENGTH"])   # not whole words
    s.write(node_m, 3, w(5))                              # overwrite inside
    # MEMCRC: the frame CRC (CRC-32) of memory words (compared with fakedev's CRC of what was written)
    for mem, a0, e in ((node_m, 0, nw), (tri_m, 5, 300), (tri_m, 9, 9), (node_m, 1, nw + 1),
                       (tri_m, tw + 2, 3), (3, 0, 1)):
        rec = np.zeros(1, P.MEMCRC_DTYPE)
        rec["mem"], rec["addr"], rec["end"] = mem, a0, e
        s.frame(P.CMD["MEMCRC"], rec.tobytes(), P.RESP["MEMCRC"])
    s.frame(P.CMD["MEMCRC"], bytes(8), ERR, ST["BAD_LENGTH"])
    # a damaged WRITE: answered BAD_CRC, writes nothing; then its good resend
    hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
    hdr["mem"], hdr["addr"] = tri_m, 7
    words = w(3)
    bad = bytearray(P.encode_frame(P.CMD["WRITE"], s.seq, hdr.tobytes() + words.tobytes()))
    bad[P.HEADER_BYTES + 6] ^= 0x10
    s.raw(bytes(bad))
    s.expect.append((ERR, s.seq, bytes([ST["BAD_CRC"]])))
    s.write(tri_m, 7, words)
    # over-long LEN: answered at once, the header rescanned, noise skipped
    s.raw(bytes([P.SYNC, 0x02, 0x33, 0x01, 0x04]))        # LEN 1025
    s.expect.append((ERR, 0x33, bytes([ST["TOO_LONG"]])))
    s.raw(bytes(rng.integers(0, 0xA5, 300, dtype=np.uint8)))
    # an over-long header whose bytes hold a sync: the rescan finds the next real frame
    s.raw(bytes([P.SYNC, P.SYNC, 0x44, 0xFF, 0xFF]))
    s.expect.append((ERR, 0x44, bytes([ST["TOO_LONG"]])))    # A5 A5 44 FFFF
    s.expect.append((ERR, 0xFF, bytes([ST["TOO_LONG"]])))    # A5 44 FF FF A5 (next sync)
    s.info()
    s.frame(0x42, b"xyz", ERR, ST["UNKNOWN_CMD"])
    s.frame(0x82, b"", ERR, ST["UNKNOWN_CMD"])            # an answer code is not a command
    # scene declarations
    s.scene(conf["NODE_CAP"], conf["TRI_CAP"], ST["OK"])
    s.scene(conf["NODE_CAP"] + 1, 1, ST["TOO_BIG"])
    s.scene(1, conf["TRI_CAP"] + 1, ST["TOO_BIG"])
    s.scene(0xFFFFFFFF, 0xFFFFFFFF, ST["TOO_BIG"])
    s.frame(P.CMD["SCENE"], bytes(7), ERR, ST["BAD_LENGTH"])
    s.frame(P.CMD["STATS"], b"", ERR, ST["BAD_LENGTH"])
    s.frame(P.CMD["RAYS"], b"", ERR, ST["BAD_LENGTH"])
    s.frame(P.CMD["RAYS"], bytes(2 * P.RAY_DTYPE.itemsize + 1), ERR, ST["BAD_LENGTH"])
    s.quiet()
    # rays within the credit, random frame sizes up to a full frame
    s.send_rays(random_rays(rng, 150, 0), rng, P.RAYS_PER_FRAME)
    s.info()                                              # an answer among HITS frames
    s.send_rays(random_rays(rng, 60, 150), rng, P.RAYS_PER_FRAME)
    s.quiet()
    # the core stalls while the host uses its whole credit: the ray queue fills exactly
    s.stall(True)
    s.send_rays(random_rays(rng, conf["RAY_QUEUE"], 210), rng, P.RAYS_PER_FRAME)
    s.wait(20000)
    s.stall(False)
    s.quiet()
    s.stats(1)                                            # report, then clear
    s.stats(0)
    s.quiet()
    return s


def test_frontend_protocol(tmp_path):
    conf = CONF_A
    rng = np.random.default_rng(2024)
    s = build_main_script(conf, rng)
    ev = run_frontend(tmp_path, conf, s, seed=5, corebp=30, lat=40)
    other = check_common(ev, s, conf)
    stats = [stats_of(p) for c, _, p in other if c == P.RESP["STATS"]]
    assert len(stats) == 3
    first, full, after = stats
    assert first["rays_in"] == first["hits_out"] == first["node_visits"] == 0
    assert first["busy_cycles"] == 0 and 0 < first["cycles"] < 40000
    n = s.n_rays
    assert full["rays_in"] == full["hits_out"] == full["node_visits"] == n
    assert full["tri_tests"] == int((np.concatenate(s.rays)["id"] & 1).sum())
    assert 0 < full["busy_cycles"] < full["cycles"]
    # every byte takes 10 bit times: the cycle counter saw at least the whole stream
    cpb = conf["CLKS_PER_BIT"]
    assert full["cycles"] >= 10 * cpb * (len(s.stream) - 8)
    # cleared: only the STATS frame in between (8 bytes) and the answer's turnaround
    assert after["rays_in"] == after["hits_out"] == after["node_visits"] == 0
    assert 10 * cpb * 8 <= after["cycles"] < 10 * cpb * 60


def test_frontend_other_parameters(tmp_path):
    """Another configuration: INFO follows the parameters, capacities bound WRITE/SCENE."""
    conf = CONF_B
    rng = np.random.default_rng(7)
    s = Script(conf)
    s.info()
    s.write(P.MEM["NODE"], 0, np.arange(3 * P.NODE_WORDS, dtype=np.uint32))
    s.write(P.MEM["NODE"], 1, np.arange(3 * P.NODE_WORDS, dtype=np.uint32), ST["OUT_OF_RANGE"])
    s.write(P.MEM["TRI"], 0, np.arange(2 * P.TRI_WORDS, dtype=np.uint32) + 7)
    s.scene(3, 2, ST["OK"])
    s.scene(3, 3, ST["TOO_BIG"])
    s.scene(4, 2, ST["TOO_BIG"])
    # no vertex memory (record layout): VTX writes are out of range, vertices too big
    s.write(P.MEM["VTX"], 0, np.arange(3, dtype=np.uint32), ST["OUT_OF_RANGE"])
    s.scene(3, 2, ST["TOO_BIG"], vtx=1)
    s.send_rays(random_rays(rng, 40, 0), rng, 8)
    s.quiet()
    s.stats(0)
    ev = run_frontend(tmp_path, conf, s, seed=9, corebp=50, lat=100)
    other = check_common(ev, s, conf)
    st = stats_of(other[-1][2])
    assert st["rays_in"] == st["hits_out"] == 40


def test_frontend_overflow_beyond_credit(tmp_path):
    """Far beyond the credit with the core stalled, bytes are lost and rx_overflow_o says so."""
    conf = CONF_A
    rng = np.random.default_rng(3)
    s = Script(conf)
    s.stall(True)
    for i in range(6):
        s.frame(P.CMD["RAYS"], random_rays(rng, P.RAYS_PER_FRAME, 27 * i).tobytes())
    s.wait(2000)
    ev = run_frontend(tmp_path, conf, s, tag="ovf")
    assert len(ev["ovf"]) == 1
    # what was held when the first byte was lost: the ray queue, the frame being executed
    # and a full RX FIFO; nothing before that point was lost
    cpb = conf["CLKS_PER_BIT"]
    bytes_in = ev["ovf"][0] // (10 * cpb)
    frame_bytes = P.HEADER_BYTES + P.RAYS_PER_FRAME * P.RAY_DTYPE.itemsize + P.CRC_BYTES
    assert bytes_in >= 2048 + frame_bytes
    assert len(ev["ray"]) == conf["RAY_QUEUE"]


def test_frame_crc_matches_protocol(tmp_path):
    rng = np.random.default_rng(1)
    msgs = [b"", b"123456789", bytes(range(256)), rng.bytes(1500)] + \
           [rng.bytes(int(rng.integers(1, 40))) for _ in range(50)]
    items, want = [], []
    for m in msgs:
        for i, b in enumerate(m):
            items.append((0x100 if i == 0 else 0) | b)
            want.append(P.crc32(m[:i + 1]))
    assert P.crc32(b"123456789") == 0xCBF43926            # the CRC-32/ISO-HDLC check value
    binary = vsim.build("frame_crc", "tb_frame_crc",
                        ["tests/tb/tb_frame_crc.v", "rtl/link/frame_crc.v"])
    vsim.write_hex(tmp_path / "crc_in.hex", items, 12)
    vsim.run(binary, {"in": tmp_path / "crc_in.hex", "out": tmp_path / "crc_out.hex",
                      "n": len(items)})
    assert vsim.read_hex(tmp_path / "crc_out.hex") == want


def test_frontend_rescans_damaged_frames_and_times_out(tmp_path):
    """A frame cut short swallows the next frame's sync: the parser rescans the bytes after
    the damaged frame's sync and still finds it. A cut frame followed by silence is given up
    after the inter-byte timeout (RX_TIMEOUT_BYTES = 1024 byte times) without an answer, so
    the next frame is not swallowed at all."""
    conf = CONF_A
    s = Script(conf)
    hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
    hdr["mem"], hdr["addr"] = P.MEM["NODE"], 4
    words = (np.arange(1, 9, dtype=np.uint32) * np.uint32(0x01030507)) & np.uint32(0x7F7F7F7F)
    cut = bytearray(P.encode_frame(P.CMD["WRITE"], 0x21, hdr.tobytes() + words.tobytes()))
    assert P.SYNC not in cut[1:]                 # no false candidate inside: a clean rescan
    del cut[P.HEADER_BYTES + 9]                  # one payload byte lost on the line
    s.raw(bytes(cut))
    s.expect.append((ERR, 0x21, bytes([ST["BAD_CRC"]])))
    s.info()                                     # its sync became the cut frame's CRC byte
    s.write(P.MEM["TRI"], 0, words)              # the link is in step again
    s.raw(P.encode_frame(P.CMD["INFO"], 0x30)[:-1])   # INFO without its last CRC byte
    s.wait(10 * conf["CLKS_PER_BIT"] * 1024 + 2000)   # silence past the timeout
    s.info()                                     # answered; the cut INFO drew no answer
    s.stats(0)
    ev = run_frontend(tmp_path, conf, s, tag="rescan")
    other = [f[:3] for f in ev["frames"]]
    assert all(ok for *_, ok in ev["frames"])
    assert [(c, q) for c, q, _ in other] == [(c, q) for c, q, _ in s.expect]
    for (c, q, p), (_, _, wp) in zip(other, s.expect):
        if wp is not None:
            assert p == wp
    assert ev["mem"] == [(1, i, int(x)) for i, x in enumerate(words)]
    assert ev["end"][-1] == 1                    # idle again at the end


def test_frontend_abort_clears_the_ray_path(tmp_path):
    """ABORT with rays queued behind a stalled core: answered OK, the queued rays give no
    results (the testbench's queues and toy core take abort_o as their reset), and rays sent
    afterwards are traced normally."""
    conf = CONF_A
    rng = np.random.default_rng(11)
    s = Script(conf)
    s.stall(True)
    old = random_rays(rng, 20, 0)
    s.frame(P.CMD["RAYS"], old.tobytes())
    s.wait(3000)
    s.frame(P.CMD["ABORT"], b"", P.RESP["ABORT"], ST["OK"])
    s.frame(P.CMD["ABORT"], b"x", ERR, ST["BAD_LENGTH"])
    s.wait(2000)
    s.stall(False)
    new = random_rays(rng, 30, 100)
    s.frame(P.CMD["RAYS"], new[:15].tobytes())
    s.frame(P.CMD["RAYS"], new[15:].tobytes())
    s.quiet()
    s.info()
    ev = run_frontend(tmp_path, conf, s, tag="abort")
    assert all(ok for *_, ok in ev["frames"])
    other = [f[:3] for f in ev["frames"] if f[0] != P.RESP["HITS"]]
    assert [(c, q, p if w is not None else None) for (c, q, p), (_, _, w) in
            zip(other, s.expect)] == s.expect
    hits = np.frombuffer(b"".join(f[2] for f in ev["frames"] if f[0] == P.RESP["HITS"]),
                         P.HIT_DTYPE)
    np.testing.assert_array_equal(hits, toy_results(new))
    assert ev["end"][-1] == 1


# ------------------------------------------------------------------ the frame unit's link side
CONF_F = dict(CONF_A, FRAME_UNIT=1, NAME="tb-frame")


def toy_codes(w: int, h: int, seed: int) -> np.ndarray:
    """The (h, w, 3) codes the testbench's toy frame unit writes for a FRAME with ``seed``."""
    y, x = np.mgrid[0:h, 0:w]
    s0, s1, s2 = seed & 0xFF, (seed >> 8) & 0xFF, (seed >> 16) & 0xFF
    r = (x + s0 + (y >> 8)) & 0xFF
    g = (y + s1) & 0xFF
    b = ((x ^ y) & 0xFF) ^ s2
    return np.stack([r, g, b], -1).astype(np.uint8)


def frame_payload(w: int, h: int, *, spp: int = 1, flags: int = 0, seed: int = 0,
                  nl: int = 1, nm: int = 1, rng=None) -> bytes:
    """frame_req + camera with random floats and the given sizes and counts."""
    req = np.zeros(1, P.FRAME_REQ_DTYPE)
    cam = np.zeros(1, P.CAMERA_DTYPE)
    if rng is not None:
        for rec in (req, cam):
            for n in rec.dtype.names:
                if rec.dtype[n].kind == "f":
                    rec[n] = rng.standard_normal()
    req["width"], req["height"], req["spp"], req["flags"] = w, h, spp, flags
    req["seed"], req["n_lights"], req["n_materials"], req["ulp_shift"] = seed, nl, nm, 8
    return req.tobytes() + cam.tobytes()


def line_req(ack: int, want: int = 0xFFFF) -> bytes:
    rec = np.zeros(1, P.LINE_REQ_DTYPE)
    rec["ack"], rec["want"] = ack, want
    return rec.tobytes()


def test_frontend_frame_unit(tmp_path):
    """FRAME_UNIT = 1: the tables (WRITE, MEMCRC, ranges), FRAME (the caps, lengths, the
    registers out), LINE (acknowledgements, a resend, LINE_ACK, out of range before a frame and
    after ABORT), FSTATS (counts, clear) through the UART, the toy frame unit's pixels arriving
    as LINE frames (RGB888 one frame per row; RGB565 split at x0) next to the other answers."""
    conf = CONF_F
    rng = np.random.default_rng(24)
    s = Script(conf)
    FM, FC, FR = P.FRAME_MEM, P.FRAME_CMD, P.FRAME_RESP
    caps = P.FRAME_CAPS
    ok = bytes([ST["OK"]])
    w = lambda n: rng.integers(0, 1 << 32, n, dtype=np.uint64).astype(np.uint32)  # noqa: E731
    tmat_n = -(-conf["TRI_CAP"] // 4)
    tables = {FM["MAT"]: np.zeros(caps["max_materials"] * P.MAT_WORDS, np.uint32),
              FM["LIGHT"]: np.zeros(caps["max_lights"] * P.LIGHT_WORDS, np.uint32),
              FM["TMAT"]: np.zeros(tmat_n, np.uint32)}
    twrites = []

    def twrite(mem, addr, words, status=ST["OK"]):
        hdr = np.zeros(1, P.WRITE_HDR_DTYPE)
        hdr["mem"], hdr["addr"] = mem, addr
        s.frame(P.CMD["WRITE"], hdr.tobytes() + words.astype("<u4").tobytes(), P.RESP["WRITE"],
                status)
        if status == ST["OK"]:
            tables[mem][addr:addr + len(words)] = words
            twrites.extend((mem, addr + i, int(x)) for i, x in enumerate(words))

    def memcrc(mem, a, e):
        rec = np.zeros(1, P.MEMCRC_DTYPE)
        rec["mem"], rec["addr"], rec["end"] = mem, a, e
        t = tables[mem]
        if e > len(t) or a > e:
            pay = bytes([ST["OUT_OF_RANGE"]]) + P.crc32(t[a:].astype("<u4").tobytes()).to_bytes(4, "little")
        else:
            pay = ok + P.crc32(t[a:e].astype("<u4").tobytes()).to_bytes(4, "little")
        sq = s.frame(P.CMD["MEMCRC"], rec.tobytes())
        s.expect.append((P.RESP["MEMCRC"], sq, pay))

    # tables: in range, to the last word, beyond
    twrite(FM["MAT"], 0, w(3 * P.MAT_WORDS))
    twrite(FM["MAT"], len(tables[FM["MAT"]]) - 2, w(2))
    twrite(FM["MAT"], len(tables[FM["MAT"]]) - 2, w(3), ST["OUT_OF_RANGE"])
    twrite(FM["LIGHT"], 0, w(2 * P.LIGHT_WORDS))
    twrite(FM["LIGHT"], 5, w(len(tables[FM["LIGHT"]]) - 5))
    twrite(FM["LIGHT"], 120, w(9), ST["OUT_OF_RANGE"])
    twrite(FM["TMAT"], 0, w(tmat_n))
    twrite(FM["TMAT"], 1, w(tmat_n), ST["OUT_OF_RANGE"])
    twrite(6, 0, w(1), ST["OUT_OF_RANGE"])                       # no such memory
    for mem, a, e in ((FM["MAT"], 0, 24), (FM["MAT"], 2040, 2048), (FM["LIGHT"], 0, 128),
                      (FM["LIGHT"], 100, 129), (FM["TMAT"], 0, tmat_n), (FM["TMAT"], 3, 3)):
        memcrc(mem, a, e)
    # FRAME refused: every cap, and lengths
    bad = [dict(w=0, h=4), dict(w=caps["max_width"] + 1, h=4), dict(w=4, h=0),
           dict(w=4, h=caps["max_height"] + 1), dict(w=4, h=4, spp=0),
           dict(w=4, h=4, spp=caps["max_spp"] + 1), dict(w=4, h=4, nl=caps["max_lights"] + 1),
           dict(w=4, h=4, nm=0), dict(w=4, h=4, nm=caps["max_materials"] + 1)]
    for b in bad:
        s.frame(FC["FRAME"], frame_payload(b.pop("w"), b.pop("h"), **b), ERR, ST["OUT_OF_RANGE"])
    good0 = frame_payload(4, 4, rng=rng)
    s.frame(FC["FRAME"], good0[:-1], ERR, ST["BAD_LENGTH"])
    s.frame(FC["FRAME"], good0 + b"\0", ERR, ST["BAD_LENGTH"])
    s.frame(FC["LINE"], line_req(0)[:3], ERR, ST["BAD_LENGTH"])
    s.frame(FC["FSTATS"], b"", ERR, ST["BAD_LENGTH"])
    s.frame(FC["LINE"], line_req(0, 0), ERR, ST["OUT_OF_RANGE"])  # no frame yet
    s.frame(FC["FSTATS"], b"\x00")                                 # zeros: checked below
    s.expect.append((FR["FSTATS"], s.seq - 1, bytes(P.FRAME_STATS_DTYPE.itemsize)))
    s.quiet()
    # frame 1: 20x10 RGB888 at the caps' edges (spp, lights, materials); one resend
    W1, H1, seed1 = 20, 10, 0x00A1B2C3
    pay1 = frame_payload(W1, H1, spp=caps["max_spp"], seed=seed1, nl=caps["max_lights"],
                         nm=caps["max_materials"], rng=rng)
    f1 = s.frame(FC["FRAME"], pay1)
    s.items.append(0x5000_0000 | 4)                  # the window's four rows
    s.frame(FC["LINE"], line_req(2), FR["LINE_ACK"], ST["OK"])
    # (the count is of every frame the line buffer sent: LINE_ACKs too)
    s.items.append(0x5000_0000 | 7)                  # the LINE_ACK, rows 4, 5
    s.frame(FC["LINE"], line_req(2, 3))              # row 3 again
    s.items.append(0x5000_0000 | 8)
    s.frame(FC["LINE"], line_req(H1, 9), FR["LINE_ACK"], ST["OK"])   # ack clamps to 6 sent
    s.items.append(0x5000_0000 | 13)
    s.frame(FC["LINE"], line_req(1, 0), ERR, ST["OUT_OF_RANGE"])     # below the window
    s.frame(FC["LINE"], line_req(H1), FR["LINE_ACK"], ST["OK"])      # the frame ends
    s.quiet()
    s.frame(FC["FSTATS"], b"\x01")
    fst1 = s.seq - 1
    s.frame(FC["FSTATS"], b"\x00")
    fst2 = s.seq - 1
    # frame 2: RGB565, 600 pixels a row (two LINE frames each)
    W2, H2, seed2 = 600, 2, 0x5EED
    f2 = s.frame(FC["FRAME"], frame_payload(W2, H2, flags=P.FRAME_FLAGS["RGB565"], seed=seed2))
    s.items.append(0x5000_0000 | (15 + 4))
    s.frame(FC["LINE"], line_req(H2), FR["LINE_ACK"], ST["OK"])
    s.quiet()
    # frame 3 aborted in the middle: LINE is out of range afterwards
    s.frame(FC["FRAME"], frame_payload(8, 8, seed=7))
    s.items.append(0x5000_0000 | (20 + 4))
    s.frame(P.CMD["ABORT"], b"", P.RESP["ABORT"], ST["OK"])
    s.frame(FC["LINE"], line_req(0, 0), ERR, ST["OUT_OF_RANGE"])
    s.quiet()
    s.info()

    ev = run_frontend(tmp_path, conf, s, seed=3, tag="frame")
    assert not ev["ovf"] and ev["skipped"] == 0 and ev["leftover"] == b""
    assert all(ok_ for *_, ok_ in ev["frames"])
    lines = [f[:3] for f in ev["frames"] if f[0] == FR["LINE"]]
    other = [f[:3] for f in ev["frames"] if f[0] != FR["LINE"]]
    # every answer, matched by seq (the line buffer's LINE_ACKs may pass cmd_exec's answers)
    got = {(c, q): p for c, q, p in other}
    assert len(got) == len(other) == len(s.expect) + 2, (other, s.expect)
    for c, q, p in s.expect:
        assert (c, q) in got, (c, q, p)
        if p is not None:
            assert got[(c, q)] == p, (c, q, got[(c, q)], p)
        if c == P.RESP["INFO"]:
            assert got[(c, q)] == expected_info(conf)
    # the FRAME registers: each accepted FRAME's bytes
    gos = [ln.split() for ln in (tmp_path / "eventsframe.txt").read_text().split("\n")
           if ln.startswith("go ")]
    cfg_bytes = P.FRAME_REQ_DTYPE.itemsize + P.CAMERA_DTYPE.itemsize
    cfgs = [int(g[2], 16).to_bytes(cfg_bytes, "little") for g in gos]
    assert cfgs[0] == pay1 and len(cfgs) == 3
    # tables written, nothing in the scene memories
    tbl = [ln.split() for ln in (tmp_path / "eventsframe.txt").read_text().split("\n")
           if ln.startswith("tbl ")]
    code = {1: FM["MAT"], 2: FM["LIGHT"], 3: FM["TMAT"]}
    assert [(code[int(t[2])], int(t[3], 16), int(t[4], 16)) for t in tbl] == twrites
    assert ev["mem"] == []
    # LINE frames: headers, pixels, every row of frames 1 and 2, the one resend
    seen: dict = {}
    for k, (c, q, p) in enumerate(lines):
        assert q == k & 0xFF
        hdr = np.frombuffer(p[:P.LINE_HDR_DTYPE.itemsize], P.LINE_HDR_DTYPE)[0]
        fr, y, x0, n, fl = (int(hdr[f]) for f in ("frame", "y", "x0", "n", "flags"))
        seen.setdefault((fr, y, x0), []).append((n, fl, p[P.LINE_HDR_DTYPE.itemsize:]))
    for fr, W, H, seed, flags in ((f1, W1, H1, seed1, 0), (f2, W2, H2, seed2,
                                                            P.FRAME_FLAGS["RGB565"])):
        codes = toy_codes(W, H, seed)
        per = (P.MAX_PAYLOAD - P.LINE_HDR_DTYPE.itemsize) // (2 if flags else 3)
        for y in range(H):
            for x0 in range(0, W, per):
                copies = seen.pop((fr, y, x0))
                n = min(per, W - x0)
                want = linebuf_mod.encode_pixels(codes[y, x0:x0 + n], flags)
                for cn, cfl, cpix in copies:
                    assert (cn, cfl, cpix) == (n, flags, want), (fr, y, x0)
                assert len(copies) == (2 if (fr, y) == (f1, 3) else 1), (fr, y, len(copies))
    assert all(k[0] not in (f1, f2) for k in seen)       # the aborted frame's rows only
    # FSTATS: frame 1's counts, then cleared
    fs = {q: np.frombuffer(p, P.FRAME_STATS_DTYPE)[0] for c, q, p in other if c == FR["FSTATS"]}
    a = fs[fst1]
    assert int(a["primary_rays"]) == W1 * H1
    assert int(a["shadow_rays"]) == int(((np.add.outer(np.arange(H1), np.arange(W1))) & 1).sum())
    assert int(a["pixels_out"]) == W1 * H1 + W1 and int(a["lines_resent"]) == 1
    assert int(a["frames"]) == 1
    assert all(int(fs[fst2][n]) == 0 for n in P.FRAME_STATS_DTYPE.names)


def test_frontend_without_frame_unit_refuses_frames(tmp_path):
    """FRAME_UNIT = 0: FRAME, LINE, FSTATS are unknown commands, the tables do not exist."""
    conf = CONF_A
    s = Script(conf)
    for cmd, pay in ((P.FRAME_CMD["FRAME"], frame_payload(4, 4)),
                     (P.FRAME_CMD["LINE"], line_req(0)), (P.FRAME_CMD["FSTATS"], b"\x00")):
        s.frame(cmd, pay, ERR, ST["UNKNOWN_CMD"])
    for mem in P.FRAME_MEM.values():
        s.write(mem, 0, np.arange(1, dtype=np.uint32), ST["OUT_OF_RANGE"])
    s.info()
    ev = run_frontend(tmp_path, conf, s, tag="nofu")
    check_common(ev, s, conf)

"""rt_rec_cache (rtl/mem/rt_rec_cache.v) over sdram_ctrl over the timing-checking SDRAM model.

tests/tb/tb_rec_cache.v uploads a packed record memory word by word through the cache's write
port, then streams tagged record requests with random gaps while taking responses with random
back-pressure. The Python reference is the packed memory itself: every response must carry
the whole record its tag's request named, as the writes before it left it, each request is
answered exactly once, and the SDRAM model sees no timing violation. Streams: random indices
over a scene larger than cache + pinned region (misses and evictions), a hot set with repeats
(hits under misses: responses out of order), pinned records only (all hits, in order), one
line hammered by conflicting records, a re-upload of other contents (stale lines must go), and
an ABORT-style flush with misses outstanding (their responses are dropped, later ones are
right), and MEMCRC read-backs (words by packed address, header included, prefetched from
SDRAM ahead of the one-word-per-5-cycles reader). Parameters cover node records (14 words), q16 nodes with a 3-word header and
triangles (13 words).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import full

import vsim

SOURCES = ["tests/tb/tb_rec_cache.v", "rtl/mem/rt_rec_cache.v", "rtl/mem/rt_rec_div.v",
           "rtl/mem/sdram_ctrl.v", "rtl/lib/sync_fifo.v", "sim/sdram_model.v"]
TAG_W = 8
K_WRITE, K_REQ, K_BARRIER, K_FLUSH, K_MEMCRC = 0, 1, 2, 3, 4


def build(rec_words=14, hdr=0, lines=32, pin=8, misses=4) -> Path:
    return vsim.build("rec_cache", "tb_rec_cache", SOURCES,
                      params={"REC_WORDS": rec_words, "HDR_WORDS": hdr, "LINES": lines,
                              "PIN": pin, "MISSES": misses})


class Stream:
    """Stimulus for the testbench and the reference memory it implies."""

    def __init__(self, rec_words: int, hdr: int):
        self.rw, self.hdr = rec_words, hdr
        self.items: list[tuple[int, int, int, int]] = []     # gap, kind, addr/index, data
        self.mem: dict[int, int] = {}
        self.expect: list[int] = []                          # record value per request ordinal
        self.flush_at: list[int] = []                        # request ordinals before a flush
        self.readback: list[int] = []                        # MEMCRC words expected

    def upload(self, rng, nrec: int, *, gaps=True):
        words = rng.integers(0, 1 << 32, self.hdr + nrec * self.rw, dtype=np.uint64)
        for a, w in enumerate(words):
            # at least 3 idle cycles per word: the SDRAM takes a write every 2 to 3 cycles
            # (an upload over the UART comes 40 or more cycles apart)
            g = 3 + (int(rng.integers(0, 3)) if gaps and rng.random() < 0.3 else 0)
            self.items.append((g, K_WRITE, a, int(w)))
            self.mem[a] = int(w)
        self.items.append((0, K_BARRIER, 0, 0))

    def record(self, i: int) -> int:
        base = self.hdr + i * self.rw
        return sum(self.mem[base + k] << (32 * k) for k in range(self.rw))

    def requests(self, rng, idx, *, gaps=True):
        for i in idx:
            g = int(rng.integers(0, 6)) if gaps and rng.random() < 0.3 else 0
            self.items.append((g, K_REQ, int(i), 0))
            self.expect.append(self.record(int(i)))

    def memcrc(self, addr: int, count: int):
        self.items.append((0, K_MEMCRC, addr, count))
        self.items.append((0, K_BARRIER, 0, 0))
        self.readback += [self.mem[a] for a in range(addr, addr + count)]

    def barrier(self):
        self.items.append((0, K_BARRIER, 0, 0))

    def flush(self, gap=0):
        self.items.append((gap, K_FLUSH, 0, 0))
        self.flush_at.append(len(self.expect))

    def encode(self) -> list[int]:
        return [(g << 64) | (k << 60) | (a << 32) | d for g, k, a, d in self.items]


def run(binary, tmp_path, st: Stream, *, bp=30, seed=1, tag="run") -> dict:
    inp, out = tmp_path / f"{tag}.hex", tmp_path / f"{tag}.log"
    vsim.write_hex(inp, st.encode(), 72)
    vsim.run(binary, {"in": inp, "out": out, "n": len(st.items), "seed": seed, "bp": bp},
             timeout=300)
    lines = out.read_text().splitlines()
    assert "timeout" not in lines, "testbench timed out: the cache stopped answering"
    fig, accepted, resp, events, mrd = {}, 0, [], [], []
    for ln in lines:
        f = ln.split()
        if f[0] == "A":
            accepted += 1
            events.append(("A", int(f[1])))
        elif f[0] == "R":
            resp.append((int(f[1]), int(f[2], 16)))
            events.append(("R", len(resp) - 1))
        elif f[0] == "M":
            mrd.append(int(f[1], 16))
        elif f[0] == "F":
            events.append(("F", accepted))
        else:
            fig[f[0]] = int(f[1])
    return {"accepted": accepted, "resp": resp, "events": events, "mrd": mrd, **fig}


def check(binary, tmp_path, st: Stream, **kw) -> dict:
    """Match every response to its request by tag and compare the record bit for bit."""
    res = run(binary, tmp_path, st, **kw)
    assert res["errors"] == 0, "SDRAM timing violations"
    assert res["overflow"] == 0
    assert res["accepted"] == len(st.expect)
    outstanding: dict[int, int] = {}          # tag -> request ordinal
    answered, order = set(), []
    for ev, v in res["events"]:
        if ev == "A":
            t = v % (1 << TAG_W)
            assert t not in outstanding, "tag reused while outstanding (testbench limit)"
            outstanding[t] = v
        elif ev == "F":
            outstanding.clear()               # owed responses are dropped
        else:
            t, data = res["resp"][v]
            assert t in outstanding, f"response with tag {t} nobody is waiting for"
            n = outstanding.pop(t)
            assert data == st.expect[n], f"request #{n}: wrong record"
            answered.add(n)
            order.append(n)
    if not st.flush_at:
        assert len(answered) == len(st.expect) and not outstanding
    assert res["hits"] + res["misses"] == len(st.expect)
    assert res["mrd"] == st.readback, "MEMCRC read-back words wrong"
    hdr = sum(st.mem[k] << (32 * k) for k in range(st.hdr))
    assert res["hdr"] == hdr, "header words (hdr_o) wrong"
    res["order"] = order
    return res


@pytest.fixture(scope="module")
def node_bin() -> Path:
    return build()


def test_random_and_hot(node_bin, tmp_path):
    rng = np.random.default_rng(1)
    st = Stream(14, 0)
    nrec = 300                                # >> 32 lines + 8 pinned
    st.upload(rng, nrec)
    st.requests(rng, rng.integers(0, nrec, 600))
    hot = rng.integers(0, nrec, 24)
    st.requests(rng, rng.choice(hot, 800))
    st.requests(rng, np.arange(nrec))         # sequential
    st.barrier()
    st.memcrc(14 * 37 + 5, 300)               # read-back after rays, across records
    res = check(node_bin, tmp_path, st, bp=30, seed=3)
    assert res["misses"] > 300 and res["hits"] > 300
    # hits overtake misses: some responses leave out of request order
    assert any(b < a for a, b in zip(res["order"], res["order"][1:]))


def test_pinned_in_order(node_bin, tmp_path):
    rng = np.random.default_rng(2)
    st = Stream(14, 0)
    st.upload(rng, 40)
    st.requests(rng, rng.integers(0, 8, 300), gaps=False)
    res = check(node_bin, tmp_path, st, bp=0)
    assert res["misses"] == 0
    assert res["order"] == sorted(res["order"])


def test_conflicts_and_reupload(node_bin, tmp_path):
    rng = np.random.default_rng(3)
    st = Stream(14, 0)
    st.upload(rng, 200)
    same_line = 8 + 32 * np.arange(6)         # all map to line 8
    st.requests(rng, rng.choice(same_line, 200))
    st.requests(rng, np.repeat(rng.integers(0, 200, 50), 3))
    st.barrier()
    st.upload(rng, 200)                       # other contents: no stale line may answer
    st.memcrc(0, 100)
    st.requests(rng, rng.integers(0, 200, 400))
    res = check(node_bin, tmp_path, st, bp=50, seed=7)
    assert res["misses"] > 100


def test_flush_drops_owed(node_bin, tmp_path):
    rng = np.random.default_rng(4)
    st = Stream(14, 0)
    st.upload(rng, 200)
    for _ in range(5):
        st.requests(rng, rng.integers(8, 200, 12), gaps=False)
        st.flush()
        st.barrier()
        st.requests(rng, rng.integers(0, 200, 30))
        st.barrier()
    check(node_bin, tmp_path, st, bp=20)


@pytest.mark.slow
@pytest.mark.parametrize("rec_words,hdr", [(8, 3), (13, 0), full(2, 0), full(3, 0)])
def test_other_layouts(tmp_path, rec_words, hdr):
    """q16 node records after a 3-word header; triangle records (13 words); the indexed
    layout's index records (2 words) and vertices (3 words, at a 4-word stride)."""
    binary = build(rec_words=rec_words, hdr=hdr, lines=16, pin=4, misses=2)
    rng = np.random.default_rng(rec_words)
    st = Stream(rec_words, hdr)
    st.upload(rng, 150)
    st.memcrc(0, 3 * rec_words + 2)           # the header words included
    st.requests(rng, rng.integers(0, 150, 500))
    res = check(binary, tmp_path, st, bp=30)
    assert res["misses"] > 100


@pytest.mark.slow
@pytest.mark.full           # its own simulator build (~3 min); misses and evictions of the
def test_sdram_board_bit_exact_with_misses():   # caches alone: test_random_and_hot and above
    """The simulated ULX3S-85F (SDRAM model under rtunit_top, MEM_STYLE 2) with deliberately
    small caches (16 lines each, 4 pinned nodes), so that a small scene misses and evicts: the
    results through the link are bit for bit the golden model's, the upload's MEMCRC check
    reads the scene back from SDRAM, and STATS counts one cache hit or miss per record the
    core fetched (rt_rec_words asks once per record it does not hold already)."""
    from rtunit import config
    from rtunit.model import golden
    from rtunit import protocol as P
    from rtunit.model.bvh import scene_words
    from rtunit.scenes.camera import random_rays
    from rtunit.link.device import Device
    from rtunit.scenes.mesh import builtin
    from rtunit.link.simulator import Simulator

    b = config.BOARDS["ulx3s-85f"]
    prec = config.precision(b.precision)
    small = {"SD_NODE_LINES": 16, "SD_TRI_LINES": 16, "SD_NODE_PIN": 4, "SD_TRI_PIN": 0,
             "SD_VTX_LINES": 16}
    with Simulator(board=b, params=small, name="ulx3s-85f-smallcache") as s, \
            Device(s.url, baud=b.baud, timeout=60) as d:
        info = d.info()
        assert (info.node_capacity, info.tri_capacity) == (b.node_records(), b.tri_cap)
        assert info.tri_layout == P.TRI_LAYOUT[b.tri_layout()]
        assert info.vtx_capacity == b.vtx_records() > 0
        mesh = builtin("sphere:2")
        m, rays = mesh.device_frame(random_rays(mesh, 160, seed=5), prec.exp_w, prec.man_w)
        packed = scene_words(m, prec.fmt, stack_depth=info.stack_depth,
                             intersector=prec.intersector, quantized=prec.quantized)
        assert packed.n_records > 16 + 4 and packed.n_tris > 16      # more than the caches
        d.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        recs = golden.rays_to_words(rays, prec.fmt)
        recs["flags"][::5] = P.RAY_ANY_HIT
        d.stats(clear=True)
        got = d.trace(recs)
        st = d.stats()
        # ABORT right behind a RAYS frame (rays in the core, line fills and the triangle
        # gather under way): nothing stale may come back, the next trace is still exact
        wire = np.zeros(P.RAYS_PER_FRAME, P.RAY_DTYPE)
        for k in P.RAY_DTYPE.names:
            wire[k] = recs[k][:P.RAYS_PER_FRAME]
        d._send(P.CMD["RAYS"], wire.tobytes())
        d.abort()
        again = d.trace(recs)
    want = golden.trace(packed.node_words, packed.tri_words, recs, prec.fmt,
                        stack_depth=info.stack_depth, intersector=prec.intersector,
                        quantized=prec.quantized)
    for k in P.HIT_DTYPE.names:
        assert np.array_equal(got[k], want[k]), k
        assert np.array_equal(again[k], want[k]), k
    assert got["flags"].any() and (got["prim"][(got["flags"] & P.HIT_FLAG) != 0] > 0).any()
    # rt_rec_words keeps the last record: only a ray's first fetch can repeat the record the
    # ray before fetched last (a well-formed BVH never fetches one record twice in a row);
    # an indexed triangle is four lookups (its index record and three vertices)
    per_tri = 4 if info.tri_layout == P.TRI_LAYOUT["indexed"] else 1
    for mem, steps, per in (("node", "node_visits", 1), ("tri", "tri_tests", per_tri)):
        asked = st[f"{mem}_hits"] + st[f"{mem}_misses"]
        assert per * (st[steps] - len(recs)) <= asked <= per * st[steps] and asked > 0, mem
    assert st["node_misses"] > 0 and st["tri_misses"] > 0 and st["node_hits"] > 0

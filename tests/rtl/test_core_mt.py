"""The many-rays-in-flight core (rt_core_mt) and its units.

- ``rt_rec_bram``: the record-port scene memory. Words uploaded in random order through the
  word-address port land where the packed layout puts them: the MEMCRC read-back returns
  every word by address (header words from their registers), and record requests with
  random idle cycles and backpressure return whole records, in order, with their tags; the
  exact word address -> (record, word) split is exercised on every address of node (14),
  q16 node (8 + 3 header words) and triangle (13) memories, including the last one. The
  word read port (WORD_PORT = 1, the frame unit's record-word reads) beside the record
  stream: every word read returns its word once, in order, with record requests idle or
  back to back (the word port waits at most a cycle, then the record port does) and under
  backpressure, and each word read costs the record stream at most one cycle.
- ``rt_core_mt`` (with rt_setup, rt_queue, rt_box_pipe and the triangle unit of each
  intersector: rt_tri_wt_pipe for watertight, rt_tri_pipe for Moller-Trumbore, on
  rt_rec_bram) in sim/bench_top.v: every result field of every ray equals ``golden.trace``'s, matched by id,
  with few contexts (4, so the free list runs dry and rays wait), a shallow stack (4: some
  rays overflow) and a small step budget (12: some rays end with BUDGET), random rays plus
  directed ones (invalid: NaN/inf origin, zero direction, tmax < tmin, NaN bound; any-hit;
  axis-parallel directions; tmin cuts), random backpressure on the hit stream and random
  refusals on both record ports; the run must contain rays of every flag so it can fail.
  The full-size configuration runs in tests/system/test_bench.py (``rtunit bench --core mt``).
- ``rt_setup``: validity, 1/d and the shear constants against golden; ``rt_queue``: order,
  count, multi-port pushes, the initial free list.
- ``ctx_ram`` (the contexts' memories): every read port returns the last word written to
  its address, a write visible from the next cycle; ``pipe_reg`` (the core's register
  stages): every word once, in order, under random valid and ready, one per cycle when the
  sink always takes.

``make test`` runs a reduced set (one format and the main shapes per unit); ``make
test-core-mt`` (RTUNIT_CORE_MT=full) adds the triangle memory shape, fp16 with 3 divider rows,
a deep 3-port queue and the core on q16 boxes (QBOX = 1: rt_q2f on the scene header), with
both intersectors, and a core with both units folded (BOX_FOLD 2, TRI_FOLD 3). The reduced
set has the 85F's folded triangle unit (TRI_FOLD 3).
"""

from __future__ import annotations

from pathlib import Path

import os

import numpy as np
import pytest

from conftest import full

import vsim
from rtunit.measure import bench
from rtunit.model import bvh, golden
from rtunit.scenes import camera
from rtunit.scenes import mesh as meshmod
from rtunit import protocol as P
from rtunit.model.softfloat import FloatFormat

FULL = os.environ.get("RTUNIT_CORE_MT") == "full"
REC_SOURCES = ["tests/tb/tb_rec_bram.v", "rtl/mem/rt_rec_bram.v"]


def run_rec_bram(tmp_path: Path, rec_words: int, hdr_words: int, cap: int, n_rq: int,
                 seed: int, idle: int, bp: int, n_wq: int = 0, word_port: int = 0):
    """Upload random words, read them back, request random records (and ``n_wq`` random
    words on the word read port); return everything (the word reads as ``rec_bram_words``
    gives them, after the others)."""
    rng = np.random.default_rng(seed)
    n_words = hdr_words + cap * rec_words
    aw = max(int(n_words - 1).bit_length(), 1)
    words = rng.integers(0, 1 << 32, n_words, dtype=np.uint64)
    order = rng.permutation(n_words)
    rq = rng.integers(0, cap, n_rq)
    rq[:3] = [0, cap - 1, cap - 1]                    # first and last record, twice in a row
    vsim.write_hex(tmp_path / "wr.hex", [(int(a) << 32) | int(words[a]) for a in order], 64)
    vsim.write_hex(tmp_path / "rq.hex", rq, 32)
    wq = rng.integers(0, n_words, max(n_wq, 2))
    wq[:2] = [0, n_words - 1]
    vsim.write_hex(tmp_path / "wq.hex", wq, 32)
    binary = vsim.build("tb_rec_bram", "tb_rec_bram", REC_SOURCES,
                        params={"REC_WORDS": rec_words, "HDR_WORDS": hdr_words, "CAP": cap,
                                "AW": aw, **({"WORD_PORT": 1} if word_port else {})})
    out = tmp_path / "out.txt"
    vsim.run(binary, {"wr": tmp_path / "wr.hex", "rq": tmp_path / "rq.hex", "out": out,
                      "nwr": n_words, "nw": n_words, "nrq": n_rq, "seed": seed, "idle": idle,
                      "bp": bp, "wq": tmp_path / "wq.hex", "nwq": n_wq})
    lines = out.read_text().split("\n")
    back = [int(ln.split()[1], 16) for ln in lines if ln.startswith("m ")]
    resp = [(int(ln.split()[1], 16), int(ln.split()[2], 16)) for ln in lines
            if ln.startswith("r ")]
    hdr = next(int(ln.split()[1], 16) for ln in lines if ln.startswith("h "))
    cycles = next(int(ln.split()[1]) for ln in lines if ln.startswith("cycles"))
    wresp = [(int(ln.split()[1], 16), int(ln.split()[2], 16), int(ln.split()[3]))
             for ln in lines if ln.startswith("w ")]
    rec_bram_words.last = (wq[:n_wq], wresp)
    return words, rq, back, resp, hdr, cycles


def rec_bram_words():
    """The last run's word reads: (addresses requested, [(address, word, cycle)] answered)."""
    return rec_bram_words.last


def record_int(words: np.ndarray, hdr_words: int, rec_words: int, i: int) -> int:
    """Record i of a packed memory as one integer, word k at bits 32k."""
    base = hdr_words + i * rec_words
    return sum(int(words[base + k]) << (32 * k) for k in range(rec_words))


@pytest.mark.slow
@pytest.mark.parametrize("rec_words,hdr_words,cap", [
    (P.NODE_WORDS, 0, 37), (P.QNODE_WORDS, P.QHEADER_WORDS, 45)]
    + ([(P.TRI_WORDS, 0, 64)] if FULL else []))
def test_rec_bram(tmp_path, rec_words, hdr_words, cap):
    words, rq, back, resp, hdr, _ = run_rec_bram(tmp_path, rec_words, hdr_words, cap,
                                                 n_rq=400, seed=rec_words, idle=30, bp=40)
    assert back == [int(w) for w in words]                       # every word by address
    assert [t for t, _ in resp] == list(range(len(rq)))          # in order, tags carried
    assert [d for _, d in resp] == [record_int(words, hdr_words, rec_words, i) for i in rq]
    want_hdr = sum(int(words[k]) << (32 * k) for k in range(hdr_words))
    assert hdr == want_hdr


def test_rec_bram_one_record_per_cycle(tmp_path):
    _, rq, _, resp, _, cycles = run_rec_bram(tmp_path, P.NODE_WORDS, 0, 16, n_rq=300, seed=5,
                                             idle=0, bp=0)
    assert len(resp) == len(rq)
    assert cycles <= len(rq) + 3                                 # two-cycle latency, no gaps


@pytest.mark.parametrize("idle,bp", [(30, 40), (0, 0)])
def test_rec_bram_word_port(tmp_path, idle, bp):
    n_rq, n_wq = 300, 60
    words, rq, _, resp, _, cycles = run_rec_bram(tmp_path, P.TRI_WORDS, 0, 40, n_rq=n_rq,
                                                 seed=11 + idle, idle=idle, bp=bp, n_wq=n_wq,
                                                 word_port=1)
    assert [t for t, _ in resp] == list(range(n_rq))             # the record stream intact
    assert [d for _, d in resp] == [record_int(words, 0, P.TRI_WORDS, i) for i in rq]
    wq, wresp = rec_bram_words()
    assert [a for a, _, _ in wresp] == [int(a) for a in wq]       # every word read, once
    assert [d for _, d, _ in wresp] == [int(words[a]) for a in wq]
    if idle == 0:
        # back to back: each word read takes the record stream's slot at most once, and
        # the stream does not starve the word port (every word read while it runs)
        assert n_rq < cycles <= n_rq + n_wq + 3
        assert wresp[-1][2] < cycles


# ------------------------------------------------------------------------------ rt_core_mt
MT_SMALL = {"CORE": 1, "EXP_W": 8, "MAN_W": 23, "N_CTX": 4, "STACK_DEPTH": 4,
            "INTERSECTOR": 1, "STEP_BUDGET": 12}


def directed_rays(m, n: int, seed: int) -> np.ndarray:
    """(n + 12, 8) float64 rays: random ones around ``m`` and the hard cases."""
    rng = np.random.default_rng(seed)
    r = camera.random_rays(m, n, seed=seed)
    c = m.vertices.mean(0)
    extra = []
    for bad in ([np.nan, 0, 0, 1, 0, 0], [np.inf, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 0],
                [0, 0, 0, 0, -np.inf, 0], [0, 0, 0, np.nan, 1, 0]):
        extra.append([*bad, 0.0, np.inf])
    extra.append([*(c - [5, 0, 0]), 1, 0, 0, 3.0, 1.0])              # tmax < tmin
    extra.append([*(c - [5, 0, 0]), 1, 0, 0, np.nan, np.inf])        # NaN bound
    for ax in range(3):                                               # axis-parallel, at c
        o = c.copy()
        o[ax] -= 5
        d = np.zeros(3)
        d[ax] = 1
        extra.append([*o, *d, 0.0, np.inf])
    extra.append([*(c - [5, 0.01, 0]), 1, 0, 0, 5.0, np.inf])         # starts inside
    extra.append([*(c - [5, 0, 0.02]), 1, 1e-3, 0, 0.0, 4.0])         # cut short
    return np.vstack([r, np.array(extra)[rng.permutation(len(extra))]])


# (intersector, QBOX, ADD_STAGES, BOX_FOLD, TRI_FOLD); `make test` runs the 85F's triangle
# unit, `make test-full` (marker full) the four, `make test-core-mt` seven
CORE_MT_CONFIGS = ([("watertight", 0, 2, 1, 1), ("mt", 0, 2, 1, 1), ("watertight", 0, 3, 1, 1),
                    ("watertight", 0, 2, 1, 3)]                 # the 85F's triangle unit
                   + ([("watertight", 1, 2, 1, 1), ("mt", 1, 2, 1, 1), ("mt", 0, 2, 2, 3)]
                      if FULL else []))
CORE_MT_FULL_ONLY = [("watertight", 0, 2, 1, 1), ("mt", 0, 2, 1, 1), ("watertight", 0, 3, 1, 1)]


@pytest.mark.slow
@pytest.mark.parametrize("isect,qbox,add,box_fold,tri_fold",
                         [full(*c) if c in CORE_MT_FULL_ONLY and not FULL else c
                          for c in CORE_MT_CONFIGS],
                         ids=["-".join(map(str, c)) for c in CORE_MT_CONFIGS])
def test_core_mt_bit_exact_small_config(tmp_path, isect, qbox, add, box_fold, tri_fold):
    f = FloatFormat(8, 23)
    m = meshmod.builtin("sphere")
    packed = bvh.scene_words(m, f, intersector=isect, quantized=bool(qbox))
    recs = golden.rays_to_words(directed_rays(m, 400, seed=3), f)
    recs["flags"][::5] = P.RAY_ANY_HIT
    params = {**MT_SMALL, "INTERSECTOR": P.INTERSECTOR[isect], "QBOX": qbox, "ADD_STAGES": add}
    params.update({k: v for k, v in (("BOX_FOLD", box_fold), ("TRI_FOLD", tri_fold)) if v != 1})
    hits, cnt = bench.run_core(packed, recs, params, tmp_path,
                               stalls={"bp": 30, "mstall": 25, "seed": 7})
    want = golden.trace(packed.node_words, packed.tri_words, recs, f,
                        stack_depth=MT_SMALL["STACK_DEPTH"], intersector=isect,
                        step_budget=MT_SMALL["STEP_BUDGET"], quantized=bool(qbox))
    for name, flag in P.SPEC["hit_flags"].items():
        assert np.any(want["flags"] & flag), name          # the run covers every flag
    assert np.any((recs["flags"] & P.RAY_ANY_HIT) & (want["flags"] & P.HIT_FLAG))
    assert bench.bit_exact(hits, want)
    assert not np.array_equal(hits["id"], want["id"])      # results did leave out of order
    assert cnt["visits"] == int(want["nodes"].sum())
    assert cnt["tests"] == int(want["tris"].sum())


# ------------------------------------------------------------------------------ rt_setup
SETUP_SOURCES = ["tests/tb/tb_rt_setup.v", "rtl/core/rt_setup.v", "rtl/fp/fp_div_pipe.v",
                 "rtl/fp/fp_cmp.v"]


@pytest.mark.parametrize("fmt,rows", [("fp32", 1)] + ([("fp16", 3)] if FULL else []))
def test_rt_setup(tmp_path, fmt, rows):
    """Validity, 1/d and the shear constants of every ray equal golden's, in order, with the
    context ids carried; random and directed rays (the invalid kinds, zero and infinite
    components, ties between |d| components, negative d_kz), random stalls."""
    exp_w, man_w = {"fp32": (8, 23), "fp16": (5, 10)}[fmt]
    f = FloatFormat(exp_w, man_w)
    m = meshmod.builtin("sphere")
    rays = directed_rays(m, 300, seed=11)
    rng = np.random.default_rng(4)
    ties = rng.choice([-1.0, 1.0], (40, 3)) * rng.choice([1.0, 2.0], (40, 3))   # |d| ties
    zeros = rng.normal(size=(40, 3)) * (rng.random((40, 3)) < 0.5)               # zero parts
    extra = np.hstack([np.zeros((80, 3)), np.vstack([ties, zeros]),
                       np.tile([0.0, np.inf], (80, 1))])
    recs = golden.rays_to_words(np.vstack([rays, extra]), f)
    (tmp_path / "rays.hex").write_text(bench.ray_hex(recs))
    binary = vsim.build("tb_rt_setup", "tb_rt_setup", SETUP_SOURCES,
                        params={"EXP_W": exp_w, "MAN_W": man_w, "DIV_ROWS": rows})
    out = tmp_path / "out.hex"
    vsim.run(binary, {"in": tmp_path / "rays.hex", "out": out, "n": len(recs), "seed": 3,
                      "idle": 30, "bp": 40})
    res = vsim.read_hex(out)
    assert len(res) == len(recs)
    col = lambda r, k: (r >> (32 * (4 - k))) & ((1 << f.width) - 1)   # noqa: E731
    o = np.stack([recs["ox"], recs["oy"], recs["oz"]], 1).astype(np.uint64)
    d = np.stack([recs["dx"], recs["dy"], recs["dz"]], 1).astype(np.uint64)
    bad = golden.invalid_rays(f, o, d, recs["tmin"].astype(np.uint64),
                              recs["tmax"].astype(np.uint64))
    assert bad.any() and not bad.all()
    inv = f.div(np.full(d.shape, f.one, dtype=np.uint64), d)
    kx, ky, kz, sx, sy, _ = golden.shear_setup(f, d)
    for i, r in enumerate(res):
        top = r >> 160
        assert top >> 8 == i % 32                                     # ctx, in order
        assert bool(top >> 6 & 1) == bad[i], i
        if bad[i]:
            continue
        assert (top & 3, top >> 2 & 3, top >> 4 & 3) == (kx[i], ky[i], kz[i]), i
        assert [col(r, k) for k in range(5)] == [*inv[i], sx[i], sy[i]], i


# ------------------------------------------------------------------------------ rt_queue
@pytest.mark.parametrize("nin,depth,init", [(4, 8, 0), (1, 4, 1)] + ([(3, 32, 0)] if FULL else []))
def test_rt_queue(tmp_path, nin, depth, init):
    """Words leave in the order they were pushed (ports of one cycle in port order), none
    lost or doubled, the count is exact and never above DEPTH; INIT_FULL starts with
    0 .. DEPTH-1."""
    binary = vsim.build("tb_rt_queue", "tb_rt_queue", ["tests/tb/tb_rt_queue.v",
                                                       "rtl/core/rt_queue.v"],
                        params={"NIN": nin, "DEPTH": depth, "INIT_FULL": init})
    out = tmp_path / "q.txt"
    vsim.run(binary, {"out": out, "n": 3000, "seed": nin + depth, "push": 35,
                      "pop": 55 if nin > 1 else 40})
    ev = [ln.split() for ln in out.read_text().split("\n") if ln]
    pushed = list(range(depth)) if init else []
    taken, model = [], depth if init else 0
    for kind, v in ev:
        v = int(v)
        if kind == "c":
            assert v == model and v <= depth
        elif kind == "p":
            pushed.append(v)
            model += 1
        else:
            taken.append(v)
            model -= 1
    assert len(taken) > 500 and taken == pushed[:len(taken)]


# ------------------------------------------------------------------------------ ctx_ram, pipe_reg
def run_ctx_lib(tmp_path: Path, pop: int, seed: int):
    """Drive ctx_ram and pipe_reg at random (tests/tb/tb_ctx_ram.v); return the log lines."""
    binary = vsim.build("tb_ctx_ram", "tb_ctx_ram", ["tests/tb/tb_ctx_ram.v",
                                                     "rtl/lib/ctx_ram.v", "rtl/lib/pipe_reg.v"])
    out = tmp_path / "lib.txt"
    vsim.run(binary, {"out": out, "n": 3000, "seed": seed, "we": 50, "push": 70, "pop": pop})
    return [ln.split() for ln in out.read_text().split("\n") if ln]


@pytest.mark.parametrize("pop", [60, 100])
def test_ctx_ram_and_pipe_reg(tmp_path, pop):
    ev = run_ctx_lib(tmp_path, pop, seed=pop)
    mem, reads, pushed, taken = {}, 0, [], []
    for e in ev:
        if e[0] == "r":
            port, a, d = map(int, e[1:])
            if a in mem:
                assert d == mem[a], (port, a)
                reads += 1
        elif e[0] == "w":
            mem[int(e[1])] = int(e[2])             # seen from the next cycle's reads on
        elif e[0] == "p":
            pushed.append(int(e[1]))
        else:
            taken.append(int(e[1]))
    assert reads > 5000 and len(mem) == 8
    assert len(taken) > 1000 and taken == pushed[:len(taken)] and len(pushed) - len(taken) <= 1
    if pop == 100:                                 # the sink always takes: no bubbles
        assert len(taken) >= len(pushed) - 1

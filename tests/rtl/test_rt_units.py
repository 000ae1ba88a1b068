"""rt_box (slab test) and rt_tri (Moller-Trumbore) on their own, against the golden model.

Each vector is one ray against one node record (rt_box) or one triangle record (rt_tri); the
testbench streams the record words with random gaps and takes the result with random delay,
and every output bit must equal rtunit.model.golden.box_test / tri_test. Vectors come from a real
BVH (rays over a generated mesh) plus directed hard cases: axis-parallel rays (1/d = +-inf),
origins on slab planes (0 * inf = NaN), inverted (empty) boxes, tmin > tbest, rays through
vertices and edges, parallel rays (det = 0), and uniformly random bit patterns. Formats: fp32
and a 20-bit float (6-bit exponent, 13-bit fraction).

Also: the conservative box test on rays that touch boxes at exactly one point (golden model in
fp16/fp20/fp32, RTL in fp32/fp20), the watertight intersector rt_tri_wt (with shear-setup
restarts and rays through shared grid edges), and the cycles per triangle test of both
intersectors. All three units run in tests/tb/tb_rt_unit.v (UNIT 0, 1, 2) on one rt_fpu.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
from rtunit.scenes import camera
from rtunit.model import golden
from rtunit.scenes import mesh as meshmod
from rtunit.model.bvh import scene_words
from rtunit.model.softfloat import FloatFormat

U64 = np.uint64
FORMATS = {"fp32": (8, 23), "fp20": (6, 13), "fp16": (5, 10)}


def pack_vectors(cols: list[np.ndarray]) -> list[int]:
    """20 columns of (N,) word arrays -> N 640-bit integers, column k at bits 32k."""
    n = len(cols[0])
    out = [0] * n
    for k, c in enumerate(cols):
        c = np.asarray(c, dtype=U64)
        for i in range(n):
            out[i] |= int(c[i]) << (32 * k)
    return out


UNIT_SOURCES = ["tests/tb/tb_rt_unit.v"]        # + the units it instantiates (vsim.build)
UNITS = {"rt_box": 0, "rt_tri": 1, "rt_tri_wt": 2}


def run_unit(tmp_path: Path, unit: str, vectors: list[int], fmt_name: str, stages: int,
             rf_style: int = 0, div_bits: int = 1, **plusargs) -> tuple[list[int], dict]:
    """Stream ``vectors`` through ``unit`` in tests/tb/tb_rt_unit.v (plusargs: seed, idle, bp,
    restart, settle, fstall; ``div_bits``: the rt_fpu divider's quotient bits per cycle).

    Returns the result lines and the latency summary (``hit``/``miss``: cycles per test from
    the first word accepted to the result, ``n_hit``/``n_miss``).
    """
    e, m = FORMATS[fmt_name]
    prm = {"UNIT": UNITS[unit], "EXP_W": e, "MAN_W": m, "ADD_STAGES": stages, "MUL_STAGES": stages,
           "RF_STYLE": rf_style, "DIV_BITS": div_bits}
    binary = vsim.build(unit, "tb_rt_unit", UNIT_SOURCES, params=prm)
    vsim.write_hex(tmp_path / "in.hex", vectors, 640)
    out = vsim.run(binary, {"in": tmp_path / "in.hex", "out": tmp_path / "out.hex",
                            "n": len(vectors), **plusargs})
    got = vsim.read_hex(tmp_path / "out.hex")
    assert len(got) == len(vectors)
    w = next(line for line in out.splitlines() if line.startswith("cycles")).split()
    hc, nh, mc, nm = int(w[2]), int(w[3]), int(w[5]), int(w[6])
    return got, {"hit": hc / max(nh, 1), "miss": mc / max(nm, 1), "n_hit": nh, "n_miss": nm}


def run_tb(tmp_path: Path, unit: str, vectors: list[int], fmt_name: str, stages: int,
           seed: int, idle: int, bp: int, rf_style: int = 0) -> list[int]:
    """``run_unit``'s result lines, with random gaps and backpressure."""
    return run_unit(tmp_path, unit, vectors, fmt_name, stages, rf_style,
                    seed=seed, idle=idle, bp=bp)[0]


def check_unit(tmp_path, unit: str, make_vectors, fmt_name: str, stages: int, seed: int,
               hit_range: tuple[float, float], rf_style: int = 0) -> None:
    """Run one unit on golden-model vectors (random idle and backpressure), compare bit for bit."""
    f = FloatFormat(*FORMATS[fmt_name])
    vectors, want, hit_rate = make_vectors(f, np.random.default_rng(seed))
    assert hit_range[0] < hit_rate < hit_range[1]      # the vectors exercise both outcomes
    got = run_tb(tmp_path, unit, vectors, fmt_name, stages, seed=stages, idle=30, bp=40,
                 rf_style=rf_style)
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    assert not bad, (f"{len(bad)} of {len(want)} differ; first {bad[0]}: "
                     f"rtl {got[bad[0]]:x} golden {want[bad[0]]:x}")


def random_bits(rng: np.random.Generator, f: FloatFormat, shape: tuple) -> np.ndarray:
    """Uniformly random ``f``-format bit patterns (NaNs, infinities, subnormals included)."""
    return rng.integers(0, 1 << 62, shape, dtype=np.int64).astype(U64) & U64((1 << f.width) - 1)


def scene_and_rays(f: FloatFormat, n: int, seed: int):
    m = meshmod.builtin("random", 300)
    packed = scene_words(m, f)
    rays = camera.random_rays(m, n, seed=seed)
    recs = golden.rays_to_words(rays, f)
    o = np.stack([recs["ox"], recs["oy"], recs["oz"]], 1).astype(U64)
    d = np.stack([recs["dx"], recs["dy"], recs["dz"]], 1).astype(U64)
    return m, packed, o, d, recs["tmin"].astype(U64), recs["tmax"].astype(U64)


# ------------------------------------------------------------------------------------ rt_box
def box_vectors(f: FloatFormat, rng: np.random.Generator):
    m, packed, o, d, tmin, tmax = scene_and_rays(f, 1500, seed=int(rng.integers(1 << 30)))
    n = len(o)
    nodes = packed.node_words.reshape(-1, 14).astype(U64)
    rec = nodes[rng.integers(0, len(nodes), n)][:, :12].copy()
    inv = f.div(np.full((n, 3), f.one, dtype=U64), d)
    tbest = tmax.copy()
    k = n // 6
    # axis-parallel rays: 1/d = +-inf, origins sometimes exactly on a slab plane
    ax = rng.integers(0, 3, k)
    inv[np.arange(k), ax] = np.where(rng.random(k) < 0.5, f.pos_inf, f.pos_inf | f._sign)
    on = rng.random(k) < 0.5
    o[np.arange(k)[on], ax[on]] = rec[np.arange(k)[on], 2 * ax[on]]
    # inverted boxes (an empty child)
    e = slice(k, 2 * k)
    for a in range(3):
        rec[e, 6 + 2 * a] = f.pos_inf
        rec[e, 7 + 2 * a] = f.pos_inf | f._sign
    # clipped intervals: tbest a finite distance, sometimes below tmin
    c = slice(2 * k, 3 * k)
    tbest[c] = f.from_float(rng.uniform(0, 2, k))
    tmin[c] = f.from_float(rng.uniform(0, 1, k))
    # uniformly random bit patterns (NaNs, infinities, subnormals included)
    r = slice(3 * k, 4 * k)
    rec[r] = random_bits(rng, f, (k, 12))
    o[r] = random_bits(rng, f, (k, 3))
    inv[r] = random_bits(rng, f, (k, 3))
    cols = [o[:, 0], o[:, 1], o[:, 2], inv[:, 0], inv[:, 1], inv[:, 2], tmin, tbest]
    cols += [rec[:, j] for j in range(12)]
    (tn0, tn1), (h0, h1) = golden.box_test(f, rec, o, inv, tmin, tbest)
    want = [(int(a) << 65) | (int(b) << 64) | (int(t1) << 32) | int(t0)
            for a, b, t1, t0 in zip(h1, h0, tn1, tn0)]
    return pack_vectors(cols), want, (h0 | h1).mean()


@pytest.mark.parametrize("fmt_name,stages", [("fp32", 2), ("fp32", 1), ("fp20", 3)])
def test_rt_box_matches_golden(tmp_path, fmt_name, stages):
    check_unit(tmp_path, "rt_box", box_vectors, fmt_name, stages, 10 + stages, (0.05, 0.95))


# ------------------------------------------------------------------------------------ rt_tri
def tri_vectors(f: FloatFormat, rng: np.random.Generator):
    m, packed, o, d, tmin, tmax = scene_and_rays(f, 1500, seed=int(rng.integers(1 << 30)))
    n = len(o)
    tris = packed.tri_words.reshape(-1, 13).astype(U64)
    pick = rng.integers(0, len(tris), n)
    tri = tris[pick][:, :12].copy()
    tbest = tmax.copy()
    # aim most rays at their triangle: barycentric points inside, on edges, on vertices, outside
    pf = f.to_float(tri)
    p0, e1, e2 = pf[:, 0:3], pf[:, 3:6], pf[:, 6:9]
    k = n // 8
    bu = rng.uniform(-0.2, 1.0, n)
    bv = rng.uniform(-0.2, 1.0, n)
    bu[:k], bv[:k] = rng.random(k), 0.0                          # on edge p0-p1
    bu[k:2 * k] = rng.random(k)
    bv[k:2 * k] = 1 - bu[k:2 * k]                                # on edge p1-p2
    bu[2 * k:3 * k], bv[2 * k:3 * k] = 0.0, 0.0                  # through vertex p0
    target = p0 + bu[:, None] * e1 + bv[:, None] * e2
    of = f.to_float(o)
    aimed = rng.random(n) < 0.8
    dirs = np.where(aimed[:, None], target - of, f.to_float(d))
    d = f.from_float(dirs)
    # parallel rays: d in the triangle's plane (det = 0 or nearly)
    p = slice(3 * k, 4 * k)
    d[p] = f.from_float(pf[p, 3:6] * rng.uniform(0.5, 2, (k, 1)))
    # tmin / tbest cuts
    c = slice(4 * k, 5 * k)
    tbest[c] = f.from_float(rng.uniform(0, 1.5, k))
    tmin[c] = f.from_float(rng.uniform(0, 1.0, k))
    # uniformly random bit patterns
    r = slice(5 * k, 6 * k)
    tri[r] = random_bits(rng, f, (k, 12))
    o[r] = random_bits(rng, f, (k, 3))
    d[r] = random_bits(rng, f, (k, 3))
    cols = [o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], tmin, tbest]
    cols += [tri[:, j] for j in range(12)]
    h, t, u, v = golden.tri_test(f, tri, o, d, tmin, tbest)
    want = [(int(hh) << 96) | (int(vv) << 64) | (int(uu) << 32) | int(tt)
            for hh, tt, uu, vv in zip(h, t, u, v)]
    return pack_vectors(cols), want, h.mean()


@pytest.mark.parametrize("fmt_name,stages,rf_style", [("fp32", 2, 0), ("fp32", 3, 0), ("fp20", 1, 0),
                                                    ("fp16", 2, 1), ("fp32", 1, 1)])
def test_rt_tri_matches_golden(tmp_path, fmt_name, stages, rf_style):
    """rt_tri on golden vectors; RF_STYLE 1 is the block-RAM register file (iCEBreaker)."""
    check_unit(tmp_path, "rt_tri", tri_vectors, fmt_name, stages, 20 + stages, (0.1, 0.9),
               rf_style=rf_style)


@pytest.mark.parametrize("fmt_name,stages,rf_style,div_bits", [("fp16", 2, 1, 2), ("fp32", 3, 0, 1)])
def test_rt_tri_fpu_stalls_match_golden(tmp_path, fmt_name, stages, rf_style, div_bits):
    """rt_tri bit for bit while its adder, multiplier and divider handshakes (requests and
    results) are blocked at random: the scoreboard's out-of-order write-back by tag (an
    adder result held back while multiplier results pass it), operations waiting on a
    result that is late, the issue stage held with its operands read. fp16 as on the
    iCEBreaker (block-RAM register file, 2-bit divider)."""
    f = FloatFormat(*FORMATS[fmt_name])
    vectors, want, hit_rate = tri_vectors(f, np.random.default_rng(60 + stages))
    assert 0.1 < hit_rate < 0.9
    got, _ = run_unit(tmp_path, "rt_tri", vectors, fmt_name, stages, rf_style, div_bits,
                      seed=7 + stages, idle=20, bp=30, fstall=35)
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    assert not bad, (f"{len(bad)} of {len(got)} differ; first {bad[0]}: "
                     f"rtl {got[bad[0]]:x} golden {want[bad[0]]:x}")


# --------------------------------------------------------------- conservative box test
def grazing_box_vectors(f: FloatFormat, rng: np.random.Generator, n: int = 600):
    """Rays that exactly graze both child boxes at one point, in exact arithmetic.

    Everything is dyadic with few bits (exact in fp16 and up): origin o, direction d with odd
    numerators (so 1/d is inexact), touch distance T and the point c = o + T*d. Child 0 is a
    box of zero thickness in one axis (a flat triangle's box) whose exit corner is c; child 1
    has full thickness, the ray enters it through one face at c and leaves through another at c.
    Exactly, both intervals are [T, T]; the device computes each slab distance as
    RNE(RNE(bound - o) * RNE(1/d)) with bound - o = T*d exact, so the distances scatter by an
    ulp or two around T and only a conservative test keeps both boxes.
    """
    o = rng.integers(-32, 33, (n, 3)) / 16.0
    d = (2 * rng.integers(1, 8, (n, 3)) + 1) / 8.0 * np.where(rng.random((n, 3)) < 0.5, -1, 1)
    T = rng.integers(1, 9, (n, 1)) / 4.0
    c = o + T * d
    w = rng.integers(1, 17, (n, 3)) / 8.0
    flat = rng.integers(0, 3, n)
    w0 = w.copy()
    w0[np.arange(n), flat] = 0.0
    pos = d > 0
    # child 0: the ray leaves every slab at c (exit face at c), zero width on axis `flat`
    lo0 = np.where(pos, c - w0, c)
    hi0 = np.where(pos, c, c + w0)
    # child 1: enters the slab of axis `ent` at c, leaves the slab of axis `ext` at c, and the
    # third slab contains c strictly
    ent = rng.integers(0, 3, n)
    ext = (ent + rng.integers(1, 3, n)) % 3
    lo1, hi1 = c - w, c + w
    r = np.arange(n)
    lo1[r, ent] = np.where(pos[r, ent], c[r, ent], c[r, ent] - w[r, ent])
    hi1[r, ent] = np.where(pos[r, ent], c[r, ent] + w[r, ent], c[r, ent])
    lo1[r, ext] = np.where(pos[r, ext], c[r, ext] - w[r, ext], c[r, ext])
    hi1[r, ext] = np.where(pos[r, ext], c[r, ext], c[r, ext] + w[r, ext])
    rec = np.empty((n, 12), dtype=U64)
    for a in range(3):
        rec[:, 2 * a], rec[:, 2 * a + 1] = f.from_float(lo0[:, a]), f.from_float(hi0[:, a])
        rec[:, 6 + 2 * a], rec[:, 7 + 2 * a] = f.from_float(lo1[:, a]), f.from_float(hi1[:, a])
    assert np.array_equal(f.to_float(rec[:, 0:6:2]), lo0) and np.array_equal(f.to_float(rec[:, 7:12:2]), hi1)
    ob = f.from_float(o)
    db = f.from_float(d)
    inv = f.div(np.full((n, 3), f.one, dtype=U64), db)
    tmin = np.zeros(n, dtype=U64)
    tbest = np.full(n, U64(f.pos_inf), dtype=U64)
    return rec, ob, inv, tmin, tbest


@pytest.mark.parametrize("fmt_name", ["fp32", "fp20", "fp16"])
def test_box_test_keeps_grazing_boxes_golden(fmt_name):
    """Exactly grazed boxes (zero-thickness flat box, face-to-face corner touch) always hit."""
    e, m = {"fp16": (5, 10), **FORMATS}[fmt_name]
    f = FloatFormat(e, m)
    rec, o, inv, tmin, tbest = grazing_box_vectors(f, np.random.default_rng(7))
    _, (h0, h1) = golden.box_test(f, rec, o, inv, tmin, tbest)
    _, (p0, p1) = golden.box_test(f, rec, o, inv, tmin, tbest, widen=False)
    lost = int((~p0).sum() + (~p1).sum())
    print(f"\n{fmt_name}: plain slab test loses {lost} of {2 * len(rec)} grazed boxes, "
          f"the widened one {int((~h0).sum() + (~h1).sum())}")
    assert h0.all() and h1.all()
    assert lost > 0                       # the vectors really sit on the rounding edge


@pytest.mark.parametrize("fmt_name,stages", [("fp32", 2), ("fp20", 3)])
def test_rt_box_grazing_matches_golden(tmp_path, fmt_name, stages):
    """The RTL box unit on the grazing vectors (same builds as test_rt_box_matches_golden)."""
    f = FloatFormat(*FORMATS[fmt_name])
    rec, o, inv, tmin, tbest = grazing_box_vectors(f, np.random.default_rng(30 + stages))
    cols = [o[:, 0], o[:, 1], o[:, 2], inv[:, 0], inv[:, 1], inv[:, 2], tmin, tbest]
    cols += [rec[:, j] for j in range(12)]
    (tn0, tn1), (h0, h1) = golden.box_test(f, rec, o, inv, tmin, tbest)
    assert h0.all() and h1.all()
    want = [(int(a) << 65) | (int(b) << 64) | (int(t1) << 32) | int(t0)
            for a, b, t1, t0 in zip(h1, h0, tn1, tn0)]
    got = run_tb(tmp_path, "rt_box", pack_vectors(cols), fmt_name, stages, seed=stages,
                 idle=30, bp=40)
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    assert not bad, (f"{len(bad)} of {len(want)} differ; first {bad[0]}: "
                     f"rtl {got[bad[0]]:x} golden {want[bad[0]]:x}")


# ------------------------------------------------------------------------------------ rt_tri_wt
def grid_shared_edge_vectors(f: FloatFormat, rng: np.random.Generator, n: int):
    """Rays through a shared edge of the grid, each against both triangles of that edge."""
    m = meshmod.builtin("grid", 8)
    packed = scene_words(m, f, intersector="watertight")
    tris = packed.tri_words.reshape(-1, 13).astype(U64)
    rec_of = np.empty(len(tris), dtype=np.int64)
    rec_of[tris[:, 12].astype(np.int64)] = np.arange(len(tris))
    fc = m.faces
    e = np.concatenate([fc[:, [0, 1]], fc[:, [1, 2]], fc[:, [2, 0]]])
    face = np.tile(np.arange(len(fc)), 3)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    k2 = key[order]
    same = np.all(k2[1:] == k2[:-1], axis=1)
    pairs = np.stack([face[order][:-1][same], face[order][1:][same]], 1)     # (E, 2) faces
    edges = k2[:-1][same]
    pick = rng.integers(0, len(pairs), n)
    s = rng.random(n)[:, None]
    tgt = m.vertices[edges[pick, 0]] * (1 - s) + m.vertices[edges[pick, 1]] * s
    dirs = rng.normal(size=(n, 3))
    dirs[:, 1] = np.where(rng.random(n) < 0.5, -1, 1) * (0.3 + np.abs(dirs[:, 1]))
    o = f.from_float(tgt - dirs)
    d = f.from_float(tgt - f.to_float(o))
    rows = []
    for j in range(2):
        rows.append(tris[rec_of[pairs[pick, j]]][:, :12])
    tri = np.concatenate(rows)
    o2, d2 = np.concatenate([o, o]), np.concatenate([d, d])
    return tri, o2, d2


def wt_vectors(f: FloatFormat, rng: np.random.Generator):
    """tri_vectors' cases on watertight records, plus rays through shared grid edges."""
    m, packed, o, d, tmin, tmax = scene_and_rays(f, 1200, seed=int(rng.integers(1 << 30)))
    packed = scene_words(m, f, intersector="watertight")
    n = len(o)
    tris = packed.tri_words.reshape(-1, 13).astype(U64)
    tri = tris[rng.integers(0, len(tris), n)][:, :12].copy()
    tbest = tmax.copy()
    pf = f.to_float(tri)
    p0, e1, e2 = pf[:, 0:3], pf[:, 3:6] - pf[:, 0:3], pf[:, 6:9] - pf[:, 0:3]
    k = n // 8
    bu = rng.uniform(-0.2, 1.0, n)
    bv = rng.uniform(-0.2, 1.0, n)
    bu[:k], bv[:k] = rng.random(k), 0.0                          # on edge p0-p1
    bu[k:2 * k] = rng.random(k)
    bv[k:2 * k] = 1 - bu[k:2 * k]                                # on edge p1-p2
    bu[2 * k:3 * k], bv[2 * k:3 * k] = 0.0, 0.0                  # through vertex p0
    target = p0 + bu[:, None] * e1 + bv[:, None] * e2
    aimed = rng.random(n) < 0.8
    d = f.from_float(np.where(aimed[:, None], target - f.to_float(o), f.to_float(d)))
    p = slice(3 * k, 4 * k)                                      # parallel to the plane
    d[p] = f.from_float(e1[p] * rng.uniform(0.5, 2, (k, 1)))
    c = slice(4 * k, 5 * k)                                      # tmin / tbest cuts
    tbest[c] = f.from_float(rng.uniform(0, 1.5, k))
    tmin[c] = f.from_float(rng.uniform(0, 1.0, k))
    r = slice(5 * k, 6 * k)                                      # random bit patterns
    tri[r] = random_bits(rng, f, (k, 12))
    o[r] = random_bits(rng, f, (k, 3))
    d[r] = random_bits(rng, f, (k, 3))
    z = slice(6 * k, 6 * k + k // 4)                             # zero / axis directions
    d[z] = 0
    d[z, 1] = f.from_float(rng.choice([-1.0, 1.0], k // 4))
    se_tri, se_o, se_d = grid_shared_edge_vectors(f, rng, 300)
    tri = np.concatenate([tri, se_tri])
    o = np.concatenate([o, se_o])
    d = np.concatenate([d, se_d])
    ns = len(se_o)
    tmin = np.concatenate([tmin, np.zeros(ns, dtype=U64)])
    tbest = np.concatenate([tbest, np.full(ns, U64(f.pos_inf), dtype=U64)])
    cols = [o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], tmin, tbest]
    cols += [tri[:, j] for j in range(12)]
    h, t, u, v = golden.tri_test_wt(f, tri, o, d, tmin, tbest)
    # a ray through a shared edge hits at least one of its two triangles
    half = ns // 2
    hs = h[n:]
    assert (hs[:half] | hs[half:]).all()
    want = [(int(hh) << 96) | (int(vv) << 64) | (int(uu) << 32) | int(tt) if hh else 0
            for hh, tt, uu, vv in zip(h, t, u, v)]
    return pack_vectors(cols), want, h.mean()


def mask_misses(words: list[int]) -> list[int]:
    """Result lines with t/u/v cleared on misses (rt_tri_wt leaves them undefined there)."""
    return [w if (w >> 96) & 1 else 0 for w in words]


@pytest.mark.parametrize("fmt_name,stages", [("fp32", 2), ("fp20", 1)])
def test_rt_tri_wt_matches_golden(tmp_path, fmt_name, stages):
    """rt_tri_wt bit for bit (hit; t, u, v of hits), random gaps, backpressure, restarts."""
    f = FloatFormat(*FORMATS[fmt_name])
    vectors, want, hit_rate = wt_vectors(f, np.random.default_rng(40 + stages))
    assert 0.1 < hit_rate < 0.9
    got, _ = run_unit(tmp_path, "rt_tri_wt", vectors, fmt_name, stages, seed=stages, idle=30,
                      bp=40, restart=30)
    got = mask_misses(got)
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    assert not bad, (f"{len(bad)} of {len(want)} differ; first {bad[0]}: "
                     f"rtl {got[bad[0]]:x} golden {want[bad[0]]:x}")


def test_intersector_cycles(tmp_path):
    """Cycles per triangle test of both intersectors (fp32, 2-stage units, no stalls).

    Measured from the first record word to the result, with the watertight shear setup done
    beforehand (+settle), as in the core where it overlaps the first node visits. Checks the
    watertight early reject: a miss costs less than a hit (no division).
    """
    f = FloatFormat(*FORMATS["fp32"])
    rng = np.random.default_rng(50)
    m, packed, o, d, tmin, tmax = scene_and_rays(f, 400, seed=5)
    res = {}
    for isect, name in ((0, "mt"), (1, "watertight")):
        unit = ("rt_tri", "rt_tri_wt")[isect]
        pk = scene_words(m, f, intersector=name)
        tris = pk.tri_words.reshape(-1, 13).astype(U64)
        tri = tris[rng.integers(0, len(tris), len(o))][:, :12]
        pf = f.to_float(tri)
        p1 = pf[:, 3:6] if isect else pf[:, 0:3] + pf[:, 3:6]
        tgt = (pf[:, 0:3] + p1) / 2 + rng.normal(0, 0.02, (len(o), 3))
        dd = f.from_float(tgt - f.to_float(o))
        cols = [o[:, 0], o[:, 1], o[:, 2], dd[:, 0], dd[:, 1], dd[:, 2], tmin, tmax]
        cols += [tri[:, j] for j in range(12)]
        _, cyc = run_unit(tmp_path, unit, pack_vectors(cols), "fp32", 2, seed=1, settle=200)
        res[name] = cyc
    print(f"\ncycles per triangle test (fp32, first word to result): "
          f"mt hit {res['mt']['hit']:.1f} miss {res['mt']['miss']:.1f}; "
          f"watertight hit {res['watertight']['hit']:.1f} miss {res['watertight']['miss']:.1f}")
    for r in res.values():
        assert r["n_hit"] > 20 and r["n_miss"] > 20
    assert res["watertight"]["miss"] < res["watertight"]["hit"]

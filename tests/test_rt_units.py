"""rt_box (slab test) and rt_tri (Moller-Trumbore) on their own, against the golden model.

Each vector is one ray against one node record (rt_box) or one triangle record (rt_tri); the
testbench streams the record words with random gaps and takes the result with random delay,
and every output bit must equal rtunit.golden.box_test / tri_test. Vectors come from a real
BVH (rays over a generated mesh) plus directed hard cases: axis-parallel rays (1/d = +-inf),
origins on slab planes (0 * inf = NaN), inverted (empty) boxes, tmin > tbest, rays through
vertices and edges, parallel rays (det = 0), and uniformly random bit patterns. Formats: fp32
and a 20-bit float (6-bit exponent, 13-bit fraction).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
from rtunit import camera, golden, mesh as meshmod
from rtunit.bvh import scene_words
from rtunit.softfloat import FloatFormat

U64 = np.uint64
FORMATS = {"fp32": (8, 23), "fp20": (6, 13)}


def pack_vectors(cols: list[np.ndarray]) -> list[int]:
    """20 columns of (N,) word arrays -> N 640-bit integers, column k at bits 32k."""
    n = len(cols[0])
    out = [0] * n
    for k, c in enumerate(cols):
        c = np.asarray(c, dtype=U64)
        for i in range(n):
            out[i] |= int(c[i]) << (32 * k)
    return out


UNIT_SOURCES = ["tests/tb/tb_rt_unit.v"] + [f"rtl/{s}.v" for s in
                                             ("rt_box", "rt_tri", "fp_add", "fp_mul", "fp_div", "fp_cmp")]
UNITS = {"rt_box": 0, "rt_tri": 1}


def run_tb(tmp_path: Path, unit: str, vectors: list[int], fmt_name: str, stages: int,
           seed: int, idle: int, bp: int) -> list[int]:
    """Stream ``vectors`` through ``unit`` in tests/tb/tb_rt_unit.v; return the result lines."""
    e, m = FORMATS[fmt_name]
    prm = {"UNIT": UNITS[unit], "EXP_W": e, "MAN_W": m, "ADD_STAGES": stages, "MUL_STAGES": stages}
    binary = vsim.build(unit, "tb_rt_unit", UNIT_SOURCES, params=prm)
    vsim.write_hex(tmp_path / "in.hex", vectors, 640)
    vsim.run(binary, {"in": tmp_path / "in.hex", "out": tmp_path / "out.hex",
                      "n": len(vectors), "seed": seed, "idle": idle, "bp": bp})
    got = vsim.read_hex(tmp_path / "out.hex")
    assert len(got) == len(vectors)
    return got


def check_unit(tmp_path, unit: str, make_vectors, fmt_name: str, stages: int, seed: int,
               hit_range: tuple[float, float]) -> None:
    """Run one unit on golden-model vectors (random idle and backpressure), compare bit for bit."""
    f = FloatFormat(*FORMATS[fmt_name])
    vectors, want, hit_rate = make_vectors(f, np.random.default_rng(seed))
    assert hit_range[0] < hit_rate < hit_range[1]      # the vectors exercise both outcomes
    got = run_tb(tmp_path, unit, vectors, fmt_name, stages, seed=stages, idle=30, bp=40)
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    assert not bad, (f"{len(bad)} of {len(want)} differ; first {bad[0]}: "
                     f"rtl {got[bad[0]]:x} golden {want[bad[0]]:x}")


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
    mask = U64((1 << f.width) - 1)
    rec[r] = rng.integers(0, 1 << 62, (k, 12), dtype=np.int64).astype(U64) & mask
    o[r] = rng.integers(0, 1 << 62, (k, 3), dtype=np.int64).astype(U64) & mask
    inv[r] = rng.integers(0, 1 << 62, (k, 3), dtype=np.int64).astype(U64) & mask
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
    mask = U64((1 << f.width) - 1)
    tri[r] = rng.integers(0, 1 << 62, (k, 12), dtype=np.int64).astype(U64) & mask
    o[r] = rng.integers(0, 1 << 62, (k, 3), dtype=np.int64).astype(U64) & mask
    d[r] = rng.integers(0, 1 << 62, (k, 3), dtype=np.int64).astype(U64) & mask
    cols = [o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], tmin, tbest]
    cols += [tri[:, j] for j in range(12)]
    h, t, u, v = golden.tri_test(f, tri, o, d, tmin, tbest)
    want = [(int(hh) << 96) | (int(vv) << 64) | (int(uu) << 32) | int(tt)
            for hh, tt, uu, vv in zip(h, t, u, v)]
    return pack_vectors(cols), want, h.mean()


@pytest.mark.parametrize("fmt_name,stages", [("fp32", 2), ("fp32", 3), ("fp20", 1)])
def test_rt_tri_matches_golden(tmp_path, fmt_name, stages):
    check_unit(tmp_path, "rt_tri", tri_vectors, fmt_name, stages, 20 + stages, (0.1, 0.9))

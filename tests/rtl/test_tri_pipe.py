"""rt_tri_pipe, the pipelined Moller-Trumbore unit, against the golden model.

One Moller-Trumbore triangle test per cycle (tests/tb/tb_pipe_unit.v, UNIT = 3, random idle
cycles on the input and backpressure on the output, stream protocol checked): its t, u, v
equal ``golden.tri_test``'s bit for bit for every ray (hit or not: the same operations run
on all of them) and its hit flag, completed by the caller's ``t < tbest``, equals golden's
hit. Cases: tests/rtl/test_rt_units.py's rt_tri vectors (real records of a random scene, rays
aimed inside, on edges and vertices, outside, parallel rays, tmin/tbest cuts, random bit
patterns); rays aimed just inside and just outside the edge tolerance (u, v = -tau * k,
u + v = 1 + tau * k); and rays exactly through the shared edges and vertices of the jittered
grid of rtunit.measure.numerics against every triangle around their target, near the origin, where
the two sides' roundings differ. fp32/fp20/fp16 and several depths; then one triangle per
cycle without stalls.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtunit.model import golden
from rtunit.measure import numerics
from rtunit.model.bvh import scene_words
from rtunit.model.softfloat import FloatFormat
from test_pipe_units import (FORMATS, TRI_CONFIGS, assert_tri_same, div_stages,
                             run_tri_unit)
from test_rt_units import tri_vectors
from conftest import full

U64 = np.uint64


def tri_latency(add: int, mul: int, man_w: int, rows: int) -> int:
    """rt_tri_pipe's latency: 5 adder and 3 multiplier layers and the divider."""
    return 5 * add + 3 * mul + div_stages(man_w, rows)


def unit_cases(f: FloatFormat, rng: np.random.Generator):
    """tests/rtl/test_rt_units.py's rt_tri cases as arrays: tri (M, 12), o, d (M, 3), tmin, tbest."""
    vec, _, _ = tri_vectors(f, rng)
    cols = np.array([[(x >> (32 * k)) & 0xFFFFFFFF for k in range(20)] for x in vec], dtype=U64)
    return cols[:, 8:20], cols[:, 0:3], cols[:, 3:6], cols[:, 6], cols[:, 7]


def tolerance_cases(f: FloatFormat, rng: np.random.Generator, n: int = 400, offsets=False):
    """Rays aimed at barycentric points k * tau outside (k > 0) and inside (k < 0) each of the
    three edges (k in +-0.5, +-1, +-1.5, +-3), from 1..3 triangle sizes away; with
    ``offsets`` also the (n,) k."""
    m = scene_words(numerics.jittered_grid(8), f)
    tri = m.tri_words.reshape(-1, 13).astype(U64)[rng.integers(0, m.n_tris, n)][:, :12]
    pf = f.to_float(tri)
    p0, e1, e2 = pf[:, 0:3], pf[:, 3:6], pf[:, 6:9]
    tau = golden.MT_EDGE_TOL_ULPS * 2.0 ** -f.man_w
    k = rng.choice([-3, -1.5, -1, -0.5, 0.5, 1, 1.5, 3], n) * tau
    s = rng.uniform(0.1, 0.9, n)
    edge = rng.integers(0, 3, n)
    bu = np.select([edge == 0, edge == 1], [-k, s], (1 - s) + k / 2)
    bv = np.select([edge == 0, edge == 1], [s, -k], s + k / 2)
    tgt = p0 + bu[:, None] * e1 + bv[:, None] * e2
    dirs = rng.normal(size=(n, 3))
    dirs[:, 1] = 0.5 + np.abs(dirs[:, 1])
    o = f.from_float(tgt + rng.uniform(0.25, 0.75, (n, 1)) * dirs)
    d = f.from_float(tgt - f.to_float(o))
    cases = tri, o, d, np.zeros(n, dtype=U64), np.full(n, U64(f.pos_inf))
    return (cases, k / tau) if offsets else cases


def shared_edge_cases(f: FloatFormat, n: int = 200):
    """Rays exactly through shared edges and vertices of the jittered grid near the origin
    (rtunit.measure.numerics.case_edges), each against every triangle around its target."""
    case = numerics.case_edges("e", 0.0, n, seed=9)
    packed = scene_words(case.mesh, f)
    tris = packed.tri_words.reshape(-1, 13).astype(U64)
    rec_of = np.empty(len(tris), dtype=np.int64)
    rec_of[tris[:, 12].astype(np.int64)] = np.arange(len(tris))
    recs = golden.rays_to_words(case.rays, f)
    o, d, tmin, tmax = golden.ray_fields(recs)
    ray, k = np.nonzero(case.cand >= 0)
    return (tris[rec_of[case.cand[ray, k]]][:, :12], o[ray], d[ray], tmin[ray], tmax[ray])


def mt_cases(f: FloatFormat, rng: np.random.Generator):
    parts = [unit_cases(f, rng), tolerance_cases(f, rng), shared_edge_cases(f)]
    return tuple(np.concatenate([p[j] for p in parts]) for j in range(5))


def run_mt(tmp_path, f: FloatFormat, fmt_name: str, cfg: tuple, cases, seed=1, idle=0, bp=0):
    """Stream cases through rt_tri_pipe; return (hit after the caller's t < tbest, t, u, v,
    tags, cycles)."""
    tri, o, d, tmin, tbest = cases
    cols = [o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], tmin]
    cols += [tri[:, j] for j in range(12)]
    return run_tri_unit(tmp_path, 3, f, fmt_name, cfg, cols, tbest, seed, idle, bp)


@pytest.mark.slow
@pytest.mark.parametrize("cfg", [c if c[0] == "fp32" else full(c) for c in TRI_CONFIGS], ids=[f"{c[0]}-add{c[1]}-mul{c[2]}-rows{c[3]}"
                                                  for c in TRI_CONFIGS])
def test_rt_tri_pipe_matches_golden(tmp_path, cfg):
    fmt_name = cfg[0]
    f = FloatFormat(*FORMATS[fmt_name])
    cases = mt_cases(f, np.random.default_rng(400 + cfg[1]))
    want = golden.tri_test(f, *cases)
    assert 0.1 < want[0].mean() < 0.9
    assert_tri_same(run_mt(tmp_path, f, fmt_name, cfg, cases, seed=cfg[1], idle=25, bp=35),
                    want)


def test_tolerance_cases_straddle_the_bound():
    """The directed tolerance rays really decide on the tolerance: golden says hit for most
    rays aimed tau/2 outside an edge and miss for most aimed 3 tau outside."""
    f = FloatFormat(*FORMATS["fp32"])
    cases, k = tolerance_cases(f, np.random.default_rng(3), 2000, offsets=True)
    hit = golden.tri_test(f, *cases)[0]
    assert hit[k == 0.5].mean() > 0.9 and hit[k == -0.5].mean() > 0.9
    assert hit[k == 3].mean() < 0.1


@pytest.mark.slow
def test_rt_tri_pipe_one_per_cycle(tmp_path):
    """Without stalls: n triangle tests in n + latency cycles (fp32, 2/2 stages, ROWS 1)."""
    f = FloatFormat(*FORMATS["fp32"])
    cases = mt_cases(f, np.random.default_rng(8))
    hit_w = golden.tri_test(f, *cases)[0]
    hit, _, _, _, _, cycles = run_mt(tmp_path, f, "fp32", TRI_CONFIGS[0], cases, seed=2)
    assert np.array_equal(hit, hit_w)
    assert cycles == len(hit_w) + tri_latency(2, 2, f.man_w, 1)

"""Watertightness and conservative traversal (GitHub issue #4).

On the built-in ``grid`` scene (a flat 32 x 32 grid, every interior edge and vertex shared,
see rtunit.scenes.mesh.grid) rays are shot exactly through interior vertices and through points of
interior edges:

- the watertight intersector, with the conservative box test, must never miss one of them, in
  every precision (golden model), and the RTL core must agree bit for bit (fp32, fp20);
- Moller-Trumbore, with its edge tolerance (golden.mt_edge_tol), must not miss one either
  (golden model, every precision; RTL core bit for bit in fp32 and fp20); its miss count with
  exact edge bounds is reported next to it, and the count the watertight test would have
  without the box widening (which shows the widening is what closes the last gaps at box
  corners).

A second test checks that the box test loses no hit in any configuration: every ray that a
float64 test of the device's own inputs says hits a triangle well inside (away from edges, not
grazing) must be reported as a hit by the traversal, in every precision, with both
intersectors, on scenes whose leaf boxes are flat (grid, cube).
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import full

from rtunit.model import golden
from rtunit.scenes import mesh as meshmod
from rtunit.model.bvh import scene_words
from rtunit.config import PRECISIONS
from test_rt_core import WT_PARAMS, assert_same, run_core

U64 = np.uint64


def grid_targets(m):
    """Interior vertices (V, 3) and interior edges as endpoint pairs (E, 3), (E, 3)."""
    f = m.faces
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    ue, cnt = np.unique(e, axis=0, return_counts=True)
    inner_e = ue[cnt == 2]                                   # shared by two triangles
    v = m.vertices
    lim = np.abs(v[:, [0, 2]]).max() * (1 - 1e-9)
    inner_v = np.nonzero((np.abs(v[:, 0]) < lim) & (np.abs(v[:, 2]) < lim))[0]
    return v[inner_v], v[inner_e[:, 0]], v[inner_e[:, 1]]


def rays_through_edges(m, f, rng, n):
    """Rays through interior vertices (1/3) and points k/8 along interior edges (2/3).

    Origins are random points 1..3 units away (rounded to the format), d = target - o in the
    format, so most rays pass exactly through their target at t = 1 (the rest within one
    rounding of it); all cross the plane well inside the grid. Returns (N, 8) float64 rays
    (exactly representable in ``f``) and the (N,) mask of exact ones.
    """
    pv, ea, eb = grid_targets(m)
    kv = n // 3
    tv = pv[rng.integers(0, len(pv), kv)]
    i = rng.integers(0, len(ea), n - kv)
    s = rng.integers(1, 8, n - kv)[:, None] / 8.0
    tgt = np.concatenate([tv, ea[i] + s * (eb[i] - ea[i])])
    dirs = rng.normal(size=(n, 3))
    dirs[:, 1] = np.where(rng.random(n) < 0.5, -1, 1) * (0.2 + np.abs(dirs[:, 1]))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    o = f.to_float(f.from_float(tgt - rng.uniform(1, 3, (n, 1)) * dirs))
    d = f.to_float(f.from_float(tgt - o))
    exact = np.all(d == tgt - o, axis=1)
    rays = np.concatenate([o, d, np.zeros((n, 1)), np.full((n, 1), np.inf)], axis=1)
    return rays, exact


def trace_misses(m, f, recs, intersector, widen=True):
    packed = scene_words(m, f, intersector=intersector)
    res = golden.trace(packed.node_words, packed.tri_words, recs, f, intersector=intersector,
                       widen_boxes=widen)
    return packed, res, (res["flags"] & 1) == 0


GRID = meshmod.builtin("grid")
N_EDGE_RAYS = 4000


@pytest.mark.parametrize("prec", list(PRECISIONS))
def test_watertight_never_misses_shared_edges(prec):
    f = PRECISIONS[prec].fmt
    rays, exact = rays_through_edges(GRID, f, np.random.default_rng(5), N_EDGE_RAYS)
    recs = golden.rays_to_words(rays, f)
    _, _, wt_miss = trace_misses(GRID, f, recs, "watertight")
    _, _, mt_miss = trace_misses(GRID, f, recs, "mt")
    _, _, wt_plain = trace_misses(GRID, f, recs, "watertight", widen=False)
    keep = golden.mt_edge_tol
    try:                                       # exact edge bounds u, v >= 0, u + v <= 1
        golden.mt_edge_tol = lambda fmt: (0, int(fmt.one))
        _, _, mt_exact = trace_misses(GRID, f, recs, "mt")
    finally:
        golden.mt_edge_tol = keep
    print(f"\n{prec}: {N_EDGE_RAYS} rays through interior edges/vertices ({int(exact.sum())} "
          f"exactly): misses watertight {int(wt_miss.sum())}, mt {int(mt_miss.sum())} "
          f"(exact edge bounds: {int(mt_exact.sum())}), watertight without box widening "
          f"{int(wt_plain.sum())}")
    assert exact.mean() > 0.5
    assert not wt_miss.any()
    assert not mt_miss.any()


@pytest.mark.slow
@pytest.mark.parametrize("prec,isect", [("fp32", "watertight"), full("fp20", "watertight"),
                                        full("fp32", "mt"), ("fp20", "mt")])
def test_watertight_core_rtl_never_misses(tmp_path, prec, isect):
    """The RTL core (either intersector) on the same kind of rays: bit for bit, no miss."""
    p = PRECISIONS[prec]
    f = p.fmt
    rays, _ = rays_through_edges(GRID, f, np.random.default_rng(6), 800)
    recs = golden.rays_to_words(rays, f)
    packed, want, miss = trace_misses(GRID, f, recs, isect)
    params = {**WT_PARAMS, "INTERSECTOR": int(isect == "watertight")}
    got, _ = run_core(tmp_path, packed, recs, seed=2, idle=10, bp=10, mem=10,
                      params={**params, "EXP_W": p.exp_w, "MAN_W": p.man_w})
    assert_same(got, want)
    assert not miss.any()


# ------------------------------------------------------------------ no lost interior hits
def device_corners(packed, f, intersector):
    """(T, 3, 3) float64 triangle corners as the device reads its records."""
    tri = f.to_float(packed.tri_words.reshape(-1, 13)[:, :9].astype(U64)).reshape(-1, 3, 3)
    if intersector == "mt":
        tri[:, 1] += tri[:, 0]
        tri[:, 2] += tri[:, 0]
    return tri


def well_inside_hits(o, d, corners, margin=0.05, min_cos=0.1):
    """Rays that hit some triangle well inside, by float64 Moller-Trumbore.

    A hit counts when all three barycentrics are >= ``margin``, t > 0, and the ray is not
    grazing (|cos| between d and the normal >= ``min_cos``). Returns an (N,) bool mask.
    """
    p0, e1, e2 = corners[:, 0], corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    nrm = np.cross(e1, e2)
    nn = np.linalg.norm(nrm, axis=1)
    out = np.zeros(len(o), dtype=bool)
    for s in range(0, len(o), 256):
        oo, dd = o[s:s + 256, None, :], d[s:s + 256, None, :]
        pv = np.cross(dd, e2)
        det = np.einsum("rtk,tk->rt", pv, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = oo - p0
            u = np.einsum("rtk,rtk->rt", tv, pv) / det
            qv = np.cross(tv, e1)
            v = np.einsum("rtk,rtk->rt", dd, qv) / det
            t = np.einsum("rtk,tk->rt", qv, e2) / det
            cos = np.abs(np.einsum("rtk,tk->rt", dd, nrm)) / (np.linalg.norm(dd, axis=2) * nn)
            ok = (u >= margin) & (v >= margin) & (1 - u - v >= margin) & (t > 0) & (cos >= min_cos)
        out[s:s + 256] = ok.any(axis=1)
    return out


def interior_rays(m, rng, n):
    """Rays aimed at random interior points of random faces, from all around the scene, a
    quarter of them axis-parallel (zero direction components)."""
    v, fc = m.vertices, m.faces
    tri = v[fc[rng.integers(0, len(fc), n)]]
    b = rng.dirichlet([2, 2, 2], n)
    tgt = np.einsum("ni,nik->nk", b, tri)
    dirs = rng.normal(size=(n, 3))
    ax = rng.random(n) < 0.25
    k = rng.integers(0, 3, n)
    dirs[ax] = 0.0
    dirs[ax, k[ax]] = rng.choice([-1.0, 1.0], int(ax.sum()))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    o = tgt - rng.uniform(0.5, 3, (n, 1)) * dirs
    return np.concatenate([o, dirs, np.zeros((n, 1)), np.full((n, 1), np.inf)], axis=1)


@pytest.mark.parametrize("scene", [pytest.param("grid:8", marks=pytest.mark.slow), "cube"])
def test_box_test_loses_no_interior_hit(scene):
    m = meshmod.builtin(scene)
    rays = interior_rays(m, np.random.default_rng(8), 1500)
    for prec, p in PRECISIONS.items():
        f = p.fmt
        recs = golden.rays_to_words(rays, f)
        o = f.to_float(np.stack([recs[c] for c in ("ox", "oy", "oz")], 1).astype(U64))
        d = f.to_float(np.stack([recs[c] for c in ("dx", "dy", "dz")], 1).astype(U64))
        for isect in ("mt", "watertight"):
            packed, res, miss = trace_misses(m, f, recs, isect)
            must = well_inside_hits(o, d, device_corners(packed, f, isect))
            assert must.mean() > 0.5, (prec, isect)            # the rays really aim inside
            lost = np.nonzero(must & miss)[0]
            assert len(lost) == 0, f"{prec}/{isect}: {len(lost)} interior hits lost, first ray {lost[0]}"

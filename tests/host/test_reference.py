"""Reference tracers: Embree vs the float64 brute force, ray ranges, t_f64, ulp distance."""

import numpy as np
import pytest

from rtunit.model import bvh as B
from rtunit.scenes import camera as C
from rtunit.scenes import mesh as M
from rtunit.renderer import reference as R

pytest.importorskip("embreex", reason="embreex (the Embree reference) is not installed")

SCENES = ["cube", "sphere:3", "grid:16", "random:1000", "demo:2"]
F32 = B.NumpyFP32()


@pytest.mark.parametrize("name", SCENES)
def test_embree_agrees_with_f64_brute_force(name):
    m = M.builtin(name)
    ps = B.scene_words(m, F32)
    rays = C.random_rays(m, 2000, seed=5)
    em = R.embree_trace(m, rays)
    bf = R.brute_f64(ps, rays)
    assert bf["hit"].mean() > 0.3
    assert (em["hit"] == bf["hit"]).mean() >= 0.999
    both = em["hit"] & bf["hit"]
    assert (em["prim"][both] == bf["prim"][both]).mean() >= 0.999
    # Where they agree on the face, t agrees to float32 precision.
    same = both & (em["prim"] == bf["prim"])
    assert np.median(R.ulp_diff_f32(em["t"][same], bf["t"][same])) <= 2
    assert (em["prim"][~em["hit"]] == -1).all() and np.isinf(em["t"][~em["hit"]]).all()


def test_embree_respects_tmin_and_tmax():
    m = M.builtin("sphere:3")          # every ray through the sphere meets it twice
    ps = B.scene_words(m, F32)
    rays = C.random_rays(m, 1500, seed=9, aimed=1.0)
    first = R.embree_trace(m, rays)
    h = first["hit"]
    assert h.mean() > 0.9
    # tmax just before the first hit: miss.  tmax just after: the same hit.
    r1 = rays[h].copy()
    r1[:, 7] = first["t"][h] * (1 - 1e-4)
    assert not R.embree_trace(m, r1)["hit"].any()
    r2 = rays[h].copy()
    r2[:, 7] = first["t"][h] * (1 + 1e-4)
    e2 = R.embree_trace(m, r2)
    assert (e2["prim"] == first["prim"][h]).mean() > 0.999
    # tmin past the first hit: the second (exit) hit, as the f64 brute force finds it.
    r3 = rays[h].copy()
    r3[:, 6] = first["t"][h] * (1 + 1e-4)
    e3 = R.embree_trace(m, r3)
    b3 = R.brute_f64(ps, r3)
    assert (e3["hit"] == b3["hit"]).mean() >= 0.999
    assert (e3["t"][e3["hit"]] > r3[e3["hit"], 6]).all()
    both = e3["hit"] & b3["hit"]
    assert (e3["prim"][both] == b3["prim"][both]).mean() >= 0.999
    assert (e3["prim"][both] != first["prim"][h][both]).mean() > 0.99


def test_t_f64_is_the_plane_parameter():
    m = M.builtin("random:500")
    rays = C.random_rays(m, 1000, seed=2)
    em = R.embree_trace(m, rays)
    t = R.t_f64(m, em["prim"], rays)
    assert np.isnan(t[~em["hit"]]).all()
    h = em["hit"]
    # The point o + t d lies on the face's plane (float64 residual).
    p = rays[h, 0:3] + t[h, None] * rays[h, 3:6]
    c = m.vertices[m.faces[em["prim"][h]]]
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.abs(np.einsum("ij,ij->i", p - c[:, 0], n)).max() < 1e-12
    assert np.median(R.ulp_diff_f32(t[h], em["t"][h])) <= 2


def test_ulp_diff_f32():
    one = np.float32(1.0)
    nxt = np.nextafter(one, np.float32(2))
    assert R.ulp_diff_f32(1.0, float(nxt)) == 1
    assert R.ulp_diff_f32(1.0, 1.0) == 0
    assert R.ulp_diff_f32(0.0, -0.0) == 0
    tiny = float(np.nextafter(np.float32(0), np.float32(1)))
    assert R.ulp_diff_f32(tiny, -tiny) == 2
    assert R.ulp_diff_f32([1.0, 2.0], [2.0, 1.0]).tolist() == [2 ** 23, 2 ** 23]
    assert R.ulp_diff_f32(np.nan, 1.0) >= 2 ** 62
    assert R.ulp_diff_f32(np.inf, float(np.finfo(np.float32).max)) == 1


def test_traverse_counts_and_overflow_flag():
    m = M.builtin("random:2000")
    ps = B.scene_words(m, F32)
    rays = C.random_rays(m, 500, seed=4)
    tr = R.traverse_f64(ps, rays)
    assert (tr["nodes"] >= 1).all()
    assert tr["max_stack"].max() >= 2
    # A stack smaller than the tree needs: overflows are flagged, never silent.
    small = R.traverse_f64(ps, rays, stack_depth=1)
    assert small["overflow"].any()
    assert (small["max_stack"] <= 1).all()
    ok = ~small["overflow"]
    assert np.array_equal(small["t"][ok], tr["t"][ok])

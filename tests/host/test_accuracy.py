"""The golden model (bit-identical to the RTL, see test_rt_core.py) against Embree and float64.

10,000 random rays per scene (the bunny when the shared test data is present, and generated
meshes): hit/miss must agree with embreex on >= 99.9% of rays, the primitive on >= 99.5% of the
rays both call a hit, and t must lie within a few fp32 ulps of a float64 recomputation.

The recomputation evaluates the same Moller-Trumbore distance t = (c.n)/(d.n), c = p0 - o, in
float64 from exactly the device's inputs (the fp32 ray and the stored triangle record), so what
is left is the error of the fp32 evaluation. That error is a few ulps times the problem's
condition number: a grazing ray (d.n small against |d||n|) or an origin close to the plane
amplifies the rounding of the dot products, in any fp32 implementation. The test therefore
bounds |t - t64| <= T_ULPS * (1 + |c||n|/|c.n| + |d||n|/|d.n|) ulps for every hit, and prints the
plain ulp distribution (median 1 ulp) and the distance to the mesh's own float64 geometry.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtunit.scenes import camera
from rtunit.model import golden
from rtunit.scenes import mesh as meshmod
from rtunit.model.bvh import scene_words
from rtunit.renderer.reference import embree_trace, t_f64, ulp_diff_f32
from rtunit import protocol as P
from rtunit.model.softfloat import FP32

N_RAYS = 10_000
T_ULPS = 4          # a few ulps per unit of condition number


def t_recomputed(packed, recs, prim):
    """float64 t of the device's inputs; returns (t64, condition number), each (N,)."""
    tri = packed.tri_words.reshape(-1, P.TRI_WORDS)
    rec_of_prim = np.zeros(int(tri[:, 12].max()) + 1, dtype=np.int64)
    rec_of_prim[tri[:, 12]] = np.arange(len(tri))
    t = FP32.to_float(tri[rec_of_prim[prim], :12].astype(np.uint64))
    p0, n = t[:, 0:3], t[:, 9:12]
    o = FP32.to_float(np.stack([recs["ox"], recs["oy"], recs["oz"]], 1).astype(np.uint64))
    d = FP32.to_float(np.stack([recs["dx"], recs["dy"], recs["dz"]], 1).astype(np.uint64))
    c = p0 - o
    tn = np.einsum("ij,ij->i", c, n)
    det = np.einsum("ij,ij->i", d, n)
    nn = np.linalg.norm(n, axis=1)
    kappa = (1 + np.linalg.norm(c, axis=1) * nn / np.abs(tn)
             + np.linalg.norm(d, axis=1) * nn / np.abs(det))
    return tn / det, kappa


def check_against_references(m, rays):
    packed = scene_words(m, FP32)
    recs = golden.rays_to_words(rays, FP32)
    dev = golden.hits_from_words(golden.trace(packed.node_words, packed.tri_words, recs, FP32), FP32)
    ref = embree_trace(m, rays)
    hit_agree = np.mean(dev["hit"] == ref["hit"])
    both = dev["hit"] & ref["hit"]
    prim_agree = np.mean(dev["prim"][both] == ref["prim"][both])
    h = dev["hit"]
    t64, kappa = t_recomputed(packed, recs[h], dev["prim"][h])
    ulps = ulp_diff_f32(dev["t"][h], t64)
    mesh_ulps = ulp_diff_f32(dev["t"][h], t_f64(m, dev["prim"], rays)[h])
    print(f"\n{len(rays)} rays: hit agree {hit_agree:.5f}, prim agree {prim_agree:.5f}; "
          f"t vs float64 of device inputs: ulps median {np.median(ulps):.0f} "
          f"p99 {np.percentile(ulps, 99):.0f}, worst ulps/condition {np.max(ulps / kappa):.2f}; "
          f"vs mesh geometry: median {np.median(mesh_ulps):.0f} p99 {np.percentile(mesh_ulps, 99):.0f}")
    assert 0.2 < h.mean() < 0.95           # the ray set tests both outcomes
    assert hit_agree >= 0.999
    assert prim_agree >= 0.995
    assert np.median(ulps) <= 1
    assert np.all(ulps <= T_ULPS * kappa)
    return ulps


@pytest.mark.parametrize("scene", ["sphere:4", "demo", "random:3000"])
def test_generated_meshes_agree_with_embree(scene):
    m = meshmod.builtin(scene)
    check_against_references(m, camera.random_rays(m, N_RAYS, seed=99))


def test_bunny_agrees_with_embree(bunny_path):
    m = meshmod.load_mesh(bunny_path)
    check_against_references(m, camera.random_rays(m, N_RAYS, seed=2027))

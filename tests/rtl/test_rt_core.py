"""rt_core (traversal + intersection) against the bit-exact golden model.

Every field of every result (hit flags, t, u, v, prim) and the per-ray step counts (node
records visited, triangle tests) must match rtunit.model.golden.trace bit for bit, with random gaps
on the ray stream, random backpressure on the results and random stalls on both memory ports.
Both intersectors: Moller-Trumbore (INTERSECTOR 0) and watertight (INTERSECTOR 1, scenes
packed with watertight triangle records).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import BUNNY, full

import vsim
from rtunit.scenes import camera
from rtunit.model import golden
from rtunit.scenes import mesh as meshmod
from rtunit import protocol as P
from rtunit.model.bvh import scene_words
from rtunit.model.softfloat import FP32


SOURCES = ["tests/tb/tb_rt_core.v", "rtl/core/rt_core.v", "rtl/core/rt_box.v", "rtl/core/rt_tri.v", "rtl/core/rt_mt_edge.v",
           "rtl/core/rt_tri_wt.v", "rtl/fp/rt_fpu.v", "rtl/fp/rt_q2f.v", "rtl/mem/scene_ram.v", "rtl/fp/fp_add.v", "rtl/fp/fp_mul.v", "rtl/fp/fp_div.v", "rtl/fp/fp_cmp.v"]


def ray_words_to_ints(recs: np.ndarray) -> list[int]:
    """Pack RAY_DTYPE records into the 296-bit stream word (LSB first: floats, id, flags)."""
    out = []
    fields = ("ox", "oy", "oz", "dx", "dy", "dz", "tmin", "tmax", "id")
    cols = [recs[f].astype(object) for f in fields]
    fl = recs["flags"].astype(object)
    for i in range(len(recs)):
        v = 0
        for k, c in enumerate(cols):
            v |= int(c[i]) << (32 * k)
        v |= int(fl[i]) << 288
        out.append(v)
    return out


def hit_ints_to_records(words: list[int]) -> np.ndarray:
    out = np.zeros(len(words), dtype=P.HIT_DTYPE)
    for i, w in enumerate(words):
        out[i] = (w & 0xFFFFFFFF, (w >> 32) & 0xFF, (w >> 40) & 0xFFFFFFFF, (w >> 72) & 0xFFFFFFFF,
                  (w >> 104) & 0xFFFFFFFF, (w >> 136) & 0xFFFFFFFF, (w >> 168) & 0xFFFF,
                  (w >> 184) & 0xFFFF)
    return out


def run_core(tmp_path: Path, packed, recs: np.ndarray, seed=1, idle=0, bp=0, mem=0,
             params: dict | None = None):
    """Run rays through the RTL core; return (HIT_DTYPE results, counters dict).

    ``params`` override the testbench parameters (EXP_W, MAN_W, INTERSECTOR, STACK_DEPTH,
    ADD_STAGES, MUL_STAGES, NODE_WORDS_CAP, TRI_WORDS_CAP; the capacities default to the
    scene's size rounded up to a power of two, at least 1024 words).
    """
    nw = 1 << max(10, int(np.ceil(np.log2(max(len(packed.node_words), 2)))))
    tw = 1 << max(10, int(np.ceil(np.log2(max(len(packed.tri_words), 2)))))
    prm = {"NODE_WORDS_CAP": nw, "TRI_WORDS_CAP": tw}
    prm.update(params or {})
    binary = vsim.build("rt_core", "tb_rt_core", SOURCES, params=prm)
    vsim.write_hex(tmp_path / "nodes.hex", packed.node_words, 32)
    vsim.write_hex(tmp_path / "tris.hex", packed.tri_words, 32)
    vsim.write_hex(tmp_path / "rays.hex", ray_words_to_ints(recs), 296)
    out = tmp_path / "hits.hex"
    vsim.run(binary, {"rays": tmp_path / "rays.hex", "nodes": tmp_path / "nodes.hex",
                      "tris": tmp_path / "tris.hex", "out": out, "n": len(recs), "seed": seed,
                      "idle": idle, "bp": bp, "mem": mem})
    lines = out.read_text().split("\n")
    words = [int(x, 16) for x in lines if x and not x.startswith("cycles")]
    tail = [x for x in lines if x.startswith("cycles")][0].split()
    counters = {tail[i]: int(tail[i + 1]) for i in range(0, len(tail), 2)}
    return hit_ints_to_records(words), counters


def assert_same(got: np.ndarray, want: np.ndarray):
    assert len(got) == len(want)
    for name in P.HIT_DTYPE.names:
        bad = np.nonzero(got[name] != want[name])[0]
        assert len(bad) == 0, (
            f"field {name} differs on {len(bad)} of {len(got)} rays; first ray {bad[0]}: "
            f"rtl {got[bad[0]]} golden {want[bad[0]]}")


def directed_rays(m) -> np.ndarray:
    """Hard cases: axis-parallel rays, zero components, origins inside the scene, tmin/tmax
    cuts, rays through vertices and edges, degenerate directions."""
    lo, hi = m.vertices.min(0), m.vertices.max(0)
    c = (lo + hi) / 2
    ext = float((hi - lo).max())
    rays = []
    for ax in range(3):
        for s in (-1.0, 1.0):
            d = np.zeros(3)
            d[ax] = s
            o = c - d * 2 * ext
            rays.append([*o, *d, 0.0, np.inf])
            rays.append([*c, *d, 0.0, np.inf])            # from inside
            rays.append([*(o + 0.01 * ext), *d, 0.0, ext])  # short tmax
    for v in m.vertices[m.faces[:8, 0]]:
        d = v - (c + 2 * ext)
        rays.append([*(c + 2 * ext), *d, 0.0, np.inf])        # through a vertex
        rays.append([*(c + 2 * ext), *d, 0.5, 2.0])           # tmin cut
    p = m.vertices[m.faces[:8, 0]] * 0.5 + m.vertices[m.faces[:8, 1]] * 0.5
    for v in p:
        d = v - (c - 2 * ext)
        rays.append([*(c - 2 * ext), *d, 0.0, np.inf])        # through an edge midpoint
    rays.append([*c, 0.0, 0.0, 0.0, 0.0, np.inf])             # zero direction
    rays.append([*c, 1e-30, 1.0, 1e-30, 0.0, np.inf])         # tiny (normal) components
    rays.append([*(c + 2 * ext), -1.0, -1.0, -1.0, 0.0, np.inf])
    rays.append([*(c + 2 * ext), -1.0, -1.0, -1.0, -10.0, np.inf])    # negative tmin
    rays.append([*(c - 2 * ext), 1.0, 1.0, 1.0, -1e3, -1.0])          # interval behind
    rays.append([*c, np.nan, 1.0, 0.0, 0.0, np.inf])                  # invalid: NaN direction
    rays.append([np.inf, *c[1:], 1.0, 0.0, 0.0, 0.0, np.inf])         # invalid: inf origin
    rays.append([*c, 1.0, 0.0, 0.0, 2.0, 1.0])                        # invalid: tmin > tmax
    rays.append([*c, 1.0, 0.0, 0.0, 0.0, np.nan])                     # invalid: NaN tmax
    return np.array(rays, dtype=np.float64)


def with_subnormals(recs: np.ndarray, fmt) -> np.ndarray:
    """Extra copies of the first rays with true subnormal bit patterns in their direction
    components (rays_to_words flushes subnormals, so they are written as bits): the core reads
    them as zero of their sign (DAZ), and an all-subnormal direction is a zero direction."""
    sub = recs[:8].copy()
    tiny = np.uint32(1 << (fmt.man_w - 1))                  # exponent field 0, fraction != 0
    sign = np.uint32(1 << (fmt.width - 1))
    sub["dx"][0::2] = tiny
    sub["dy"][1::2] = tiny | sign
    sub["dx"][:2] = tiny
    sub["dy"][:2] = tiny | sign
    sub["dz"][:2] = tiny
    sub["id"] += len(recs)
    return np.concatenate([recs, sub])


@pytest.mark.slow
# `make test` runs the random scene (the most varied); sphere and cube are in `make test-full`
@pytest.mark.parametrize("scene", [full("sphere"), "random", full("cube")])
def test_core_matches_golden_builtin(tmp_path, scene):
    m = meshmod.builtin(scene)
    packed = scene_words(m, FP32)
    rays = np.concatenate([camera.random_rays(m, 1500, seed=7), directed_rays(m)])
    recs = with_subnormals(golden.rays_to_words(rays, FP32), FP32)
    recs["flags"][::5] = P.RAY_ANY_HIT
    want = golden.trace(packed.node_words, packed.tri_words, recs, FP32)
    got, counters = run_core(tmp_path, packed, recs, seed=3, idle=30, bp=30, mem=20)
    assert_same(got, want)
    assert counters["visits"] == int(want["nodes"].sum())
    assert counters["tests"] == int(want["tris"].sum())
    assert want["flags"].astype(bool).any() and not want["flags"].astype(bool).all()
    invalid = (want["flags"] & P.SPEC["hit_flags"]["INVALID"]) != 0
    assert invalid.sum() == 7 and (want["nodes"][invalid] == 0).all()   # 5 directed + 2 subnormal


def self_pointing_scene(fmt):
    """A malformed one-record scene: record 0's child 0 is an inner node pointing back at
    record 0 (a box around everything), child 1 empty. A ray that enters it loops forever
    without a step budget."""
    from types import SimpleNamespace

    words = np.zeros(P.NODE_WORDS, dtype=np.uint32)
    big = fmt.from_float(np.array([-1e3, 1e3] * 3)).astype(np.uint32)
    words[0:6] = big
    words[6:12] = fmt.from_float(np.array([np.inf, -np.inf] * 3)).astype(np.uint32)
    words[12] = 0                                   # inner, child record 0
    words[13] = P.META_LEAF                         # empty leaf
    tris = np.zeros(P.TRI_WORDS, dtype=np.uint32)
    return SimpleNamespace(node_words=words, tri_words=tris)


@pytest.mark.slow
def test_core_step_budget_ends_a_cycle(tmp_path):
    """A self-pointing node ends every ray that enters it with the BUDGET flag after exactly
    STEP_BUDGET node visits; the core goes on with the next ray (bit for bit with golden)."""
    packed = self_pointing_scene(FP32)
    rays = np.array([[0, 0, -10, 0, 0, 1, 0, np.inf], [0, 0, -2e3, 1, 0, 0, 0, np.inf],
                     [0, 0, -10, 0, 0, 1, 0, np.inf]], dtype=np.float64)
    recs = golden.rays_to_words(rays, FP32)
    want = golden.trace(packed.node_words, packed.tri_words, recs, FP32, step_budget=40)
    got, _ = run_core(tmp_path, packed, recs, params={"STEP_BUDGET": 40})
    assert_same(got, want)
    budget = (got["flags"] & P.SPEC["hit_flags"]["BUDGET"]) != 0
    assert budget.tolist() == [True, False, True]
    assert got["nodes"].tolist() == [40, 1, 40]


@pytest.mark.slow
def test_core_stack_depth_and_pipeline_params(tmp_path):
    """Other pipeline depths, the block-RAM register file of rt_tri and a small stack
    (overflow flagged, never silent)."""
    m = meshmod.builtin("random")
    packed = scene_words(m, FP32)
    rays = camera.random_rays(m, 400, seed=11)
    recs = golden.rays_to_words(rays, FP32)
    for prm in ({"ADD_STAGES": 1, "MUL_STAGES": 1, "TRI_RF": 1},
                {"ADD_STAGES": 3, "MUL_STAGES": 3, "STACK_DEPTH": 2}):
        want = golden.trace(packed.node_words, packed.tri_words, recs, FP32,
                            stack_depth=prm.get("STACK_DEPTH", 32))
        got, _ = run_core(tmp_path, packed, recs, seed=5, idle=10, bp=50, mem=30, params=prm)
        assert_same(got, want)
    assert (want["flags"] & P.SPEC["hit_flags"]["OVERFLOW"]).any()


@pytest.mark.slow
@pytest.mark.full           # the shared bunny (not part of the project): the full tier
def test_core_matches_golden_bunny(tmp_path):
    """10,000 random rays over the bunny, bit for bit."""
    if not BUNNY.exists():
        pytest.skip(f"bunny not found at {BUNNY} (shared test data)")
    m = meshmod.load_mesh(BUNNY)
    packed = scene_words(m, FP32)
    rays = camera.random_rays(m, 10000, seed=2026)
    recs = golden.rays_to_words(rays, FP32)
    want = golden.trace(packed.node_words, packed.tri_words, recs, FP32)
    got, counters = run_core(tmp_path, packed, recs, seed=9, idle=5, bp=10, mem=5)
    assert_same(got, want)
    hit = (want["flags"] & 1) != 0
    assert 0.2 < hit.mean() < 0.95


WT_PARAMS = {"INTERSECTOR": 1, "NODE_WORDS_CAP": 1 << 15, "TRI_WORDS_CAP": 1 << 15}
"""One watertight fp32 build for every scene below (and tests/rtl/test_watertight.py)."""


@pytest.mark.parametrize("scene", ["sphere", "random", "cube",
                                   pytest.param("grid", marks=pytest.mark.slow)])
def test_core_watertight_matches_golden(tmp_path, scene):
    """The watertight core, bit for bit, on watertight-packed scenes (one build for all)."""
    m = meshmod.builtin(scene)
    packed = scene_words(m, FP32, intersector="watertight")
    rays = np.concatenate([camera.random_rays(m, 1000, seed=17), directed_rays(m)])
    recs = golden.rays_to_words(rays, FP32)
    recs["flags"][::7] = P.RAY_ANY_HIT
    want = golden.trace(packed.node_words, packed.tri_words, recs, FP32, intersector="watertight")
    got, counters = run_core(tmp_path, packed, recs, seed=4, idle=20, bp=30, mem=20,
                             params=WT_PARAMS)
    assert_same(got, want)
    assert counters["visits"] == int(want["nodes"].sum())
    assert counters["tests"] == int(want["tris"].sum())
    assert want["flags"].astype(bool).any() and not want["flags"].astype(bool).all()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["random", full("sphere")])      # sphere: `make test-full`
def test_core_quantized_boxes_match_golden(tmp_path, name):
    """q16 (QBOX=1): quantized node records through rt_q2f, paced fetches and the scene header,
    bit for bit against the golden model on the dequantized boxes, with memory stalls; every
    ray that hits in the fp32 scene still hits (outward rounding loses nothing)."""
    m = meshmod.builtin(name)
    packed = scene_words(m, FP32)
    rays = np.concatenate([camera.random_rays(m, 600, seed=13), directed_rays(m)])
    recs = golden.rays_to_words(rays, FP32)
    recs["flags"][::7] = P.RAY_ANY_HIT
    qpacked = scene_words(m, FP32, quantized=True)
    assert len(qpacked.node_words) == P.QHEADER_WORDS + P.QNODE_WORDS * packed.n_records
    want = golden.trace(qpacked.node_words, qpacked.tri_words, recs, FP32, quantized=True)
    got, counters = run_core(tmp_path, qpacked, recs, seed=9, idle=20, bp=30, mem=40,
                             params={"QBOX": 1})
    assert_same(got, want)
    assert counters["visits"] == int(want["nodes"].sum())
    exact = golden.trace(packed.node_words, packed.tri_words, recs, FP32)
    hit = exact["flags"] & P.HIT_FLAG
    assert (want["flags"][hit > 0] & P.HIT_FLAG).all()       # outward rounding loses no hit

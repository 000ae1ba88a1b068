"""Hard numerical cases through the real path (rtunit.measure.numerics; docs/numerics.md).

Host -> simulated serial link -> Verilated rtunit_top, closest-hit and any-hit, per case and
configuration. What must hold everywhere (every configuration and intersector, every case the
format can resolve): no NaN, flags exactly as the host's validate_rays predicts (INVALID with
0 node visits, never OVERFLOW or BUDGET), any-hit and closest-hit agree on hit/miss, no false
hit. With the watertight intersector, and with Moller-Trumbore in the fp32 formats, also no
hole and no wrong primitive. Reduced-precision Moller-Trumbore's holes and wrong primitives
are measured, not held to zero (docs/numerics.md shows what it does and why).

By default (``make test``) a reduced set runs: a few cases on the default board's own build
(fp32 watertight, shared with tests/system/test_system.py), the same rules for reduced-precision
Moller-Trumbore on the bit-exact golden model (numerics.run_golden), and fp32
Moller-Trumbore's shared-edge holes against Embree's. ``make test-numerics``
(RTUNIT_NUMERICS=full) runs every case on every configuration x intersector and regenerates
docs/numerics.md from the measured table.

Also here: the host's scene validation, ray validation, and a self-pointing node sent by
hand (past the host's validation, through the low-level Device writes) that must end with the
BUDGET flag while the device keeps answering INFO.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from rtunit import config as cfg
from rtunit.model import golden
from rtunit.measure import numerics
from rtunit import protocol as P
from rtunit.model.bvh import BVHError, scene_words, validate_scene
from rtunit.scenes.mesh import builtin
from rtunit.renderer.rays import validate_rays
from rtunit.model.softfloat import FP32

FULL = os.environ.get("RTUNIT_NUMERICS") == "full"
DOC = Path(__file__).resolve().parents[2] / "docs" / "numerics.md"
DEFAULT = cfg.BOARDS["sim"].precision                    # fp32-watertight
QUICK_CASES = ("edges_origin", "edges_1e5", "tmin_tmax", "zero_subnormal_dir", "invalid",
               "spawned")
CONFIGS = numerics.config_names() if FULL else [DEFAULT]
OUT = Path(__file__).resolve().parents[2] / "build" / "numerics"
N_FULL = 120                                             # rays per case in the full suite


def check(name: str, res: dict) -> None:
    prec = cfg.precision(name)
    bad = []
    for case, m in res.items():
        if m is None:
            continue
        strict = ("nan", "flags", "anyhit", "false")
        if prec.intersector == "watertight" or prec.man_w == 23:
            strict += ("wrong", "holes")
        for k in strict:
            if m[k]:
                bad.append(f"{case}: {k} = {m[k]}")
    assert not bad, f"{name}: " + "; ".join(bad)


@pytest.mark.slow
@pytest.mark.parametrize("name", CONFIGS)
def test_hard_cases(name):
    cases = numerics.all_cases(N_FULL if FULL else 60)
    if not FULL:
        cases = {k: cases[k] for k in QUICK_CASES}
    t0 = time.monotonic()
    res = numerics.run_config(name, cases)
    if FULL:                       # kept for the doc test (configurations may run in parallel)
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / f"{name}.json").write_text(json.dumps(res))
    print(f"\n[numerics] {name}: {time.monotonic() - t0:.0f} s")
    for case, m in res.items():
        print(f"  {case:20s} {numerics._cell(m)}")
    assert res["invalid"]["invalid"] == res["invalid"]["rays"]   # every one of them flagged
    check(name, res)


@pytest.mark.skipif(not FULL, reason="the full suite writes docs/numerics.md (make test-numerics)")
def test_write_numerics_doc():
    missing = [c for c in CONFIGS if not (OUT / f"{c}.json").exists()]
    assert not missing, f"run test_hard_cases for {', '.join(missing)} first"
    results = {c: json.loads((OUT / f"{c}.json").read_text()) for c in CONFIGS}
    cases = numerics.all_cases(N_FULL)
    rows = numerics.edge_holes_vs_embree()
    assert all(r["watertight"] == 0 for r in rows)
    assert all(r["mt"] <= r["embree"] for r in rows)
    DOC.write_text(numerics.markdown(results, cases, seconds=0.0, embree_rows=rows))


GOLDEN_CASES = ("edges_origin", "edges_1e5", "inside_far", "spawned_1e4", "spawned_x1e-4")


@pytest.mark.skipif(FULL, reason="the full suite runs these configurations on the simulator")
@pytest.mark.parametrize("name", ["fp20", "fp16"])
def test_reduced_precision_mt_golden(name):
    """Reduced-precision Moller-Trumbore on the golden model (bit-exact with rt_tri, which
    the simulator runs in the full suite): the rules of :func:`check`, no false hit among
    them."""
    cases = numerics.all_cases(60)
    res = numerics.run_golden(name, {k: cases[k] for k in GOLDEN_CASES})
    for case, m in res.items():
        print(f"\n  {name} {case:20s} {numerics._cell(m)}", end="")
    assert all(res[c] is not None for c in ("edges_origin", "spawned_x1e-4"))
    check(name, res)


def test_mt_edge_holes_at_most_embrees():
    """fp32 Moller-Trumbore (golden model, bit-exact with rt_tri) leaves no more holes than
    Embree on rays exactly through the jittered grid's shared edges and vertices, near the
    origin and translated by 1e4 and 1e5; watertight leaves none."""
    rows = numerics.edge_holes_vs_embree(n=3000)
    print("\n[numerics] shared-edge holes (mt / watertight / embree of must-hit): "
          + "; ".join(f"{r['shift']:g}: {r['mt']} / {r['watertight']} / {r['embree']} of "
                      f"{r['rays']}" for r in rows))
    assert all(r["rays"] > 2500 for r in rows)
    assert all(r["watertight"] == 0 for r in rows)
    assert all(r["mt"] <= r["embree"] for r in rows)


FAR_CASES = ("translated_1e4", "edges_1e5", "spawned_1e4", "translated_1e6")


@pytest.mark.skipif(FULL, reason="the full suite runs every case on every configuration")
@pytest.mark.parametrize("name", ["fp32-watertight", "fp24-watertight", "fp20-watertight",
                                  "fp16-watertight"])
def test_far_from_the_origin_in_every_format(name):
    """Scenes 1e4 to 1e6 times their size away from the origin (golden model, bit-exact with
    the RTL): in every format the device frame (Mesh.device_transform) keeps them resolvable
    - centred where the offset would leave too few fraction bits - and the strict rules hold
    (watertight: no hole, no wrong primitive)."""
    cases = numerics.all_cases(60)
    res = numerics.run_golden(name, {k: cases[k] for k in FAR_CASES})
    for case, m in res.items():
        print(f"\n  {name} {case:20s} {numerics._cell(m)}", end="")
    assert all(res[c] is not None for c in FAR_CASES), res
    check(name, res)
    assert all(res[c]["holes"] == 0 for c in FAR_CASES)


def test_quick_cases_exist():
    assert set(QUICK_CASES) <= set(numerics.all_cases(12))


# ------------------------------------------------------------------------------ host checks


def test_validate_rays_matches_the_core_rule():
    """validate_rays flags exactly NaN/inf components, zero (or all-subnormal) directions, NaN
    bounds and tmax < tmin, after rounding to the format; golden marks the same rays."""
    r = np.tile([0.0, 0.0, -5.0, 0.0, 0.0, 1.0, 0.0, np.inf], (10, 1))
    r[1, 0] = np.nan
    r[2, 4] = -np.inf
    r[3, 3:6] = 0.0
    r[4, 3:6] = (1e-40, -1e-40, 0.0)          # subnormal in fp32: a zero direction
    r[5, 6:8] = (3.0, 2.0)
    r[6, 7] = np.nan
    r[7, 5] = 1e39                            # finite in float64, inf in fp32
    r[8, 6] = -np.inf                         # valid: tmin = -inf
    r[9, 6:8] = (2.0, 2.0)                    # valid: empty but ordered interval
    want = [False, True, True, True, True, True, True, True, False, False]
    assert validate_rays(r, "fp32").tolist() == want
    m = builtin("cube")
    packed = scene_words(m, FP32)
    hits = golden.trace(packed.node_words, packed.tri_words, golden.rays_to_words(r), FP32)
    inv = (hits["flags"] & P.SPEC["hit_flags"]["INVALID"]) != 0
    assert inv.tolist() == want and (hits["nodes"][inv] == 0).all()
    assert validate_rays(np.array([[0, 0, 0, 1e5, 0, 0, 0, 1.0]]), "fp16").tolist() == [True]


def test_validate_scene_refuses_malformed_scenes():
    packed = scene_words(builtin("sphere", 2), FP32)
    nw, nr, nt = packed.node_words, packed.n_records, packed.n_tris
    validate_scene(nw, nr, nt, nr, nt)                 # a packed scene passes
    q = scene_words(builtin("sphere", 2), FP32, quantized=True)
    validate_scene(q.node_words, q.n_records, q.n_tris)
    meta = lambda w, r, c: r * P.NODE_WORDS + 12 + c   # noqa: E731
    inner = [(r, c) for r in range(nr) for c in range(2)
             if not nw[meta(nw, r, c)] & P.META_LEAF]
    r, c = inner[-1]
    assert r != 0
    for target, msg in ((0, "points at record 0"), (nr, f"points at record {nr}"),
                        (r, "is the child of 2 records")):
        bad = nw.copy()
        bad[meta(bad, r, c)] = target
        with pytest.raises(BVHError, match=msg) as e:
            validate_scene(bad, nr, nt)
        assert "\n" not in str(e.value)
    leaf = [(r, c) for r in range(nr) for c in range(2) if nw[meta(nw, r, c)] & P.META_LEAF][0]
    bad = nw.copy()
    bad[meta(bad, *leaf)] = P.META_LEAF | (5 << P.META_COUNT_LSB) | (nt - 2)
    with pytest.raises(BVHError, match="beyond"):
        validate_scene(bad, nr, nt)
    with pytest.raises(BVHError, match="exceed"):
        validate_scene(nw, nr, nt, node_capacity=nr - 1)


def self_pointing_node() -> np.ndarray:
    """One node record whose child 0 is an inner node pointing at record 0 itself."""
    w = np.zeros(P.NODE_WORDS, dtype=np.uint32)
    w[0:6] = FP32.from_float(np.array([-1e3, 1e3] * 3)).astype(np.uint32)
    w[6:12] = FP32.from_float(np.array([np.inf, -np.inf] * 3)).astype(np.uint32)
    w[12] = 0
    w[13] = P.META_LEAF
    return w


def test_self_pointing_node_cannot_wedge_the_device():
    """Sent by hand (write_mem + declare_scene, which do not validate), a self-pointing node
    ends each ray that enters it with the BUDGET flag after STEP_BUDGET node visits; the
    device keeps answering INFO and traces a valid scene afterwards."""
    from rtunit.link.device import Device
    from rtunit.link.simulator import Simulator

    b = cfg.BOARDS["sim"]
    nodes = self_pointing_node()
    with pytest.raises(BVHError):
        validate_scene(nodes, 1, 0)
    with Simulator(board=b) as sim, Device(sim.url, baud=b.baud, timeout=30) as dev:
        dev.write_mem("node", 0, nodes)
        dev.declare_scene(1, 0)
        rays = golden.rays_to_words(np.array([[0, 0, -10, 0, 0, 1, 0, np.inf],
                                              [0, 0, -2e3, 1, 0, 0, 0, np.inf]]), FP32)
        t0 = time.monotonic()
        hits = dev.trace(rays)
        dt = time.monotonic() - t0
        bud = (hits["flags"] & P.SPEC["hit_flags"]["BUDGET"]) != 0
        assert bud.tolist() == [True, False]
        assert hits["nodes"].tolist() == [b.step_budget(), 1]
        # INFO is answered in link time: the simulator clocks only while something is in
        # flight, so the device's cycle counter from a clearing STATS to the next one counts
        # the bytes of those frames and INFO's on the wire, and a device still busy (or
        # wedged) would add its cycles
        dev.stats(clear=True)
        assert dev.info().node_capacity == b.node_records()
        cycles = dev.stats()["cycles"]
        over = P.HEADER_BYTES + P.CRC_BYTES
        wire = (P.STATS_DTYPE.itemsize + 1 + P.INFO_DTYPE.itemsize + 1 + 4 * over) \
            * 10 * b.clks_per_bit
        assert cycles < 2 * wire, (cycles, wire)
        print(f"\n[numerics] self-pointing node: BUDGET after {b.step_budget()} visits, "
              f"{dt:.1f} s wall for both rays; INFO answers")
        m = builtin("cube")
        prec = cfg.precision(b.precision)
        packed = scene_words(m, prec.fmt, intersector=prec.intersector)
        dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        recs = golden.rays_to_words(np.array([[0, 0, -5, 0, 0, 1, 0, np.inf]]), prec.fmt)
        assert (dev.trace(recs)["flags"] & P.HIT_FLAG).all()

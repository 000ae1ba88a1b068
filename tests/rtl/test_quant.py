"""q16 quantized boxes: the host's outward quantization and the device's exact dequantizer.

The packing must be conservative (every quantized box contains the fp32 box it replaces, so
traversal finds every hit the fp32 scene gives), and rtl/fp/rt_q2f.v must turn (header, q) into
exactly the fp32 value (m + q) * 2**s that rtunit.model.quant.dequantize_nodes computes.
"""

from __future__ import annotations

import numpy as np
import pytest

import vsim
from rtunit.scenes import camera
from rtunit.model import golden, quant
from rtunit.scenes import mesh as meshmod
from rtunit.model.bvh import scene_words
from rtunit.model.softfloat import FP32


@pytest.mark.parametrize("scene", ["sphere", "demo", "random"])
def test_quantized_boxes_contain_fp32_boxes_and_lose_no_hit(scene):
    m = meshmod.builtin(scene)
    p = scene_words(m, FP32)
    q = quant.quantize_nodes(p.node_words)
    assert len(q) == quant.HEADER_WORDS + quant.QNODE_WORDS * p.n_records
    d = quant.dequantize_nodes(q)
    a = FP32.to_float(p.node_words.reshape(-1, 14)[:, :12].astype(np.uint64))
    b = FP32.to_float(d.reshape(-1, 14)[:, :12].astype(np.uint64))
    fin = np.isfinite(a).all(axis=1)
    assert (b[fin][:, 0::2] <= a[fin][:, 0::2]).all() and (b[fin][:, 1::2] >= a[fin][:, 1::2]).all()
    rays = camera.random_rays(m, 3000, seed=3)
    recs = golden.rays_to_words(rays, FP32)
    h32 = golden.trace(p.node_words, p.tri_words, recs, FP32)
    hq = golden.trace(d, p.tri_words, recs, FP32)
    # same triangle arithmetic, boxes only larger: the same closest hits
    assert (h32["flags"] == hq["flags"]).all() and (h32["prim"] == hq["prim"]).all()
    assert (h32["t"] == hq["t"]).all()
    assert (hq["nodes"] >= h32["nodes"]).all()


def test_grid_choice_far_from_origin_and_flat_axes():
    for lo, hi in ((np.array([1000.0, -5.0, 3.0]), np.array([1000.5, 5.0, 3.0])),   # flat z
                   (np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.0, 3.0]))):        # flat at 0
        s, m = quant.choose_grid(lo, hi)
        step = np.ldexp(1.0, s)
        assert (m * step <= lo).all()
        assert (np.ceil(hi / step) - m <= quant.Q_MAX).all()
        assert (np.abs(m) + quant.Q_MAX < 1 << 24).all()


def test_rt_q2f_matches_dequantization(tmp_path):
    rng = np.random.default_rng(5)
    n = 20000
    s = rng.integers(-120, 100, n)
    mm = rng.integers(-(1 << 23) + (1 << 16), (1 << 23) - (1 << 16), n)
    small = rng.random(n) < 0.3
    mm[small] = rng.integers(-70000, 1000, small.sum())     # crosses zero: n = m + q = 0 too
    qq = rng.integers(0, 1 << 16, n)
    zero = np.flatnonzero((mm <= 0) & (mm > -(1 << 16)))[:50]
    qq[zero] = -mm[zero]                                     # bounds exactly at 0.0
    hdr = quant.header_words(s, mm).astype(np.int64)
    vec = [(int(h) << 16) | int(q) for h, q in zip(hdr, qq)]
    want = FP32.from_float((mm + qq) * np.ldexp(1.0, s)).astype(np.int64)
    assert (FP32.to_float(want) == (mm + qq) * np.ldexp(1.0, s)).all()   # exact by design
    binary = vsim.build("rt_q2f", "tb_rt_q2f", ["tests/tb/tb_rt_q2f.v", "rtl/fp/rt_q2f.v"])
    vsim.write_hex(tmp_path / "in.hex", vec, 48)
    vsim.run(binary, {"in": tmp_path / "in.hex", "out": tmp_path / "out.hex", "n": n})
    got = np.array(vsim.read_hex(tmp_path / "out.hex"), dtype=np.int64)
    bad = np.flatnonzero(got != want)
    assert bad.size == 0, f"{bad.size} differ; first: header {hdr[bad[0]]:08x} q {qq[bad[0]]}"
    assert ((mm + qq) == 0).any()

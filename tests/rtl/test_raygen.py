"""rt_raygen (the frame unit's camera ray generator) against the golden model's RAYGEN.

Requests (pixel, sample) stream into tests/tb/tb_rt_raygen.v with random gaps, the rays leave
with random backpressure, and the FP units' issue ports stall at random; every direction bit
must equal rtunit.model.frame's RAYGEN on the same lanes, and every ray must carry its
request's tag. Cameras: real pinhole cameras (rtunit.renderer.onchip.camera_vectors) and
random bit patterns (signs, exponents, zeros, infinities, NaNs); requests: random pixels and
samples, the image corners, the largest x and y, seeds 0 and 2^32-1, jitter on and off.
Formats fp32, fp20 and fp16, adder/multiplier depths 1..3.
"""

from __future__ import annotations

import numpy as np
import pytest

import vsim
from rtunit import protocol as P
from rtunit.model import frame as F
from rtunit.model.softfloat import FloatFormat
from rtunit.renderer.onchip import camera_vectors
from rtunit.scenes.model import CameraSpec

SOURCES = ["tests/tb/tb_rt_raygen.v", vsim.rtl("rt_raygen"), vsim.rtl("rt_fpu"),
           vsim.rtl("fp_add"), vsim.rtl("fp_mul")]
VEC = ("c00", "du", "dv")


def camera_record(fmt: FloatFormat, rng, random_bits: bool) -> np.ndarray:
    rec = np.zeros(1, P.CAMERA_DTYPE)
    if random_bits:
        words = rng.integers(0, 1 << fmt.width, 9, dtype=np.uint64)
        special = [0, fmt.pos_inf, fmt.nan, fmt.one, 1 << (fmt.width - 1)]
        words[rng.integers(0, 9)] = special[rng.integers(0, len(special))]
    else:
        cam = CameraSpec(eye=rng.normal(size=3) * 3, target=rng.normal(size=3),
                         yfov_deg=float(rng.uniform(20, 90)))
        _, c00, du, dv = camera_vectors(cam, 640, 480)
        words = fmt.from_float(np.concatenate([c00, du, dv]))
    for i, (v, k) in enumerate((v, k) for v in VEC for k in "xyz"):
        rec[f"{v}_{k}"] = words[i]
    return rec


def run_raygen(tmp_path, fmt, stages, xy_w, rec, seed, jitter, x, y, width, sample,
               idle=30, bp=30, fpstall=30, run_seed=1):
    ea, ma = fmt.exp_w, fmt.man_w
    binary = vsim.build("tb_rt_raygen", "tb_rt_raygen", SOURCES,
                        params={"EXP_W": ea, "MAN_W": ma, "ADD_STAGES": stages[0],
                                "MUL_STAGES": stages[1], "X_W": xy_w[0], "Y_W": xy_w[1]})
    cfg = [seed, int(jitter)] + [int(rec[f"{v}_{k}"][0]) for v in VEC for k in "xyz"]
    pix = y * width + x
    words = [(int(p) << 64) | (int(a) << 48) | (int(b) << 32) | (int(s) << 16)
             for p, a, b, s in zip(pix, x, y, sample)]
    tag = f"{ea}-{ma}-{run_seed}"
    vcfg, vin, vout = (tmp_path / f"{n}-{tag}.hex" for n in ("cfg", "in", "out"))
    vsim.write_hex(vcfg, cfg, 32)
    vsim.write_hex(vin, words, 96)
    vsim.run(binary, {"cfg": vcfg, "in": vin, "out": vout, "n": len(words), "seed": run_seed,
                      "idle": idle, "bp": bp, "fpstall": fpstall}, timeout=300)
    lines = vout.read_text().split("\n")
    assert sum(ln.startswith("cycles") for ln in lines) == 1, "testbench did not finish"
    got = [int(ln, 16) for ln in lines if ln and not ln.startswith("cycles")]
    assert len(got) == len(words)
    tags = np.array([g >> 96 for g in got])
    assert np.array_equal(tags, np.arange(len(got)) % 32), "rays lost, repeated or reordered"
    d = np.array([[(g >> s) & 0xFFFFFFFF for s in (64, 32, 0)] for g in got], dtype=np.uint64)
    flags = P.FRAME_FLAGS["JITTER"] if jitter else 0
    want = F._raygen(rec, width, pix.astype(np.int64), sample.astype(np.int64), seed, flags, fmt)
    bad = np.flatnonzero((d != want).any(axis=1))
    assert bad.size == 0, (f"{fmt}: {bad.size} of {len(d)} rays differ; first #{bad[0]} "
                           f"x {x[bad[0]]} y {y[bad[0]]} sample {sample[bad[0]]}: rtl "
                           f"{[hex(int(v)) for v in d[bad[0]]]} golden "
                           f"{[hex(int(v)) for v in want[bad[0]]]}")
    return d


def requests(rng, n, width, height, xmax, ymax):
    x = rng.integers(0, width, n)
    y = rng.integers(0, height, n)
    s = rng.integers(0, 256, n)
    corners = [(0, 0, 0), (width - 1, height - 1, 255), (xmax, ymax, 1), (0, ymax, 7),
               (xmax, 0, 65535)]
    for i, (a, b, c) in enumerate(corners):
        x[i], y[i], s[i] = a, b, c
    return x, y, s


@pytest.mark.parametrize("name,ew,mw,stages,xy_w", [
    ("fp32", 8, 23, (2, 2), (10, 12)),
    ("fp32", 8, 23, (1, 3), (10, 12)),
    ("fp20", 6, 13, (3, 1), (10, 12)),
    ("fp16", 5, 10, (2, 2), (10, 11)),
])
def test_raygen_matches_golden(tmp_path, name, ew, mw, stages, xy_w):
    fmt = FloatFormat(ew, mw)
    rng = np.random.default_rng(ew * 100 + mw + stages[0])
    xmax, ymax = (1 << xy_w[0]) - 1, (1 << xy_w[1]) - 1
    width = xmax + 1                       # the pixel index y * width + x of the widest frame
    for k, (random_bits, jitter, seed) in enumerate([(False, True, 0), (False, False, 12345),
                                                     (True, True, 0xFFFFFFFF),
                                                     (False, True, 0xDEADBEEF)]):
        rec = camera_record(fmt, rng, random_bits)
        x, y, s = requests(rng, 150, width, ymax + 1, xmax, ymax)
        run_raygen(tmp_path, fmt, stages, xy_w, rec, seed, jitter, x, y, width, s,
                   run_seed=k + 1)


def test_raygen_without_stalls_and_a_small_frame(tmp_path):
    """Every pixel of a 16x9 frame, 3 samples each, no idle cycles: a whole frame's rays
    in pixel-then-sample order, bit for bit."""
    fmt = FloatFormat(8, 23)
    rng = np.random.default_rng(3)
    rec = camera_record(fmt, rng, False)
    W, H = 16, 9
    p = np.repeat(np.arange(W * H), 3)
    s = np.tile(np.arange(3), W * H)
    run_raygen(tmp_path, fmt, (2, 2), (10, 12), rec, 77, True, p % W, p // W, W, s,
               idle=0, bp=0, fpstall=0)

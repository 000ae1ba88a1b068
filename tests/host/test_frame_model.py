"""The frame unit's golden model (rtunit.model.frame, docs/frame.md): the square root it adds
to the FP units, the jitter hash, ray generation, the sRGB table and the host's sRGB curve,
RGB565, the shading programs, and whole golden frames of built-in scenes against the
independent float64 reference (rtunit.renderer.onchip.reference_frame, its own hits)."""

from __future__ import annotations

import math
import re
from fractions import Fraction

import numpy as np
import pytest

from conftest import ROOT
from rtunit import config as cfg
from rtunit import protocol as P
from rtunit.model import frame as F
from rtunit.model import srgb
from rtunit.model.softfloat import FP32, FloatFormat
from rtunit.renderer import onchip
from rtunit.renderer.passes import to_srgb8
from rtunit.scenes.builtin import cornell, ground
from rtunit.scenes.camera import look_at_rays

FP16 = FloatFormat(5, 10)


# ------------------------------------------------------------------ the square root


def test_sqrt_fp32_is_ieee_on_random_and_special_operands():
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.integers(0x00800000, 0x7F800000, 100_000, dtype=np.uint64),
                        rng.integers(0x3F000000, 0x40800000, 20_000, dtype=np.uint64)])
    got = FP32.sqrt(x).astype(np.uint32)
    want = np.sqrt(x.astype(np.uint32).view(np.float32)).view(np.uint32)   # IEEE: exact RNE
    assert np.array_equal(got, want)
    special = {0x00000000: 0x00000000, 0x80000000: 0x80000000, 0x00000001: 0x00000000,
               0x807FFFFF: 0x80000000, 0x7F800000: 0x7F800000, 0xFF800000: FP32.nan,
               0x7FC00001: FP32.nan, 0xBF800000: FP32.nan, 0x3F800000: 0x3F800000,
               0x40800000: 0x40000000, 0x7F7FFFFF: 0x5F7FFFFF}
    for a, r in special.items():
        assert int(FP32.sqrt(a)) == r, hex(a)


def test_sqrt_fp16_exhaustive_is_correctly_rounded():
    """Every positive normal fp16: the result y satisfies (y - ulp/2)^2 < x < (y + ulp/2)^2
    exactly (a root is never halfway), checked in rationals, independent of the kernel."""
    xs = np.arange(1 << 10, 0x7C00, dtype=np.uint64)
    ys = FP16.sqrt(xs)
    xv, yv = FP16.to_float(xs), FP16.to_float(ys)
    for x, y in zip(xv.tolist(), yv.tolist()):
        e = math.frexp(y)[1] - 1                       # y = 1.f * 2^e
        half = Fraction(2) ** (e - 10) / 2
        lo, hi = Fraction(y) - half, Fraction(y) + half
        if Fraction(y) == Fraction(2) ** e:            # below a power of two the ulp halves
            lo = Fraction(y) - half / 2
        assert lo * lo < Fraction(x) < hi * hi, (x, y)


# ------------------------------------------------------------------ the jitter hash


def pcg_ref(v: int) -> int:
    """docs/frame.md's pcg, written out on Python ints."""
    s = (v * 747796405 + 2891336453) & 0xFFFFFFFF
    w = (((s >> ((s >> 28) + 4)) ^ s) * 277803737) & 0xFFFFFFFF
    return (w >> 22) ^ w


def test_pcg_is_the_documented_formula_and_deterministic():
    rng = np.random.default_rng(2)
    v = np.concatenate([np.arange(64), rng.integers(0, 1 << 32, 2000, dtype=np.uint64),
                        [0xFFFFFFFF, 0x80000000]]).astype(np.uint64)
    got = F.pcg(v)
    assert got.dtype == np.uint32
    assert got.tolist() == [pcg_ref(int(x)) for x in v]
    assert np.array_equal(F.pcg(v), got)
    h = F.sample_hash(np.arange(100), 3, 12345)
    assert h.tolist() == [pcg_ref((p + pcg_ref((3 + pcg_ref(12345)) & 0xFFFFFFFF)) & 0xFFFFFFFF)
                          for p in range(100)]


def test_hash_is_uniform_and_mixes():
    """Jitter of 64x48 pixels x 8 samples: both coordinates uniform (chi-square over 32 bins),
    uncorrelated with each other and between neighbouring pixels and samples; one flipped
    input bit flips about half the output bits."""
    W, H, S = 64, 48, 8
    pix = np.arange(W * H)
    hs = np.stack([F.sample_hash(pix, s, 7) for s in range(S)])
    jx, jy = (FP32.to_float(b) for b in F.jitter(hs, FP32))
    assert ((jx > 0) & (jx < 1) & (jy > 0) & (jy < 1)).all()
    n = jx.size
    for j in (jx, jy):
        counts = np.bincount((j.reshape(-1) * 32).astype(int), minlength=32)
        chi2 = float(((counts - n / 32) ** 2 / (n / 32)).sum())
        assert chi2 < 70, chi2                           # 31 dof: p ~ 1e-4 at 70
    for a, b in ((jx, jy), (jx[:, 1:], jx[:, :-1]), (jx[1:], jx[:-1])):
        assert abs(np.corrcoef(a.reshape(-1), b.reshape(-1))[0, 1]) < 0.05
    v = np.random.default_rng(5).integers(0, 1 << 32, 4000, dtype=np.uint64)
    for bit in (0, 7, 16, 31):
        flips = np.unpackbits((F.pcg(v) ^ F.pcg(v ^ np.uint64(1 << bit))).view(np.uint8))
        assert 14.0 < flips.sum() / len(v) < 18.0, bit
    assert not np.array_equal(F.sample_hash(pix, 0, 7), F.sample_hash(pix, 0, 8))


@pytest.mark.parametrize("fmt", [FP32, FloatFormat(8, 15), FloatFormat(6, 13), FP16])
def test_jitter_values_are_exact_odd_fractions(fmt):
    h = np.concatenate([[0, 0xFFFFFFFF, 0x80008000, 0x0001FFFF],
                        np.random.default_rng(1).integers(0, 1 << 32, 3000)]).astype(np.uint64)
    J = F.jitter_bits(fmt)
    jx, jy = F.jitter(h, fmt)
    hx, hy = (h >> np.uint64(16)).astype(np.int64), (h & np.uint64(0xFFFF)).astype(np.int64)
    for bits, half in ((jx, hx), (jy, hy)):
        want = (2 * (half >> (16 - J)) + 1) / 2.0 ** (J + 1)
        assert np.array_equal(fmt.to_float(bits), want)              # exact, no rounding
        assert np.array_equal(fmt.from_float(want), bits)            # a normal pattern


# ------------------------------------------------------------------ ray generation


def _camera(fmt, W, H, eye=(0.3, 0.8, 2.1), target=(0.0, 0.2, 0.0), fov=40.0):
    from rtunit.scenes.model import CameraSpec

    cam = CameraSpec(eye=np.array(eye), target=np.array(target), yfov_deg=fov)
    vecs = onchip.camera_vectors(cam, W, H)
    rec = np.zeros(1, P.CAMERA_DTYPE)
    for name, v in zip(("eye", "c00", "du", "dv"), vecs):
        for j, k in enumerate("xyz"):
            rec[f"{name}_{k}"] = fmt.from_float(v[j])[0]
    return cam, rec


@pytest.mark.parametrize("fmt", [FP32, FP16])
def test_raygen_against_the_float64_formula(fmt):
    """Directions within a few rounding errors of c00 + sx du + sy dv in float64 (of the
    same rounded camera vectors and the same jitter), jittered and not."""
    W, H = 37, 23
    cam, rec = _camera(fmt, W, H)
    vec = {n: np.array([fmt.to_float(rec[f"{n}_{k}"])[0] for k in "xyz"])
           for n in ("c00", "du", "dv")}
    u = 2.0 ** -(fmt.man_w + 1)
    pix = np.arange(W * H)
    for sample, flags in ((0, 0), (0, P.FRAME_FLAGS["JITTER"]), (5, P.FRAME_FLAGS["JITTER"])):
        d = fmt.to_float(F.raygen(rec, W, H, sample, 99, flags, fmt))
        if flags:
            jx, jy = (fmt.to_float(b) for b in F.jitter(F.sample_hash(pix, sample, 99), fmt))
        else:
            jx = jy = np.full(W * H, 0.5)
        sx, sy = pix % W + jx - 0.5, pix // W + jy - 0.5
        want = vec["c00"] + sx[:, None] * vec["du"] + sy[:, None] * vec["dv"]
        scale = (np.abs(vec["c00"]) + np.abs(sx[:, None] * vec["du"])
                 + np.abs(sy[:, None] * vec["dv"]))
        err = np.abs(d - want) / scale
        assert err.max() <= 6 * u, (err.max() / u)
        assert err.max() > 0 or fmt is FP16 or flags == 0
    # the pixel centres are where look_at_rays aims (up to normalization)
    d = fmt.to_float(F.raygen(rec, W, H, 0, 0, 0, fmt))
    ref = look_at_rays(W, H, cam.eye, cam.target, cam.up, cam.yfov_deg)[:, 3:6]
    cosang = np.einsum("ij,ij->i", d, ref) / np.linalg.norm(d, axis=1)
    assert (1 - cosang).max() < 64 * u


# ------------------------------------------------------------------ sRGB


def srgb_exact(y):
    y = np.asarray(y, dtype=np.float64)
    return np.where(y <= 0.0031308, 12.92 * y, 1.055 * y ** (1 / 2.4) - 0.055)


def test_host_renderer_writes_srgb_not_gamma_22():
    y = np.array([0.0, 0.001, 0.0031308, 0.01, 0.18, 0.5, 0.999, 1.0, 2.0, -1.0, np.nan])
    got = to_srgb8(y.reshape(1, -1, 1).repeat(3, axis=2))[0, :, 0]
    want = np.rint(255 * srgb_exact(np.clip(np.nan_to_num(y), 0, 1))).astype(np.uint8)
    assert got.tolist() == want.tolist()
    assert got[5] == 188 and np.rint(255 * 0.5 ** (1 / 2.2)) == 186     # not the old curve
    assert srgb.encode(0.0031308) == pytest.approx(0.0404500, abs=2e-6)  # the pieces meet


@pytest.mark.parametrize("fmt", [FP32, FloatFormat(8, 15), FP16])
def test_srgb_table_against_the_exact_curve(fmt):
    tab = srgb.table()
    assert tab.shape == (srgb.SRGB_BINADES << srgb.SRGB_FRAC,) and tab.dtype == np.uint8
    assert (np.diff(tab.astype(int)) >= 0).all()                           # monotone
    assert int(srgb.lookup(0, fmt)) == 0 and int(srgb.lookup(fmt.one, fmt)) == 255
    assert int(srgb.lookup(fmt.from_float(-0.0)[0], fmt)) == 0
    rng = np.random.default_rng(4)
    y = np.concatenate([np.exp2(rng.uniform(-16, 0, 200_000)), rng.uniform(0, 1, 50_000)])
    bits = fmt.from_float(y)
    yv = fmt.to_float(bits)
    got = srgb.lookup(bits, fmt).astype(np.float64)
    exact = 255 * srgb_exact(yv)
    err = np.abs(got - exact)
    assert err.max() <= 0.85, err.max()                   # half a code + half a bucket
    assert np.mean(got != np.rint(exact)) < 0.08
    codes = srgb.lookup(np.sort(bits), fmt)
    assert (np.diff(codes.astype(int)) >= 0).all()       # monotone through the lookup
    tiny = fmt.from_float(np.exp2(np.linspace(-24, -16.01, 50)))
    assert (srgb.lookup(tiny, fmt) == 0).all()            # below the table: 0 (exact < 0.05)


# ------------------------------------------------------------------ pixels


def test_rgb565_packing_and_lines():
    c = np.array([[255, 255, 255], [255, 0, 0], [0, 255, 0], [0, 0, 255], [8, 4, 8],
                  [7, 3, 7]], dtype=np.uint8)
    assert F.rgb565(c).tolist() == [0xFFFF, 0xF800, 0x07E0, 0x001F, 0x0821, 0x0000]
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    want = [[(int(r) >> 3) << 11 | (int(g) >> 2) << 5 | int(b) >> 3 for r, g, b in row]
            for row in img]
    assert F.rgb565(img).tolist() == want
    rows = F.line_pixels(img, P.FRAME_FLAGS["RGB565"])
    assert len(rows) == 5 and all(len(r) == 14 for r in rows)
    assert rows[2][:2] == bytes([want[2][0] & 0xFF, want[2][0] >> 8])      # little-endian
    rows = F.line_pixels(img)
    assert rows[4] == img[4].tobytes() and len(rows[4]) == 21


# ------------------------------------------------------------------ the programs


def test_programs_use_only_defined_registers_and_known_ops():
    """Every operand of a program is written earlier in it, a constant, or an input the
    unit loads (docs/frame.md); the FP-unit ops are the ones fp_add/fp_mul/fp_div/fp_sqrt do."""
    inputs = {
        "RAYGEN": {"fx", "fy", "jx", "jy"} | {f"{v}{k}" for v in ("c00", "du", "dv") for k in "xyz"},
        "HIT_MT": {"u", "v", "offlo", "offhi"} | {f"{v}{k}" for v in ("d", "p0", "e1", "e2", "n")
                                                  for k in "xyz"}
        | {f"{v}{c}" for v in ("base", "emis", "amb") for c in "rgb"},
        "HIT_WT": {"u", "v", "offlo", "offhi"} | {f"{v}{k}" for v in ("d", "p0", "p1", "p2", "n")
                                                  for k in "xyz"}
        | {f"{v}{c}" for v in ("base", "emis", "amb") for c in "rgb"},
        "MISS": {"bgr", "bgg", "bgb"},
        "SHADOW_LIT": {f"{v}{c}" for v in ("L", "t") for c in "rgb"},
        "ACCUM": {f"{v}{c}" for v in ("L", "acc") for c in "rgb"},
        "FINISH": {"invspp"} | {f"acc{c}" for c in "rgb"},
    }
    hit_out = {f"{v}{k}" for v in ("p", "h", "q") for k in "xyz"} | {f"kd{c}" for c in "rgb"}
    light_in = hit_out | {"lint", "lcoso", "linvc"} | {f"{v}{k}" for v in ("lpos", "ldir")
                                                        for k in "xyz"} | {f"lcol{c}" for c in "rgb"}
    for name in ("LIGHT_POINT", "LIGHT_SPOT", "LIGHT_DIR"):
        inputs[name] = light_in
    consts = set(F.constants(FP32))
    assert set(inputs) == set(F.PROGRAMS)
    for name, ops in F.PROGRAMS.items():
        known = set(inputs[name])
        for dst, op, *args in ops:
            assert op in F.FP_OPS + F.LOGIC_OPS
            for a in args:
                assert a in known or a in consts, f"{name}: {a} read before it is written"
            known.add(dst)
        if name.startswith("HIT"):
            assert hit_out <= known
        if name.startswith("LIGHT"):
            assert {"cast", "tr", "tg", "tb", "lx", "ly", "lz"} <= known


def test_docs_op_counts_are_the_programs():
    """docs/frame.md's table of FP-unit operations per program is what the programs issue."""
    text = (ROOT / "docs" / "frame.md").read_text()
    rows = re.findall(r"^\| `(\w+)` \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|$", text, re.M)
    assert {r[0] for r in rows} == set(F.PROGRAMS)
    for name, add, mul, div, sq in rows:
        c = F.op_counts(name)
        assert (c.get("add", 0) + c.get("sub", 0), c.get("mul", 0), c.get("div", 0),
                c.get("sqrt", 0)) == (int(add), int(mul), int(div), int(sq)), name


# ------------------------------------------------------------------ whole frames


def _cornell(kinds):
    return onchip.cornell_frame_scene(kinds)     # point, spot, sun: the area light has no program


def _compare(scene, prec, W, H, spp=1):
    r = onchip.compare(scene, prec, W, H, spp)
    return r["golden"], r["reference"], r["edge"], r["psnr"]


def off_by_more_than_one(a, b, edge) -> float:
    """The fraction of the pixels outside ``edge`` where a channel differs by over 1 code
    (the sRGB table alone moves a code by at most 1)."""
    d = np.abs(a.astype(int) - b.astype(int)).max(axis=2)
    return float((d[~edge] > 1).mean())


def test_golden_cornell_frame_fp32_three_light_kinds_against_float64():
    """64x48, a point, a spot and a directional light: >= 40 dB away from silhouettes (the
    mask: a neighbour sees another material, a miss, or a 10 % depth jump), the mask a
    small part of the image, the counters what was traced. 40 dB is a loose bar on a smooth
    image (a camera moved by one pixel still reaches 40.1 dB), so the test also asks what the
    model reaches: no pixel off by more than the table's 1 code, which a camera moved by a
    third of a pixel fails."""
    s = _cornell(("point", "spot", "directional"))
    gold, ref, edge, db = _compare(s, "fp32", 64, 48)
    assert gold.codes.shape == (48, 64, 3) and gold.codes.dtype == np.uint8
    assert edge.mean() < 0.2
    assert db >= 40.0, db
    st = gold.stats
    assert st["primary_rays"] == 64 * 48 and st["pixels_out"] == 64 * 48
    assert 0 < st["shadow_rays"] <= 3 * 64 * 48
    assert off_by_more_than_one(gold.codes, ref.codes, edge) <= 0.002
    s2 = _cornell(("point", "spot", "directional"))
    s2.camera.eye = s2.camera.eye + np.array([0.01, 0.0, 0.0])     # a third of a pixel
    moved = onchip.reference_frame(s2, 64, 48)
    assert off_by_more_than_one(gold.codes, moved.codes, edge) > 0.01


@pytest.mark.parametrize("kind", ["point", "spot", "directional"])
def test_each_light_kind_alone(kind):
    """Each light program on its own (32x24): >= 40 dB, and the light is really there (it
    brightens pixels well beyond the ambient-only frame, and leaves some dark)."""
    s = _cornell((kind,))
    gold, ref, edge, db = _compare(s, "fp32", 32, 24)
    assert db >= 40.0, db
    assert off_by_more_than_one(gold.codes, ref.codes, edge) <= 0.005
    dark = _cornell(())
    base = onchip.golden_frame(onchip.frame_inputs(dark, "fp32", 32, 24)).codes
    lifted = gold.codes.astype(int) - base
    assert (lifted.max(axis=2) > 20).mean() > 0.02         # lit: well above ambient
    assert (lifted.max(axis=2) == 0).mean() > 0.02         # and some shadow (or the cone)
    assert gold.stats["shadow_rays"] > 0


def test_watertight_and_jittered_samples():
    """The watertight hit program and 4 jittered samples per pixel (box filter), 20x15."""
    s = _cornell(("point", "directional"))
    prec = cfg.precision("fp32").with_intersector("watertight")
    gold, ref, edge, db = _compare(s, prec, 20, 15, spp=4)
    assert db >= 40.0, db
    assert off_by_more_than_one(gold.codes, ref.codes, edge) <= 0.005
    assert gold.stats["primary_rays"] == 4 * 20 * 15
    one = onchip.golden_frame(onchip.frame_inputs(s, prec, 20, 15, spp=1)).codes
    assert (one != gold.codes).any()                    # the samples are not all the centre


def test_frame_is_deterministic_and_checks_its_limits():
    s = _cornell(("point",))
    inp = onchip.frame_inputs(s, "fp32", 8, 6, spp=2)
    a, b = onchip.golden_frame(inp), onchip.golden_frame(inp)
    assert np.array_equal(a.codes, b.codes) and np.array_equal(a.linear, b.linear)
    inp.req["width"] = P.FRAME_CAPS["max_width"] + 1
    with pytest.raises(ValueError, match="frame_caps"):
        onchip.golden_frame(inp)
    area = cornell()
    with pytest.raises(ValueError, match="area"):
        onchip.frame_inputs(area, "fp32", 8, 6)


def test_golden_ground_frame_small():
    """ground (the mesh on a plane under its point light) at 32x24, fp32."""
    gold, ref, edge, db = _compare(ground(), "fp32", 32, 24)
    assert db >= 40.0, db
    assert off_by_more_than_one(gold.codes, ref.codes, edge) <= 0.005


@pytest.mark.slow
def test_golden_ground_frame_64x48():
    gold, ref, edge, db = _compare(ground(), "fp32", 64, 48)
    assert edge.mean() < 0.2
    assert db >= 40.0, db
    assert off_by_more_than_one(gold.codes, ref.codes, edge) <= 0.005

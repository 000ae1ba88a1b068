"""Tests of the bit-exact float model host/rtunit/model/softfloat.py.

Two independent references:

* numpy float32 arithmetic (IEEE, gradual underflow) for FP32, with DAZ applied to the inputs
  and the FTZ-after-rounding edge (results within a factor 2 of the smallest normal) left
  out of the comparison;
* an exact scalar model built on fractions.Fraction that rounds the exact rational result by
  the rules of docs/architecture.md, for reduced formats (one of them exhaustively) and FP32.

The stimulus (``specials``, ``gen_pairs``) is tests/fpvectors.py, shared with the RTL tests.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from rtunit.model.softfloat import FP32, FloatFormat

from fpvectors import FP_RED, gen_pairs, specials


# ------------------------------------------------------------ Fraction reference
def _decode(fmt: FloatFormat, x: int):
    """-> (kind, sign, value) with kind in zero/fin/inf/nan, value an exact Fraction."""
    M = fmt.man_w
    s = (x >> (fmt.width - 1)) & 1
    e = (x >> M) & ((1 << fmt.exp_w) - 1)
    f = x & ((1 << M) - 1)
    if e == 0:
        return "zero", s, Fraction(0)
    if e == (1 << fmt.exp_w) - 1:
        return ("inf" if f == 0 else "nan"), s, None
    v = Fraction((1 << M) | f) * Fraction(2) ** (e - fmt.bias - M)
    return "fin", s, (-v if s else v)


def _round_exact(fmt: FloatFormat, v: Fraction) -> int:
    """Round a nonzero exact value per the rules: RNE at man_w+1 bits, then FTZ/overflow."""
    M = fmt.man_w
    s = 1 if v < 0 else 0
    m = abs(v)
    e = m.numerator.bit_length() - m.denominator.bit_length()
    while Fraction(2) ** e > m:
        e -= 1
    while Fraction(2) ** (e + 1) <= m:
        e += 1
    scaled = m / Fraction(2) ** (e - M)          # in [2**M, 2**(M+1))
    n = scaled.numerator // scaled.denominator
    r = scaled - n
    if r > Fraction(1, 2) or (r == Fraction(1, 2) and n % 2 == 1):
        n += 1
    if n == 1 << (M + 1):
        n >>= 1
        e += 1
    be = e + fmt.bias
    sbit = s << (fmt.width - 1)
    if be >= (1 << fmt.exp_w) - 1:
        return sbit | fmt.pos_inf
    if be <= 0:
        return sbit
    return sbit | (be << M) | (n - (1 << M))


def ref_op(fmt: FloatFormat, op: str, a: int, b: int) -> int:
    """Scalar exact reference of add/sub/mul/div on bit patterns."""
    sgn = 1 << (fmt.width - 1)
    if op == "sub":
        return ref_op(fmt, "add", a, b ^ sgn)
    ka, sa, va = _decode(fmt, a)
    kb, sb, vb = _decode(fmt, b)
    if "nan" in (ka, kb):
        return fmt.nan
    if op == "add":
        if ka == "inf" and kb == "inf":
            return fmt.nan if sa != sb else (sa * sgn) | fmt.pos_inf
        if ka == "inf" or kb == "inf":
            return ((sa if ka == "inf" else sb) * sgn) | fmt.pos_inf
        if ka == "zero" and kb == "zero":
            return (sa & sb) * sgn
        v = va + vb
        return 0 if v == 0 else _round_exact(fmt, v)
    s = (sa ^ sb) * sgn
    if op == "mul":
        if (ka == "inf" and kb == "zero") or (ka == "zero" and kb == "inf"):
            return fmt.nan
        if "inf" in (ka, kb):
            return s | fmt.pos_inf
        if "zero" in (ka, kb):
            return s
        return _round_exact(fmt, va * vb)
    if op == "div":
        if (ka, kb) in (("zero", "zero"), ("inf", "inf")):
            return fmt.nan
        if ka == "inf" or kb == "zero":
            return s | fmt.pos_inf
        if ka == "zero" or kb == "inf":
            return s
        return _round_exact(fmt, va / vb)
    raise ValueError(op)


# ------------------------------------------------------------------- numpy FP32
def _daz32(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.int64)
    return np.where((x & 0x7F800000) == 0, x & 0x80000000, x).astype(np.uint32)


def _check_vs_numpy(op: str, a: np.ndarray, b: np.ndarray) -> int:
    """Compare FP32.<op> with numpy float32 on DAZ'd inputs; return the number compared."""
    npop = {"add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide}[op]
    got = getattr(FP32, op)(a, b)
    assert got.dtype == np.uint64 and got.shape == a.shape
    with np.errstate(all="ignore"):
        ref = npop(_daz32(a).view(np.float32), _daz32(b).view(np.float32))
    rbits = ref.view(np.uint32).astype(np.uint64)
    mag = np.abs(ref.astype(np.float64))
    isnan = np.isnan(ref)
    tiny = mag < 2.0 ** -127                 # numpy subnormal or zero: ours must be +-0
    edge = (mag >= 2.0 ** -127) & (mag < 2.0 ** -125)
    want = np.where(tiny, rbits & 0x80000000, rbits)
    want = np.where(isnan, FP32.nan, want)
    bad = np.flatnonzero((got != want) & ~edge)
    assert bad.size == 0, (
        f"{op}: {bad.size} mismatches, e.g. a={int(a[bad[0]]):#010x} b={int(b[bad[0]]):#010x} "
        f"got={int(got[bad[0]]):#010x} numpy={int(rbits[bad[0]]):#010x}")
    return int((~edge).sum())


@pytest.mark.parametrize("op", ["add", "sub", "mul", "div"])
def test_fp32_random_vs_numpy(op):
    rng = np.random.default_rng(1234 + len(op))
    a, b = gen_pairs(FP32, 250_000, rng, op)
    assert _check_vs_numpy(op, a, b) > 200_000


@pytest.mark.parametrize("op", ["add", "sub", "mul", "div"])
def test_fp32_uniform_vs_numpy(op):
    rng = np.random.default_rng(99)
    a = rng.integers(0, 1 << 32, 200_000, dtype=np.int64)
    b = rng.integers(0, 1 << 32, 200_000, dtype=np.int64)
    assert _check_vs_numpy(op, a, b) > 190_000


@pytest.mark.parametrize("op", ["add", "sub", "mul", "div"])
def test_fp32_specials_all_pairs(op):
    sp = specials(FP32)
    a, b = np.meshgrid(sp, sp, indexing="ij")
    _check_vs_numpy(op, a.ravel(), b.ravel())
    got = getattr(FP32, op)(a, b)
    want = np.array([[ref_op(FP32, op, int(x), int(y)) for y in sp] for x in sp])
    assert np.array_equal(got, want.astype(np.uint64))


def test_fp32_directed_rules():
    f = FP32
    one, two = 0x3F800000, 0x40000000
    x = 0x40490FDB                                        # pi
    assert f.add(x, x | 0x80000000) == 0                  # x + (-x) = +0
    assert f.sub(x, x) == 0
    assert f.add(0x80000000, 0x80000000) == 0x80000000    # (-0) + (-0) = -0
    assert f.add(0x80000000, 0) == 0
    assert f.sub(0x80000000, 0) == 0x80000000             # -0 - +0 = -0
    assert f.add(0x80000001, 0x80000000) == 0x80000000  # subnormal reads as -0
    assert f.add(0x00000001, 0x80000000) == 0
    assert f.mul(0x00400000, one) == 0                    # DAZ
    assert f.mul(0x80400000, one) == 0x80000000
    assert f.div(one, 0) == f.pos_inf and f.div(one, 0x80000000) == f.neg_inf
    assert f.div(one, 0x00000010) == f.pos_inf            # subnormal divisor is zero
    assert f.div(0, 0) == f.nan and f.div(f.pos_inf, f.neg_inf) == f.nan
    assert f.mul(0, f.neg_inf) == f.nan and f.sub(f.pos_inf, f.pos_inf) == f.nan
    assert f.div(x, f.neg_inf) == 0x80000000
    assert f.add(0xFFC00001, one) == 0x7FC00000           # NaN in -> canonical NaN
    assert f.sub(one, 0x7FC00000) == 0x7FC00000           # sub keeps NaN canonical
    # rounding ties: 1 + 2^-24 -> 1 (even), (1+2^-23) + 2^-24 -> 1 + 2^-22
    assert f.add(one, 0x33800000) == one
    assert f.add(one + 1, 0x33800000) == one + 2
    # FTZ after rounding: min_normal*(1-2^-24) rounds up to min normal, not to zero
    below = f.from_float(2.0 ** -126 * (1 - 2.0 ** -25))
    assert below == 0x00800000
    assert f.mul(0x00800000, 0x3F000000) == 0             # min_normal / 2 -> 0
    assert f.mul(0x80800000, 0x3F000000) == 0x80000000
    assert f.mul(0x7F7FFFFF, two) == f.pos_inf            # overflow
    assert f.mul(0xFF7FFFFF, two) == f.neg_inf
    # (2 - 2^-23) * (1 + 2^-23) rounds up across the binade
    assert f.mul(0x3FFFFFFF, 0x3F800001) == 0x40000000


# --------------------------------------------------------- Fraction exact check
@pytest.mark.parametrize("fmt", [FP_RED, FloatFormat(8, 15), FloatFormat(5, 10), FP32],
                         ids=str)
@pytest.mark.parametrize("op", ["add", "mul", "div"])
def test_random_vs_fraction(fmt, op):
    rng = np.random.default_rng(7 * fmt.width + len(op))
    a, b = gen_pairs(fmt, 2500, rng, op)
    got = getattr(fmt, op)(a, b)
    for x, y, g in zip(a.tolist(), b.tolist(), got.tolist()):
        w = ref_op(fmt, op, x, y)
        assert g == w, f"{fmt} {op}({x:#x}, {y:#x}) = {g:#x}, exact reference {w:#x}"


def test_tiny_format_exhaustive_vs_fraction():
    fmt = FloatFormat(3, 3)                  # 7-bit floats: every pair, every op
    allv = np.arange(1 << fmt.width, dtype=np.int64)
    a, b = np.meshgrid(allv, allv, indexing="ij")
    a, b = a.ravel(), b.ravel()
    for op in ("add", "sub", "mul", "div"):
        got = getattr(fmt, op)(a, b).tolist()
        want = [ref_op(fmt, op, x, y) for x, y in zip(a.tolist(), b.tolist())]
        assert got == want, op


# ------------------------------------------------------------------ comparisons
def test_compare_fp32_vs_numpy():
    rng = np.random.default_rng(5)
    a, b = gen_pairs(FP32, 200_000, rng, "add")
    sp = specials(FP32)
    sa, sb = np.meshgrid(sp, sp, indexing="ij")
    a = np.concatenate([a, sa.ravel(), a[:1000]])
    b = np.concatenate([b, sb.ravel(), a[:1000]])        # also x vs itself
    fa = _daz32(a).view(np.float32)
    fb = _daz32(b).view(np.float32)
    assert np.array_equal(FP32.lt(a, b), fa < fb)
    assert np.array_equal(FP32.le(a, b), fa <= fb)
    assert np.array_equal(FP32.eq(a, b), fa == fb)
    assert np.array_equal(FP32.is_nan(a), np.isnan(fa))
    assert FP32.lt(a, b).dtype == bool


def test_compare_rules():
    f = FP32
    assert f.eq(0, 0x80000000) and f.eq(0x00000001, 0x80000000)   # zeros & subnormals
    assert not f.lt(0x80000000, 0) and f.le(0x80000000, 0)
    assert not f.lt(0x80000005, 0x00000003)
    assert not f.lt(f.nan, f.pos_inf) and not f.lt(f.neg_inf, f.nan)
    assert not f.eq(f.nan, f.nan) and not f.le(f.nan, f.nan)
    assert f.lt(f.neg_inf, 0xFF7FFFFF) and f.lt(0x7F7FFFFF, f.pos_inf)


# ------------------------------------------------------------------ conversions
@pytest.mark.filterwarnings("ignore:invalid value encountered in cast")
def test_from_float_fp32_vs_numpy():
    rng = np.random.default_rng(11)
    x = np.concatenate([
        rng.standard_normal(100_000) * np.exp2(rng.integers(-140, 140, 100_000)),
        rng.integers(0, 1 << 32, 50_000, dtype=np.int64).astype(np.uint32)
        .view(np.float32).astype(np.float64),
        [0.0, -0.0, np.inf, -np.inf, np.nan, 1e300, -1e300, 5e-324, 3.4028235e38,
         3.4028235677973366e38, 2.0 ** -126, 2.0 ** -149],
    ])
    got = FP32.from_float(x)
    assert got.dtype == np.uint64 and got.shape == x.shape
    with np.errstate(all="ignore"):
        ref = x.astype(np.float32)
    rbits = ref.view(np.uint32).astype(np.uint64)
    mag = np.abs(x)
    edge = (mag >= 2.0 ** -127) & (mag < 2.0 ** -125)
    want = np.where(mag < 2.0 ** -127, rbits & 0x80000000, rbits)
    want = np.where(np.isnan(x), FP32.nan, want)
    assert np.array_equal(got[~edge], want[~edge])
    # exactly representable normals round-trip both ways
    normal = (~np.isnan(x)) & (mag >= 2.0 ** -125) & (np.abs(ref) < np.inf)
    back = FP32.to_float(got[normal])
    assert np.array_equal(back, ref[normal].astype(np.float64))


@pytest.mark.filterwarnings("ignore:invalid value encountered in cast")
def test_to_float_fp32():
    rng = np.random.default_rng(3)
    bits = np.concatenate([rng.integers(0, 1 << 32, 100_000, dtype=np.int64), specials(FP32)])
    got = FP32.to_float(bits)
    assert got.dtype == np.float64
    ref = _daz32(bits).view(np.float32).astype(np.float64)
    nan = np.isnan(ref)
    assert np.array_equal(np.isnan(got), nan)
    assert np.array_equal(got[~nan], ref[~nan])
    assert np.array_equal(np.signbit(got[~nan]), np.signbit(ref[~nan]))


@pytest.mark.parametrize("fmt", [FP_RED, FloatFormat(8, 15), FloatFormat(3, 3)], ids=str)
def test_from_float_reduced_vs_fraction(fmt):
    rng = np.random.default_rng(fmt.width)
    span = (1 << (fmt.exp_w - 1)) + 4
    x = rng.standard_normal(3000) * np.exp2(rng.integers(-span, span, 3000))
    # values on and next to rounding ties of the format
    t = fmt.to_float(rng.integers(0, 1 << fmt.width, 1000))
    t = t[np.isfinite(t)]
    x = np.concatenate([x, t, t * (1 + 2.0 ** -(fmt.man_w + 1)),
                        np.nextafter(t * (1 + 2.0 ** -(fmt.man_w + 1)), 0)])
    got = fmt.from_float(x).tolist()
    for v, g in zip(x.tolist(), got):
        w = 0 if v == 0 else _round_exact(fmt, Fraction(v))
        if v == 0 and np.signbit(v):
            w = 1 << (fmt.width - 1)
        assert g == w, f"{fmt} from_float({v!r}) = {g:#x}, want {w:#x}"
    # bit pattern -> float -> bit pattern is the identity on normals and infinities
    b = np.arange(1 << min(fmt.width, 16), dtype=np.int64)
    b = b[((b >> fmt.man_w) & ((1 << fmt.exp_w) - 1)) != 0]
    b = b[~fmt.is_nan(b)]
    assert np.array_equal(fmt.from_float(fmt.to_float(b)), b.astype(np.uint64))


# ---------------------------------------------------------------- API behaviour
def test_attributes():
    f = FP32
    assert (f.exp_w, f.man_w, f.width, f.bias) == (8, 23, 32, 127)
    assert (f.one, f.pos_inf, f.neg_inf, f.nan) == (0x3F800000, 0x7F800000, 0xFF800000,
                                                    0x7FC00000)
    r = FP_RED
    assert (r.width, r.bias, r.one, r.nan) == (20, 31, 31 << 13, (63 << 13) | (1 << 12))
    with pytest.raises(ValueError):
        FloatFormat(1, 10)
    with pytest.raises(ValueError):
        FloatFormat(8, 40)
    with pytest.raises(TypeError):
        FP32.add(np.array([1.0]), 1)


def test_dtypes_broadcasting_and_chunks():
    f = FP32
    rng = np.random.default_rng(8)
    a = rng.integers(0, 1 << 32, (70_001,), dtype=np.int64)     # several kernel chunks
    one = f.one
    ref = f.mul(a, np.full(a.shape, one))
    assert np.array_equal(f.mul(a, one), ref)                   # Python int broadcast
    assert np.array_equal(f.mul(one, a), ref)
    assert np.array_equal(f.mul(a.astype(np.uint32), np.uint32(one)), ref)
    as_i32 = a.astype(np.uint32).view(np.int32)                 # negative int32 patterns
    assert np.array_equal(f.add(as_i32, 0), f.add(a, 0))
    assert np.array_equal(f.lt(as_i32, 0), f.lt(a, 0))
    m = a[:12].reshape(3, 4)
    col = a[12:15].reshape(3, 1)
    out = f.div(m, col)
    assert out.shape == (3, 4) and out.dtype == np.uint64
    assert np.array_equal(out, f.div(m, np.repeat(col, 4, axis=1)))
    s = f.add(one, one)
    assert s.shape == () and int(s) == 0x40000000
    assert f.neg(one) == 0xBF800000 and f.neg(f.nan) == f.nan | 0x80000000
    assert f.sub(a, a[::-1]).shape == a.shape
    assert f.add(np.zeros(0, np.int64), one).shape == (0,)

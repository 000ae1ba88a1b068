"""Floating-point stimulus shared by the golden-model tests (tests/host/test_softfloat.py) and the
RTL unit tests (tests/rtl/test_fp_rtl.py, test_pipe_units.py): directed special operands and random
operand pairs biased to the hard cases."""

from __future__ import annotations

import numpy as np

from rtunit.model.softfloat import FloatFormat

FP_RED = FloatFormat(6, 13)          # the reduced format the RTL tests also use


# ----------------------------------------------------------------------- stimulus
def specials(fmt: FloatFormat) -> np.ndarray:
    """Directed special operands of ``fmt``: zeros, subnormals, extremes, inf, NaNs."""
    M, W = fmt.man_w, fmt.width
    sgn = 1 << (W - 1)
    emax = (1 << fmt.exp_w) - 1
    pos = [
        0,                                    # +0
        1,                                    # smallest subnormal
        (1 << M) - 1,                         # largest subnormal
        1 << M,                               # smallest normal
        (1 << M) + 1,
        (2 << M) | ((1 << M) - 1),            # just below 4 * min normal
        fmt.one,                              # 1.0
        fmt.one + 1,                          # 1 + ulp
        fmt.one - 1,                          # 1 - ulp/2
        fmt.one | (1 << (M - 1)),             # 1.5
        (fmt.bias + 1) << M,                  # 2.0
        ((emax - 1) << M) | ((1 << M) - 1),   # max finite
        (emax - 1) << M,
        fmt.pos_inf,
        fmt.nan,
        fmt.pos_inf | 1,                      # NaN with another payload
        fmt.pos_inf | ((1 << M) - 1),
    ]
    return np.array(pos + [p | sgn for p in pos], dtype=np.int64)


def gen_pairs(fmt: FloatFormat, n: int, rng: np.random.Generator, op: str):
    """Random operand pairs (a, b) as int64 arrays of shape (n,), biased to the hard cases.

    Mixes uniform bit patterns, operands with nearby exponents (alignment, cancellation),
    sparse fractions (exact results and rounding ties), results near the overflow and
    FTZ thresholds for ``op`` in {"add", "mul", "div"}, and special values.
    """
    M, E, W = fmt.man_w, fmt.exp_w, fmt.width
    p = M + 1
    emax = (1 << E) - 1
    fmask = (1 << M) - 1

    def rnd(k, hi):
        return rng.integers(0, hi, size=k, dtype=np.int64)

    def pack(s, e, f):
        return (s << (W - 1)) | (np.clip(e, 0, emax) << M) | (f & fmask)

    kinds = rng.choice(7, size=n, p=[0.15, 0.30, 0.15, 0.10, 0.12, 0.08, 0.10])
    a = rnd(n, 1 << W)
    b = rnd(n, 1 << W)
    sa, sb = rnd(n, 2), rnd(n, 2)
    ea = rng.integers(1, emax, size=n)
    fa, fb = rnd(n, 1 << M), rnd(n, 1 << M)
    # 1: nearby exponents
    eb = ea + rng.integers(-(p + 4), p + 5, size=n)
    m = kinds == 1
    a[m], b[m] = pack(sa, ea, fa)[m], pack(sb, eb, fb)[m]
    # 2: sparse fractions (few significant bits: exact results and halfway cases)
    keep_a = rng.integers(0, M + 1, size=n)
    keep_b = rng.integers(0, M + 1, size=n)
    spa = fa & ~((np.int64(1) << (M - keep_a)) - 1)
    spb = fb & ~((np.int64(1) << (M - keep_b)) - 1)
    if op == "add":
        eb2 = ea + rng.integers(-(p + 2), p + 3, size=n)
    else:
        eb2 = rng.integers(1, emax, size=n)
    m = kinds == 2
    a[m], b[m] = pack(sa, ea, spa)[m], pack(sb, eb2, spb)[m]
    # 3: near-cancellation / quotient near one: b = +-a with a few ulps changed
    ulps = rng.integers(-4, 5, size=n)
    base = pack(0, ea, fa) + ulps
    m = kinds == 3
    flip = (1 - sa) if op == "add" else sa
    a[m], b[m] = pack(sa, ea, fa)[m], ((base & ((1 << (W - 1)) - 1)) | (flip << (W - 1)))[m]
    # 4: results near the FTZ / overflow thresholds
    tgt = rng.choice([-1, 0, 1, 2, emax - 2, emax - 1, emax, emax + 1], size=n)
    if op == "mul":          # ea + eb - bias ~ tgt
        eb4 = tgt - ea + fmt.bias
    elif op == "div":        # ea - eb + bias ~ tgt
        eb4 = ea - tgt + fmt.bias
    else:                    # both near the extreme exponents; cancellation near min normal
        ea = np.where(tgt < 3, rng.integers(1, min(4, emax), size=n), ea)
        ea = np.where(tgt >= 3, rng.integers(max(1, emax - 2), emax, size=n), ea)
        eb4 = ea + rng.integers(-2, 3, size=n)
    ok = (eb4 >= 1) & (eb4 < emax)
    m = (kinds == 4) & ok
    a[m], b[m] = pack(sa, ea, fa)[m], pack(sb, eb4, fb)[m]
    # 5: fraction patterns around the rounding point (all ones / all zeros low bits)
    lo = rng.integers(0, 4, size=n)
    fa5 = np.where(lo == 0, fmask, np.where(lo == 1, 0, fa | 1))
    fb5 = np.where(lo == 2, fmask, np.where(lo == 3, 1, fb))
    m = kinds == 5
    a[m], b[m] = pack(sa, ea, fa5)[m], pack(sb, eb, fb5)[m]
    # 6: specials on one or both sides
    sp = specials(fmt)
    m = kinds == 6
    which = rnd(n, 3)
    a = np.where(m & (which != 1), sp[rnd(n, sp.size)], a)
    b = np.where(m & (which != 0), sp[rnd(n, sp.size)], b)
    return a & ((1 << W) - 1), b & ((1 << W) - 1)

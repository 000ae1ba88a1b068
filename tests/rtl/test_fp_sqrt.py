"""rtl/fp/fp_sqrt.v (the frame unit's square root) against FloatFormat.sqrt, bit for bit.

tests/tb/tb_fp.v (unit 4, test_fp_rtl.run_unit) streams operands through one fp_sqrt with
random idle cycles on the input and random backpressure on the output; every result must equal softfloat's and come
back in order with its tag. Vectors per device format (fp32, fp24, fp20, fp16; every pattern
of fp16 and of the 8-bit (4, 3)): the directed specials (zeros, subnormals, negatives, inf,
NaNs, extremes), exact squares, operands whose root lies within a few 2^-60 of a rounding
midpoint (from both sides), and random bit patterns with both exponent parities. A second
run without gaps checks the documented latency (MAN_W + 3 cycles, 1 for special operands).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fpvectors import specials
from rtunit.model.softfloat import FloatFormat
from conftest import full
from test_fp_rtl import run_unit

FORMATS = {"fp32": (8, 23), "fp24": (8, 15), "fp20": (6, 13), "fp16": (5, 10), "e4m3": (4, 3)}


def run_sqrt(tmp_path: Path, fmt: FloatFormat, a, seed=1, idle=0, bp=0):
    """Stream ``a`` through tb_fp's fp_sqrt; return (results uint64, cycles)."""
    a = np.asarray(a, dtype=np.int64)
    return run_unit(tmp_path, (fmt.exp_w, fmt.man_w, 2, 2), "sqrt", a, np.zeros_like(a),
                    seed=seed, idle=idle, bp=bp)


def vectors(fmt: FloatFormat, n: int, rng: np.random.Generator) -> np.ndarray:
    """Directed and random radicands (int64 bit patterns)."""
    M, E, W = fmt.man_w, fmt.exp_w, fmt.width
    emax = (1 << E) - 1
    if W <= 16:                                   # every pattern
        return np.arange(1 << W, dtype=np.int64)
    parts = [specials(fmt)]
    # uniform bit patterns (a quarter negative) and positive normals of every exponent
    parts.append(rng.integers(0, 1 << W, n, dtype=np.int64))
    e = rng.integers(1, emax, n, dtype=np.int64)
    parts.append((e << M) | rng.integers(0, 1 << M, n, dtype=np.int64))
    # exact squares: r with at most (M + 1) // 2 significant bits, r^2 exact
    k = (M + 1) // 2
    r = rng.integers(1 << (k - 1), 1 << k, n, dtype=np.int64)
    sq = r * r                                           # 2k-1 or 2k bits <= M + 1
    nb = np.floor(np.log2(sq.astype(np.float64))).astype(np.int64) + 1
    frac = (sq << (M + 1 - nb)) & ((1 << M) - 1)
    ee = rng.integers(1, emax, n, dtype=np.int64)
    ee = ee - ((ee - fmt.bias) & 1)                      # even unbiased exponent: exact square
    ee = np.where(ee < 1, ee + 2, ee)
    parts.append((ee << M) | frac)
    # near-midpoint roots: x the rounding of (q + 1/2 ulp)^2, and its neighbours
    q = rng.integers(1 << M, 1 << (M + 1), n, dtype=np.int64)   # root significand, M+1 bits
    mid = (2 * q + 1).astype(object)
    near = []
    for i in range(n):
        s2 = mid[i] * mid[i]                             # (2q+1)^2: 2M+4 or 2M+5 bits
        sh = s2.bit_length() - (M + 1)
        x = (s2 + (1 << (sh - 1))) >> sh                 # M+1 significant bits
        if x >> (M + 1):
            x >>= 1
            sh += 1
        ebi = int(ee[i]) - ((int(ee[i]) - fmt.bias - sh) & 1)
        for d in (-1, 0, 1):
            xd = x + d
            if (1 << M) <= xd < (1 << (M + 1)) and 1 <= ebi < emax:
                near.append((ebi << M) | (xd & ((1 << M) - 1)))
    parts.append(np.array(near, dtype=np.int64))
    return np.concatenate(parts)


def assert_match(fmt, a, got, want):
    bad = np.flatnonzero(got != want)
    if bad.size:
        i, w = bad[0], (fmt.width + 3) // 4
        raise AssertionError(f"{fmt}: {bad.size} of {got.size} roots differ; first "
                             f"sqrt({int(a[i]):0{w}x}) rtl {int(got[i]):0{w}x} golden "
                             f"{int(want[i]):0{w}x}")


def coverage(fmt: FloatFormat, a, want) -> dict:
    """Exact roots, roots within 2^-(M+8) ulp-halves of a midpoint, NaNs, both parities."""
    M = fmt.man_w
    x = fmt.to_float(a)
    r = fmt.to_float(want)
    ok = np.isfinite(x) & (x > 0)
    with np.errstate(all="ignore"):
        exact = ok & (r * r == x)                       # float64 exact for M <= 23
        # distance of the true root from the midpoint above or below r, in ulps
        e = np.floor(np.log2(np.where(ok, r, 1.0)))
        ulp = np.exp2(e - M)
        t = np.sqrt(np.where(ok, x, 1.0))
        dist = np.abs(np.abs(t - r) - ulp / 2) / ulp
    ea = (np.asarray(a) >> M) & ((1 << fmt.exp_w) - 1)
    return {"exact": int(exact.sum()), "near_mid": int((ok & (dist < 1e-3)).sum()),
            "nan": int((want == np.uint64(fmt.nan)).sum()),
            "odd": int((ok & ((ea & 1) == 0)).sum()), "even": int((ok & ((ea & 1) == 1)).sum())}


# `make test`: fp32 and the exhaustive fp16 and e4m3; fp24 and fp20 in `make test-full`
@pytest.mark.parametrize("name", [n if n not in ("fp24", "fp20") else full(n, id=n)
                                  for n in FORMATS])
def test_fp_sqrt_matches_softfloat(tmp_path, name):
    """Every root bit for bit, in order, under random input gaps and output stalls."""
    fmt = FloatFormat(*FORMATS[name])
    rng = np.random.default_rng(fmt.exp_w * 100 + fmt.man_w)
    a = vectors(fmt, 6000, rng)
    want = fmt.sqrt(a)
    got, _ = run_sqrt(tmp_path, fmt, a, seed=fmt.man_w, idle=30, bp=30)
    assert_match(fmt, a, got, want)
    cov = coverage(fmt, a, want)
    assert cov["nan"] > 10 and cov["odd"] > 50 and cov["even"] > 50, cov
    if fmt.width > 8:
        assert cov["exact"] > 50 and cov["near_mid"] > 20, cov
    # the sign rules the frame unit relies on
    sg = 1 << (fmt.width - 1)
    spec = np.array([0, sg, sg | 1, fmt.pos_inf, fmt.neg_inf, fmt.nan, sg | fmt.one])
    got, _ = run_sqrt(tmp_path, fmt, spec, seed=2)
    assert [int(v) for v in got] == [0, sg, sg, fmt.pos_inf, fmt.nan, fmt.nan, fmt.nan]


@pytest.mark.parametrize("name", ["fp32", "fp16"])
def test_fp_sqrt_latency(tmp_path, name):
    """Back to back without gaps: MAN_W + 3 cycles per positive normal, 1 per special."""
    fmt = FloatFormat(*FORMATS[name])
    rng = np.random.default_rng(7)
    a = rng.integers(0, 1 << fmt.width, 3000, dtype=np.int64)
    a[::7] = specials(fmt)[rng.integers(0, len(specials(fmt)), len(a[::7]))]
    got, cycles = run_sqrt(tmp_path, fmt, a, seed=3)
    assert_match(fmt, a, got, fmt.sqrt(a))
    M, E = fmt.man_w, fmt.exp_w
    ea = (a >> M) & ((1 << E) - 1)
    normal = (ea != 0) & (ea != (1 << E) - 1) & ((a >> (fmt.width - 1)) == 0)
    assert cycles == int((~normal).sum()) + (M + 3) * int(normal.sum())

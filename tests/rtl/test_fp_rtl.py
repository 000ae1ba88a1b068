"""The RTL floating-point units (rtl/fp/fp_add.v, fp_mul.v, fp_div.v, fp_cmp.v) against the
bit-exact golden model host/rtunit/model/softfloat.py.

One testbench (tests/tb/tb_fp.v) holds all four units at one format; each Verilator build
is one point of a parameter sweep over formats and pipeline depths. For every unit the
vectors are random operand pairs biased to the hard cases (``gen_pairs`` of
tests/host/test_softfloat.py plus exact rounding ties and x - x built here), all pairs of the
directed special operands, and for the 8-bit format (4, 3) every operand pair. They are
streamed with random idle cycles on the input and random backpressure on the output;
every result must equal softfloat bit for bit and come back in order with its tag. A
second, short run without gaps checks the documented throughput and latency exactly.
Coverage counters (ties, overflows, FTZ results, cancellations) make sure the hard cases
were really exercised.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import full

import vsim
from rtunit.model.softfloat import FloatFormat
from fpvectors import gen_pairs, specials

SOURCES = ["tests/tb/tb_fp.v", "rtl/fp/fp_add.v", "rtl/fp/fp_mul.v", "rtl/fp/fp_div.v", "rtl/fp/fp_cmp.v",
           "rtl/fp/fp_sqrt.v", "rtl/lib/pipe_ctrl.v"]
UNITS = {"add": 0, "mul": 1, "div": 2, "cmp": 3, "sqrt": 4}     # sqrt: tests/rtl/test_fp_sqrt.py
TAG_BITS = 16

# (exp_w, man_w, ADD_STAGES, MUL_STAGES): every pipeline depth 1..4 of both pipelined units
# appears at least once; (4, 3) is small enough to test every operand pair.
CONFIGS = [
    (8, 23, 2, 2),      # fp32, the configuration rt_core uses
    (8, 23, 4, 1),
    (8, 15, 1, 3),      # bf24-like
    (6, 13, 3, 4),      # 20-bit
    (5, 10, 4, 2),      # fp16-like
    (4, 3, 1, 3),       # 8-bit, exhaustive
]
IDS = [f"e{e}m{m}-add{a}-mul{u}" for e, m, a, u in CONFIGS]
N_RANDOM = {"add": 40_000, "mul": 30_000, "div": 20_000, "cmp": 30_000}


# ------------------------------------------------------------------------- running
def run_unit(tmp_path: Path, cfg, unit: str, a, b, sub=None, seed=1, idle=0, bp=0,
             div_bits=1):
    """Stream operations through one unit of tb_fp; return (results, cycles).

    Parameters
    ----------
    cfg : tuple
        (exp_w, man_w, add_stages, mul_stages), one entry of CONFIGS.
    unit : str
        "add", "mul", "div", "cmp" or "sqrt" (b ignored).
    a, b : int64 arrays, shape (n,)
        Operand bit patterns.
    sub : int array, shape (n,), optional
        Subtract flags (fp_add only).
    div_bits : int
        fp_div's BITS (quotient bits per cycle).

    Returns
    -------
    y : np.ndarray of np.uint64, shape (n,)
        Result bit patterns (fp_cmp: ``lt | eq << 1 | unord << 2``).
    cycles : int
        Cycles from the first accepted operation to the last result.
    """
    e, m, sa, sm = cfg
    binary = vsim.build("tb_fp", "tb_fp", SOURCES,
                        params={"EXP_W": e, "MAN_W": m, "ADD_STAGES": sa, "MUL_STAGES": sm,
                                "DIV_BITS": div_bits})
    n = len(a)
    assert n <= 1 << 18
    sub = np.zeros(n, dtype=np.int64) if sub is None else np.asarray(sub, dtype=np.int64)
    words = [(int(s) << 64) | (int(x) << 32) | int(y) for s, x, y in zip(sub, a, b)]
    tag = f"{unit}-{seed}"
    vin, vout = tmp_path / f"in-{tag}.hex", tmp_path / f"out-{tag}.hex"
    vsim.write_hex(vin, words, 80)
    vsim.run(binary, {"in": vin, "out": vout, "n": n, "unit": UNITS[unit], "seed": seed,
                      "idle": idle, "bp": bp}, timeout=120)
    lines = vout.read_text().split("\n")
    cyc = [ln for ln in lines if ln.startswith("cycles")]
    assert len(cyc) == 1, "testbench did not finish"
    got = np.array([int(ln, 16) for ln in lines if ln and not ln.startswith("cycles")],
                   dtype=np.uint64)
    assert got.size == n
    tags = (got >> np.uint64(32)) & np.uint64((1 << TAG_BITS) - 1)
    exp_tags = np.arange(n, dtype=np.uint64) & np.uint64((1 << TAG_BITS) - 1)
    bad = np.flatnonzero(tags != exp_tags)
    assert bad.size == 0, f"results out of order / tag lost at index {bad[0]}"
    return got & np.uint64(0xFFFFFFFF), int(cyc[0].split()[1])


def golden(fmt: FloatFormat, unit: str, a, b, sub=None) -> np.ndarray:
    """softfloat results in the testbench's output encoding, shape (n,) uint64."""
    if unit == "add":
        return np.where(np.asarray(sub) != 0, fmt.sub(a, b), fmt.add(a, b)).astype(np.uint64)
    if unit == "mul":
        return fmt.mul(a, b)
    if unit == "div":
        return fmt.div(a, b)
    lt = fmt.lt(a, b).astype(np.uint64)
    eq = fmt.eq(a, b).astype(np.uint64)
    un = (fmt.is_nan(a) | fmt.is_nan(b)).astype(np.uint64)
    return lt | (eq << np.uint64(1)) | (un << np.uint64(2))


def assert_match(fmt, unit, a, b, sub, got, want):
    bad = np.flatnonzero(got != want)
    if bad.size:
        i = bad[0]
        op = ("sub" if sub is not None and sub[i] else unit)
        w = (fmt.width + 3) // 4
        raise AssertionError(
            f"{fmt} {unit}: {bad.size} of {got.size} results differ; first #{i}: "
            f"{op}({int(a[i]):0{w}x}, {int(b[i]):0{w}x}) rtl {int(got[i]):0{w}x} "
            f"golden {int(want[i]):0{w}x}")


# ------------------------------------------------------------------------- stimulus
def add_extras(fmt: FloatFormat, n: int, rng: np.random.Generator):
    """Operand pairs for the adder that gen_pairs does not aim at, shape (n,) each.

    Exact rounding ties (the smaller operand's significand ends in exactly half an ulp of
    the larger one after alignment) and x + (-x) / x - x at every exponent.
    """
    M, W, E = fmt.man_w, fmt.width, fmt.exp_w
    emax = (1 << E) - 1
    s = rng.integers(0, 2, size=(2, n), dtype=np.int64)
    ea = rng.integers(1, emax, size=n, dtype=np.int64)
    fa = rng.integers(0, 1 << M, size=n, dtype=np.int64)
    d = rng.integers(1, M + 2, size=n, dtype=np.int64)               # 1 .. M+1
    eb = ea - d
    sig = ((rng.integers(0, 1 << M, size=n, dtype=np.int64) | (1 << M)) >> d << d) \
        | (np.int64(1) << (d - 1))
    a = (s[0] << (W - 1)) | (ea << M) | fa
    b = (s[1] << (W - 1)) | (np.maximum(eb, 0) << M) | (sig & ((1 << M) - 1))
    b = np.where(eb >= 1, b, rng.integers(0, 1 << W, size=n, dtype=np.int64))
    # a quarter: b = a or -a (with random sub, half of them cancel exactly)
    h = n // 2
    b[h:] = a[h:] ^ (s[1][h:] << (W - 1))
    # a quarter: +-max finite plus something of the same sign at or just below half its ulp
    # (rounding carries the sum into overflow, or not)
    q = 3 * n // 4
    amax = ((emax - 1) << M) | ((1 << M) - 1)
    a[q:] = amax | (s[0][q:] << (W - 1))
    eb = emax - 1 - (M + 1) - rng.integers(0, 2, size=n - q)
    b[q:] = (s[0][q:] << (W - 1)) | (np.maximum(eb, 1) << M) | fa[q:]
    return a, b


def mul_extras(fmt: FloatFormat, n: int, rng: np.random.Generator):
    """Operand pairs whose product significand lies just below a power of two and whose
    exponent sits at the FTZ or the overflow threshold, shape (n,) each: rounding up then
    decides between zero and the smallest normal, or between max finite and infinity."""
    M, W, E = fmt.man_w, fmt.width, fmt.exp_w
    p = M + 1
    emax = (1 << E) - 1
    ma = rng.integers(1 << M, 1 << p, size=n, dtype=np.int64)
    mb = ((np.int64(1) << (2 * p - 1)) - 1) // ma             # ma * mb just below 2**(2p-1)
    tgt = np.where(rng.random(n) < 0.5, 0, emax - 1) + fmt.bias   # ea + eb
    lo = np.maximum(1, tgt - (emax - 1))
    hi = np.minimum(emax - 1, tgt - 1)
    ea = lo + (rng.random(n) * (hi - lo + 1)).astype(np.int64)
    eb = tgt - ea
    s = rng.integers(0, 2, size=(2, n), dtype=np.int64)
    a = (s[0] << (W - 1)) | (ea << M) | (ma & ((1 << M) - 1))
    b = (s[1] << (W - 1)) | (eb << M) | (mb & ((1 << M) - 1))
    return a, b


def random_vectors(fmt: FloatFormat, unit: str, n: int, seed: int):
    """(a, b, sub) for one unit: biased random pairs + all pairs of special operands."""
    rng = np.random.default_rng(seed)
    op = "add" if unit in ("add", "cmp") else unit
    a, b = gen_pairs(fmt, n, rng, op)
    sp = specials(fmt)
    sa, sb = np.meshgrid(sp, sp)
    parts_a, parts_b = [a, sa.ravel()], [b, sb.ravel()]
    if unit in ("add", "mul"):
        ea, eb = (add_extras if unit == "add" else mul_extras)(fmt, n // 4, rng)
        parts_a.append(ea)
        parts_b.append(eb)
    a = np.concatenate(parts_a)
    b = np.concatenate(parts_b)
    sub = rng.integers(0, 2, size=a.size, dtype=np.int64) if unit == "add" else None
    if sub is not None:
        # gen_pairs aims its add cases (cancellation, ties) at a + b; keep them for a - b by
        # flipping b's sign where the op is a subtraction.
        flip = (sub == 1) & (rng.random(a.size) < 0.8)
        b = np.where(flip, b ^ (1 << (fmt.width - 1)), b)
    return a, b, sub


def exhaustive_vectors(fmt: FloatFormat, unit: str, seed: int):
    """Every operand pair of a tiny format (random subtract flag for the adder)."""
    x = np.arange(1 << fmt.width, dtype=np.int64)
    a, b = (g.ravel() for g in np.meshgrid(x, x))
    sub = (np.random.default_rng(seed).integers(0, 2, size=a.size, dtype=np.int64)
           if unit == "add" else None)
    return a, b, sub


# ------------------------------------------------------------------------- coverage
def coverage(fmt: FloatFormat, unit: str, a, b, sub, want) -> dict:
    """Count the hard cases in a vector set (from the golden results and exact float64).

    Returns counts of: ties (exact result exactly halfway between two neighbours), overflow
    (finite operands, infinite result), ftz (finite non-zero operands, exact result non-zero
    but flushed to zero), cancel (finite non-zero operands giving an exact zero sum),
    min_normal (exact result below the smallest normal that rounds up to it, so it is kept)
    and round_ovf (exact result below 2**emax that rounds up to it, giving infinity).
    """
    M, W = fmt.man_w, fmt.width
    fa, fb = fmt.to_float(a), fmt.to_float(b)
    fin = np.isfinite(fa) & np.isfinite(fb)
    nz = fin & (fa != 0) & (fb != 0)
    with np.errstate(all="ignore"):
        if unit == "add":
            exact = np.where(np.asarray(sub) != 0, fa - fb, fa + fb)
            # float64 is exact when the exponents are within 52 - (M + 1) of each other
            ok = np.abs(np.log2(np.abs(fa) + 1e-300) - np.log2(np.abs(fb) + 1e-300)) < 50 - M
        elif unit == "mul":
            exact, ok = fa * fb, np.ones(a.size, bool)
        else:
            exact, ok = fa / fb, np.zeros(a.size, bool)     # quotients are never ties
        r = fmt.to_float(want)
        rfin = np.isfinite(r) & (r != 0)
        e = np.floor(np.log2(np.where(rfin, np.abs(r), 1.0)))
        ulp = np.exp2(e - M)
        tie = nz & ok & rfin & (np.abs(exact - r) * 2 == ulp)
    rmag = want.astype(np.int64) & ((1 << (W - 1)) - 1)
    tiny = 2.0 ** (1 - fmt.bias)                        # smallest normal
    huge = 2.0 ** ((1 << fmt.exp_w) - 1 - fmt.bias)     # first power of two beyond range
    return {
        "min_normal": int((nz & ok & (rmag == 1 << M) & (np.abs(exact) < tiny)).sum()),
        "round_ovf": int((nz & ok & (rmag == fmt.pos_inf) & (np.abs(exact) < huge)).sum()),
        "ties": int(tie.sum()),
        "overflow": int((fin & (rmag == fmt.pos_inf)).sum()),
        "ftz": int((nz & (rmag == 0) & (exact != 0)).sum()),
        "cancel": int((nz & (exact == 0)).sum()),
    }


# ------------------------------------------------------------------------- tests
@pytest.mark.parametrize("unit", ["add", "mul", "div", "cmp"])
@pytest.mark.parametrize("cfg", CONFIGS, ids=IDS)
def test_fp_unit_matches_softfloat(tmp_path, cfg, unit):
    """Every result bit for bit, in order, under random input gaps and output stalls."""
    e, m, add_st, mul_st = cfg
    fmt = FloatFormat(e, m)
    seed = 1000 * e + 10 * m + UNITS[unit]
    if fmt.width <= 8:
        a, b, sub = exhaustive_vectors(fmt, unit, seed)
    else:
        a, b, sub = random_vectors(fmt, unit, N_RANDOM[unit], seed)
    want = golden(fmt, unit, a, b, sub)
    got, _ = run_unit(tmp_path, cfg, unit, a, b, sub, seed=seed % 97 + 1, idle=30, bp=30)
    assert_match(fmt, unit, a, b, sub, got, want)

    if unit == "cmp":
        # lt/eq also give le; and the outcomes must all occur
        lt, eq, un = (got & 1) != 0, (got & 2) != 0, (got & 4) != 0
        assert np.array_equal(lt | eq, fmt.le(a, b))
        assert lt.sum() > 100 and eq.sum() > 100 and un.sum() > 100 and (~(lt | eq | un)).sum() > 100
        return
    cov = coverage(fmt, unit, a, b, sub, want)
    nan = int((want == np.uint64(fmt.nan)).sum())
    assert nan > 50, f"only {nan} NaN results"
    assert cov["overflow"] > 20 and cov["ftz"] > 20, cov
    if unit in ("add", "mul"):
        assert cov["ties"] > 50 and cov["round_ovf"] > 20, cov
    if unit == "mul":
        assert cov["min_normal"] > 20, cov
    if unit == "add":
        assert cov["cancel"] > 50, cov


@pytest.mark.slow
@pytest.mark.parametrize("cfg", [CONFIGS[0], full(CONFIGS[2]), full(CONFIGS[3]), CONFIGS[4]],
                         ids=[IDS[0], IDS[2], IDS[3], IDS[4]])
def test_fp_throughput_and_latency(tmp_path, cfg):
    """Without gaps: fp_add / fp_mul take one op per cycle with latency STAGES; fp_div takes
    MAN_W + 4 cycles per finite non-zero division and 1 per special one; fp_cmp is a wire."""
    e, m, add_st, mul_st = cfg
    fmt = FloatFormat(e, m)
    a, b, sub = random_vectors(fmt, "add", 1500, seed=e + m)
    n = a.size
    for unit, stages in (("add", add_st), ("mul", mul_st), ("cmp", 0)):
        got, cycles = run_unit(tmp_path, cfg, unit, a, b, sub if unit == "add" else None,
                               seed=3)
        assert_match(fmt, unit, a, b, sub if unit == "add" else None, got,
                     golden(fmt, unit, a, b, sub))
        assert cycles == n - 1 + stages, (unit, cycles, n)
    got, cycles = run_unit(tmp_path, cfg, "div", a, b, seed=4)
    assert_match(fmt, "div", a, b, None, got, golden(fmt, "div", a, b))
    ea, eb = (a >> m) & ((1 << e) - 1), (b >> m) & ((1 << e) - 1)
    special = (ea == 0) | (eb == 0) | (ea == (1 << e) - 1) | (eb == (1 << e) - 1)
    want_cycles = int(special.sum()) + (m + 4) * int((~special).sum())
    assert cycles == want_cycles, (cycles, want_cycles)


@pytest.mark.slow
@pytest.mark.parametrize("cfg", [CONFIGS[0], full(CONFIGS[3]), CONFIGS[4], full(CONFIGS[5])],
                         ids=[IDS[0], IDS[3], IDS[4], IDS[5]])
def test_fp_div_two_bits_per_cycle(tmp_path, cfg):
    """fp_div with BITS = 2 (rt_fpu's divider): bit-exact, with random gaps and backpressure,
    in ceil((MAN_W + 2) / 2) + 2 cycles per finite non-zero division. MAN_W + 2 is odd in
    fp32 / e6m13 / e4m3 (the extra bit joins the sticky bit) and even in fp16."""
    e, m, _, _ = cfg
    fmt = FloatFormat(e, m)
    a, b, _ = random_vectors(fmt, "div", 4000, seed=e + 3 * m)
    got, _ = run_unit(tmp_path, cfg, "div", a, b, seed=5, idle=20, bp=20, div_bits=2)
    assert_match(fmt, "div", a, b, None, got, golden(fmt, "div", a, b))
    got, cycles = run_unit(tmp_path, cfg, "div", a, b, seed=6, div_bits=2)
    assert_match(fmt, "div", a, b, None, got, golden(fmt, "div", a, b))
    ea, eb = (a >> m) & ((1 << e) - 1), (b >> m) & ((1 << e) - 1)
    special = (ea == 0) | (eb == 0) | (ea == (1 << e) - 1) | (eb == (1 << e) - 1)
    want_cycles = int(special.sum()) + ((m + 3) // 2 + 2) * int((~special).sum())
    assert cycles == want_cycles, (cycles, want_cycles)

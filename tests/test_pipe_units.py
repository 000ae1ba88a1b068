"""Pipelined units of the many-rays-in-flight core against the golden model.

- ``fp_div_pipe`` (tests/tb/tb_fp_div_pipe.v): one division per cycle, bit for bit
  ``softfloat.div`` (the semantics of fp_div), on random operand pairs biased to the hard
  cases (``gen_pairs``), every pair of directed special operands and, for an 8-bit format,
  every operand pair; random idle cycles on the input and backpressure on the output, tags
  back in order; then a run without gaps checks one operation per cycle and the latency.
  Formats fp32, fp20, fp16 and (4, 3) with 1..4 restoring rows per stage.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
from rtunit.softfloat import FloatFormat
from test_softfloat import gen_pairs, specials

FORMATS = {"fp32": (8, 23), "fp20": (6, 13), "fp16": (5, 10), "fp8": (4, 3)}
DIV_SOURCES = ["tests/tb/tb_fp_div_pipe.v", "rtl/fp_div_pipe.v"]
# (format, ROWS): every format, 1..4 rows per stage, a row count that does not divide the
# MAN_W + 2 iterations (fp32: 25 rows in stages of 2 and 4; fp20: 15 in stages of 4)
DIV_CONFIGS = [("fp32", 1), ("fp32", 4), ("fp20", 2), ("fp20", 4), ("fp16", 3), ("fp8", 1)]


def div_stages(man_w: int, rows: int) -> int:
    """fp_div_pipe's latency: decode, ceil((MAN_W+2)/ROWS) row stages, round."""
    return -(-(man_w + 2) // rows) + 2


def run_div(tmp_path: Path, fmt_name: str, rows: int, a, b, seed=1, idle=0, bp=0):
    """Stream (a, b) through fp_div_pipe; return (results, tags, cycles)."""
    e, m = FORMATS[fmt_name]
    binary = vsim.build("fp_div_pipe", "tb_fp_div_pipe", DIV_SOURCES,
                        params={"EXP_W": e, "MAN_W": m, "ROWS": rows})
    vin, vout = tmp_path / f"div-{seed}.hex", tmp_path / f"div-{seed}.out"
    vsim.write_hex(vin, [(int(x) << 32) | int(y) for x, y in zip(a, b)], 64)
    vsim.run(binary, {"in": vin, "out": vout, "n": len(a), "seed": seed, "idle": idle, "bp": bp},
             timeout=120)
    lines = vout.read_text().split("\n")
    cycles = int([ln for ln in lines if ln.startswith("cycles")][0].split()[1])
    words = np.array([int(ln, 16) for ln in lines if ln and not ln.startswith("cycles")],
                     dtype=np.uint64)
    return words & np.uint64(0xFFFFFFFF), words >> np.uint64(32), cycles


def div_vectors(f: FloatFormat, rng: np.random.Generator, n: int):
    """Random hard-case pairs, all pairs of specials, exhaustive for tiny formats."""
    a, b = gen_pairs(f, n, rng, "div")
    sp = specials(f)
    sa, sb = np.meshgrid(sp, sp)
    a, b = np.concatenate([a, sa.ravel()]), np.concatenate([b, sb.ravel()])
    if f.width <= 8:
        ea, eb = np.meshgrid(np.arange(1 << f.width), np.arange(1 << f.width))
        a, b = np.concatenate([a, ea.ravel()]), np.concatenate([b, eb.ravel()])
    return a.astype(np.int64), b.astype(np.int64)


@pytest.mark.parametrize("fmt_name,rows", DIV_CONFIGS, ids=[f"{f}-rows{r}" for f, r in DIV_CONFIGS])
def test_fp_div_pipe_matches_golden(tmp_path, fmt_name, rows):
    f = FloatFormat(*FORMATS[fmt_name])
    rng = np.random.default_rng(100 + rows)
    a, b = div_vectors(f, rng, 12_000)
    want = f.div(a, b)
    y, tags, _ = run_div(tmp_path, fmt_name, rows, a, b, seed=rows, idle=25, bp=35)
    assert len(y) == len(a)
    assert np.array_equal(tags, np.arange(len(a), dtype=np.uint64) & np.uint64(0xFFFF))
    bad = np.nonzero(y != want)[0]
    assert len(bad) == 0, (f"{len(bad)} of {len(a)} differ; first a={a[bad[0]]:#x} "
                           f"b={b[bad[0]]:#x}: rtl {int(y[bad[0]]):#x} golden {int(want[bad[0]]):#x}")
    # the vectors reach the hard cases: inexact quotients rounded up, overflow, FTZ, NaN
    e = (want >> np.uint64(f.man_w)) & np.uint64((1 << f.exp_w) - 1)
    assert (e == (1 << f.exp_w) - 1).sum() > 50 and (e == 0).sum() > 50
    assert (want == f.nan).sum() > 10


@pytest.mark.parametrize("fmt_name,rows", [("fp32", 1), ("fp20", 4)])
def test_fp_div_pipe_one_per_cycle(tmp_path, fmt_name, rows):
    """Without gaps or backpressure: n divisions in n + latency - 1 cycles."""
    f = FloatFormat(*FORMATS[fmt_name])
    a, b = gen_pairs(f, 2000, np.random.default_rng(5), "div")
    y, _, cycles = run_div(tmp_path, fmt_name, rows, a, b, seed=9)
    assert np.array_equal(y, f.div(a, b))
    assert cycles == len(a) + div_stages(f.man_w, rows)

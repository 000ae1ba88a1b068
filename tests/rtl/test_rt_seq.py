"""rt_seq, the micro-sequencer of rt_tri and rt_tri_wt, against a Python model of its programs.

tests/tb/tb_rt_seq.v runs a program over 32 registers on one rt_fpu: registers 0..3 are record
words that arrive at random after the start (garbage before, so an early read shows), r31 is the
divider's quotient, OP_CHK goes on while r4 is not negative. The model runs the same rows one at
a time with the golden float operations (rtunit.model.softfloat); issue order, overlap and
stalls may change only when a row runs, never its operands, so the register files must match
bit for bit. Programs: directed ones (a dependency chain, back-to-back writes of one register,
independent rows that fill the pipelines, an early OP_CHK exit) and random ones; both issue
styles (READ_STAGE 0 with two write ports as rt_tri_wt, READ_STAGE 1 with one as rt_tri), with
random gaps in the record load and random stalls on every handshake with the FP units.
"""

from __future__ import annotations

import numpy as np
import pytest

import vsim
from conftest import full
from rtunit.model.softfloat import FloatFormat

OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_CHK = 0, 1, 2, 3, 4
NLATE = 4                      # record words r0..r3 (read-only)
R_Q = 31                       # the quotient
WRITTEN = 0x7FFF_FFF0          # r4..r30 have pending bits
F = FloatFormat(8, 23)


def prog_param(rows: list[tuple[int, int, int, int]]) -> str:
    """The PROG parameter (row 0 in the top bits) as a Verilog literal."""
    v = 0
    for op, d, a, b in rows:
        v = (v << 18) | (op << 15) | (d << 10) | (a << 5) | b
    return f"{18 * len(rows)}'h{v:x}"


def model(rows, regs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Run ``rows`` on (32, N) register files; returns (registers, miss)."""
    r = regs.copy()
    alive = np.ones(r.shape[1], dtype=bool)
    for op, d, a, b in rows:
        if op == OP_CHK:
            alive &= (r[4] >> np.uint64(31)) == 0
            continue
        fn = {OP_ADD: F.add, OP_SUB: F.sub, OP_MUL: F.mul, OP_DIV: F.div}[op]
        dst = R_Q if op == OP_DIV else d
        r[dst] = np.where(alive, fn(r[a], r[b]), r[dst])
    return r, ~alive


def random_program(rng: np.random.Generator, n: int) -> list[tuple[int, int, int, int]]:
    """n rows over r0..r15, one OP_DIV about halfway (r31 read only after it), maybe an
    OP_CHK before it, and a last row that reads r31 (so the quotient is back at the end)."""
    rows = []
    div_at = int(rng.integers(n // 3, 2 * n // 3))
    chk_at = int(rng.integers(1, div_at)) if rng.random() < 0.5 else -1
    for k in range(n - 1):
        srcs = list(range(16)) + ([R_Q] * 4 if k > div_at else [])
        if k == div_at:
            rows.append((OP_DIV, 0, int(rng.integers(0, 16)), int(rng.integers(0, 16))))
        elif k == chk_at:
            rows.append((OP_CHK, 0, 0, 0))
        else:
            op = int(rng.choice([OP_ADD, OP_SUB, OP_MUL]))
            rows.append((op, int(rng.integers(4, 16)), int(rng.choice(srcs)), int(rng.choice(srcs))))
    rows.append((OP_MUL, int(rng.integers(4, 16)), R_Q, int(rng.integers(0, 16))))
    return rows


DIRECTED = {
    # each row of the chain needs the one before (read after write through the pending bits);
    # then one register written back to back by both units (write after write waits); then
    # independent rows that fill both pipelines; the quotient read last
    "mix": [(OP_ADD, 4, 0, 1)]
           + [(OP_MUL if k % 2 else OP_SUB, 4 + (k + 1) % 12, 4 + k % 12, k % 4) for k in range(14)]
           + [(OP_MUL, 5, 0, 1), (OP_ADD, 5, 2, 3), (OP_MUL, 5, 5, 0), (OP_SUB, 5, 5, 1),
              (OP_ADD, 6, 5, 5)]
           + [(OP_MUL if k % 3 else OP_ADD, 4 + k % 12, k % 4, (k + 1) % 4) for k in range(24)]
           + [(OP_DIV, 0, 6, 2)] + [(OP_MUL, 4 + k, 4 + k, R_Q) for k in range(6)],
    # an early exit: OP_CHK on r4 = r0 - r1 (half the vectors negative), the rest skipped then
    "check": [(OP_SUB, 4, 0, 1), (OP_MUL, 5, 2, 3), (OP_CHK, 0, 0, 0), (OP_DIV, 0, 4, 5),
              (OP_ADD, 6, 4, 5), (OP_MUL, 7, R_Q, 6)],
}


def run_program(tmp_path, rows, read_stage: int, wb_ports: int, stages: int, seed: int,
                n: int = 300, idle: int = 40, fstall: int = 30) -> int:
    """Run ``rows`` on n random register files; compare with the model; return the cycles."""
    rng = np.random.default_rng(seed)
    vals = rng.normal(0, 4, (32, n)) * np.where(rng.random((32, n)) < 0.05, 0, 1)
    regs = F.from_float(vals).astype(np.uint64)
    prm = {"READ_STAGE": read_stage, "WB_PORTS": wb_ports, "ADD_STAGES": stages,
           "MUL_STAGES": stages, "NLATE": NLATE, "NOPS": len(rows), "PROG": prog_param(rows),
           "WRITTEN": f"32'h{WRITTEN:08x}"}
    binary = vsim.build("rt_seq", "tb_rt_seq", ["tests/tb/tb_rt_seq.v"], params=prm)
    vsim.write_hex(tmp_path / "in.hex",
                   [sum(int(regs[k, i]) << (32 * k) for k in range(32)) for i in range(n)], 1024)
    out = vsim.run(binary, {"in": tmp_path / "in.hex", "out": tmp_path / "out.hex", "n": n,
                            "seed": seed, "idle": idle, "fstall": fstall})
    got = vsim.read_hex(tmp_path / "out.hex")
    assert len(got) == n
    want, miss = model(rows, regs)
    for i, g in enumerate(got):
        w = sum(int(want[k, i]) << (32 * k) for k in range(32)) | (int(miss[i]) << 1024)
        assert g == w, (f"vector {i}: registers differ at "
                        f"{[k for k in range(32) if (g >> 32 * k) & 0xFFFFFFFF != int(want[k, i])]}"
                        f", miss rtl {g >> 1024} model {int(miss[i])}")
    return int(next(ln for ln in out.splitlines() if ln.startswith("cycles")).split()[1])


STYLES = [(0, 2), (1, 1)]      # rt_tri_wt's issue style, rt_tri's


# `make test`: each directed program in one issue style, the two styles each once; `make
# test-full` every program in both
DIRECTED_RUNS = [(name, *style) if (i + j) % 2 == 0 else full(name, *style, id=f"{name}-{style[0]}-{style[1]}")
                 for i, name in enumerate(sorted(DIRECTED)) for j, style in enumerate(STYLES)]


@pytest.mark.parametrize("name,read_stage,wb_ports", DIRECTED_RUNS,
                         ids=[f"{n}-{s[0]}-{s[1]}" for n in sorted(DIRECTED) for s in STYLES])
def test_rt_seq_directed(tmp_path, name, read_stage, wb_ports):
    run_program(tmp_path, DIRECTED[name], read_stage, wb_ports, stages=2, seed=len(name))


@pytest.mark.parametrize("read_stage,wb_ports,stages,seed",
                         [(0, 2, 2, 11), (1, 1, 3, 12), (0, 1, 1, 13)])
def test_rt_seq_random(tmp_path, read_stage, wb_ports, stages, seed):
    rows = random_program(np.random.default_rng(seed), 40)
    run_program(tmp_path, rows, read_stage, wb_ports, stages, seed)


def test_rt_seq_overlaps(tmp_path):
    """Without gaps or stalls the rows overlap in the units: the mixed program (51 adds and
    muls of 2 cycles each, a dependency chain of 15, a division of 27) takes far fewer
    cycles than one row at a time (about 51 * 3 + 27)."""
    rows = DIRECTED["mix"]
    n = 50
    for read_stage, wb_ports in STYLES:
        per = run_program(tmp_path, rows, read_stage, wb_ports, stages=2, seed=3, n=n, idle=0,
                          fstall=0) / n
        assert per < 140, per

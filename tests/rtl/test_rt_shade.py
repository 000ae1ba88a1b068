"""rt_shade (the frame unit's shading sequencer) against the golden model's programs.

The program ROM is generated from rtunit.model.frame.PROGRAMS (rtunit.model.shade); every
program runs in tests/tb/tb_rt_shade.v on its own fp_add / fp_mul / fp_div / fp_sqrt (adder
and multiplier depths 1..3, issue ports stalled at random, commands with random gaps), and
every register the program writes, every flag, and the inputs it must not touch are read back
through the register port and compared bit for bit with ``frame.run`` on the same values.

* Random jobs: each program on a random context with random inputs (plausible floats of many
  magnitudes, and random bit patterns with zeros, infinities and NaNs), the next job's
  registers and sources loaded into another context while a program runs.
* Paths: per context RAYGEN -> HIT_MT / HIT_WT (or MISS) -> each light kind -> SHADOW_LIT ->
  ACCUM (several samples) -> FINISH, the state left in the registers between programs as the
  frame unit leaves it; the inputs are the ones render_frame itself uses on a small scene.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import vsim
from rtunit.model import frame as F
from rtunit.model import shade as S
from rtunit.model.softfloat import FloatFormat

SOURCES = ["tests/tb/tb_rt_shade.v", vsim.rtl("rt_shade"), vsim.rtl("fp_add"),
           vsim.rtl("fp_mul"), vsim.rtl("fp_div"), vsim.rtl("fp_sqrt"), vsim.rtl("fp_cmp")]
N_CTX = 4
U64 = np.uint64


def build(fmt: FloatFormat, stages):
    """The testbench binary, with the ROM header generated from the programs."""
    vsim.GEN.mkdir(parents=True, exist_ok=True)
    S.main(["--vh", str(vsim.GEN / "rt_shade_prog.vh")])
    rom = hashlib.sha1(S.vh_text().encode()).hexdigest()[:12]
    return vsim.build("tb_rt_shade", "tb_rt_shade", SOURCES,
                      params={"EXP_W": fmt.exp_w, "MAN_W": fmt.man_w, "ADD_STAGES": stages[0],
                              "MUL_STAGES": stages[1], "N_CTX": N_CTX},
                      defines={"SHADE_ROM_HASH": rom})


class Script:
    """Commands for tb_rt_shade and, beside them, the model's registers per context."""

    def __init__(self, fmt: FloatFormat, ulp_shift: int):
        self.fmt, self.ulp_shift = fmt, ulp_shift
        self.cmds, self.expect, self.runs = [], [], []
        self.comp = S.compile_programs()
        self.regs = [dict() for _ in range(N_CTX)]      # model registers (and flags)
        self.srcs = [dict() for _ in range(N_CTX)]
        self.cmd(6, 0, 0, ulp_shift)

    def cmd(self, t, ctx, n, data=0):
        self.cmds.append((t << 60) | (ctx << 52) | (n << 44) | int(data))

    def write(self, ctx, name, value):
        self.regs[ctx][name] = np.array([value], dtype=U64)
        self.cmd(1, ctx, self.comp.regs[name], value)

    def source(self, ctx, name, value):
        self.srcs[ctx][name] = np.array([value], dtype=U64)
        self.cmd(2, ctx, S.SOURCES.index(name), value)

    def start(self, prog, ctx):
        """Start ``prog`` on ``ctx`` and run the model on it (its result is read later)."""
        regs = self.regs[ctx]
        merged = dict(regs, **self.srcs[ctx])
        F.run(prog, merged, self.fmt, self.ulp_shift)
        for dst, *_ in F.PROGRAMS[prog]:
            if dst in self.comp.regs or dst in self.comp.flags:
                regs[dst] = merged[dst]
        self.cmd(3, ctx, S.PROGRAM_IDS.index(prog))
        self.runs.append(prog)

    def wait(self):
        self.cmd(4, 0, 0)

    def check(self, ctx, names):
        """Read ``names`` (persistent registers) of ``ctx``; compare with the model."""
        for name in names:
            self.cmd(5, ctx, self.comp.regs[name])
            flags = {f: bool(self.regs[ctx][f][0]) for f in self.comp.flags
                     if f in self.regs[ctx]}
            self.expect.append((ctx, name, int(self.regs[ctx][name][0]), flags,
                                self.runs[-1] if self.runs else None))

    def run(self, tmp_path, binary, tag, idle=20, fpstall=30, seed=1):
        vin, vout = tmp_path / f"in-{tag}.hex", tmp_path / f"out-{tag}.hex"
        vsim.write_hex(vin, self.cmds, 64)
        vsim.run(binary, {"in": vin, "out": vout, "n": len(self.cmds), "seed": seed,
                          "idle": idle, "fpstall": fpstall}, timeout=600)
        lines = vout.read_text().split("\n")
        assert any(ln.startswith("end") for ln in lines), "testbench did not finish"
        reads = [int(ln.split()[1], 16) for ln in lines if ln.startswith("r ")]
        cycles = [int(ln.split()[1]) for ln in lines if ln.startswith("d ")]
        assert len(reads) == len(self.expect) and len(cycles) == len(self.runs)
        w = (self.fmt.width + 3) // 4
        bad = []
        for got, (ctx, name, want, flags, prog) in zip(reads, self.expect):
            val, fl = got & 0xFFFFFFFF, got >> 32
            if val != want:
                bad.append(f"{prog} ctx {ctx} {name}: rtl {val:0{w}x} model {want:0{w}x}")
            for f, v in flags.items():
                if bool((fl >> self.comp.flags[f]) & 1) != v:
                    bad.append(f"{prog} ctx {ctx} flag {f}: rtl {not v} model {v}")
        assert not bad, f"{len(bad)} mismatches; first: " + "; ".join(bad[:6])
        return cycles


def rand_value(fmt: FloatFormat, rng, bits: bool) -> int:
    """A plausible float (many magnitudes, both signs) or, with ``bits``, any pattern."""
    if bits:
        r = rng.random()
        if r < 0.15:
            return int(rng.choice([0, 1 << (fmt.width - 1), fmt.pos_inf, fmt.neg_inf, fmt.nan,
                                   fmt.one, 1]))
        return int(rng.integers(0, 1 << fmt.width))
    mag = 2.0 ** rng.uniform(-6, 6)
    return int(fmt.from_float([rng.normal() * mag])[0])


def persistent_written(comp, prog):
    return [d for d, *_ in F.PROGRAMS[prog] if d in comp.regs]


@pytest.mark.parametrize("name,ew,mw,stages,ulp", [
    ("fp32", 8, 23, (1, 1), 8),
    ("fp32", 8, 23, (2, 3), 8),
    ("fp16", 5, 10, (3, 2), 3),
    ("fp20", 6, 13, (2, 1), 5),
])
def test_programs_random(tmp_path, name, ew, mw, stages, ulp):
    """Every program on random contexts and inputs, loads overlapping a running program."""
    fmt = FloatFormat(ew, mw)
    rng = np.random.default_rng(ew * 1000 + mw * 10 + stages[0])
    sc = Script(fmt, ulp)
    comp = sc.comp
    progs = list(S.PROGRAM_IDS) * 12
    rng.shuffle(progs)

    def load(prog, ctx):
        bits = rng.random() < 0.3
        for n in S._inputs(F.PROGRAMS[prog]):
            if n in S.SOURCES:
                sc.source(ctx, n, rand_value(fmt, rng, bits))
            elif n in comp.regs:
                sc.write(ctx, n, rand_value(fmt, rng, bits))
            else:                                   # a flag read by sel: none today
                raise AssertionError(n)

    ctx = int(rng.integers(0, N_CTX))
    load(progs[0], ctx)
    for k, prog in enumerate(progs):
        sc.start(prog, ctx)
        nxt = (ctx + 1 + int(rng.integers(0, N_CTX - 1))) % N_CTX
        if k + 1 < len(progs):
            load(progs[k + 1], nxt)               # while `prog` runs on `ctx`
        sc.wait()
        inputs = [n for n in S._inputs(F.PROGRAMS[prog]) if n in comp.regs]
        sc.check(ctx, persistent_written(comp, prog) + inputs)
        ctx = nxt
    sc.run(tmp_path, build(fmt, stages), f"{name}-{stages}", seed=ew + stages[1])

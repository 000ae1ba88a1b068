"""rt_shade (the frame unit's shading sequencer) against the golden model's programs.

The program ROM is generated from rtunit.model.frame.PROGRAMS (rtunit.model.shade); every
program runs in tests/tb/tb_rt_shade.v on its own fp_add / fp_mul / fp_div / fp_sqrt (adder
and multiplier depths 1..3, issue ports stalled at random, commands with random gaps), and
every register the program writes, every flag, and the inputs it must not touch are read back
through the register port and compared bit for bit with ``frame.run`` on the same values.

* Random jobs: each program on a random context with random inputs (plausible floats of many
  magnitudes, and random bit patterns with zeros, infinities and NaNs), the next job's
  registers and sources loaded into another context and started while a program runs (both
  of rt_shade's program slots busy).
* Paths: per context RAYGEN -> HIT_MT / HIT_WT (or MISS) -> each light kind -> SHADOW_LIT ->
  ACCUM (several samples) -> FINISH, the state left in the registers between programs as the
  frame unit leaves it; the inputs are the ones render_frame itself uses on a small scene;
  four contexts started in turn (a start waits while both slots run), and with N_THR = 1.
* The cycle table of docs/frame.md, without stalls.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import vsim
from conftest import full
from rtunit.model import frame as F
from rtunit.model import shade as S
from rtunit.model.softfloat import FloatFormat

SOURCES = ["tests/tb/tb_rt_shade.v", vsim.rtl("rt_shade"), vsim.rtl("rt_fpu"), vsim.rtl("fp_add"),
           vsim.rtl("fp_mul"), vsim.rtl("fp_div"), vsim.rtl("fp_sqrt"), vsim.rtl("fp_cmp")]
N_CTX = 4
U64 = np.uint64


def build(fmt: FloatFormat, stages, n_thr: int = 2):
    """The testbench binary, with the ROM header generated from the programs."""
    vsim.GEN.mkdir(parents=True, exist_ok=True)
    S.main(["--vh", str(vsim.GEN / "rt_shade_prog.vh")])
    rom = hashlib.sha1(S.vh_text().encode()).hexdigest()[:12]
    return vsim.build("tb_rt_shade", "tb_rt_shade", SOURCES,
                      params={"EXP_W": fmt.exp_w, "MAN_W": fmt.man_w, "ADD_STAGES": stages[0],
                              "MUL_STAGES": stages[1], "N_CTX": N_CTX, "N_THR": n_thr},
                      defines={"SHADE_ROM_HASH": rom})


class Script:
    """Commands for tb_rt_shade and, beside them, the model's registers per context."""

    def __init__(self, fmt: FloatFormat, ulp_shift: int):
        self.fmt, self.ulp_shift = fmt, ulp_shift
        self.cmds, self.expect, self.runs, self.waited = [], [], [], []
        self.last = {}                                  # ctx -> the program started last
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
        self.last[ctx] = prog

    def wait(self, ctx):
        """Wait until the program of ``ctx`` is done (its cycles are reported)."""
        self.cmd(4, ctx, 0)
        self.waited.append(self.last[ctx])

    def check(self, ctx, names):
        """Read ``names`` (persistent registers) of ``ctx``; compare with the model."""
        for name in names:
            self.cmd(5, ctx, self.comp.regs[name])
            flags = {f: bool(self.regs[ctx][f][0]) for f in self.comp.flags
                     if f in self.regs[ctx]}
            self.expect.append((ctx, name, int(self.regs[ctx][name][0]), flags,
                                self.last.get(ctx)))

    def run(self, tmp_path, binary, tag, idle=20, fpstall=30, seed=1):
        vin, vout = tmp_path / f"in-{tag}.hex", tmp_path / f"out-{tag}.hex"
        vsim.write_hex(vin, self.cmds, 64)
        vsim.run(binary, {"in": vin, "out": vout, "n": len(self.cmds), "seed": seed,
                          "idle": idle, "fpstall": fpstall}, timeout=600)
        lines = vout.read_text().split("\n")
        assert any(ln.startswith("end") for ln in lines), "testbench did not finish"
        reads = [int(ln.split()[1], 16) for ln in lines if ln.startswith("r ")]
        cycles = [int(ln.split()[1]) for ln in lines if ln.startswith("d ")]
        assert len(reads) == len(self.expect) and len(cycles) == len(self.waited)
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

    # two programs in flight: job k + 1 is loaded and started while job k runs
    ctx = int(rng.integers(0, N_CTX))
    load(progs[0], ctx)
    sc.start(progs[0], ctx)
    for k, prog in enumerate(progs):
        nxt = (ctx + 1 + int(rng.integers(0, N_CTX - 1))) % N_CTX
        if k + 1 < len(progs):
            load(progs[k + 1], nxt)
            sc.start(progs[k + 1], nxt)
        sc.wait(ctx)
        inputs = [n for n in S._inputs(F.PROGRAMS[prog]) if n in comp.regs]
        sc.check(ctx, persistent_written(comp, prog) + inputs)
        ctx = nxt
    sc.run(tmp_path, build(fmt, stages), f"{name}-{stages}", seed=ew + stages[1])


# ------------------------------------------------------------------ whole paths, real inputs
LIGHT_PROG = {0: "LIGHT_POINT", 1: "LIGHT_SPOT", 2: "LIGHT_DIR"}


def _lane(x) -> U64:
    return U64(int(np.asarray(x).reshape(-1)[0]))


def path_steps(sc: Script, inp, ctx: int, pix: int, stats: dict):
    """The programs of one pixel as the frame unit runs them on context ``ctx``: yields the
    program to start after loading its registers and sources; the shadow-ray and hit
    decisions come from golden.trace on the model's own values (render_frame's traversal)."""
    from rtunit import protocol as P
    from rtunit.model import golden

    fmt, req = sc.fmt, inp.req[0]
    p = inp.packed
    W, spp = int(req["width"]), int(req["spp"])
    tw = p.tri_words.reshape(-1, P.TRI_WORDS)
    isect = inp.precision.intersector
    trace = lambda rays: golden.trace(p.node_words, p.tri_words, rays, fmt,  # noqa: E731
                                      stack_depth=inp.stack_depth, intersector=isect,
                                      quantized=inp.precision.quantized)
    eye = np.array([_lane(inp.camera[f"eye_{k}"]) for k in "xyz"], dtype=U64)
    frame_src = {f"amb{c}": req[f"ambient_{c}"] for c in "rgb"}
    frame_src.update({f"bg{c}": req[f"bg_{c}"] for c in "rgb"})
    frame_src.update(offlo=req["off_lo"], offhi=req["off_hi"],
                     invspp=fmt.div(fmt.one, F.int_to_float(spp, fmt)))
    for v in ("c00", "du", "dv"):
        for k in "xyz":
            frame_src[v + k] = inp.camera[f"{v}_{k}"]
    regs = sc.regs[ctx]
    for c in "rgb":
        sc.write(ctx, f"acc{c}", 0)
    for s in range(spp):
        for n, v in frame_src.items():
            sc.source(ctx, n, int(_lane(v)))
        if int(req["flags"]) & P.FRAME_FLAGS["JITTER"]:
            jx, jy = F.jitter(F.sample_hash(np.array([pix]), np.array([s]), int(req["seed"])), fmt)
        else:
            jx = jy = fmt.from_float([0.5])
        for n, v in (("jx", jx), ("jy", jy), ("fx", F.int_to_float([pix % W], fmt)),
                     ("fy", F.int_to_float([pix // W], fmt))):
            sc.write(ctx, n, int(_lane(v)))
        yield "RAYGEN"
        d = np.array([[_lane(regs["d" + k]) for k in "xyz"]], dtype=U64)
        hit = trace(F._rays(eye, d, U64(0), U64(fmt.pos_inf), False, [0]))
        if not (hit["flags"][0] & P.HIT_FLAG):
            stats["miss"] += 1
            yield "MISS"
        else:
            rec = int(F.record_index(tw, hit["prim"])[0])
            words = tw[rec]
            names = ("p0", "e1", "e2") if isect == "mt" else ("p0", "p1", "p2")
            for j, k in enumerate("xyz"):
                for i, nm in enumerate(names + ("n",)):
                    sc.write(ctx, nm + k, int(words[3 * i + j]))
            sc.write(ctx, "u", int(hit["u"][0]))
            sc.write(ctx, "v", int(hit["v"][0]))
            m = int(inp.tri_mat[rec])
            m = m if m < len(inp.materials) else 0
            for c in "rgb":
                sc.write(ctx, "base" + c, int(inp.materials[f"base_{c}"][m]))
                sc.write(ctx, "emis" + c, int(inp.materials[f"emis_{c}"][m]))
            yield "HIT_MT" if isect == "mt" else "HIT_WT"
            for li in inp.lights:
                kind = int(li["kind"])
                for k in "xyz":
                    sc.source(ctx, "lpos" + k, int(li[f"pos_{k}"]))
                    sc.source(ctx, "ldir" + k, int(li[f"dir_{k}"]))
                for c in "rgb":
                    sc.source(ctx, "lcol" + c, int(li[f"col_{c}"]))
                sc.source(ctx, "lint", int(li["intensity"]))
                sc.source(ctx, "lcoso", int(li["cos_outer"]))
                sc.source(ctx, "linvc", int(li["inv_cone"]))
                yield LIGHT_PROG[kind]
                if not bool(regs["cast"][0]):
                    continue
                q = np.array([[_lane(regs["q" + k]) for k in "xyz"]], dtype=U64)
                lv = np.array([[_lane(regs["l" + k]) for k in "xyz"]], dtype=U64)
                tmax = U64(fmt.pos_inf) if kind == 2 else U64(fmt.one)
                sh = trace(F._rays(q, lv, U64(0), tmax, True, [0]))
                if sh["flags"][0] & P.HIT_FLAG:
                    stats["shadowed"] += 1
                else:
                    stats["lit"] += 1
                    yield "SHADOW_LIT"
        yield "ACCUM"
    yield "FINISH"


@pytest.mark.slow
@pytest.mark.parametrize("prec,isect,stages,jit,n_thr", [
    full("fp32", "mt", (2, 2), True, 2, id="fp32-mt-stages0-True-2"),   # `make test-full`
    ("fp32", "watertight", (1, 3), False, 2),
    full("fp16", "mt", (3, 1), True, 2, id="fp16-mt-stages2-True-2"),
    full("fp32", "mt", (2, 1), True, 1, id="fp32-mt-stages3-True-1"),
])
def test_paths_on_a_real_scene(tmp_path, prec, isect, stages, jit, n_thr):
    """Pixels of the Cornell box under a point, a spot and a directional light, 2 samples,
    four contexts interleaved program by program (N_THR programs in flight, 1 or 2): every program's registers bit for bit, and
    each pixel's FINISH value equal to render_frame's own (FrameResult.linear)."""
    from rtunit import config as cfg
    from rtunit.renderer import onchip

    precision = cfg.precision(prec).with_intersector(isect)
    fmt = precision.fmt
    W, H = 12, 9
    inp = onchip.frame_inputs(onchip.cornell_frame_scene(), precision, W, H, spp=2, jitter=jit)
    gold = onchip.golden_frame(inp)
    sc = Script(fmt, int(inp.req[0]["ulp_shift"]))
    comp = sc.comp
    rng = np.random.default_rng(W + stages[0])
    pixels = [0, W * H - 1] + list(rng.choice(W * H, 10, replace=False))
    stats = {"miss": 0, "lit": 0, "shadowed": 0}
    todo = {}                                   # ctx -> (pixel, generator)
    queue = list(pixels)
    running = {}                                # ctx -> program started, not waited for
    finished = []

    def settle(c):
        if c in running:
            sc.wait(c)
            sc.check(c, persistent_written(comp, running.pop(c)))

    while queue or todo:
        for ctx in range(N_CTX):
            if ctx not in todo and queue:
                todo[ctx] = (queue[0], path_steps(sc, inp, ctx, queue.pop(0), stats))
            if ctx not in todo:
                continue
            settle(ctx)                         # its registers are loaded after its program
            pix, gen = todo[ctx]
            prog = next(gen, None)              # loads for ctx while the others run
            if prog is None:
                finished.append((ctx, pix, [int(sc.regs[ctx]["y" + c][0]) for c in "rgb"]))
                del todo[ctx]
                continue
            sc.start(prog, ctx)                 # waits in the testbench while both slots run
            running[ctx] = prog
    for c in list(running):
        settle(c)
    for ctx, pix, y in finished:
        assert y == [int(v) for v in gold.linear.reshape(-1, 3)[pix]], (pix, y)
    assert stats["lit"] > 5 and stats["shadowed"] > 0, stats
    sc.run(tmp_path, build(fmt, stages, n_thr), f"path-{prec}-{isect}", seed=stages[1])


def test_cycles_per_program_match_the_docs(tmp_path):
    """fp32, adder and multiplier depth 2, no stalls: every program's start-to-done cycles on
    Cornell box pixels (and MISS) are docs/frame.md's table ("rt_shade and fp_sqrt as
    built"), and the same for every instance of a program."""
    import re
    from pathlib import Path

    from rtunit import config as cfg
    from rtunit.renderer import onchip

    precision = cfg.precision("fp32")
    fmt = precision.fmt
    inp = onchip.frame_inputs(onchip.cornell_frame_scene(), precision, 12, 9, spp=1)
    sc = Script(fmt, int(inp.req[0]["ulp_shift"]))
    stats = {"miss": 0, "lit": 0, "shadowed": 0}
    for pix in range(0, 12 * 9, 11):
        for prog in path_steps(sc, inp, 0, pix, stats):
            sc.start(prog, 0)
            sc.wait(0)
    for prog in ("MISS", "HIT_WT"):                     # HIT_WT reads p1, p2: load them
        for n in S._inputs(F.PROGRAMS[prog]):
            if n in S.SOURCES:
                sc.source(0, n, rand_value(fmt, np.random.default_rng(1), False))
            else:
                sc.write(0, n, rand_value(fmt, np.random.default_rng(2), False))
        sc.start(prog, 0)
        sc.wait(0)
    cycles = sc.run(tmp_path, build(fmt, (2, 2)), "cycles", idle=0, fpstall=0)
    got = {}
    for prog, c in zip(sc.waited, cycles):
        got.setdefault(prog, set()).add(c)
    text = (Path(vsim.ROOT) / "docs" / "frame.md").read_text()
    table = text[text.index("Cycles per program, fp32"):]
    doc = {m[0]: (int(m[1]), int(m[2]))
           for m in re.findall(r"^\| `(\w+)` \| (\d+) \| (\d+) \|", table, re.M)}
    assert set(doc) == set(got) == set(S.PROGRAM_IDS), (sorted(doc), sorted(got))
    for prog, vals in got.items():
        assert len(vals) == 1, (prog, vals)
        assert doc[prog] == (len(F.PROGRAMS[prog]), vals.pop()), prog

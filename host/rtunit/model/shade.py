"""The shading programs compiled for rt_shade, the frame unit's micro-sequencer.

:data:`rtunit.model.frame.PROGRAMS` is both the golden model (its interpreter, ``frame.run``)
and, through this module, the program ROM of rtl/core/rt_shade.v: the ROM is generated from
the same lists, so the hardware runs exactly the operations the model runs, in the same order
(docs/frame.md "The shading program").

Register classes (each operand of a row is one of them):

* *persistent registers* (numbers ``0 .. 2^P_W - 1``), one set per path context: every name
  a program reads before writing it (ray, hit record, material, the hit point and normal a
  light program reads, ``L``, ``acc``, ...) and the results the frame unit takes out
  (:data:`OUTPUTS`: the direction, the shadow ray, the pixel value). A name has the same
  number in every program.
* *scratch registers* (``2^P_W .. 2^(P_W+1) - 1``): the other names, a program's
  temporaries, allocated per program by liveness (a register is reused once its last reader
  has issued: issue is in order, so the reuse is safe). One program runs at a time, so all
  contexts share one scratch bank.
* *sources* (:data:`SOURCES`): frame-wide and per-light values the unit's surroundings
  supply on rt_shade's source read port (the FRAME registers, the light table); at most
  one per row.
* *constants* (:data:`CONSTANTS`), built into rt_shade for the format.
* *flags*: the booleans ``lt`` writes and ``sel`` reads, one bit each per context.

Row encoding (ROW_W = 29 bits, rt_shade.v): ``{op[3:0], dst[6:0], a[7:0], b[7:0], f[1:0]}``;
an operand ``a``/``b`` is ``0rrrrrrr`` a register, ``10ssssss`` a source, ``11cccccc`` a
constant; ``dst`` is a register (a flag number for ``lt``), ``f`` the flag ``sel`` reads.
Programs follow one another in the ROM, each ended by an END row; ``ENTRY`` holds the first
row of each, in :data:`PROGRAM_IDS` order.

Functions
---------
compile_programs() -> Compiled
vh_text() -> str
    The generated Verilog header (localparams for rt_shade's parameters and the numbers of
    every persistent register, source, flag and program; the packed tables of the registers
    the frame unit loads a triangle record, a material and reads a shadow ray through).
main(argv)
    ``python -m rtunit.model.shade --vh PATH`` writes the header.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import protocol as P
from ..files import header_main
from .frame import FP_OPS, MATERIAL_REGS, PROGRAMS, RECORD_REGS, SHADOW_REGS

#: operation codes of rt_shade (4 bits)
OPCODES = {"add": 0, "sub": 1, "mul": 2, "div": 3, "sqrt": 4, "mov": 5, "neg": 6, "abs": 7,
           "lt": 8, "sel": 9, "max": 10, "min": 11, "ulp": 12, "end": 15}
#: the built-in constants, by index (rt_shade.v builds them for its EXP_W / MAN_W)
CONSTANTS = ("#0", "#1", "#half", "#3", "#inv_pi")
#: values the surroundings supply on the source port (FRAME registers, the light table)
SOURCES = ("ambr", "ambg", "ambb", "bgr", "bgg", "bgb", "offlo", "offhi", "invspp",
           "lposx", "lposy", "lposz", "ldirx", "ldiry", "ldirz", "lcolr", "lcolg", "lcolb",
           "lint", "lcoso", "linvc",
           "c00x", "c00y", "c00z", "dux", "duy", "duz", "dvx", "dvy", "dvz")
#: results the frame unit reads out of a context (besides the names programs pass on)
OUTPUTS = ("dx", "dy", "dz", "qx", "qy", "qz", "lx", "ly", "lz", "yr", "yg", "yb")
#: program ids, the order of PROGRAMS
PROGRAM_IDS = tuple(PROGRAMS)

P_W = 6                 # persistent register bits (the scratch bit above them)
REG_W = P_W + 1
OPND_W = 8
FLAG_W = 2
ROW_W = 4 + REG_W + 2 * OPND_W + FLAG_W
PC_W = 9                # ROM rows (512 at most)
MAT_WORD_W = 3          # a word index within a material record (SH_MAT_WORDS)
_UNARY = ("sqrt", "mov", "neg", "abs", "ulp")


@dataclass
class Compiled:
    """The ROM and the name maps.

    Attributes
    ----------
    rows : list of int
        Encoded rows, row 0 first.
    entry : dict
        Program name -> its first row.
    regs : dict
        Persistent name -> register number.
    flags : dict
        Flag name -> flag number.
    scratch : dict
        Program name -> {temporary name -> register number} (informative).
    """

    rows: list
    entry: dict
    regs: dict
    flags: dict
    scratch: dict


def _inputs(prog) -> list[str]:
    """Names program ``prog`` reads before it writes them (registers, not #constants)."""
    written, out = set(), []
    for dst, _op, *args in prog:
        for a in args:
            if a[0] != "#" and a not in written and a not in out:
                out.append(a)
        written.add(dst)
    return out


def compile_programs() -> Compiled:
    """Allocate registers for every program of PROGRAMS and encode the ROM.

    Raises
    ------
    ValueError
        If the registers, flags, sources or rows do not fit the encoding, or a row reads two
        sources.
    """
    flags = {}
    for prog in PROGRAMS.values():
        for dst, op, *args in prog:
            if op == "lt":
                flags.setdefault(dst, len(flags))
    persistent = []
    for prog in PROGRAMS.values():
        for n in _inputs(prog):
            if n not in SOURCES and n not in flags and n not in persistent:
                persistent.append(n)
    persistent += [n for n in OUTPUTS if n not in persistent]
    regs = {n: i for i, n in enumerate(persistent)}
    if len(regs) > 1 << P_W or len(flags) > 1 << FLAG_W or len(SOURCES) > 64:
        raise ValueError(f"{len(regs)} persistent registers, {len(flags)} flags, "
                         f"{len(SOURCES)} sources exceed rt_shade's encoding")

    rows, entry, scratch = [], {}, {}
    for name, prog in PROGRAMS.items():
        entry[name] = len(rows)
        prog = schedule(prog)
        local = _allocate(prog, regs, flags)
        scratch[name] = local

        def opnd(x, local=local):
            if x[0] == "#":
                return 0xC0 | CONSTANTS.index(x)
            if x in SOURCES:
                return 0x80 | SOURCES.index(x)
            return regs[x] if x in regs else local[x]

        for dst, op, *args in prog:
            fsel = 0
            if op == "sel":
                cond, a, b = args
                fsel = flags[cond]
            elif op in _UNARY:
                a, b = args[0], "#0"
            else:
                a, b = args
            if sum(x in SOURCES for x in (a, b)) > 1:
                raise ValueError(f"{name}: {dst} {op} {a} {b} reads two sources")
            d = flags[dst] if op == "lt" else (regs[dst] if dst in regs else local[dst])
            rows.append(_row(op, d, opnd(a), opnd(b), fsel))
        rows.append(_row("end", 0, 0xC0, 0xC0, 0))
    if len(rows) > 1 << PC_W:
        raise ValueError(f"{len(rows)} rows exceed the ROM")
    return Compiled(rows, entry, regs, flags, scratch)


#: issue-to-result cycles the scheduler assumes (fp32 on rt_fpu's default depths, with
#: rt_shade's write-back and forwarding)
LATENCY = {"add": 3, "sub": 3, "mul": 3, "div": 28, "sqrt": 27}
_ITERATIVE = ("div", "sqrt")            # one operation at a time


def schedule(prog) -> list[tuple]:
    """``prog``'s rows in the order rt_shade issues them: a list schedule for its in-order
    issue (the row that can issue soonest, ties to the longest latency path to the end, then
    program order), keeping every dependency on a name (read after write, write after read,
    write after write). Each row is the same rounded operation on the same operands, so the
    results are the program's, bit for bit; only the idle cycles behind a divide or a
    square root change."""
    n = len(prog)
    preds = [set() for _ in range(n)]
    raw = [set() for _ in range(n)]
    last_w, readers = {}, {}
    for j, (dst, _op, *args) in enumerate(prog):
        for a in args:
            if a in last_w:
                preds[j].add(last_w[a])
                raw[j].add(last_w[a])
            readers.setdefault(a, []).append(j)
        if dst in last_w:
            preds[j].add(last_w[dst])
        preds[j].update(r for r in readers.get(dst, []) if r != j)
        readers[dst] = []
        last_w[dst] = j
    lat = [LATENCY.get(op[1], 2) for op in prog]
    succs = [[] for _ in range(n)]
    for j in range(n):
        for i in preds[j]:
            succs[i].append(j)
    prio = [0] * n
    for i in reversed(range(n)):
        prio[i] = lat[i] + max((prio[j] for j in succs[i]), default=0)
    done_at, order, t = {}, [], 0
    unit_free = dict.fromkeys(_ITERATIVE, 0)
    left = set(range(n))
    while left:
        best = None
        for j in sorted(left):
            if not preds[j] <= done_at.keys():
                continue
            start = max([t] + [done_at[i] for i in raw[j]]
                        + [unit_free.get(prog[j][1], 0)])
            key = (start, -prio[j], j)
            if best is None or key < best[0]:
                best = (key, j)
        (start, _p, _j), j = best
        order.append(j)
        left.discard(j)
        done_at[j] = start + lat[j]
        if prog[j][1] in unit_free:
            unit_free[prog[j][1]] = start + lat[j]
        t = start + 1
    return [prog[j] for j in order]


def _row(op: str, dst: int, a: int, b: int, f: int) -> int:
    return (OPCODES[op] << (ROW_W - 4)) | (dst << (2 * OPND_W + FLAG_W)) | (a << (OPND_W + FLAG_W)) \
        | (b << FLAG_W) | f


def _allocate(prog, regs: dict, flags: dict) -> dict:
    """Scratch registers for the temporaries of ``prog`` by liveness: a register is free
    again after the row that reads its name for the last time (that row may write it)."""
    last = {}
    for i, (_dst, _op, *args) in enumerate(prog):
        for a in args:
            last[a] = i
    base = 1 << P_W
    free, local = list(range(base, 2 * base)), {}
    for i, (dst, _op, *args) in enumerate(prog):
        for a in args:
            if a in local and last[a] == i and local[a] not in free:
                free.insert(0, local[a])
        if dst in regs or dst in flags or dst in local:
            continue
        if not free:
            raise ValueError("out of scratch registers")
        local[dst] = free.pop(0)
        if dst not in last or last[dst] < i:          # never read: free at once
            free.insert(0, local[dst])
    return local


def vh_text() -> str:
    """The generated header rt_shade's instantiator includes (build/gen/rt_shade_prog.vh)."""
    c = compile_programs()
    n = len(c.rows)
    lines = [
        "// rt_shade_prog.vh: GENERATED by `python -m rtunit.model.shade --vh` from",
        "// rtunit.model.frame.PROGRAMS - do not edit. Included in the body of the module that",
        "// instantiates rt_shade: its PROG / ENTRY parameters and the numbers of the registers,",
        "// sources, flags and programs (docs/frame.md \"The shading program\").",
        "// verilator lint_off UNUSEDPARAM",
        f"localparam integer SHADE_ROW_W = {ROW_W};",
        f"localparam integer SHADE_NROWS = {n};",
        f"localparam integer SHADE_NPROG = {len(PROGRAM_IDS)};",
        f"localparam integer SHADE_PC_W = {PC_W};",
        f"localparam integer SHADE_REG_W = {REG_W};",
        f"localparam integer SHADE_NFLAG = {len(c.flags)};",
        f"localparam integer SHADE_NSRC = {len(SOURCES)};",
    ]
    written = {r for prog in c.scratch.values() for r in prog.values()}
    written |= {c.regs[d] for prog in PROGRAMS.values() for d, *_ in prog if d in c.regs}
    lines.append(f"localparam [127:0] SHADE_WRITTEN = 128'h{sum(1 << r for r in written):032x};"
                 "  // registers programs write")
    lines.append(f"localparam [{ROW_W * n - 1}:0] SHADE_PROG = {_hex(c.rows, ROW_W)};"
                 "  // row 0 in the low bits")
    ent = [c.entry[p] for p in PROGRAM_IDS]
    lines.append(f"localparam [{PC_W * len(ent) - 1}:0] SHADE_ENTRY = {_hex(ent, PC_W)};"
                 "  // program 0 in the low bits")
    for i, p in enumerate(PROGRAM_IDS):
        lines.append(f"localparam [3:0] SH_PROG_{p} = 4'd{i};  // rows {c.entry[p]}.."
                     f"{c.entry[p] + len(PROGRAMS[p])}")
    for name, r in c.regs.items():
        lines.append(f"localparam [{REG_W - 1}:0] SH_REG_{name.upper()} = {REG_W}'d{r};")
    for i, name in enumerate(SOURCES):
        lines.append(f"localparam [5:0] SH_SRC_{name.upper()} = 6'd{i};")
    for name, f in c.flags.items():
        lines.append(f"localparam [{FLAG_W - 1}:0] SH_FLAG_{name.upper()} = {FLAG_W}'d{f};")
    # the frame unit's loads: which register each word goes to (P_W bits each, word 0 low)
    maps = (("SH_REC_REGS_MT", RECORD_REGS["mt"], "Moller-Trumbore triangle record word k"),
            ("SH_REC_REGS_WT", RECORD_REGS["watertight"], "watertight triangle record word k"),
            ("SH_MAT_REGS", [r for r, _ in MATERIAL_REGS], "material word k (base r g b, emis r g b)"),
            ("SH_SRAY_REGS", SHADOW_REGS, "shadow-ray word k (q x y z, l x y z)"))
    for name, regs, what in maps:
        lines.append(f"localparam [{P_W * len(regs) - 1}:0] {name} = "
                     f"{_hex([c.regs[r] for r in regs], P_W)};  // {what} -> register")
    words = [P.MATERIAL_DTYPE.fields[f][1] // 4 for _, f in MATERIAL_REGS]
    lines.append(f"localparam [{MAT_WORD_W * len(words) - 1}:0] SH_MAT_WORDS = "
                 f"{_hex(words, MAT_WORD_W)};  // material word k -> its word in the record")
    lines.append("// verilator lint_on UNUSEDPARAM")
    return "\n".join(lines) + "\n"


def _hex(words, width: int) -> str:
    """A Verilog literal of ``words`` packed ``width`` bits each, the first in the low bits."""
    v = sum(int(w) << (width * i) for i, w in enumerate(words))
    bits = width * len(words)
    return f"{bits}'h{v:0{(bits + 3) // 4}x}"


def fp_unit_ops(name: str) -> int:
    """How many rows of program ``name`` go to an FP unit."""
    return sum(op[1] in FP_OPS for op in PROGRAMS[name])


def main(argv=None) -> int:
    """``python -m rtunit.model.shade --vh PATH``: write the generated header."""
    return header_main(argv, "python -m rtunit.model.shade", __doc__.split("\n")[0], vh_text)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

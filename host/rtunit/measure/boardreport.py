"""FPGA builds of the boards in ``rtunit.config.BOARDS`` and the docs/boards.md report.

``config.BOARDS`` says what a board runs (clock, baud, capacity, precision: the same
``Board.rtl_params()`` the simulator models). This module adds what only the FPGA build needs
-- family, nextpnr device options, board top, pin file, PLL settings, the device's resources
-- and drives the Makefile's steps::

    python -m rtunit.measure.boardreport yosys  BOARD OUT.ys [--baud N]   # synthesis script
    python -m rtunit.measure.boardreport pnr    BOARD NEXTPNR OUT         # place + route, then check
    python -m rtunit.measure.boardreport check  BOARD                     # fit + timing from the report
    python -m rtunit.measure.boardreport report OUT.md                    # docs/boards.md

The build of board ``B`` lives in ``build/boards/B/``: ``synth.ys``, ``synth.json`` and
``synth.log`` (Yosys), ``netlist.v`` (post-synthesis Verilog, for tests/system/test_postsynth.py),
``pnr.asc`` / ``pnr.config``, ``pnr.log``, ``pnr.seconds`` and ``report.json`` (nextpnr),
``rtunit.bin`` / ``rtunit.bit`` (the bitstream) and ``summary.json`` (``check``: resources,
Fmax, pass/fail).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import config
from ..config import link_rays_per_second
from .. import protocol as P

ROOT = Path(__file__).resolve().parents[3]
BUILD = ROOT / "build" / "boards"
BUNNY = ROOT.parent / "shared" / "scenes" / "bunny.ply"


@dataclass(frozen=True)
class Fpga:
    """What the FPGA build of a board needs beyond ``config.Board``."""

    family: str                    # "ice40" or "ecp5"
    device: str                    # human-readable part
    top: str                       # board top module (boards/<top>.v)
    constraints: str               # pin file, relative to the repository root
    pnr_args: tuple                # nextpnr device options
    # device resources the build may use (nextpnr's bel types -> count); a key here caps
    # nextpnr's own "available" (the 12F is a 25F die that must stay within 12F limits)
    limits: dict = field(default_factory=dict)
    osc_hz: int = 0                # board oscillator
    # PLL settings per core clock: Hz -> parameters of the board top
    plls: dict = field(default_factory=dict)
    # extra rtunit_top parameters the board top does not take from config (informational)
    mem: str = ""

    @property
    def bitstream_ext(self) -> str:
        return "bin" if self.family == "ice40" else "bit"


_ECP5_PLLS = {
    # Hz: ulx3s_top parameters (25 MHz * FB / IN, VCO = clock * OUT in 400..800 MHz)
    25_000_000: dict(PLL_IN_DIV=1, PLL_FB_DIV=1, PLL_OUT_DIV=24),
    30_000_000: dict(PLL_IN_DIV=5, PLL_FB_DIV=6, PLL_OUT_DIV=20),
    36_000_000: dict(PLL_IN_DIV=25, PLL_FB_DIV=36, PLL_OUT_DIV=16),
    48_000_000: dict(PLL_IN_DIV=25, PLL_FB_DIV=48, PLL_OUT_DIV=12),
    60_000_000: dict(PLL_IN_DIV=5, PLL_FB_DIV=12, PLL_OUT_DIV=10),
    75_000_000: dict(PLL_IN_DIV=1, PLL_FB_DIV=3, PLL_OUT_DIV=8),
}
_ICE40_PLLS = {
    # Hz: icebreaker_top parameters (from icepll -i 12 -o MHz); 12 MHz runs without the PLL
    12_000_000: dict(PLL=0),
    15_000_000: dict(PLL=1, PLL_DIVR=0, PLL_DIVF=79, PLL_DIVQ=6, PLL_FILTER=1),
    18_000_000: dict(PLL=1, PLL_DIVR=0, PLL_DIVF=47, PLL_DIVQ=5, PLL_FILTER=1),
    24_000_000: dict(PLL=1, PLL_DIVR=0, PLL_DIVF=63, PLL_DIVQ=5, PLL_FILTER=1),
}


def _ulx3s(die: str, luts: int, ebr: int, dsp: int) -> Fpga:
    return Fpga(family="ecp5", device=f"LFE5U-{die}F-6BG381C", top="ulx3s_top",
                constraints="constraints/ulx3s.lpf",
                pnr_args=(f"--{die}k", "--package", "CABGA381", "--speed", "6"),
                limits={"TRELLIS_COMB": luts, "DP16KD": ebr, "MULT18X18D": dsp},
                osc_hz=25_000_000, plls=_ECP5_PLLS, mem="EBR (DP16KD)")


FPGAS: dict[str, Fpga] = {
    "icebreaker": Fpga(family="ice40", device="iCE40UP5K-SG48", top="icebreaker_top",
                       constraints="constraints/icebreaker.pcf",
                       pnr_args=("--up5k", "--package", "sg48"),
                       limits={"ICESTORM_LC": 5280, "ICESTORM_RAM": 30, "ICESTORM_DSP": 8,
                               "ICESTORM_SPRAM": 4},
                       osc_hz=12_000_000, plls=_ICE40_PLLS, mem="SPRAM (2 x 2 SB_SPRAM256KA)"),
    # datasheet resources (LUT4, EBR, 18x18 multipliers) of each die
    "ulx3s-12f": _ulx3s("12", 12_288, 32, 28),
    "ulx3s-25f": _ulx3s("25", 24_288, 56, 28),
    "ulx3s-45f": _ulx3s("45", 43_848, 108, 72),
    "ulx3s-85f": _ulx3s("85", 83_640, 208, 156),
}
# the same die with the scene in block RAM beside its SDRAM build (config.BOARDS "*-ebr")
FPGAS = {k: f for n, f in FPGAS.items() for k in (n, f"{n}-ebr")
         if k == n or k in config.BOARDS}

# nextpnr options of one build beyond its Fpga's pnr_args (by board name; a BOARD@CONFIG build
# takes its board's). The 85F many-rays build fills 92 % of the EBR and most DSPs; nextpnr's
# default router (router1) left most of its arcs unrouted after an hour there, router2 routes it.
PNR_OPTIONS: dict[str, tuple] = {
    "ulx3s-85f-ebr": ("--router", "router2"),
    "ulx3s-85f-frame": ("--router", "router2"),
}

# the builds of config.FRAME_BUILDS (a board with the frame unit, not yet its own
# configuration) by their names, on their board's FPGA: `make bitstream BOARD=ulx3s-85f-frame`
FRAME_FPGAS: dict[str, Fpga] = {k: FPGAS[b.name] for k, b in config.FRAME_BUILDS.items()}


def pnr_options(name: str) -> list[str]:
    """Every nextpnr device/algorithm option of build ``name`` (``Fpga.pnr_args`` plus the
    board's ``PNR_OPTIONS``)."""
    return list(fpga_of(name).pnr_args) + list(PNR_OPTIONS.get(split_build(name)[0], ()))


# what docs/boards.md calls each resource
_RESOURCE_NAMES = {
    "ice40": {"ICESTORM_LC": "LC (LUT4+FF)", "ICESTORM_DSP": "DSP (SB_MAC16)",
              "ICESTORM_RAM": "EBR (4 Kbit)", "ICESTORM_SPRAM": "SPRAM (256 Kbit)"},
    "ecp5": {"TRELLIS_COMB": "LUT4", "MULT18X18D": "DSP (18x18)", "DP16KD": "EBR (18 Kbit)"},
}


def board_names() -> list[str]:
    """The boards that have an FPGA build, in build order."""
    return list(FPGAS)


def split_build(name: str) -> tuple[str, str | None]:
    """A build name is a board (its own configuration) or ``BOARD@CONFIG`` with CONFIG a
    ``--precision`` name such as ``fp20-watertight``; returns (board, CONFIG or None).

    Raises ValueError (one line) for an unknown board or configuration.
    """
    board, _, prec = name.partition("@")
    if board not in FPGAS and board not in FRAME_FPGAS:
        raise ValueError(f"unknown board {board!r}; choose from "
                         f"{', '.join(list(FPGAS) + list(FRAME_FPGAS))}")
    if prec:
        config.precision(prec)          # validates
    return board, (prec or None)


def fpga_of(name: str) -> "Fpga":
    """The FPGA of build ``name``."""
    board = split_build(name)[0]
    return FPGAS.get(board) or FRAME_FPGAS[board]


def build_name(board: str, config_name: str) -> str:
    """The build of ``board`` in ``config_name`` (a ``--precision`` name such as
    ``fp20-watertight``): the plain BOARD build for the board's own configuration, else
    BOARD@NAME."""
    own = config.precision(config.board(board).precision)
    p = config.precision(config_name)
    return board if (p.name, p.intersector) == (own.name, own.intersector) else f"{board}@{p.device_name}"


def build_names(board: str) -> list[str]:
    """Every configuration build of ``board``, one per precision and intersector."""
    return [build_name(board, f"{p}-{i}") for p in config.PRECISIONS for i in config.INTERSECTORS]


def board_for(name: str, baud: int | None = None) -> config.Board:
    """``config.BOARDS[board]`` of build ``name``, with the baud rate replaced by ``baud`` if
    given.

    Raises ValueError (one line) when the clock is not a usable multiple of the baud rate:
    CLKS_PER_BIT = clock // baud must be >= 4 and clock / CLKS_PER_BIT within 2 % of baud.
    """
    board = split_build(name)[0]
    b = config.FRAME_BUILDS.get(board) or config.board(board)
    if baud:
        b = dataclasses.replace(b, baud=int(baud))
    cpb = b.clks_per_bit
    err = abs(b.clock_hz / max(cpb, 1) - b.baud) / b.baud
    if cpb < 4 or err > 0.02:
        raise ValueError(f"board {name}: {b.clock_hz / 1e6:g} MHz / {b.baud} baud gives "
                         f"{b.clock_hz / b.baud:.3f} clocks per bit; need an integer >= 4 "
                         f"within 2 % (e.g. {b.clock_hz // 4} baud)")
    return b


def top_params(name: str, baud: int | None = None) -> dict:
    """All parameters of the board top: ``Board.rtl_params()`` (of the build's configuration)
    plus the PLL settings."""
    b = board_for(name, baud)
    f = fpga_of(name)
    if b.clock_hz not in f.plls:
        raise ValueError(f"board {name}: no PLL setting for {b.clock_hz} Hz; add one to "
                         f"rtunit.measure.boardreport.FPGAS (have {sorted(f.plls)})")
    return {**b.rtl_params(split_build(name)[1]), **f.plls[b.clock_hz]}


def rtl_sources() -> list[str]:
    """The RTL a board build reads: every rtl/**.v (relative to the repository root)."""
    from ..toolchain import rtl_files
    return [str(p.relative_to(ROOT)) for p in rtl_files(".v", ROOT)]


def rtl_include_flags() -> str:
    """``-Irtl -Irtl/core ...``: the include path of a board build (relative to the root)."""
    from ..toolchain import rtl_dirs
    return " ".join(f"-I{d.relative_to(ROOT)}" for d in rtl_dirs(ROOT))


def yosys_script(name: str, baud: int | None = None, gen_dir: str = "build/gen",
                 hier: bool = False) -> str:
    """The Yosys script that synthesizes board ``name`` into build/boards/NAME/NAME.json.

    ``hier``: an area script instead (``synth_ecp5 -noflatten``, no netlist written) whose
    ``stat`` per module goes to build/boards/NAME/hier.stat (see ``module_areas``).

    Parameters are set with ``chparam`` before synthesis (``hierarchy -chparam`` trips an
    assertion in this Yosys build). The post-synthesis netlist (``netlist.v``) is written too.

    iCE40 builds split every flip-flop cell by the users of its bits (``splitcells``) before
    ``synth_ice40 -dsp``. Without that, Yosys's ``ice40_dsp`` pass miscompiles fp_mul inside
    rt_tri: it packs the product bits of fp_mul's stage-1 register (``g_b1.q``, which also
    holds the sign, special-value flags and exponent sum) into the SB_MAC16's internal
    pipeline register and then deletes the whole $dff cell, leaving the other bits undriven;
    ``opt -undriven`` turns them into constants and the multiplier's result into a constant
    (tests/system/test_postsynth.py checks the netlist bit for bit). A split register only packs
    when its slice is exactly the product, which the pass handles correctly.

    ECP5 builds run ``synth_ecp5`` unchanged: tests/system/test_postsynth.py simulates their netlist
    too (the 12F in ``make test``, the SDRAM 85F in ``make test-full``; ``make test-postsynth``:
    every configuration of the 85F, or of the 12F) and found no mapping problem.
    """
    f = fpga_of(name)
    out = f"build/boards/{name}"
    srcs = " ".join(rtl_sources() + [f"boards/{f.top}.v"])
    sets = []
    for k, v in sorted(top_params(name, baud).items()):
        sets.append(f'-set {k} "{v}"' if isinstance(v, str) else f"-set {k} {int(v)}")
    if f.family == "ice40":
        synth = "\n".join([
            f"hierarchy -top {f.top}",
            f"rename -top {f.top}",
            "proc",
            "opt_clean",
            # work around ice40_dsp deleting whole FF cells it packs a slice of (see above)
            "splitcells t:$dff t:$dffe",
            f"synth_ice40 -dsp -top {f.top}",
        ])
    else:
        synth = f"synth_ecp5 -top {f.top}" + (" -noflatten" if hier else "")
    if hier:
        return "\n".join([
            f"# generated by python -m rtunit.measure.boardreport yosys --hier {name}; do not edit",
            f"read_verilog -I{gen_dir} {rtl_include_flags()} {srcs}",
            f"chparam {' '.join(sets)} {f.top}",
            synth,
            f"tee -q -o {out}/hier.stat stat -top {f.top}",
            "",
        ])
    return "\n".join([
        f"# generated by python -m rtunit.measure.boardreport yosys {name}; do not edit",
        f"read_verilog -I{gen_dir} {rtl_include_flags()} {srcs}",
        f"chparam {' '.join(sets)} {f.top}",
        synth,
        f"tee -q -o {out}/synth.stat stat",
        f"write_json {out}/synth.json",
        f"write_verilog -noattr {out}/netlist.v",
        "",
    ])


_AREA_CELLS = ("LUT4", "CCU2C", "TRELLIS_DPR16X4", "TRELLIS_FF", "DP16KD", "MULT18X18D")


def module_areas(stat: str) -> list[dict]:
    """Per-module area of a hierarchical ECP5 synthesis (``hier.stat`` of ``yosys_script(...,
    hier=True)``), submodules included, largest first.

    Parameters
    ----------
    stat : str
        Yosys ``stat`` output: one "=== MODULE ===" section per module (local cell counts and
        its submodule instances).

    Returns
    -------
    list of dict
        One per module instance path (``path``: names joined by "/", parameter hashes
        dropped), with the cells of ``_AREA_CELLS`` counted over the subtree and ``lut``:
        LUT4 plus 2 per CCU2C (what nextpnr counts as TRELLIS_COMB, distributed RAM apart).
    """
    local, subs = {}, {}
    parts = re.split(r"^=== (.+) ===$", stat, flags=re.M)
    for name, body in zip(parts[1::2], parts[2::2]):
        if name == "design hierarchy":
            continue
        cells = dict.fromkeys(_AREA_CELLS, 0)
        sub = []
        in_subs = False
        for ln in body.splitlines():
            m = re.match(r"\s+(\d+)\s+(\S+)\s*$", ln)
            if re.match(r"\s+\d+ submodules", ln):
                in_subs = True
                continue
            if m and in_subs:
                sub.append((m.group(2), int(m.group(1))))
            elif m and m.group(2) in cells:
                cells[m.group(2)] = int(m.group(1))
        local[name], subs[name] = cells, sub

    def short(n: str) -> str:
        return n.split("\\")[1] if n.startswith("$paramod") else n

    out = []

    def walk(name: str, path: str) -> dict:
        tot = dict(local[name])
        kids = [sub for sub, count in subs[name] for _ in range(count)]
        names = [short(k) for k in kids]
        seen: dict[str, int] = {}
        for sub, n in zip(kids, names):
            i = seen[n] = seen.get(n, -1) + 1          # siblings of one name are numbered
            t = walk(sub, f"{path}/{n}" + (f"[{i}]" if names.count(n) > 1 else ""))
            for k in _AREA_CELLS:
                tot[k] += t[k]
        out.append({"path": path, **tot, "lut": tot["LUT4"] + 2 * tot["CCU2C"]})
        return tot

    tops = set(local) - {s for v in subs.values() for s, _ in v}
    for t in sorted(tops):
        walk(t, short(t))
    return sorted(out, key=lambda r: -r["lut"])


def _write_if_changed(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


# ------------------------------------------------------------------------------ nextpnr


def pnr_results(name: str, build: Path = BUILD) -> dict:
    """Resources and timing of board ``name`` from nextpnr's report.json and log.

    Returns
    -------
    dict
        ``resources``: {bel type: [used, available]} (available capped by ``Fpga.limits``);
        ``fmax_mhz``: achieved Fmax of the core clock; ``target_mhz``: its constraint;
        ``pnr_seconds``: wall time nextpnr took (from its log timestamps if present);
        ``critical``: the first lines of the critical path from the log.
    """
    d = build / name
    rep = json.loads((d / "report.json").read_text())
    f = fpga_of(name)
    res = {}
    for k, v in rep.get("utilization", {}).items():
        avail = int(v["available"])
        if k in f.limits:
            avail = min(avail, int(f.limits[k]))
        res[k] = [int(v["used"]), avail]
    fm = rep.get("fmax", {})
    # the core clock is the one with the highest constraint (the PLL output)
    clk = max(fm, key=lambda c: fm[c]["constraint"]) if fm else None
    log = (d / "pnr.log").read_text(errors="replace") if (d / "pnr.log").exists() else ""
    crit = []
    m = re.search(r"Critical path report for clock '[^']*'.*?\n((?:.*\n){1,12})", log)
    if m:
        crit = [ln.split("Info:", 1)[-1].rstrip() for ln in m.group(1).splitlines()]
    secs = None
    t = d / "pnr.seconds"
    if t.exists():
        secs = float(t.read_text().strip())
    return {"resources": res, "clock_net": clk,
            "fmax_mhz": float(fm[clk]["achieved"]) if clk else None,
            "target_mhz": float(fm[clk]["constraint"]) if clk else None,
            "pnr_seconds": secs, "critical": crit}


def pnr(name: str, nextpnr: str, out: Path, build: Path = BUILD,
        timeout: float | None = None) -> dict:
    """Place and route board ``name`` with ``nextpnr`` (never --timing-allow-fail), then check.

    Writes ``out`` (the .asc / Trellis text config), report.json, pnr.log and pnr.seconds in
    build/boards/NAME/; raises SystemExit with nextpnr's first error line when it fails, or
    when it has not finished after ``timeout`` seconds (router2 has no iteration limit: a
    design it cannot route would otherwise run forever).
    """
    import shlex
    import subprocess

    f, b = fpga_of(name), board_for(name)
    d = build / name

    def rel(p) -> str:
        # The yowasp (WebAssembly) tools see the file system through the directories the
        # runtime maps in; paths relative to the repository (their working directory) work
        # wherever the checkout lives (absolute ones under /tmp, for one, do not).
        p = Path(p).resolve()
        try:
            return str(p.relative_to(ROOT))
        except ValueError:
            return str(p)

    cons = rel(ROOT / f.constraints)
    args = pnr_options(name) + (["--pcf", cons] if f.family == "ice40" else ["--lpf", cons])
    args += ["--freq", f"{b.clock_hz / 1e6:g}", "--json", rel(d / "synth.json"),
             "--asc" if f.family == "ice40" else "--textcfg", rel(out),
             "--report", rel(d / "report.json"), "-l", rel(d / "pnr.log"), "-q"]
    cmd = shlex.split(nextpnr) + args
    print(" ".join(cmd), flush=True)
    t0 = time.monotonic()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=timeout)
    except subprocess.TimeoutExpired:
        (d / "pnr.seconds").write_text(f"{time.monotonic() - t0:.1f}\n")
        Path(out).unlink(missing_ok=True)
        raise SystemExit(f"board {name}: nextpnr did not finish within {timeout / 60:g} min "
                         f"(PNR_TIMEOUT; log: {d / 'pnr.log'})") from None
    (d / "pnr.seconds").write_text(f"{time.monotonic() - t0:.1f}\n")
    if r.returncode != 0:
        Path(out).unlink(missing_ok=True)
        text = r.stdout + r.stderr
        errs = [ln for ln in text.splitlines() if "ERROR" in ln]
        raise SystemExit(f"board {name}: nextpnr failed: {errs[0] if errs else text[-500:]} "
                         f"(log: {d / 'pnr.log'})")
    return check(name, build)


def check(name: str, build: Path = BUILD) -> dict:
    """Fail (SystemExit with a one-line reason) unless board ``name`` fits and meets timing.

    nextpnr already stops on an over-full device and on missed timing (it runs without
    --timing-allow-fail); this re-checks both from its report, applies the datasheet limits
    of ``Fpga.limits`` and writes build/boards/NAME/summary.json.
    """
    r = pnr_results(name, build)
    b = board_for(name)
    problems = []
    for k, (used, avail) in r["resources"].items():
        if used > avail:
            problems.append(f"{k} {used} > {avail}")
    if r["fmax_mhz"] is None:
        problems.append("no clock in nextpnr's report")
    elif r["fmax_mhz"] < r["target_mhz"] or r["target_mhz"] * 1e6 < b.clock_hz * 0.999:
        problems.append(f"Fmax {r['fmax_mhz']:.2f} MHz < {b.clock_hz / 1e6:g} MHz")
    r["board"] = name
    r["ok"] = not problems
    (build / name / "summary.json").write_text(json.dumps(r, indent=1) + "\n")
    if problems:
        raise SystemExit(f"board {name}: " + "; ".join(problems))
    used = ", ".join(f"{k} {u}/{a}" for k, (u, a) in r["resources"].items() if u)
    print(f"board {name}: fits ({used}); Fmax {r['fmax_mhz']:.2f} MHz >= "
          f"{r['target_mhz']:g} MHz")
    return r


# ------------------------------------------------------------------------------ scenes


def measure_bunny(name: str, size: int = 100) -> dict:
    """Render the bunny (decimated to fit) at size x size in board ``name``'s simulator.

    Returns the cycles per ray (device STATS busy cycles / rays), the cycles per ray including
    the link, the scene actually used and the simulator's wall time.
    """
    from .. import api
    from ..scenes.camera import frame_mesh
    from ..scenes.fit import fit_mesh
    from ..scenes.mesh import load_mesh

    mesh = load_mesh(BUNNY)
    scene = fit_mesh(mesh, name).mesh                         # the one decimator
    rays = frame_mesh(mesh).rays(size, size)
    t0 = time.monotonic()
    with api.open(board=name, timeout=60) as s:
        packed = s.upload(scene, progress=False)
        hits = s.trace(rays, progress=False)
        st = s.last_trace["stats"]                            # what the trace moved
    with api.open(board=name, golden=True) as g:              # the golden model of the board
        g.upload(scene, progress=False)
        want = g.trace(rays, progress=False)
    exact = all(np.array_equal(hits[k], want[k]) for k in api.HIT_KEYS)
    n = len(rays)
    return {"board": name, "scene": scene.name, "tris": packed.n_tris,
            "nodes": packed.n_records, "full_tris": mesh.n_tris, "rays": n,
            "cycles_per_ray": st["busy_cycles"] / n, "link_cycles_per_ray": st["cycles"] / n,
            "nodes_per_ray": st["node_visits"] / n, "tris_per_ray": st["tri_tests"] / n,
            **{k: st[k] for k in ("node_hits", "node_misses", "tri_hits", "tri_misses")},
            "bit_exact": bool(exact), "wall_seconds": time.monotonic() - t0}


def measure_sdram(name: str, size: int = 50) -> dict:
    """Cycles per ray of SDRAM board ``name`` against its block-RAM build ``name-ebr`` on the
    bunny decimated to what the block-RAM build holds (``rtunit.scenes.fit.fit_mesh``), size x
    size primary rays, both on the sequential core (``rtunit.measure.sdramfig.run``).

    Returns
    -------
    dict
        ``board``, ``ebr`` (the block-RAM build), ``size``, ``cache`` and ``ebr_run`` (the
        ``sdramfig.run`` figures of each: ``cycles_per_ray``, ``tris``, ``bit_exact`` ...).
    """
    from . import sdramfig
    from ..scenes.fit import fit_mesh
    from ..scenes.mesh import load_mesh

    ebr = f"{name}-ebr"
    mesh = fit_mesh(load_mesh(BUNNY), ebr).mesh
    return {"board": name, "ebr": ebr, "size": size,
            "cache": sdramfig.run(mesh, name, size, core="seq"),
            "ebr_run": sdramfig.run(mesh, ebr, size, core="seq")}


def area_lines(name: str, rows: list[dict], n: int = 5) -> list[str]:
    """Markdown bullets: the ``n`` largest units directly below rtunit_top in build ``name``'s
    ``module_areas`` rows, each with its three largest parts."""
    top = next(r["path"] for r in rows if r["path"].endswith("/rtunit_top"))
    total = next(r for r in rows if r["path"] == top)

    def kids(path):
        return [r for r in rows if r["path"].rpartition("/")[0] == path]

    def part(r):
        return f"{r['path'].rpartition('/')[2]} {r['lut']:,}"

    out = [f"- **{name}**: {total['lut']:,} LUT4 + 2 x CCU2C in rtunit_top "
           f"({total['TRELLIS_DPR16X4']:,} TRELLIS_DPR16X4, {total['DP16KD']} DP16KD, "
           f"{total['MULT18X18D']} MULT18X18D); largest units:"]
    for r in kids(top)[:n]:
        sub = ", ".join(part(k) for k in kids(r["path"])[:3])
        out.append(f"  {part(r)}" + (f" ({sub})" if sub else "")
                   + (f", {r['MULT18X18D']} MULT18X18D" if r["MULT18X18D"] else "")
                   + (f", {r['DP16KD']} DP16KD" if r["DP16KD"] else "") + ";")
    out[-1] = out[-1][:-1] + "."
    return out


def _rate(hits: int, misses: int) -> str:
    return f"{100 * hits / (hits + misses):.1f} %" if hits + misses else "-"


def sdram_section(entries: list[dict]) -> list[str]:
    """The "Scene in SDRAM" part of docs/boards.md: one table row per SDRAM board.

    Parameters
    ----------
    entries : list of dict
        Per board: ``board`` (a ``config.BOARDS`` name with ``mem_style`` 2), ``bunny`` (its
        ``measure_bunny`` result, STATS hit and miss counts included) and ``fig`` (its
        ``measure_sdram`` result, or None where the board has no ``-ebr`` build); optional
        ``areas``: ``module_areas`` of its hierarchical synthesis (``make board-areas``).

    Returns
    -------
    list of str
        Markdown lines (empty when there is no SDRAM board).
    """
    if not entries:
        return []
    head = ["board", "SDRAM capacity (nodes / triangles / vertices)",
            "caches (node / index / vertex lines, pinned nodes)",
            "bunny 100x100: node / triangle cache hits", "cycles/ray, cache vs block RAM"]
    rows, areas = [], []
    for e in entries:
        if e.get("areas"):
            areas += area_lines(e["board"], e["areas"])
        b, m, fig = config.board(e["board"]), e["bunny"], e.get("fig")
        if fig:
            c, r = fig["cache"], fig["ebr_run"]
            cmp = (f"{c['cycles_per_ray']:,.0f} vs {r['cycles_per_ray']:,.0f} "
                   f"(`{fig['ebr']}`): {c['cycles_per_ray'] / r['cycles_per_ray']:.2f}x<br>"
                   f"({c['tris']:,} tris, {fig['size']}x{fig['size']} rays, bit-exact: "
                   f"{'yes' if c['bit_exact'] and r['bit_exact'] else 'NO'})")
        else:
            cmp = "- (no block-RAM build)"
        rows.append([
            f"**{e['board']}**",
            f"{b.node_records():,} / {b.tri_records():,} / {b.vtx_records():,}",
            f"{b.cache_lines[0]:,} / {b.cache_lines[1]:,} / {b.vtx_lines:,}, {b.cache_pin[0]:,}",
            f"{_rate(m['node_hits'], m['node_misses'])} / {_rate(m['tri_hits'], m['tri_misses'])}"
            f"<br>({m['tris']:,} tris{'' if m['tris'] == m['full_tris'] else ', decimated'})",
            cmp,
        ])
    if areas:
        areas = ["Where the LUTs go:", ""] + areas + [""]
    return [
        "## Scene in SDRAM",
        "",
        "Boards whose scene lives in the ULX3S's 32 MB SDRAM behind block-RAM record caches",
        "(docs/sdram.md). *Capacity*: what INFO reports in the board's configuration (q16",
        "nodes, indexed triangles). *Cache hits*: STATS `node_hits` / (`node_hits` +",
        "`node_misses`) and the same for `tri_` (index records) over the bunny render of the",
        "table above. *Cycles/ray*: STATS busy cycles per ray of the bunny decimated to what the",
        "block-RAM build holds, on the SDRAM board and on that build, both on the sequential",
        "core, each in its own configuration (q16 boxes on the SDRAM board, so the node visits",
        "differ a little; `rtunit.measure.sdramfig.run`). *Where the LUTs go* (below the table, where",
        "`make board-areas` ran): `synth_ecp5 -noflatten`, `stat` per module, LUT4 plus 2 per",
        "CCU2C summed over each unit's submodules (before cross-module optimisation, so a",
        "little above nextpnr's TRELLIS_COMB of the flat build, distributed RAM apart).",
        "",
    ] + _md_table(head, rows) + [""] + areas


def _md_table(head: list[str], rows: list[list[str]]) -> list[str]:
    """A Markdown table: header, rule, one line per row."""
    return ["| " + " | ".join(r) + " |" for r in [head, ["---"] * len(head)] + rows]


# ------------------------------------------------------------------------------ report


def _summary_or_failure(name: str, build: Path = BUILD) -> dict:
    """summary.json of a passed build, else what nextpnr's log says about the failure:
    ``{"ok": False, "error": first ERROR line, "resources": {type: [used, avail]}}``."""
    d = build / name
    if (d / "summary.json").exists():
        s = json.loads((d / "summary.json").read_text())
        if s.get("ok"):
            return s
    log = d / "pnr.log"
    if not log.exists():
        return {"ok": False, "error": f"not built (make bitstream BOARD={name})",
                "resources": {}, "fmax_mhz": None, "pnr_seconds": None, "critical": []}
    text = log.read_text(errors="replace")
    res = {}
    for m in re.finditer(r"Info:\s+(\w+):\s+(\d+)/\s*(\d+)\s+\d+%", text):
        k = m.group(1)
        avail = min(int(m.group(3)), int(fpga_of(name).limits.get(k, 1 << 30)))
        res[k] = [int(m.group(2)), avail]
    errs = [ln.split("ERROR:", 1)[1].strip() for ln in text.splitlines() if "ERROR:" in ln]
    if errs:
        error = errs[0]
    elif "Program finished normally" not in text:
        # stopped (e.g. routing did not finish): the last estimate nextpnr printed
        est = re.findall(r"Max frequency for clock '[^']*': ([\d.]+) MHz", text)
        error = "nextpnr did not finish" + (f" (placement estimate {est[-1]} MHz)" if est else "")
    else:
        error = "see pnr.log"
    return {"ok": False, "error": error, "resources": res,
            "fmax_mhz": None, "pnr_seconds": None, "critical": []}



def report(out: Path, build: Path = BUILD, measure: bool = True,
           only: list[str] | None = None) -> str:
    """Write docs/boards.md from the builds' summary.json files and simulator runs.

    ``only``: refresh just these boards' table rows and notes in the existing ``out`` (after
    rebuilding one board, say); every other line of it stays as it was. ValueError when a
    name is no board or has no row in ``out``.
    """
    if only is not None:
        unknown = [n for n in only if n not in board_names()]
        if unknown:
            raise ValueError(f"unknown board {unknown[0]!r}; choose from "
                             f"{', '.join(board_names())}")
        if not Path(out).exists():
            raise ValueError(f"{out} does not exist: refreshing boards needs the whole "
                             f"report first")
    rows, notes, sdram = [], [], []
    for name in (board_names() if only is None else [n for n in board_names() if n in only]):
        f, b = FPGAS[name], config.board(name)
        s = _summary_or_failure(name, build)
        m_path = build / name / "bunny.json"
        if measure or not m_path.exists():
            m = measure_bunny(name)
            m_path.parent.mkdir(parents=True, exist_ok=True)
            m_path.write_text(json.dumps(m, indent=1) + "\n")
        m = json.loads(m_path.read_text())
        if b.mem_style == 2:
            fig = None
            if f"{name}-ebr" in config.BOARDS:
                f_path = build / name / "sdram.json"
                if measure or not f_path.exists():
                    f_path.write_text(json.dumps(measure_sdram(name), indent=1) + "\n")
                fig = json.loads(f_path.read_text())
            h_path = build / name / "hier.stat"
            sdram.append({"board": name, "bunny": m, "fig": fig,
                          "areas": module_areas(h_path.read_text()) if h_path.exists()
                          else None})
        res = "<br>".join(f"{_RESOURCE_NAMES[f.family].get(k, k)} {u} / {a}"
                          + (" **(over)**" if u > a else "")
                          for k, (u, a) in s["resources"].items()
                          if k in _RESOURCE_NAMES[f.family])
        if not s["ok"]:
            res = (f"**{s['error']}**" if s["error"].startswith("not built")
                   else f"**build fails: {s['error']}**<br>" + res)
        cpr = m["cycles_per_ray"]
        rows.append([
            f"**{name}**<br>{f.device}", res, f"{b.clock_hz / 1e6:g} MHz",
            f"{s['fmax_mhz']:.1f} MHz" if s.get("fmax_mhz") else "-",
            f"{b.baud:,} ({b.clks_per_bit} clk/bit)",
            (f"{b.tri_records():,} tris<br>{b.node_records():,} nodes<br>"
             f"{b.vtx_records():,} vertices<br>32 MB SDRAM + caches" if b.mem_style == 2 else
             f"{b.tri_cap:,} tris<br>{b.node_cap:,} nodes<br>{f.mem}"),
            f"{b.precision} ({config.precision(b.precision).exp_w},"
            f"{config.precision(b.precision).man_w})",
            f"{cpr:,.0f}<br>({m['tris']:,} tris{'' if m['tris'] == m['full_tris'] else ', decimated'})",
            (f"{b.clock_hz / cpr:,.0f}" if b.core_for() != "mt" else
             "- (a latency here; saturated: docs/performance.md)"),
            f"{link_rays_per_second(b):,.0f}<br>(sim: {b.clock_hz / m['link_cycles_per_ray']:,.0f})",
        ])
        t = f"{s['pnr_seconds']:.0f} s" if s.get("pnr_seconds") else "n/a"
        crit = " / ".join(x.strip() for x in s.get("critical", [])[:3] if x.strip())
        opts = ", ".join(o for o, on in (
            ("no ray queue (RAY_FIFO=0)", not b.ray_fifo),
            ("rt_tri register file in EBR (TRI_RF=1)", b.tri_rf),
            (f"box unit folded by {b.box_fold} (BOX_FOLD={b.box_fold})", b.box_fold > 1),
            (f"triangle unit folded by {b.tri_fold} (TRI_FOLD={b.tri_fold})", b.tri_fold > 1))
            if on) or "default core options"
        notes.append(f"- **{name}**: {opts}; nextpnr {t}; bunny render bit-exact with the golden model: "
                     f"{'yes' if m['bit_exact'] else 'NO'}; {m['nodes_per_ray']:.1f} nodes and "
                     f"{m['tris_per_ray']:.1f} triangle tests per ray."
                     + (f" Critical path starts: `{crit}`" if crit else ""))
    if only is not None:
        text = _splice_boards(Path(out).read_text(), rows, notes)
        _write_if_changed(Path(out), text)
        return text
    head = ["board", "used / available", "clock", "Fmax (nextpnr)", "baud",
            "scene capacity", "arithmetic", "cycles/ray, bunny 100x100", "projected rays/s",
            "link-bound rays/s"]
    lines = [
        "# Boards",
        "",
        "Generated by `make boards-report` (`python -m rtunit.measure.boardreport report`) from the",
        "nextpnr reports under `build/boards/` and simulator runs; do not edit by hand.",
        "",
        "- *cycles/ray*: the device's STATS busy cycles per ray (cycles with a ray in the core, "
        "link",
        "  excluded) with the rays fed over the UART, rendering the Stanford bunny at 100x100 primary rays in `rtunit sim --board NAME`",
        "  (that board's clock-to-baud ratio, capacity and arithmetic). Where the full bunny "
        f"({json.loads((build / board_names()[0] / 'bunny.json').read_text())['full_tris']:,}",
        "  triangles) does not fit the board's scene memory it is decimated (quadric edge",
        "  collapse, `rtunit.scenes.fit.fit_mesh`, as `rtunit fit` does) until its BVH fits.",
        "- *projected rays/s* = clock / cycles per ray: what the sequential core sustains when "
        "rays are",
        "  queued (it holds one ray at a time). The many-rays core holds many at once, but the "
        "link",
        "  brings about one at a time, so its busy cycles per ray here are a ray's latency: "
        "its",
        "  throughput, saturated without the UART, is in docs/performance.md.",
        "- *link-bound rays/s*: what the UART carries at that baud (37-byte rays and 25-byte "
        "hits,",
        "  8N1, frame header and CRC shared by the rays of a frame); in brackets the rate the",
        "  simulator measured with the host streaming over its modelled link.",
        "- *iCE40 synthesis*: the script (`python -m rtunit.measure.boardreport yosys`) splits flip-flop",
        "  cells by the users of their bits (`splitcells`) before `synth_ice40 -dsp`, working",
        "  around Yosys's `ice40_dsp` pass: when it packs the product slice of a wider register",
        "  into an SB_MAC16's pipeline register it deletes the whole register, so the rest of it",
        "  (fp_mul's sign, special-value flags and exponent) became constants and rt_tri's",
        "  multiplier a constant. `tests/system/test_postsynth.py` simulates the iCEBreaker netlist",
        "  with Yosys's cell models and compares it bit for bit with the golden model.",
        "- *ECP5 synthesis*: `synth_ecp5` as it comes; `tests/system/test_postsynth.py` runs the",
        "  ULX3S-12F netlist the same way in `make test` and the ULX3S-85F's in `make test-full`",
        "  (Yosys's LUT4, PFUMX, L6MUX21, CCU2C,",
        "  TRELLIS_FF and TRELLIS_DPR16X4 models; our models of DP16KD - including the",
        "  pseudo-dual-port x36 mode Yosys maps the pinned records to - MULT18X18D, EHXPLLL and",
        "  the DQ pins' generic `$_TBUF_` in `tests/tb/ecp5/`, which Yosys has only as",
        "  blackboxes or not at all; the PLL model passes the clock through, so the link runs at",
        "  the board's 10 clocks per bit; the timing-checking SDRAM model `sim/sdram_model.v` on",
        "  the netlist's SDRAM pins, clocked by the PLL's CLKOS): bit-exact with the golden",
        "  model, no mapping problem found (nor on the 12F's block-RAM netlist). The 85F's",
        "  costs 6.4 min from cold on the shared 2 cores (Verilator + C++ 302 s, the run 82 s at",
        "  ~4k cycles/s; its nextpnr far longer), the 12F's 2.6 min: `make test` runs the 12F's,",
        "  to stay under 30 minutes. `make test-postsynth` runs every configuration of the 85F",
        "  (`POSTSYNTH_BOARDS=ulx3s-12f`: of the 12F). The merged 85F netlist once seemed not",
        "  to answer there while its RTL did: the host gave up answers half-received after a",
        "  fixed 0.1 s of silence, and rays after a fixed 0.25 s without a first result, while",
        "  the simulated netlist's bytes reach the host in bursts up to ~1.5 s apart. Both waits",
        "  now follow the measured round trip (`Device._quiet`, `_TraceRun.first_wait`).",
        "",
    ] + _md_table(head, rows) + [""] + sdram_section(sdram) + [
        "## Notes", ""] + notes + [""]
    text = "\n".join(lines)
    _write_if_changed(Path(out), text)
    return text


def _splice_boards(text: str, rows: list[list[str]], notes: list[str]) -> str:
    """``text`` (docs/boards.md) with the table row and the note of each board in ``rows`` /
    ``notes`` replaced; ValueError when one of them is missing."""
    lines = text.split("\n")
    for row, note in zip(rows, notes):
        name = row[0].split("**")[1]
        for prefix, new in ((f"| **{name}**<br>", _md_table(["x"], [row])[2]),
                            (f"- **{name}**:", note)):
            at = [i for i, ln in enumerate(lines) if ln.startswith(prefix)]
            if len(at) != 1:
                raise ValueError(f"no line of {name!r} to refresh (starting {prefix!r})")
            lines[at[0]] = new
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.boardreport", description=__doc__
                                 .split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sp = sub.add_parser("yosys", help="write the Yosys script of a board build")
    build_help = "BOARD or BOARD@CONFIG (e.g. icebreaker@fp20-watertight)"
    sp.add_argument("board", help=build_help)
    sp.add_argument("out")
    sp.add_argument("--baud", type=int, default=None)
    sp.add_argument("--hier", action="store_true",
                    help="area script: synth_ecp5 -noflatten, stat per module (hier.stat)")
    sp = sub.add_parser("pnr", help="run nextpnr for a board, then check fit and timing")
    sp.add_argument("board", help=build_help)
    sp.add_argument("nextpnr")
    sp.add_argument("out")
    sp.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                    help="stop nextpnr after this long and fail (default: no limit)")
    sp = sub.add_parser("check", help="check fit and timing from nextpnr's report")
    sp.add_argument("board", help=build_help)
    sp = sub.add_parser("builds", help="print the configuration builds of boards")
    sp.add_argument("boards", nargs="+")
    sp = sub.add_parser("report", help="write docs/boards.md")
    sp.add_argument("out")
    sp.add_argument("--no-measure", action="store_true",
                    help="reuse build/boards/*/bunny.json instead of running the simulator")
    sp.add_argument("--boards", nargs="+", metavar="BOARD", default=None,
                    help="refresh only these boards' rows and notes in OUT, keep the rest")
    a = ap.parse_args(argv)
    try:
        if a.cmd in ("yosys", "pnr", "check"):
            split_build(a.board)
        if a.cmd == "builds":
            for bd in a.boards:
                split_build(bd)
            print(" ".join(n for bd in a.boards for n in build_names(bd)))
        elif a.cmd == "yosys":
            _write_if_changed(Path(a.out), yosys_script(a.board, a.baud, hier=a.hier))
        elif a.cmd == "pnr":
            pnr(a.board, a.nextpnr, Path(a.out), timeout=a.timeout)
        elif a.cmd == "check":
            check(a.board)
        elif a.cmd == "report":
            report(Path(a.out), measure=not a.no_measure, only=a.boards)
    except ValueError as e:
        print(f"rtunit.measure.boardreport: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

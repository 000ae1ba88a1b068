"""Throughput benchmark of a board's traversal core, saturated (``rtunit bench``).

The core runs alone in a Verilator testbench (``sim/bench_top.v``): the scene preloaded into
its memories, rays offered at full rate and results always taken, no UART link. Every result
is checked against the golden model (``bit_exact``); the figures are core cycles per ray,
what the core's units are busy with, and the rays/s that makes at the board's clock and at
its Fmax (docs/boards.md, docs/accuracy.md)::

    rtunit bench bunny.ply --board ulx3s-85f --rays primary [--json [FILE]]
    python -m rtunit.measure.bench report docs/performance.md [--scene bunny.ply]   # make bench

A scene larger than the board's memory is decimated by the one decimator,
:func:`rtunit.scenes.fit.fit_mesh` (as ``rtunit fit`` and docs/boards.md do), so every board
traces what it could hold.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import config
from ..files import built_once
from .. import protocol as P

from ..toolchain import BUILD as _BUILD
from ..toolchain import ROOT  # the checkout, or the installed package's hw/ sources

BENCH_DIR = _BUILD / "bench"
BOARDS_MD = ROOT / "docs" / "boards.md"       # a checkout's; Fmax is left out without it
ACCURACY_MD = ROOT / "docs" / "accuracy.md"
TOP = "sim/bench_top.v"
CORES = {"seq": 0, "mt": 1}
"""Cores the bench can run (bench_top ``CORE``): ``seq`` = rt_core, one ray at a time;
``mt`` = rt_core_mt, many rays in flight (either intersector; the board's ``n_ctx``)."""
RAY_KINDS = ("primary", "random")
REPORT_EXTRA = [("ulx3s-85f-ebr", "fp32-mt")]
"""Configurations ``make bench`` runs besides every board's own (the 85F's own is watertight;
Moller-Trumbore beside it for comparison, on both cores)."""
MIN_CAP_WORDS = 1 << 17          # memory size of the testbench unless a scene needs more
DEFAULT_SIZE = 100               # primary rays: DEFAULT_SIZE x DEFAULT_SIZE
DEFAULT_N = 10_000               # random rays

UNIT_LANES = {"box": (12, 12),
              "watertight": (9, 9, 6, 6, 3, 3, 2, 2, 3),
              "mt": (3, 12, 5, 6, 4, 2, 3, 1)}
"""Lanes of each fp_lanes layer of rt_box_pipe and of the two triangle units (rt_tri_wt_pipe,
rt_tri_pipe), in pipeline order: what folding divides among the operators."""


def fold_phases(lanes: int, fold: int) -> int:
    """Phases P of an fp_lanes group of ``lanes`` folded by ``fold``: ceil(lanes / NI) on
    NI = ceil(lanes / fold) operators."""
    ni = -(-lanes // fold)
    return -(-lanes // ni)


def fold_interval(unit: str, fold: int) -> int:
    """Cycles a unit (a ``UNIT_LANES`` key) folded by ``fold`` holds per operation it takes:
    the most phases of any of its layers (at most ``fold``; 3 for the watertight unit folded
    by 4, whose 9-lane layers then run on 3 operators as by 3)."""
    return max(fold_phases(n, fold) for n in UNIT_LANES[unit])


class BenchError(ValueError):
    """A bad benchmark request (one line)."""


# ------------------------------------------------------------------------------ board data


def _md_rows(path: Path) -> list[dict]:
    """The rows of the first Markdown table in ``path`` as {header: cell} (empty if none)."""
    try:
        text = Path(path).read_text()
    except OSError:
        return []
    head, rows = None, []
    for line in text.splitlines():
        if not line.startswith("|"):
            if head is not None:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if head is None:
            head = cells
        elif not all(set(c) <= set("-: ") for c in cells):
            rows.append(dict(zip(head, cells)))
    return rows


def _mhz(cell: str | None) -> float | None:
    m = re.match(r"\s*([0-9]+(?:\.[0-9]+)?)", cell or "")
    return float(m.group(1)) if m else None


def fmax_mhz(board: str, precision: str | None = None, boards_md: Path = BOARDS_MD,
             accuracy_md: Path = ACCURACY_MD) -> float | None:
    """The nextpnr Fmax of ``board``'s build in configuration ``precision`` (None if unknown).

    The board's own configuration comes from the table of docs/boards.md (``make
    boards-report``), any other (e.g. ``fp32-watertight``) from docs/accuracy.md (``make
    report``, which builds every configuration): the generated reports are where the
    measured Fmax lives.
    """
    own = config.precision(config.board(board).precision)
    p = config.precision(precision) if precision else own
    if (p.name, p.intersector) == (own.name, own.intersector):
        for row in _md_rows(boards_md):
            if re.sub(r"<br>.*", "", row.get("board", "")).strip("* ") == board:
                return _mhz(next((v for k, v in row.items() if k.startswith("Fmax")), None))
        return None
    for row in _md_rows(accuracy_md):
        if (row.get("config"), row.get("intersector"), row.get("board")) == (p.name, p.intersector,
                                                                           board):
            return _mhz(row.get("Fmax MHz"))
    return None


# ------------------------------------------------------------------------------ testbench


def build(params: dict, quiet: bool = False) -> Path:
    """Verilate bench_top with ``params`` into a cached binary under build/bench/.

    The cache key covers the sources, the generated protocol header, the included port
    lists and the parameters, so any change rebuilds.
    """
    from ..toolchain import (check_build_tools, objcache_flags, protocol_header, rtl_closure,
                             rtl_dirs, rtl_files, verilator)

    header = protocol_header()
    srcs = rtl_closure([ROOT / TOP], ROOT)            # bench_top and what it instantiates
    h = hashlib.sha256()
    for p in srcs + rtl_files(".vh", ROOT) + [header]:
        h.update(p.name.encode() + b"\0" + p.read_bytes())
    h.update(repr(sorted(params.items())).encode())
    out = BENCH_DIR / f"bench-{h.hexdigest()[:12]}"
    binary = out / "Vbench"

    def build() -> None:
        check_build_tools()
        cmd = [verilator(), "--binary", "--timing", "-j", "2", "-O2", "-Wno-fatal", "-Wno-lint",
               "-Wno-style", "--top-module", "bench_top", "-o", "Vbench", "--Mdir", str(out),
               f"-I{header.parent}", *(f"-I{d}" for d in rtl_dirs(ROOT)),
               # the wheel's verilated.mk lacks the precompiled-header flag a multi-file model
               # (rt_core_mt) needs (as tests/rtl/test_pipe_units.py)
               "-MAKEFLAGS", "CFG_CXXFLAGS_PCH_I=-include", *objcache_flags()]
        cmd += [f"-G{k}={int(v)}" for k, v in sorted(params.items())]
        cmd += [str(s) for s in srcs]
        if not quiet:
            print(f"building bench testbench {out.name} with Verilator (cached afterwards)...",
                  file=sys.stderr, flush=True)
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if r.returncode != 0 or not binary.exists():
            errs = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.startswith("%Error")]
            raise RuntimeError(f"bench build failed: {errs[0] if errs else r.stderr[-2000:]}")

    return built_once(binary, build)   # one build across concurrent processes


def _pow2_at_least(n: int) -> int:
    return 1 << max(int(n) - 1, 1).bit_length()


def ray_hex(recs: np.ndarray) -> str:
    """RAY_DTYPE records -> one hex line per record: the little-endian wire bytes read as one
    integer, which is rt_core's ray stream word (ox in the low 32 bits ... flags on top)."""
    b = np.ascontiguousarray(recs).view(np.uint8).reshape(len(recs), P.RAY_DTYPE.itemsize)
    hx = b[:, ::-1].tobytes().hex()
    w = 2 * P.RAY_DTYPE.itemsize
    return "\n".join(hx[i:i + w] for i in range(0, len(hx), w)) + "\n"


def hits_from_hex(lines: list[str]) -> np.ndarray:
    """Hex result words (rt_core's hit stream, id in the low bits) -> (N,) HIT_DTYPE."""
    n = P.HIT_DTYPE.itemsize
    raw = bytes.fromhex("".join(ln.strip().rjust(2 * n, "0") for ln in lines))
    b = np.frombuffer(raw, dtype=np.uint8).reshape(len(lines), n)[:, ::-1]
    return np.ascontiguousarray(b).view(P.HIT_DTYPE).reshape(len(lines))


def run_core(packed, recs: np.ndarray, params: dict, workdir: Path,
             stalls: dict | None = None) -> tuple[np.ndarray, dict]:
    """Trace ``recs`` through the bench testbench; return (results in core order, counters).

    Parameters
    ----------
    packed : rtunit.model.bvh.PackedScene
    recs : (N,) RAY_DTYPE
    params : dict
        bench_top parameters (core and arithmetic); memory sizes are added here.
    stalls : dict, optional
        bench_top stall plusargs for tests (``bp``, ``mstall`` percent, ``seed``); the
        figures are taken without.

    Returns
    -------
    hits : (N,) HIT_DTYPE, in the order the results left the core
    counters : dict of int (``cycles busy visits tests setup box tri``, see sim/bench_top.v)
    """
    prm = dict(params)
    prm["NODE_WORDS_CAP"] = max(MIN_CAP_WORDS, _pow2_at_least(len(packed.node_words)))
    prm["TRI_WORDS_CAP"] = max(MIN_CAP_WORDS, _pow2_at_least(len(packed.tri_words)))
    prm["MAX_RAYS"] = max(MIN_CAP_WORDS, _pow2_at_least(len(recs)))
    binary = build(prm)
    workdir.mkdir(parents=True, exist_ok=True)
    files = {k: workdir / f"{k}.hex" for k in ("nodes", "tris", "rays")}
    files["nodes"].write_text("\n".join(f"{int(w):08x}" for w in packed.node_words) + "\n")
    files["tris"].write_text("\n".join(f"{int(w):08x}" for w in packed.tri_words) + "\n")
    files["rays"].write_text(ray_hex(recs))
    out = workdir / "hits.hex"
    args = [str(binary)] + [f"+{k}={v}" for k, v in files.items()]
    args += [f"+n={len(recs)}", f"+out={out}"]
    args += [f"+{k}={int(v)}" for k, v in (stalls or {}).items()]
    r = subprocess.run(args, capture_output=True, text=True, timeout=3600)
    if r.returncode != 0 or not out.exists():
        raise RuntimeError(f"bench testbench failed ({r.returncode}): {r.stderr.strip()[-500:]}")
    lines = out.read_text().split("\n")
    stats = [ln for ln in lines if ln.startswith("stats")]
    if not stats:
        raise RuntimeError("bench testbench stopped before the last result")
    words = stats[0].split()[1:]
    counters = {words[i]: int(words[i + 1]) for i in range(0, len(words), 2)}
    hits = hits_from_hex([ln for ln in lines if ln and not ln.startswith("stats")])
    return hits, counters


# ------------------------------------------------------------------------------ the bench


def bit_exact(hits: np.ndarray, want: np.ndarray) -> bool:
    """Every field of every result equals the golden model's, results matched by ray id
    (a core may return them in any order; ids are 0..N-1, one result each).

    Parameters
    ----------
    hits, want : (N,) HIT_DTYPE
        Core results in core order; golden results in ray order.
    """
    if len(hits) != len(want) or not np.array_equal(np.sort(hits["id"]), want["id"]):
        return False
    got = hits[np.argsort(hits["id"], kind="stable")]
    return all(np.array_equal(got[k], want[k]) for k in P.HIT_DTYPE.names)


def make_rays(mesh, rays: str, size: int = DEFAULT_SIZE, n: int = DEFAULT_N,
              seed: int = 2026) -> tuple[np.ndarray, str]:
    """The ray set ``rays`` names: ``primary`` (size x size camera rays framing the mesh),
    ``random`` (n rays around it, half aimed at the surface) or an (N, 8) ``.npy`` file.

    Returns ``(rays (N, 8) float64, description)``.
    """
    from ..scenes.camera import frame_mesh, random_rays

    if rays == "primary":
        return frame_mesh(mesh).rays(size, size), f"primary {size}x{size}"
    if rays == "random":
        return random_rays(mesh, n, seed=seed), f"random {n}"
    from ..api import load_rays
    try:
        arr = load_rays(rays)
    except ValueError as e:         # not a usable file
        raise BenchError(f"--rays {rays}: expected primary, random or an .npy file "
                         f"({str(e).splitlines()[0]})") from None
    return arr, f"{Path(rays).name} ({len(arr)} rays)"


def bench(scene: str, board: str, rays: str = "primary", core: str | None = None,
          precision: str | None = None, size: int = DEFAULT_SIZE, n: int = DEFAULT_N,
          seed: int = 2026, workdir: Path | None = None) -> dict:
    """Run ``board``'s core saturated on ``scene`` and check every result.

    Parameters
    ----------
    scene : str
        Mesh file or built-in scene name (decimated to fit the board's memory if needed).
    board : str
        A ``config.BOARDS`` name; its arithmetic, stack depth and core options are used.
    rays : {"primary", "random"} or path to an (N, 8) .npy file
    core : {"seq", "mt"}, optional
        The core (``CORES``; default the one the board runs the configuration on).
    precision : str, optional
        Another arithmetic configuration than the board's (e.g. ``fp32-watertight``).

    Returns
    -------
    dict
        ``cycles_per_ray``, ``bit_exact`` (every result field of every ray equals the golden
        model's, results matched by ray id), ``utilization`` (fractions of all cycles the core
        spends in ray setup, box tests + node fetch, triangle tests), ``nodes_per_ray``,
        ``tris_per_ray``, ``clock_hz``, ``rays_per_s`` (at the board's clock), ``fmax_mhz``
        and ``rays_per_s_fmax`` (None without a build in docs/boards.md or, for another
        configuration than the board's, docs/accuracy.md), scene and ray set
        description, counters and wall time.
    """
    from ..link.golden import golden_answers
    from ..model import golden
    from ..scenes.fit import fit_mesh
    from ..scenes.mesh import device_scene, resolve_scene, transform_rays

    b = config.board(board)
    if b.mem_style == 2:
        raise BenchError(f"{board} keeps its scene in SDRAM, which the bench does not model (it "
                         f"runs the core on block RAM): bench {board}-ebr, or measure the caches "
                         f"with python -m rtunit.measure.sdramfig")
    prec = config.precision(precision or b.precision)
    core = core or b.core_for(prec.device_name)
    if core not in CORES:
        raise BenchError(f"unknown core {core!r}; choose from {', '.join(CORES)}")
    fmt = prec.fmt
    t0 = time.monotonic()
    mesh = resolve_scene(scene)
    ray_arr, ray_desc = make_rays(mesh, rays, size=size, n=n, seed=seed)
    full_tris = mesh.n_tris
    fitted = fit_mesh(mesh, board, prec.device_name).mesh     # the mesh itself if it fits
    packed, frame = device_scene(fitted, prec, b.stack_depth)   # as an upload packs it
    recs = golden.rays_to_words(transform_rays(ray_arr, frame)[0], fmt)
    params = {"CORE": CORES[core], "EXP_W": fmt.exp_w, "MAN_W": fmt.man_w,
              "STACK_DEPTH": b.stack_depth, "INTERSECTOR": prec.intersector_id,
              "TRI_RF": b.tri_rf, "QBOX": int(prec.quantized),
              "ADD_STAGES": b.add_stages, "MUL_STAGES": b.mul_stages}
    if core == "mt":
        params.update(N_CTX=b.n_ctx, **b.fold_params())
    with tempfile.TemporaryDirectory(prefix="rtunit-bench-") as tmp:
        hits, cnt = run_core(packed, recs, params, Path(workdir or tmp))
    want = golden_answers(b, prec, packed, recs)
    exact = bit_exact(hits, want)
    nr = len(recs)
    cyc = cnt["cycles"]
    # a folded unit (rt_core_mt BOX_FOLD / TRI_FOLD) holds its operators fold_interval cycles
    # per operation it takes
    box_f = fold_interval("box", params.get("BOX_FOLD", 1))
    tri_f = fold_interval(prec.intersector, params.get("TRI_FOLD", 1))
    cpr = cyc / nr
    # a board's Fmax (docs/boards.md) is that of its own core's build
    fm = fmax_mhz(board, prec.device_name) if core == b.core_for(prec.device_name) else None
    return {
        "board": board, "core": core, "precision": prec.device_name,
        "scene": fitted.name, "tris": int(packed.n_tris), "nodes": int(packed.n_records),
        "full_tris": int(full_tris), "rays": ray_desc, "n_rays": nr,
        "cycles_per_ray": cpr, "bit_exact": bool(exact),
        "nodes_per_ray": cnt["visits"] / nr, "tris_per_ray": cnt["tests"] / nr,
        "utilization": {"setup": cnt["setup"] / cyc, "box": cnt["box"] * box_f / cyc,
                        "tri": cnt["tri"] * tri_f / cyc, "busy": cnt["busy"] / cyc},
        "clock_hz": b.clock_hz, "rays_per_s": b.clock_hz / cpr,
        "fmax_mhz": fm, "rays_per_s_fmax": (fm * 1e6 / cpr) if fm else None,
        "counters": cnt, "wall_seconds": time.monotonic() - t0,
    }


def summary(r: dict) -> str:
    """A few human-readable lines of a :func:`bench` result."""
    u = r["utilization"]
    dec = "" if r["tris"] == r["full_tris"] else f", decimated from {r['full_tris']:,}"
    fm = (f"; at Fmax {r['fmax_mhz']:g} MHz {r['rays_per_s_fmax']:,.0f} rays/s"
          if r["fmax_mhz"] else "; Fmax unknown (no build in docs/boards.md / accuracy.md)")
    return "\n".join([
        f"{r['board']} ({r['precision']}, core {r['core']}): {r['scene']} ({r['tris']:,} "
        f"triangles{dec}, {r['nodes']:,} node records), {r['rays']} rays",
        f"  {r['cycles_per_ray']:.1f} cycles/ray ({r['nodes_per_ray']:.1f} node visits + "
        f"{r['tris_per_ray']:.1f} triangle tests per ray); bit-exact with the golden model: "
        f"{'yes' if r['bit_exact'] else 'NO'}",
        f"  busy: setup {u['setup']:.1%}, box test + node fetch {u['box']:.1%}, triangle "
        f"test {u['tri']:.1%} of all cycles",
        f"  {r['rays_per_s']:,.0f} rays/s at {r['clock_hz'] / 1e6:g} MHz{fm}",
    ])


# ------------------------------------------------------------------------------ report


FRAME_RUNS = (("sim", 1), ("ulx3s-85f-frame", 1), ("ulx3s-85f-frame", 4))
"""(board, samples per pixel) of the frames ``report`` renders on the boards' frame units
(a BOARDS or config.FRAME_BUILDS name: ulx3s-85f-frame is the 85F's many-rays build with the
unit)."""
FRAME_SCENE, FRAME_SIZE = "room", (320, 240)


def report(out: Path, scene: str, boards: list[str] | None = None,
           ray_sets: tuple = RAY_KINDS) -> str:
    """Bench every board (and core) on ``scene`` and write docs/performance.md."""
    from .boardreport import board_names

    every = boards is None
    boards = [bd for bd in (boards or board_names()) if config.board(bd).mem_style != 2]
    runs = [(bd, None) for bd in boards] + [x for x in REPORT_EXTRA if x[0] in boards]
    rows = []
    for bd, prec in runs:
        # the sequential core everywhere, the board's core beside it where that is another
        cores = dict.fromkeys(["seq", config.board(bd).core])
        for rays in ray_sets:
            for core in cores:
                r = bench(scene, bd, rays, core=core, precision=prec)
                print(summary(r), file=sys.stderr, flush=True)
                rows.append(r)
    from .frame import board_time

    frames = []
    for bd, spp in FRAME_RUNS:
        if every or bd in boards:
            r = board_time(bd, FRAME_SCENE, FRAME_SIZE, spp)
            print(f"frame {bd} {spp} spp: {r['board_s']:.3f} s board time", file=sys.stderr,
                  flush=True)
            frames.append(r)
    BENCH_DIR.mkdir(parents=True, exist_ok=True)
    (BENCH_DIR / "performance.json").write_text(
        json.dumps({"cores": rows, "frames": frames}, indent=1) + "\n")
    return render(rows, out, frames)


def render(rows: list[dict], out: Path, frames: list[dict] = ()) -> str:
    """Write docs/performance.md from :func:`bench` results and
    :func:`rtunit.measure.frame.board_time` results (``report``'s tables; also ``python -m
    rtunit.measure.bench render OUT`` from the last run's build/bench/performance.json)."""
    from .frame import BOARD_TIME_HEAD, board_time_row

    head = ["board", "arithmetic", "core", "rays", "scene", "cycles/ray",
            "nodes + tris per ray", "busy: setup / box / tri", "rays/s at clock",
            "rays/s at Fmax", "bit-exact"]
    lines = [
        "# Performance",
        "",
        "Generated by `make bench` (`python -m rtunit.measure.bench report`); do not edit by hand.",
        "",
        "Each board's core runs alone and saturated in a Verilator testbench "
        "(`sim/bench_top.v`):",
        "scene and rays preloaded, a ray offered every cycle the core can take one, every "
        "result taken",
        "at once, no UART (the link bound is in docs/boards.md). Every result is checked "
        "bit for bit",
        "against the golden model. The scene is decimated to the board's memory as in "
        "docs/boards.md.",
        "",
        "- *cycles/ray*: cycles from the first ray offered to the last result taken, per ray: "
        "the core's",
        "  throughput. docs/boards.md's cycles/ray are another figure, STATS busy cycles per "
        "ray fed",
        "  over the UART: for the sequential core nearly the same, for the many-rays core a "
        "ray's",
        "  latency (the link brings about one ray at a time: docs/boards.md's 85f-ebr row "
        "against its mt rows here).",
        "- *busy*: fraction of those cycles the core spends in ray setup (1/d), in node fetch "
        "plus box",
        "  test, and in triangle fetch plus test (the sequential core does one at a time, so "
        "they add",
        "  up to at most 100 %; the rest is traversal control and the hand-over between rays).",
        "  For `mt` they are the cycles its divider, box unit and triangle unit take an "
        "operation",
        "  (one each per cycle at most), which overlap; a folded unit (the 85F's "
        "triangle unit, by 3)",
        "  counts the cycles it holds per operation: the most phases of its layers "
        "(`bench.fold_interval`).",
        "- *rays/s at clock* = board clock / cycles per ray; *at Fmax*: the same at the Fmax "
        "nextpnr",
        "  reached for the board's build in docs/boards.md, on the rows of the core that "
        "build has;",
        "  `-` where docs/boards.md has no routed build of it (the sequential core on the "
        "85F, and its",
        "  many-rays core in another arithmetic than the board's).",
        "- *core*: `seq` is rt_core, one ray at a time; `mt` is rt_core_mt (issue 11: "
        "N_CTX rays in",
        "  flight, pipelined box and triangle units, one record per cycle), side by side on "
        "the same rays",
        "  for the boards that run it.",
        "",
        "| " + " | ".join(head) + " |",
        "| " + " | ".join("---" for _ in head) + " |",
    ]
    for r in rows:
        u = r["utilization"]
        dec = "" if r["tris"] == r["full_tris"] else ", decimated"
        lines.append("| " + " | ".join([
            r["board"], r["precision"], r["core"], r["rays"],
            f"{r['tris']:,} tris{dec}",
            f"{r['cycles_per_ray']:.{0 if r['cycles_per_ray'] >= 100 else 1}f}",
            f"{r['nodes_per_ray']:.1f} + {r['tris_per_ray']:.1f}",
            f"{u['setup']:.0%} / {u['box']:.0%} / {u['tri']:.0%}",
            f"{r['rays_per_s']:,.0f} ({r['clock_hz'] / 1e6:g} MHz)",
            (f"{r['rays_per_s_fmax']:,.0f} ({r['fmax_mhz']:g} MHz)" if r["fmax_mhz"] else "-"),
            "yes" if r["bit_exact"] else "**NO**",
        ]) + " |")
    if frames:
        lines += [
            "",
            "## Frames on the chip",
            "",
            f"The frame unit (docs/frame.md) renders `{FRAME_SCENE}` (a point and a spot "
            "light, hard shadows) on",
            "each simulated board that has it, through `rtunit.open` and `Session.frame` "
            "as a user's frame",
            "goes (`python -m rtunit.measure.frame --board B --spp N`): the chip makes the "
            "camera and shadow",
            "rays, shades and sends pixels; only the FRAME request and the LINE frames cross "
            "the link. *board",
            "time* is STATS cycles from FRAME to the last LINE_ACK at the board clock (the "
            "scene's upload",
            "before it not counted); *link* is that frame's bytes, the larger direction at "
            "the board's baud",
            "(10 bits a byte), and its share of the board time (the link and the core "
            "overlap: a share under",
            "100 % means the chip, not the link, sets the frame time); *rays over the link* "
            "is STATS",
            "rays_in (0: none crossed it); *bit-exact*: the image and FSTATS ray counts "
            "equal the golden",
            "model's.",
            "",
            BOARD_TIME_HEAD,
        ]
        lines += [board_time_row(r) for r in frames]
        if not all(r["bit_exact"] for r in frames):
            lines.append("")
            lines.append("**NO**: a frame differs from the golden model.")
    lines.append("")
    text = "\n".join(lines)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(text)
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.bench", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sp = sub.add_parser("report", help="bench every board, write docs/performance.md")
    sp.add_argument("out")
    sp.add_argument("--scene", default=str(ROOT.parent / "shared" / "scenes" / "bunny.ply"))
    sp.add_argument("--boards", nargs="+", default=None)
    sp = sub.add_parser("render", help="rewrite docs/performance.md from the last report's "
                                       "build/bench/performance.json")
    sp.add_argument("out")
    a = ap.parse_args(argv)
    try:
        if a.cmd == "render":
            saved = json.loads((BENCH_DIR / "performance.json").read_text())
            if isinstance(saved, list):                  # before the frames were measured
                saved = {"cores": saved, "frames": []}
            rep = render(saved["cores"], Path(a.out), saved["frames"])
        else:
            rep = report(Path(a.out), a.scene, a.boards)
    except (BenchError, ValueError, OSError, RuntimeError) as e:
        print(f"rtunit.measure.bench: {str(e).splitlines()[0]}", file=sys.stderr)
        return 1
    if "**NO**" in rep:
        print("rtunit.measure.bench: some results differ from the golden model", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

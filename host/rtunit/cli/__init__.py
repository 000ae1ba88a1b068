"""``rtunit`` command line: simulate a board, query it, trace rays, render images.

Without ``--port`` every command that needs a device starts a simulated board (Verilator,
behind a TCP serial bridge) and stops it when done; with ``--port`` it talks to that device,
e.g. ``/dev/ttyUSB1`` for an iCEBreaker or ``socket://127.0.0.1:PORT`` for ``rtunit sim``.
The same code path serves both. Errors are one line on stderr and a non-zero exit; output
files are written atomically (temporary file + rename), so a failed run leaves none behind.

This module is a thin layer over the Python API (:mod:`rtunit.api`, docs/api.md): argument
parsing, file input/output and messages; sessions, uploads, traces and images come from there.

Commands
--------
``rtunit sim [--board NAME] [--precision P] [--intersector mt|watertight] [--tcp-port N]``
    Start a simulated board; its URL is the first line on stdout. Runs until Ctrl-C.
``rtunit info [--port URL] [--json]``
    Print the device's INFO record: names and units, or one JSON object.
``rtunit trace MESH --rays RAYS.npy --out HITS.npz [--port URL] [--any-hit]``
    RAYS: (N, 8) float32/float64 ``ox oy oz dx dy dz tmin tmax``. HITS.npz: ``hit`` bool,
    ``t u v`` float32 (t = inf on a miss), ``prim`` int64 (-1 on a miss), ``nodes``/``tris``
    int64 per-ray step counts.
    ``--precision`` and ``--intersector`` select the arithmetic configuration (the simulated
    board is built for it; a device must report it in INFO, or the command refuses to run).
``rtunit fit MESH --board NAME --out SMALLER.ply [--precision P] [--triangles N]``
    Decimate a mesh (quadric edge collapse) until its packed BVH fits the board's node and
    triangle memories in that configuration (:mod:`rtunit.scenes.fit`).
``rtunit render [MESH_OR_SCENE] --size WxH --out FILE.png [--port URL]``
    Normal-shaded image, ``rgb = (n/|n| + 1)/2`` of the hit face, black background.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .. import __version__
from .. import config as cfg
from ..files import (
    OutputError,
    Terminated,
    atomic_write,
    check_output,
    terminate_as_interrupt,
)
from .common import CliError, _eprint, parse_size


# ------------------------------------------------------------------------------------ device


def open_session(args, check: bool = True):
    """:func:`rtunit.api.open` with the command's device options (``--port``, ``--board``,
    ``--precision``, ``--intersector``, ``--timeout``, ``--baud``, ``--golden``); notes a
    simulator it started on stderr.

    A new device or simulator flag (added in ``device_opts``) goes into ``device_options``
    (keyword arguments of rtunit.link.device.Device) or ``simulator_options`` (of
    rtunit.link.simulator.Simulator) here, in one place."""
    from .. import api

    device_options: dict = {}
    simulator_options: dict = {}
    s = api.open(port=args.port, board=args.board, precision=args.precision,
                 intersector=getattr(args, "intersector", None), timeout=args.timeout,
                 baud=args.baud, golden=getattr(args, "golden", False), check=check,
                 device_options=device_options, simulator_options=simulator_options)
    if s.simulator is not None:
        _eprint(f"started simulated board '{s.board.name}' at {s.simulator.url}")
    return s


def _report(session) -> dict:
    """The figures :func:`summary` prints: the last trace and the uploaded scene."""
    return {**session.last_trace, **session.scene_figures()}


def summary(rep: dict) -> str:
    """One line describing a trace (:attr:`rtunit.api.Session.last_trace` plus the scene's
    figures): counts, device cycles in board time, wall time."""
    n = rep["rays"]
    s = (f"{n} rays, {rep['hits']} hits; {rep['n_tris']} triangles, "
         f"{rep['n_records']} node records (BVH {rep['build_s']:.2f} s)")
    flags = rep.get("flags")
    if flags is not None:
        s += "; flags: " + ", ".join(f"{flags[k]} {k}" for k in ("invalid", "overflow", "budget"))
    st = rep.get("stats")
    if st and n:
        hz = rep["clock_hz"]
        board_s = st["cycles"] / hz if hz else float("nan")
        s += (f"; device: {st['busy_cycles'] / n:.0f} busy cycles/ray, "
              f"{st['node_visits'] / n:.1f} nodes + {st['tri_tests'] / n:.1f} triangle tests "
              f"per ray; board time {board_s:.3f} s at {hz / 1e6:g} MHz "
              f"({n / board_s if board_s > 0 else float('inf'):,.0f} rays/s incl. link), "
              f"wall {rep['wall_s']:.1f} s")
    sim = rep.get("sim")
    if sim:
        s += f"; simulator {sim['cycles_per_second'] / 1e6:.2f} M cycles/s"
    return s


def save_hits(path: Path, res: dict) -> None:
    """Write a trace result as .npz (hit, t, u, v, prim, nodes, tris, flags), atomically."""
    arrays = {k: res[k] for k in ("hit", "t", "u", "v", "prim", "nodes", "tris", "flags")}
    atomic_write(Path(path), lambda fh: np.savez(fh, **arrays))


def _check_out(path: str, suffix: str) -> Path:
    try:
        return check_output(path, suffix)
    except OutputError as e:
        raise CliError(f"--out {e}") from None


# ------------------------------------------------------------------------------------ commands


def cmd_sim(args) -> int:
    from ..api import resolve_precision, sim_precision_name
    from ..link.simulator import Simulator, link_fault_spec

    board = cfg.board(args.board)
    try:
        faults = link_fault_spec(args.link_faults)
    except ValueError as e:
        raise CliError(f"--link-faults: {e}") from None
    prec = resolve_precision(args.precision, args.intersector, board=args.board)
    sim = Simulator(board=board, precision=sim_precision_name(prec), port=args.tcp_port,
                    max_seconds=args.max_seconds, link_faults=faults)
    with sim:
        print(sim.url, flush=True)
        _eprint(f"simulating board '{board.name}' ({board.clock_hz / 1e6:g} MHz, "
                f"{board.baud} baud = {board.clks_per_bit} clocks/bit, "
                f"{prec.device_name}); "
                f"Ctrl-C stops")
        try:
            sim.wait()
        except KeyboardInterrupt:
            pass
    st = sim.stats
    if st:
        _eprint(f"simulated {st['cycles']:,} cycles ({st['cycles'] / board.clock_hz:.3f} s of "
                f"board time) in {st['wall_seconds']:.1f} s wall; "
                f"{st['cycles_per_second'] / 1e6:.2f} M cycles/s while busy")
    return 0


_ISECT_DOC = {"mt": "Moller-Trumbore", "watertight": "watertight, Woop/Benthin/Wald"}


def info_lines(d: dict) -> list[str]:
    """``rtunit info`` text: one ``field  value unit`` line per :func:`rtunit.api.info_dict`
    entry (the value is the first word after the field name)."""
    hz, baud = d["clock_hz"], d["baud"]
    prec = d["precision"] or "unknown to this host"
    isect = d["intersector"] or "unknown"
    shown = {
        "name": d["name"],
        "precision": f"{prec} ({d['exp_w']}-bit exponent, {d['man_w']}-bit fraction)",
        "intersector": f"{isect} ({_ISECT_DOC.get(isect, 'code ' + str(d['intersector_code']))})",
        "node_capacity": f"{d['node_capacity']} node records",
        "tri_capacity": f"{d['tri_capacity']} triangles",
        "vtx_capacity": f"{d['vtx_capacity']} vertices (triangles as {d['tri_layout']})",
        "stack_depth": f"{d['stack_depth']} entries",
        "clock_hz": f"{hz} Hz ({hz / 1e6:g} MHz)",
        "baud": f"{baud} baud ({hz // baud if baud else 0} clocks per bit)",
        "ray_queue": f"{d['ray_queue']} rays (credits)",
        "hit_queue": f"{d['hit_queue']} results",
        "max_payload": f"{d['max_payload']} bytes ({d['rays_per_frame']} rays per frame)",
        "version": f"{d['version']} (protocol)",
    }
    return [f"{k:16s} {v}" for k, v in shown.items()]


def cmd_info(args) -> int:
    import json

    from ..api import info_dict

    with open_session(args, check=False) as s:
        d = info_dict(s.info)
    print(json.dumps(d) if args.json else "\n".join(info_lines(d)))
    return 0


def cmd_trace(args) -> int:
    from ..scenes.mesh import resolve_scene

    from ..api import load_rays

    out = _check_out(args.out, ".npz")
    rays = load_rays(args.rays)
    mesh = resolve_scene(args.mesh)
    with open_session(args) as s:
        s.upload(mesh)
        try:
            res = s.trace(rays, args.any_hit, strict=args.strict)
        except ValueError as e:
            raise CliError(f"--strict: {e}") from None
        rep = _report(s)
    if "invalid_rays" in rep:
        _eprint(f"rtunit: warning: {rep['invalid_rays']}; they return misses flagged invalid")
    save_hits(out, res)
    _eprint(summary(rep))
    print(f"wrote {out}")
    return 0


def cmd_fit(args) -> int:
    import trimesh

    from ..scenes.fit import fit_mesh
    from ..scenes.mesh import resolve_scene

    out = _check_out(args.out, ".ply")
    res = fit_mesh(resolve_scene(args.mesh), args.board, args.precision, target=args.triangles)
    tm = trimesh.Trimesh(res.mesh.vertices, res.mesh.faces, process=False)
    atomic_write(out, lambda fh: tm.export(file_obj=fh, file_type="ply"))
    print(res.summary())
    print(f"wrote {out}")
    return 0


def estimate_line(n_rays: int, info) -> str:
    """One line announcing a trace: rays and the time the link alone needs for them at the
    device's baud and queue depths (the core may add to it; the summary gives the measured)."""
    from dataclasses import replace

    from ..config import link_rays_per_second

    link = link_rays_per_second(replace(cfg.board("sim"), baud=info.baud,
                                        ray_queue=info.ray_queue, hit_queue=info.hit_queue))
    return (f"{n_rays:,} rays; at least {n_rays / link:,.1f} s through the "
            f"{info.baud / 1e6:g} Mbaud link ({link:,.0f} rays/s)")


def cmd_render(args) -> int:
    from ..scenes.mesh import resolve_scene
    from ..renderer.shade import save_png

    from ..scenes import is_effect_scene

    if args.plan or is_effect_scene(args.scene):     # lights and materials: rtunit.render
        from .render import render_command

        return render_command(args, open_session)
    if args.json:
        raise CliError("--json is for scenes with lights and materials (and --plan); "
                       f"{args.scene} is a mesh, rendered normal-shaded")
    size = parse_size(args.size or "100x100")
    if not args.out:
        raise CliError("--out FILE.png is needed (the image to write), unless --plan")
    out = _check_out(args.out, ".png")
    mesh = resolve_scene(args.scene)
    with open_session(args) as s:
        s.upload(mesh)                      # a scene too big is refused before anything else
        if not s.golden:
            _eprint(estimate_line(size[0] * size[1], s.info))
        img, _stats = s.render(size=size)
        rep = _report(s)
    save_png(img, out)
    _eprint(summary(rep))
    print(f"wrote {out}")
    return 0


# ------------------------------------------------------------------------------------ main


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``rtunit: error: ...``), exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        sub = self.prog.split()[1:]
        where = f"{' '.join(sub)}: " if sub else ""
        self.exit(2, f"rtunit: error: {where}{message} (try rtunit {' '.join(sub)} --help)\n"
                  .replace("rtunit  --help", "rtunit --help"))


def _positive_seconds(text: str) -> float:
    """``--timeout``: a number of seconds above 0 (refused by argparse, before any device)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a number of seconds above 0, got {text}")
    return x


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rtunit", description=__doc__.split("\n")[0])
    p.add_argument("--version", action="version", version=f"rtunit {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)

    def device_opts(sp, golden=True):
        sp.add_argument("--port", help="device URL: /dev/ttyUSB1, socket://127.0.0.1:PORT; "
                                       "default: start a simulated board")
        sp.add_argument("--baud", type=int, default=3_000_000, help="baud rate for a serial port")
        sp.add_argument("--board", default="sim", choices=cfg.board_names(),
                        help="board the automatic simulator models (default sim; "
                             "ulx3s-85f-frame: the 85F's many-rays build with the frame unit)")
        sp.add_argument("--precision", default=None, choices=sorted(cfg.PRECISIONS),
                        help="arithmetic configuration (default: the device's own, or for "
                             "an automatic simulator the board's)")
        sp.add_argument("--intersector", default=None, choices=list(cfg.INTERSECTORS),
                        help="ray/triangle test: mt (Moller-Trumbore) or watertight "
                             "(default: the device's, else mt)")
        sp.add_argument("--timeout", type=_positive_seconds, default=10.0,
                        help="seconds without an answer before giving up (default 10)")
        if golden:
            sp.add_argument("--golden", action="store_true",
                            help="run the bit-exact golden model instead of a device")

    sp = sub.add_parser("sim", help="start a simulated board; prints its URL first")
    sp.add_argument("--board", default="sim", choices=cfg.board_names())
    sp.add_argument("--precision", default=None, choices=sorted(cfg.PRECISIONS),
                    help="arithmetic configuration (default: the board's)")
    sp.add_argument("--intersector", default=None, choices=list(cfg.INTERSECTORS),
                    help="ray/triangle test the simulated board is built with (default mt)")
    sp.add_argument("--tcp-port", type=int, default=0, help="TCP port (default: any free one)")
    sp.add_argument("--max-seconds", type=float, default=None,
                    help="exit after this many wall seconds (default: run until Ctrl-C)")
    sp.add_argument("--link-faults", default=None, metavar="SPEC",
                    help="damage the link both ways: drop=P,flip=P,dup=P,garbage=P,stall=MS,"
                         "seed=S (probabilities per byte; docs/reliability.md)")
    sp.set_defaults(func=cmd_sim)

    sp = sub.add_parser("info", help="print the device's INFO record")
    sp.add_argument("--json", action="store_true", help="print one JSON object")
    device_opts(sp, golden=False)
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("trace", help="trace rays from an .npy file against a mesh")
    sp.add_argument("mesh", help="mesh file (OBJ, PLY, STL, GLB) or built-in scene name")
    sp.add_argument("--rays", required=True, help="(N, 8) float array: ox oy oz dx dy dz tmin tmax")
    sp.add_argument("--out", required=True,
                    help="output .npz (hit, t, u, v, prim, nodes, tris, flags)")
    sp.add_argument("--any-hit", action="store_true", help="stop each ray at its first hit")
    sp.add_argument("--strict", action="store_true",
                    help="refuse invalid rays (NaN/inf, zero direction, tmax < tmin) instead "
                         "of tracing them as misses flagged invalid")
    device_opts(sp)
    sp.set_defaults(func=cmd_trace)

    sp = sub.add_parser("render", help="render a mesh normal-shaded, or a scene with lights "
                        "and materials (docs/effects.md)")
    sp.add_argument("scene", nargs="?", default="demo",
                    help="mesh file or built-in scene (default demo)")
    sp.add_argument("--size", default=None, help="WxH (default: the scene's, else 100x100)")
    sp.add_argument("--out", help="output PNG (required unless --plan)")
    sp.add_argument("--plan", action="store_true", help="print the passes with estimated rays "
                    "and board time for --board and --size; trace nothing on a device")
    sp.add_argument("--json", action="store_true", help="print the passes (name, where: chip "
                    "or host, rays, link_bytes, board_s), the total board_s and out as one "
                    "JSON object (the table goes to stderr)")
    device_opts(sp)
    sp.set_defaults(func=cmd_render)

    sp = sub.add_parser("fit", help="decimate a mesh to what a board holds (quadric decimation)")
    sp.add_argument("mesh", help="mesh file (OBJ, PLY, STL, GLB) or built-in scene name")
    sp.add_argument("--board", required=True, choices=cfg.board_names())
    sp.add_argument("--out", required=True, help="output .ply")
    sp.add_argument("--precision", default=None, choices=sorted(cfg.PRECISIONS),
                    help="configuration whose capacity counts (default: the board's)")
    sp.add_argument("--triangles", type=int, default=None,
                    help="at most this many triangles (default: the board's capacity)")
    sp.set_defaults(func=cmd_fit)

    from .bench import add_parser as add_bench_parser  # rtunit bench (rtunit.measure.bench)
    add_bench_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 error, 2 usage, 130 Ctrl-C)."""
    args = _parser().parse_args(argv)
    from ..model.bvh import BVHError
    from ..link.device import DeviceError
    from ..scenes.mesh import MeshError
    from ..link.simulator import SimulatorError

    terminate_as_interrupt()
    try:
        return args.func(args)
    except Terminated:
        _eprint("rtunit: terminated (SIGTERM)")
        return 143
    except KeyboardInterrupt:
        _eprint("rtunit: interrupted")
        return 130
    except (CliError, MeshError, BVHError, DeviceError, SimulatorError, ValueError, OSError,
            RuntimeError) as e:
        text = str(e).strip()
        msg = text.splitlines()[0] if text else type(e).__name__
        _eprint(f"rtunit: error: {msg}")
        return 1


if __name__ == "__main__":
    raise SystemExit(main())

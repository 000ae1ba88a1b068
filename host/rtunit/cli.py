"""``rtunit`` command line: simulate a board, query it, trace rays, render images.

Without ``--port`` every command that needs a device starts a simulated board (Verilator,
behind a TCP serial bridge) and stops it when done; with ``--port`` it talks to that device,
e.g. ``/dev/ttyUSB1`` for an iCEBreaker or ``socket://127.0.0.1:PORT`` for ``rtunit sim``.
The same code path serves both. Errors are one line on stderr and a non-zero exit; output
files are written atomically (temporary file + rename), so a failed run leaves none behind.

Commands
--------
``rtunit sim [--board NAME] [--precision P] [--intersector mt|watertight] [--tcp-port N]``
    Start a simulated board; its URL is the first line on stdout. Runs until Ctrl-C.
``rtunit info [--port URL]``
    Print the device's INFO record.
``rtunit trace MESH --rays RAYS.npy --out HITS.npz [--port URL] [--any-hit]``
    RAYS: (N, 8) float32/float64 ``ox oy oz dx dy dz tmin tmax``. HITS.npz: ``hit`` bool,
    ``t u v`` float32 (t = inf on a miss), ``prim`` int64 (-1 on a miss), ``nodes``/``tris``
    int64 per-ray step counts.
    ``--precision`` and ``--intersector`` select the arithmetic configuration (the simulated
    board is built for it; a device must report it in INFO, or the command refuses to run).
``rtunit render [MESH_OR_SCENE] --size WxH --out FILE.png [--port URL]``
    Normal-shaded image, ``rgb = (n/|n| + 1)/2`` of the hit face, black background.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import __version__
from . import config as cfg


class CliError(Exception):
    """A user-facing error: printed as one line, exit status 1."""


def _eprint(*a) -> None:
    print(*a, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------ device


@contextlib.contextmanager
def open_device(args):
    """Yield ``(device, simulator)``: a connected Device; the Simulator if one was started.

    With ``args.port`` the device at that URL is opened and ``simulator`` is None; otherwise
    a simulated board of ``args.board`` / ``args.precision`` is started (built first if its
    binary is not cached) and stopped on exit.
    """
    from .device import Device

    if args.port:
        with Device(args.port, baud=args.baud, timeout=args.timeout) as dev:
            yield dev, None
        return
    from .simulator import Simulator

    board = cfg.board(args.board)
    with Simulator(board=board, precision=_sim_precision(args)) as sim:
        _eprint(f"started simulated board '{board.name}' at {sim.url}")
        with Device(sim.url, baud=board.baud, timeout=args.timeout) as dev:
            yield dev, sim


def _reported_precision(info) -> cfg.Precision | None:
    """The precision named in the device's INFO name (``q16-mt`` -> q16), if this host knows it."""
    return cfg.PRECISIONS.get(info.name.partition("-")[0])


def _precision(args, info=None) -> cfg.Precision:
    """The configuration ``--precision`` / ``--intersector`` select.

    Without ``--precision``: the connected device's own configuration (from its INFO, when
    ``info`` is given), else the configuration of ``--board``. Without ``--intersector``: the
    device's, else Moller-Trumbore.
    """
    isect = getattr(args, "intersector", None)
    if args.precision:
        return cfg.precision(args.precision, isect)
    if info is not None:
        names = {v: k for k, v in cfg.INTERSECTORS.items()}
        own = _reported_precision(info)
        if own is not None and (own.exp_w, own.man_w) == (info.exp_w, info.man_w):
            return own.with_intersector(isect or names.get(info.intersector, "mt"))
        for p in cfg.PRECISIONS.values():
            if (p.exp_w, p.man_w) == (info.exp_w, info.man_w):
                return p.with_intersector(isect or names.get(info.intersector, "mt"))
        raise CliError(f"device runs a {info.exp_w}-bit-exponent/{info.man_w}-bit-fraction "
                       f"format ({info.name}) this host does not know")
    return cfg.precision(cfg.board(getattr(args, "board", "sim")).precision, isect)


def _sim_precision(args) -> str:
    """Precision name for the Simulator: ``fp32`` for MT (the board's usual build), else
    ``fp32-watertight`` and so on (config.precision understands both)."""
    p = _precision(args)
    return p.name if p.intersector == "mt" else p.device_name


def _check_format(info, prec: cfg.Precision) -> None:
    if (info.exp_w, info.man_w) != (prec.exp_w, prec.man_w):
        raise CliError(f"device runs a {info.exp_w}-bit-exponent/{info.man_w}-bit-fraction format "
                       f"({info.name}), not {prec.name}; pass the matching --precision")
    own = _reported_precision(info)
    if prec.quantized != bool(own is not None and own.quantized):
        raise CliError(f"device runs {info.name}, not {prec.device_name} (quantized boxes "
                       f"{'off' if prec.quantized else 'on'} there); pass the matching --precision")
    if info.intersector != prec.intersector_id:
        names = {v: k for k, v in cfg.INTERSECTORS.items()}
        theirs = names.get(info.intersector, f"code {info.intersector}")
        raise CliError(f"device runs the {theirs} intersector ({info.name}), not "
                       f"{prec.intersector}; pass the matching --intersector")


def _trace_on(args, mesh, rays: np.ndarray, any_hit: bool, label: str):
    """Build the BVH, upload it, trace ``rays``; return (decoded results, report dict).

    Parameters
    ----------
    rays : (N, 8) float64

    Returns
    -------
    res : dict of (N,) arrays (see :func:`rtunit.golden.hits_from_words`)
    report : dict with ``rays``, ``build_s``, ``wall_s``, ``n_tris``, ``n_records`` and, on a
        device, ``stats`` (device counters of the trace), ``clock_hz``, ``trace_wall_s`` and
        ``sim`` (the simulator's own stats, when one was started).
    """
    from . import golden
    from .bvh import scene_words, validate_scene
    from .progress import Progress

    report = {"rays": len(rays)}
    t_wall = time.perf_counter()
    if args.golden:
        prec = _precision(args)
        fmt = prec.fmt
        mesh, rays = mesh.device_frame(rays, fmt.exp_w)
        recs = golden.rays_to_words(rays, fmt, any_hit=any_hit)
        _check_rays(args, recs, fmt)
        packed = scene_words(mesh, fmt, intersector=prec.intersector, quantized=prec.quantized)
        hits = golden.trace(packed.node_words, packed.tri_words, recs, fmt,
                            intersector=prec.intersector, quantized=prec.quantized)
    else:
        with open_device(args) as (dev, sim):
            info = dev.info()
            prec = _precision(args, info)
            fmt = prec.fmt
            mesh, rays = mesh.device_frame(rays, fmt.exp_w)
            recs = golden.rays_to_words(rays, fmt, any_hit=any_hit)
            _check_format(info, prec)
            _check_rays(args, recs, fmt)
            packed = scene_words(mesh, fmt, stack_depth=info.stack_depth,
                                 intersector=prec.intersector, quantized=prec.quantized)
            validate_scene(packed.node_words, packed.n_records, packed.n_tris)  # capacity: upload
            with Progress(len(packed.node_words) + len(packed.tri_words), "upload words") as bar:
                dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris,
                           progress=bar)
            dev.stats(clear=True)
            t0 = time.perf_counter()
            with Progress(len(recs), f"{label} rays") as bar:
                hits = dev.trace(recs, progress=bar)
            report["trace_wall_s"] = time.perf_counter() - t0
            report.update(stats=dev.stats(), clock_hz=info.clock_hz)
            if sim is not None:
                report["sim"] = sim.poll_stats()
    report["build_s"] = packed.build_seconds
    report["wall_s"] = time.perf_counter() - t_wall
    report["n_tris"] = packed.n_tris
    report["n_records"] = packed.n_records
    return golden.hits_from_words(hits, fmt), report


def _check_rays(args, recs, fmt) -> None:
    """Name the rays the device will answer INVALID in one line; ``--strict`` refuses them."""
    from .rays import describe_invalid, validate_rays

    bad = validate_rays(recs, fmt)
    if bad.any():
        if getattr(args, "strict", False):
            raise CliError(f"--strict: {describe_invalid(bad)}")
        _eprint(f"rtunit: warning: {describe_invalid(bad)}; they return misses flagged invalid")


def summary(res: dict, rep: dict) -> str:
    """One line describing a trace: counts, device cycles in board time, wall time."""
    n = rep["rays"]
    s = (f"{n} rays, {int(res['hit'].sum())} hits; {rep['n_tris']} triangles, "
         f"{rep['n_records']} node records (BVH {rep['build_s']:.2f} s); flags: "
         + ", ".join(f"{int(res[k].sum())} {k}" for k in ("invalid", "overflow", "budget")))
    st = rep.get("stats")
    if st and n:
        hz = rep["clock_hz"]
        board_s = st["cycles"] / hz if hz else float("nan")
        s += (f"; device: {st['busy_cycles'] / n:.0f} busy cycles/ray, "
              f"{st['node_visits'] / n:.1f} nodes + {st['tri_tests'] / n:.1f} triangle tests "
              f"per ray; board time {board_s:.3f} s at {hz / 1e6:g} MHz "
              f"({n / board_s if board_s > 0 else float('inf'):,.0f} rays/s incl. link), "
              f"wall {rep['trace_wall_s']:.1f} s")
    sim = rep.get("sim")
    if sim:
        s += f"; simulator {sim['cycles_per_second'] / 1e6:.2f} M cycles/s"
    return s


def _atomic_write(path: Path, write) -> None:
    """Call ``write(fileobj)`` on a temporary file next to ``path``, then rename it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def save_hits(path: Path, res: dict) -> None:
    """Write a trace result as .npz (hit, t, u, v, prim, nodes, tris, flags), atomically."""
    arrays = {k: res[k] for k in ("hit", "t", "u", "v", "prim", "nodes", "tris", "flags")}
    _atomic_write(Path(path), lambda fh: np.savez(fh, **arrays))


def _check_out(path: str, suffix: str) -> Path:
    p = Path(path)
    if p.suffix.lower() != suffix:
        raise CliError(f"--out {path}: expected a {suffix} file name")
    if p.is_dir():
        raise CliError(f"--out {path}: is a directory")
    return p


# ------------------------------------------------------------------------------------ commands


def cmd_sim(args) -> int:
    from .simulator import Simulator

    board = cfg.board(args.board)
    sim = Simulator(board=board, precision=_sim_precision(args), port=args.tcp_port,
                    max_seconds=args.max_seconds)
    with sim:
        print(sim.url, flush=True)
        _eprint(f"simulating board '{board.name}' ({board.clock_hz / 1e6:g} MHz, "
                f"{board.baud} baud = {board.clks_per_bit} clocks/bit, "
                f"{_precision(args).device_name}); "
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


def cmd_info(args) -> int:
    import dataclasses

    with open_device(args) as (dev, _sim):
        info = dev.info()
    for k, v in dataclasses.asdict(info).items():
        print(f"{k:16s} {v}")
    return 0


def load_rays(path: Path) -> np.ndarray:
    """Load and check an (N, 8) float32/float64 ray array; returns float64."""
    if not path.is_file():
        raise CliError(f"rays file not found: {path}")
    try:
        rays = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise CliError(f"cannot read rays from {path}: {msg}") from None
    if not isinstance(rays, np.ndarray):
        raise CliError(f"{path}: expected one .npy array, not an .npz archive")
    if rays.ndim != 2 or rays.shape[1] != 8 or rays.dtype not in (np.float32, np.float64):
        raise CliError(f"{path}: rays must be an (N, 8) float32/float64 array "
                       f"(ox oy oz dx dy dz tmin tmax), got shape {rays.shape} {rays.dtype}")
    if len(rays) == 0:
        raise CliError(f"{path}: no rays")
    return rays.astype(np.float64)


def cmd_trace(args) -> int:
    from .mesh import resolve_scene

    out = _check_out(args.out, ".npz")
    rays = load_rays(Path(args.rays))
    mesh = resolve_scene(args.mesh)
    res, rep = _trace_on(args, mesh, rays, args.any_hit, "trace")
    save_hits(out, res)
    _eprint(summary(res, rep))
    print(f"wrote {out}")
    return 0


def parse_size(s: str) -> tuple[int, int]:
    """``"WxH"`` -> (W, H), each 1..8192; CliError otherwise."""
    parts = s.lower().split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        w, h = (int(x) for x in parts)
    except ValueError:
        raise CliError(f"--size must look like 100x100, got {s!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise CliError(f"--size {s}: width and height must be 1..8192")
    return w, h


def cmd_render(args) -> int:
    from .camera import frame_mesh
    from .mesh import resolve_scene
    from .shade import normal_image, save_png

    w, h = parse_size(args.size)
    out = _check_out(args.out, ".png")
    mesh = resolve_scene(args.scene)
    rays = frame_mesh(mesh, aspect=w / h).rays(w, h)
    res, rep = _trace_on(args, mesh, rays, False, "render")
    img = normal_image(res["hit"], res["prim"], mesh, w, h)
    save_png(img, out)
    _eprint(summary(res, rep))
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


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rtunit", description=__doc__.split("\n")[0])
    p.add_argument("--version", action="version", version=f"rtunit {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)

    def device_opts(sp, golden=True):
        sp.add_argument("--port", help="device URL: /dev/ttyUSB1, socket://127.0.0.1:PORT; "
                                       "default: start a simulated board")
        sp.add_argument("--baud", type=int, default=3_000_000, help="baud rate for a serial port")
        sp.add_argument("--board", default="sim", choices=sorted(cfg.BOARDS),
                        help="board the automatic simulator models (default sim)")
        sp.add_argument("--precision", default=None, choices=sorted(cfg.PRECISIONS),
                        help="arithmetic configuration (default: the device's own, or for "
                             "an automatic simulator the board's)")
        sp.add_argument("--intersector", default=None, choices=list(cfg.INTERSECTORS),
                        help="ray/triangle test: mt (Moller-Trumbore) or watertight "
                             "(default: the device's, else mt)")
        sp.add_argument("--timeout", type=float, default=10.0,
                        help="seconds without an answer before giving up (default 10)")
        if golden:
            sp.add_argument("--golden", action="store_true",
                            help="run the bit-exact golden model instead of a device")

    sp = sub.add_parser("sim", help="start a simulated board; prints its URL first")
    sp.add_argument("--board", default="sim", choices=sorted(cfg.BOARDS))
    sp.add_argument("--precision", default=None, choices=sorted(cfg.PRECISIONS),
                    help="arithmetic configuration (default: the board's)")
    sp.add_argument("--intersector", default=None, choices=list(cfg.INTERSECTORS),
                    help="ray/triangle test the simulated board is built with (default mt)")
    sp.add_argument("--tcp-port", type=int, default=0, help="TCP port (default: any free one)")
    sp.add_argument("--max-seconds", type=float, default=None,
                    help="exit after this many wall seconds (default: run until Ctrl-C)")
    sp.set_defaults(func=cmd_sim)

    sp = sub.add_parser("info", help="print the device's INFO record")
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

    sp = sub.add_parser("render", help="render a normal-shaded image")
    sp.add_argument("scene", nargs="?", default="demo",
                    help="mesh file or built-in scene (default demo)")
    sp.add_argument("--size", default="100x100", help="WxH (default 100x100)")
    sp.add_argument("--out", required=True, help="output PNG")
    device_opts(sp)
    sp.set_defaults(func=cmd_render)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 error, 2 usage, 130 Ctrl-C)."""
    args = _parser().parse_args(argv)
    from .bvh import BVHError
    from .device import DeviceError
    from .mesh import MeshError
    from .simulator import SimulatorError

    try:
        return args.func(args)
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

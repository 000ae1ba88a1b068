"""``rtunit render`` for scenes with lights and materials, and ``--plan``.

The CLI calls :func:`render_command` for an effect scene (TOML, glTF, ``cornell``,
``ground``) or with ``--plan``; a plain mesh or classic built-in keeps the normal-shaded path.
The device comes in as an rtunit.api.Session opened by the callable the CLI passes
(``open_session(args)``): a board, a simulated board or the golden model, all traced the
same way (:class:`rtunit.renderer.tracers.SessionTracer`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from .. import config as cfg
from ..scenes import load_scene
from . import cost
from .passes import Renderer, plan, to_srgb8
from .tracers import EmbreeTracer, GoldenTracer, SessionTracer

#: --plan counts rays at no more than this many pixels and scales up
PLAN_MAX_PIXELS = 320 * 240
#: rays per pass the golden model traces to count node visits and triangle tests in --plan
PLAN_SAMPLE = 384


def _eprint(*a) -> None:
    print(*a, file=sys.stderr, flush=True)


def size_of(args, scene) -> tuple[int, int]:
    """``--size`` if given, else the scene's own size."""
    if getattr(args, "size", None):
        from ..cli import parse_size

        return parse_size(args.size)
    return scene.options.width, scene.options.height


class _Sampling:
    """Tracer wrapper keeping an evenly spaced sample of every pass's rays."""

    def __init__(self, inner, keep: int):
        self.inner, self.keep, self.kept = inner, keep, {}

    def trace(self, rays, any_hit, label=""):
        self.kept.setdefault(label, []).append(np.asarray(rays))
        return self.inner.trace(rays, any_hit, label)

    def sample(self, label) -> np.ndarray:
        r = np.concatenate(self.kept[label])
        step = max(1, len(r) // self.keep)
        return r[::step][:self.keep]


def plan_rows(scene, board: cfg.Board, width: int, height: int, prec: cfg.Precision):
    """Projected cost rows of ``scene``'s passes on ``board`` (see :func:`plan_table`).

    Returns
    -------
    rows : list of cost.CostRow
    (w, h) : the size the rays were counted at
    """
    k = min(1.0, (PLAN_MAX_PIXELS / (width * height)) ** 0.5)
    w, h = max(1, round(width * k)), max(1, round(height * k))
    tr = _Sampling(EmbreeTracer(scene.mesh), PLAN_SAMPLE)
    r = Renderer(scene, tr, prec.device_name, w, h)
    r.render()
    gold = GoldenTracer(scene.mesh, prec)
    counts = {}
    for name in r.records:
        res, _ = gold.trace(tr.sample(name), name in ("shadow", "ao"), name)
        counts[name] = (float(res["nodes"].mean()), float(res["tris"].mean()))
    rs = cost.rows(r.records.values(), board, scale=(width * height) / (w * h),
                   counts_from=counts)
    return rs, (w, h)


def plan_table(scene, board: cfg.Board, width: int, height: int,
               precision: str | None = None) -> str:
    """The passes ``scene`` calls for with estimated rays and projected board time.

    Traces nothing on a device: the plan runs with the Embree tracer on the host (at most
    PLAN_MAX_PIXELS pixels, scaled up) to count rays per pass, and the golden model traces
    PLAN_SAMPLE rays of each pass to count node visits and triangle tests per ray.
    """
    prec = cfg.precision(precision or board.precision)
    rs, (w, h) = plan_rows(scene, board, width, height, prec)
    title = (f"plan for {scene.name} at {width}x{height} on board {board.name} "
             f"({prec.device_name}, {board.clock_hz / 1e6:g} MHz, {board.baud:,} baud): "
             f"passes {', '.join(plan(scene))}\n(nothing traced on a device: rays counted by "
             f"the Embree reference at {w}x{h}, node/triangle counts from the golden model "
             f"on {PLAN_SAMPLE} rays per pass)")
    if scene.mesh.n_tris > board.tri_cap:
        title += (f"\nnote: {scene.mesh.n_tris:,} triangles do not fit {board.name}'s "
                  f"{board.tri_cap:,}-triangle scene memory (decimate the mesh to render there)")
    return cost.format_table(rs, width, height, title)


def check_counts(records) -> None:
    """Raise RuntimeError unless the device's STATS rays_in equals the rays sent, per pass."""
    for r in records:
        got = r.stats.get("rays_in")
        if got is not None and got != r.rays:
            raise RuntimeError(f"pass {r.name}: device STATS counted {got} rays, "
                               f"host sent {r.rays}")


def render_command(args, open_session) -> int:
    """Render (or with ``args.plan`` plan) ``args.scene``; prints the per-pass table.

    ``open_session(args)`` opens the device session the command's options select
    (rtunit.cli.open_session: a board, a simulated board or the golden model)."""
    from .shade import save_png

    scene = load_scene(args.scene)
    w, h = size_of(args, scene)
    if getattr(args, "plan", False):
        board = cfg.board(args.board)
        print(plan_table(scene, board, w, h, args.precision))
        return 0
    if not args.out or Path(args.out).suffix.lower() != ".png":
        raise ValueError(f"--out {args.out}: expected a .png file name")
    t0 = time.perf_counter()
    with open_session(args) as session:
        tracer = SessionTracer(session, scene.mesh)
        prec, info = session.precision, session.info
        r = Renderer(scene, tracer, prec.device_name, w, h)
        img = r.render()
    if session.golden:
        rs = cost.rows(r.records.values(), cfg.board(args.board))
        where = f"golden model ({prec.device_name}), board time projected for {args.board}"
    else:
        check_counts(r.records.values())
        rs = cost.rows(r.records.values(), cfg.board(args.board), clock_hz=info.clock_hz)
        where = f"device {info.name} at {info.clock_hz / 1e6:g} MHz"
    save_png(to_srgb8(img), args.out)
    print(cost.format_table(rs, w, h, f"{scene.name} {w}x{h} on {where}: "
                                      f"passes {', '.join(r.records)}"))
    _eprint(f"rendered in {time.perf_counter() - t0:.1f} s wall")
    print(f"wrote {args.out}")
    return 0


def fit_records(board: cfg.Board, scenes, width: int, height: int, log=print) -> list:
    """Render ``scenes`` on the simulated ``board`` and return every pass's PassRecord (their
    batches carry the device's STATS: what :func:`cost.fit` fits)."""
    from .. import api

    prec = cfg.precision(board.precision)
    recs = []
    with api.open(board=board.name, precision=prec.device_name, timeout=120) as session:
        for name in scenes:
            s = load_scene(name)
            r = Renderer(s, SessionTracer(session, s.mesh), prec.device_name, width, height)
            r.render()
            recs.extend(r.records.values())
            log(cost.format_table(cost.rows(r.records.values(), board,
                                            clock_hz=board.clock_hz), width, height, name))
    return recs


def main(argv=None) -> int:
    """``python -m rtunit.renderer.command --fit BOARD``: fit cost.CORE_MODEL on a simulated
    board from the STATS of every batch of the --scenes renders; ``--fit all`` fits every
    core (cost.FIT_BOARDS, cost.FIT_SCENES at cost.FIT_SIZE) and prints CORE_MODEL."""
    import argparse

    p = argparse.ArgumentParser(description="fit the busy-cycle model on a simulated board")
    p.add_argument("--fit", default="sim", help="board to simulate (default sim), or all")
    p.add_argument("--size", default="x".join(map(str, cost.FIT_SIZE)))
    p.add_argument("--scenes", default=",".join(cost.FIT_SCENES),
                   help="comma-separated scenes (they must fit the board)")
    a = p.parse_args(argv)
    w, h = (int(x) for x in a.size.split("x"))
    boards = cost.FIT_BOARDS if a.fit == "all" else {cost.model_key(cfg.board(a.fit)): a.fit}
    fitted = {}
    for key, name in boards.items():
        board = cfg.board(name)
        recs = fit_records(board, a.scenes.split(","), w, h)
        fitted[key] = cost.fit(recs)
        worst = cost.fit_error(recs, fitted[key])
        print(f"{key} ({name}): per_ray, per_node, per_tri = "
              f"{', '.join(f'{x:.2f}' for x in fitted[key])}; batches within "
              f"{100 * worst:.1f} % of the fit")
    print("CORE_MODEL = {\n" + "".join(f'    "{k}": ({", ".join(f"{x:.2f}" for x in v)}),\n'
                                       for k, v in fitted.items()) + "}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``rtunit render`` for scenes with lights and materials, and ``--plan``.

The CLI calls :func:`render_command` for an effect scene (TOML, glTF, ``cornell``,
``ground``) or with ``--plan``; a plain mesh or classic built-in keeps the normal-shaded path.
The device comes in as an rtunit.api.Session opened by the callable the CLI passes
(``open_session(args)``): a board, a simulated board or the golden model, all traced the
same way (:class:`rtunit.renderer.tracers.SessionTracer`).
"""

from __future__ import annotations

import time

from .. import config as cfg
from ..measure.plan import check_counts, plan_table
from ..renderer import cost
from ..renderer.passes import Renderer, to_srgb8
from ..renderer.tracers import SessionTracer
from ..scenes import load_scene
from .common import _eprint


def size_of(args, scene) -> tuple[int, int]:
    """``--size`` if given, else the scene's own size."""
    if getattr(args, "size", None):
        from .common import parse_size

        return parse_size(args.size)
    return scene.options.width, scene.options.height


def render_command(args, open_session) -> int:
    """Render (or with ``args.plan`` plan) ``args.scene``; prints the per-pass table.

    ``open_session(args)`` opens the device session the command's options select
    (rtunit.cli.open_session: a board, a simulated board or the golden model)."""
    from ..renderer.shade import save_png

    from ..files import OutputError, check_output

    plan_only = getattr(args, "plan", False)
    out = None
    if not plan_only:                       # the output is checked before any work
        if not args.out:
            raise ValueError("--out FILE.png is needed (the image to write), unless --plan")
        try:
            out = check_output(args.out, ".png")
        except OutputError as e:
            raise ValueError(f"--out {e}") from None
    scene = load_scene(args.scene)
    w, h = size_of(args, scene)
    if plan_only:
        board = cfg.board(args.board)
        print(plan_table(scene, board, w, h, args.precision))
        return 0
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
    save_png(to_srgb8(img), out)
    print(cost.format_table(rs, w, h, f"{scene.name} {w}x{h} on {where}: "
                                      f"passes {', '.join(r.records)}"))
    _eprint(f"rendered in {time.perf_counter() - t0:.1f} s wall")
    print(f"wrote {out}")
    return 0

"""``rtunit render`` for scenes with lights and materials, and ``--plan``.

The CLI calls :func:`render_command` for an effect scene (TOML, glTF, ``cornell``,
``ground``) or with ``--plan``; a plain mesh or classic built-in keeps the normal-shaded path.
The device comes in as an rtunit.api.Session opened by the callable the CLI passes
(``open_session(args)``): a board, a simulated board or the golden model, all traced the
same way (:class:`rtunit.renderer.tracers.SessionTracer`).

Where each pass runs: on the chip (``Session.frame``: the frame unit makes the camera and
shadow rays and sends pixels, docs/frame.md) when the device reports the frame unit and the
scene needs only what it supports (:func:`chip_blocker`: primary and shadow passes, point,
spot and directional lights, a size within ``[frame_caps]``); on the host as before
otherwise. ``--json`` prints the passes (``name``, ``where``, ``rays``, ``link_bytes``,
``board_s``), the total ``board_s`` and ``out`` as one JSON object on standard output (the
table then goes to standard error).
"""

from __future__ import annotations

import json
import math
import time

from .. import config as cfg
from .. import protocol as P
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


#: the passes the frame unit runs (docs/frame.md): the rest need the host
CHIP_PASSES = ("primary", "shadow")


def chip_blocker(scene, session, width: int, height: int) -> str | None:
    """Why ``scene`` cannot be rendered on ``session``'s frame unit (None: it can)."""
    from ..renderer.passes import plan

    if session.golden:
        on = ", ".join(n for n in cfg.board_names() if cfg.board(n).frame_unit)
        return f"the golden model plans host passes (boards with the frame unit: {on})"
    if not session.device.has_frame_unit():
        return f"device {session.info.name} has no frame unit"
    host = [p for p in plan(scene) if p not in CHIP_PASSES]
    if host:
        return f"passes {', '.join(host)} run on the host"
    kinds = sorted({li.kind for li in scene.lights} - set(P.LIGHT_KIND))
    if kinds:
        return f"{', '.join(kinds)} lights have no frame-unit program"
    caps = P.FRAME_CAPS
    if width > caps["max_width"] or height > caps["max_height"]:
        return f"{width}x{height} exceeds the frame unit's {caps['max_width']}x" \
               f"{caps['max_height']}"
    return None


def check_chip_counts(st: dict) -> None:
    """Raise RuntimeError unless a chip frame's counters agree with what was asked: FSTATS
    made one primary ray per pixel and sample and sent every pixel, and STATS counted no ray
    from the link (``Session.frame``'s ``link_rays``)."""
    f, want = st["fstats"], st["width"] * st["height"] * st["spp"]
    if f["primary_rays"] != want:
        raise RuntimeError(f"the frame unit counted {f['primary_rays']} primary rays, "
                           f"expected {want} ({st['width']}x{st['height']}, {st['spp']} spp)")
    if f["pixels_out"] < st["width"] * st["height"]:
        raise RuntimeError(f"the frame unit sent {f['pixels_out']} pixels of "
                           f"{st['width'] * st['height']}")
    if st.get("link_rays"):
        raise RuntimeError(f"device STATS counted {st['link_rays']} rays from the link "
                           f"during a frame made on the chip")


def host_link_bytes(rays: int) -> int:
    """Bytes a host pass of ``rays`` rays moves over the link both ways: the RAYS and HITS
    records and their frames' header and CRC (full frames)."""
    over = P.HEADER_BYTES + P.CRC_BYTES
    return int(rays * (P.RAY_DTYPE.itemsize + P.HIT_DTYPE.itemsize)
               + over * (math.ceil(rays / P.RAYS_PER_FRAME) + math.ceil(rays / P.HITS_PER_FRAME)))


def host_passes(rs) -> list[dict]:
    """The JSON passes of cost rows (host passes)."""
    return [{"name": r.name, "where": "host", "rays": int(r.rays),
             "link_bytes": host_link_bytes(r.rays), "board_s": float(r.board_s)} for r in rs]


def chip_passes(st: dict) -> list[dict]:
    """The JSON passes of a frame rendered on the chip (Session.frame's stats): primary and
    shadow rays as FSTATS counted them; the link bytes (FRAME, LINE frames, acknowledgements)
    with the primary pass; the frame's board time split between them by rays."""
    f = st["fstats"]
    rays = {"primary": f["primary_rays"], "shadow": f["shadow_rays"]}
    total = st["board_s"] or 0.0
    n = sum(rays.values()) or 1
    return [{"name": k, "where": "chip", "rays": int(v),
             "link_bytes": int(st["link_bytes"]) if k == "primary" else 0,
             "board_s": total * v / n} for k, v in rays.items() if k == "primary" or v]


def passes_json(passes: list[dict], out) -> str:
    """The ``--json`` object: ``passes``, the total ``board_s`` and ``out``."""
    return json.dumps({"passes": passes, "board_s": sum(p["board_s"] for p in passes),
                       "out": None if out is None else str(out)})


def where_table(passes: list[dict], width: int, height: int, title: str) -> str:
    """The per-pass table of a render: pass, where, rays, rays/px, link bytes, board s."""
    head = ["pass", "where", "rays", "rays/px", "link bytes", "board s"]
    px = width * height
    body = [[p["name"], p["where"], f"{p['rays']:,}", f"{p['rays'] / px:.2f}",
             f"{p['link_bytes']:,}", f"{p['board_s']:.3f}"] for p in passes]
    body.append(["total", "", f"{sum(p['rays'] for p in passes):,}",
                 f"{sum(p['rays'] for p in passes) / px:.2f}",
                 f"{sum(p['link_bytes'] for p in passes):,}",
                 f"{sum(p['board_s'] for p in passes):.3f}"])
    wid = [max(len(r[i]) for r in [head] + body) for i in range(len(head))]
    lines = [title] + ["  ".join(c.rjust(wid[i]) if i > 1 else c.ljust(wid[i])
                                 for i, c in enumerate(r)).rstrip() for r in [head] + body]
    return "\n".join(lines)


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
    as_json = getattr(args, "json", False)
    say = _eprint if as_json else print          # --json: stdout holds the JSON object only
    scene = load_scene(args.scene)
    w, h = size_of(args, scene)
    if plan_only:
        from ..measure.plan import plan_rows

        board = cfg.board(args.board)
        if as_json:
            rs, _ = plan_rows(scene, board, w, h, cfg.precision(args.precision
                                                                 or board.precision))
            print(passes_json(host_passes(rs), None))
        else:
            print(plan_table(scene, board, w, h, args.precision))
        return 0
    t0 = time.perf_counter()
    with open_session(args) as session:
        prec, info = session.precision, session.info
        why = chip_blocker(scene, session, w, h)
        if why is None:
            img8, st = session.frame(scene, (w, h))
            check_chip_counts(st)
        else:
            tracer = SessionTracer(session, scene.mesh)
            r = Renderer(scene, tracer, prec.device_name, w, h)
            img = r.render()
    if why is None:
        passes = chip_passes(st)
        save_png(img8, out)
        say(where_table(passes, w, h, f"{scene.name} {w}x{h} on the frame unit of device "
                                      f"{info.name} at {info.clock_hz / 1e6:g} MHz: passes "
                                      f"{', '.join(p['name'] for p in passes)} on the chip"))
    else:
        if session.golden:
            rs = cost.rows(r.records.values(), cfg.board(args.board))
            where = f"golden model ({prec.device_name}), board time projected for {args.board}"
        else:
            check_counts(r.records.values())
            rs = cost.rows(r.records.values(), cfg.board(args.board), clock_hz=info.clock_hz)
            where = f"device {info.name} at {info.clock_hz / 1e6:g} MHz"
        passes = host_passes(rs)
        save_png(to_srgb8(img), out)
        say(cost.format_table(rs, w, h, f"{scene.name} {w}x{h} on {where}: "
                                        f"passes {', '.join(r.records)} on the host ({why})"))
    _eprint(f"rendered in {time.perf_counter() - t0:.1f} s wall")
    say(f"wrote {out}")
    if as_json:
        print(passes_json(passes, out))
    return 0

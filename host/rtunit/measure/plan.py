"""What a scene's passes would cost on a board, traced on nothing but this host (``rtunit
render --plan``): rays counted per pass by the Embree reference at a small size, node visits and
triangle tests per ray by the golden model, projected to the board by rtunit.renderer.cost.
"""

from __future__ import annotations

import numpy as np

from .. import config as cfg
from ..api import GoldenTracer
from ..renderer import cost
from ..renderer.passes import Renderer, plan
from ..renderer.tracers import EmbreeTracer

#: --plan counts rays at no more than this many pixels and scales up
PLAN_MAX_PIXELS = 320 * 240
#: rays per pass the golden model traces to count node visits and triangle tests in --plan
PLAN_SAMPLE = 384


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
    """Raise RuntimeError unless the device's STATS rays_in counts every ray of each pass
    at least once and at most as often as the host sent it: ``rays`` <= rays_in <=
    ``rays_sent`` (resends of damaged or overdue RAYS frames included; without a
    ``rays_sent`` figure, rays_in == rays)."""
    for r in records:
        got = r.stats.get("rays_in")
        if got is None:
            continue
        sent = r.stats.get("rays_sent", r.rays)
        if not r.rays <= got <= max(sent, r.rays):
            resent = f" ({sent - r.rays:,} of them sent again)" if sent > r.rays else ""
            raise RuntimeError(f"pass {r.name}: device STATS counted {got:,} rays, host "
                               f"sent {r.rays:,}{resent}")

"""What each pass costs in board time: the per-pass table and the projection to boards.

Measured (a device render): a pass's board time is the device's STATS ``cycles`` over the
batches of the pass divided by its clock: the board's own time from the first ray received to
the last hit sent, link and core together. ``busy_cycles`` is the part the core worked.

Projected (``--plan``, the golden model, other boards): the core time is the estimated busy
cycles over the clock, the link time is rays over the UART's rays/s
(rtunit.config.link_rays_per_second: 37-byte rays up, 25-byte hits down, 8N1); the
device overlaps the two (credits keep rays queued while the core works), so the board time
is the larger of them and the table says which one bounds it.

Busy cycles are estimated from the golden model's node visits and triangle tests per ray
(bit-exact with the device's counters) with the linear model :data:`CORE_MODEL`, fitted by
least squares to the STATS of the simulated boards (``python -m rtunit.measure.costfit``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import config as cfg
from ..config import link_rays_per_second

#: busy cycles per ray ~= per_ray + per_node * node visits + per_tri * triangle tests, by the
#: core's configuration (:func:`model_key`): "fp32" the sequential core with its scene in
#: block RAM (sim, ULX3S -ebr boards), "icebreaker" the sequential core with rt_tri's register
#: file in block RAM (TRI_RF=1), "sdram" the sequential core on the SDRAM scene memory behind
#: its caches (q16 nodes, indexed triangles: ULX3S SDRAM boards), "mt" the many-rays core
#: rt_core_mt. Fitted by least squares to the STATS of every batch of simulated renders,
#: each core on its board of FIT_BOARDS, FIT_SCENES at FIT_SIZE:
#: ``python -m rtunit.measure.costfit --fit all`` prints this table. rt_core_mt's busy
#: cycles are those with a ray in flight; fed over the UART it holds about one ray at a
#: time, so they follow its latency, not its saturated rate (``rtunit bench``).
CORE_MODEL: dict[str, tuple[float, float, float]] = {
    "fp32": (83.89, 23.82, 64.03),
    "icebreaker": (27.11, 24.47, 48.92),
    "sdram": (98.66, 30.00, 80.24),
    "mt": (78.91, 0.46, 2.26),
}

#: the board each CORE_MODEL entry is fitted on, and the renders it is fitted to
FIT_BOARDS = {"fp32": "sim", "icebreaker": "icebreaker", "sdram": "ulx3s-85f",
              "mt": "ulx3s-85f-ebr"}
FIT_SCENES = ("cornell",)
FIT_SIZE = (32, 24)


def model_key(board: cfg.Board) -> str:
    """The CORE_MODEL entry of ``board``'s core."""
    if board.core == "mt":
        return "mt"
    if board.tri_rf:
        return "icebreaker"
    return "sdram" if board.mem_style == 2 else "fp32"


def core_model(board: cfg.Board) -> tuple[float, float, float]:
    """The busy-cycle model of ``board``'s core."""
    return CORE_MODEL[model_key(board)]


def estimate_busy(board: cfg.Board, rays: int, node_visits: float, tri_tests: float) -> float:
    """Estimated busy cycles of ``rays`` rays doing ``node_visits`` and ``tri_tests`` in all."""
    a, b, c = core_model(board)
    return a * rays + b * node_visits + c * tri_tests


@dataclass
class CostRow:
    """One pass in the table (rays_in is the device's own count; None when not measured)."""

    name: str
    rays: int
    rays_in: int | None
    node_visits: float
    tri_tests: float
    busy_cycles: float
    link_s: float
    core_s: float
    board_s: float
    measured: bool

    @property
    def bound(self) -> str:
        return "link" if self.link_s >= self.core_s else "core"


def rows(records, board: cfg.Board, clock_hz: float | None = None, scale: float = 1.0,
         counts_from=None) -> list[CostRow]:
    """Cost rows from a Renderer's PassRecords.

    Parameters
    ----------
    records : iterable of rtunit.renderer.passes.PassRecord
    board : rtunit.config.Board, the board the times are for
    clock_hz : float, optional, the clock of the device that measured ``cycles`` (measured
        board time is used when the records carry STATS ``cycles`` and this is given)
    scale : float, multiplies the ray counts (a plan made at a smaller size)
    counts_from : dict name -> (node visits per ray, tri tests per ray), optional; overrides
        the records' counters (a plan's golden-model sample)
    """
    out = []
    lrate = link_rays_per_second(board)
    for r in records:
        n = int(round(r.rays * scale))
        st = r.stats
        if counts_from and r.name in counts_from:
            nv, tt = (x * n for x in counts_from[r.name])
        else:
            nv, tt = st.get("node_visits", 0) * scale, st.get("tri_tests", 0) * scale
        measured = clock_hz is not None and "cycles" in st
        busy = st["busy_cycles"] if measured else estimate_busy(board, n, nv, tt)
        link_s = n / lrate
        core_s = busy / (clock_hz if measured else board.clock_hz)
        board_s = st["cycles"] / clock_hz if measured else max(link_s, core_s)
        out.append(CostRow(r.name, n, st.get("rays_in") if measured else None, nv, tt, busy,
                           link_s, core_s, board_s, measured))
    return out


def format_table(rs: list[CostRow], width: int, height: int, title: str) -> str:
    """The per-pass table: rays, rays/pixel, busy cycles, link, core and board time, share.

    Each column is as wide as its widest cell, with at least two spaces between columns, so
    figures of any size (an 8192x8192 plan) stay apart."""
    total = sum(r.board_s for r in rs) or float("nan")
    px = width * height
    head = ["pass", "rays", "rays/px", "STATS rays_in", "busy cycles", "link s", "core s",
            "board s", "share", "bound"]
    body = [[r.name, f"{r.rays:,}", f"{r.rays / px:.2f}",
             "" if r.rays_in is None else f"{r.rays_in:,}", f"{r.busy_cycles:,.0f}",
             f"{r.link_s:.3f}", f"{r.core_s:.3f}", f"{r.board_s:.3f}",
             f"{r.board_s / total:.1%}", r.bound] for r in rs]
    n = sum(r.rays for r in rs)
    body.append(["total", f"{n:,}", f"{n / px:.2f}", "",
                 f"{sum(r.busy_cycles for r in rs):,.0f}", f"{sum(r.link_s for r in rs):.3f}",
                 f"{sum(r.core_s for r in rs):.3f}", f"{total:.3f}", f"{1:.0%}", ""])
    wide = [max(len(row[k]) for row in [head] + body) for k in range(len(head))]

    def line(cells) -> str:
        first = f"{cells[0]:<{wide[0]}}"
        rest = "".join(f"  {c:>{w}}" for c, w in zip(cells[1:-1], wide[1:-1]))
        return f"{first}{rest}  {cells[-1]}".rstrip()

    lines = [title, line(head), *(line(row) for row in body)]
    kind = "measured (device STATS cycles / clock)" if rs and rs[0].measured else \
        "projected: max(link, core); core from the golden model's node/triangle counts"
    lines.append(f"board time {kind}")
    return "\n".join(lines)


def _batches(records) -> tuple[np.ndarray, np.ndarray]:
    st = [s for r in records for _, s in r.batches if s.get("rays_in")]
    a = np.array([[s["rays_in"], s["node_visits"], s["tri_tests"]] for s in st], dtype=np.float64)
    return a, np.array([s["busy_cycles"] for s in st], dtype=np.float64)


def fit(records) -> tuple[float, float, float]:
    """Least-squares (per_ray, per_node, per_tri) over the batches of measured PassRecords."""
    a, b = _batches(records)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    return tuple(float(x) for x in sol)


def fit_error(records, model) -> float:
    """The largest |estimated / measured - 1| of busy cycles over the records' batches."""
    a, b = _batches(records)
    return float(np.max(np.abs(a @ np.asarray(model, np.float64) / b - 1.0)))

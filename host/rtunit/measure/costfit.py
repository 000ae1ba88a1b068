"""The busy-cycle model's fit (:data:`rtunit.renderer.cost.CORE_MODEL`), reproducible.

``python -m rtunit.measure.costfit --fit all`` renders cost.FIT_SCENES at cost.FIT_SIZE on each
core's simulated board (cost.FIT_BOARDS), fits per_ray, per_node, per_tri by least squares to
the STATS of every batch (:func:`rtunit.renderer.cost.fit`) and prints the CORE_MODEL table;
``--fit BOARD`` fits one board's core. tests/host/test_effects.py keeps the projection of a
held-out render within 15 % of the simulated device's STATS.
"""

from __future__ import annotations

from .. import api
from .. import config as cfg
from ..renderer import cost
from ..renderer.passes import Renderer
from ..renderer.tracers import SessionTracer
from ..scenes import load_scene


def fit_records(board: cfg.Board, scenes, width: int, height: int, log=print) -> list:
    """Render ``scenes`` on the simulated ``board`` and return every pass's PassRecord (their
    batches carry the device's STATS: what :func:`cost.fit` fits)."""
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
    """``python -m rtunit.measure.costfit --fit BOARD|all [--size WxH] [--scenes A,B]``."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m rtunit.measure.costfit",
                                description="fit the busy-cycle model on simulated boards")
    p.add_argument("--fit", default="all", help="board to simulate, or all (default)")
    p.add_argument("--size", default="x".join(map(str, cost.FIT_SIZE)))
    p.add_argument("--scenes", default=",".join(cost.FIT_SCENES),
                   help="comma-separated scenes (they must fit the board)")
    a = p.parse_args(argv)
    w, h = (int(x) for x in a.size.split("x"))
    boards = cost.FIT_BOARDS if a.fit == "all" else {cost.model_key(cfg.board(a.fit)): a.fit}
    fitted = {}
    for key, name in boards.items():
        recs = fit_records(cfg.board(name), a.scenes.split(","), w, h)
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

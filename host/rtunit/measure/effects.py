"""The figures of docs/effects.md: PSNR against the reference and the per-effect cost table.

``python -m rtunit.measure.effects [--measure]`` prints the markdown tables:

- PSNR of the golden model's images (bit-exact with the device; ``--measure`` also renders
  on the simulated board and checks it equals the golden image) against the float64
  reference (tracers.ReferenceTracer: hits chosen in float64), per built-in effect scene and precision;
- cornell at 320x240 with and without each effect on the ``sim`` board, the ULX3S-85F and the
  iCEBreaker: rays per pixel and projected board time (cost.CORE_MODEL fitted on measured
  STATS plus the UART model); with ``--measure`` one measured sim render next to its
  projection.
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

from .. import config as cfg
from ..scenes import load_scene
from ..renderer.shade import psnr
from .plan import plan_rows
from ..renderer.passes import Renderer, to_srgb8
from ..api import GoldenTracer
from ..renderer.tracers import ReferenceTracer


def variants() -> list[tuple[str, object]]:
    """(label, Scene) pairs: cornell with effects added one by one."""
    def cornell(samples=4, mirror=True, glass=True, lights=True, **opts):
        s = load_scene(f"cornell:{samples}")
        s = copy.deepcopy(s)
        for m in s.materials:
            if (m.kind == "mirror" and not mirror) or (m.kind == "glass" and not glass):
                m.metallic, m.transmission = 0.0, 0.0
        if not lights:
            s.lights = []
        for k, v in opts.items():
            setattr(s.options, k, v)
        return s
    return [
        ("primary only (no light, no mirror, no glass)", cornell(lights=False, mirror=False,
                                                                 glass=False)),
        ("+ hard shadows (area light, 1 sample)", cornell(1, mirror=False, glass=False)),
        ("+ soft shadows (area light, 4 samples)", cornell(4, mirror=False, glass=False)),
        ("+ soft shadows (area light, 16 samples)", cornell(16, mirror=False, glass=False)),
        ("+ mirror sphere (4 samples)", cornell(4, glass=False)),
        ("+ glass sphere = `cornell`", cornell(4)),
        ("`cornell` + AO (4 samples)", cornell(4, ao_samples=4)),
        ("`cornell` + indirect (spp 4, depth 2)", cornell(4, indirect=True, spp=4, max_depth=2)),
    ]


def cost_table(width=320, height=240, boards=("sim", "ulx3s-85f", "icebreaker")) -> str:
    lines = ["| cornell variant | passes | rays/pixel | " + " | ".join(
        f"{b} board s (bound)" for b in boards) + " |",
        "| --- | --- | --- | " + " | ".join("---" for _ in boards) + " |"]
    for label, s in variants():
        cells, names, rpp = [], "", 0.0
        for b in boards:
            board = cfg.board(b)
            rs, _ = plan_rows(s, board, width, height, cfg.precision(board.precision))
            tot = sum(r.board_s for r in rs)
            link = sum(r.link_s for r in rs)
            core = sum(r.core_s for r in rs)
            bound = "link" if link >= core else "core"
            cells.append(f"{tot:.1f} ({bound}; link {link:.1f}, core {core:.1f})")
            names = ", ".join(r.name for r in rs)
            rpp = sum(r.rays for r in rs) / (width * height)
        lines.append(f"| {label} | {names} | {rpp:.2f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def psnr_table(width=64, height=48, precisions=("fp32", "fp24", "fp20", "fp16")) -> str:
    lines = ["| scene | " + " | ".join(f"{p} dB" for p in precisions) + " |",
             "| --- | " + " | ".join("---" for _ in precisions) + " |"]
    for name in ("cornell", "ground", "ground:mirror"):
        s = load_scene(name)
        ref = to_srgb8(Renderer(s, ReferenceTracer(s.mesh), "fp32", width, height).render())
        cells = []
        for p in precisions:
            prec = cfg.precision(p)
            img = to_srgb8(Renderer(s, GoldenTracer(s.mesh, prec), prec.device_name,
                                    width, height).render())
            db = psnr(img, ref)
            diff = int((img != ref).any(axis=2).sum())
            cells.append(f"{db:.1f} ({diff} px differ)" if np.isfinite(db) else "inf (identical)")
        lines.append(f"| {name} ({s.mesh.n_tris:,} tris) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def measured_vs_projected(width=48, height=36) -> str:
    """Render cornell on the simulated sim board; compare with the projection and golden."""
    from .. import api
    from ..renderer import cost
    from ..renderer.tracers import SessionTracer

    board = cfg.board("sim")
    prec = cfg.precision(board.precision)
    s = load_scene("cornell")
    with api.open(board=board.name, precision=prec.device_name, timeout=60) as session:
        r = Renderer(s, SessionTracer(session, s.mesh), prec.device_name, width, height)
        img = to_srgb8(r.render())
    gold = to_srgb8(Renderer(s, GoldenTracer(s.mesh, prec), prec.device_name, width,
                             height).render())
    ref = to_srgb8(Renderer(s, ReferenceTracer(s.mesh), "fp32", width, height).render())
    meas = cost.rows(r.records.values(), board, clock_hz=board.clock_hz)
    proj, _ = plan_rows(s, board, width, height, prec)
    out = [f"cornell {width}x{height} on the simulated `sim` board: device image "
           f"{'equals' if np.array_equal(img, gold) else 'DIFFERS FROM'} the golden image; "
           f"PSNR against the reference {psnr(img, ref):.1f} dB", "",
           "| pass | rays (STATS rays_in) | busy cycles measured | projected | board s measured "
           "| projected |", "| --- | --- | --- | --- | --- | --- |"]
    for m, p in zip(meas, proj):
        out.append(f"| {m.name} | {m.rays:,} ({m.rays_in:,}) | {m.busy_cycles:,.0f} | "
                   f"{p.busy_cycles:,.0f} | {m.board_s:.3f} | {p.board_s:.3f} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--measure", action="store_true", help="also render on the simulator")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    print("## PSNR against the float64 reference (64x48)\n")
    print(psnr_table())
    print("\n## Cost per effect, 320x240\n")
    print(cost_table())
    if a.measure:
        print("\n## Measured against projected\n")
        print(measured_vs_projected())
    print(f"\n(generated in {time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""What accuracy costs in time: every arithmetic configuration measured on the same rays.

``python -m rtunit.measure.accuracy`` (``make report``) runs, for every named precision and intersector:

1. **Accuracy** on the bunny (or, without the shared test data, the generated ``demo`` scene):
   100x100 primary rays and random rays through the bit-exact golden model (the RTL is tested
   bit for bit against it, so this is what the device returns), against
   :func:`rtunit.renderer.reference.mesh_f64`, every ray against every face in float64 on the mesh's own
   geometry. Metrics: hit/miss disagreement rate, wrong-primitive rate (among rays both call a
   hit), relative t error (median, 99th percentile), PSNR of the normal image, and misses on a
   shared-edge grid (rays aimed at interior edges and vertices of the built-in ``grid`` scene:
   each meets the inside of the covered square, so a miss is a crack; even float64
   Moller-Trumbore misses a few).
2. **Time**: the same primary and random rays through the simulated board built for that
   configuration (cycles per ray from the device's busy-cycle counter).
3. **Boards**: LUT/DSP/BRAM/Fmax from the board builds (``make bitstream``; the report reads their
   ``build/boards/*/report.json`` when present) and projected rays/s = clock / cycles per ray.

It writes a Markdown table (``docs/accuracy.md``) and a scatter plot PNG (PSNR against projected
rays/s, one point per configuration and board). ``--quick`` shrinks every ray set and uses a
small scene so CI can check all configurations end to end in a few minutes.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from ..scenes import camera
from .. import config as cfg
from ..model import golden
from ..scenes import mesh as meshmod
from ..model.bvh import scene_words
from ..renderer.reference import mesh_f64
from ..renderer.shade import normal_image, psnr

ROOT = Path(__file__).resolve().parents[3]
BUNNY = ROOT.parent / "shared" / "scenes" / "bunny.ply"
BOARD_BUILD = ROOT / "build" / "boards"
REPORT_BOARDS = ("icebreaker", "ulx3s-85f")


# ------------------------------------------------------------------------------- ray sets
@dataclasses.dataclass
class Workload:
    """The scene and the ray sets every configuration is measured on."""

    name: str
    mesh: object
    size: tuple[int, int]
    primary: np.ndarray          # (W*H, 8) float64
    random: np.ndarray           # (N, 8) float64
    grid: object                 # the shared-edge grid mesh
    grid_rays: np.ndarray        # (G, 8) float64, all aimed at interior edges/vertices
    ref_primary: dict = None
    ref_random: dict = None
    ref_grid: dict = None


def grid_edge_rays(grid, n: int, seed: int) -> np.ndarray:
    """Rays from random points above the ``grid`` scene aimed exactly at interior shared edges
    (random points along them) and at interior vertices.

    Only edges shared by two faces and vertices off the grid's border are targets, so every
    ray meets the inside of the covered square: a miss is a crack between triangles.

    Returns
    -------
    (n, 8) float64
    """
    rng = np.random.default_rng(seed)
    v = np.asarray(grid.vertices, dtype=np.float64)
    f = np.asarray(grid.faces)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e.sort(axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    border = np.zeros(len(v), dtype=bool)
    border[uniq[count == 1].ravel()] = True
    shared = uniq[(count == 2) & ~border[uniq[:, 0]] & ~border[uniq[:, 1]]]
    k = rng.integers(0, len(shared), n)
    s = rng.uniform(0.001, 0.999, n)
    s[: n // 4] = 0.0                                  # a quarter through (interior) vertices
    target = v[shared[k, 0]] * (1 - s[:, None]) + v[shared[k, 1]] * s[:, None]
    lo, hi = v.min(0), v.max(0)
    ext = float((hi - lo).max())
    o = target + np.stack([rng.uniform(-0.5, 0.5, n) * ext, rng.uniform(0.3, 1.0, n) * ext,
                           rng.uniform(-0.5, 0.5, n) * ext], axis=1)
    d = target - o
    return np.concatenate([o, d, np.zeros((n, 1)), np.full((n, 1), np.inf)], axis=1)


def make_workload(quick: bool, progress=print) -> Workload:
    """The scene (bunny if present, else demo), its ray sets and their float64 references."""
    if quick:
        name, m = "sphere:2", meshmod.builtin("sphere", 2)
        size, n_random, n_grid = (16, 16), 256, 256
    elif BUNNY.exists():
        name, m = "bunny", meshmod.load_mesh(BUNNY)
        size, n_random, n_grid = (100, 100), 5000, 4000
    else:
        name, m = "demo", meshmod.builtin("demo")
        size, n_random, n_grid = (100, 100), 5000, 4000
    w, h = size
    primary = camera.frame_mesh(m, aspect=w / h).rays(w, h)
    random = camera.random_rays(m, n_random, seed=4242)
    grid = meshmod.builtin("grid", 8 if quick else 32)
    wl = Workload(name, m, size, primary, random, grid, grid_edge_rays(grid, n_grid, seed=7))
    t0 = time.perf_counter()
    wl.ref_primary = mesh_f64(m, primary)
    wl.ref_random = mesh_f64(m, random)
    wl.ref_grid = mesh_f64(grid, wl.grid_rays)
    progress(f"float64 references for {name} ({m.n_tris} triangles, "
             f"{len(primary) + len(random)} rays) in {time.perf_counter() - t0:.1f} s")
    return wl


# ------------------------------------------------------------------------------- accuracy
def golden_trace(mesh, rays: np.ndarray, prec: cfg.Precision, intersector: str) -> dict:
    """Trace ``rays`` (N, 8) with the bit-exact model of a configuration; decoded results."""
    fmt = prec.fmt
    mesh, rays = mesh.device_frame(rays, fmt.exp_w, fmt.man_w)
    packed = scene_words(mesh, fmt, intersector=intersector, quantized=prec.quantized)
    recs = golden.rays_to_words(rays, fmt)
    hits = golden.trace(packed.node_words, packed.tri_words, recs, fmt, intersector=intersector,
                        quantized=prec.quantized)
    return golden.hits_from_words(hits, fmt)


def accuracy(wl: Workload, prec: cfg.Precision, intersector: str) -> dict:
    """Accuracy metrics of one configuration against the float64 references."""
    out = {}
    res_p = golden_trace(wl.mesh, wl.primary, prec, intersector)
    res_r = golden_trace(wl.mesh, wl.random, prec, intersector)
    res_g = golden_trace(wl.grid, wl.grid_rays, prec, intersector)
    dev_hit = np.concatenate([res_p["hit"], res_r["hit"]])
    ref_hit = np.concatenate([wl.ref_primary["hit"], wl.ref_random["hit"]])
    dev_prim = np.concatenate([res_p["prim"], res_r["prim"]])
    ref_prim = np.concatenate([wl.ref_primary["prim"], wl.ref_random["prim"]])
    dev_t = np.concatenate([res_p["t"], res_r["t"]]).astype(np.float64)
    ref_t = np.concatenate([wl.ref_primary["t"], wl.ref_random["t"]])
    both = dev_hit & ref_hit
    out["hit_disagree"] = float(np.mean(dev_hit != ref_hit))
    out["wrong_prim"] = float(np.mean(dev_prim[both] != ref_prim[both])) if both.any() else 0.0
    rel = np.abs(dev_t[both] - ref_t[both]) / np.maximum(np.abs(ref_t[both]), 1e-300)
    out["t_rel_median"] = float(np.median(rel)) if rel.size else 0.0
    out["t_rel_p99"] = float(np.percentile(rel, 99)) if rel.size else 0.0
    w, h = wl.size
    img = normal_image(res_p["hit"], res_p["prim"], wl.mesh, w, h)
    ref_img = normal_image(wl.ref_primary["hit"], wl.ref_primary["prim"], wl.mesh, w, h)
    out["psnr_db"] = psnr(img, ref_img)
    # every grid ray meets the inside of the covered square: each miss is a crack
    out["grid_rays"] = len(wl.grid_rays)
    out["grid_misses"] = int((~res_g["hit"]).sum())
    out["image"] = img
    return out


# ------------------------------------------------------------------------------- cycles
def cycles(wl: Workload, prec: cfg.Precision, intersector: str, n_rays: int,
           tri_rf: int = 0) -> dict:
    """Busy cycles per ray on the simulated board for primary and random rays.

    Uses ``n_rays`` of each set (evenly strided, so the primary subset still covers the image).
    ``tri_rf`` selects rt_tri's register file as a board does (``Board.tri_rf``; the only board
    parameter that changes the core's cycle count).
    """
    import dataclasses

    from .. import api
    from ..link.golden import golden_answers

    board = dataclasses.replace(cfg.board("sim"), tri_rf=tri_rf)
    # "fp20-watertight" selects the intersector too; plain "fp20" is Moller-Trumbore
    device_name = prec.name if intersector == "mt" else f"{prec.name}-{intersector}"
    fmt = prec.fmt
    out = {}
    # the session checks the device's INFO against the configuration; the rays go in as
    # records (the cycle figure is the device's, the check against golden_answers word by word)
    with api.open(board=board, precision=device_name, timeout=30.0) as s:
        dev, info = s.device, s.info
        m, _ = wl.mesh.device_frame(wl.primary[:1], fmt.exp_w, fmt.man_w)
        packed = scene_words(m, fmt, stack_depth=info.stack_depth, intersector=intersector,
                             quantized=prec.quantized)
        dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        for key, rays in (("primary", wl.primary), ("random", wl.random)):
            sub = rays[:: max(1, len(rays) // n_rays)][:n_rays]
            _, sub = wl.mesh.device_frame(sub, fmt.exp_w, fmt.man_w)
            recs = golden.rays_to_words(sub, fmt)
            dev.stats(clear=True)
            got = dev.trace(recs)
            st = dev.stats()
            out[f"cycles_{key}"] = st["busy_cycles"] / len(sub)
            # The device must be the golden model, bit for bit, or no figure is reported.
            want = golden_answers(board, device_name, packed, recs)
            for name in want.dtype.names:
                bad = np.flatnonzero(got[name] != want[name])
                if bad.size:
                    raise RuntimeError(f"{prec.name}-{intersector}: the simulated device and "
                                       f"the golden model differ in {name} on {bad.size} of "
                                       f"{len(recs)} {key} rays")
        simstats = s.simulator.poll_stats()
    out["sim_cycles_per_s"] = simstats.get("cycles_per_second") if simstats else None
    return out


# ------------------------------------------------------------------------------- boards
_LUT_KEYS = ("TRELLIS_COMB", "ICESTORM_LC")
_DSP_KEYS = ("MULT18X18D", "ICESTORM_DSP")
_BRAM_KEYS = ("DP16KD", "ICESTORM_RAM")


def board_results(board: str, prec: cfg.Precision, intersector: str) -> dict | None:
    """The board build's figures for a configuration: None if it was not built, ``{"fits":
    False, "error": ...}`` if it does not fit or misses timing.

    Reads the build ``rtunit.measure.boardreport.build_name`` names: ``build/boards/BOARD@CONFIG/``
    (``make bitstream BOARD=... PRECISION=...``; ``make report`` builds them all), or for the
    board's own configuration the plain ``build/boards/BOARD/``.
    """
    from .boardreport import _summary_or_failure, build_name

    try:
        b = cfg.board(board)
    except ValueError:
        return None
    name = build_name(board, f"{prec.name}-{intersector}")
    if not any((BOARD_BUILD / name / f).is_file() for f in ("pnr.log", "summary.json")):
        return None
    rep = _summary_or_failure(name, BOARD_BUILD)
    out = {"fits": bool(rep.get("ok")), "clock_hz": b.clock_hz, "tri_capacity": b.tri_cap,
           "node_capacity": b.node_records(prec.name), "tri_rf": b.tri_rf}
    if not out["fits"]:
        return {**out, "error": rep["error"]}
    res = rep.get("resources", {})

    def used(keys):
        return next((res[k][0] for k in keys if k in res), None)
    return {**out, "lut": used(_LUT_KEYS), "dsp": used(_DSP_KEYS), "bram": used(_BRAM_KEYS),
            "fmax_mhz": rep.get("fmax_mhz")}


# ------------------------------------------------------------------------------- output
def _fmt_rate(x: float) -> str:
    if x == 0:
        return "0"
    return f"{x:.1e}" if x < 1e-3 else f"{x * 100:.2f}%"


def markdown(rows: list[dict], wl: Workload, cmd: str, seconds: float) -> str:
    """The report page."""
    w, h = wl.size
    lines = [
        "# What accuracy costs in time",
        "",
        f"Generated by `{cmd}` in {seconds / 60:.1f} min; do not edit by hand. Scene: "
        f"{wl.name} ({wl.mesh.n_tris:,} triangles); {w}x{h} primary rays and "
        f"{len(wl.random):,} random rays (the same rays for every configuration), plus "
        f"{len(wl.grid_rays):,} rays aimed at the shared interior edges and vertices of the "
        f"`grid` scene (each meets the covered square, so every miss is a crack; float64 "
        f"Moller-Trumbore itself misses {len(wl.grid_rays) - int(wl.ref_grid['hit'].sum())} "
        f"of them). Reference: every ray against every face in float64 on the mesh's own "
        f"geometry (`rtunit.renderer.reference.mesh_f64`). Results come from the bit-exact golden model, "
        f"which the RTL matches bit for bit (tests/rtl/test_rt_core.py); cycles per ray from the "
        f"simulated board (the device's busy-cycle counter).",
        "",
        "| config | intersector | board | LUT | DSP | BRAM | Fmax MHz | cycles/ray primary | "
        "cycles/ray random | projected rays/s | capacity (triangles / nodes) | hit/miss disagree | "
        "wrong prim | t rel err median | t rel err p99 | PSNR dB | grid misses |",
        "|" + "---|" * 17,
    ]
    for r in rows:
        def g(k, fmt="{}", none="—"):
            v = r.get(k)
            return none if v is None else fmt.format(v)
        lut = g('lut', '{:,}')
        if r.get("fits") is False:
            err = r["error"]
            lut = "fails timing" if ("Fmax" in err or "timing" in err.lower()) else "does not fit"
        lines.append(
            f"| {r['precision']} | {r['intersector']} | {r['board']} | {lut} | "
            f"{g('dsp')} | {g('bram')} | {g('fmax_mhz', '{:.1f}')} | "
            f"{g('cycles_primary', '{:.0f}')} | {g('cycles_random', '{:.0f}')} | "
            f"{g('rays_per_s', '{:,.0f}')} | {g('tri_capacity', '{:,}')} / "
            f"{g('node_capacity', '{:,}')} | "
            f"{_fmt_rate(r['hit_disagree'])} | {_fmt_rate(r['wrong_prim'])} | "
            f"{r['t_rel_median']:.1e} | {r['t_rel_p99']:.1e} | {r['psnr_db']:.1f} | "
            f"{r['grid_misses']} / {r['grid_rays']} |")
    lines += [
        "",
        "Columns: *projected rays/s* = board clock / primary cycles per ray (core-bound; the "
        "UART bounds a board far lower, see docs/boards.md); PSNR `inf`: the image equals the "
        "float64 one (plotted at 99 dB); *board* `sim` rows have no "
        "synthesis figures (the simulated board models any precision); *does not fit*: "
        "nextpnr could not place that configuration on the board (`make bitstream "
        "BOARD=B PRECISION=NAME` says why). Board rows take their cycles from a simulation "
        "of that board's core, with its resource options (the iCEBreaker's rt_tri register "
        "file in block RAM, which rt_tri reads a stage before issue: no cycle more).",
        "",
        "![accuracy against rays/s](accuracy.png)",
        "",
    ]
    return "\n".join(lines)


def plot(rows: list[dict], path: Path, size=(900, 560)) -> None:
    """Scatter PNG: PSNR (dB, up) against projected rays/s (log scale, right)."""
    from PIL import Image, ImageDraw

    pts = [r for r in rows if r.get("rays_per_s")]
    img = Image.new("RGB", size, "white")
    d = ImageDraw.Draw(img)
    W, H = size
    left, right, top, bottom = 80, 30, 40, 60
    d.text((left, 12), "normal-image PSNR (dB) against projected rays/s; one point per "
           "configuration and board", fill="black")
    if not pts:
        d.text((left, H // 2), "no configuration has board figures yet", fill="black")
        img.save(path)
        return
    xs = np.log10([r["rays_per_s"] for r in pts])
    ys = np.array([min(r["psnr_db"], 99.0) for r in pts])
    x0, x1 = np.floor(xs.min() - 0.1), np.ceil(xs.max() + 0.1)
    y0, y1 = np.floor(ys.min() / 5) * 5 - 5, np.ceil(ys.max() / 5) * 5 + 5

    def px(x, y):
        return (left + (x - x0) / (x1 - x0) * (W - left - right),
                H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom))

    d.rectangle([left, top, W - right, H - bottom], outline="black")
    for e in range(int(x0), int(x1) + 1):
        x, _ = px(e, y0)
        d.line([x, H - bottom, x, H - bottom + 5], fill="black")
        d.text((x - 12, H - bottom + 8), f"1e{e}", fill="black")
    for yv in np.arange(y0, y1 + 0.1, 5):
        _, y = px(x0, yv)
        d.line([left - 5, y, left, y], fill="black")
        d.text((left - 40, y - 6), f"{yv:.0f}", fill="black")
    d.text((W // 2 - 60, H - 22), "projected rays/s (log)", fill="black")
    colors = {"icebreaker": (200, 40, 40), "ulx3s-85f": (40, 90, 200)}
    placed = []                     # label boxes so far: a label that would overlap moves down
    for r, x, y in zip(pts, xs, ys):
        cx, cy = px(x, y)
        c = colors.get(r["board"], (60, 140, 60))
        mark = d.ellipse if r["intersector"] == "mt" else d.rectangle
        mark([cx - 5, cy - 5, cx + 5, cy + 5], fill=c)
        label = f"{r['precision']}-{r['intersector']} {r['board']}"
        lx, ly = cx + 8, cy - 6
        lw = int(d.textlength(label))
        while any(lx < bx1 and bx0 < lx + lw and ly < by1 and by0 < ly + 12
                  for bx0, by0, bx1, by1 in placed):
            ly += 12
        placed.append((lx, ly, lx + lw, ly + 12))
        if ly != cy - 6:
            d.line([cx + 5, cy, lx - 2, ly + 6], fill=c)
        d.text((lx, ly), label, fill=c)
    d.text((W - 330, top + 8), "circle: mt, square: watertight; red iCEBreaker, blue ULX3S-85F",
           fill="black")
    img.save(path)


# ------------------------------------------------------------------------------- main
def run(quick: bool, precisions: list[str], intersectors: list[str], boards: list[str],
        out_md: Path, out_png: Path, n_cycle_rays: int, log=print,
        pairs: list[tuple[str, str]] | None = None) -> list[dict]:
    """Measure every configuration of ``precisions`` x ``intersectors`` (or only the
    ``(precision, intersector)`` ``pairs``, in that order), write ``out_md`` and ``out_png``,
    return the rows."""
    t0 = time.perf_counter()
    wl = make_workload(quick, log)
    rows = []
    if pairs is None:
        pairs = [(p, i) for p in precisions for i in intersectors]
    for pname, isect in pairs:
        prec = cfg.precision(pname)
        ta = time.perf_counter()
        acc = accuracy(wl, prec, isect)
        cyc = cycles(wl, prec, isect, n_cycle_rays)
        log(f"{pname}-{isect}: hit/miss disagree {acc['hit_disagree']:.2e}, PSNR "
            f"{acc['psnr_db']:.1f} dB, grid misses {acc['grid_misses']}, "
            f"{cyc['cycles_primary']:.0f}/{cyc['cycles_random']:.0f} cycles/ray "
            f"({time.perf_counter() - ta:.0f} s)")
        base = {"precision": pname, "intersector": isect, **acc, **cyc}
        base.pop("image")
        sim_board = cfg.board("sim")
        rows.append({**base, "board": "sim", "tri_capacity": sim_board.tri_cap,
                     "node_capacity": sim_board.node_records(pname),
                     "rays_per_s": sim_board.clock_hz / cyc["cycles_primary"]})
        for b in boards:
            rep = board_results(b, prec, isect)
            if rep is None:
                continue
            bcyc = cyc
            if rep["fits"] and rep["tri_rf"] and isect == "mt":   # the board's core
                bcyc = cycles(wl, prec, isect, n_cycle_rays, tri_rf=rep["tri_rf"])
            clock = rep["clock_hz"]
            row = {**base, **bcyc, "board": b, "tri_capacity": rep["tri_capacity"],
                   "node_capacity": rep["node_capacity"]}
            if not rep["fits"]:         # no such board: no cycles of it either
                row.update(cycles_primary=None, cycles_random=None)
            if rep["fits"]:
                row.update(lut=rep["lut"], dsp=rep["dsp"], bram=rep["bram"],
                           fmax_mhz=rep["fmax_mhz"],
                           rays_per_s=clock / bcyc["cycles_primary"])
            else:
                row.update(fits=False, error=rep["error"], rays_per_s=None)
            rows.append(row)
    cmd = "make report" + (" QUICK=1" if quick else "")
    out_md.parent.mkdir(parents=True, exist_ok=True)
    text = markdown(rows, wl, cmd, time.perf_counter() - t0)
    tmp = out_md.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(out_md)
    tmp_png = out_png.with_name(out_png.stem + ".tmp.png")
    plot(rows, tmp_png)
    tmp_png.replace(out_png)
    log(f"wrote {out_md} and {out_png} ({len(rows)} rows, {(time.perf_counter() - t0) / 60:.1f} min)")
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.accuracy", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small scene and ray sets (CI)")
    ap.add_argument("--precisions", default=",".join(cfg.PRECISIONS))
    ap.add_argument("--intersectors", default="mt,watertight")
    ap.add_argument("--boards", default=",".join(REPORT_BOARDS))
    ap.add_argument("--cycle-rays", type=int, default=None,
                    help="rays per set traced on the simulator (default 2000, quick 128)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "accuracy.md"))
    ap.add_argument("--plot", default=None, help="PNG path (default: next to --out)")
    a = ap.parse_args(argv)
    out = Path(a.out)
    png = Path(a.plot) if a.plot else out.with_name("accuracy.png")
    try:
        precs = [p for p in a.precisions.split(",") if p]
        for p in precs:
            cfg.precision(p)
        isects = [i for i in a.intersectors.split(",") if i]
        for i in isects:
            if i not in ("mt", "watertight"):
                raise ValueError(f"unknown intersector {i!r}; choose from mt, watertight")
        run(a.quick, precs, isects, [b for b in a.boards.split(",") if b], out, png,
            a.cycle_rays or (128 if a.quick else 2000),
            log=lambda s: print(s, file=sys.stderr, flush=True))
    except (ValueError, RuntimeError, OSError) as e:
        print(f"rtunit.measure.accuracy: error: {str(e).splitlines()[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Figures of docs/sdram.md: cycles per ray and cache hit rates of the simulated SDRAM board.

``python -m rtunit.measure.sdramfig fits [N]`` traces N x N primary rays (default 50) of the bunny
decimated to the all-block-RAM ULX3S-85F's capacity on ``ulx3s-85f`` (SDRAM behind caches)
and ``ulx3s-85f-ebr`` (block RAM), ``python -m rtunit.measure.sdramfig full [N]`` the full bunny on
``ulx3s-85f``, its hits also against Embree's; each run prints one JSON line per board: the STATS counters, busy cycles,
node visits and triangle tests per ray (divided by the device's own ``rays_in``: the driver
may re-send rays after a slow answer), the cache hit rates, and whether the results are bit
for bit the golden model's. ``python -m rtunit.measure.sdramfig upload`` uploads the full bunny
to the simulated ``ulx3s-85f`` (q16 nodes, indexed triangles) and prints the upload figures:
scene bytes per triangle in the old (fp32 nodes, whole triangle records) and the board's
layout, the bytes the driver sent and the board time of the upload at the board's baud rate
(computed from those bytes, and counted by the simulated board's STATS cycles). Needs
/work/shared/scenes/bunny.ply or ``--mesh PATH``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

import numpy as np

from .. import api, config
from ..model.bvh import scene_words
from ..scenes.camera import frame_mesh
from .. import protocol as P
from ..scenes.fit import fit_mesh
from ..scenes.mesh import MeshError, load_mesh


def run(mesh, board: str, n: int, core: str | None = None, embree: bool = False) -> dict:
    """Upload ``mesh`` to the simulated ``board`` (on ``core``, if given, instead of the
    board's own), trace n x n primary rays, return figures; with ``embree`` also how far the
    device's hits agree with Embree's on the same rays (``embree_hit_agree``: the share of
    rays both hit or both miss; ``embree_prim_agree``: of the rays both hit, the share with
    the same face)."""
    b = config.BOARDS[board]
    if core is not None:
        b = dataclasses.replace(b, core=core)
    rays = frame_mesh(mesh).rays(n, n)
    t0 = time.monotonic()
    with api.open(board=b, timeout=120) as s:
        packed = s.upload(mesh, progress=False)
        res = s.trace(rays, progress=False)
        st = s.last_trace["stats"]                   # the counters the trace moved
    with api.open(board=b, golden=True) as g:
        g.upload(mesh, progress=False)
        want = g.trace(rays, progress=False)
    rays_in = max(1, st["rays_in"])

    def rate(mem):
        asked = st[f"{mem}_hits"] + st[f"{mem}_misses"]
        return st[f"{mem}_hits"] / asked if asked else None

    agree = {}
    if embree:
        from ..renderer.reference import embree_trace

        ref = embree_trace(mesh, rays)
        both = res["hit"] & ref["hit"]
        agree = {"hits": int(res["hit"].sum()), "embree_hits": int(ref["hit"].sum()),
                 "embree_hit_agree": float(np.mean(res["hit"] == ref["hit"])),
                 "embree_prim_agree": float(np.mean(res["prim"][both] == ref["prim"][both]))}
    return {**agree, "board": board, "core": b.core_for(), "tris": packed.n_tris,
            "nodes": packed.n_records,
            "rays": len(rays), "cycles_per_ray": st["busy_cycles"] / rays_in,
            "nodes_per_ray": st["node_visits"] / rays_in,
            "tris_per_ray": st["tri_tests"] / rays_in,
            "node_hit_rate": rate("node"), "tri_hit_rate": rate("tri"),
            "bit_exact": all(np.array_equal(res[k], want[k]) for k in api.HIT_KEYS),
            "stats": st, "wall_seconds": time.monotonic() - t0}


def write_frame_bytes(n_words: int, block: int = 8192) -> int:
    """Bytes on the wire of a memory of ``n_words`` words as ``Device.upload`` sends it on a
    clean link: full WRITE frames (header, MAX_PAYLOAD bytes of mem, addr and words, CRC),
    then one MEMCRC frame per ``block`` words of the read-back check."""
    per = (P.MAX_PAYLOAD - P.WRITE_HDR_DTYPE.itemsize) // 4
    frame = P.HEADER_BYTES + P.CRC_BYTES
    writes = -(-n_words // per)
    crcs = -(-n_words // block)
    return (writes * (frame + P.WRITE_HDR_DTYPE.itemsize) + 4 * n_words
            + crcs * (frame + P.MEMCRC_DTYPE.itemsize))


def upload_figures(mesh, board: str = "ulx3s-85f") -> dict:
    """Upload ``mesh`` to the simulated ``board`` and return the upload figures (see the module
    docstring); the old layout's figures are computed with :func:`write_frame_bytes`."""
    from ..model.bvh import index_triangles

    b = config.BOARDS[board]
    prec = config.precision(b.precision)
    old = scene_words(mesh, prec.fmt, intersector=prec.intersector)          # fp32, records
    new = scene_words(mesh, prec.fmt, intersector=prec.intersector, quantized=prec.quantized)
    idx, vtx, _ = index_triangles(new.tri_words)
    old_mems = [old.node_words.size, old.tri_words.size]
    new_mems = [new.node_words.size, idx.size, vtx.size]
    scene_frame = P.HEADER_BYTES + P.SCENE_DTYPE.itemsize + P.CRC_BYTES
    old_wire = sum(map(write_frame_bytes, old_mems)) + scene_frame
    with api.open(board=b, timeout=120) as s:
        s.stats(clear=True)
        sent0 = s.link_stats()["sent_bytes"]
        t0 = time.monotonic()
        # the words as packed above (the device's layout), through the session's driver
        s.device.upload(new.node_words, new.tri_words, new.n_records, new.n_tris)
        wall = time.monotonic() - t0
        sent = s.link_stats()["sent_bytes"] - sent0
        cycles = s.stats()["cycles"]
    bits = 10                                            # 8N1
    return {"board": board, "tris": new.n_tris, "nodes": new.n_records,
            "vertices": vtx.size // P.VTX_WORDS,
            "old_bytes": 4 * sum(old_mems), "new_bytes": 4 * sum(new_mems),
            "old_bytes_per_tri": 4 * sum(old_mems) / old.n_tris,
            "new_bytes_per_tri": 4 * sum(new_mems) / new.n_tris,
            "old_wire_bytes": old_wire, "old_upload_s": old_wire * bits / b.baud,
            "new_wire_bytes": sum(map(write_frame_bytes, new_mems)) + scene_frame,
            "sent_bytes": sent, "upload_s": sent * bits / b.baud,
            "board_upload_s": cycles / b.clock_hz, "wall_s": wall}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.sdramfig", description=__doc__.split("\n")[0])
    ap.add_argument("which", choices=["fits", "full", "upload"])
    ap.add_argument("n", type=int, nargs="?", default=50, help="rays per side (default 50)")
    ap.add_argument("--mesh", default="/work/shared/scenes/bunny.ply")
    a = ap.parse_args(argv)
    try:
        bunny = load_mesh(a.mesh)
    except (OSError, ValueError, MeshError) as e:
        print(f"sdramfig: cannot load {a.mesh}: {e}", file=sys.stderr)
        return 2
    if a.which == "upload":
        print(json.dumps(upload_figures(bunny)), flush=True)
        return 0
    if a.which == "fits":
        # the same sequential core on both memories: what the caches cost
        mesh, boards = fit_mesh(bunny, "ulx3s-85f-ebr").mesh, ["ulx3s-85f", "ulx3s-85f-ebr"]
    else:
        mesh, boards = bunny, ["ulx3s-85f"]
    for board in boards:
        print(json.dumps(run(mesh, board, a.n, core="seq", embree=a.which == "full")),
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

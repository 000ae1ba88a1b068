"""The frame unit measured: its golden frames against the float64 reference (docs/frame.md
"Measured") and its board time on a simulated board (``make bench``, docs/performance.md).

``python -m rtunit.measure.frame [--size WxH] [--spp N] [--precision P ...]`` renders, for
every precision, the built-in ``ground`` (its point light) and the Cornell box under each
light kind the unit has a program for (and all three together) with the bit-exact golden
model (:func:`rtunit.renderer.onchip.golden_frame`) and the independent float64 reference
(:func:`rtunit.renderer.onchip.reference_frame`, its own hits), and prints a Markdown table:
PSNR outside the silhouette mask, PSNR of every pixel, the masked fraction and the fraction of
unmasked pixels more than one code off.

``python -m rtunit.measure.frame --board B [--scene room] [--size 320x240] [--spp N]``
renders the scene on board B's simulated frame unit instead (:func:`board_time`) and prints
its board time, rays per kind and the link's share.
"""

from __future__ import annotations

import argparse
import sys

from ..renderer import onchip
from ..scenes.builtin import ground


def cases() -> list:
    """(name, scene factory) of the measured scenes."""
    out = [("ground (point)", ground)]
    out += [(f"cornell {k}", lambda k=k: onchip.cornell_frame_scene((k,)))
            for k in onchip.LIGHT_KINDS]
    out.append(("cornell point+spot+directional", onchip.cornell_frame_scene))
    return out


def board_time(board, scene: str = "room", size: tuple[int, int] = (320, 240),
               spp: int = 1, timeout: float = 120.0) -> dict:
    """Render ``scene`` on ``board``'s simulated frame unit and measure its board time.

    ``board`` is a :data:`rtunit.config.BOARDS` name or a Board (such as
    :data:`rtunit.config.ULX3S_85F_FRAME`), or a :data:`rtunit.config.FRAME_BUILDS` name.

    The frame goes through ``rtunit.open(board=...)`` and ``Session.frame`` as a user's does;
    the image must equal the golden model's (:func:`rtunit.renderer.onchip.golden_frame`).

    Returns
    -------
    dict
        ``board``, ``device`` (INFO name), ``scene``, ``width``, ``height``, ``spp``,
        ``clock_hz``, ``baud``; ``cycles`` (STATS cycles over the frame) and ``board_s``
        (cycles at the board clock); ``primary_rays``, ``shadow_rays`` (FSTATS) and
        ``link_rays`` (STATS rays_in: 0, no ray crossed the link); ``link_bytes`` (both
        ways, the FRAME to its last LINE_ACK: the scene's upload before it is not counted,
        nor in board_s), ``tx_bytes``, ``rx_bytes`` and ``link_s`` (the larger direction at
        ``baud``, 10 bits a byte: the link is full duplex); ``link_share`` = link_s / board_s; ``rays_per_s`` (all
        rays over board_s) and per kind; ``bit_exact``; ``wall_s`` (simulation).
    """
    import time

    import numpy as np

    from .. import api
    from ..scenes import load_scene

    b = api.board_of(board)                 # a BOARDS or FRAME_BUILDS name, or a Board
    if not b.frame_unit:
        raise ValueError(f"board {b.name} has no frame unit")
    sc = load_scene(scene)
    w, h = size
    t0 = time.perf_counter()
    with api.open(board=b, timeout=timeout) as sess:
        img, st = sess.frame(sc, (w, h), spp=spp)
        rx = st["link_rx_bytes"]
        tx = st["link_bytes"] - rx
        inp = onchip.frame_inputs(sc, sess.precision, w, h, spp=spp,
                                  stack_depth=sess.info.stack_depth)
        info = sess.info
    wall = time.perf_counter() - t0
    gold = onchip.golden_frame(inp)
    f = st["fstats"]
    board_s = st["board_s"]
    link_s = max(tx, rx) * 10 / info.baud
    rays = f["primary_rays"] + f["shadow_rays"]
    name = board if isinstance(board, str) else b.name
    return {"board": name, "device": info.name, "scene": sc.name, "width": w, "height": h,
            "spp": spp, "clock_hz": info.clock_hz, "baud": info.baud,
            "cycles": int(round(board_s * info.clock_hz)), "board_s": board_s,
            "primary_rays": f["primary_rays"], "shadow_rays": f["shadow_rays"],
            "link_rays": st["link_rays"], "link_bytes": st["link_bytes"],
            "tx_bytes": tx, "rx_bytes": rx, "link_s": link_s,
            "link_share": link_s / board_s if board_s else float("nan"),
            "rays_per_s": rays / board_s, "primary_per_s": f["primary_rays"] / board_s,
            "shadow_per_s": f["shadow_rays"] / board_s,
            "bit_exact": bool(np.array_equal(img, gold.codes)
                              and f["primary_rays"] == gold.stats["primary_rays"]
                              and f["shadow_rays"] == gold.stats["shadow_rays"]),
            "wall_s": wall}


def board_time_row(r: dict) -> str:
    """One Markdown table row of :func:`board_time`'s result (docs/performance.md)."""
    return (f"| {r['board']} | {r['device']} | {r['scene']} {r['width']}x{r['height']}, "
            f"{r['spp']} spp | {r['board_s']:.3f} s ({r['clock_hz'] / 1e6:g} MHz) | "
            f"{r['primary_rays']:,} + {r['shadow_rays']:,} | {r['rays_per_s']:,.0f} "
            f"({r['primary_per_s']:,.0f} + {r['shadow_per_s']:,.0f}) | "
            f"{r['link_bytes']:,} B, {r['link_s']:.3f} s ({r['link_share']:.0%}) | "
            f"{r['link_rays']} | {'yes' if r['bit_exact'] else '**NO**'} | "
            f"{r['wall_s']:.0f} s |")


BOARD_TIME_HEAD = ("| board | device | frame | board time | primary + shadow rays | "
                   "rays/s on the chip (primary + shadow) | link (share of board time) | "
                   "rays over the link | bit-exact | simulation wall |\n"
                   "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.frame", description=__doc__)
    ap.add_argument("--size", default=None, help="WxH (default 64x48; with --board 320x240)")
    ap.add_argument("--spp", type=int, default=1)
    ap.add_argument("--precision", nargs="+", default=["fp32", "fp24", "fp20", "fp16"])
    ap.add_argument("--board", default=None,
                    help="measure the board time of --scene on this board's simulated "
                         "frame unit instead (a BOARDS or FRAME_BUILDS name)")
    ap.add_argument("--scene", default="room", help="with --board (default room)")
    a = ap.parse_args(argv)
    try:
        w, h = (int(v) for v in (a.size or ("320x240" if a.board else "64x48"))
                .lower().split("x"))
    except ValueError:
        print(f"python -m rtunit.measure.frame: --size {a.size}: expected WxH", file=sys.stderr)
        return 1
    if a.board:
        try:
            r = board_time(a.board, a.scene, (w, h), a.spp)
        except (ValueError, OSError, RuntimeError) as e:
            print(f"python -m rtunit.measure.frame: {str(e).splitlines()[0]}", file=sys.stderr)
            return 1
        print(BOARD_TIME_HEAD)
        print(board_time_row(r))
        return 0 if r["bit_exact"] else 1
    print("| precision | scene | dB outside the mask | dB all | masked | > 1 code off |")
    print("| --- | --- | --- | --- | --- | --- |")
    for prec in a.precision:
        for name, make in cases():
            r = onchip.compare(make(), prec, w, h, a.spp)
            print(f"| {prec} | {name} | {r['psnr']:.1f} | {r['psnr_all']:.1f} | "
                  f"{r['edge'].mean():.1%} | {r['off']:.2%} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

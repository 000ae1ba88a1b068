"""The frame unit's golden frames against the float64 reference (docs/frame.md "Measured").

``python -m rtunit.measure.frame [--size WxH] [--spp N] [--precision P ...]`` renders, for
every precision, the built-in ``ground`` (its point light) and the Cornell box under each
light kind the unit has a program for (and all three together) with the bit-exact golden
model (:func:`rtunit.renderer.onchip.golden_frame`) and the independent float64 reference
(:func:`rtunit.renderer.onchip.reference_frame`, its own hits), and prints a Markdown table:
PSNR outside the silhouette mask, PSNR of every pixel, the masked fraction and the fraction of
unmasked pixels more than one code off.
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.frame", description=__doc__)
    ap.add_argument("--size", default="64x48", help="WxH (default 64x48)")
    ap.add_argument("--spp", type=int, default=1)
    ap.add_argument("--precision", nargs="+", default=["fp32", "fp24", "fp20", "fp16"])
    a = ap.parse_args(argv)
    w, h = (int(v) for v in a.size.lower().split("x"))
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

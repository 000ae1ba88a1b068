"""``rtunit bench``: a board's traversal core saturated, checked against the golden model
(rtunit.measure.bench, docs/performance.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .. import config
from ..measure.bench import CORES, DEFAULT_N, DEFAULT_SIZE, BenchError, bench, summary


def add_parser(sub) -> argparse.ArgumentParser:
    """Add the ``bench`` command to the ``rtunit`` subparsers ``sub``."""
    sp = sub.add_parser("bench", help="run a board's core saturated, check it, count cycles")
    sp.add_argument("scene", help="mesh file or built-in scene name")
    sp.add_argument("--board", default="ulx3s-85f-ebr", choices=sorted(config.BOARDS),
                    help="board whose core and arithmetic to run (default ulx3s-85f-ebr: the "
                         "many-rays core)")
    sp.add_argument("--rays", default="primary",
                    help="primary (camera rays), random, or an (N, 8) .npy file (default primary)")
    sp.add_argument("--precision", default=None,
                    help="arithmetic configuration (default the board's), e.g. fp32-watertight")
    sp.add_argument("--core", default=None, choices=list(CORES),
                    help="core: seq (rt_core) or mt (rt_core_mt, many rays in flight); "
                         "default the board's")
    sp.add_argument("--size", type=int, default=DEFAULT_SIZE,
                    help=f"primary rays: SIZE x SIZE (default {DEFAULT_SIZE})")
    sp.add_argument("--n", type=int, default=DEFAULT_N,
                    help=f"random rays: how many (default {DEFAULT_N})")
    sp.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                    help="write the result as one JSON object (to FILE, or stdout)")
    sp.set_defaults(func=cmd_bench)
    return sp


def cmd_bench(args) -> int:
    """``rtunit bench``: exit 0 when every result is bit-exact, 1 otherwise."""
    if args.size < 1 or args.n < 1:
        raise BenchError("--size and --n must be at least 1")
    r = bench(args.scene, args.board, args.rays, core=args.core, precision=args.precision,
              size=args.size, n=args.n)
    text = json.dumps(r, indent=1)
    if args.json == "-":
        print(text)
        print(summary(r), file=sys.stderr)
    else:
        print(summary(r))
        if args.json:
            Path(args.json).write_text(text + "\n")
    if not r["bit_exact"]:
        print("rtunit: error: results differ from the golden model", file=sys.stderr)
        return 1
    return 0

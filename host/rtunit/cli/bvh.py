"""``python -m rtunit.cli.bvh SCENE...``: build and pack scenes, print their BVH statistics
(rtunit.model.bvh)."""

from __future__ import annotations

import argparse
import sys

from ..model.bvh import DEFAULT_STACK_DEPTH, BVHError, scene_words
from ..scenes.mesh import MeshError, resolve_scene


def main(argv: list[str] | None = None) -> int:
    """``python -m rtunit.cli.bvh SCENE... [--max-leaf N] [--bins N] [--stack-depth N]``.

    Builds and packs each scene (a mesh file or a built-in name) and prints its BVH statistics
    and build time.
    """
    ap = argparse.ArgumentParser(prog="python -m rtunit.cli.bvh", description=main.__doc__)
    ap.add_argument("scenes", nargs="+", help="mesh file or built-in scene name (e.g. demo)")
    ap.add_argument("--max-leaf", type=int, default=4)
    ap.add_argument("--bins", type=int, default=16)
    ap.add_argument("--stack-depth", type=int, default=DEFAULT_STACK_DEPTH)
    a = ap.parse_args(argv)
    for s in a.scenes:
        try:
            m = resolve_scene(s)
            ps = scene_words(m, max_leaf=a.max_leaf, bins=a.bins, stack_depth=a.stack_depth)
        except (MeshError, BVHError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        st = ps.stats
        print(f"{m.name}: {m.n_tris} tris, build {st['build_seconds']:.3f} s, build+pack "
              f"{ps.build_seconds:.3f} s, {ps.n_records} records, depth {st['max_depth']}, "
              f"{st['leaves']} leaves (avg {st['avg_leaf_size']:.2f}, max {st['max_leaf_size']}), "
              f"SAH {st['sah_cost']:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

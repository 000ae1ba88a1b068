"""The simulated board the link trials (rtunit.measure.reliability) and the fuzz campaign
(rtunit.measure.fuzz) share: the 'sim' board, its simulator binary, and a scene with rays and
the golden model's answers to them."""

from __future__ import annotations

from .. import config
from ..link.golden import GoldenDevice
from ..link.simulator import build_sim
from ..model import golden
from ..model.bvh import scene_words
from ..scenes.camera import random_rays
from ..scenes.mesh import resolve_scene

__all__ = ["BOARD", "PREC", "scene_and_rays"]

BOARD = config.BOARDS["sim"]


def _binary():
    return build_sim(f"{BOARD.name}-{BOARD.precision}", BOARD.rtl_params(), quiet=True)


PREC = config.precision(BOARD.precision)
"""The 'sim' board's own configuration (its float format and intersector)."""


def _pack(mesh):
    """``mesh`` packed for the 'sim' board's configuration."""
    return scene_words(mesh, PREC.fmt, stack_depth=BOARD.stack_depth,
                       intersector=PREC.intersector, quantized=PREC.quantized)


def _want(packed, recs):
    """The golden device's results for ``recs`` on ``packed``: what the board must answer."""
    dev = GoldenDevice(BOARD, PREC)
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
    return dev.trace(recs)


def scene_and_rays(n_rays: int, scene: str = "sphere:2", seed: int = 1):
    """The trial's scene (packed for the 'sim' board) and ray records, with golden results.

    ``scene``: a built-in scene name or a mesh file (``rtunit.scenes.mesh.resolve_scene``).
    """
    mesh = resolve_scene(scene)
    packed = _pack(mesh)
    recs = golden.rays_to_words(random_rays(mesh, n_rays, seed=seed), PREC.fmt)
    return packed, recs, _want(packed, recs)

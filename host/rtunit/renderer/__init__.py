"""Rendering: spawned rays, shading, planned effect passes, references (docs/effects.md).

Cameras are in rtunit.scenes.camera.

- rtunit.renderer.rays: rays spawned from surfaces (the self-intersection offset)
- rtunit.renderer.shade: hit records to images
- rtunit.renderer.reference: the Embree and float64 reference tracers
- rtunit.renderer.passes: the pass planner (:func:`plan`) and the wavefront :class:`Renderer`
- rtunit.renderer.tracers: the tracer of an rtunit.api.Session (board, simulator or golden
  model) and the Embree (float64 reference) tracer
- rtunit.renderer.cost: the per-pass cost table and the projection to boards

``rtunit render SCENE`` is rtunit.cli.render; ``--plan`` rtunit.measure.plan; the figures of
docs/effects.md rtunit.measure.effects.
"""

from ..lazy import lazy_exports

_EXPORTS = {"PASS_NAMES": "passes", "Renderer": "passes", "plan": "passes", "to_srgb8": "passes"}

__all__ = list(_EXPORTS)

# imported on first use: loading the package (for one of its modules) loads nothing else
__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)

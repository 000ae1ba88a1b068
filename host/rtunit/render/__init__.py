"""Rendering scenes with lights and materials as planned passes (docs/effects.md).

- rtunit.render.passes: the pass planner (:func:`plan`) and the wavefront :class:`Renderer`
- rtunit.render.tracers: the golden-model and Embree (float64 reference) tracers
- rtunit.render.device_tracer: the tracer for an open device (board or simulator)
- rtunit.render.cost: the per-pass cost table and the projection to boards
- rtunit.render.command: ``rtunit render SCENE`` / ``--plan``
- rtunit.render.report: the figures of docs/effects.md
"""

from .passes import PASS_NAMES, Renderer, plan, to_srgb8

__all__ = ["PASS_NAMES", "Renderer", "plan", "to_srgb8"]

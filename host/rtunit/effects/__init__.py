"""Rendering scenes with lights and materials as planned passes (docs/effects.md).

- rtunit.effects.passes: the pass planner (:func:`plan`) and the wavefront :class:`Renderer`
- rtunit.effects.tracers: the tracer of an rtunit.api.Session (board, simulator or golden
  model) and the Embree (float64 reference) tracer
- rtunit.effects.cost: the per-pass cost table and the projection to boards
- rtunit.effects.command: ``rtunit render SCENE`` / ``--plan``
- rtunit.effects.report: the figures of docs/effects.md
"""

from .passes import PASS_NAMES, Renderer, plan, to_srgb8

__all__ = ["PASS_NAMES", "Renderer", "plan", "to_srgb8"]

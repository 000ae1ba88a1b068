"""Rays spawned from surfaces: the self-intersection offset.

A ray that starts at a hit point (a shadow, reflection, refraction or ambient-occlusion ray)
must not hit the surface it starts on again. The hit point the host computes from the device's
``t`` carries the device's rounding error, and the device then rounds the new origin into its
own float format; both errors are relative to the magnitude of the coordinates, and in the
narrow formats (fp20/fp16) they are larger. :func:`spawn_origin` moves the origin off the
surface along the geometric normal by an amount that covers both, following Wächter and
Binder, *A Fast and Robust Method for Avoiding Self-Intersection* (Ray Tracing Gems, 2019):
a fixed number of units in the last place of each coordinate far from the origin, and a small
absolute offset (relative to the scene's extent) near it, where ulps become tiny.

It also holds the host's check of ray records (:func:`validate_rays`): the rays the device
answers with an INVALID miss without traversing.

Functions
---------
spawn_origin(p, ng, precision="fp32", extent=None) -> (N, 3) float64
    Hit points pushed off their surfaces along the geometric normal.
validate_rays(rays, precision="fp32") -> (N,) bool
    Which rays the device will flag INVALID (NaN/inf, zero direction, bad interval).
"""

from __future__ import annotations

import numpy as np

from .. import config as _config
from .. import protocol as _protocol
from ..scenes.mesh import KEEP_BITS

#: units in the last place of the device format moved per coordinate (Wächter & Binder's
#: ``int_scale`` is 256 ulps of binary32; the narrow formats scale it by their own ulp).
ULPS = 256
#: coordinates smaller than this fraction of the scene extent use the absolute offset
#: (Wächter & Binder's ``origin`` = 1/32 for scenes of unit size).
ORIGIN_FRACTION = 1.0 / 32.0


def _ulps(precision) -> float:
    """The per-coordinate offset in ulps of ``precision``'s format."""
    man_w = precision.man_w
    # fp32: 256 ulps = 2^-15 relative. Narrow formats round the origin more coarsely but the
    # relative error of a hit point grows only like 2^-man_w, so keep 2^(8 - 23 + man_w) ulps
    # but never fewer than 32: the device's t carries a few ulps of error times the distance
    # from the ray's origin (tests/system/test_numerics.py spawned cases: 8 let fp20 re-hit).
    return max(32.0, ULPS * 2.0 ** (man_w - 23)) if man_w < 23 else float(ULPS)


def spawn_origin(p, ng, precision: str = "fp32", extent: float | None = None) -> np.ndarray:
    """Offset hit points along their geometric normals so spawned rays miss their own surface.

    Parameters
    ----------
    p : (N, 3) float array
        Hit points in the scene frame (``o + t * d`` with the device's ``t``).
    ng : (N, 3) float array
        Geometric normals, any length, pointing to the side the spawned ray leaves into (flip
        a normal that faces away from the new direction before calling: ``ng * sign(dot(ng,
        d_new))``).
    precision : str
        The device configuration's precision name (``fp32``, ``fp20-watertight``, ...); the
        offset is scaled to its format.
    extent : float, optional
        Size of the scene (for example the largest side of its bounding box). Near the
        origin coordinates have tiny ulps, so an absolute offset of about ``extent`` times
        the format's relative precision is used there; formats with fewer than 8 exponent
        bits, and points too far out for the format's fraction (``Mesh.device_frame`` runs
        both centred on the scene), take the ulp of at most ``extent``. Default: the largest coordinate of ``p`` (pass the size
        for a scene far from the origin).

    Returns
    -------
    (N, 3) float64
        The offset origins.
    """
    p = np.asarray(p, dtype=np.float64)
    ng = np.asarray(ng, dtype=np.float64)
    if p.shape != ng.shape or p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"p and ng must both have shape (N, 3), got {p.shape} and {ng.shape}")
    prec = _config.precision(precision) if isinstance(precision, str) else precision
    length = np.linalg.norm(ng, axis=1, keepdims=True)
    n = np.divide(ng, length, out=np.zeros_like(ng), where=length > 0)
    if extent is None:
        extent = float(np.max(np.abs(p))) if p.size else 1.0
    extent = max(float(extent), np.finfo(np.float64).tiny)
    ulps = _ulps(prec)
    man_w = prec.man_w
    # one ulp of each coordinate in the device format: 2^(exponent - man_w)
    mag = np.maximum(np.abs(p), extent * ORIGIN_FRACTION)
    far = float(np.max(np.abs(p))) if p.size else 0.0
    if prec.exp_w < 8 or far > extent * 2.0 ** (man_w - KEEP_BITS):
        # narrow exponents, and a scene too far from the origin for the format's fraction,
        # run on the scene centred (Mesh.device_frame): the device's coordinates are then
        # at most the extent from the centre, whatever the scene's offset, so that bounds
        # the ulp
        mag = np.minimum(mag, extent)
    ulp = np.exp2(np.floor(np.log2(mag)) - man_w)
    return p + n * (ulps * ulp)


def validate_rays(rays, precision="fp32") -> np.ndarray:
    """Which rays the device answers with an INVALID miss, without tracing them.

    A ray is invalid if, in the device's float format, an origin or direction component is
    NaN or infinite (a finite float64 too large for the format rounds to infinity), every
    direction component is zero (subnormals of the format are read as zero), ``tmin`` or
    ``tmax`` is NaN, or ``tmax < tmin``. This is rt_core's own check
    (:func:`rtunit.model.golden.invalid_rays`, on the same bits), so the count is exact.

    Parameters
    ----------
    rays : (N, 8) float array or (N,) RAY_DTYPE records
        ``ox oy oz dx dy dz tmin tmax`` in the scene frame the device sees, or ray records
        as sent (:func:`rtunit.model.golden.rays_to_words`).
    precision : str or Precision or FloatFormat
        The device configuration (``fp32``, ``fp20-watertight``, ...) or its float format.

    Returns
    -------
    (N,) bool
        True where the ray is invalid.
    """
    from ..model import golden
    from ..model.softfloat import FloatFormat

    if isinstance(precision, FloatFormat):
        fmt = precision
    else:
        prec = _config.precision(precision) if isinstance(precision, str) else precision
        fmt = prec.fmt
    rays = np.asarray(rays)
    if rays.dtype != _protocol.RAY_DTYPE:
        rays = golden.rays_to_words(rays, fmt)
    return golden.invalid_rays(fmt, *golden.ray_fields(rays))


def describe_invalid(mask: np.ndarray, limit: int = 5) -> str:
    """One line naming invalid rays: ``3 invalid rays (NaN/inf, zero direction or tmax <
    tmin): 0, 7, 9``; the first ``limit`` indices are listed."""
    idx = np.nonzero(np.asarray(mask))[0]
    more = f", ... ({len(idx) - limit} more)" if len(idx) > limit else ""
    return (f"{len(idx)} invalid ray{'s' if len(idx) != 1 else ''} (NaN/inf component, zero "
            f"direction, NaN bound or tmax < tmin): {', '.join(map(str, idx[:limit]))}{more}")

"""Cameras and ray generators.

Rays are ``(N, 8)`` float64 arrays ``ox oy oz dx dy dz tmin tmax``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not np.isfinite(n) or n == 0:
        raise ValueError(f"cannot normalize vector {v.tolist()}")
    return v / n


def look_at_rays(width: int, height: int, eye, target, up=(0.0, 1.0, 0.0),
                 fov_deg: float = 40.0, rows: tuple[int, int] | None = None) -> np.ndarray:
    """Primary rays of a pinhole camera.

    Parameters
    ----------
    width, height : int
        Image size in pixels.
    eye, target : (3,) float
        Camera position and the point it looks at.
    up : (3,) float
        Up direction (need not be orthogonal to the view direction, must not be parallel).
    fov_deg : float
        Vertical field of view in degrees.
    rows : (first, stop), optional
        Only the image rows ``first <= row < stop`` (a band of the image, so a large image
        can be traced band by band in bounded memory). Default: all rows.

    Returns
    -------
    ((stop - first) * width, 8) float64
        Rays through the pixel centres, row-major from the top-left pixel of the band; unit
        directions, tmin = 0, tmax = inf.
    """
    if width < 1 or height < 1:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    if not 0 < fov_deg < 180:
        raise ValueError(f"fov_deg must be in (0, 180), got {fov_deg}")
    eye = np.asarray(eye, dtype=np.float64)
    fwd = _unit(np.asarray(target, dtype=np.float64) - eye)
    right = np.cross(fwd, np.asarray(up, dtype=np.float64))
    if np.linalg.norm(right) < 1e-12:
        raise ValueError("up vector is parallel to the view direction")
    right = _unit(right)
    true_up = np.cross(right, fwd)
    half_h = np.tan(np.deg2rad(fov_deg) / 2.0)
    half_w = half_h * width / height
    first, stop = (0, height) if rows is None else (int(rows[0]), int(rows[1]))
    if not 0 <= first < stop <= height:
        raise ValueError(f"rows {rows} outside the image's 0..{height}")
    xs = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * half_w
    ys = (1.0 - (np.arange(first, stop) + 0.5) / height * 2.0) * half_h
    px, py = np.meshgrid(xs, ys)                       # (H, W), row 0 = top
    d = fwd + px[..., None] * right + py[..., None] * true_up
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)
    rays = np.empty((d.shape[0], 8))
    rays[:, 0:3] = eye
    rays[:, 3:6] = d
    rays[:, 6] = 0.0
    rays[:, 7] = np.inf
    return rays


@dataclass
class Camera:
    """A pinhole camera; ``rays(width, height)`` gives its primary rays."""

    eye: tuple
    target: tuple
    up: tuple = (0.0, 1.0, 0.0)
    fov_deg: float = 40.0

    def rays(self, width: int, height: int, rows: tuple[int, int] | None = None) -> np.ndarray:
        """(height * width, 8) float64 primary rays, or those of the image rows
        ``rows = (first, stop)`` (see :func:`look_at_rays`)."""
        return look_at_rays(width, height, self.eye, self.target, self.up, self.fov_deg, rows)


def frame_mesh(mesh, direction=(0.35, 0.3, 1.0), fov_deg: float = 40.0, margin: float = 1.08,
               aspect: float = 1.0) -> Camera:
    """A camera that looks at the centre of the mesh bounds and fits them in view.

    The camera sits on the line from the centre of the bounds along ``direction`` at the
    smallest distance where all eight corners of the bounding box project inside the image
    (shrunk by ``margin``).

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    direction : (3,) float
        From the target towards the eye. The default views from the front (+z), a little from
        the right and above, so a y-up model facing +z (like the Stanford bunny) is seen from
        the front.
    fov_deg : float
        Vertical field of view.
    margin : float
        >= 1; the box fills at most 1/margin of the image.
    aspect : float
        width / height of the image the camera will render.

    Returns
    -------
    Camera
    """
    b = mesh.bounds()
    center = 0.5 * (b[0] + b[1])
    back = _unit(direction)
    up0 = np.array([0.0, 1.0, 0.0])
    right = np.cross(-back, up0)
    if np.linalg.norm(right) < 1e-9:
        raise ValueError("frame_mesh direction must not be vertical")
    right = _unit(right)
    up = np.cross(right, -back)
    tan_h = np.tan(np.deg2rad(fov_deg) / 2.0) / margin
    tan_w = tan_h * aspect
    corners = np.array([[b[i][0], b[j][1], b[k][2]] for i in (0, 1) for j in (0, 1)
                        for k in (0, 1)]) - center
    qx, qy, qz = corners @ right, corners @ up, corners @ back
    dist = float(np.max(np.maximum(qz + np.abs(qx) / tan_w, qz + np.abs(qy) / tan_h)))
    radius = 0.5 * float(np.linalg.norm(b[1] - b[0]))
    dist = max(dist, 1.05 * radius, 1e-6)
    eye = center + back * dist
    return Camera(eye=tuple(eye.tolist()), target=tuple(center.tolist()), up=(0.0, 1.0, 0.0),
                  fov_deg=fov_deg)


def random_rays(mesh, n: int, seed: int = 0, aimed: float = 0.5, pad: float = 0.25) -> np.ndarray:
    """Random rays around a mesh, most of which hit it.

    Origins are uniform in the mesh bounds enlarged by ``pad`` times their size on every side
    (an axis thinner than half the largest extent counts as that wide);
    a fraction ``aimed`` of the rays point at uniformly (area-weighted) sampled surface points,
    the rest in uniformly random directions. Directions are not normalized (lengths vary in
    [0.5, 2]), tmin = 0, tmax = inf.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    n : int
    seed : int
    aimed : float in [0, 1]
    pad : float

    Returns
    -------
    (n, 8) float64
    """
    rng = np.random.default_rng(seed)
    b = mesh.bounds()
    ext = b[1] - b[0]
    # Flat axes (a grid) get half the largest extent, so origins are not all in the plane.
    size = np.maximum(ext, 0.5 * max(float(ext.max()), 1e-9))
    mid = 0.5 * (b[0] + b[1])
    lo, hi = mid - (0.5 + pad) * size, mid + (0.5 + pad) * size
    o = lo + rng.random((n, 3)) * (hi - lo)
    d = rng.normal(size=(n, 3))
    k = int(round(aimed * n))
    if k:
        c = mesh.triangles()
        area = 0.5 * np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1)
        p = area / area.sum() if area.sum() > 0 else None
        fi = rng.choice(c.shape[0], size=k, p=p)
        u, v = rng.random(k), rng.random(k)
        flip = u + v > 1
        u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
        pts = c[fi, 0] + u[:, None] * (c[fi, 1] - c[fi, 0]) + v[:, None] * (c[fi, 2] - c[fi, 0])
        d[:k] = pts - o[:k]
    norm = np.linalg.norm(d, axis=1, keepdims=True)
    norm[norm == 0] = 1.0
    d = d / norm * rng.uniform(0.5, 2.0, size=(n, 1))
    rays = np.empty((n, 8))
    rays[:, 0:3], rays[:, 3:6] = o, d
    rays[:, 6], rays[:, 7] = 0.0, np.inf
    return rays

"""Turning hit records into images.

Functions
---------
normal_image(hit, prim, mesh, width, height) -> (H, W, 3) uint8
save_png(img, path)
psnr(a, b) -> float
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def face_normals(mesh) -> np.ndarray:
    """(F, 3) float64 unit geometric normals ``cross(p1 - p0, p2 - p0)`` (0 if degenerate)."""
    c = mesh.triangles()
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, ln, out=np.zeros_like(n), where=ln > 0)


def normal_image(hit, prim, mesh, width: int, height: int) -> np.ndarray:
    """Normal-shaded image: ``rgb = (n / |n| + 1) / 2`` of the hit face, black background.

    Parameters
    ----------
    hit : (H*W,) bool
    prim : (H*W,) int
        Face index per pixel (ignored where ``hit`` is false).
    mesh : rtunit.scenes.mesh.Mesh
    width, height : int

    Returns
    -------
    (height, width, 3) uint8
    """
    hit = np.asarray(hit, dtype=bool).reshape(-1)
    prim = np.asarray(prim).astype(np.int64).reshape(-1)
    if hit.size != width * height or prim.size != hit.size:
        raise ValueError(f"expected {width * height} pixels, got hit {hit.size}, prim {prim.size}")
    ok = hit & (prim >= 0) & (prim < mesh.n_tris)
    if (hit & ~ok).any():
        raise ValueError("hit pixel with a face index outside the mesh")
    img = np.zeros((hit.size, 3), dtype=np.uint8)
    n = face_normals(mesh)[prim[ok]]
    img[ok] = np.clip(np.rint((n + 1.0) * 0.5 * 255.0), 0, 255).astype(np.uint8)
    return img.reshape(height, width, 3)


def save_png(img: np.ndarray, path) -> None:
    """Write an (H, W, 3) or (H, W) uint8 image as PNG, atomically (temp file + rename)."""
    from PIL import Image

    from ..files import atomic_write

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(p, lambda fh: Image.fromarray(np.ascontiguousarray(img, dtype=np.uint8))
                 .save(fh, format="PNG"))


def psnr(a: np.ndarray, b: np.ndarray, peak: float = 255.0) -> float:
    """Peak signal-to-noise ratio in dB of two same-shape images (inf if identical)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"image shapes differ: {a.shape} vs {b.shape}")
    mse = float(np.mean((a - b) ** 2))
    return float("inf") if mse == 0 else 10.0 * np.log10(peak * peak / mse)

"""Counter-based random sample sequences.

Every random number is a hash of (path key, dimension), never a draw from a stream, so the
device render and the float64 reference draw the same sample for the same pixel, bounce and
light sample whatever order their rays come in: the images differ only by the arithmetic.
"""

from __future__ import annotations

import numpy as np

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLD = np.uint64(0x9E3779B97F4A7C15)


def splitmix(x: np.ndarray) -> np.ndarray:
    """SplitMix64 finaliser of a uint64 array (a bijective mix)."""
    with np.errstate(over="ignore"):
        z = np.asarray(x, dtype=np.uint64) + _GOLD
        z = (z ^ (z >> np.uint64(30))) * _M1
        z = (z ^ (z >> np.uint64(27))) * _M2
        return z ^ (z >> np.uint64(31))


def child_key(key: np.ndarray, tag: int) -> np.ndarray:
    """(N,) uint64 keys of the paths spawned from ``key`` with branch ``tag``."""
    return splitmix(np.asarray(key, dtype=np.uint64) ^ splitmix(np.uint64(tag)))


def pixel_keys(n: int, seed: int) -> np.ndarray:
    """(n,) uint64 keys of the primary paths of pixels 0..n-1."""
    return child_key(np.arange(n, dtype=np.uint64), 0x5EED0000 + int(seed))


def uniform(key: np.ndarray, dim: int) -> np.ndarray:
    """(N,) float64 in [0, 1): sample dimension ``dim`` of the paths ``key``."""
    return (child_key(key, 0xD1000000 + int(dim)) >> np.uint64(11)).astype(np.float64) * 2.0 ** -53


def onb(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (N, 3) completing the unit normals ``n`` (N, 3) to a basis."""
    s = np.where(n[:, 2] >= 0, 1.0, -1.0)
    a = -1.0 / (s + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    t = np.stack([1 + s * n[:, 0] ** 2 * a, s * b, -s * n[:, 0]], axis=1)
    bt = np.stack([b, s + n[:, 1] ** 2 * a, -n[:, 1]], axis=1)
    return t, bt


def cosine_hemisphere(n: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """(N, 3) unit directions around unit normals ``n``, density cos(theta) / pi."""
    r = np.sqrt(u1)
    phi = 2 * np.pi * u2
    t, b = onb(n)
    z = np.sqrt(np.maximum(0.0, 1 - u1))
    return (r * np.cos(phi))[:, None] * t + (r * np.sin(phi))[:, None] * b + z[:, None] * n

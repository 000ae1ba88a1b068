"""Quantized BVH boxes (precision ``q16``): 16-bit grid indices relative to the scene box.

A ``q16`` scene keeps fp32 arithmetic and fp32 triangle records but stores every child-box
bound as a 16-bit index on a per-axis power-of-two grid laid over the scene, rounded outward
(lower bounds down, upper bounds up), so a node record shrinks from 14 to 8 words:

- node memory words 0..2: the scene header, one word per axis ``a``:
  ``E[31:24]`` = biased fp32 exponent field of the grid step ``2**s_a`` (``s_a + 127``) and
  ``m[23:0]`` = the grid origin ``m_a`` in steps (two's complement);
- node record ``i`` at words ``3 + 8*i .. 3 + 8*i + 7``: words ``3*c + a`` (child ``c``, axis
  ``a``) hold ``q_hi << 16 | q_lo``, words 6 and 7 the two meta words (as in the fp32 layout).

A bound's value is ``(m_a + q) * 2**s_a``. The grid is chosen so that ``|m_a + q| < 2**24``:
every bound is then an fp32 number exactly, the device's dequantizer (rtl/fp/rt_q2f.v) makes no
rounding, and the box test sees exactly the outward-rounded boxes — no hit is lost. An empty
child is ``q_lo = 0xFFFF, q_hi = 0`` (an inverted box).
"""

from __future__ import annotations

import numpy as np

from .. import protocol as P
from .softfloat import FP32

Q_BITS = P.Q_BITS                     # fw/protocol.toml [qlayout]
Q_MAX = (1 << Q_BITS) - 1
HEADER_WORDS = P.QHEADER_WORDS
QNODE_WORDS = P.QNODE_WORDS
_N_LIMIT = 1 << 24          # |m + q| must stay below this for exact fp32 bounds


class QuantError(ValueError):
    """The scene cannot be put on a q16 grid (one line)."""


def choose_grid(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis grid step exponent ``s`` and origin ``m`` for finite scene bounds.

    Parameters
    ----------
    lo, hi : (3,) float64
        Scene bounds (finite, ``lo <= hi``).

    Returns
    -------
    s : (3,) int64   step exponents (the step is ``2**s``)
    m : (3,) int64   origins in steps, ``m * 2**s <= lo``
    """
    s = np.zeros(3, dtype=np.int64)
    m = np.zeros(3, dtype=np.int64)
    for a in range(3):
        ext = float(hi[a] - lo[a])
        if ext == 0:        # a flat axis: any step fits it; pick one near the bound's size
            ext = abs(float(lo[a])) * 2.0 ** -16 if lo[a] != 0 else 1.0
        # smallest step with the extent (plus the two outward roundings) inside Q_MAX steps
        e = int(np.ceil(np.log2(ext / (Q_MAX - 2))))
        while True:
            step = np.ldexp(1.0, e)
            mm = int(np.floor(lo[a] / step))
            top = int(np.ceil(hi[a] / step)) - mm
            if top <= Q_MAX and abs(mm) < (1 << 23) and abs(mm) + Q_MAX < _N_LIMIT:
                break
            e += 1
        if not -126 <= e <= 127 - 24 + 1:
            raise QuantError(f"scene axis {a} spans [{lo[a]:g}, {hi[a]:g}]: no q16 grid with an "
                             f"fp32-representable step exists; use precision fp32")
        s[a], m[a] = e, mm
    return s, m


def header_words(s: np.ndarray, m: np.ndarray) -> np.ndarray:
    """(3,) uint32 header words ``{E, m}``."""
    return (((s + 127).astype(np.uint64) << np.uint64(24))
            | (m.astype(np.int64) & 0xFFFFFF).astype(np.uint64)).astype(np.uint32)


def quantize_nodes(node_words: np.ndarray) -> np.ndarray:
    """Turn an fp32 node image (14 words per record) into a q16 node image.

    Parameters
    ----------
    node_words : (14*R,) uint32
        fp32 records as :func:`rtunit.model.bvh.pack` writes them (boxes already rounded outward
        to fp32, empty children inverted to +inf/-inf).

    Returns
    -------
    (3 + 8*R,) uint32
    """
    rec = np.asarray(node_words, dtype=np.uint32).reshape(-1, P.NODE_WORDS)
    box = FP32.to_float(rec[:, :12].astype(np.uint64)).reshape(-1, 2, 3, 2)   # rec, child, axis, lo/hi
    lo, hi = box[..., 0], box[..., 1]
    full = np.isfinite(lo).all(axis=2) & np.isfinite(hi).all(axis=2) & (lo <= hi).all(axis=2)
    if not full.any():
        raise QuantError("the scene has no finite boxes to quantize")
    s_lo = lo[full].min(axis=0)
    s_hi = hi[full].max(axis=0)
    s, m = choose_grid(s_lo, s_hi)
    step = np.ldexp(1.0, s)                                             # (3,)
    with np.errstate(invalid="ignore"):
        qlo = np.floor(lo / step) - m
        qhi = np.ceil(hi / step) - m
    qlo = np.where(full[..., None], qlo, Q_MAX).astype(np.int64)
    qhi = np.where(full[..., None], qhi, 0).astype(np.int64)
    if (qlo < 0).any() or (qhi > Q_MAX).any():
        raise QuantError("a box falls outside the scene grid (internal error)")
    out = np.empty((rec.shape[0], QNODE_WORDS), dtype=np.uint64)
    out[:, 0:6] = ((qhi.astype(np.uint64) << np.uint64(16)) | qlo.astype(np.uint64)).reshape(-1, 6)
    out[:, 6:8] = rec[:, 12:14]
    return np.concatenate([header_words(s, m).astype(np.uint64), out.reshape(-1)]).astype(np.uint32)


def dequantize_nodes(qnode_words: np.ndarray) -> np.ndarray:
    """The fp32 node image (14 words per record) a q16 image stands for, exactly as the
    device's dequantizer computes it (every bound exact; empty children as inverted boxes of
    finite grid values, which no ray enters).

    Returns
    -------
    (14*R,) uint32
    """
    q = np.asarray(qnode_words, dtype=np.uint32).astype(np.int64)
    hdr, body = q[:HEADER_WORDS], q[HEADER_WORDS:].reshape(-1, QNODE_WORDS)
    s = (hdr >> 24) - 127
    m = hdr & 0xFFFFFF
    m = np.where(m >= 1 << 23, m - (1 << 24), m)
    qlo = (body[:, 0:6] & 0xFFFF).reshape(-1, 2, 3)
    qhi = (body[:, 0:6] >> 16).reshape(-1, 2, 3)
    step = np.ldexp(1.0, s)
    lo = (m + qlo) * step
    hi = (m + qhi) * step
    box = np.stack([lo, hi], axis=-1).reshape(-1, 12)                    # exact in float64
    out = np.empty((body.shape[0], P.NODE_WORDS), dtype=np.uint64)
    out[:, :12] = FP32.from_float(box)                                   # exact: no rounding
    out[:, 12:14] = body[:, 6:8]
    return out.astype(np.uint32).reshape(-1)

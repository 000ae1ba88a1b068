"""The sRGB transfer: the exact curve (one place for the host and the device) and the frame
unit's 8-bit table.

Every PNG rtunit writes is sRGB: the host renderer encodes its linear radiance with
:func:`encode8`, the frame unit looks the same curve up in :func:`table` (docs/frame.md
"sRGB table").

Functions
---------
encode(y) -> float64
    The IEC 61966-2-1 curve on [0, 1] (inputs clamped).
encode8(y) -> uint8
    ``round(255 * encode(y))``.
table(frac_bits=7, binades=16) -> (binades << frac_bits,) uint8
    The device's table: one entry per (binade, top fraction bits) bucket of [2^-binades, 1).
lookup(bits, fmt, ...) -> uint8
    The device's 8-bit code of a clamped value's bit pattern.
"""

from __future__ import annotations

import numpy as np

from .softfloat import FloatFormat

#: the table the frame unit is built with (docs/frame.md): 16 binades x 2^7 buckets
SRGB_BINADES = 16
SRGB_FRAC = 7


def encode(y) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) of linear values, clamped to [0, 1].

    Parameters
    ----------
    y : array_like of float, any shape

    Returns
    -------
    float64 array, same shape, in [0, 1]: ``12.92 y`` for ``y <= 0.0031308``, else
    ``1.055 y^(1/2.4) - 0.055``.
    """
    y = np.clip(np.asarray(y, dtype=np.float64), 0.0, 1.0)
    return np.where(y <= 0.0031308, 12.92 * y, 1.055 * np.power(y, 1.0 / 2.4) - 0.055)


def encode8(y) -> np.ndarray:
    """Linear values -> 8-bit sRGB codes ``round(255 * encode(y))`` (NaN -> 0), same shape."""
    y = np.nan_to_num(np.asarray(y, dtype=np.float64), nan=0.0)
    return np.rint(encode(y) * 255.0).astype(np.uint8)


def table(frac_bits: int = SRGB_FRAC, binades: int = SRGB_BINADES) -> np.ndarray:
    """The frame unit's sRGB ROM.

    Entry ``b << frac_bits | f`` covers ``[2^(b - binades) (1 + f 2^-frac_bits),
    2^(b - binades) (1 + (f + 1) 2^-frac_bits))`` and holds the 8-bit code of the exact curve
    at the bucket's midpoint (rounded to nearest).

    Returns
    -------
    (binades << frac_bits,) uint8, non-decreasing.
    """
    b = np.arange(binades << frac_bits) >> frac_bits
    f = np.arange(binades << frac_bits) & ((1 << frac_bits) - 1)
    mid = np.exp2(b - binades) * (1.0 + (f + 0.5) * 2.0 ** -frac_bits)
    return encode8(mid)


def lookup(bits, fmt: FloatFormat, frac_bits: int = SRGB_FRAC,
           binades: int = SRGB_BINADES) -> np.ndarray:
    """The device's code of values already clamped to [0, 1] (docs/frame.md "sRGB table").

    Parameters
    ----------
    bits : integer array, any shape
        Bit patterns of ``fmt`` in [+0, 1] (what FINISH's clamp leaves).
    fmt : FloatFormat (``man_w >= frac_bits``)

    Returns
    -------
    uint8 array, same shape: 255 for 1 (or more), 0 below ``2^-binades`` (and for zeros and
    negative patterns), else the table entry of the value's exponent and top fraction bits.
    """
    if fmt.man_w < frac_bits:
        raise ValueError(f"the sRGB table needs {frac_bits} fraction bits, {fmt} has {fmt.man_w}")
    x = np.asarray(bits).astype(np.int64)
    e = (x >> fmt.man_w) & ((1 << fmt.exp_w) - 1)
    neg = (x >> (fmt.width - 1)) & 1
    top = (x >> (fmt.man_w - frac_bits)) & ((1 << frac_bits) - 1)
    b = e - (fmt.bias - binades)                      # 0 .. binades-1 inside the table
    idx = (np.clip(b, 0, binades - 1) << frac_bits) | top
    out = table(frac_bits, binades)[idx]
    out = np.where(b < 0, 0, out)
    out = np.where(b >= binades, 255, out)
    return np.where((neg == 1) | (e == 0), 0, out).astype(np.uint8)

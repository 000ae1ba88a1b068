"""Bit-exact software model of the rtunit floating-point units (rtl/fp/fp_*.v).

The arithmetic follows docs/architecture.md, section "Arithmetic" (details in
docs/arithmetic.md):

* inputs with a zero exponent field (zero and subnormals) read as zero of that sign (DAZ);
* the exact result is rounded to ``man_w + 1`` significant bits, round-to-nearest-even,
  with an unbounded exponent; then a biased exponent ``>= 2**exp_w - 1`` gives infinity
  and a biased exponent ``<= 0`` gives zero of the result's sign (FTZ after rounding);
* ``x + (-x) = +0``, ``(-0) + (-0) = -0``; products and quotients take the xor sign;
* any NaN input, ``inf - inf``, ``0 * inf``, ``0 / 0`` and ``inf / inf`` give the canonical
  NaN (sign 0, exponent all ones, fraction MSB set); ``x / 0 = inf`` (xor sign) and
  ``x / inf = 0``.

Everything is vectorized numpy int64 integer arithmetic on bit patterns, exact for every
format with ``exp_w <= 10`` and ``man_w <= 26`` (so in particular fp32 and all smaller
formats). Values are passed as bit patterns: any integer dtype, any shape, or Python ints;
operands broadcast against each other. Arithmetic returns ``np.uint64`` arrays of bit
patterns, comparisons return ``bool`` arrays.

Example
-------
>>> f = FP32
>>> x = f.from_float([1.5, -2.0])
>>> f.to_float(f.mul(x, f.from_float(3.0)))
array([ 4.5, -6. ])
"""

from __future__ import annotations

import numpy as np

__all__ = ["FloatFormat", "FP32"]

_I64 = np.int64
_POW2 = np.array([1 << k for k in range(63)], dtype=_I64)          # _POW2[k] = 2**k
_CHUNK = 8192                   # elements per kernel call (see FloatFormat._run)
_BITLEN16 = np.array([0] + [k.bit_length() for k in range(1, 1 << 16)], dtype=_I64)


def _bit_length(x: np.ndarray, width: int) -> np.ndarray:
    """Bit length of int64 values ``0 <= x < 2**width`` (``width <= 32``); 0 -> 0."""
    c = max(width - 16, 0)
    hi = x >> c
    return np.where(hi != 0, _BITLEN16[hi & 0xFFFF] + c, _BITLEN16[x & 0xFFFF])


class FloatFormat:
    """A binary floating-point format with the rtunit semantics.

    Parameters
    ----------
    exp_w : int
        Exponent field width in bits (2..10).
    man_w : int
        Fraction field width in bits, without the hidden bit (1..26).

    Attributes
    ----------
    exp_w, man_w : int
        As given.
    width : int
        Total width ``1 + exp_w + man_w``.
    bias : int
        Exponent bias ``2**(exp_w - 1) - 1``.
    one, pos_inf, neg_inf, nan : int
        Bit patterns of 1.0, +inf, -inf and the canonical NaN.
    """

    def __init__(self, exp_w: int, man_w: int):
        if not isinstance(exp_w, (int, np.integer)) or not 2 <= exp_w <= 10:
            raise ValueError(f"exp_w must be an integer in 2..10, got {exp_w!r}")
        if not isinstance(man_w, (int, np.integer)) or not 1 <= man_w <= 26:
            raise ValueError(f"man_w must be an integer in 1..26, got {man_w!r}")
        self.exp_w = int(exp_w)
        self.man_w = int(man_w)
        self.width = 1 + self.exp_w + self.man_w
        self.bias = (1 << (self.exp_w - 1)) - 1
        self._emax = (1 << self.exp_w) - 1          # exponent field of inf / NaN
        self._fmask = (1 << self.man_w) - 1
        self._hidden = 1 << self.man_w
        self._sign = 1 << (self.width - 1)
        self._absmask = self._sign - 1
        self._mask = (1 << self.width) - 1
        self.one = self.bias << self.man_w
        self.pos_inf = self._emax << self.man_w
        self.neg_inf = self.pos_inf | self._sign
        self.nan = self.pos_inf | (1 << (self.man_w - 1))

    def __repr__(self) -> str:
        return f"FloatFormat(exp_w={self.exp_w}, man_w={self.man_w})"

    def __eq__(self, other) -> bool:
        return (isinstance(other, FloatFormat) and other.exp_w == self.exp_w
                and other.man_w == self.man_w)

    def __hash__(self) -> int:
        return hash((self.exp_w, self.man_w))

    # ------------------------------------------------------------------ helpers
    def _bits(self, a) -> np.ndarray:
        """Any integer array / Python int -> int64 array of ``width``-bit patterns."""
        arr = np.asarray(a)
        if arr.dtype.kind not in "iub":
            raise TypeError(f"bit patterns must be integers, got dtype {arr.dtype}")
        return arr.astype(_I64) & self._mask

    def _fields(self, x: np.ndarray):
        """Split patterns into (sign, exponent field, fraction, is_zero, is_inf, is_nan)."""
        s = (x >> (self.width - 1)) & 1
        e = (x >> self.man_w) & self._emax
        f = x & self._fmask
        zero = e == 0
        top = e == self._emax
        inf = top & (f == 0)
        nan = top & (f != 0)
        return s, e, f, zero, inf, nan

    def _round_pack(self, sign, sig, nbits: int, e_msb, sticky):
        """Round a normalized significand to ``man_w + 1`` bits (RNE) and pack.

        Parameters
        ----------
        sign : int64 array
            Result sign (0/1).
        sig : int64 array
            Significand with its most significant bit at position ``nbits - 1`` (lanes
            that are overridden later may hold anything non-negative below ``2**nbits``).
        nbits : int
            Width of ``sig``; at least ``man_w + 2``, and at least ``man_w + 3`` if any
            ``sticky`` can be set.
        e_msb : int64 array
            Biased exponent of ``sig``'s most significant bit (unbounded).
        sticky : bool array or False
            Nonzero bits exist below ``sig``'s LSB.

        Returns
        -------
        int64 array of bit patterns: rounded, then overflow -> inf, exponent <= 0 -> zero.
        """
        M = self.man_w
        shr = nbits - (M + 1)
        kept = sig >> shr
        # RNE: round up iff rem > half, or rem == half and (kept odd or sticky).
        up = ((sig & ((1 << shr) - 1)) + ((kept & 1) | sticky)) > (1 << (shr - 1))
        # kept + up lies in [2**M, 2**(M+1)]; adding it to (e-1) << M carries a rounding
        # overflow into the exponent field.
        out = ((e_msb - 1) << M) + kept + up
        e = out >> M
        normal = (e - 1).view(np.uint64) < np.uint64(self._emax - 1)
        if not normal.all():
            out = np.where(e >= self._emax, self.pos_inf, np.where(e <= 0, 0, out))
        return out | (sign << (self.width - 1))

    @staticmethod
    def _u64(x) -> np.ndarray:
        return np.asarray(x).astype(np.uint64)

    def _run(self, kernel, a, b, dtype) -> np.ndarray:
        """Broadcast ``a``, ``b``, run ``kernel`` on 1-D int64 chunks, return ``dtype``.

        Chunks of ``_CHUNK`` elements keep the temporaries small enough to be recycled by
        the allocator instead of being mapped and unmapped (page faults) on every op.
        """
        a = self._bits(a)
        b = self._bits(b)
        shape = np.broadcast_shapes(a.shape, b.shape)
        n = int(np.prod(shape))
        a = a.reshape(-1) if a.size == 1 else np.broadcast_to(a, shape).reshape(-1)
        b = b.reshape(-1) if b.size == 1 else np.broadcast_to(b, shape).reshape(-1)
        if n <= _CHUNK:
            return np.broadcast_to(kernel(a, b), (n,)).astype(dtype).reshape(shape)
        out = np.empty(n, dtype=dtype)
        for i in range(0, n, _CHUNK):
            out[i:i + _CHUNK] = kernel(a if a.size == 1 else a[i:i + _CHUNK],
                                       b if b.size == 1 else b[i:i + _CHUNK])
        return out.reshape(shape)

    # --------------------------------------------------------------- arithmetic
    def add(self, a, b) -> np.ndarray:
        """``a + b``, bit patterns in, ``np.uint64`` bit patterns out (broadcast shape)."""
        return self._run(self._add, a, b, np.uint64)

    def sub(self, a, b) -> np.ndarray:
        """``a - b`` = ``add(a, neg(b))``; a NaN result is still the canonical NaN."""
        return self._run(self._sub, a, b, np.uint64)

    def mul(self, a, b) -> np.ndarray:
        """``a * b``, bit patterns in, ``np.uint64`` bit patterns out (broadcast shape)."""
        return self._run(self._mul, a, b, np.uint64)

    def div(self, a, b) -> np.ndarray:
        """``a / b``, bit patterns in, ``np.uint64`` bit patterns out (broadcast shape)."""
        return self._run(self._div, a, b, np.uint64)

    def _sub(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return self._add(a, b ^ self._sign)

    def _add(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        M = self.man_w
        G = 3                       # guard bits below the significand; sticky jammed in LSB
        p = M + 1
        sw = p + G + 1              # sum width (one carry bit)
        w1 = self.width - 1
        x = a & self._absmask
        y = b & self._absmask
        # Order by magnitude. Subnormals need no DAZ here: a subnormal "big" means both
        # are zero (handled below), a subnormal "small" gets a zero significand.
        big = np.maximum(x, y)
        small = np.minimum(x, y)
        e_big = big >> M
        e_small = small >> M
        m_small = ((small & self._fmask) | self._hidden) * (e_small != 0)
        # Align: (m_small << G) >> d with the shifted-out bits ORed into the LSB, as one
        # multiply by 2**(p+G+1-d) and constant shifts (d clamped: beyond p+G all is out).
        d = np.minimum(e_big - e_small, p + G + 1)
        t = m_small * _POW2[p + G + 1 - d]
        aligned = (t >> (p + 1)) | ((t & ((1 << (p + 1)) - 1)) != 0)
        # m_big << G has G zero LSBs, so the jammed sum is the exact sum rounded to odd at
        # >= p + 2 significant bits, which rounds to p bits exactly like the exact sum.
        m_big = ((big & self._fmask) | self._hidden) << G
        neg = (a ^ b) >> w1                              # effective subtraction (0/1)
        s_big = (a >> w1) ^ (neg & (y > x))              # sign of the larger magnitude
        s = m_big + ((aligned ^ -neg) + neg)             # m_big -/+ aligned, >= 0
        # Bit length of s: sw, sw-1 or sw-2 unless the operands cancel deeply, which only
        # happens for exponent differences <= 1, where s is exact.
        nbits = (sw - 2) + (s >= (1 << (sw - 2))) + (s >= (1 << (sw - 1)))
        deep = np.flatnonzero(s < (1 << (sw - 2)))
        if deep.size:
            nbits[deep] = _bit_length(s[deep], sw)
        norm = s * _POW2[sw - nbits]                     # exact left shift to sw bits
        out = self._round_pack(s_big, norm, sw, e_big + nbits - 1 - M - G, False)
        zero = (s == 0) | (e_big == 0)                   # x + (-x), or both (DAZ) zero
        if zero.any():
            out = np.where(zero, a & b & self._sign, out)
        top = e_big == self._emax                        # an inf or NaN operand
        if top.any():
            nan = (x > self.pos_inf) | (y > self.pos_inf) | ((x == y) & (neg == 1))
            out = np.where(top, np.where(nan, self.nan, self.pos_inf | (s_big << w1)), out)
        return out

    def _mul(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        M = self.man_w
        p = M + 1
        w1 = self.width - 1
        s = (a ^ b) >> w1
        ea = (a >> M) & self._emax
        eb = (b >> M) & self._emax
        prod = ((a & self._fmask) | self._hidden) * ((b & self._fmask) | self._hidden)
        hi = prod >> (2 * p - 1)                         # product has 2p-1 or 2p bits
        prod = prod << (1 - hi)                          # normalize to 2p bits
        out = self._round_pack(s, prod, 2 * p, ea + eb - self.bias + hi, False)
        za = ea == 0
        zb = eb == 0
        zero = za | zb
        if zero.any():
            out = np.where(zero, s << w1, out)
        ia = ea == self._emax
        ib = eb == self._emax
        top = ia | ib
        if top.any():                                    # ia / ib: inf or NaN here
            nan = (((a & self._absmask) > self.pos_inf) | ((b & self._absmask) > self.pos_inf)
                   | (ia & zb) | (ib & za))
            out = np.where(top, np.where(nan, self.nan, self.pos_inf | (s << w1)), out)
        return out

    def _div(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        M = self.man_w
        k = M + 2                          # the quotient has k or k+1 bits: p+1 or p+2
        w1 = self.width - 1
        s = (a ^ b) >> w1
        ea = (a >> M) & self._emax
        eb = (b >> M) & self._emax
        num = ((a & self._fmask) | self._hidden) << k
        den = (b & self._fmask) | self._hidden
        q = num // den                     # exact integer quotient; remainder -> sticky
        sticky = (num - q * den) != 0
        hi = q >> k
        q = q << (1 - hi)                  # normalize to k+1 bits
        out = self._round_pack(s, q, k + 1, ea - eb + self.bias + hi - 1, sticky)
        za = ea == 0
        zb = eb == 0
        ia = ea == self._emax
        ib = eb == self._emax
        spec = za | zb | ia | ib
        if spec.any():
            na = (a & self._absmask) > self.pos_inf
            nb = (b & self._absmask) > self.pos_inf
            out = np.where(za | ib, s << w1, out)
            out = np.where(ia | zb, self.pos_inf | (s << w1), out)
            nan = na | nb | (za & zb) | (ia & ib)
            out = np.where(nan, self.nan, out)
        return out

    def sqrt(self, a) -> np.ndarray:
        """``sqrt(a)`` correctly rounded (RNE), bit patterns in, ``np.uint64`` out.

        The frame unit's fp_sqrt (docs/frame.md "Units"): DAZ as everywhere, so a subnormal
        is a zero of its sign; ``sqrt(+-0) = +-0``, ``sqrt(+inf) = +inf``, a negative
        non-zero or NaN operand gives the canonical NaN. A root of a normal number is
        always normal, so nothing overflows or flushes.
        """
        return self._run(self._sqrt, a, 0, np.uint64)

    def _sqrt(self, a: np.ndarray, _b: np.ndarray) -> np.ndarray:
        M = self.man_w
        e = (a >> M) & self._emax
        neg = (a >> (self.width - 1)) & 1
        m = (a & self._fmask) | self._hidden                # M+1 bits
        f = e - self.bias - M                               # a = m * 2**f
        odd = f & 1
        m = m << odd                                        # M+1 or M+2 bits, f even
        f = f - odd
        k2 = M + 4 + (M & 1)                                # even shift: root has >= M+3 bits
        big = m << k2                                       # < 2**(2M+6+1) <= 2**59
        r = np.floor(np.sqrt(big.astype(np.float64))).astype(_I64)
        r = r - (r * r > big)                               # float64's root is within 1
        r = r - (r * r > big)
        r = r + ((r + 1) * (r + 1) <= big)
        sticky = r * r != big
        width = (M + 2 + k2 + 1) // 2                       # r < 2**width
        nb = width - 1 + (r >= (1 << (width - 1)))
        norm = r << (width - nb)
        e_msb = (f - k2) // 2 + nb - 1 + self.bias
        out = self._round_pack(np.zeros_like(a), norm, width, e_msb, sticky)
        zero = e == 0
        top = e == self._emax
        out = np.where(neg == 1, self.nan, out)
        out = np.where(top & (neg == 0), np.where((a & self._fmask) != 0, self.nan, self.pos_inf),
                       out)
        out = np.where(top & ((a & self._fmask) != 0), self.nan, out)
        return np.where(zero, a & self._sign, out)

    def neg(self, a) -> np.ndarray:
        """Flip the sign bit (NaNs included)."""
        return self._u64(self._bits(a) ^ self._sign)

    # -------------------------------------------------------------- comparisons
    def _key(self, x: np.ndarray):
        """Order-preserving signed integer key (DAZ: zeros and subnormals -> 0), NaN mask."""
        mag = x & self._absmask
        nan = mag > self.pos_inf
        mag = np.where(mag < self._hidden, 0, mag)
        return np.where(x > self._absmask, -mag, mag), nan

    def _lt(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ka, na = self._key(a)
        kb, nb = self._key(b)
        return (ka < kb) & ~na & ~nb

    def _le(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ka, na = self._key(a)
        kb, nb = self._key(b)
        return (ka <= kb) & ~na & ~nb

    def _eq(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ka, na = self._key(a)
        kb, nb = self._key(b)
        return (ka == kb) & ~na & ~nb

    def lt(self, a, b) -> np.ndarray:
        """IEEE ordered ``a < b`` (False if either is NaN; subnormals equal zero)."""
        return self._run(self._lt, a, b, bool)

    def le(self, a, b) -> np.ndarray:
        """IEEE ordered ``a <= b`` (False if either is NaN; subnormals equal zero)."""
        return self._run(self._le, a, b, bool)

    def eq(self, a, b) -> np.ndarray:
        """IEEE ``a == b`` (False if either is NaN; -0 == +0 == subnormals)."""
        return self._run(self._eq, a, b, bool)

    def is_nan(self, a) -> np.ndarray:
        """True where the pattern is a NaN (any payload)."""
        return (self._bits(a) & self._absmask) > self.pos_inf

    # --------------------------------------------------------------- conversion
    def from_float(self, x) -> np.ndarray:
        """float64 values -> bit patterns, rounded RNE with the FTZ / overflow rules.

        Parameters
        ----------
        x : array_like of float, any shape
            Values (converted to float64 first). NaN -> canonical NaN.

        Returns
        -------
        np.ndarray of np.uint64, same shape as ``x``.
        """
        xf = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
        u = xf.reshape(-1).view(_I64).reshape(xf.shape)
        s = (u >> 63) & 1
        e64 = (u >> 52) & 0x7FF
        f64 = u & ((1 << 52) - 1)
        out = self._round_pack(s, f64 | (1 << 52), 53, e64 - 1023 + self.bias, False)
        out = np.where(e64 == 0, s << (self.width - 1), out)   # float64 zero / subnormal
        out = np.where(e64 == 0x7FF, self.pos_inf | (s << (self.width - 1)), out)
        out = np.where((e64 == 0x7FF) & (f64 != 0), self.nan, out)
        return self._u64(out)

    def to_float(self, bits) -> np.ndarray:
        """Bit patterns -> their exact float64 values (DAZ: subnormals read as signed zero).

        Parameters
        ----------
        bits : array_like of int, any shape

        Returns
        -------
        np.ndarray of np.float64, same shape.
        """
        x = self._bits(bits)
        s, e, f, z, inf, nan = self._fields(x)
        u = (s << 63) | ((e - self.bias + 1023) << 52) | (f << (52 - self.man_w))
        u = np.where(z, s << 63, u)
        u = np.where(inf, (s << 63) | (_I64(0x7FF) << 52), u)
        u = np.where(nan, _I64(0x7FF8) << 48, u)
        u = np.ascontiguousarray(u.astype(_I64))
        return u.reshape(-1).view(np.float64).reshape(u.shape)


FP32 = FloatFormat(8, 23)

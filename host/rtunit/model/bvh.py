"""Binned-SAH BVH builder and the packer into the device's scene-memory layout.

Builder
-------
``build_bvh`` is a top-down binned SAH builder in the style of Wald (2007): for every node the
triangle centroids are binned into ``bins`` equal slots of the centroid bounds on each of the
three axes, the SAH cost of the ``bins - 1`` planes between slots is evaluated on all axes, and
the cheapest plane is taken. A node becomes a leaf when it holds ``<= max_leaf`` triangles, or
when the SAH says a leaf is no more expensive than the best split (only for up to
``META_COUNT_MAX`` triangles, the most a leaf's meta word can count). Degenerate centroid
bounds (all centroids equal) fall back to an object-median split. The depth is bounded: a node
at depth ``d`` may only create children holding at most ``META_COUNT_MAX * 2**(max_depth-d-1)``
triangles, and an SAH split that violates this is replaced by a median split, so every leaf is
at depth ``<= max_depth`` (root = depth 0).

The build is level-synchronous: all nodes of one depth are split together with flat numpy
operations over their triangles (binning with ``bincount``/``ufunc.at``, the bin sweeps with
cumulative min/max, an O(n) stable partition), so the Python loop runs once per tree level, not
once per node.

Stack depth
-----------
With record 0 holding the root's children and one push per visited record at most, a tree of
depth ``D`` needs at most ``D - 1`` stack entries; :func:`max_depth_for_stack` gives the depth
bound for a device stack of ``STACK_DEPTH`` entries.

Packer
------
``pack`` writes node records and triangle records (docs/architecture.md, "Scene memory").
The triangle record depends on the intersector: ``"mt"`` stores ``p0 e1 e2 n`` (edges as the
float64 differences of the rounded vertices, each rounded once), ``"watertight"`` stores ``p0 p1 p2 n`` (every vertex
rounded once, so triangles that share a vertex store identical bits for it). Boxes are
computed in float64 from the triangle corners (both the mesh's and the corners the device's
record describes: ``p0 + e1``/``p0 + e2`` or ``p1``/``p2``) and rounded outward to the device
format.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..protocol import (
    META_COUNT_LSB,
    META_COUNT_MAX,
    META_INDEX_MASK,
    META_LEAF,
    NODE_WORDS,
    TRI_WORDS,
)

DEFAULT_STACK_DEPTH = 32
"""Stack depth assumed when the device's is not known (the INFO answer reports the real one)."""


class BVHError(Exception):
    """The scene cannot be built or packed within the layout's limits (one-line message)."""


def max_depth_for_stack(stack_depth: int) -> int:
    """Largest tree depth (root = 0) whose traversal never needs more than ``stack_depth``
    stack entries: ``stack_depth + 1``."""
    return int(stack_depth) + 1


# --------------------------------------------------------------------------------------------
# Float formats


class NumpyFP32:
    """IEEE binary32 via numpy with subnormals flushed to zero (after rounding).

    Stand-in for ``rtunit.model.softfloat.FP32`` with the same ``from_float`` interface.
    """

    name = "fp32"
    exp_w = 8
    man_w = 23

    def from_float(self, x) -> np.ndarray:
        """Round float64 values to nearest-even binary32; return the bit patterns (uint64)."""
        a = np.asarray(x, dtype=np.float64)
        with np.errstate(over="ignore", invalid="ignore"):
            bits = a.astype(np.float32).view(np.uint32).astype(np.uint64)
        ftz = (bits & np.uint64(0x7F800000)) == 0
        bits = np.where(ftz, bits & np.uint64(0x80000000), bits)
        nan = np.isnan(a)
        return np.where(nan, np.uint64(0x7FC00000), bits)


def default_format():
    """The device's fp32 format: ``rtunit.model.softfloat.FP32`` if available, else :class:`NumpyFP32`."""
    try:
        from .softfloat import FP32  # type: ignore

        return FP32
    except Exception:  # pragma: no cover - depends on the tree state
        return NumpyFP32()


def encode(fmt, x) -> np.ndarray:
    """``fmt.from_float`` applied elementwise; returns uint64 bit patterns of ``x``'s shape."""
    a = np.asarray(x, dtype=np.float64)
    try:
        out = np.asarray(fmt.from_float(a))
        if out.shape == a.shape:
            return out.astype(np.uint64)
    except Exception:
        pass
    flat = [int(fmt.from_float(float(v))) for v in a.ravel()]
    return np.asarray(flat, dtype=np.uint64).reshape(a.shape)


def decode(bits, exp_w: int, man_w: int) -> np.ndarray:
    """Float64 values of format bit patterns, as the device reads them (DAZ: exponent field 0
    reads as a signed zero).

    Parameters
    ----------
    bits : array of unsigned ints (any shape)
    exp_w, man_w : int
        Exponent and stored fraction widths (``exp_w <= 11``, ``man_w <= 52``).

    Returns
    -------
    float64 array of the same shape
    """
    b = np.asarray(bits).astype(np.uint64)
    man = (b & np.uint64((1 << man_w) - 1)).astype(np.float64)
    ex = ((b >> np.uint64(man_w)) & np.uint64((1 << exp_w) - 1)).astype(np.int64)
    neg = ((b >> np.uint64(man_w + exp_w)) & np.uint64(1)) != 0
    bias = (1 << (exp_w - 1)) - 1
    emax = (1 << exp_w) - 1
    with np.errstate(over="ignore", invalid="ignore"):
        val = np.ldexp(1.0 + man / float(1 << man_w), np.clip(ex, 1, emax - 1) - bias)
    val = np.where(ex == 0, 0.0, val)
    val = np.where(ex == emax, np.where(man == 0, np.inf, np.nan), val)
    return np.where(neg, -val, val)


def _step(bits: np.ndarray, exp_w: int, man_w: int, up: bool) -> np.ndarray:
    """The next representable (non-subnormal) value above (``up``) or below each pattern."""
    b = np.asarray(bits).astype(np.uint64)
    sbit = np.uint64(1 << (exp_w + man_w))
    mag = b & (sbit - np.uint64(1))
    neg = (b & sbit) != 0
    inf = np.uint64(((1 << exp_w) - 1) << man_w)
    min_norm = np.uint64(1 << man_w)
    zero = mag < min_norm                                   # zeros and (DAZ) subnormals
    grow = ~neg if up else neg                              # moving away from zero
    grown = np.where(mag >= inf, mag, mag + np.uint64(1))   # inf stays inf
    shrunk = np.where(mag - np.uint64(1) < min_norm, np.uint64(0), mag - np.uint64(1))
    new_mag = np.where(grow, grown, np.where(mag == 0, mag, shrunk))
    out = np.where(neg, sbit | new_mag, new_mag)
    # From zero: up -> +min normal, down -> -min normal.
    from_zero = min_norm if up else (sbit | min_norm)
    return np.where(zero, from_zero, out)


def round_outward(fmt, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Format bit patterns of ``lo`` rounded down and ``hi`` rounded up (conservative).

    Each value is rounded to nearest with ``fmt.from_float``; where the rounded value (read as
    the device reads it) is not on the conservative side of the float64 input it is stepped one
    ulp outward.

    Returns
    -------
    lo_bits, hi_bits : uint64 arrays of the input shapes
    """
    ew, mw = fmt.exp_w, fmt.man_w
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    lb = encode(fmt, lo)
    hb = encode(fmt, hi)
    lb = np.where(decode(lb, ew, mw) > lo, _step(lb, ew, mw, up=False), lb)
    hb = np.where(decode(hb, ew, mw) < hi, _step(hb, ew, mw, up=True), hb)
    return lb, hb


def inf_bits(fmt, negative: bool = False) -> int:
    """Bit pattern of +inf (or -inf) in the format."""
    v = ((1 << fmt.exp_w) - 1) << fmt.man_w
    return v | (1 << (fmt.exp_w + fmt.man_w)) if negative else v


# --------------------------------------------------------------------------------------------
# BVH


@dataclass
class BVH:
    """A binary BVH over the faces of a mesh (node 0 is the root).

    Every node's triangles are the contiguous range ``order[start:start+count]``; inner nodes
    have ``left``/``right`` >= 0, leaves have ``left == right == -1``.

    Attributes
    ----------
    lo, hi : (M, 3) float64
        Node boxes (exact float64 bounds of the node's triangle corners).
    left, right : (M,) int64
    start, count : (M,) int64
    depth : (M,) int64
        Root = 0.
    order : (F,) int64
        Triangle permutation: ``order[k]`` is the face index stored as triangle record ``k``.
    params : dict
        The build parameters.
    build_seconds : float
    """

    lo: np.ndarray
    hi: np.ndarray
    left: np.ndarray
    right: np.ndarray
    start: np.ndarray
    count: np.ndarray
    depth: np.ndarray
    order: np.ndarray
    params: dict = field(default_factory=dict)
    build_seconds: float = 0.0

    @property
    def n_nodes(self) -> int:
        return int(self.left.shape[0])

    @property
    def is_leaf(self) -> np.ndarray:
        return self.left < 0

    @property
    def max_depth(self) -> int:
        return int(self.depth[self.is_leaf].max())

    def sah_cost(self) -> float:
        """SAH cost ``sum_inner Ct A/A_root + sum_leaf Ci n A/A_root`` of the tree."""
        ct = self.params.get("traversal_cost", 1.0)
        ci = self.params.get("intersect_cost", 1.0)
        area = _half_area(self.lo, self.hi)
        root = area[0] if area[0] > 0 else 1.0
        leaf = self.is_leaf
        return float((ct * area[~leaf].sum() + ci * (area[leaf] * self.count[leaf]).sum()) / root)

    def stats(self) -> dict:
        """Summary: nodes, leaves, inner, max_depth, avg/max leaf size, sah, build_seconds."""
        leaf = self.is_leaf
        return {
            "nodes": self.n_nodes,
            "leaves": int(leaf.sum()),
            "inner": int((~leaf).sum()),
            "max_depth": self.max_depth,
            "avg_leaf_size": float(self.count[leaf].mean()),
            "max_leaf_size": int(self.count[leaf].max()),
            "sah_cost": self.sah_cost(),
            "build_seconds": self.build_seconds,
        }


def _half_area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Half the surface area of boxes (..., 3); 0 for empty/inverted boxes."""
    d = np.maximum(hi - lo, 0.0)
    d = np.where(np.isfinite(d), d, 0.0)
    return d[..., 0] * d[..., 1] + d[..., 1] * d[..., 2] + d[..., 2] * d[..., 0]


def _seg_reduce(ufunc, values: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """``ufunc.reduceat`` over consecutive non-empty segments starting at ``offsets``."""
    return ufunc.reduceat(values, offsets, axis=0)


def build_bvh(vertices: np.ndarray, faces: np.ndarray, max_leaf: int = 4, bins: int = 16,
              max_depth: int = max_depth_for_stack(DEFAULT_STACK_DEPTH),
              traversal_cost: float = 1.0, intersect_cost: float = 1.0) -> BVH:
    """Build a binned-SAH BVH.

    Parameters
    ----------
    vertices : (V, 3) float
    faces : (F, 3) int
    max_leaf : int
        Nodes with at most this many triangles always become leaves (1..META_COUNT_MAX).
    bins : int
        SAH bins per axis (>= 2).
    max_depth : int
        Bound on the depth of every leaf (root = 0); see :func:`max_depth_for_stack`.
    traversal_cost, intersect_cost : float
        SAH constants: cost of visiting a node record and of one triangle test.

    Returns
    -------
    BVH

    Raises
    ------
    BVHError
        No triangles, bad parameters, or more triangles than ``META_COUNT_MAX * 2**max_depth``.
    """
    t_start = time.perf_counter()
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n_tris = f.shape[0]
    cap = META_COUNT_MAX
    if n_tris == 0:
        raise BVHError("cannot build a BVH over zero triangles")
    if not 1 <= max_leaf <= cap:
        raise BVHError(f"max_leaf must be in 1..{cap}, got {max_leaf}")
    if bins < 2:
        raise BVHError(f"bins must be >= 2, got {bins}")
    if max_depth < 0:
        raise BVHError(f"max_depth must be >= 0, got {max_depth}")
    if max_depth < 60 and n_tris > cap << max_depth:
        raise BVHError(f"{n_tris} triangles do not fit a tree of depth {max_depth} "
                       f"with at most {cap} per leaf")
    if f.size and (f.min() < 0 or f.max() >= v.shape[0]):
        raise BVHError("face index out of range")
    if not np.isfinite(v[f]).all():
        raise BVHError("vertex coordinates are not all finite")

    corners = v[f]                                  # (F, 3, 3)
    tlo = corners.min(axis=1)
    thi = corners.max(axis=1)
    cen = 0.5 * (tlo + thi)
    ct, ci = float(traversal_cost), float(intersect_cost)
    B = int(bins)

    order = np.arange(n_tris, dtype=np.int64)
    # Output node arrays, filled per level.
    out_lo, out_hi, out_left, out_right = [], [], [], []
    out_start, out_count, out_depth = [], [], []
    # Frontier (all nodes of one depth): ids, ranges.
    f_id = np.array([0], dtype=np.int64)
    f_start = np.array([0], dtype=np.int64)
    f_count = np.array([n_tris], dtype=np.int64)
    n_nodes = 1
    d = 0
    while f_id.size:
        K = f_id.size
        total = int(f_count.sum())
        seg_off = np.concatenate([[0], np.cumsum(f_count)[:-1]])      # offset in the flat list
        seg = np.repeat(np.arange(K), f_count)                         # (T,) segment of element
        local = np.arange(total) - seg_off[seg]                        # position inside segment
        idx = f_start[seg] + local                                     # position in `order`
        e = order[idx]                                                 # face ids
        nlo = _seg_reduce(np.minimum, tlo[e], seg_off)
        nhi = _seg_reduce(np.maximum, thi[e], seg_off)
        ce = cen[e]
        clo = _seg_reduce(np.minimum, ce, seg_off)
        chi = _seg_reduce(np.maximum, ce, seg_off)

        leaf = (f_count <= max_leaf) | (d >= max_depth)
        split = ~leaf
        left = np.full(K, -1, dtype=np.int64)
        right = np.full(K, -1, dtype=np.int64)
        if split.any():
            sk = np.flatnonzero(split)                   # splitting segments
            in_split = split[seg]
            es = np.flatnonzero(in_split)                # their elements (flat positions)
            sseg = seg[es]
            # Map the segment id to its index among splitting segments.
            srank = np.full(K, -1, dtype=np.int64)
            srank[sk] = np.arange(sk.size)
            sr = srank[sseg]
            S = sk.size
            ext = chi[sk] - clo[sk]                                   # (S, 3)
            ok_axis = ext > 0
            with np.errstate(divide="ignore", invalid="ignore"):
                scale = np.where(ok_axis, B / ext, 0.0)
            binid = np.floor((ce[es] - clo[sseg]) * scale[sr]).astype(np.int64)
            np.clip(binid, 0, B - 1, out=binid)                       # (Ts, 3)
            elo, ehi = tlo[e[es]], thi[e[es]]
            cost = np.full((S, 3, B - 1), np.inf)
            cnt_l_all = np.zeros((S, 3, B - 1), dtype=np.int64)
            for a in range(3):
                key = sr * B + binid[:, a]
                cnt = np.bincount(key, minlength=S * B).reshape(S, B)
                blo = np.full((S * B, 3), np.inf)
                bhi = np.full((S * B, 3), -np.inf)
                np.minimum.at(blo, key, elo)
                np.maximum.at(bhi, key, ehi)
                blo = blo.reshape(S, B, 3)
                bhi = bhi.reshape(S, B, 3)
                llo = np.minimum.accumulate(blo, axis=1)[:, :-1]
                lhi = np.maximum.accumulate(bhi, axis=1)[:, :-1]
                rlo = np.minimum.accumulate(blo[:, ::-1], axis=1)[:, ::-1][:, 1:]
                rhi = np.maximum.accumulate(bhi[:, ::-1], axis=1)[:, ::-1][:, 1:]
                nl = np.cumsum(cnt, axis=1)[:, :-1]
                nr = f_count[sk][:, None] - nl
                c = _half_area(llo, lhi) * nl + _half_area(rlo, rhi) * nr
                cost[:, a, :] = np.where(ok_axis[:, a:a + 1] & (nl > 0) & (nr > 0), c, np.inf)
                cnt_l_all[:, a, :] = nl
            parea = _half_area(nlo[sk], nhi[sk])
            flat = cost.reshape(S, -1)
            best = np.argmin(flat, axis=1)
            best_raw = flat[np.arange(S), best]
            with np.errstate(divide="ignore", invalid="ignore"):
                best_cost = ct + ci * np.where(parea > 0, best_raw / parea, 0.0)
            best_axis = best // (B - 1)
            best_bin = best % (B - 1)
            n_seg = f_count[sk]
            nl_best = cnt_l_all.reshape(S, -1)[np.arange(S), best]
            degenerate = ~np.isfinite(best_raw)
            # SAH leaf: no more expensive than splitting, and countable in a meta word.
            sah_leaf = ~degenerate & (n_seg <= cap) & (ci * n_seg <= best_cost)
            budget = cap << max(max_depth - d - 1, 0) if max_depth - d - 1 < 60 else 1 << 62
            too_deep = np.maximum(nl_best, n_seg - nl_best) > budget
            median = (degenerate | too_deep) & ~sah_leaf
            # Segments turned into SAH leaves leave the split set.
            leaf[sk[sah_leaf]] = True
            keep = ~sah_leaf
            # Side and destination of every element of a splitting segment.
            loc = local[es]
            side = binid[np.arange(es.size), best_axis[sr]] > best_bin[sr]
            dest = np.empty(es.size, dtype=np.int64)
            # SAH partition: stable, lefts first.
            is_left = ~side
            cl = np.cumsum(is_left)
            cl_before = cl - is_left                                 # lefts before, global
            first = np.concatenate([[0], np.cumsum(n_seg)[:-1]])     # flat start per split seg
            lefts_before_seg = (cl_before[first] if es.size else np.zeros(0, np.int64))
            lpos = cl_before - lefts_before_seg[sr]                  # lefts before inside seg
            rpos = loc - lpos                                        # rights before inside seg
            dest[:] = np.where(is_left, lpos, nl_best[sr] + rpos)
            nl_final = nl_best.copy()
            if median.any():
                # Object median along the widest centroid axis (node box axis if degenerate).
                ext_n = np.where(ext.max(axis=1, keepdims=True) > 0, ext, nhi[sk] - nlo[sk])
                axis = np.argmax(ext_n, axis=1)
                m_el = median[sr]
                ms = np.flatnonzero(m_el)
                key_c = ce[es[ms], axis[sr[ms]]]
                perm = np.lexsort((loc[ms], key_c, sr[ms]))           # by seg, centroid, pos
                ranked = ms[perm]
                seg_first = np.concatenate([[0], np.cumsum(n_seg[median])[:-1]])
                mrank = np.full(S, -1, dtype=np.int64)
                mrank[np.flatnonzero(median)] = np.arange(int(median.sum()))
                r = np.arange(ms.size) - seg_first[mrank[sr[ranked]]]
                dest[ranked] = r
                nl_final = np.where(median, n_seg // 2, nl_final)
            # Rewrite `order` for the segments that split.
            sel = keep[sr]
            src = es[sel]
            order[f_start[sseg[sel]] + dest[sel]] = e[src]
            # Children.
            ks = sk[keep]
            nsplit = ks.size
            cid = n_nodes + 2 * np.arange(nsplit)
            left[ks] = cid
            right[ks] = cid + 1
            n_nodes += 2 * nsplit
            nlk = nl_final[keep]
            c_start = np.empty(2 * nsplit, dtype=np.int64)
            c_count = np.empty(2 * nsplit, dtype=np.int64)
            c_start[0::2] = f_start[ks]
            c_start[1::2] = f_start[ks] + nlk
            c_count[0::2] = nlk
            c_count[1::2] = f_count[ks] - nlk
            next_id = np.empty(2 * nsplit, dtype=np.int64)
            next_id[0::2] = cid
            next_id[1::2] = cid + 1
        else:
            next_id = c_start = c_count = np.zeros(0, dtype=np.int64)
        out_lo.append(nlo)
        out_hi.append(nhi)
        out_left.append(left)
        out_right.append(right)
        out_start.append(f_start)
        out_count.append(f_count)
        out_depth.append(np.full(K, d, dtype=np.int64))
        # Node ids of a level are consecutive and ascending, so concatenation is id order.
        f_id, f_start, f_count = next_id, c_start, c_count
        d += 1

    bvh = BVH(lo=np.concatenate(out_lo), hi=np.concatenate(out_hi),
              left=np.concatenate(out_left), right=np.concatenate(out_right),
              start=np.concatenate(out_start), count=np.concatenate(out_count),
              depth=np.concatenate(out_depth), order=order,
              params={"max_leaf": max_leaf, "bins": B, "max_depth": max_depth,
                      "traversal_cost": ct, "intersect_cost": ci})
    bvh.build_seconds = time.perf_counter() - t_start
    return bvh


# --------------------------------------------------------------------------------------------
# Packing


def _range_reduce(ufunc, values: np.ndarray, start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """``ufunc.reduce(values[s:s+c])`` for every (s, c) with c >= 1, vectorized."""
    pad = np.concatenate([values, values[:1]], axis=0)
    idx = np.empty(2 * start.size, dtype=np.int64)
    idx[0::2] = start
    idx[1::2] = start + count
    return ufunc.reduceat(pad, idx, axis=0)[0::2]


def record_order(bvh: BVH) -> np.ndarray:
    """Record index of every inner node (-1 for leaves), depth-first preorder, root = 0."""
    rec = np.full(bvh.n_nodes, -1, dtype=np.int64)
    if bvh.left[0] < 0:
        return rec
    left, right = bvh.left.tolist(), bvh.right.tolist()
    stack, k = [0], 0
    while stack:
        n = stack.pop()
        rec[n] = k
        k += 1
        r, l_ = right[n], left[n]
        if left[r] >= 0:
            stack.append(r)
        if left[l_] >= 0:
            stack.append(l_)
    return rec


INTERSECTORS = ("mt", "watertight")
"""Triangle record layouts :func:`pack` writes (the device's INFO ``intersector``)."""


def pack(bvh: BVH, vertices: np.ndarray, faces: np.ndarray, fmt=None,
         intersector: str = "mt") -> tuple[np.ndarray, np.ndarray]:
    """Pack a BVH and its triangles into device words.

    Parameters
    ----------
    bvh : BVH
    vertices : (V, 3) float
    faces : (F, 3) int
    fmt : float format, optional
        Object with ``from_float(float64 array) -> bits``, ``exp_w`` and ``man_w``; defaults to
        :func:`default_format`.
    intersector : {"mt", "watertight"}
        Triangle record layout: ``p0 e1 e2 n prim`` for Moller-Trumbore, ``p0 p1 p2 n prim``
        for the watertight test (n = e1 x e2 of the device's vertices either way).

    Returns
    -------
    node_words : (n_records * NODE_WORDS,) uint32
    tri_words : (F * TRI_WORDS,) uint32
    """
    if intersector not in INTERSECTORS:
        raise BVHError(f"unknown intersector {intersector!r}; choose from {', '.join(INTERSECTORS)}")
    fmt = default_format() if fmt is None else fmt
    ew, mw = fmt.exp_w, fmt.man_w
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n_tris = f.shape[0]
    if bvh.order.size != n_tris:
        raise BVHError(f"BVH covers {bvh.order.size} triangles, mesh has {n_tris}")
    if n_tris - 1 > META_INDEX_MASK:
        raise BVHError(f"{n_tris} triangles exceed the {META_INDEX_MASK + 1} a meta word indexes")

    # Triangle records, in BVH order.
    c = v[f[bvh.order]]                                   # (F, 3, 3)
    p0 = encode(fmt, c[:, 0])
    if intersector == "mt":
        # edges of the rounded vertices (float64 difference, rounded once): every triangle
        # sees a shared vertex at the same rounded position, so neighbours' corners agree
        # (exactly wherever the difference of the rounded vertices is representable, as far
        # from the origin); edges of the unrounded vertices left gaps of up to an ulp of the
        # coordinates along every shared edge (docs/numerics.md)
        cr = decode(encode(fmt, c), ew, mw)
        w1 = encode(fmt, cr[:, 1] - cr[:, 0])              # e1
        w2 = encode(fmt, cr[:, 2] - cr[:, 0])              # e2
    else:
        w1 = encode(fmt, c[:, 1])                          # p1
        w2 = encode(fmt, c[:, 2])                          # p2
    p0f, w1f, w2f = decode(p0, ew, mw), decode(w1, ew, mw), decode(w2, ew, mw)
    if not (np.isfinite(p0f).all() and np.isfinite(w1f).all() and np.isfinite(w2f).all()):
        raise BVHError(f"vertex coordinates overflow the device float format "
                       f"(exp_w={ew}, man_w={mw})")
    if intersector == "mt":
        dev = np.stack([p0f, p0f + w1f, p0f + w2f], axis=1)   # the corners the device sees
        n = encode(fmt, np.cross(w1f, w2f))
    else:
        dev = np.stack([p0f, w1f, w2f], axis=1)
        n = encode(fmt, np.cross(w1f - p0f, w2f - p0f))
    tri = np.empty((n_tris, TRI_WORDS), dtype=np.uint64)
    tri[:, 0:3], tri[:, 3:6], tri[:, 6:9], tri[:, 9:12] = p0, w1, w2, n
    tri[:, 12] = bvh.order.astype(np.uint64)
    tri_words = tri.astype(np.uint32).reshape(-1)

    # Per-record-triangle bounds: the mesh corners and the device's corners.
    allc = np.concatenate([c, dev], axis=1)
    with np.errstate(invalid="ignore"):
        tlo = np.nanmin(allc, axis=1)
        thi = np.nanmax(allc, axis=1)
    blo = _range_reduce(np.minimum, tlo, bvh.start, bvh.count)     # (M, 3)
    bhi = _range_reduce(np.maximum, thi, bvh.start, bvh.count)
    lo_b, hi_b = round_outward(fmt, blo, bhi)

    rec = record_order(bvh)
    leaf = bvh.is_leaf
    leaf_meta = (np.uint64(META_LEAF) | bvh.start.astype(np.uint64)
                 | (bvh.count.astype(np.uint64) << np.uint64(META_COUNT_LSB)))
    meta = np.where(leaf, leaf_meta, np.uint64(0))
    if leaf.any() and int(bvh.count[leaf].max()) > META_COUNT_MAX:
        raise BVHError(f"a leaf holds {int(bvh.count[leaf].max())} triangles, "
                       f"more than {META_COUNT_MAX}")
    box = np.empty((bvh.n_nodes, 6), dtype=np.uint64)
    box[:, 0::2] = lo_b
    box[:, 1::2] = hi_b

    if leaf[0]:
        n_rec = 1
        words = np.empty((1, NODE_WORDS), dtype=np.uint64)
        words[0, 0:6] = box[0]
        words[0, 6:12] = [inf_bits(fmt), inf_bits(fmt, True)] * 3
        words[0, 12] = meta[0]
        words[0, 13] = np.uint64(META_LEAF)
    else:
        inner = np.flatnonzero(~leaf)
        n_rec = inner.size
        if n_rec - 1 > META_INDEX_MASK:
            raise BVHError(f"{n_rec} node records exceed the {META_INDEX_MASK + 1} a meta word "
                           "indexes")
        kids = np.stack([bvh.left[inner], bvh.right[inner]], axis=1)      # (R, 2)
        kmeta = np.where(leaf[kids], meta[kids], rec[kids].astype(np.uint64))
        words = np.empty((n_rec, NODE_WORDS), dtype=np.uint64)
        r = rec[inner]
        words[r, 0:6] = box[kids[:, 0]]
        words[r, 6:12] = box[kids[:, 1]]
        words[r, 12] = kmeta[:, 0]
        words[r, 13] = kmeta[:, 1]
    return words.astype(np.uint32).reshape(-1), tri_words


def index_triangles(tri_words) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Watertight triangle records as the indexed layout (fw/protocol.toml ``[ilayout]``).

    The vertices of ``p0 p1 p2 n prim`` records are device words already, so the layout is
    exact: equal vertex words become one vertex (numbered in order of first use, so that
    triangles near in the BVH share vertex cache lines), and each record becomes its three
    vertex indices. The device (rtl/mem/rt_tri_gather.v) expands record i back to
    ``p0 p1 p2``, ``n = 0`` (the watertight test does not read it), ``prim = i``:
    :func:`expand_indexed`.

    Parameters
    ----------
    tri_words : (T * TRI_WORDS,) or (T, TRI_WORDS) uint32
        Watertight triangle records (:func:`pack` with ``intersector="watertight"``).

    Returns
    -------
    idx_words : (T * TRI_IWORDS,) uint32
        The index records: indices k = 0, 1, 2 at bits ``k * VTX_INDEX_BITS`` of each
        record's 64-bit little-endian word pair.
    vtx_words : (V * VTX_WORDS,) uint32
        x y z of every distinct vertex.
    prim : (T,) int64
        The primitive of each record (its ``prim`` word): what a device hit's ``prim``
        (the record index) maps to.
    """
    from ..protocol import TRI_IWORDS, VTX_INDEX_BITS, VTX_WORDS

    t = np.asarray(tri_words, dtype=np.uint32).reshape(-1, TRI_WORDS)
    corners = np.ascontiguousarray(t[:, :3 * VTX_WORDS]).reshape(-1, VTX_WORDS)   # (3T, 3)
    keys = corners.view(np.dtype((np.void, 4 * VTX_WORDS))).reshape(-1)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    rank = np.empty(first.size, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)   # order of first use
    idx = rank[inverse.reshape(-1)].reshape(-1, 3)
    if first.size > 1 << VTX_INDEX_BITS:
        raise BVHError(f"{first.size} vertices exceed the {1 << VTX_INDEX_BITS} an index "
                       "record addresses")
    vtx = np.empty((first.size, VTX_WORDS), dtype=np.uint32)
    vtx[rank] = corners[first]
    packed = np.zeros(len(t), dtype=np.uint64)
    for k in range(3):
        packed |= idx[:, k].astype(np.uint64) << np.uint64(k * VTX_INDEX_BITS)
    pair = np.stack([packed & np.uint64(0xFFFFFFFF), packed >> np.uint64(32)], axis=1)
    idx_words = np.zeros((len(t), TRI_IWORDS), dtype=np.uint32)
    idx_words[:, :2] = pair.astype(np.uint32)
    return idx_words.reshape(-1), vtx.reshape(-1), t[:, TRI_WORDS - 1].astype(np.int64)


def expand_indexed(idx_words, vtx_words) -> np.ndarray:
    """The triangle records an indexed scene's device traces (what rt_tri_gather answers).

    Parameters
    ----------
    idx_words : (T * TRI_IWORDS,) uint32
    vtx_words : (V * VTX_WORDS,) uint32

    Returns
    -------
    (T * TRI_WORDS,) uint32
        Record i: the three vertices, ``n = 0``, ``prim = i``.
    """
    from ..protocol import TRI_IWORDS, VTX_INDEX_BITS, VTX_WORDS

    iw = np.asarray(idx_words, dtype=np.uint32).reshape(-1, TRI_IWORDS).astype(np.uint64)
    vtx = np.asarray(vtx_words, dtype=np.uint32).reshape(-1, VTX_WORDS)
    packed = iw[:, 0] | (iw[:, 1] << np.uint64(32))
    mask = np.uint64((1 << VTX_INDEX_BITS) - 1)
    out = np.zeros((len(iw), TRI_WORDS), dtype=np.uint32)
    for k in range(3):
        vi = ((packed >> np.uint64(k * VTX_INDEX_BITS)) & mask).astype(np.int64)
        if vi.size and vi.max() >= len(vtx):
            raise BVHError(f"an index record names vertex {int(vi.max())} of {len(vtx)}")
        out[:, VTX_WORDS * k:VTX_WORDS * (k + 1)] = vtx[vi]
    out[:, TRI_WORDS - 1] = np.arange(len(iw), dtype=np.uint32)
    return out.reshape(-1)


@dataclass
class PackedScene:
    """A scene ready for the device.

    Attributes
    ----------
    node_words : (n_records * NODE_WORDS,) uint32
    tri_words : (n_tris * TRI_WORDS,) uint32
    n_records, n_tris, depth : int
        Depth = maximum leaf depth of the tree (root = 0); traversal needs ``depth - 1``
        stack entries at most.
    build_seconds : float
        BVH build plus packing time.
    fmt : the float format packed into
    intersector : str
        The triangle record layout (``"mt"`` or ``"watertight"``).
    quantized : bool
        ``node_words`` is the q16 layout (3 + 8 * n_records words, rtunit.model.quant).
    stats : dict
        :meth:`BVH.stats` of the tree.
    bvh : BVH
    """

    node_words: np.ndarray
    tri_words: np.ndarray
    n_records: int
    n_tris: int
    depth: int
    build_seconds: float
    fmt: object = None
    stats: dict = field(default_factory=dict)
    bvh: BVH | None = None
    intersector: str = "mt"
    quantized: bool = False


def scene_words(mesh, fmt=None, max_leaf: int = 4, bins: int = 16,
                stack_depth: int = DEFAULT_STACK_DEPTH, max_depth: int | None = None,
                intersector: str = "mt", quantized: bool = False) -> PackedScene:
    """Build and pack a mesh for a device.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh (anything with ``vertices`` and ``faces``)
    fmt : float format, optional (default :func:`default_format`)
    max_leaf, bins : int
        Builder parameters (see :func:`build_bvh`).
    stack_depth : int
        The device's traversal stack depth; the tree depth is bounded so it never overflows.
    max_depth : int, optional
        Explicit depth bound (overrides ``stack_depth``).
    intersector : {"mt", "watertight"}
        Triangle record layout of the device's intersector (see :func:`pack`).
    quantized : bool
        Store the node boxes as q16 grid indices (:func:`rtunit.model.quant.quantize_nodes`: a
        3-word scene header, then 8-word records); needs ``fmt`` fp32.

    Returns
    -------
    PackedScene
    """
    fmt = default_format() if fmt is None else fmt
    t0 = time.perf_counter()
    md = max_depth_for_stack(stack_depth) if max_depth is None else max_depth
    bvh = build_bvh(mesh.vertices, mesh.faces, max_leaf=max_leaf, bins=bins, max_depth=md)
    nw, tw = pack(bvh, mesh.vertices, mesh.faces, fmt, intersector=intersector)
    n_records = nw.size // NODE_WORDS
    if quantized:
        from . import quant
        if (fmt.exp_w, fmt.man_w) != (8, 23):
            raise ValueError("quantized boxes need the fp32 format")
        nw = quant.quantize_nodes(nw)
    return PackedScene(node_words=nw, tri_words=tw, n_records=n_records,
                       n_tris=tw.size // TRI_WORDS, depth=bvh.max_depth,
                       build_seconds=time.perf_counter() - t0, fmt=fmt, stats=bvh.stats(),
                       bvh=bvh, intersector=intersector, quantized=quantized)


def validate_scene(node_words, n_records: int, n_tris: int, node_capacity: int | None = None,
                   tri_capacity: int | None = None) -> None:
    """Check a packed scene before it is uploaded, so a malformed one cannot mislead the core.

    Checks (vectorized over the meta words): the counts are within the capacities; every inner
    child points at a record ``1 .. n_records-1`` (never the root), every record is the child
    of at most one parent, and the records reachable from the root form a tree (so no cycle
    can be entered: each record is reached once at most); every leaf's triangles
    ``first .. first+count-1`` exist. A scene this accepts visits each record at most once per
    ray, within rt_core's step budget.

    Parameters
    ----------
    node_words : (n_records * NODE_WORDS,) or (QHEADER_WORDS + n_records * QNODE_WORDS,) uint32
        Float or quantized (q16) node memory image.
    n_records, n_tris : int
        The counts the scene will be declared with.
    node_capacity, tri_capacity : int, optional
        The device's capacities (INFO); not checked when None.

    Raises
    ------
    BVHError
        One line naming the first offending record.
    """
    from ..protocol import QHEADER_WORDS, QNODE_WORDS

    nodes = np.asarray(node_words, dtype=np.uint32).reshape(-1)
    n_records, n_tris = int(n_records), int(n_tris)
    if n_records < 1:
        raise BVHError("a scene needs at least one node record")
    if node_capacity is not None and n_records > node_capacity:
        raise BVHError(f"{n_records} node records exceed the device's {node_capacity}")
    if tri_capacity is not None and n_tris > tri_capacity:
        raise BVHError(f"{n_tris} triangles exceed the device's {tri_capacity}")
    if nodes.size == n_records * NODE_WORDS:
        meta = nodes.reshape(n_records, NODE_WORDS)[:, 12:14]
    elif nodes.size == QHEADER_WORDS + n_records * QNODE_WORDS:
        meta = nodes[QHEADER_WORDS:].reshape(n_records, QNODE_WORDS)[:, 6:8]
    else:
        raise BVHError(f"{nodes.size} node words do not hold {n_records} records")
    meta = meta.astype(np.int64)
    leaf = (meta & META_LEAF) != 0
    idx = meta & META_INDEX_MASK
    count = (meta >> META_COUNT_LSB) & META_COUNT_MAX
    bad_leaf = leaf & (count > 0) & (idx + count > n_tris)
    if bad_leaf.any():
        r = int(np.nonzero(bad_leaf.any(axis=1))[0][0])
        raise BVHError(f"node record {r}: a leaf's triangles lie beyond the {n_tris} declared")
    inner = ~leaf
    bad_ptr = inner & ((idx < 1) | (idx >= n_records))
    if bad_ptr.any():
        r = int(np.nonzero(bad_ptr.any(axis=1))[0][0])
        raise BVHError(f"node record {r}: a child points at record "
                       f"{int(idx[r][bad_ptr[r]][0])} (valid: 1..{n_records - 1}; the root "
                       f"is never a child)")
    children = idx[inner]
    parents = np.bincount(children, minlength=n_records)
    if (parents > 1).any():
        r = int(np.nonzero(parents > 1)[0][0])
        raise BVHError(f"node record {r} is the child of {int(parents[r])} records (a BVH is a "
                       f"tree)")
    # every record has at most one parent and the root none: walking from the root reaches
    # each record once, level by level; a record left over is on a cycle of its own
    seen = np.zeros(n_records, dtype=bool)
    frontier = np.array([0])
    while len(frontier):
        seen[frontier] = True
        kids = np.where(inner[frontier], idx[frontier], -1).reshape(-1)
        frontier = kids[kids >= 0]
    if not seen.all():
        r = int(np.nonzero(~seen)[0][0])
        raise BVHError(f"node record {r} is not reachable from the root (a cycle or a detached "
                       f"record)")

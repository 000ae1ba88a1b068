"""Bit-exact golden model of rt_core: traversal and intersection as the RTL runs them.

Every arithmetic step is one rounded operation of the device's float format
(:class:`rtunit.model.softfloat.FloatFormat`), applied in the order docs/architecture.md specifies,
so results (hit, t, u, v, prim) and the per-ray step counts (node records visited, triangle
tests run) match the RTL bit for bit. Rays are processed as a wavefront: every loop iteration
advances all active rays by one traversal step with numpy array operations.

Two intersectors share the traversal: ``intersector="mt"`` (Moller-Trumbore on
``p0 e1 e2 n`` records, rtl/core/rt_tri.v) and ``intersector="watertight"`` (Woop, Benthin and
Wald's watertight test on ``p0 p1 p2 n`` records, rtl/core/rt_tri_wt.v). The box test is
conservative: each child's exit distance is multiplied by :func:`box_widen` before the
comparison (docs/arithmetic.md, "Conservative box test").

Functions
---------
trace(node_words, tri_words, rays, fmt, intersector="mt") -> HIT_DTYPE array
    Trace a batch of rays given as device words.
box_test, tri_test, tri_test_wt, shear_setup
    The units on their own (what tests/rtl/test_rt_units.py compares the RTL units with).
rays_to_words(rays, fmt, any_hit=False) -> structured RAY_DTYPE array
hits_from_words(hits, fmt) -> dict of float arrays
"""

from __future__ import annotations

import numpy as np

from .. import protocol as P
from .softfloat import FP32, FloatFormat

U64 = np.uint64


def rays_to_words(rays: np.ndarray, fmt: FloatFormat = FP32, any_hit: bool = False,
                  ids: np.ndarray | None = None) -> np.ndarray:
    """Convert float rays to wire records.

    Parameters
    ----------
    rays : (N, 8) float array
        ox oy oz dx dy dz tmin tmax.
    fmt : FloatFormat
        Device float format (values are rounded to nearest-even, subnormals flushed).
    any_hit : bool
        Set the ANY_HIT flag on every ray.
    ids : (N,) int array, optional
        Ray ids; defaults to 0..N-1.

    Returns
    -------
    (N,) ndarray of RAY_DTYPE
    """
    rays = np.asarray(rays, dtype=np.float64)
    if rays.ndim != 2 or rays.shape[1] != 8:
        raise ValueError(f"rays must have shape (N, 8), got {rays.shape}")
    out = np.zeros(len(rays), dtype=P.RAY_DTYPE)
    bits = fmt.from_float(rays).astype(np.uint32)
    for k, name in enumerate(("ox", "oy", "oz", "dx", "dy", "dz", "tmin", "tmax")):
        out[name] = bits[:, k]
    out["id"] = np.arange(len(rays), dtype=np.uint32) if ids is None else ids
    out["flags"] = P.RAY_ANY_HIT if any_hit else 0
    return out


def hits_from_words(hits: np.ndarray, fmt: FloatFormat = FP32) -> dict:
    """Decode HIT_DTYPE records into user arrays.

    Returns
    -------
    dict with ``hit`` (N,) bool, ``t``/``u``/``v`` (N,) float32 (t = inf on a miss),
    ``prim`` (N,) int64 (-1 on a miss), ``nodes``/``tris`` (N,) int64, ``flags`` (N,) uint8
    (the [hit_flags] bits of fw/protocol.toml) and ``overflow``, ``invalid``, ``budget`` (N,)
    bool (its bits decoded).
    """
    hit = (hits["flags"] & P.HIT_FLAG) != 0
    res = {"hit": hit}
    for name in ("t", "u", "v"):
        res[name] = fmt.to_float(hits[name].astype(U64)).astype(np.float32)
    res["t"] = np.where(hit, res["t"], np.float32(np.inf))
    res["prim"] = np.where(hit, hits["prim"].astype(np.int64), -1)
    res["nodes"] = hits["nodes"].astype(np.int64)
    res["tris"] = hits["tris"].astype(np.int64)
    res["flags"] = hits["flags"].astype(np.uint8)
    for name in ("overflow", "invalid", "budget"):
        res[name] = (hits["flags"] & P.SPEC["hit_flags"][name.upper()]) != 0
    return res


def ray_fields(rays: np.ndarray):
    """The bit patterns of RAY_DTYPE records as arrays.

    Returns
    -------
    o, d : (N, 3) uint64; tmin, tmax : (N,) uint64
    """
    g = lambda k: rays[k].astype(U64)  # noqa: E731
    return (np.stack([g("ox"), g("oy"), g("oz")], axis=1),
            np.stack([g("dx"), g("dy"), g("dz")], axis=1), g("tmin"), g("tmax"))


class _Ray:
    """Per-ray state arrays of a wavefront (all (N,) or (N, k))."""


INTERSECTORS = ("mt", "watertight")


def trace(node_words: np.ndarray, tri_words: np.ndarray, rays: np.ndarray,
          fmt: FloatFormat = FP32, stack_depth: int = 32, intersector: str = "mt",
          widen_boxes: bool = True, quantized: bool = False,
          step_budget: int = 65535) -> np.ndarray:
    """Trace rays exactly as rt_core does.

    Parameters
    ----------
    node_words : (14*R,) uint32
        Node memory image (R records).
    tri_words : (13*T,) uint32
        Triangle memory image.
    rays : (N,) RAY_DTYPE
        Ray records (float fields hold device-format bit patterns).
    fmt : FloatFormat
    stack_depth : int
        Traversal stack entries (the core's STACK_DEPTH).
    intersector : {"mt", "watertight"}
        The core's INTERSECTOR (0 = mt, 1 = watertight); the triangle memory must be packed
        for the same one (:func:`rtunit.model.bvh.pack`).
    quantized : bool
        ``node_words`` is a q16 image (rt_core QBOX=1): traced on the exact fp32 boxes it
        stands for (:func:`rtunit.model.quant.dequantize_nodes`, what rt_q2f computes).
    widen_boxes : bool
        Multiply box exit distances by :func:`box_widen` (what the RTL does). ``False`` runs
        the plain, non-conservative slab test; it exists only to measure what the widening
        buys and matches no RTL configuration.
    step_budget : int
        Node records one ray may visit (rt_core STEP_BUDGET; ``rtunit_top`` sets it to the
        node capacity, at most 65535): a ray that would visit one more ends with the BUDGET
        flag and the closest hit found so far.

    Returns
    -------
    (N,) HIT_DTYPE
        One result per ray, in input order.
    """
    if intersector not in INTERSECTORS:
        raise ValueError(f"unknown intersector {intersector!r}; choose from {', '.join(INTERSECTORS)}")
    f = fmt
    if quantized:
        from .quant import dequantize_nodes
        node_words = dequantize_nodes(node_words)
    nodes_mem = np.asarray(node_words, dtype=np.uint32).reshape(-1, P.NODE_WORDS).astype(U64)
    tris_mem = np.asarray(tri_words, dtype=np.uint32).reshape(-1, P.TRI_WORDS).astype(U64)
    n = len(rays)
    o, d, tmin, tbest = ray_fields(rays)
    any_hit = (rays["flags"].astype(np.int64) & P.RAY_ANY_HIT) != 0
    invalid = invalid_rays(f, o, d, tmin, tbest)
    one = U64(f.one)
    inv = f.div(np.full((n, 3), one, dtype=U64), d)
    shear = shear_setup(f, d) if intersector == "watertight" else None

    hit = np.zeros(n, dtype=bool)
    overflow = np.zeros(n, dtype=bool)
    budget = np.zeros(n, dtype=bool)
    res_t = np.zeros(n, dtype=U64)
    res_u = np.zeros(n, dtype=U64)
    res_v = np.zeros(n, dtype=U64)
    res_prim = np.zeros(n, dtype=U64)
    cnt_nodes = np.zeros(n, dtype=np.int64)
    cnt_tris = np.zeros(n, dtype=np.int64)
    stack_node = np.zeros((n, stack_depth), dtype=np.int64)
    stack_tn = np.zeros((n, stack_depth), dtype=U64)
    sp = np.zeros(n, dtype=np.int64)
    node = np.zeros(n, dtype=np.int64)
    active = ~invalid
    leaf_bit = U64(P.META_LEAF)
    idx_mask = U64(P.META_INDEX_MASK)

    while active.any():
        a = np.nonzero(active)[0]
        over = cnt_nodes[a] >= step_budget          # the next fetch would exceed the budget
        budget[a[over]] = True
        active[a[over]] = False
        a = a[~over]
        if len(a) == 0:
            break
        rec = nodes_mem[node[a]]                      # (A, 14)
        cnt_nodes[a] += 1
        tn_c, box_c = box_test(f, rec, o[a], inv[a], tmin[a], tbest[a], widen=widen_boxes)
        hit_c = []
        for c in range(2):
            meta = rec[:, 12 + c]
            is_leaf = (meta & leaf_bit) != 0
            count = ((meta >> U64(P.META_COUNT_LSB)) & U64(P.META_COUNT_MAX)).astype(np.int64)
            hit_c.append(box_c[c] & (~is_leaf | (count > 0)))   # an empty leaf is never hit
        meta0, meta1 = rec[:, 12], rec[:, 13]
        first1 = f.lt(tn_c[1], tn_c[0])               # child 1 is nearer (ties: child 0)
        metas = (np.where(first1, meta1, meta0), np.where(first1, meta0, meta1))
        hits_o = (np.where(first1, hit_c[1], hit_c[0]), np.where(first1, hit_c[0], hit_c[1]))
        tns_o = (np.where(first1, tn_c[1], tn_c[0]), np.where(first1, tn_c[0], tn_c[1]))

        done = np.zeros(len(a), dtype=bool)
        # Leaves, nearer first.
        for k in range(2):
            m = metas[k]
            leaf = hits_o[k] & ((m & leaf_bit) != 0)
            first = (m & idx_mask).astype(np.int64)
            count = ((m >> U64(P.META_COUNT_LSB)) & U64(P.META_COUNT_MAX)).astype(np.int64)
            count = np.where(leaf, count, 0)
            for j in range(int(count.max()) if len(count) else 0):
                sel = np.nonzero((j < count) & ~done)[0]
                if len(sel) == 0:
                    break
                ra = a[sel]
                cnt_tris[ra] += 1
                tri = tris_mem[first[sel] + j]
                if shear is None:
                    h, t, u, v = _tri_test(f, tri, o[ra], d[ra], tmin[ra], tbest[ra])
                else:
                    h, t, u, v = _tri_test_wt(f, tri, o[ra], tmin[ra], tbest[ra],
                                              tuple(x[ra] for x in shear))
                hs = sel[h]
                rh = a[hs]
                tbest[rh] = t[h]
                res_t[rh] = t[h]
                res_u[rh] = u[h]
                res_v[rh] = v[h]
                res_prim[rh] = tri[h, 12]
                hit[rh] = True
                done[hs[any_hit[rh]]] = True
        # Inner children.
        inner0 = hits_o[0] & ((metas[0] & leaf_bit) == 0) & ~done
        inner1 = hits_o[1] & ((metas[1] & leaf_bit) == 0) & ~done
        both = inner0 & inner1
        # push the farther one
        pb = np.nonzero(both)[0]
        full = sp[a[pb]] >= stack_depth
        overflow[a[pb[full]]] = True
        ok = pb[~full]
        ro = a[ok]
        stack_node[ro, sp[ro]] = (metas[1][ok] & idx_mask).astype(np.int64)
        stack_tn[ro, sp[ro]] = tns_o[1][ok]
        sp[ro] += 1
        nxt = np.where(inner0, (metas[0] & idx_mask).astype(np.int64),
                       (metas[1] & idx_mask).astype(np.int64))
        descend = inner0 | inner1
        node[a[descend]] = nxt[descend]
        # rays that neither descend nor finished pop
        popping = a[~descend & ~done]
        active[a[done]] = False
        while len(popping):
            empty = sp[popping] == 0
            active[popping[empty]] = False
            p = popping[~empty]
            sp[p] -= 1
            ent_node = stack_node[p, sp[p]]
            ent_tn = stack_tn[p, sp[p]]
            cull = f.lt(tbest[p], ent_tn)
            node[p[~cull]] = ent_node[~cull]
            popping = p[cull]

    out = np.zeros(n, dtype=P.HIT_DTYPE)
    out["id"] = rays["id"]
    hf = P.SPEC["hit_flags"]
    out["flags"] = (np.where(hit, P.HIT_FLAG, 0) | np.where(overflow, hf["OVERFLOW"], 0)
                    | np.where(invalid, hf["INVALID"], 0) | np.where(budget, hf["BUDGET"], 0))
    out["t"] = np.where(hit, res_t, U64(f.pos_inf)).astype(np.uint32)
    out["u"] = np.where(hit, res_u, 0).astype(np.uint32)
    out["v"] = np.where(hit, res_v, 0).astype(np.uint32)
    out["prim"] = np.where(hit, res_prim, U64(0xFFFFFFFF)).astype(np.uint32)
    out["nodes"] = np.minimum(cnt_nodes, 0xFFFF)
    out["tris"] = np.minimum(cnt_tris, 0xFFFF)
    return out


def invalid_rays(f: FloatFormat, o: np.ndarray, d: np.ndarray, tmin: np.ndarray,
                 tmax: np.ndarray) -> np.ndarray:
    """Rays rt_core answers with an INVALID miss without traversing (its S_CHECK state).

    Invalid: a NaN or infinite origin or direction component, a zero direction (every
    exponent field zero: subnormals read as zero), a NaN ``tmin``/``tmax``, or
    ``tmax < tmin`` (ordered compare).

    Parameters
    ----------
    o, d : (N, 3) uint64
        Origin and direction bit patterns.
    tmin, tmax : (N,) uint64

    Returns
    -------
    (N,) bool
    """
    emax = U64((1 << f.exp_w) - 1)
    exp = lambda x: (np.asarray(x, dtype=U64) >> U64(f.man_w)) & emax  # noqa: E731
    nonfinite = (exp(o) == emax).any(axis=1) | (exp(d) == emax).any(axis=1)
    d_zero = (exp(d) == 0).all(axis=1)
    return nonfinite | d_zero | f.is_nan(tmin) | f.is_nan(tmax) | f.lt(tmax, tmin)


def box_widen(f: FloatFormat) -> int:
    """Bit pattern of the box widening constant ``K = 1 + 4 * 2**-man_w``.

    ``K`` is ``1 + 2*gamma(3)`` rounded up to the format, with ``u = 2**-(man_w+1)`` and
    ``gamma(n) = n*u / (1 - n*u)``: ``2*gamma(3) = 6u / (1 - 3u)`` is ``3 / (1 - 3u)`` units of
    ``ulp(1) = 2u``, strictly between 3 and 4 for every ``man_w >= 3``, so the smallest
    representable value at or above it is ``1 + 4 ulp(1)`` (fraction field 4).
    """
    if f.man_w < 3:
        raise ValueError("box widening needs man_w >= 3")
    return int(f.one) + 4


def box_widen_lo(f: FloatFormat) -> int:
    """Bit pattern of the widening constant for negative exit distances, ``1 - 7u``.

    ``u = 2**-(man_w+1)`` is the spacing just below 1, and ``1 - 7u`` the largest value at or
    below ``1 - 2*gamma(3) = 1 - 6u/(1-3u)``: a negative ``tf`` times it moves towards zero,
    i.e. away from the entry, as ``tf * K`` does for a positive one.
    """
    if f.man_w < 3:
        raise ValueError("box widening needs man_w >= 3")
    return ((f.bias - 1) << f.man_w) | ((1 << f.man_w) - 7)


def box_test(f: FloatFormat, rec: np.ndarray, o: np.ndarray, inv: np.ndarray,
             tmin: np.ndarray, tbest: np.ndarray, widen: bool = True):
    """Slab test of a node record's two child boxes, exactly as rt_box computes it.

    Parameters
    ----------
    rec : (M, >=12) uint64
        Node records; words 0..11 are c0.lo_x c0.hi_x c0.lo_y ... c1.hi_z.
    o, inv : (M, 3) uint64
        Ray origin and 1/d bit patterns.
    tmin, tbest : (M,) uint64
        The interval the boxes are clipped to.
    widen : bool
        Conservative test (the RTL's): the exit distance ``tf`` is multiplied by
        :func:`box_widen` (by :func:`box_widen_lo` when its sign bit is set) before the
        comparison. ``False`` only for comparisons.

    Returns
    -------
    tn : tuple of two (M,) uint64
        Entry distance of child 0 and child 1.
    hit : tuple of two (M,) bool
        ``!(tf*K < tn)`` per child (a NaN interval end counts as a hit).
    """
    kw, kw_lo = U64(box_widen(f)), U64(box_widen_lo(f))
    sign = U64(1 << (f.width - 1))
    inv_neg = ((inv >> U64(f.width - 1)) & U64(1)) == 1
    tn_c, hit_c = [], []
    for c in range(2):
        tn = np.array(tmin, dtype=U64, copy=True)
        tf = np.array(tbest, dtype=U64, copy=True)
        for ax in range(3):
            lo = rec[:, 6 * c + 2 * ax]
            hi = rec[:, 6 * c + 2 * ax + 1]
            t0 = f.mul(f.sub(lo, o[:, ax]), inv[:, ax])
            t1 = f.mul(f.sub(hi, o[:, ax]), inv[:, ax])
            sw = inv_neg[:, ax]
            t0, t1 = np.where(sw, t1, t0), np.where(sw, t0, t1)
            tn = np.where(f.lt(tn, t0), t0, tn)
            tf = np.where(f.lt(t1, tf), t1, tf)
        if widen:
            tf = f.mul(tf, np.where((tf & sign) != 0, kw_lo, kw))
        hit_c.append(~f.lt(tf, tn))
        tn_c.append(tn)
    return tuple(tn_c), tuple(hit_c)


def _dot(f: FloatFormat, a: list, b: list) -> np.ndarray:
    """(a0*b0 + a1*b1) + a2*b2, each step rounded."""
    return f.add(f.add(f.mul(a[0], b[0]), f.mul(a[1], b[1])), f.mul(a[2], b[2]))


def tri_test(f: FloatFormat, tri: np.ndarray, o: np.ndarray, d: np.ndarray,
             tmin: np.ndarray, tbest: np.ndarray):
    """Moller-Trumbore on stored (p0, e1, e2, n), exactly as rt_tri computes it.

    The edge tests accept ``u, v >= -tau`` and ``u + v <= 1 + tau`` (:func:`mt_edge_tol`).

    Parameters
    ----------
    tri : (M, 13) uint64  triangle records
    o, d : (M, 3) uint64  ray origin and direction bits
    tmin, tbest : (M,) uint64  the accepted interval [tmin, tbest)

    Returns
    -------
    hit : (M,) bool; t, u, v : (M,) uint64 bit patterns (meaningful where hit)
    """
    return _tri_test(f, tri, o, d, tmin, tbest)


def _tri_test(f, tri, o, d, tmin, tbest):
    p0 = [tri[:, 0], tri[:, 1], tri[:, 2]]
    e1 = [tri[:, 3], tri[:, 4], tri[:, 5]]
    e2 = [tri[:, 6], tri[:, 7], tri[:, 8]]
    nn = [tri[:, 9], tri[:, 10], tri[:, 11]]
    dd = [d[:, 0], d[:, 1], d[:, 2]]
    c = [f.sub(p0[k], o[:, k]) for k in range(3)]
    r = [f.sub(f.mul(c[1], dd[2]), f.mul(c[2], dd[1])),
         f.sub(f.mul(c[2], dd[0]), f.mul(c[0], dd[2])),
         f.sub(f.mul(c[0], dd[1]), f.mul(c[1], dd[0]))]
    det = _dot(f, dd, nn)
    tnum = _dot(f, c, nn)
    unum = _dot(f, e2, r)
    vnum = f.neg(_dot(f, e1, r))
    zero = np.zeros_like(det)
    one = np.full_like(det, f.one)
    ok = ~f.eq(det, zero) & ~f.is_nan(det)
    inv = f.div(one, det)
    t = f.mul(tnum, inv)
    u = f.mul(unum, inv)
    v = f.mul(vnum, inv)
    s = f.add(u, v)
    ok &= ~f.eq(inv, zero)            # 1/det flushed to zero: t = u = v = 0 would pass
    lo, hi = (np.full_like(det, U64(x)) for x in mt_edge_tol(f))
    hit = (ok & f.le(lo, u) & f.le(lo, v) & f.le(s, hi)
           & f.le(tmin, t) & f.lt(t, tbest))
    return hit, t, u, v


MT_EDGE_TOL_ULPS = 16
"""Moller-Trumbore's edge tolerance in ulps of 1 (``tau = 16 * 2**-man_w``; rt_tri's
``EDGE_TOL``)."""


def mt_edge_tol(f: FloatFormat) -> tuple[int, int]:
    """Bit patterns of ``-tau`` and ``1 + tau``, the bounds of Moller-Trumbore's edge tests.

    ``u >= -tau``, ``v >= -tau`` and ``u + v <= 1 + tau`` with ``tau = 16 * 2**-man_w``: the
    barycentrics of this formulation carry a rounding error of a few ulps of 1 times the ratio
    of the ray origin's distance to the triangle's size, different in the two triangles of a
    shared edge, so exact bounds leave rays through an edge that both triangles reject
    (docs/numerics.md, "Moller-Trumbore edge holes"). The tolerance widens every triangle by
    ``tau`` of its size across each edge: a ray that close to an edge may hit both neighbours
    (a double hit) or, on a mesh's outline, hit from just outside.
    """
    k = MT_EDGE_TOL_ULPS.bit_length() - 1             # tau = 2**(k - man_w)
    if MT_EDGE_TOL_ULPS != 1 << k:
        raise ValueError(f"MT_EDGE_TOL_ULPS must be a power of two, not {MT_EDGE_TOL_ULPS}")
    if k >= f.man_w:
        raise ValueError(f"the Moller-Trumbore edge tolerance needs man_w > {k}")
    neg_tau = (1 << (f.width - 1)) | ((f.bias + k - f.man_w) << f.man_w)
    return neg_tau, int(f.one) + MT_EDGE_TOL_ULPS


# -------------------------------------------------------------------------- watertight test


def shear_setup(f: FloatFormat, d: np.ndarray):
    """Per-ray constants of the watertight test, exactly as rt_tri_wt computes them.

    ``kz`` is the axis of the largest ``|d|`` (ordered compares of the magnitudes in axis
    order, so ties and NaNs keep the lower axis), ``kx = (kz+1) % 3``, ``ky = (kx+1) % 3``,
    swapped when ``d[kz] < 0`` (ordered compare) so the winding is preserved; then
    ``Sx = d[kx]/d[kz]``, ``Sy = d[ky]/d[kz]``, ``Sz = 1/d[kz]`` (one rounded division each).

    Parameters
    ----------
    d : (M, 3) uint64
        Ray direction bit patterns.

    Returns
    -------
    kx, ky, kz : (M,) int64
    sx, sy, sz : (M,) uint64
    """
    d = np.asarray(d, dtype=U64)
    mag = d & U64((1 << (f.width - 1)) - 1)
    kz = np.zeros(len(d), dtype=np.int64)
    m = mag[:, 0]
    for ax in (1, 2):
        c = f.lt(m, mag[:, ax])
        kz = np.where(c, ax, kz)
        m = np.where(c, mag[:, ax], m)
    rows = np.arange(len(d))
    dkz = d[rows, kz]
    neg = f.lt(dkz, np.zeros_like(dkz))
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    kx, ky = np.where(neg, ky, kx), np.where(neg, kx, ky)
    sx = f.div(d[rows, kx], dkz)
    sy = f.div(d[rows, ky], dkz)
    sz = f.div(np.full_like(dkz, f.one), dkz)
    return kx, ky, kz, sx, sy, sz


def tri_test_wt(f: FloatFormat, tri: np.ndarray, o: np.ndarray, d: np.ndarray,
                tmin: np.ndarray, tbest: np.ndarray):
    """Watertight test on stored (p0, p1, p2) records, exactly as rt_tri_wt computes it.

    Parameters
    ----------
    tri : (M, >=9) uint64  triangle records (words 0..8 = p0, p1, p2)
    o, d : (M, 3) uint64  ray origin and direction bits
    tmin, tbest : (M,) uint64  the accepted interval [tmin, tbest)

    Returns
    -------
    hit : (M,) bool; t, u, v : (M,) uint64 bit patterns (meaningful where hit; u is the weight
    of p1, v of p2, as for Moller-Trumbore)
    """
    return _tri_test_wt(f, tri, o, tmin, tbest, shear_setup(f, d))


def _tri_test_wt(f, tri, o, tmin, tbest, shear):
    kx, ky, kz, sx, sy, sz = shear
    rows = np.arange(len(tri))
    zero = np.zeros(len(tri), dtype=U64)
    one = np.full(len(tri), U64(f.one), dtype=U64)
    ox, oy, oz = o[rows, kx], o[rows, ky], o[rows, kz]

    def vert(j):
        # vertex j minus the origin, in (kx, ky, kz) order, then sheared
        px = f.sub(tri[rows, 3 * j + kx], ox)
        py = f.sub(tri[rows, 3 * j + ky], oy)
        pz = f.sub(tri[rows, 3 * j + kz], oz)
        return f.sub(px, f.mul(sx, pz)), f.sub(py, f.mul(sy, pz)), f.mul(sz, pz)

    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = vert(0), vert(1), vert(2)
    eu = f.sub(f.mul(cx, by), f.mul(cy, bx))
    ev = f.sub(f.mul(ax, cy), f.mul(ay, cx))
    ew = f.sub(f.mul(bx, ay), f.mul(by, ax))
    neg = f.lt(eu, zero) | f.lt(ev, zero) | f.lt(ew, zero)
    pos = f.lt(zero, eu) | f.lt(zero, ev) | f.lt(zero, ew)
    det = f.add(f.add(eu, ev), ew)
    ok = ~(neg & pos) & ~f.eq(det, zero) & ~f.is_nan(det)
    tt = f.add(f.add(f.mul(eu, az), f.mul(ev, bz)), f.mul(ew, cz))
    inv = f.div(one, det)
    t = f.mul(tt, inv)
    u = f.mul(ev, inv)
    v = f.mul(ew, inv)
    hit = ok & ~f.eq(inv, zero) & f.le(tmin, t) & f.lt(t, tbest)
    return hit, t, u, v

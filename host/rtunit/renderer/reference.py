"""Reference ray tracers for checking the device and the golden model.

- :func:`embree_trace` — Intel Embree (via embreex) on the mesh, float32 but independent.
- :func:`traverse_f64` — the device's traversal algorithm on a packed scene, in float64.
- :func:`brute_f64` — every ray against every triangle record of a packed scene, in float64
  (the same triangle arithmetic as :func:`traverse_f64`, so both give identical t).
- :func:`mesh_f64` — every ray against every face of the mesh itself, in float64 (the
  accuracy reference).
- :func:`t_f64` — the exact float64 Moller-Trumbore t of a given face of the mesh.
- :func:`ulp_diff_f32` — distance in float32 ulps.

Rays are ``(N, 8)`` float arrays ``ox oy oz dx dy dz tmin tmax``; directions need not be unit
and ``t`` is in units of the direction. Results are dicts of ``(N,)`` arrays: ``hit`` bool,
``t`` float64 (inf on a miss), ``u``, ``v`` float64 (0 on a miss), ``prim`` int64 (-1 on a
miss).
"""

from __future__ import annotations

import numpy as np

from ..model.bvh import PackedScene, decode
from ..protocol import META_COUNT_LSB, META_COUNT_MAX, META_INDEX_MASK, NODE_WORDS, TRI_WORDS


def _check_rays(rays) -> np.ndarray:
    r = np.asarray(rays, dtype=np.float64)
    if r.ndim != 2 or r.shape[1] != 8:
        raise ValueError(f"rays must have shape (N, 8), got {r.shape}")
    return r


def _miss(n: int) -> dict:
    return {"hit": np.zeros(n, bool), "t": np.full(n, np.inf), "u": np.zeros(n),
            "v": np.zeros(n), "prim": np.full(n, -1, dtype=np.int64)}


# --------------------------------------------------------------------------------------------
# Embree


def embree_trace(mesh, rays) -> dict:
    """Closest hits with Embree (embreex), respecting each ray's [tmin, tmax].

    Embree (as embreex exposes it) always starts at t = 0, so a ray with ``tmin > 0`` is traced
    from ``o + tmin * d`` with range ``tmax - tmin`` and ``tmin`` is added back to its t.
    Embree works in float32.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    rays : (N, 8) float

    Returns
    -------
    dict: hit (N,) bool, t (N,) float64, prim (N,) int64, u, v (N,) float64
    """
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    r = _check_rays(rays)
    n = r.shape[0]
    if n == 0:
        return _miss(0)
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, np.ascontiguousarray(mesh.vertices, dtype=np.float32),
                 np.ascontiguousarray(mesh.faces, dtype=np.int32))
    o, d, tmin, tmax = r[:, 0:3], r[:, 3:6], r[:, 6], r[:, 7]
    shift = np.where(tmin > 0, tmin, 0.0)
    o2 = (o + shift[:, None] * d).astype(np.float32)
    far = np.minimum(tmax - shift, np.float64(np.finfo(np.float32).max))
    res = scene.run(np.ascontiguousarray(o2), np.ascontiguousarray(d, dtype=np.float32),
                    dists=np.ascontiguousarray(far, dtype=np.float32), output=1)
    prim = np.asarray(res["primID"], dtype=np.int64)
    hit = (np.asarray(res["geomID"]) >= 0) & (prim >= 0) & (tmax >= tmin)
    t = np.where(hit, np.asarray(res["tfar"], dtype=np.float64) + shift, np.inf)
    return {"hit": hit, "t": t, "prim": np.where(hit, prim, -1),
            "u": np.where(hit, np.asarray(res["u"], dtype=np.float64), 0.0),
            "v": np.where(hit, np.asarray(res["v"], dtype=np.float64), 0.0)}


# --------------------------------------------------------------------------------------------
# Float64 Moller-Trumbore


def t_f64(mesh, prim, rays) -> np.ndarray:
    """Exact-as-float64 Moller-Trumbore t of face ``prim[i]`` for ray ``i``.

    The ray's parameter where it meets the plane of the face (edges and n computed in float64
    from the mesh's vertices); NaN where ``prim < 0``.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    prim : (N,) int
    rays : (N, 8) float

    Returns
    -------
    (N,) float64
    """
    r = _check_rays(rays)
    prim = np.asarray(prim, dtype=np.int64)
    ok = prim >= 0
    c = mesh.vertices[mesh.faces[np.where(ok, prim, 0)]]
    e1 = c[:, 1] - c[:, 0]
    e2 = c[:, 2] - c[:, 0]
    n = np.cross(e1, e2)
    o, d = r[:, 0:3], r[:, 3:6]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _dot(c[:, 0] - o, n) / _dot(d, n)
    return np.where(ok, t, np.nan)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products over the last axis, associated ``(a0*b0 + a1*b1) + a2*b2``."""
    return (a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]) + a[..., 2] * b[..., 2]


def _mt(p0, e1, e2, n, o, d):
    """Moller-Trumbore with stored normal (docs/architecture.md), float64, broadcasting.

    Returns t, u, v, ok (ok = det is neither zero nor NaN and u, v inside the triangle).
    """
    c = p0 - o
    r = np.cross(c, d)
    det = _dot(d, n)
    tn = _dot(c, n)
    un = _dot(e2, r)
    vn = -_dot(e1, r)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        t, u, v = tn * inv, un * inv, vn * inv
        ok = (det != 0) & ~np.isnan(det) & (u >= 0) & (v >= 0) & (u + v <= 1)
    return t, u, v, ok


def _scene_arrays(packed) -> tuple:
    """Decode a packed scene: boxes (R, 2, 6), metas (R, 2) int64, tris (F, 13) float64, prim."""
    if isinstance(packed, PackedScene):
        nw, tw, fmt = packed.node_words, packed.tri_words, packed.fmt
    else:
        nw, tw, fmt = packed
    if fmt is None:
        from ..model.bvh import default_format

        fmt = default_format()
    nw = np.asarray(nw, dtype=np.uint32).reshape(-1, NODE_WORDS)
    tw = np.asarray(tw, dtype=np.uint32).reshape(-1, TRI_WORDS)
    boxes = decode(nw[:, :12], fmt.exp_w, fmt.man_w).reshape(-1, 2, 6)
    meta = nw[:, 12:14].astype(np.int64)
    tri = decode(tw[:, :12], fmt.exp_w, fmt.man_w)
    prim = tw[:, 12].astype(np.int64)
    return boxes, meta, tri, prim


def brute_f64(packed, rays, chunk: int = 1 << 22) -> dict:
    """Closest hit of every ray against every triangle record of a packed scene (float64).

    Among equal t the lowest triangle record wins. Same triangle arithmetic as
    :func:`traverse_f64`.

    Parameters
    ----------
    packed : PackedScene or (node_words, tri_words, fmt)
    rays : (N, 8) float

    Returns
    -------
    dict: hit, t, u, v, prim (N,)
    """
    _, _, tri, prim = _scene_arrays(packed)
    return _brute(tri, prim, _check_rays(rays), chunk)


def mesh_f64(mesh, rays, chunk: int = 1 << 22) -> dict:
    """Closest hit against the mesh's own float64 geometry: the accuracy reference.

    Every ray against every face, Moller-Trumbore in float64 with edges and normals computed
    in float64 from the vertices (nothing rounded to a device format). Among equal t the lowest
    face index wins.

    Parameters
    ----------
    mesh : rtunit.scenes.mesh.Mesh
    rays : (N, 8) float

    Returns
    -------
    dict: hit, t, u, v, prim (N,)
    """
    c = np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]
    e1 = c[:, 1] - c[:, 0]
    e2 = c[:, 2] - c[:, 0]
    tri = np.concatenate([c[:, 0], e1, e2, np.cross(e1, e2)], axis=1)
    return _brute(tri, np.arange(len(tri), dtype=np.int64), _check_rays(rays), chunk)


def _brute(tri: np.ndarray, prim: np.ndarray, r: np.ndarray, chunk: int) -> dict:
    """Brute-force closest hit of rays ``r`` (N, 8) against triangles ``tri`` (F, >=12)."""
    n, m = r.shape[0], tri.shape[0]
    out = _miss(n)
    step = max(1, chunk // max(m, 1))
    p0, e1, e2, nn = (tri[None, :, 0:3], tri[None, :, 3:6], tri[None, :, 6:9], tri[None, :, 9:12])
    for s in range(0, n, step):
        rr = r[s:s + step]
        o, d = rr[:, None, 0:3], rr[:, None, 3:6]
        t, u, v, ok = _mt(p0, e1, e2, nn, o, d)
        ok &= (t >= rr[:, 6:7]) & (t < rr[:, 7:8])         # t in [tmin, tmax)
        tt = np.where(ok, t, np.inf)
        j = np.argmin(tt, axis=1)                           # first minimum: lowest record
        k = np.arange(rr.shape[0])
        h = ok[k, j]
        out["hit"][s:s + step] = h
        out["t"][s:s + step] = np.where(h, tt[k, j], np.inf)
        out["u"][s:s + step] = np.where(h, u[k, j], 0.0)
        out["v"][s:s + step] = np.where(h, v[k, j], 0.0)
        out["prim"][s:s + step] = np.where(h, prim[j], -1)
    return out


def traverse_f64(packed, rays, stack_depth: int | None = None) -> dict:
    """The device's traversal (docs/architecture.md, "Traversal") on a packed scene, in float64.

    Vectorized over rays as a wavefront. Closest-hit mode.

    Parameters
    ----------
    packed : PackedScene or (node_words, tri_words, fmt)
    rays : (N, 8) float
    stack_depth : int, optional
        Stack capacity; a push onto a full stack is dropped and flags ``overflow``. Default:
        unbounded (enough for any tree).

    Returns
    -------
    dict: hit, t, u, v, prim (N,); nodes, tris (N,) int64 step counts; max_stack (N,) int64
    (deepest stack use); overflow (N,) bool
    """
    r = _check_rays(rays)
    boxes, meta, tri, tprim = _scene_arrays(packed)
    n = r.shape[0]
    out = _miss(n)
    o, d, tmin = r[:, 0:3], r[:, 3:6], r[:, 6]
    with np.errstate(divide="ignore"):
        inv = 1.0 / d
    tbest = r[:, 7].copy()
    cap = 64 if stack_depth is None else int(stack_depth)
    grow = stack_depth is None
    st_node = np.zeros((n, max(cap, 1)), dtype=np.int64)
    st_tn = np.zeros((n, max(cap, 1)))
    sp = np.zeros(n, dtype=np.int64)
    node = np.zeros(n, dtype=np.int64)
    active = np.ones(n, dtype=bool)
    nodes = np.zeros(n, dtype=np.int64)
    tris = np.zeros(n, dtype=np.int64)
    max_stack = np.zeros(n, dtype=np.int64)
    overflow = np.zeros(n, dtype=bool)
    leafbit = 31
    p0a, e1a, e2a, na = tri[:, 0:3], tri[:, 3:6], tri[:, 6:9], tri[:, 9:12]

    while True:
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        rec = node[a]
        nodes[a] += 1
        bx = boxes[rec]                                   # (k, 2, 6)
        lo, hi = bx[:, :, 0::2], bx[:, :, 1::2]           # (k, 2, 3)
        oa, ia = o[a][:, None, :], inv[a][:, None, :]
        with np.errstate(invalid="ignore"):
            t0 = (lo - oa) * ia
            t1 = (hi - oa) * ia
        neg = np.signbit(ia)
        t0, t1 = np.where(neg, t1, t0), np.where(neg, t0, t1)
        tn = np.repeat(tmin[a][:, None], 2, axis=1)
        tf = np.repeat(tbest[a][:, None], 2, axis=1)
        for ax in range(3):
            tn = np.where(t0[:, :, ax] > tn, t0[:, :, ax], tn)
            tf = np.where(t1[:, :, ax] < tf, t1[:, :, ax], tf)
        m = meta[rec]                                     # (k, 2)
        is_leaf = ((m >> leafbit) & 1) == 1
        count = (m >> META_COUNT_LSB) & META_COUNT_MAX
        index = m & META_INDEX_MASK
        hit = ~(tf < tn) & ~(is_leaf & (count == 0))

        # Leaves: nearer first (ties child 0), triangles in record order.
        lh = hit & is_leaf
        first1 = lh[:, 0] & lh[:, 1] & (tn[:, 1] < tn[:, 0])
        slot_rank = np.stack([first1.astype(np.int64), (~first1).astype(np.int64)], axis=1)
        kk, cc = np.nonzero(lh)
        if kk.size:
            cnt = count[kk, cc]
            pr = np.repeat(np.arange(kk.size), cnt)
            within = np.arange(pr.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            ti = index[kk, cc][pr] + within
            ray_l = kk[pr]
            ray = a[ray_l]
            rank = slot_rank[kk, cc][pr] * (META_COUNT_MAX + 1) + within
            np.add.at(tris, ray, 1)
            t, u, v, ok = _mt(p0a[ti], e1a[ti], e2a[ti], na[ti], o[ray], d[ray])
            ok &= (t >= tmin[ray]) & (t < tbest[ray])
            if ok.any():
                w = np.flatnonzero(ok)
                srt = np.lexsort((rank[w], t[w], ray[w]))
                w = w[srt]
                _, firsts = np.unique(ray[w], return_index=True)
                w = w[firsts]
                rw = ray[w]
                tbest[rw] = t[w]
                out["t"][rw] = t[w]
                out["u"][rw] = u[w]
                out["v"][rw] = v[w]
                out["prim"][rw] = tprim[ti[w]]
                out["hit"][rw] = True

        # Inner children.
        ih = hit & ~is_leaf
        both = ih[:, 0] & ih[:, 1]
        one = ih[:, 0] ^ ih[:, 1]
        # both: far = child 0 if tn0 > tn1 else child 1; descend into the other.
        far0 = tn[:, 0] > tn[:, 1]
        if both.any():
            b = np.flatnonzero(both)
            rb = a[b]
            far = np.where(far0[b], 0, 1)
            near = 1 - far
            full = sp[rb] >= cap
            if full.any() and grow:
                extra = cap
                st_node = np.concatenate([st_node, np.zeros((n, extra), np.int64)], axis=1)
                st_tn = np.concatenate([st_tn, np.zeros((n, extra))], axis=1)
                cap += extra
                full[:] = False
            ok = ~full
            overflow[rb[full]] = True
            rp = rb[ok]
            st_node[rp, sp[rp]] = index[b[ok], far[ok]]
            st_tn[rp, sp[rp]] = tn[b[ok], far[ok]]
            sp[rp] += 1
            max_stack[rp] = np.maximum(max_stack[rp], sp[rp])
            node[rb] = index[b, near]
        if one.any():
            q = np.flatnonzero(one)
            node[a[q]] = index[q, np.where(ih[q, 0], 0, 1)]
        # Pop for the rest.
        need = a[~(both | one)]
        while need.size:
            empty = sp[need] == 0
            active[need[empty]] = False
            need = need[~empty]
            if not need.size:
                break
            sp[need] -= 1
            ent_tn = st_tn[need, sp[need]]
            keep = ~(tbest[need] < ent_tn)
            node[need[keep]] = st_node[need[keep], sp[need[keep]]]
            need = need[~keep]
    out.update(nodes=nodes, tris=tris, max_stack=max_stack, overflow=overflow)
    return out


# --------------------------------------------------------------------------------------------


def ulp_diff_f32(a, b) -> np.ndarray:
    """|a - b| in float32 ulps (values rounded to float32 first; +0 and -0 are 0 apart).

    Returns
    -------
    int64 array of the broadcast shape; NaN anywhere gives 2**62.
    """
    fa = np.asarray(a, dtype=np.float64).astype(np.float32)
    fb = np.asarray(b, dtype=np.float64).astype(np.float32)

    def ordered(x):
        i = x.view(np.int32).astype(np.int64)
        return np.where(i < 0, -(i & 0x7FFFFFFF), i)

    diff = np.abs(ordered(fa) - ordered(fb))
    return np.where(np.isnan(fa) | np.isnan(fb), np.int64(1) << 62, diff)

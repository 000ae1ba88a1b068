"""Hard numerical cases through the real path, and the table in docs/numerics.md.

Every case is a scene and a set of rays with a known answer for each ray: *must hit*, *must
miss* or *either* (a ray that grazes an edge of the scene's outline, lies in a triangle's
plane, ...). :func:`run_config` uploads each case to a simulated board of one configuration
(host -> TCP serial link -> Verilated rtunit_top, exactly what ``rtunit trace`` uses), traces
the rays closest-hit and any-hit, and counts per case:

- ``holes``: must-hit rays reported as misses;
- ``false``: must-miss rays reported as hits (a spawned ray that hits the surface it leaves
  counts here too);
- ``double``: rays through a shared edge or vertex of a flat sheet for which two or more of
  the triangles around it report a hit (from the bit-exact golden model on the same records:
  the device's closest-hit query returns one of them, and the first one in traversal order
  wins because a later hit must have ``t < tbest`` strictly);
- ``nan``: hits with a NaN t, u or v;
- ``wrong``: hits on a primitive that is not one of the answer's (not around the targeted
  edge or vertex, or at a float64 distance different from the closest one);
- ``flags``: rays whose INVALID flag disagrees with :func:`rtunit.renderer.rays.validate_rays`, or
  that carry OVERFLOW or BUDGET;
- ``anyhit``: rays whose any-hit and closest-hit answers disagree on hit/miss;
- ``cycles``: core busy cycles per ray (device STATS).

Answers are computed in float64 from the rays as the device receives them (rounded to its
format), so a reduced-precision configuration is judged on the inputs it can represent. A
case whose features the format cannot resolve (its ulp at the scene's coordinates is more than
a quarter of the case's feature size) is reported ``n/a``.

``python -m rtunit.measure.numerics [--configs fp32-watertight,...] [--cases a,b] [--out FILE]``
runs the suite (``make test-numerics``: every configuration, every case) and writes the
markdown table.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .. import config as cfg
from ..model import golden
from ..renderer import reference
from .. import protocol as P
from ..scenes.mesh import Mesh, builtin
from ..renderer.rays import spawn_origin, validate_rays

METRICS = ("holes", "false", "double", "nan", "wrong", "flags", "anyhit")
"""Counted per case (see the module docstring); plus ``cycles`` and ``rays``."""

HIT, MISS, EITHER = 1, 0, -1


@dataclass
class Case:
    """One hard case in the scene frame.

    Attributes
    ----------
    name, doc : str
    mesh : Mesh
    rays : (N, 8) float64
    expect : callable (N, 8) float64 rays as the device sees them -> (N,) int8
        HIT / MISS / EITHER per ray.
    feature : float
        Smallest geometric feature the case resolves (a grid cell, a triangle size); with
        the scene's largest coordinate it decides whether a format can run the case.
    cand : (N, 8) int64, optional
        Faces around each ray's target (shared edge or vertex of a flat sheet; -1 padding):
        double hits are counted among them.
    ring : (N, K) int64, optional
        Faces a hit may report (those touching the target's vertices; -1 padding): another
        one is a wrong primitive.
    subnormal : callable on RAY_DTYPE records, optional
        Writes true subnormal bit patterns into the records (the host rounding would flush
        them).
    followup : callable (Case, rays_seen, decoded hits, fmt) -> (rays, expect, own prim)
        For spawned rays: the measured rays are built from the first pass's hits.
    """

    name: str
    doc: str
    mesh: Mesh
    rays: np.ndarray
    expect: Callable
    feature: float
    cand: np.ndarray | None = None
    ring: np.ndarray | None = None
    subnormal: Callable | None = None
    followup: Callable | None = None
    extra: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------------- scenes


def jittered_grid(n: int = 32, shift: float = 0.0, scale: float = 1.0, seed: int = 3) -> Mesh:
    """Flat ``n x n`` grid in the plane y = shift, side 2*scale, interior vertices jittered in
    x and z by up to 0.3 cells (so edges run in every direction); every interior edge and
    vertex is shared."""
    from ..scenes.mesh import grid
    v, f = grid(n)
    v = v.astype(np.float64)
    rng = np.random.default_rng(seed)
    inner = (np.abs(v[:, 0]) < 1 - 1e-9) & (np.abs(v[:, 2]) < 1 - 1e-9)
    for ax in (0, 2):
        v[inner, ax] += rng.uniform(-0.3, 0.3, inner.sum()) * (2.0 / n)
    return Mesh(v * scale + shift, f, name=f"grid{n}@{shift:g}")


def _sphere(scale: float = 1.0, shift: float = 0.0, sub: int = 3) -> Mesh:
    m = builtin("sphere", sub)
    return Mesh(m.vertices * scale + shift, m.faces, name=f"sphere{sub}x{scale:g}@{shift:g}")


def _rays(o, d, tmin=0.0, tmax=np.inf) -> np.ndarray:
    n = len(o)
    return np.concatenate([o, d, np.broadcast_to(np.asarray(tmin, float).reshape(-1, 1), (n, 1)),
                           np.broadcast_to(np.asarray(tmax, float).reshape(-1, 1), (n, 1))],
                          axis=1).astype(np.float64)


def _sheet_expect(y0: float, half: float, shift: float, margin: float):
    """Expectation for a flat sheet y = y0 covering |x - shift|, |z - shift| < half: rays
    crossing it (t in [tmin, tmax)) farther than ``margin`` inside must hit, rays crossing
    outside by ``margin`` or not crossing must miss, the rest either way."""
    def expect(r):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (y0 - r[:, 1]) / r[:, 4]
        x = r[:, 0] + t * r[:, 3] - shift
        z = r[:, 2] + t * r[:, 5] - shift
        m = np.maximum(np.abs(x), np.abs(z))
        cross = np.isfinite(t) & (t >= r[:, 6]) & (t < r[:, 7])
        near_t = np.isfinite(t) & ((np.abs(t - r[:, 6]) <= 1e-6 * np.abs(t) + 1e-30)
                                   | (np.abs(t - r[:, 7]) <= 1e-6 * np.abs(t)))
        out = np.full(len(r), EITHER, dtype=np.int8)
        out[cross & (m < half - margin) & ~near_t] = HIT
        out[(~cross & ~near_t) | (cross & (m > half + margin))] = MISS
        out[r[:, 4] == 0] = EITHER          # in (or parallel to) the plane: handled per case
        return out
    return expect


def _edge_targets(m: Mesh, rng, n: int):
    """Targets on interior vertices (1/3) and at k/8 along interior edges (2/3) of a flat
    sheet, with the faces around each (N, 8; -1 padded)."""
    f = m.faces
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    ue, cnt = np.unique(e, axis=0, return_counts=True)
    ie = ue[cnt == 2]
    vf = [[] for _ in range(len(m.vertices))]
    for j, tri in enumerate(f):
        for v in tri:
            vf[v].append(j)
    on_border = np.zeros(len(m.vertices), dtype=bool)
    on_border[ue[cnt == 1].reshape(-1)] = True
    interior_v = np.nonzero(~on_border & np.array([len(x) > 0 for x in vf]))[0]
    kv = n // 3
    pv = interior_v[rng.integers(0, len(interior_v), kv)]
    i = rng.integers(0, len(ie), n - kv)
    s = rng.integers(1, 8, n - kv)[:, None] / 8.0
    a, b = ie[i, 0], ie[i, 1]
    tgt = np.concatenate([m.vertices[pv], m.vertices[a] + s * (m.vertices[b] - m.vertices[a])])
    cand = np.full((n, 8), -1, dtype=np.int64)
    ring = np.full((n, 16), -1, dtype=np.int64)
    for k, v in enumerate(pv):
        cand[k, :len(vf[v])] = vf[v]
        ring[k, :len(vf[v])] = vf[v]
    for k in range(n - kv):
        both = sorted(set(vf[a[k]]) & set(vf[b[k]]))
        cand[kv + k, :len(both)] = both
        near = sorted(set(vf[a[k]]) | set(vf[b[k]]))
        ring[kv + k, :len(near)] = near
    return tgt, cand, ring


def case_edges(name: str, shift: float, n: int, seed: int) -> Case:
    m = jittered_grid(32, shift=shift)
    rng = np.random.default_rng(seed)
    tgt, cand, ring = _edge_targets(m, rng, n)
    dirs = rng.normal(size=(n, 3))
    dirs[:, 1] = np.where(rng.random(n) < 0.5, -1, 1) * (0.3 + np.abs(dirs[:, 1]))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    o = tgt - rng.uniform(1, 3, (n, 1)) * dirs
    return Case(name, f"rays exactly through shared vertices and edges of a jittered flat "
                      f"32x32 grid{' translated by %g' % shift if shift else ' at the origin'}",
                m, _rays(o, tgt - o), _sheet_expect(shift, 1.0, shift, 2.0 / 32), 2.0 / 32,
                cand=cand, ring=ring)


def case_inside_far(n: int, seed: int) -> Case:
    m = _sphere(1.0, 1e4, 2)
    rng = np.random.default_rng(seed)
    o = 1e4 + rng.uniform(-0.4, 0.4, (n, 3))
    d = rng.normal(size=(n, 3))

    def expect(r):
        return np.full(len(r), HIT, dtype=np.int8)      # inside a closed mesh: always a hit
    return Case("inside_far", "origins inside a closed sphere (320 triangles) translated "
                "by 1e4, random directions", m, _rays(o, d), expect, 0.3)


def case_zero_subnormal(n: int, seed: int) -> Case:
    """Axis rays at a closed cube with +-0 and subnormal cross components."""
    m = builtin("cube")
    rng = np.random.default_rng(seed)
    ax = rng.integers(0, 3, n)
    sg = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    d = np.zeros((n, 3))
    d[np.arange(n), ax] = -sg
    o = rng.uniform(-0.9, 0.9, (n, 3))
    o[np.arange(n), ax] = 3.0 * sg
    zs = rng.random((n, 3)) < 0.5
    d = np.where((d == 0) & zs, -0.0, d)             # signed zeros
    neg = rng.random((n, 3)) < 0.5

    def subnormal(recs, fmt):
        # a third of the rays get true subnormal cross components (exponent field 0)
        tiny = np.uint32(1)
        sign = np.uint32(1 << (fmt.width - 1))
        for k, nm in enumerate(("dx", "dy", "dz")):
            sel = (np.arange(len(recs)) % 3 == 0) & (ax != k)
            recs[nm] = np.where(sel, np.where(neg[:, k], tiny | sign, tiny), recs[nm])
        return recs

    def expect(r):
        return np.full(len(r), HIT, dtype=np.int8)
    return Case("zero_subnormal_dir", "axis rays at a cube with +-0 cross components, a third "
                "with true subnormal bit patterns (1 ulp above zero, both signs; read as zero)",
                m, _rays(o, d), expect, 0.2, subnormal=subnormal)


def case_box_planes(n: int, seed: int) -> Case:
    """Origins exactly on the planes of the cube's (root) box, outside the cube."""
    m = builtin("cube")
    rng = np.random.default_rng(seed)
    ax = rng.integers(0, 3, n)
    o = rng.uniform(1.2, 2.0, (n, 3)) * np.where(rng.random((n, 3)) < 0.5, -1, 1)
    o[np.arange(n), ax] = np.where(rng.random(n) < 0.5, -1.0, 1.0)      # on a box plane
    tgt = rng.uniform(-0.8, 0.8, (n, 3))
    return Case("box_planes", "origins exactly on the root box's planes (outside the cube), "
                "aimed into it", m, _rays(o, tgt - o),
                lambda r: np.full(len(r), HIT, dtype=np.int8), 0.2)


def case_degenerate(n: int, seed: int) -> Case:
    """A sheet under zero-area and needle triangles."""
    rng = np.random.default_rng(seed)
    g = jittered_grid(8)
    k = 40
    # on a 1/64 grid, along x or z: collinear and exactly representable in every format
    base = np.round(rng.uniform(-0.8, 0.8, (k, 3)) * 64) / 64
    base[:, 1] = 0.5
    dirv = np.zeros((k, 3))
    dirv[np.arange(k), np.where(rng.random(k) < 0.5, 0, 2)] = 1.0
    zero_area = np.stack([base, base + 0.25 * dirv, base + 0.125 * dirv], axis=1)  # collinear
    point = np.stack([base, base, base], axis=1) + np.array([0.0, 0.01, 0.0])
    perp = np.cross(dirv, [0, 1, 0])
    needle = np.stack([base, base + 0.3 * dirv, base + 0.3 * dirv + 1e-6 * perp], axis=1)
    extra = np.concatenate([zero_area, point, needle]).reshape(-1, 3)
    v = np.concatenate([g.vertices, extra])
    nf = np.arange(len(extra)).reshape(-1, 3) + len(g.vertices)
    m = Mesh(v, np.concatenate([g.faces, nf]), name="degenerate")
    n_grid = len(g.faces)
    # rays straight down through the degenerate triangles' lines and random points
    s = rng.uniform(0, 0.3, (n, 1))
    j = rng.integers(0, k, n)
    tgt = base[j] + s * dirv[j]
    o = tgt + np.array([0.0, 1.0, 0.0]) + rng.normal(scale=0.05, size=(n, 3)) * [1, 0, 1]
    d = tgt - o

    def expect(r):
        # the sheet below must be hit; zero-area triangles never (checked as wrong prims)
        return _sheet_expect(0.0, 1.0, 0.0, 2.0 / 8)(r)
    return Case("degenerate", "rays through zero-area (collinear, single-point) and needle "
                "(1e-6 wide) triangles above a sheet", m, _rays(o, d), expect, 0.1,
                extra={"degenerate_from": n_grid, "degenerate_to": n_grid + 2 * k})


def case_in_plane(n: int, seed: int) -> Case:
    """Rays in the sheet's plane (either answer, no NaN) and parallel just above it."""
    m = jittered_grid(16)
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, n)
    d = np.stack([np.cos(ang), np.zeros(n), np.sin(ang)], axis=1)
    o = rng.uniform(-0.9, 0.9, (n, 3)) - 2 * d
    above = np.arange(n) % 2 == 1
    o[:, 1] = np.where(above, 1e-3, 0.0)

    def expect(r):
        out = np.full(len(r), EITHER, dtype=np.int8)
        out[r[:, 1] != 0] = MISS
        return out
    return Case("in_plane", "rays lying in the sheet's plane (either answer) and parallel to "
                "it 1e-3 above (must miss)", m, _rays(o, d), expect, 0.1)


def case_bounds(n: int, seed: int) -> Case:
    """tmin/tmax just around the hit, negative tmin from behind, tmax < tmin."""
    m = jittered_grid(16)
    rng = np.random.default_rng(seed)
    tgt = rng.uniform(-0.8, 0.8, (n, 3))
    tgt[:, 1] = 0.0
    d = np.concatenate([rng.uniform(-0.5, 0.5, (n, 1)), -np.ones((n, 1)),
                        rng.uniform(-0.5, 0.5, (n, 1))], axis=1)
    o = tgt - d                                   # hit at t = 1
    kind = np.arange(n) % 4
    tmin = np.where(kind == 0, 1.001, 0.0)        # starts past the hit: miss
    tmax = np.where(kind == 1, 0.999, np.inf)     # ends before it: miss
    # kind 2: starts past the plane, points away, tmin = -10: hit at t = -1
    o = np.where((kind == 2)[:, None], tgt - 1.0 * (-d), o)
    d = np.where((kind == 2)[:, None], -d, d)
    tmin = np.where(kind == 2, -10.0, tmin)
    # kind 3: tmax exactly at the hit's t = 1 (the interval is [tmin, tmax): either)
    tmax = np.where(kind == 3, 1.0, tmax)
    rays = _rays(o, d, tmin, tmax)
    return Case("tmin_tmax", "[tmin, tmax) just excluding the hit (t = 1 +- 1e-3), tmin = -10 "
                "from past the sheet pointing away (the hit is at t = -1), tmax at the hit",
                m, rays, _sheet_expect(0.0, 1.0, 0.0, 2.0 / 16), 0.1)


def _sphere_expect(c: float, radius: float, inscribed: float = 0.98, outer: float = 1.02):
    def expect(r):
        o, d = r[:, 0:3] - c, r[:, 3:6]
        dd = np.einsum("ij,ij->i", d, d)
        tc = -np.einsum("ij,ij->i", o, d) / dd
        dist = np.linalg.norm(o + tc[:, None] * d, axis=1)
        out = np.full(len(r), EITHER, dtype=np.int8)
        out[(dist < inscribed * radius) & (tc > 0)] = HIT
        out[(dist > outer * radius) | ((tc < 0) & (np.linalg.norm(o, axis=1) > outer * radius))] = MISS
        return out
    return expect


def case_sphere(name: str, scale: float, shift: float, n: int, seed: int) -> Case:
    m = _sphere(scale, shift, 3)
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = shift + 3 * scale * u / np.linalg.norm(u, axis=1, keepdims=True)
    tgt = shift + scale * rng.uniform(-1.1, 1.1, (n, 3))
    what = (f"scaled by {scale:g}" if scale != 1 else "") + (f"translated by {shift:g}" if shift else "")
    return Case(name, f"rays from outside at a sphere (1280 triangles) {what}", m,
                _rays(o, tgt - o), _sphere_expect(shift, scale), 0.05 * scale)


def case_deep(n: int, seed: int) -> Case:
    """Triangles shrinking geometrically towards a point: a deep BVH."""
    k = 600
    s = 0.5 ** (np.arange(k) / 30.0)                # 1 .. 1e-6
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, k)
    cen = np.stack([s * np.cos(ang), np.zeros(k), s * np.sin(ang)], axis=1)
    sz = 0.2 * s[:, None]
    v = np.stack([cen + sz * [1, 0, 0], cen + sz * [-0.5, 0, 0.87], cen + sz * [-0.5, 0, -0.87]],
                 axis=1).reshape(-1, 3)
    m = Mesh(v, np.arange(3 * k).reshape(-1, 3), name="deep")
    j = rng.integers(0, k, n)
    tgt = cen[j] + 0.1 * sz[j] * rng.uniform(-1, 1, (n, 3)) * [1, 0, 1]
    o = tgt + [0.0, 1.0, 0.0]

    def expect(r):
        return np.full(len(r), HIT, dtype=np.int8)
    return Case("deep_bvh", f"{k} triangles shrinking by 2^(1/30) each towards a point (sizes "
                "1 .. 1e-6): a deep BVH, rays straight down at triangle centres", m,
                _rays(o, tgt - o), expect, 1e-6)


def case_invalid(n: int, seed: int) -> Case:
    m = builtin("cube")
    rng = np.random.default_rng(seed)
    o = rng.uniform(2, 3, (n, 3))
    d = -o
    r = _rays(o, d)
    kind = np.arange(n) % 8
    r[kind == 0, 0] = np.nan
    r[kind == 1, 4] = np.inf
    r[kind == 2, 3:6] = 0.0
    r[kind == 3, 6:8] = (2.0, 1.0)
    r[kind == 4, 7] = np.nan
    r[kind == 5, 6] = np.nan
    r[kind == 6, 2] = -np.inf
    r[kind == 7, 5] = 1e300                        # finite in float64, infinite in the format
    return Case("invalid", "NaN/inf origin or direction, zero direction, tmin > tmax, NaN "
                "bounds, a component beyond the format's range: misses flagged INVALID",
                m, r, lambda rr: np.full(len(rr), MISS, dtype=np.int8), 0.2)


def _spawn_followup(case, seen, res, prec):
    """From the first pass's hits on a convex sphere: reflected rays (leave the surface: must
    miss) and rays into the sphere (must hit, never their own triangle); either way for
    grazing first hits."""
    m = case.mesh
    hit = res["hit"]
    o, d = seen[hit, 0:3], seen[hit, 3:6]
    prim = res["prim"][hit]
    p = o + res["t"][hit, None].astype(np.float64) * d
    c = m.vertices[m.faces[prim]]
    ng = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    ng *= np.sign(np.einsum("ij,ij->i", ng, -d))[:, None]      # towards the ray's side
    un = ng / np.linalg.norm(ng, axis=1, keepdims=True)
    refl = d - 2 * np.einsum("ij,ij->i", d, un)[:, None] * un
    lo, hi = m.bounds()
    ext = float((hi - lo).max())                    # the scene's size, as spawn_origin asks
    po = spawn_origin(p, ng, prec, extent=ext)
    pi = spawn_origin(p, -ng, prec, extent=ext)
    inward = (-un + 0.3 * d / np.linalg.norm(d, axis=1, keepdims=True)) * ext
    rays = np.concatenate([_rays(po, refl), _rays(pi, inward)])
    expect = np.concatenate([np.full(len(po), MISS, np.int8), np.full(len(pi), HIT, np.int8)])
    # a grazing first hit (within ~10 degrees of the surface) spawns rays either way
    graze = np.abs(np.einsum("ij,ij->i", d / np.linalg.norm(d, axis=1, keepdims=True), un)) < 0.17
    expect[np.concatenate([graze, graze])] = EITHER
    own = np.concatenate([prim, prim])
    return rays, expect, own


def case_spawned(name: str, scale: float, shift: float, n: int, seed: int) -> Case:
    c = case_sphere(name, scale, shift, n, seed)
    c.doc = (f"rays spawned with rays.spawn_origin from the device's hit points on a sphere"
             f"{' scaled by %g' % scale if scale != 1 else ''}"
             f"{' translated by %g' % shift if shift else ''}: reflected (must miss: convex) "
             f"and inward (must hit, not their own triangle)")
    c.followup = _spawn_followup
    return c


def all_cases(n: int = 240, seed: int = 1) -> dict[str, Case]:
    """Every case, ``n`` rays each (spawned cases: two per first-pass hit)."""
    cases = [
        case_edges("edges_origin", 0.0, n, seed),
        case_edges("edges_1e4", 1e4, n, seed + 1),
        case_edges("edges_1e5", 1e5, n, seed + 2),
        case_inside_far(n, seed + 3),
        case_zero_subnormal(n, seed + 4),
        case_box_planes(n, seed + 5),
        case_degenerate(n, seed + 6),
        case_in_plane(n, seed + 7),
        case_bounds(n, seed + 8),
        case_sphere("scaled_1e-4", 1e-4, 0.0, n, seed + 9),
        case_sphere("scaled_1e4", 1e4, 0.0, n, seed + 10),
        case_sphere("translated_1e4", 1.0, 1e4, n, seed + 11),
        case_sphere("translated_1e6", 1.0, 1e6, n, seed + 17),
        case_deep(n, seed + 12),
        case_invalid(n, seed + 13),
        case_spawned("spawned", 1.0, 0.0, n // 2, seed + 14),
        case_spawned("spawned_1e4", 1.0, 1e4, n // 2, seed + 15),
        case_spawned("spawned_x1e-4", 1e-4, 0.0, n // 2, seed + 16),
    ]
    return {c.name: c for c in cases}


# ---------------------------------------------------------------------------------- running


def _frame(mesh: Mesh, exp_w: int, man_w: int):
    """(scale k, centre c) of Mesh.device_frame for this format: device = (scene - c) * k."""
    dm, _ = mesh.device_frame(np.zeros((0, 8)), exp_w, man_w)
    if dm is mesh:
        return 1.0, np.zeros(3)
    lo, hi = mesh.bounds()
    return float((dm.bounds()[1] - dm.bounds()[0]).max() / (hi - lo).max()), (lo + hi) / 2


def resolvable(case: Case, prec: cfg.Precision) -> bool:
    """Whether the format resolves the case's features at its coordinates (ulp <= 1/4 of the
    feature size, in the device frame)."""
    k, c = _frame(case.mesh, prec.exp_w, prec.man_w)
    big = float(np.abs((case.mesh.vertices - c) * k).max())
    ulp = 2.0 ** (np.floor(np.log2(max(big, 1e-300))) - prec.man_w)
    small = case.feature * k
    tiny_ok = small >= 2.0 ** (2 - 2 ** (prec.exp_w - 1)) * 2 ** 4   # far above the underflow
    return ulp <= small / 4 and tiny_ok


def _seen(recs, fmt, k, c) -> np.ndarray:
    """The rays as the device receives them, back in the scene frame (float64, exact)."""
    o, d, tmin, tmax = golden.ray_fields(recs)
    dec = lambda x: fmt.to_float(x).astype(np.float64)  # noqa: E731
    return np.concatenate([dec(o) / k + c, dec(d) / k, dec(tmin)[:, None], dec(tmax)[:, None]],
                          axis=1)


def _double_hits(case, packed, recs, prec, cand) -> int:
    """Rays for which two or more candidate faces report a hit (golden, same records)."""
    f = prec.fmt
    tri = packed.tri_words.reshape(-1, P.TRI_WORDS).astype(np.uint64)
    rec_of = np.empty(len(tri), dtype=np.int64)
    rec_of[tri[:, 12].astype(np.int64)] = np.arange(len(tri))
    o, d, tmin, tmax = golden.ray_fields(recs)
    count = np.zeros(len(recs), dtype=np.int64)
    for j in range(cand.shape[1]):
        sel = np.nonzero(cand[:, j] >= 0)[0]
        if len(sel) == 0:
            continue
        t = tri[rec_of[cand[sel, j]]]
        test = golden.tri_test_wt if prec.intersector == "watertight" else golden.tri_test
        h, *_ = test(f, t, o[sel], d[sel], tmin[sel], tmax[sel])
        count[sel] += h
    return int((count >= 2).sum())


def _measure(case, dev, info, prec, sim_stats=None) -> dict:
    from ..model.bvh import scene_words, validate_scene

    f = prec.fmt
    k, c = _frame(case.mesh, prec.exp_w, prec.man_w)
    dmesh, _ = case.mesh.device_frame(np.zeros((0, 8)), prec.exp_w, prec.man_w)
    packed = scene_words(dmesh, f, stack_depth=info.stack_depth, intersector=prec.intersector,
                         quantized=prec.quantized)
    validate_scene(packed.node_words, packed.n_records, packed.n_tris,
                   info.node_capacity, info.tri_capacity)
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)

    def to_recs(rays):
        dr = np.array(rays, dtype=np.float64, copy=True)
        dr[:, 0:3] = (dr[:, 0:3] - c) * k
        dr[:, 3:6] = dr[:, 3:6] * k
        with np.errstate(over="ignore", invalid="ignore"):
            recs = golden.rays_to_words(dr, f)
        if case.subnormal is not None:
            recs = case.subnormal(recs, f)
        return recs

    recs = to_recs(case.rays)
    seen = _seen(recs, f, k, c)
    expect = case.expect(seen)
    own = None
    if case.followup is not None:
        first = golden.hits_from_words(dev.trace(recs), f)
        first["t"] = first["t"].astype(np.float64)
        rays, expect, own = case.followup(case, seen, first, prec)
        recs = to_recs(rays)
        seen = _seen(recs, f, k, c)
    dev.stats(clear=True)
    hits = dev.trace(recs)
    st = dev.stats()
    anyr = recs.copy()
    anyr["flags"] |= P.RAY_ANY_HIT
    hits_any = dev.trace(anyr)
    res = golden.hits_from_words(hits, f)
    res_any = golden.hits_from_words(hits_any, f)
    hit = res["hit"]
    out = {"rays": len(recs), "cycles": st["busy_cycles"] / max(len(recs), 1)}
    out["holes"] = int((hit == 0)[expect == HIT].sum())
    false = (expect == MISS) & hit
    if own is not None:
        false |= hit & (res["prim"] == own) & (expect == HIT)
    out["false"] = int(false.sum())
    with np.errstate(invalid="ignore"):
        out["nan"] = int((hit & (np.isnan(res["t"]) | np.isnan(res["u"]) | np.isnan(res["v"]))).sum())
    dm_prim = res["prim"]
    if case.cand is not None:
        wrong = hit & ~(case.ring == dm_prim[:, None]).any(axis=1)
        out["double"] = _double_hits(case, packed, recs, prec, case.cand)
    elif "degenerate_from" in case.extra:
        # a hit on a zero-area triangle is wrong; the needles (1e-6 wide, the rays run along
        # their long edge) may be hit or missed
        a, b = case.extra["degenerate_from"], case.extra["degenerate_to"]
        wrong = hit & (dm_prim >= a) & (dm_prim < b)
        out["double"] = None
    else:
        # the float64 answer on the geometry the device holds (its rounded vertices)
        rv = f.to_float(f.from_float((case.mesh.vertices - c) * k)).astype(np.float64) / k + c
        rmesh = Mesh(rv, case.mesh.faces, name=case.mesh.name)
        with np.errstate(all="ignore"):
            ref = reference.mesh_f64(rmesh, seen)
            t_got = reference.t_f64(rmesh, np.where(hit, dm_prim, -1), seen)
        scale = np.abs(ref["t"]) + 1e-30
        with np.errstate(invalid="ignore"):
            wrong = hit & ref["hit"] & (dm_prim != ref["prim"]) & ~(np.abs(t_got - ref["t"]) <= 1e-3 * scale)
        out["double"] = None
    out["wrong"] = int(wrong.sum())
    inv = validate_rays(recs, f)
    hf = P.SPEC["hit_flags"]
    fl = hits["flags"].astype(np.int64)
    bad_flags = (((fl & hf["INVALID"]) != 0) != inv) | ((fl & (hf["OVERFLOW"] | hf["BUDGET"])) != 0)
    bad_flags |= inv & (hits["nodes"] != 0)
    out["flags"] = int(bad_flags.sum())
    out["anyhit"] = int((res["hit"] != res_any["hit"]).sum())
    out["invalid"] = int(inv.sum())
    return out


def config_names() -> list[str]:
    """Every configuration x intersector, as ``Simulator`` precision names."""
    return [p if i == "mt" else f"{p}-{i}" for p in cfg.PRECISIONS for i in cfg.INTERSECTORS]


def run_config(name: str, cases: dict[str, Case], board: str = "sim",
               golden: bool = False) -> dict[str, dict]:
    """Run ``cases`` on a simulated ``board`` built in configuration ``name`` (a precision
    name such as ``fp20`` (Moller-Trumbore) or ``fp32-watertight``), or with ``golden`` on
    that board's golden device: a session of :func:`rtunit.api.open` either way.

    Returns
    -------
    dict case name -> metrics dict (``None`` for a case the format cannot resolve)
    """
    from .. import api

    prec = cfg.precision(name)
    with api.open(board=board, precision=name, timeout=60, golden=golden) as s:
        return {cname: _measure(case, s.device, s.info, prec) if resolvable(case, prec) else None
                for cname, case in cases.items()}


def run_golden(name: str, cases: dict[str, Case], board: str = "sim") -> dict[str, dict]:
    """:func:`run_config` on the golden model instead of the simulated board (the same
    metrics, bit for bit the same hits; ``cycles`` is 0): fast enough for ``make test``."""
    return run_config(name, cases, board, golden=True)


def edge_holes_vs_embree(n: int = 6000, seed: int = 5) -> list[dict]:
    """Holes on rays through shared edges and vertices of the jittered grid, per offset:
    the golden model (bit-exact with the RTL) for fp32 Moller-Trumbore and watertight, and
    Embree (embreex, its default float32 intersector) on the same float32 rays.

    Returns
    -------
    list of dicts: shift, rays (must-hit rays), mt, watertight, embree
    """
    from ..model.bvh import scene_words

    rows = []
    for shift in (0.0, 1e4, 1e5):
        case = case_edges("e", shift, n, seed)
        recs = golden.rays_to_words(case.rays, cfg.precision("fp32").fmt)
        seen = _seen(recs, cfg.precision("fp32").fmt, 1.0, np.zeros(3))
        must = case.expect(seen) == HIT
        row = {"shift": shift, "rays": int(must.sum())}
        for isect in ("mt", "watertight"):
            pk = scene_words(case.mesh, cfg.precision("fp32").fmt, intersector=isect)
            h = golden.trace(pk.node_words, pk.tri_words, recs, cfg.precision("fp32").fmt,
                             intersector=isect)
            row[isect] = int((((h["flags"] & P.HIT_FLAG) == 0) & must).sum())
        row["embree"] = int((~reference.embree_trace(case.mesh, seen)["hit"] & must).sum())
        rows.append(row)
    return rows


def _cell(m: dict | None) -> str:
    if m is None:
        return "n/a"
    parts = [str(m[k]) if m[k] is not None else "-" for k in METRICS]
    return " / ".join(parts) + f" / {m['cycles']:.0f}"


def markdown(results: dict[str, dict[str, dict]], cases: dict[str, Case], seconds: float,
             embree_rows: list[dict] | None = None) -> str:
    """docs/numerics.md from ``{config: {case: metrics}}`` (and :func:`edge_holes_vs_embree`)."""
    cfgs = list(results)
    lines = [
        "# Numerical hard cases",
        "",
        "Generated by `make test-numerics` (`python -m rtunit.measure.numerics`, module "
        "`host/rtunit/measure/numerics.py`); do not edit by hand. Every case runs through the real "
        "path: host -> simulated serial link -> Verilated `rtunit_top` of that configuration "
        "(board `sim`), closest-hit and any-hit.",
        "",
        "Each cell: **holes / false hits / double hits / NaN / wrong prim / flag errors / "
        "any-hit disagreements / busy cycles per ray**. `-` = not counted for that case (double "
        "hits are counted on flat sheets only), `n/a` = the format cannot resolve the case "
        "(its ulp at the scene's coordinates exceeds a quarter of the case's feature size).",
        "",
        "| case | " + " | ".join(cfgs) + " |",
        "| --- | " + " | ".join("---" for _ in cfgs) + " |",
    ]
    for cname in cases:
        lines.append(f"| {cname} | " + " | ".join(_cell(results[c].get(cname)) for c in cfgs) + " |")
    lines += ["", "## Cases", ""]
    for cname, case in cases.items():
        n = next((results[c][cname]["rays"] for c in cfgs if results[c].get(cname)), len(case.rays))
        lines.append(f"- **{cname}** ({n} rays): {case.doc}.")
    if embree_rows:
        lines += ["", "## Shared-edge holes against Embree", "",
                  f"{embree_rows[0]['rays']:,}-ray version of `edges_*` (rays exactly through "
                  "shared vertices and edges of the jittered grid; must-hit rays only), fp32, "
                  "golden model (bit-exact with the RTL) and Embree's default intersector on "
                  "the same float32 rays:", "",
                  "| grid offset | must-hit rays | Moller-Trumbore | watertight | Embree |",
                  "| --- | --- | --- | --- | --- |"]
        for r in embree_rows:
            lines.append(f"| {r['shift']:g} | {r['rays']:,} | {r['mt']} | {r['watertight']} | "
                         f"{r['embree']} |")
    lines += ["", RULES, ""]
    if seconds:
        lines += [f"Suite time: {seconds / 60:.1f} min on this machine.", ""]
    return "\n".join(lines)


RULES = """## What decides, and what was fixed

- **Double hits.** The watertight test counts an edge value of exactly 0 as inside on both
  sides, so a ray exactly through a shared edge or vertex hits every triangle around it (the
  `double` column: a property, not an error). The closest-hit query still reports one
  primitive: the traversal tests leaves nearer-box first (ties: child 0) and triangles in
  record order, and a later hit must have `t < tbest` strictly, so among hits at the same `t`
  the first one tested wins, deterministically and identically in the RTL and the golden
  model. An any-hit query reports whichever it tests first; any-hit and closest-hit always
  agree on hit or miss (`anyhit` column).
- **Moller-Trumbore edge holes: the causes.** First, the host stored `e1 = p1 - p0` and
  `e2 = p2 - p0` of the *unrounded* float64 vertices, each rounded once, while `p0` was rounded
  on its own, so neighbouring triangles' corners `p0 + e1`, `p0 + e2` differed by up to an ulp
  of the coordinates: 489 / 679 / 685 holes of the about 5,470 must-hit rays of the table
  above at offsets 0 / 1e4 / 1e5 (Embree 34 / 0 / 0). The records now hold the differences of
  the *rounded* vertices (rtunit.model.bvh `pack`): 0 holes at 1e4 and 1e5. Second, near the origin
  438 holes were left, and measuring which test rejects them showed all three edge tests alike
  and the same count with float32 arithmetic on exact records (461) or with the tests done on
  `U, V` against `|det|` before the division (463), against 54 for float64 arithmetic on the
  same records: the barycentrics' own rounding (a few ulps of 1 times the origin's distance
  over the triangle size) differs between the two triangles of an edge, and both can reject
  the ray. rt_tri (and rt_tri_pipe, golden alike) now accepts `u, v >= -tau`,
  `u + v <= 1 + tau` with `tau = 16 * 2^-man_w` (docs/arithmetic.md, "Moller-Trumbore edge
  tolerance"; 4 / 8 / 16 / 32 ulps leave 72 / 15 / 3 / 0): fp32 Moller-Trumbore leaves fewer
  holes than Embree at every offset (table above; `make test` asserts it). The price is more
  double hits, and in the reduced formats, where `tau` is 0.2 % (fp20) or 1.6 % (fp16) of a
  triangle, rays near a convex edge of a mesh that hit the neighbouring face's extension
  first, with a `t` within about `tau` of the right one (a wrong primitive: none among the
  120 `box_planes` rays of the table; 2 in fp20 and 6 in fp16 of 400 on the golden model).
  Reduced-precision Moller-Trumbore has no false hits and no NaN in any case (asserted), but
  it is not hole-free: in fp16 a long ray at a large triangle has `|det|` beyond the format's
  range and misses (`box_planes`), and the rounding of `p0 - o` at fp16's 11 bits can still
  exceed `tau` on a shared edge (`edges_*`). No tolerance fixes both without false hits; the
  watertight test has neither problem and is the default on every board it fits (everything
  but the iCEBreaker).
- **Negative tmin.** The box test widens a negative exit by `1 - 7u` instead of `1 + 4 ulp`
  (docs/arithmetic.md), so `tmin < 0` is traced correctly (`tmin_tmax`: rays starting past the
  sheet and pointing away with tmin = -10 hit it at t = -1).
- **Invalid rays and runaway traversals.** Invalid rays are misses flagged INVALID after one
  cycle (the `invalid` case costs 2 busy cycles per ray); a cyclic scene ends each ray with
  the BUDGET flag after the node capacity's worth of visits (tests/system/test_numerics.py sends a
  self-pointing node by hand), and `bvh.validate_scene` refuses such scenes before upload.
- **1/det out of range.** In fp16 a large triangle seen by a long ray has `|det|` above
  1/(smallest normal), so `1/det` flushed to zero and made `t = u = v = 0`, which passed every
  test: false hits at t = 0 (`box_planes` in fp16 Moller-Trumbore). Both intersectors now
  treat a zero `1/det` as a miss (RTL and golden); fp16 Moller-Trumbore misses those rays
  instead (its `holes`), the watertight test's determinant is smaller and keeps them.
- **Spawned rays** use `rays.spawn_origin` (Wachter and Binder's offset scaled to the
  format); in every configuration none re-hits its own surface (`spawned*`: reflected rays off
  a convex sphere must miss, inward rays must hit the far side)."""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.numerics", description=__doc__.split("\n")[0])
    ap.add_argument("--configs", default=",".join(config_names()),
                    help="comma-separated configuration names (default: all)")
    ap.add_argument("--cases", default=None, help="comma-separated case names (default: all)")
    ap.add_argument("--rays", type=int, default=240, help="rays per case (default 240)")
    ap.add_argument("--out", default=None, help="markdown file to write (default: stdout)")
    args = ap.parse_args(argv)
    cases = all_cases(args.rays)
    if args.cases:
        names = args.cases.split(",")
        unknown = [c for c in names if c not in cases]
        if unknown:
            print(f"unknown case(s) {', '.join(unknown)}; choose from {', '.join(cases)}",
                  file=sys.stderr)
            return 2
        cases = {c: cases[c] for c in names}
    t0 = time.monotonic()
    results = {}
    for name in args.configs.split(","):
        t1 = time.monotonic()
        results[name] = run_config(name, cases)
        print(f"{name}: {time.monotonic() - t1:.0f} s", file=sys.stderr)
    text = markdown(results, cases, time.monotonic() - t0)
    if args.out:
        Path(args.out).write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

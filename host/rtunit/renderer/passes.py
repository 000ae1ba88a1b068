"""The pass planner and the wavefront renderer.

A render is a sequence of *passes*, each one batch of rays traced through a
:class:`rtunit.renderer.tracers.Tracer`:

=========== ============ ==========================================================
pass        query        rays come from
=========== ============ ==========================================================
primary     closest hit  the camera, one per pixel
shadow      any hit      diffuse hits facing a light (one per light sample), tmax =
                         distance to the light sample
reflection  closest hit  mirror hits, and glass hits (weighted by Fresnel)
refraction  closest hit  glass hits without total internal reflection
ao          any hit      primary diffuse hits (``ao_samples`` each), tmax = AO radius
indirect    closest hit  diffuse hits (``spp`` per primary hit, one per deeper hit)
=========== ============ ==========================================================

:func:`plan` lists the passes a scene calls for: no light, no shadow pass; no mirror or glass,
no reflection or refraction pass; AO and indirect only when the options ask. Within a pass
only the pixels whose hit needs it spawn rays, and a path whose weight falls below
:data:`MIN_WEIGHT` spawns nothing.

Passes are planned and shaded on the host and only traced through the tracer, so moving ray
generation onto the chip later changes the tracer, not scenes or plans. Random numbers are
hashes of path keys (rtunit.renderer.sampling), so two tracers that agree on the hits give the
same image.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import srgb
from .rays import spawn_origin
from ..scenes.model import Scene, face_normals
from . import sampling as S

PASS_NAMES = ("primary", "shadow", "reflection", "refraction", "ao", "indirect")
ANY_HIT = {"shadow": True, "ao": True}
#: a spawned path whose largest colour weight is below this is dropped
MIN_WEIGHT = 1e-3


def plan(scene: Scene) -> list[str]:
    """The pass names the scene calls for, in :data:`PASS_NAMES` order."""
    kinds = {m.kind for m in scene.materials}
    o = scene.options
    diffuse = any(diffuse_fraction(m) > 0 for m in scene.materials)
    want = {"primary": True,
            "shadow": bool(scene.lights) and diffuse,
            "reflection": o.max_depth > 0 and bool(kinds & {"mirror", "glass"}),
            "refraction": o.max_depth > 0 and "glass" in kinds,
            "ao": o.ao_samples > 0 and diffuse,
            "indirect": o.indirect and o.max_depth > 0 and diffuse}
    return [p for p in PASS_NAMES if want[p]]


def diffuse_fraction(m) -> float:
    """The part of a material's hits shaded as diffuse (direct light, AO, indirect)."""
    if m.kind == "mirror":
        return 1.0 - m.metallic
    if m.kind == "glass":
        return 1.0 - m.transmission
    return 1.0


@dataclass
class PassRecord:
    """What one pass traced: host ray count and the tracer's counters (summed over batches)."""

    name: str
    rays: int = 0
    stats: dict = field(default_factory=dict)
    batches: list = field(default_factory=list)     # (rays, stats) of every batch

    def add(self, n: int, stats: dict | None) -> None:
        self.rays += n
        self.batches.append((n, dict(stats or {})))
        for k, v in (stats or {}).items():
            self.stats[k] = self.stats.get(k, 0) + v


@dataclass
class _Paths:
    """A wavefront of paths: origins, unit directions, colour weights, pixels, keys."""

    o: np.ndarray
    d: np.ndarray
    w: np.ndarray
    pix: np.ndarray
    key: np.ndarray

    def __len__(self) -> int:
        return len(self.pix)

    @staticmethod
    def cat(parts: list["_Paths"]) -> "_Paths":
        return _Paths(*(np.concatenate([getattr(p, f) for p in parts])
                        for f in ("o", "d", "w", "pix", "key")))

    def select(self, m) -> "_Paths":
        return _Paths(self.o[m], self.d[m], self.w[m], self.pix[m], self.key[m])


def _rays(o, d, tmax) -> np.ndarray:
    r = np.empty((len(o), 8))
    r[:, 0:3], r[:, 3:6], r[:, 6], r[:, 7] = o, d, 0.0, tmax
    return r


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


class Renderer:
    """Render a scene through a tracer, pass by pass.

    Parameters
    ----------
    scene : Scene
    tracer : rtunit.renderer.tracers.Tracer
    precision : str
        Device configuration name; scales the self-intersection offset (rtunit.renderer.rays).
    width, height : int, optional
        Image size (default: the scene's options).

    Attributes
    ----------
    records : dict name -> PassRecord, in the order passes were first traced
    """

    def __init__(self, scene: Scene, tracer, precision: str = "fp32",
                 width: int | None = None, height: int | None = None):
        self.scene = scene
        self.tracer = tracer
        self.precision = precision
        self.w = int(width or scene.options.width)
        self.h = int(height or scene.options.height)
        self.records: dict[str, PassRecord] = {}
        self.planned = plan(scene)
        o = scene.options
        self.extent = scene.extent()
        self.ao_radius = o.ao_radius if o.ao_radius is not None else 0.25 * self.extent
        self.ng = face_normals(scene.mesh.vertices, scene.mesh.faces)
        mats = scene.materials
        self.m_base = np.array([m.base_color for m in mats], dtype=np.float64)
        self.m_emis = np.array([m.emissive for m in mats], dtype=np.float64)
        self.m_metal = np.array([m.metallic for m in mats], dtype=np.float64)
        self.m_trans = np.array([m.transmission for m in mats], dtype=np.float64)
        self.m_ior = np.array([m.ior for m in mats], dtype=np.float64)
        self.m_diffuse = np.array([diffuse_fraction(m) for m in mats], dtype=np.float64)
        kind = np.array([m.kind for m in mats])
        self.m_mirror = kind == "mirror"
        self.m_glass = kind == "glass"

    # ---------------------------------------------------------------- tracing
    def trace(self, name: str, rays: np.ndarray) -> dict:
        """Trace one batch of pass ``name`` and record it."""
        if name not in self.planned:
            raise AssertionError(f"pass {name!r} traced but not planned ({self.planned})")
        res, stats = self.tracer.trace(rays, ANY_HIT.get(name, False), label=name)
        self.records.setdefault(name, PassRecord(name)).add(len(rays), stats)
        return res

    def spawn(self, p, ng_side) -> np.ndarray:
        """Origins (N, 3) of rays leaving hit points ``p`` to the side of ``ng_side``."""
        return spawn_origin(p, ng_side, self.precision, self.extent)

    # ---------------------------------------------------------------- render
    def render(self) -> np.ndarray:
        """Trace every pass; returns the linear (H, W, 3) float64 radiance image."""
        sc, opt = self.scene, self.scene.options
        n = self.w * self.h
        cam = sc.camera.rays(self.w, self.h)
        self.L = np.zeros((n, 3))
        wave = {"primary": _Paths(cam[:, 0:3], cam[:, 3:6], np.ones((n, 3)),
                                  np.arange(n), S.pixel_keys(n, opt.seed))}
        for depth in range(opt.max_depth + 1):
            parts, results = [], []
            for name in ("primary", "reflection", "refraction", "indirect"):
                paths = wave.get(name)
                if paths is None or not len(paths):
                    continue
                results.append(self.trace(name, _rays(paths.o, paths.d, np.inf)))
                parts.append(paths)
            if not parts:
                break
            paths = _Paths.cat(parts)
            res = {k: np.concatenate([r[k] for r in results])
                   for k in ("hit", "t", "u", "v", "prim")}
            wave = self._shade(paths, res, depth)
        return self.L.reshape(self.h, self.w, 3)

    def _shade(self, paths: _Paths, res: dict, depth: int) -> dict:
        sc, opt = self.scene, self.scene.options
        hit = np.asarray(res["hit"], dtype=bool)
        miss = ~hit
        np.add.at(self.L, paths.pix[miss], paths.w[miss] * opt.background)
        hp = paths.select(hit)
        if not len(hp):
            return {}
        prim = np.asarray(res["prim"])[hit].astype(np.int64)
        u = np.asarray(res["u"], dtype=np.float64)[hit]
        v = np.asarray(res["v"], dtype=np.float64)[hit]
        # the hit point from the barycentrics lies on the triangle: the error of the device's
        # t (large in the narrow formats) moves it along the surface, never off it
        c = sc.mesh.vertices[sc.mesh.faces[prim]]
        p = (1 - u - v)[:, None] * c[:, 0] + u[:, None] * c[:, 1] + v[:, None] * c[:, 2]
        ng = self.ng[prim]
        front = np.einsum("ij,ij->i", ng, hp.d) < 0
        ngf = np.where(front[:, None], ng, -ng)                 # faces the incoming ray
        cn = sc.normals[prim]
        ns = _unit((1 - u - v)[:, None] * cn[:, 0] + u[:, None] * cn[:, 1] + v[:, None] * cn[:, 2])
        ns = np.where((np.einsum("ij,ij->i", ns, ngf) < 0)[:, None], -ns, ns)
        bad = ~np.isfinite(ns).all(axis=1) | (np.linalg.norm(ns, axis=1) == 0)
        ns[bad] = ngf[bad]
        mat = sc.face_material[prim]
        base, metal = self.m_base[mat], self.m_metal[mat]
        mirror, glass = self.m_mirror[mat], self.m_glass[mat]
        np.add.at(self.L, hp.pix, hp.w * self.m_emis[mat])

        # diffuse part: all of a diffuse material, (1 - metallic) of a mirror, (1 -
        # transmission) of glass
        wd = hp.w * base * self.m_diffuse[mat][:, None]
        dm = wd.max(axis=1) > MIN_WEIGHT
        self._direct(p[dm], ngf[dm], ns[dm], wd[dm], hp.pix[dm], hp.key[dm])
        self._ambient(p[dm], ngf[dm], ns[dm], wd[dm], hp.pix[dm], hp.key[dm], depth)

        wave: dict[str, list] = {}
        if depth < opt.max_depth:
            if opt.indirect:
                k = opt.spp if depth == 0 else 1
                for s in range(k):
                    key = S.child_key(hp.key[dm], 0x1000 + s)
                    dirs = S.cosine_hemisphere(ns[dm], S.uniform(key, 0), S.uniform(key, 1))
                    ok = np.einsum("ij,ij->i", dirs, ngf[dm]) > 0
                    wave.setdefault("indirect", []).append(_Paths(
                        self.spawn(p[dm][ok], ngf[dm][ok]), dirs[ok], wd[dm][ok] / k,
                        hp.pix[dm][ok], key[ok]))
            self._specular(hp, p, ngf, ns, mat, mirror, glass, base, metal, front, wave)
        out = {}
        for name, lst in wave.items():
            pp = _Paths.cat(lst)
            pp = pp.select(pp.w.max(axis=1) > MIN_WEIGHT)
            if len(pp):
                out[name] = pp
        return out

    def _specular(self, hp, p, ngf, ns, mat, mirror, glass, base, metal, front, wave) -> None:
        d = hp.d
        cosi = -np.einsum("ij,ij->i", d, ns)
        refl = d + 2 * cosi[:, None] * ns
        # a shading normal can tilt the reflection below the surface: use the geometric one
        below = np.einsum("ij,ij->i", refl, ngf) <= 0
        gcos = -np.einsum("ij,ij->i", d, ngf)
        refl[below] = (d + 2 * gcos[:, None] * ngf)[below]
        if mirror.any():
            m = mirror
            wave.setdefault("reflection", []).append(_Paths(
                self.spawn(p[m], ngf[m]), _unit(refl[m]), hp.w[m] * base[m] * metal[m][:, None],
                hp.pix[m], S.child_key(hp.key[m], 0x2000)))
        if glass.any():
            g = glass
            eta = np.where(front[g], 1.0 / self.m_ior[mat[g]], self.m_ior[mat[g]])
            ci = np.clip(cosi[g], 0.0, 1.0)
            k = 1 - eta ** 2 * (1 - ci ** 2)
            tir = k < 0
            ct = np.sqrt(np.maximum(k, 0.0))
            rs = (eta * ci - ct) / (eta * ci + ct)
            rp = (ci - eta * ct) / (ci + eta * ct)
            fr = np.where(tir, 1.0, 0.5 * (rs ** 2 + rp ** 2))
            tw = hp.w[g] * self.m_trans[mat[g]][:, None]
            wave.setdefault("reflection", []).append(_Paths(
                self.spawn(p[g], ngf[g]), _unit(refl[g]), tw * fr[:, None], hp.pix[g],
                S.child_key(hp.key[g], 0x3000)))
            tdir = _unit(eta[:, None] * d[g] + (eta * ci - ct)[:, None] * ns[g])
            ok = ~tir & (np.einsum("ij,ij->i", tdir, ngf[g]) < 0)
            wave.setdefault("refraction", []).append(_Paths(
                self.spawn(p[g][ok], -ngf[g][ok]), tdir[ok],
                (tw * (1 - fr)[:, None] * base[g])[ok], hp.pix[g][ok],
                S.child_key(hp.key[g][ok], 0x4000)))

    def _direct(self, p, ngf, ns, wd, pix, key) -> None:
        """Direct light from every light sample, through one shadow pass."""
        if not self.scene.lights or not len(p):
            return
        rays, contrib, where = [], [], []
        dim = 0
        for li in self.scene.lights:
            for s in range(li.n_samples):
                wi, dist, e = self._light_sample(li, s, p, key, dim)
                dim += 2
                cos = np.einsum("ij,ij->i", ns, wi)
                c = wd * e * (np.maximum(cos, 0.0) / np.pi)[:, None]
                ok = (np.einsum("ij,ij->i", ngf, wi) > 0) & (c.max(axis=1) > 0)
                if ok.any():
                    rays.append(_rays(self.spawn(p[ok], ngf[ok]), wi[ok], dist[ok]))
                    contrib.append(c[ok])
                    where.append(pix[ok])
        if not rays:
            return
        res = self.trace("shadow", np.concatenate(rays))
        lit = ~np.asarray(res["hit"], dtype=bool)
        c, w = np.concatenate(contrib), np.concatenate(where)
        np.add.at(self.L, w[lit], c[lit])

    def _light_sample(self, li, s, p, key, dim):
        """Unit direction to the light (N, 3), distance (N,), irradiance factor (N, 3)."""
        n = len(p)
        col = li.color * li.intensity
        if li.kind == "directional":
            wi = np.broadcast_to(-li.direction, (n, 3)).copy()
            return wi, np.full(n, np.inf), np.broadcast_to(col, (n, 3))
        if li.kind in ("point", "spot"):
            q = np.broadcast_to(li.position, (n, 3))
            scale = np.ones(n)
        elif li.kind == "area":
            a = (s + S.uniform(key, dim)) / li.n_samples
            b = S.uniform(key, dim + 1)
            q = li.position + a[:, None] * li.edge_u + b[:, None] * li.edge_v
            nl = np.cross(li.edge_u, li.edge_v)
            area = float(np.linalg.norm(nl))
            nl = nl / area
            scale = np.maximum(np.einsum("ij,j->i", _unit(p - q), nl), 0.0) * area / li.n_samples
        else:                                                # sphere: its visible half
            z = 1 - 2 * S.uniform(key, dim)
            phi = 2 * np.pi * S.uniform(key, dim + 1)
            r = np.sqrt(np.maximum(0.0, 1 - z * z))
            sd = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
            flip = np.einsum("ij,ij->i", sd, p - li.position) < 0
            sd[flip] = -sd[flip]
            q = li.position + li.radius * sd
            scale = np.full(n, 1.0 / li.n_samples)
        dv = q - p
        dist = np.linalg.norm(dv, axis=1)
        wi = dv / np.maximum(dist, 1e-300)[:, None]
        if li.kind == "spot":
            cosang = -np.einsum("ij,j->i", wi, li.direction)
            ci, co = np.cos(np.deg2rad(li.inner_deg)), np.cos(np.deg2rad(li.outer_deg))
            x = np.clip((cosang - co) / max(ci - co, 1e-9), 0.0, 1.0)
            scale = scale * x * x * (3 - 2 * x)
        e = col[None, :] * (scale / np.maximum(dist, 1e-300) ** 2)[:, None]
        return wi, dist, e

    def _ambient(self, p, ngf, ns, wd, pix, key, depth) -> None:
        """Ambient light on diffuse hits, scaled by AO visibility on primary hits."""
        opt = self.scene.options
        if opt.ambient <= 0 or not len(p):
            return
        if opt.ao_samples <= 0 or depth > 0:
            np.add.at(self.L, pix, wd * opt.ambient)
            return
        rays, owner = [], []
        for s in range(opt.ao_samples):
            k = S.child_key(key, 0x5000 + s)
            dirs = S.cosine_hemisphere(ns, S.uniform(k, 0), S.uniform(k, 1))
            ok = np.einsum("ij,ij->i", dirs, ngf) > 0
            idx = np.flatnonzero(ok)
            rays.append(_rays(self.spawn(p[idx], ngf[idx]), dirs[idx], self.ao_radius))
            owner.append(idx)
        res = self.trace("ao", np.concatenate(rays))
        own = np.concatenate(owner)
        vis = np.zeros(len(p))
        np.add.at(vis, own[~np.asarray(res["hit"], dtype=bool)], 1.0)
        np.add.at(self.L, pix, wd * (opt.ambient * vis / opt.ao_samples)[:, None])


def to_srgb8(img: np.ndarray) -> np.ndarray:
    """Linear radiance (H, W, 3) -> uint8 sRGB codes: clamped to [0, 1], the standard
    piecewise sRGB curve (:func:`rtunit.model.srgb.encode8`, the curve the frame unit's table
    holds), rounded."""
    return srgb.encode8(img)

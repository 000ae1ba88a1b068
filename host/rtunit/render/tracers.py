"""Tracers: where a pass's rays go.

Every tracer has ``trace(rays, any_hit, label="") -> (result, stats)``:

- ``rays`` (N, 8) float64 ``ox oy oz dx dy dz tmin tmax`` in the scene's frame;
- ``result`` a dict of (N,) arrays ``hit`` bool, ``t``, ``u``, ``v`` float, ``prim`` int64
  (-1 on a miss); with ``any_hit`` only ``hit`` is meaningful;
- ``stats`` a dict of counters for the batch (the device's STATS fields where it has them:
  ``rays_in``, ``node_visits``, ``tri_tests``, ``busy_cycles``, ``cycles``), or {}.

:class:`GoldenTracer` runs the bit-exact golden model; :class:`EmbreeTracer` is the float64
reference (Embree picks the triangle, its t is recomputed in float64); the device tracer is
in rtunit.render.device_tracer.
"""

from __future__ import annotations

import numpy as np

from .. import config as cfg
from .. import golden
from ..bvh import scene_words


def to_device_frame(mesh, rays: np.ndarray, exp_w: int) -> tuple[np.ndarray, np.ndarray]:
    """Rays in the device frame of ``mesh`` (rtunit.mesh.Mesh.device_frame) for a format with
    ``exp_w`` exponent bits, with unit directions there.

    The device frame scales a narrow format's scene to about 32 units; unit directions keep
    the intersector's products (about position x direction x edge) inside fp16's range,
    which directions scaled with the scene overflow. t then scales too.

    Returns
    -------
    rays : (N, 8) float64 in the device frame
    scale : (N,) float64, device t = scene t * scale
    """
    _, r = mesh.device_frame(np.asarray(rays, dtype=np.float64), exp_w)
    if exp_w >= 8:
        return r, np.ones(len(r))
    s = np.linalg.norm(r[:, 3:6], axis=1)
    s = np.where(s > 0, s, 1.0)
    r[:, 3:6] /= s[:, None]
    r[:, 6:8] *= s[:, None]
    return r, s


def from_device_frame(res: dict, scale: np.ndarray) -> dict:
    """Undo :func:`to_device_frame`'s scaling of t in a decoded result."""
    res["t"] = np.asarray(res["t"], dtype=np.float64) / scale
    return res


class EmbreeTracer:
    """The reference: Embree finds the hit triangle, float64 gives its t, u, v."""

    name = "embree"

    def __init__(self, mesh):
        self.mesh = mesh
        self._scene = None

    def trace(self, rays, any_hit: bool, label: str = "") -> tuple[dict, dict]:
        try:
            from embreex import rtcore_scene as rtcs
            from embreex.mesh_construction import TriangleMesh
        except ImportError:
            raise RuntimeError("the reference tracer (and --plan) needs embreex: "
                               "pip install embreex") from None

        r = np.asarray(rays, dtype=np.float64)
        n = len(r)
        if n == 0:
            return {"hit": np.zeros(0, bool), "t": np.zeros(0), "u": np.zeros(0),
                    "v": np.zeros(0), "prim": np.zeros(0, np.int64)}, {"rays_in": 0}
        if self._scene is None:
            self._scene = rtcs.EmbreeScene()
            TriangleMesh(self._scene, np.ascontiguousarray(self.mesh.vertices, dtype=np.float32),
                         np.ascontiguousarray(self.mesh.faces, dtype=np.int32))
        far = np.minimum(r[:, 7], np.finfo(np.float32).max)
        res = self._scene.run(np.ascontiguousarray(r[:, 0:3], dtype=np.float32),
                              np.ascontiguousarray(r[:, 3:6], dtype=np.float32),
                              dists=np.ascontiguousarray(far, dtype=np.float32), output=1)
        prim = np.asarray(res["primID"], dtype=np.int64)
        hit = (np.asarray(res["geomID"]) >= 0) & (prim >= 0)
        out = {"hit": hit, "prim": np.where(hit, prim, -1)}
        # float64 t, u, v of the triangle Embree chose (Moller-Trumbore in float64)
        c = self.mesh.vertices[self.mesh.faces[np.where(hit, prim, 0)]]
        e1, e2 = c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]
        o, d = r[:, 0:3], r[:, 3:6]
        pv = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            tv = o - c[:, 0]
            u = np.einsum("ij,ij->i", tv, pv) * inv
            q = np.cross(tv, e1)
            v = np.einsum("ij,ij->i", d, q) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
        ok = hit & np.isfinite(t)
        out["t"] = np.where(ok, t, np.inf)
        out["u"] = np.where(ok, np.clip(u, 0, 1), 0.0)
        out["v"] = np.where(ok, np.clip(v, 0, 1), 0.0)
        return out, {"rays_in": n}


class GoldenTracer:
    """The bit-exact golden model of the device (no board, no link): the device's results and
    its per-ray node and triangle counts, without cycles."""

    name = "golden"

    def __init__(self, mesh, precision: str | cfg.Precision = "fp32"):
        self.prec = cfg.precision(precision) if isinstance(precision, str) else precision
        self.fmt = self.prec.fmt
        self.mesh = mesh
        dmesh, _ = mesh.device_frame(np.zeros((0, 8)), self.fmt.exp_w)
        self.packed = scene_words(dmesh, self.fmt, intersector=self.prec.intersector,
                                  quantized=self.prec.quantized)

    def trace(self, rays, any_hit: bool, label: str = "") -> tuple[dict, dict]:
        r, scale = to_device_frame(self.mesh, rays, self.fmt.exp_w)
        recs = golden.rays_to_words(r, self.fmt, any_hit=any_hit)
        hits = golden.trace(self.packed.node_words, self.packed.tri_words, recs, self.fmt,
                            intersector=self.prec.intersector, quantized=self.prec.quantized)
        res = from_device_frame(golden.hits_from_words(hits, self.fmt), scale)
        return res, {"rays_in": len(r), "node_visits": int(res["nodes"].sum()),
                     "tri_tests": int(res["tris"].sum())}

"""Tracers: where a pass's rays go.

Every tracer has ``trace(rays, any_hit, label="") -> (result, stats)``:

- ``rays`` (N, 8) float64 ``ox oy oz dx dy dz tmin tmax`` in the scene's frame;
- ``result`` a dict of (N,) arrays ``hit`` bool, ``t``, ``u``, ``v`` float, ``prim`` int64
  (-1 on a miss); with ``any_hit`` only ``hit`` is meaningful;
- ``stats`` a dict of counters for the batch (the device's STATS fields where it has them:
  ``rays_in``, ``node_visits``, ``tri_tests``, ``busy_cycles``, ``cycles``), or {}.

:class:`Float64Tracer` is the float64 reference (every ray against every face in
float64: it chooses its own hits); :class:`EmbreeTracer` is Embree's float32 choice of
triangle with its t recomputed in float64 (fast: ``--plan`` counts rays with it); the
device tracer is :class:`SessionTracer` on an open :class:`rtunit.api.Session` (the golden
model's: :class:`rtunit.api.GoldenTracer`).
"""

from __future__ import annotations

import numpy as np


class Float64Tracer:
    """The reference: each ray's closest hit among all the mesh's faces, chosen and computed
    in float64 (:func:`rtunit.renderer.reference.mesh_f64`, Moller-Trumbore on the mesh's
    own vertices, [tmin, tmax) honoured), independent of any float32 arithmetic; any-hit
    rays get the closest hit too (the same hit or miss)."""

    name = "float64"

    def __init__(self, mesh):
        self.mesh = mesh

    def trace(self, rays, any_hit: bool, label: str = "") -> tuple[dict, dict]:
        from .reference import mesh_f64

        r = np.asarray(rays, dtype=np.float64)
        res = mesh_f64(self.mesh, r)
        res["u"] = np.clip(res["u"], 0.0, 1.0)
        res["v"] = np.clip(res["v"], 0.0, 1.0)
        return res, {"rays_in": len(r)}


#: what the effects' figures and tests measure images against (docs/effects.md)
ReferenceTracer = Float64Tracer


class EmbreeTracer:
    """Embree (float32) finds the hit triangle, float64 gives its t, u, v."""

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


class SessionTracer:
    """A pass's rays through an open :class:`rtunit.api.Session`: a board, a simulated board or
    the golden model. The session uploads the scene once and handles the narrow formats'
    device frame; each batch's counters are what the device measured for it (the STATS
    deltas of :attr:`rtunit.api.Session.last_trace`), or for the golden model its node visits
    and triangle tests.

    Parameters
    ----------
    session : rtunit.api.Session
    mesh : rtunit.scenes.mesh.Mesh, in the scene frame
    progress : None or bool
        Progress bars per batch (see :meth:`rtunit.api.Session.trace`).
    """

    def __init__(self, session, mesh, progress=None):
        self.session, self.mesh, self.progress = session, mesh, progress
        self.prec = session.precision
        self.name = "golden" if session.golden else "device"
        packed = session.upload(mesh, progress=progress)
        self.n_tris, self.n_records = packed.n_tris, packed.n_records
        self.clock_hz = session.info.clock_hz

    def trace(self, rays, any_hit: bool, label: str = "") -> tuple[dict, dict]:
        res = self.session.trace(rays, any_hit, progress=self.progress,
                                 desc=f"{label or 'trace'} rays")
        stats = self.session.last_trace.get("stats")
        if stats is None:                                  # golden model: no cycles
            stats = {"rays_in": len(res["hit"]), "node_visits": int(res["nodes"].sum()),
                     "tri_tests": int(res["tris"].sum())}
        return res, stats

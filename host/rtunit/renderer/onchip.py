"""Frames made on the chip: a Scene as the frame unit's inputs, and their float64 reference.

:func:`frame_inputs` turns a :class:`rtunit.scenes.Scene` into what the host uploads and sends
for a FRAME (docs/frame.md, docs/protocol.md "Frames on the chip"): the packed scene, the
camera in the device frame, the light and material tables and the per-record material
index. :func:`golden_frame` renders it with the bit-exact model
(:func:`rtunit.model.frame.render_frame`). :func:`reference_frame` is the independent
float64 reference of the same frame: its own hits (every ray against every face of the mesh,
:class:`rtunit.renderer.tracers.Float64Tracer`), the same shading terms in float64 and the
exact sRGB curve. Only the integer jitter hash is shared, so both look through the same
points of every pixel.

The unit shades what it has programs for: point, spot and directional lights, diffuse
materials with emission, ambient light and the background; a mirror or glass material is
shaded by its diffuse part (``base_color * diffuse_fraction``) until its program exists, and
area or sphere lights are refused (the host plans those passes itself).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import config as cfg
from .. import protocol as P
from ..model import frame as F
from ..model import srgb
from ..scenes.mesh import device_scene
from .passes import diffuse_fraction
from .rays import ORIGIN_FRACTION, _ulps, spawn_origin
from .tracers import Float64Tracer

#: the light kinds the frame unit has programs for, each as a light of the Cornell box
#: (whose own area light has none yet): what tests/host/test_frame_model.py and
#: ``python -m rtunit.measure.frame`` render
LIGHT_KINDS = ("point", "spot", "directional")


def cornell_lights(kinds=LIGHT_KINDS) -> list:
    """Lights of ``kinds`` for the Cornell box: a point light under the ceiling, a spot from
    the front left onto the floor, a directional light in at the open side."""
    from ..scenes.model import Light

    out = {"point": Light("point", color=np.array([1.0, 0.85, 0.7]), intensity=0.6,
                          position=np.array([0.5, 0.9, 0.5])),
           "spot": Light("spot", intensity=1.5, position=np.array([0.2, 0.8, 0.9]),
                         direction=np.array([0.3, -1.0, -0.5]), inner_deg=15.0, outer_deg=30.0),
           "directional": Light("directional", color=np.array([0.9, 0.9, 1.0]), intensity=0.6,
                                direction=np.array([0.3, -0.5, -1.0]))}
    return [out[k] for k in kinds]


def cornell_frame_scene(kinds=LIGHT_KINDS):
    """The built-in ``cornell`` with :func:`cornell_lights` instead of its area light."""
    from ..scenes.builtin import cornell

    s = cornell()
    s.lights = cornell_lights(kinds)
    return s


@dataclass
class FrameInputs:
    """Everything a FRAME needs, in the device's words.

    Attributes
    ----------
    packed : rtunit.model.bvh.PackedScene
    frame : ((3,) float64, float) or None, the device frame (``Mesh.device_transform``)
    req : FRAME_REQ_DTYPE record
    camera : CAMERA_DTYPE record
    lights : LIGHT_DTYPE array
    materials : MATERIAL_DTYPE array
    tri_mat : (n_tris,) uint8, material index per triangle record
    precision : rtunit.config.Precision
    stack_depth : int
    """

    packed: object
    frame: object
    req: np.ndarray
    camera: np.ndarray
    lights: np.ndarray
    materials: np.ndarray
    tri_mat: np.ndarray
    precision: object
    stack_depth: int


def camera_vectors(cam, width: int, height: int) -> tuple[np.ndarray, ...]:
    """eye, c00, du, dv (float64, scene frame) of a CameraSpec: ``c00 + x du + y dv`` is the
    direction through the centre of pixel (x, y), as :func:`rtunit.scenes.camera.look_at_rays`
    aims (not normalized)."""
    eye = np.asarray(cam.eye, dtype=np.float64)
    fwd = np.asarray(cam.target, dtype=np.float64) - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, np.asarray(cam.up, dtype=np.float64))
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    half_h = np.tan(np.deg2rad(cam.yfov_deg) / 2.0)
    half_w = half_h * width / height
    du = right * (2.0 * half_w / width)
    dv = -up * (2.0 * half_h / height)
    c00 = fwd + right * (-half_w + half_w / width) + up * (half_h - half_h / height)
    return eye, c00, du, dv


def frame_inputs(scene, precision="fp32", width: int | None = None, height: int | None = None,
                 spp: int = 1, seed: int | None = None, jitter: bool | None = None,
                 rgb565: bool = False, stack_depth: int = 32) -> FrameInputs:
    """The FRAME of ``scene`` for a device running ``precision``.

    Parameters
    ----------
    scene : rtunit.scenes.Scene
    precision : str or rtunit.config.Precision
    width, height : int, optional (default: the scene's options)
    spp : int, 1..256
    seed : int, optional (default: the scene's)
    jitter : bool, optional (default: ``spp > 1``)
    rgb565 : bool
    stack_depth : int

    Returns
    -------
    FrameInputs

    Raises
    ------
    ValueError
        An area or sphere light (no program for it yet), or a size/count beyond
        ``[frame_caps]``.
    """
    prec = cfg.precision(precision) if isinstance(precision, str) else precision
    fmt = prec.fmt
    W = int(width or scene.options.width)
    H = int(height or scene.options.height)
    jitter = spp > 1 if jitter is None else jitter
    for i, li in enumerate(scene.lights):
        if li.kind not in P.LIGHT_KIND:
            raise ValueError(f"light[{i}] is {li.kind!r}: the frame unit has programs for "
                             f"{', '.join(P.LIGHT_KIND)} lights only (docs/frame.md)")
    packed, frame = device_scene(scene.mesh, prec, stack_depth)
    c, k = (np.zeros(3), 1.0) if frame is None else frame
    bits = lambda x: int(fmt.from_float(float(x)).reshape(-1)[0])  # noqa: E731

    eye, c00, du, dv = camera_vectors(scene.camera, W, H)
    cam = np.zeros(1, P.CAMERA_DTYPE)
    for name, vec in (("eye", (eye - c) * k), ("c00", c00), ("du", du), ("dv", dv)):
        for j, ax in enumerate("xyz"):
            cam[f"{name}_{ax}"] = bits(vec[j])

    lights = np.zeros(len(scene.lights), P.LIGHT_DTYPE)
    for i, li in enumerate(scene.lights):
        lights[i]["kind"] = P.LIGHT_KIND[li.kind]
        for j, ch in enumerate("rgb"):
            lights[i][f"col_{ch}"] = bits(li.color[j])
        # 1/r^2 in the device frame: r scales by k, so a point or spot light's intensity by k^2
        lights[i]["intensity"] = bits(li.intensity * (1.0 if li.kind == "directional" else k * k))
        d = np.asarray(li.direction, dtype=np.float64)
        d = d / np.linalg.norm(d)
        for j, ax in enumerate("xyz"):
            lights[i][f"pos_{ax}"] = bits((li.position[j] - c[j]) * k)
            lights[i][f"dir_{ax}"] = bits(d[j])
        ci, co = np.cos(np.deg2rad(li.inner_deg)), np.cos(np.deg2rad(li.outer_deg))
        lights[i]["cos_outer"] = bits(co)
        lights[i]["inv_cone"] = bits(1.0 / max(ci - co, 1e-9))

    mats = np.zeros(len(scene.materials), P.MATERIAL_DTYPE)
    for i, m in enumerate(scene.materials):
        mats[i]["kind"] = P.MAT_KIND["diffuse"]
        for j, ch in enumerate("rgb"):
            mats[i][f"base_{ch}"] = bits(m.base_color[j] * diffuse_fraction(m))
            mats[i][f"emis_{ch}"] = bits(m.emissive[j])
    prim = packed.tri_words.reshape(-1, P.TRI_WORDS)[:, -1].astype(np.int64)
    tri_mat = np.asarray(scene.face_material, dtype=np.int64)[prim].astype(np.uint8)

    ext = scene.extent() * k
    req = np.zeros(1, P.FRAME_REQ_DTYPE)
    req["width"], req["height"], req["spp"] = W, H, spp
    req["flags"] = ((P.FRAME_FLAGS["JITTER"] if jitter else 0)
                    | (P.FRAME_FLAGS["RGB565"] if rgb565 else 0))
    req["ulp_shift"] = int(np.log2(_ulps(prec)))
    req["seed"] = scene.options.seed if seed is None else seed
    req["n_lights"], req["n_materials"] = len(lights), len(mats)
    for j, ch in enumerate("rgb"):
        req[f"ambient_{ch}"] = bits(scene.options.ambient)
        req[f"bg_{ch}"] = bits(scene.options.background[j])
    req["off_lo"] = bits(ext * ORIGIN_FRACTION)
    # narrow exponents run centred, where the ulp of the extent bounds the offset
    # (rtunit.renderer.rays.spawn_origin)
    req["off_hi"] = bits(ext if prec.exp_w < 8 or frame is not None else np.inf)
    return FrameInputs(packed, frame, req, cam, lights, mats, tri_mat, prec, stack_depth)


def golden_frame(inputs: FrameInputs) -> F.FrameResult:
    """The frame as the unit renders it, bit for bit (:func:`rtunit.model.frame.render_frame`)."""
    p = inputs.packed
    return F.render_frame(p.node_words, p.tri_words, inputs.req, inputs.camera, inputs.lights,
                          inputs.materials, inputs.tri_mat, inputs.precision.fmt,
                          intersector=inputs.precision.intersector,
                          stack_depth=inputs.stack_depth, quantized=inputs.precision.quantized)


@dataclass
class ReferenceFrame:
    """The float64 reference: ``codes`` (H, W, 3) uint8, ``linear`` (H, W, 3) float64 (the
    clamped average), ``material`` (spp, H, W) int64 material of every sample's primary hit
    (-1: miss) and ``depth`` (spp, H, W) float64 its distance (inf: miss)."""

    codes: np.ndarray
    linear: np.ndarray
    material: np.ndarray
    depth: np.ndarray

    def edges(self, rel: float = 0.1) -> np.ndarray:
        """(H, W) bool silhouette pixels: :func:`edge_mask` of the reference's own hits."""
        return edge_mask(self.material, self.depth, rel)


def reference_frame(scene, width: int | None = None, height: int | None = None, spp: int = 1,
                    seed: int | None = None, jitter: bool | None = None,
                    precision="fp32") -> ReferenceFrame:
    """The frame :func:`frame_inputs` describes, in float64 with its own hits.

    The same sample points (the jitter hash; the jitter values are exact in every format),
    camera rays ``c00 + sx du + sy dv`` in float64, hits from :class:`Float64Tracer` on the
    mesh, the hit point from its barycentrics, the face's geometric normal, shadow rays from
    :func:`rtunit.renderer.rays.spawn_origin` (``precision`` scales the offset as on the
    device), Lambert ``base/pi cos colour intensity / r^2`` (spot: smoothstep cone), ambient,
    emission, background; the average clamped and encoded with the exact sRGB curve.
    """
    prec = cfg.precision(precision) if isinstance(precision, str) else precision
    W = int(width or scene.options.width)
    H = int(height or scene.options.height)
    jitter = spp > 1 if jitter is None else jitter
    seed = scene.options.seed if seed is None else seed
    tracer = Float64Tracer(scene.mesh)
    mesh = scene.mesh
    eye, c00, du, dv = camera_vectors(scene.camera, W, H)
    n = W * H
    pix = np.arange(n)
    base = np.array([m.base_color * diffuse_fraction(m) for m in scene.materials])
    emis = np.array([m.emissive for m in scene.materials])
    fmat = np.asarray(scene.face_material, dtype=np.int64)
    corners = mesh.vertices[mesh.faces]
    ng = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    opt = scene.options
    acc = np.zeros((n, 3))
    mkey = np.zeros((spp, n), dtype=np.int64)
    depth = np.zeros((spp, n))
    ext = scene.extent()
    fmt = prec.fmt
    for s in range(spp):
        if jitter:
            jx, jy = (fmt.to_float(b) for b in F.jitter(F.sample_hash(pix, s, seed), fmt))
        else:
            jx = jy = np.full(n, 0.5)
        sx = pix % W + jx - 0.5
        sy = pix // W + jy - 0.5
        d = c00 + sx[:, None] * du + sy[:, None] * dv
        rays = np.zeros((n, 8))
        rays[:, 0:3], rays[:, 3:6], rays[:, 7] = eye, d, np.inf
        res, _ = tracer.trace(rays, False)
        hit = res["hit"]
        mkey[s] = np.where(hit, fmat[np.maximum(res["prim"], 0)], -1)
        depth[s] = np.where(hit, res["t"] * np.linalg.norm(d, axis=1), np.inf)
        L = np.broadcast_to(opt.background, (n, 3)).copy()
        i = np.flatnonzero(hit)
        f = res["prim"][i]
        u, v = res["u"][i], res["v"][i]
        c = corners[f]
        p = c[:, 0] + u[:, None] * (c[:, 1] - c[:, 0]) + v[:, None] * (c[:, 2] - c[:, 0])
        nf = ng[f] * np.where(np.einsum("ij,ij->i", d[i], ng[f]) < 0, 1.0, -1.0)[:, None]
        h = nf / np.linalg.norm(nf, axis=1, keepdims=True)
        q = spawn_origin(p, h, prec, ext)
        kd = base[fmat[f]] / np.pi
        Li = base[fmat[f]] * opt.ambient + emis[fmat[f]]
        for li in scene.lights:
            if li.kind == "directional":
                dl = np.asarray(li.direction, dtype=np.float64)
                lv = np.broadcast_to(-dl / np.linalg.norm(dl), p.shape)
                tmax = np.inf
            else:
                lv = li.position - p
                tmax = 1.0
            r = np.linalg.norm(lv, axis=1)
            g = np.einsum("ij,ij->i", h, lv) / r
            if li.kind != "directional":
                g = g / r ** 2
            if li.kind == "spot":
                dl = np.asarray(li.direction, dtype=np.float64)
                ca = -np.einsum("ij,j->i", lv, dl / np.linalg.norm(dl)) / r
                ci, co = np.cos(np.deg2rad(li.inner_deg)), np.cos(np.deg2rad(li.outer_deg))
                x = np.clip((ca - co) / max(ci - co, 1e-9), 0.0, 1.0)
                g = g * x * x * (3 - 2 * x)
            cast = g > 0
            sh = np.zeros((int(cast.sum()), 8))
            sh[:, 0:3], sh[:, 3:6], sh[:, 7] = q[cast], lv[cast], tmax
            occ, _ = tracer.trace(sh, True)
            lit = np.flatnonzero(cast)[~occ["hit"]]
            Li[lit] += kd[lit] * (g[lit] * li.intensity)[:, None] * li.color
        L[i] = Li
        acc += L
    y = np.clip(np.nan_to_num(acc / spp), 0.0, 1.0).reshape(H, W, 3)
    return ReferenceFrame(srgb.encode8(y), y, mkey.reshape(spp, H, W), depth.reshape(spp, H, W))


def compare(scene, precision="fp32", width: int = 64, height: int = 48, spp: int = 1) -> dict:
    """The golden frame against the float64 reference.

    Returns
    -------
    dict: ``golden`` (FrameResult), ``reference`` (ReferenceFrame), ``edge`` (H, W) bool
    silhouette mask, ``psnr`` (dB outside the mask), ``psnr_all`` (dB, every pixel),
    ``off`` (fraction of the pixels outside the mask with a channel more than 1 code off).
    """
    from .shade import psnr

    gold = golden_frame(frame_inputs(scene, precision, width, height, spp=spp))
    ref = reference_frame(scene, width, height, spp=spp, precision=precision)
    edge = ref.edges()
    d = np.abs(gold.codes.astype(int) - ref.codes.astype(int)).max(axis=2)
    return {"golden": gold, "reference": ref, "edge": edge,
            "psnr": psnr(gold.codes[~edge], ref.codes[~edge]),
            "psnr_all": psnr(gold.codes, ref.codes), "off": float((d[~edge] > 1).mean())}


def edge_mask(material: np.ndarray, depth: np.ndarray, rel: float = 0.1) -> np.ndarray:
    """(H, W) bool: pixels at a silhouette, where a ray a little to the side could see another
    surface: for some sample, a 4-neighbour's primary hit (same sample) has another material
    or hit/miss state, or a depth more than ``rel`` (relative) away. Creases and the shared
    edges of a tessellated surface are not silhouettes (same material, continuous depth).

    Parameters
    ----------
    material : (spp, H, W) int64, the primary hit's material (-1: miss)
    depth : (spp, H, W) float64, its distance (inf: miss)
    rel : float
    """
    material = np.asarray(material)
    depth = np.asarray(depth, dtype=np.float64)
    m = np.zeros(material.shape[1:], dtype=bool)
    for axis in (1, 2):
        a = [slice(None)] * 3
        b = [slice(None)] * 3
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        ma, mb, da, db = material[tuple(a)], material[tuple(b)], depth[tuple(a)], depth[tuple(b)]
        with np.errstate(invalid="ignore"):
            jump = np.abs(da - db) > rel * np.minimum(da, db)
        e = ((ma != mb) | jump).any(axis=0)
        if axis == 1:
            m[1:] |= e
            m[:-1] |= e
        else:
            m[:, 1:] |= e
            m[:, :-1] |= e
    return m

"""The scene model every loader produces: meshes with materials, lights, a camera, options.

A :class:`Scene` holds one world-space triangle mesh (every object's triangles concatenated,
transforms applied), the material of each face, per-corner shading normals, the lights, the
camera and the render options. The device only ever sees the triangles; materials, lights and
normals stay on the host, where the passes are planned and shaded (rtunit.renderer).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .camera import look_at_rays
from .mesh import Mesh

#: a metallic material at or below this roughness is a mirror (reflection pass); rougher
#: metals are shaded as diffuse surfaces of their base colour
MIRROR_ROUGHNESS = 0.05

LIGHT_KINDS = ("point", "spot", "directional", "area", "sphere")


class SceneError(ValueError):
    """A scene file or built-in is invalid; the one-line message names file, element, problem."""


def vec3(value, where: str, *, nonneg: bool = False) -> np.ndarray:
    """``value`` as a finite (3,) float64 vector, or SceneError naming ``where``."""
    try:
        v = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: expected 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.isfinite(v).all():
        raise SceneError(f"{where}: expected 3 finite numbers, got {value!r}")
    if nonneg and (v < 0).any():
        raise SceneError(f"{where}: values must be >= 0, got {value!r}")
    return v


@dataclass
class Material:
    """A metallic-roughness material (glTF's PBR model, reduced to what the passes use).

    ``kind`` decides the passes a hit on it needs: ``glass`` (transmission > 0: reflection and
    refraction with Fresnel), ``mirror`` (metallic > 0 and roughness <= MIRROR_ROUGHNESS:
    reflection weighted by metallic, the rest diffuse), else ``diffuse`` (direct light, AO,
    indirect). ``emissive`` is added to every hit whatever the kind.
    """

    name: str = "default"
    base_color: np.ndarray = field(default_factory=lambda: np.full(3, 0.8))
    metallic: float = 0.0
    roughness: float = 1.0
    emissive: np.ndarray = field(default_factory=lambda: np.zeros(3))
    transmission: float = 0.0
    ior: float = 1.5

    @property
    def kind(self) -> str:
        if self.transmission > 0:
            return "glass"
        if self.metallic > 0 and self.roughness <= MIRROR_ROUGHNESS:
            return "mirror"
        return "diffuse"


@dataclass
class Light:
    """A light. Units are arbitrary but consistent: radiance reaching a surface at distance r
    from a point light is ``color * intensity / r^2``.

    Attributes
    ----------
    kind : one of LIGHT_KINDS
    color : (3,) float64, linear RGB
    intensity : float
    position : (3,) float64 (point, spot, sphere centre, area corner)
    direction : (3,) float64, the direction the light travels (spot axis, directional)
    inner_deg, outer_deg : float, spot cone half-angles (full intensity inside inner, none
        outside outer, smooth in between)
    radius : float, sphere light radius
    edge_u, edge_v : (3,) float64, area light: the quad ``position + a edge_u + b edge_v``,
        a, b in [0, 1]; it emits on the side of ``edge_u x edge_v``
    samples : int, shadow rays per shading point (area and sphere lights; 1 for the others)
    """

    kind: str
    color: np.ndarray = field(default_factory=lambda: np.ones(3))
    intensity: float = 1.0
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    direction: np.ndarray = field(default_factory=lambda: np.array([0.0, -1.0, 0.0]))
    inner_deg: float = 0.0
    outer_deg: float = 45.0
    radius: float = 0.0
    edge_u: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    edge_v: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    samples: int = 1

    @property
    def n_samples(self) -> int:
        """Shadow rays this light sends from each shading point."""
        return self.samples if self.kind in ("area", "sphere") else 1


@dataclass
class CameraSpec:
    """A pinhole camera: eye, target, up and the vertical field of view (glTF ``yfov``)."""

    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    yfov_deg: float = 40.0

    def rays(self, width: int, height: int) -> np.ndarray:
        """(height * width, 8) float64 primary rays, row-major from the top-left pixel."""
        return look_at_rays(width, height, self.eye, self.target, self.up, self.yfov_deg)


@dataclass
class Options:
    """Render options.

    Attributes
    ----------
    width, height : image size in pixels
    spp : indirect-light rays per primary diffuse hit (path tracing; one per deeper hit)
    indirect : bool, trace diffuse indirect light
    max_depth : bounces after the primary hit (reflection, refraction, indirect)
    ao_samples : ambient-occlusion rays per primary diffuse hit (0: no AO pass)
    ao_radius : AO ray length (None: a quarter of the scene's extent)
    ambient : ambient light on diffuse surfaces (AO scales it when on)
    background : (3,) linear RGB of rays that escape
    seed : seed of the sample sequences
    """

    width: int = 64
    height: int = 48
    spp: int = 4
    indirect: bool = False
    max_depth: int = 4
    ao_samples: int = 0
    ao_radius: float | None = None
    ambient: float = 0.05
    background: np.ndarray = field(default_factory=lambda: np.zeros(3))
    seed: int = 0


@dataclass
class Scene:
    """Everything the planner and the shader need.

    Attributes
    ----------
    name : str
    mesh : rtunit.scenes.mesh.Mesh, world space (what the device traces)
    face_material : (F,) int64 index into ``materials``
    materials : list of Material
    normals : (F, 3, 3) float64 unit shading normal at each face corner
    lights : list of Light
    camera : CameraSpec
    options : Options
    plain : bool, True for a plain mesh or a classic built-in (rendered normal-shaded, as
        ``rtunit render`` always did)
    """

    name: str
    mesh: Mesh
    face_material: np.ndarray
    materials: list
    normals: np.ndarray
    lights: list
    camera: CameraSpec
    options: Options
    plain: bool = False

    def extent(self) -> float:
        """Largest side of the mesh's bounding box."""
        lo, hi = self.mesh.bounds()
        return float(max((hi - lo).max(), 1e-9))

    def kinds(self) -> np.ndarray:
        """(F,) str array: the material kind of every face."""
        k = np.array([m.kind for m in self.materials])
        return k[self.face_material]


# ------------------------------------------------------------------------------ building


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F, 3) unit geometric normals (0 for a degenerate face)."""
    c = vertices[faces]
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, ln, out=np.zeros_like(n), where=ln > 0)


def corner_normals(vertices: np.ndarray, faces: np.ndarray, smooth: bool) -> np.ndarray:
    """(F, 3, 3) shading normals: area-weighted vertex normals if ``smooth``, else flat."""
    fn = face_normals(vertices, faces)
    if not smooth:
        return np.repeat(fn[:, None, :], 3, axis=1)
    c = vertices[faces]
    area_n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    vn = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(vn, faces[:, k], area_n)
    ln = np.linalg.norm(vn, axis=1, keepdims=True)
    vn = np.divide(vn, ln, out=np.zeros_like(vn), where=ln > 0)
    out = vn[faces]
    bad = np.linalg.norm(out, axis=2) == 0
    out[bad] = np.repeat(fn[:, None, :], 3, axis=1)[bad]
    return out


class SceneBuilder:
    """Collects objects (mesh + transform + material) and lights into a :class:`Scene`."""

    def __init__(self, name: str):
        self.name = name
        self.parts: list[tuple[np.ndarray, np.ndarray, int, bool]] = []
        self.materials: list[Material] = []
        self.lights: list[Light] = []

    def material(self, mat: Material) -> int:
        """Add a material; returns its index."""
        self.materials.append(mat)
        return len(self.materials) - 1

    def add(self, vertices, faces, material: int, transform: np.ndarray | None = None,
            smooth: bool = False) -> None:
        """Add an object; ``transform`` is a 4x4 matrix applied to its vertices."""
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        if transform is not None:
            t = np.asarray(transform, dtype=np.float64)
            v = v @ t[:3, :3].T + t[:3, 3]
            if np.linalg.det(t[:3, :3]) < 0:      # mirrored: keep faces counter-clockwise
                f = f[:, ::-1]
        self.parts.append((v, f, material, smooth))

    def build(self, camera: CameraSpec | None, options: Options) -> Scene:
        """The Scene; without a camera one is framed on the mesh bounds."""
        if not self.parts:
            raise SceneError(f"{self.name}: scene has no meshes")
        vs, fs, fm, ns, base = [], [], [], [], 0
        for v, f, m, smooth in self.parts:
            vs.append(v)
            fs.append(f + base)
            fm.append(np.full(len(f), m, dtype=np.int64))
            ns.append(corner_normals(v, f, smooth))
            base += len(v)
        mesh = Mesh(np.concatenate(vs), np.concatenate(fs), name=self.name).validate()
        if camera is None:
            from .camera import frame_mesh

            cam = frame_mesh(mesh, aspect=options.width / options.height)
            camera = CameraSpec(np.array(cam.eye), np.array(cam.target), np.array(cam.up),
                                cam.fov_deg)
        return Scene(self.name, mesh, np.concatenate(fm), list(self.materials),
                     np.concatenate(ns), list(self.lights), camera, options)


def trs_matrix(translate=(0, 0, 0), rotate_deg=(0, 0, 0), scale=(1, 1, 1)) -> np.ndarray:
    """4x4 matrix ``T * Rz * Ry * Rx * S`` (rotations in degrees about x, then y, then z)."""
    ax, ay, az = np.deg2rad(np.asarray(rotate_deg, dtype=np.float64))
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = rz @ ry @ rx @ np.diag(np.broadcast_to(np.asarray(scale, float), (3,)))
    m[:3, 3] = translate
    return m

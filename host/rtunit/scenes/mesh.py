"""Triangle meshes: loading from files and the built-in generated scenes.

A :class:`Mesh` is a plain vertex/face pair. Face order is preserved exactly as loaded (no
merging, no reordering), because the device reports hits by face index (``prim``) into the mesh
as loaded.

Built-in scenes are generated deterministically (no files, no randomness beyond fixed seeds),
so tests and ``make render`` never depend on a downloaded model. ``resolve_scene`` accepts
either a file path or a built-in name with an optional integer parameter, ``name:N``:

======== ========================================================== ===========
name     what                                                       N means
======== ========================================================== ===========
demo     icosphere + torus + box on a ground plane (~8k tris)        sphere subdivisions
sphere   icosphere of radius 1 (20 * 4**N triangles)                subdivisions (default 3)
grid     flat N x N grid in the y = 0 plane, 2 tris per cell        cells per side (default 32)
random   random triangle soup in the unit cube, seed 1              triangles (default 2000)
cube     axis-aligned cube [-1, 1]^3, 12 triangles                  (none)
======== ========================================================== ===========
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np


#: fraction bits a scene keeps for its own extent (the format's fraction bits less what its
#: offset from the origin takes: log2 of its largest coordinate over its extent) below which
#: the device frame centres it: fp24 (15 bits) from 512 extents out, fp32 (23) from 131,072
KEEP_BITS = 6


class MeshError(Exception):
    """A mesh could not be loaded or generated (the message is one line, for the CLI)."""


@dataclass
class Mesh:
    """A triangle mesh.

    Attributes
    ----------
    vertices : (V, 3) float64
    faces : (F, 3) int64
        Vertex indices; face ``i`` is the triangle the device reports as ``prim = i``.
    name : str
    """

    vertices: np.ndarray
    faces: np.ndarray
    name: str = "mesh"

    def __post_init__(self) -> None:
        self.vertices = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        self.faces = np.ascontiguousarray(self.faces, dtype=np.int64).reshape(-1, 3)

    @property
    def n_tris(self) -> int:
        return int(self.faces.shape[0])

    def triangles(self) -> np.ndarray:
        """(F, 3, 3) float64: the corner positions of every face."""
        return self.vertices[self.faces]

    def device_frame(self, rays: np.ndarray, exp_w: int,
                     man_w: int) -> tuple["Mesh", np.ndarray]:
        """The mesh and rays in the coordinates a device format needs.

        A format with fewer than 8 exponent bits (fp20, fp16) underflows on a small scene: the
        bunny is 0.15 units wide, its edges ~1e-3, their cross products ~1e-6, below fp16's
        smallest normal 6.1e-5 (flushed to zero: every triangle degenerate). Such formats get
        the scene centred and scaled by a power of two to about 32 units; rays move with it
        (``o' = (o - c) k``, ``d' = d k``), so every ray's t, u, v and primitive are unchanged:
        ``o' + t d' = (o + t d - c) k``. Any format runs out of fraction bits on a scene far
        from the origin against its size (fp24's 15 bits leave a unit mesh at 1e4 about 3
        bits of its own: every triangle degenerate): when the offset leaves the scene fewer
        than :data:`KEEP_BITS` fraction bits of its own it is centred (``k`` 1).
        Other scenes get the inputs as they are.

        Parameters
        ----------
        rays : (N, 8) float64
        exp_w, man_w : int
            Exponent and fraction bits of the device format.

        Returns
        -------
        mesh : Mesh (``self`` when unchanged)
        rays : (N, 8) float64
        """
        tf = self.device_transform(exp_w, man_w)
        if tf is None:
            return self, rays
        c, k = tf
        return Mesh((self.vertices - c) * k, self.faces, name=self.name), transform_rays(rays, tf)[0]

    def device_transform(self, exp_w: int, man_w: int) -> tuple[np.ndarray, float] | None:
        """The centre ``c`` (3,) and power-of-two scale ``k`` of :meth:`device_frame`, or
        None when the format needs no change (8 or more exponent bits and an offset from the
        origin that leaves the scene ``KEEP_BITS`` fraction bits, or an empty or degenerate
        mesh)."""
        if self.n_tris == 0:
            return None
        lo, hi = self.bounds()
        ext = float((hi - lo).max())
        if not np.isfinite(ext) or ext <= 0:
            return None
        if exp_w < 8:
            return (lo + hi) / 2, float(2.0 ** np.round(np.log2(32.0 / ext)))
        far = float(np.abs(np.stack([lo, hi])).max())
        if far <= ext * 2.0 ** (man_w - KEEP_BITS):
            return None
        return (lo + hi) / 2, 1.0

    def bounds(self) -> np.ndarray:
        """(2, 3) float64: min and max corner of the vertices the faces use."""
        used = self.vertices[np.unique(self.faces)] if self.faces.size else self.vertices
        return np.stack([used.min(axis=0), used.max(axis=0)])

    def validate(self) -> "Mesh":
        """Check shapes, indices and finiteness; raise :class:`MeshError` on a problem."""
        if self.faces.shape[0] == 0:
            raise MeshError(f"{self.name}: mesh has no triangles")
        if self.faces.min() < 0 or self.faces.max() >= self.vertices.shape[0]:
            raise MeshError(f"{self.name}: face index out of range")
        if not np.isfinite(self.vertices).all():
            raise MeshError(f"{self.name}: vertex coordinates are not all finite")
        return self


def device_scene(mesh: Mesh, prec, stack_depth: int, max_leaf: int = 4, bins: int = 16):
    """``mesh`` built and packed for a device running ``prec``, as an upload stores it.

    The one recipe every upload, decimation and measurement packs a scene with: the device
    frame of a narrow format (:meth:`Mesh.device_transform`), the device's stack depth, the
    configuration's intersector and node layout (:func:`rtunit.model.bvh.scene_words`).

    Parameters
    ----------
    mesh : Mesh
        In the caller's coordinates.
    prec : rtunit.config.Precision
    stack_depth : int
        The device's traversal stack (INFO ``stack_depth``, ``Board.stack_depth``).
    max_leaf, bins : int
        BVH builder parameters (:func:`rtunit.model.bvh.build_bvh`).

    Returns
    -------
    packed : rtunit.model.bvh.PackedScene
    frame : ((3,) float64, float) or None
        The device frame (:func:`transform_rays` moves rays into it).
    """
    from ..model.bvh import scene_words

    frame = mesh.device_transform(prec.exp_w, prec.man_w)
    dev_mesh = mesh if frame is None else Mesh((mesh.vertices - frame[0]) * frame[1],
                                               mesh.faces, name=mesh.name)
    packed = scene_words(dev_mesh, prec.fmt, max_leaf=max_leaf, bins=bins,
                         stack_depth=stack_depth, intersector=prec.intersector,
                         quantized=prec.quantized)
    return packed, frame


def transform_rays(rays: np.ndarray, tf: tuple[np.ndarray, float] | None,
                   unit_dirs: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
    """Rays moved into a device frame ``tf = (c, k)`` (:meth:`Mesh.device_transform`).

    ``o' = (o - c) k`` and ``d' = d k``, so ``o' + t d' = (o + t d - c) k`` and every t is
    unchanged. With ``unit_dirs`` each direction is further scaled by a power of two ``s``
    to a length in [0.7, 1.4) and its ``tmin``/``tmax`` by ``1/s``: a device t is then the
    caller's t divided by ``s`` (exactly), and the returned scales multiply it back. That
    keeps the intersector's determinant, which grows with ``|d'|``, and its reciprocal
    inside a narrow format's range (fp16: 1/det underflows for ``|d'|`` in the thousands).

    Parameters
    ----------
    rays : (N, 8) float64
    tf : ((3,) float64, float) or None
        None: the rays are returned as they are.
    unit_dirs : bool

    Returns
    -------
    rays : (N, 8) float64 (a new array unless ``tf`` is None)
    t_scale : (N,) float64 powers of two, or None
        Multiply the device's t by these to get the caller's (None: t is unchanged).
    """
    if tf is None:
        return rays, None
    c, k = tf
    r = np.array(rays, dtype=np.float64, copy=True)
    r[:, 0:3] = (r[:, 0:3] - c) * k
    r[:, 3:6] = r[:, 3:6] * k
    if not unit_dirs:
        return r, None
    ln = np.linalg.norm(r[:, 3:6], axis=1)
    ok = np.isfinite(ln) & (ln > 0)
    s = np.ones(len(r))
    s[ok] = 2.0 ** -np.round(np.log2(ln[ok]))
    r[:, 3:6] *= s[:, None]
    r[:, 6:8] /= s[:, None]
    return r, s


# --------------------------------------------------------------------------------------------
# Loading


MESH_SUFFIXES = (".obj", ".ply", ".stl", ".glb", ".gltf", ".off")


def _load_problem(path: Path, exc: Exception) -> str:
    """What went wrong reading ``path``, in words a user can act on (trimesh's own message,
    e.g. numpy's, names no file element)."""
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if isinstance(exc, IndexError):
        return f"a face refers to a vertex that does not exist ({msg})"
    if path.suffix.lower() == ".ply" and isinstance(exc, (ValueError, TypeError, IndexError,
                                                           KeyError, EOFError)):
        return (f"malformed or truncated PLY: the data does not match the element counts of "
                f"its header ({msg})")
    return f"cannot read mesh: {msg}"


def load_mesh(path: str | os.PathLike) -> Mesh:
    """Load a triangle mesh file (OBJ, PLY, STL, GLB, ...) with trimesh, keeping face order.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    Mesh
        ``vertices (V, 3) float64``, ``faces (F, 3) int64`` in file order, ``name`` = file stem.

    Raises
    ------
    MeshError
        Missing file, unreadable file, or a file with no triangles.
    """
    p = Path(path)
    if not p.exists():
        raise MeshError(f"{p}: no such file")
    if not p.is_file():
        raise MeshError(f"{p}: not a file")
    try:
        import trimesh

        tm = trimesh.load(str(p), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types; report one line
        raise MeshError(f"{p}: {_load_problem(p, exc)}") from None
    verts = getattr(tm, "vertices", None)
    faces = getattr(tm, "faces", None)
    if verts is None or faces is None or len(faces) == 0:
        raise MeshError(f"{p}: file contains no triangles")
    mesh = Mesh(np.asarray(verts, dtype=np.float64), np.asarray(faces, dtype=np.int64), p.stem)
    return mesh.validate()


# --------------------------------------------------------------------------------------------
# Generators (all deterministic)


def icosphere(subdivisions: int = 3, radius: float = 1.0,
              center=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Subdivided icosahedron projected to a sphere.

    Returns
    -------
    vertices : (V, 3) float64
    faces : (20 * 4**subdivisions, 3) int64, counter-clockwise seen from outside
    """
    if subdivisions < 0 or subdivisions > 8:
        raise MeshError(f"sphere subdivisions must be in 0..8, got {subdivisions}")
    g = (1.0 + 5.0 ** 0.5) / 2.0
    v = np.array([[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0],
                  [0, -1, g], [0, 1, g], [0, -1, -g], [0, 1, -g],
                  [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]], dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
                  [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
                  [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
                  [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        # Each face (a, b, c) -> 4 faces using the midpoints of its edges (ab, bc, ca).
        edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        key = np.sort(edges, axis=1)
        uniq, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        base = v.shape[0]
        v = np.concatenate([v, mid])
        n = f.shape[0]
        ab, bc, ca = (inv[:n] + base, inv[n:2 * n] + base, inv[2 * n:] + base)
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        f = np.concatenate([np.stack([a, ab, ca], 1), np.stack([b, bc, ab], 1),
                            np.stack([c, ca, bc], 1), np.stack([ab, bc, ca], 1)])
    return v * radius + np.asarray(center, dtype=np.float64), f


def torus(major: float = 1.0, minor: float = 0.3, n_major: int = 48, n_minor: int = 16,
          center=(0.0, 0.0, 0.0), tilt_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Torus around the y axis (tilted about x by ``tilt_deg``), ``2 * n_major * n_minor`` tris."""
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    th = 2 * np.pi * i.ravel() / n_major
    ph = 2 * np.pi * j.ravel() / n_minor
    r = major + minor * np.cos(ph)
    v = np.stack([r * np.cos(th), minor * np.sin(ph), r * np.sin(th)], axis=1)
    a = np.deg2rad(tilt_deg)
    rot = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    v = v @ rot.T + np.asarray(center, dtype=np.float64)
    idx = lambda ii, jj: (ii % n_major) * n_minor + (jj % n_minor)  # noqa: E731
    i0, j0 = i.ravel(), j.ravel()
    q00, q10, q01, q11 = idx(i0, j0), idx(i0 + 1, j0), idx(i0, j0 + 1), idx(i0 + 1, j0 + 1)
    f = np.concatenate([np.stack([q00, q01, q10], 1), np.stack([q10, q01, q11], 1)])
    return v, f.astype(np.int64)


def box(lo=(-1.0, -1.0, -1.0), hi=(1.0, 1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box, 12 triangles, outward counter-clockwise."""
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    v = lo + corners * (hi - lo)
    # corner index = 4x + 2y + z
    f = np.array([[0, 1, 3], [0, 3, 2],        # x = lo
                  [4, 6, 7], [4, 7, 5],        # x = hi
                  [0, 4, 5], [0, 5, 1],        # y = lo
                  [2, 3, 7], [2, 7, 6],        # y = hi
                  [0, 2, 6], [0, 6, 4],        # z = lo
                  [1, 5, 7], [1, 7, 3]],       # z = hi
                 dtype=np.int64)
    return v, f


def grid(n: int = 32, size: float = 2.0, y: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Flat ``n x n`` grid in the plane ``y``, centred on the origin, ``2 n^2`` triangles.

    Every interior edge is shared by two triangles (and vertices are shared, not duplicated), so
    a ray through an edge must hit exactly one of them: the watertightness test scene.
    """
    if n < 1 or n > 1024:
        raise MeshError(f"grid size must be in 1..1024, got {n}")
    s = np.linspace(-size / 2, size / 2, n + 1)
    xx, zz = np.meshgrid(s, s, indexing="ij")
    v = np.stack([xx.ravel(), np.full(xx.size, y), zz.ravel()], axis=1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    i, j = i.ravel(), j.ravel()
    q00 = i * (n + 1) + j
    q10, q01, q11 = q00 + (n + 1), q00 + 1, q00 + n + 2
    # Alternate the diagonal so both diagonal directions occur.
    flip = (i + j) % 2 == 1
    t1 = np.where(flip[:, None], np.stack([q00, q01, q11], 1), np.stack([q00, q01, q10], 1))
    t2 = np.where(flip[:, None], np.stack([q00, q11, q10], 1), np.stack([q10, q01, q11], 1))
    return v, np.concatenate([t1, t2]).astype(np.int64)


def random_soup(n: int = 2000, seed: int = 1, size: float = 0.08) -> tuple[np.ndarray, np.ndarray]:
    """``n`` independent random triangles in the unit cube ``[0, 1]^3`` (edge scale ``size``)."""
    if n < 1:
        raise MeshError(f"random scene needs at least 1 triangle, got {n}")
    rng = np.random.default_rng(seed)
    c = rng.random((n, 1, 3))
    v = c + (rng.random((n, 3, 3)) - 0.5) * size
    return v.reshape(-1, 3), np.arange(3 * n, dtype=np.int64).reshape(n, 3)


def concat(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate (vertices, faces) pairs into one."""
    vs, fs, base = [], [], 0
    for v, f in parts:
        vs.append(v)
        fs.append(f + base)
        base += v.shape[0]
    return np.concatenate(vs), np.concatenate(fs)


def _open_box(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """A box without its bottom (y = lo) face: it stands on the ground plane, and coplanar
    overlapping faces would make the closest hit ambiguous."""
    v, f = box(lo, hi)
    return v, np.delete(f, [4, 5], axis=0)


def _demo(sub: int | None) -> Mesh:
    sub = 4 if sub is None else sub
    v, f = concat([
        grid(20, size=4.0, y=-1.0),                                         # ground plane
        icosphere(sub, radius=0.7, center=(-0.9, -0.3, 0.1)),               # sphere
        torus(0.5, 0.17, 64, 20, center=(0.2, -0.33, 0.95), tilt_deg=75),   # standing torus
        _open_box((0.45, -1.0, -1.2), (1.55, 0.1, -0.1)),                   # box
    ])
    return Mesh(v, f, "demo")


def _sphere(sub: int | None) -> Mesh:
    return Mesh(*icosphere(3 if sub is None else sub), name="sphere")


def _grid(n: int | None) -> Mesh:
    return Mesh(*grid(32 if n is None else n), name="grid")


def _random(n: int | None) -> Mesh:
    return Mesh(*random_soup(2000 if n is None else n), name="random")


def _cube(n: int | None) -> Mesh:
    if n is not None:
        raise MeshError("cube takes no parameter")
    return Mesh(*box(), name="cube")


_BUILDERS: dict[str, Callable[[int | None], Mesh]] = {
    "demo": _demo, "sphere": _sphere, "grid": _grid, "random": _random, "cube": _cube,
}
BUILTIN_SCENES: tuple[str, ...] = tuple(_BUILDERS)


def builtin(name: str, param: int | None = None) -> Mesh:
    """Generate a built-in scene.

    Parameters
    ----------
    name : str
        One of :data:`BUILTIN_SCENES`, optionally ``name:N`` to give the integer parameter.
    param : int, optional
        The scene's size parameter (see the module docstring); overrides ``:N``.

    Returns
    -------
    Mesh
    """
    base, _, arg = name.partition(":")
    if base not in _BUILDERS:
        raise MeshError(f"unknown built-in scene {base!r} (built-ins: {', '.join(BUILTIN_SCENES)})")
    if param is None and arg:
        try:
            param = int(arg)
        except ValueError:
            raise MeshError(f"scene parameter must be an integer: {name!r}") from None
    mesh = _BUILDERS[base](param)
    if param is not None:
        mesh.name = f"{base}:{param}"
    return mesh.validate()


def resolve_scene(arg: str | os.PathLike) -> Mesh:
    """A mesh from a file path or a built-in scene name (``demo``, ``sphere:4``, ...).

    A string naming an existing file, or with a mesh file suffix, or containing a path
    separator, is loaded as a file; otherwise it must be a built-in name.
    """
    s = os.fspath(arg)
    base = s.partition(":")[0]
    if base in _BUILDERS and not Path(s).exists():
        return builtin(s)
    p = Path(s)
    if p.exists() or p.suffix.lower() in MESH_SUFFIXES or os.sep in s:
        return load_mesh(p)
    raise MeshError(f"{s!r} is neither a mesh file nor a built-in scene "
                    f"(built-ins: {', '.join(BUILTIN_SCENES)})")

"""Built-in effect scenes (generated, deterministic) and plain-mesh scenes.

========== ================================================================================
name       what
========== ================================================================================
cornell    Cornell box (red left, green right wall), a square area light under the ceiling
           (``cornell:N``: N shadow samples, default 4), a mirror sphere and a glass sphere
ground     a mesh on a ground plane under a point light: the Stanford bunny from
           ../shared/scenes/bunny.ply when it exists, else a generated sphere on a torus;
           ``ground:mirror`` adds a mirror ball beside the mesh
room       the Cornell box's walls lit by a point light under the ceiling and a spot light
           from the front, a diffuse sphere and block, a small emissive cube: only what the
           frame unit renders (primary and shadow rays; docs/frame.md), 1,464 triangles
========== ================================================================================
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import mesh as M
from .model import CameraSpec, Light, Material, Options, Scene, SceneBuilder, SceneError

BUNNY = Path(__file__).resolve().parents[3].parent / "shared" / "scenes" / "bunny.ply"

WHITE = np.array([0.73, 0.73, 0.73])
RED = np.array([0.63, 0.065, 0.05])
GREEN = np.array([0.14, 0.45, 0.091])


def _quad(p, eu, ev, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The parallelogram ``p + a eu + b ev`` (a, b in [0, 1]) as an n x n grid of cells, two
    triangles each, normal along eu x ev. Small triangles keep fp16's products (edge x edge x
    distance) in range in the device frame."""
    p, eu, ev = (np.asarray(x, dtype=np.float64) for x in (p, eu, ev))
    s = np.linspace(0.0, 1.0, n + 1)
    a, b = np.meshgrid(s, s, indexing="ij")
    v = p + a.reshape(-1, 1) * eu + b.reshape(-1, 1) * ev
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    q = (i * (n + 1) + j).reshape(-1)
    f = np.concatenate([np.stack([q, q + n + 1, q + n + 2], 1), np.stack([q, q + n + 2, q + 1], 1)])
    return v, f.astype(np.int64)


def _walls(b: SceneBuilder, white: int, red: int, green: int) -> None:
    """The Cornell box's five walls in the unit cube, open towards +z (the camera's side):
    white floor, ceiling and back wall, a red left and a green right wall."""
    b.add(*_quad((0, 0, 0), (0, 0, 1), (1, 0, 0)), white)          # floor, normal +y
    b.add(*_quad((0, 1, 0), (1, 0, 0), (0, 0, 1)), white)          # ceiling, normal -y
    b.add(*_quad((0, 0, 0), (1, 0, 0), (0, 1, 0)), white)          # back wall, normal +z
    b.add(*_quad((0, 0, 0), (0, 1, 0), (0, 0, 1)), red)            # left wall, normal +x
    b.add(*_quad((1, 0, 0), (0, 0, 1), (0, 1, 0)), green)          # right wall, normal -x


def cornell(samples: int | None = None) -> Scene:
    """The Cornell box in the unit cube (open towards +z, where the camera is)."""
    n = 4 if samples is None else int(samples)
    if not 1 <= n <= 256:
        raise SceneError(f"cornell: area light samples must be 1..256, got {n}")
    b = SceneBuilder("cornell" if samples is None else f"cornell:{n}")
    white = b.material(Material("white", WHITE))
    red = b.material(Material("red", RED))
    green = b.material(Material("green", GREEN))
    mirror = b.material(Material("mirror", np.array([0.95, 0.95, 0.95]), metallic=1.0,
                                 roughness=0.0))
    glass = b.material(Material("glass", np.ones(3), transmission=1.0, ior=1.5, roughness=0.0))
    _walls(b, white, red, green)
    b.add(*M.icosphere(2, radius=0.2, center=(0.3, 0.2, 0.35)), mirror, smooth=True)
    b.add(*M.icosphere(2, radius=0.17, center=(0.72, 0.17, 0.6)), glass, smooth=True)
    b.lights.append(Light("area", color=np.array([1.0, 0.85, 0.7]), intensity=12.0,
                          position=np.array([0.38, 0.995, 0.38]),
                          edge_u=np.array([0.24, 0.0, 0.0]), edge_v=np.array([0.0, 0.0, 0.24]),
                          samples=n))
    cam = CameraSpec(eye=np.array([0.5, 0.52, 2.05]), target=np.array([0.5, 0.48, 0.0]),
                     yfov_deg=38.0)
    return b.build(cam, Options(width=64, height=48, max_depth=4, ambient=0.08,
                                      background=np.full(3, 0.15)))


def _generated_mesh() -> tuple[np.ndarray, np.ndarray]:
    """Stand-in for the bunny: a sphere on a tilted torus, about 0.6 units across."""
    return M.concat([M.icosphere(2, radius=0.16, center=(0.0, 0.36, 0.0)),
                     M.torus(0.2, 0.07, 40, 14, center=(0.0, 0.2, 0.0), tilt_deg=60)])


def ground(variant: str | None = None) -> Scene:
    """A mesh on a ground plane under a point light (``ground:mirror`` adds a mirror ball)."""
    if variant not in (None, "mirror"):
        raise SceneError(f"ground: unknown variant {variant!r} (ground, ground:mirror)")
    b = SceneBuilder("ground" if variant is None else f"ground:{variant}")
    grey = b.material(Material("ground", np.array([0.7, 0.7, 0.7])))
    body = b.material(Material("body", np.array([0.75, 0.55, 0.35])))
    if BUNNY.exists():
        m = M.load_mesh(BUNNY)
        lo, hi = m.bounds()
        k = 0.6 / float((hi - lo).max())
        v = (m.vertices - [(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2]) * k
        b.add(v, m.faces, body, smooth=True)
    else:
        b.add(*_generated_mesh(), body, smooth=True)
    b.add(*M.grid(8, size=2.4, y=0.0), grey)
    if variant == "mirror":
        mirror = b.material(Material("mirror", np.full(3, 0.9), metallic=1.0, roughness=0.0))
        b.add(*M.icosphere(2, radius=0.2, center=(0.55, 0.2, -0.25)), mirror, smooth=True)
    b.lights.append(Light("point", intensity=1.6, position=np.array([-0.7, 1.3, 0.6])))
    cam = CameraSpec(eye=np.array([0.35, 0.75, 1.9]), target=np.array([0.05, 0.25, 0.0]),
                     yfov_deg=40.0)
    return b.build(cam, Options(width=64, height=48, max_depth=3))


def room() -> Scene:
    """The Cornell box's walls under a point light and a spot light, a diffuse sphere and
    block and a small emissive cube: every material diffuse, so every pass
    (primary, shadow) runs on a board's frame unit (``make render``)."""
    b = SceneBuilder("room")
    white = b.material(Material("white", WHITE))
    red = b.material(Material("red", RED))
    green = b.material(Material("green", GREEN))
    blue = b.material(Material("blue", np.array([0.2, 0.3, 0.7])))
    clay = b.material(Material("clay", np.array([0.8, 0.55, 0.35])))
    _walls(b, white, red, green)
    b.add(*M.icosphere(3, radius=0.18, center=(0.32, 0.18, 0.55)), blue, smooth=True)
    b.add(*M.box((0.55, 0.0, 0.2), (0.8, 0.45, 0.45)), clay)
    glow = b.material(Material("glow", np.full(3, 0.3), emissive=np.array([1.2, 0.9, 0.3])))
    b.add(*M.box((0.12, 0.0, 0.75), (0.2, 0.08, 0.83)), glow)     # an emissive cube
    b.lights.append(Light("point", color=np.array([1.0, 0.9, 0.8]), intensity=0.25,
                          position=np.array([0.5, 0.8, 0.45])))
    b.lights.append(Light("spot", color=np.array([0.9, 0.95, 1.0]), intensity=1.6,
                          position=np.array([0.9, 0.9, 1.5]),
                          direction=np.array([-0.58, -0.72, -0.95]), inner_deg=8.0,
                          outer_deg=16.0))
    cam = CameraSpec(eye=np.array([0.5, 0.52, 2.05]), target=np.array([0.5, 0.48, 0.0]),
                     yfov_deg=38.0)
    return b.build(cam, Options(width=64, height=48, ambient=0.05,
                                background=np.full(3, 0.1)))


EFFECT_SCENES = {"cornell": cornell, "ground": ground, "room": room}


def effect_builtin(name: str) -> Scene:
    """``cornell``, ``cornell:N``, ``ground``, ``ground:mirror``, ``room``."""
    base, _, arg = name.partition(":")
    if base == "cornell":
        if arg:
            try:
                return cornell(int(arg))
            except ValueError:
                raise SceneError(f"{name}: cornell's parameter is the number of area light "
                                 f"samples, an integer") from None
        return cornell()
    if base == "ground":
        return ground(arg or None)
    if base == "room":
        if arg:
            raise SceneError(f"{name}: room takes no parameter")
        return room()
    raise SceneError(f"unknown built-in effect scene {base!r} ({', '.join(EFFECT_SCENES)})")


def plain_scene(mesh: M.Mesh, width: int = 64, height: int = 48) -> Scene:
    """A plain mesh as a Scene: one grey material, no lights, camera framed on the mesh;
    ``plain`` is set so it renders normal-shaded as ``rtunit render`` always did."""
    b = SceneBuilder(mesh.name)
    b.add(mesh.vertices, mesh.faces, b.material(Material()))
    s = b.build(None, Options(width=width, height=height))
    s.mesh = mesh
    s.plain = True
    return s

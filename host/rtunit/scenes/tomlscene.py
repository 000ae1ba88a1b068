"""The TOML scene format (see docs/effects.md for the full reference).

::

    [options]                 # all optional
    size = [64, 48]
    max_depth = 4
    indirect = false
    spp = 4                   # indirect rays per primary diffuse hit
    ao_samples = 0
    ao_radius = 0.25
    ambient = 0.05
    background = [0, 0, 0]
    seed = 0

    [camera]                  # optional: framed on the meshes otherwise
    eye = [0, 1, 3]
    target = [0, 0, 0]
    up = [0, 1, 0]
    fov = 40                  # vertical, degrees

    [materials.red]           # name -> material; any field optional
    base_color = [0.6, 0.1, 0.1]
    metallic = 0.0
    roughness = 1.0
    emissive = [0, 0, 0]
    transmission = 0.0
    ior = 1.5

    [[mesh]]
    source = "sphere:3"       # a built-in mesh (rtunit.scenes.mesh) or a file relative to this one
    material = "red"          # default: a grey diffuse material
    translate = [0, 1, 0]
    rotate = [0, 0, 0]        # degrees about x, then y, then z
    scale = 1.0               # or [sx, sy, sz]
    smooth = false            # interpolate vertex normals

    [[light]]
    type = "point"            # point | spot | directional | area | sphere
    position = [0, 3, 0]
    color = [1, 1, 1]
    intensity = 4.0
    direction = [0, -1, 0]    # spot axis / directional: the way the light travels
    inner_angle = 20          # spot, degrees
    outer_angle = 30
    radius = 0.1              # sphere
    u = [0.5, 0, 0]           # area: edges of the quad from position
    v = [0, 0, 0.5]
    samples = 8               # area / sphere: shadow rays per shading point
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from . import mesh as M
from .model import (
    LIGHT_KINDS,
    CameraSpec,
    Light,
    Material,
    Options,
    SceneBuilder,
    SceneError,
    trs_matrix,
    vec3,
)

_TOP = {"options", "camera", "materials", "mesh", "light"}
_OPTS = {"size", "max_depth", "indirect", "spp", "ao_samples", "ao_radius", "ambient",
         "background", "seed"}
_CAM = {"eye", "target", "up", "fov"}
_MAT = {"base_color", "metallic", "roughness", "emissive", "transmission", "ior"}
_MESH = {"source", "material", "translate", "rotate", "scale", "smooth"}
_LIGHT = {"type", "position", "color", "intensity", "direction", "inner_angle", "outer_angle",
          "radius", "u", "v", "samples"}


class _Ctx:
    """Error helper: every message starts with the file name."""

    def __init__(self, path: Path):
        self.path = path

    def err(self, where: str, problem: str) -> SceneError:
        return SceneError(f"{self.path}: {where}: {problem}")

    def table(self, value, where: str) -> dict:
        if not isinstance(value, dict):
            raise self.err(where, f"expected a table, got {type(value).__name__}")
        return value

    def keys(self, tab: dict, allowed: set, where: str) -> None:
        extra = sorted(set(tab) - allowed)
        if extra:
            raise self.err(where, f"unknown key {extra[0]!r} (known: {', '.join(sorted(allowed))})")

    def num(self, tab: dict, key: str, where: str, default, lo=None, hi=None, integer=False):
        if key not in tab:
            return default
        v = tab[key]
        ok = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok:
            kind = "an integer" if integer else "a number"
            raise self.err(f"{where}.{key}", f"expected {kind}, got {v!r}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            bound = (f"outside {lo}..{hi}" if lo is not None and hi is not None else
                     f"below {lo}" if lo is not None else f"above {hi}")
            raise self.err(f"{where}.{key}", f"{v} is {bound}")
        return v

    def vec(self, tab: dict, key: str, where: str, default, nonneg: bool = False):
        if key not in tab:
            return default
        try:
            return vec3(tab[key], "", nonneg=nonneg)
        except SceneError as e:
            raise self.err(f"{where}.{key}", str(e).lstrip(": ")) from None


def load_toml_scene(path) -> "Scene":  # noqa: F821 - forward name for the docs
    """Load a TOML scene file.

    Returns
    -------
    rtunit.scenes.Scene

    Raises
    ------
    SceneError
        ``FILE: ELEMENT: PROBLEM`` for a missing or malformed file or any invalid entry.
    """
    p = Path(path)
    c = _Ctx(p)
    if not p.is_file():
        raise SceneError(f"{p}: no such file")
    try:
        doc = tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise SceneError(f"{p}: not valid TOML: {e}") from None
    c.keys(doc, _TOP, "top level")

    o = c.table(doc.get("options", {}), "options")
    c.keys(o, _OPTS, "options")
    opts = Options()
    if "size" in o:
        sz = o["size"]
        if (not isinstance(sz, list) or len(sz) != 2
                or not all(isinstance(x, int) and 1 <= x <= 8192 for x in sz)):
            raise c.err("options.size", f"expected [width, height] in 1..8192, got {sz!r}")
        opts.width, opts.height = sz
    opts.max_depth = c.num(o, "max_depth", "options", opts.max_depth, 0, 16, integer=True)
    if "indirect" in o and not isinstance(o["indirect"], bool):
        raise c.err("options.indirect", f"expected true or false, got {o['indirect']!r}")
    opts.indirect = o.get("indirect", opts.indirect)
    opts.spp = c.num(o, "spp", "options", opts.spp, 1, 4096, integer=True)
    opts.ao_samples = c.num(o, "ao_samples", "options", opts.ao_samples, 0, 4096, integer=True)
    opts.ao_radius = c.num(o, "ao_radius", "options", opts.ao_radius, 0)
    opts.ambient = c.num(o, "ambient", "options", opts.ambient, 0)
    opts.background = c.vec(o, "background", "options", opts.background, nonneg=True)
    opts.seed = c.num(o, "seed", "options", opts.seed, 0, integer=True)

    camera = None
    if "camera" in doc:
        ct = c.table(doc["camera"], "camera")
        c.keys(ct, _CAM, "camera")
        for k in ("eye", "target"):
            if k not in ct:
                raise c.err("camera", f"missing {k!r}")
        camera = CameraSpec(c.vec(ct, "eye", "camera", None), c.vec(ct, "target", "camera", None),
                            c.vec(ct, "up", "camera", np.array([0.0, 1.0, 0.0])),
                            c.num(ct, "fov", "camera", 40.0, 1, 179))

    b = SceneBuilder(p.stem)
    names: dict[str, int] = {}
    for name, mt in c.table(doc.get("materials", {}), "materials").items():
        where = f"materials.{name}"
        mt = c.table(mt, where)
        c.keys(mt, _MAT, where)
        names[name] = b.material(Material(
            name, c.vec(mt, "base_color", where, np.full(3, 0.8), nonneg=True),
            c.num(mt, "metallic", where, 0.0, 0, 1), c.num(mt, "roughness", where, 1.0, 0, 1),
            c.vec(mt, "emissive", where, np.zeros(3), nonneg=True),
            c.num(mt, "transmission", where, 0.0, 0, 1), c.num(mt, "ior", where, 1.5, 1, 4)))

    meshes = doc.get("mesh", [])
    if not isinstance(meshes, list) or not meshes:
        raise c.err("mesh", "the scene needs at least one [[mesh]]")
    default_mat = None
    for i, mt in enumerate(meshes):
        where = f"mesh[{i}]"
        mt = c.table(mt, where)
        c.keys(mt, _MESH, where)
        src = mt.get("source")
        if not isinstance(src, str):
            raise c.err(f"{where}.source", "missing or not a string (a built-in mesh or a file)")
        try:
            local = p.parent / src
            mesh = M.load_mesh(local) if local.is_file() else M.resolve_scene(src)
        except M.MeshError as e:
            raise c.err(f"{where}.source", str(e)) from None
        if "material" in mt:
            if mt["material"] not in names:
                have = ", ".join(names) or "none"
                raise c.err(f"{where}.material",
                            f"no material {mt['material']!r} in [materials] (have: {have})")
            mi = names[mt["material"]]
        else:
            if default_mat is None:
                default_mat = b.material(Material())
            mi = default_mat
        sc = mt.get("scale", 1.0)
        if isinstance(sc, (int, float)) and not isinstance(sc, bool):
            if sc <= 0:
                raise c.err(f"{where}.scale", f"must be > 0, got {sc}")
            sc = np.full(3, float(sc))
        else:
            sc = c.vec(mt, "scale", where, None)
        tf = trs_matrix(c.vec(mt, "translate", where, np.zeros(3)),
                        c.vec(mt, "rotate", where, np.zeros(3)), sc)
        b.add(mesh.vertices, mesh.faces, mi, tf, smooth=bool(mt.get("smooth", False)))

    lights = doc.get("light", [])
    if not isinstance(lights, list):
        raise c.err("light", "expected [[light]] entries")
    for i, lt in enumerate(lights):
        where = f"light[{i}]"
        lt = c.table(lt, where)
        c.keys(lt, _LIGHT, where)
        kind = lt.get("type")
        if kind not in LIGHT_KINDS:
            raise c.err(f"{where}.type", f"{kind!r} is not a light type ({', '.join(LIGHT_KINDS)})")
        if kind != "directional" and "position" not in lt:
            raise c.err(where, f"a {kind} light needs a position")
        d = c.vec(lt, "direction", where, np.array([0.0, -1.0, 0.0]))
        if np.linalg.norm(d) == 0:
            raise c.err(f"{where}.direction", "must not be zero")
        li = Light(kind, c.vec(lt, "color", where, np.ones(3), nonneg=True),
                   float(c.num(lt, "intensity", where, 1.0, 0)),
                   c.vec(lt, "position", where, np.zeros(3)), d / np.linalg.norm(d),
                   float(c.num(lt, "inner_angle", where, 0.0, 0, 90)),
                   float(c.num(lt, "outer_angle", where, 45.0, 0, 90)),
                   float(c.num(lt, "radius", where, 0.0, 0)),
                   c.vec(lt, "u", where, np.array([1.0, 0, 0])),
                   c.vec(lt, "v", where, np.array([0, 0, 1.0])),
                   c.num(lt, "samples", where, 1, 1, 4096, integer=True))
        if kind == "spot" and li.inner_deg > li.outer_deg:
            raise c.err(f"{where}.inner_angle", "must not exceed outer_angle")
        if kind == "area" and np.linalg.norm(np.cross(li.edge_u, li.edge_v)) == 0:
            raise c.err(where, "area light edges u and v must span a quad")
        if kind == "sphere" and li.radius <= 0:
            raise c.err(f"{where}.radius", "a sphere light needs radius > 0")
        b.lights.append(li)
    return b.build(camera, opts)

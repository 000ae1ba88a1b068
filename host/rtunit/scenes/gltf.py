"""glTF 2.0 scenes (``.gltf`` / ``.glb``) as Blender exports them.

Geometry and the PBR metallic-roughness materials come from trimesh (every mesh node with its
world transform). The glTF JSON itself is read for what trimesh does not keep: the
``KHR_lights_punctual`` lights, the ``KHR_materials_transmission`` / ``KHR_materials_ior``
extensions (matched to trimesh's materials by name) and the camera node, with node transforms
(``matrix`` or ``translation`` / ``rotation`` / ``scale``) composed down the node tree.

glTF conventions: a camera looks down its node's -Z with +Y up, ``yfov`` is vertical (radians);
spot and directional lights shine down their node's -Z; spot cone angles are radians.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from .model import CameraSpec, Light, Material, Options, SceneBuilder, SceneError

_GLB_MAGIC = 0x46546C67
_JSON_CHUNK = 0x4E4F534A


def read_gltf_json(path: Path) -> dict:
    """The JSON document of a .gltf file or of a .glb file's first chunk."""
    data = path.read_bytes()
    if path.suffix.lower() == ".glb":
        if len(data) < 20:
            raise SceneError(f"{path}: header: file too short for a .glb")
        magic, _version, _length = struct.unpack_from("<III", data, 0)
        clen, ctype = struct.unpack_from("<II", data, 12)
        if magic != _GLB_MAGIC or ctype != _JSON_CHUNK:
            raise SceneError(f"{path}: header: not a binary glTF (bad magic or first chunk)")
        data = data[20:20 + clen]
    try:
        doc = json.loads(data)
    except (ValueError, UnicodeDecodeError) as e:
        raise SceneError(f"{path}: JSON: {e}") from None
    version = str(doc.get("asset", {}).get("version", "")) if isinstance(doc, dict) else ""
    if not version.startswith("2"):
        raise SceneError(f"{path}: asset.version: not a glTF 2.0 file")
    return doc


def _quat_matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def node_matrix(node: dict, where: str) -> np.ndarray:
    """The 4x4 local transform of a glTF node."""
    try:
        if "matrix" in node:
            m = np.asarray(node["matrix"], dtype=np.float64)
            if m.shape != (16,):
                raise ValueError("matrix must have 16 numbers")
            return m.reshape(4, 4).T                        # column-major in glTF
        m = np.eye(4)
        q = np.asarray(node.get("rotation", [0, 0, 0, 1]), dtype=np.float64)
        s = np.asarray(node.get("scale", [1, 1, 1]), dtype=np.float64)
        t = np.asarray(node.get("translation", [0, 0, 0]), dtype=np.float64)
        if q.shape != (4,) or s.shape != (3,) or t.shape != (3,):
            raise ValueError("translation/rotation/scale have the wrong number of values")
        m[:3, :3] = _quat_matrix(q / np.linalg.norm(q)) @ np.diag(s)
        m[:3, 3] = t
        return m
    except (TypeError, ValueError, ZeroDivisionError) as e:
        raise SceneError(f"{where}: {e}") from None


def world_matrices(doc: dict, path: Path) -> dict[int, np.ndarray]:
    """World transform of every node reachable from the default scene's roots."""
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    if scenes:
        roots = scenes[doc.get("scene", 0)].get("nodes", [])
    else:
        children = {c for n in nodes for c in n.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    out: dict[int, np.ndarray] = {}
    stack = [(int(r), np.eye(4)) for r in roots]
    while stack:
        i, parent = stack.pop()
        if not 0 <= i < len(nodes):
            raise SceneError(f"{path}: nodes[{i}]: node index out of range")
        if i in out:
            raise SceneError(f"{path}: nodes[{i}]: node appears twice in the tree")
        out[i] = parent @ node_matrix(nodes[i], f"{path}: nodes[{i}]")
        stack.extend((int(c), out[i]) for c in nodes[i].get("children", []))
    return out


def _lights(doc: dict, world: dict, path: Path) -> list[Light]:
    defs = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    out = []
    for i, node in enumerate(doc.get("nodes", [])):
        ext = node.get("extensions", {}).get("KHR_lights_punctual")
        if ext is None or i not in world:
            continue
        li = ext.get("light")
        where = f"{path}: nodes[{i}].extensions.KHR_lights_punctual"
        if not isinstance(li, int) or not 0 <= li < len(defs):
            raise SceneError(f"{where}: light index {li!r} is not in the lights list "
                             f"({len(defs)} lights)")
        d = defs[li]
        kind = d.get("type")
        if kind not in ("point", "spot", "directional"):
            raise SceneError(f"{path}: extensions.KHR_lights_punctual.lights[{li}].type: "
                             f"{kind!r} is not point, spot or directional")
        m = world[i]
        axis = -m[:3, 2]
        spot = d.get("spot", {})
        out.append(Light(kind, np.asarray(d.get("color", [1, 1, 1]), dtype=np.float64),
                         float(d.get("intensity", 1.0)), m[:3, 3].copy(),
                         axis / np.linalg.norm(axis),
                         np.rad2deg(float(spot.get("innerConeAngle", 0.0))),
                         np.rad2deg(float(spot.get("outerConeAngle", np.pi / 4)))))
    return out


def _camera(doc: dict, world: dict, path: Path) -> CameraSpec | None:
    cams = doc.get("cameras", [])
    for i, node in enumerate(doc.get("nodes", [])):
        if "camera" not in node or i not in world:
            continue
        ci = node["camera"]
        if not isinstance(ci, int) or not 0 <= ci < len(cams):
            raise SceneError(f"{path}: nodes[{i}].camera: camera index {ci!r} out of range")
        cam = cams[ci]
        if cam.get("type") != "perspective":
            raise SceneError(f"{path}: cameras[{ci}].type: only perspective cameras are supported")
        yfov = cam.get("perspective", {}).get("yfov")
        if not isinstance(yfov, (int, float)) or not 0 < yfov < np.pi:
            raise SceneError(f"{path}: cameras[{ci}].perspective.yfov: expected radians in "
                             f"(0, pi), got {yfov!r}")
        m = world[i]
        eye = m[:3, 3].copy()
        fwd = -m[:3, 2] / np.linalg.norm(m[:3, 2])
        up = m[:3, 1] / np.linalg.norm(m[:3, 1])
        return CameraSpec(eye, eye + fwd, up, float(np.rad2deg(yfov)))
    return None


def _material(tm_mat, by_name: dict) -> Material:
    """Material from trimesh's PBRMaterial plus the JSON's transmission / IOR extensions."""
    name = getattr(tm_mat, "name", None) or "default"
    col = getattr(tm_mat, "baseColorFactor", None)
    base = np.full(3, 0.8) if col is None else np.asarray(col, dtype=np.float64)[:3]
    if col is not None and np.asarray(col).dtype == np.uint8:
        base = base / 255.0
    emis = getattr(tm_mat, "emissiveFactor", None)
    mat = Material(name, base,
                   float(1.0 if getattr(tm_mat, "metallicFactor", None) is None
                         else tm_mat.metallicFactor),
                   float(1.0 if getattr(tm_mat, "roughnessFactor", None) is None
                         else tm_mat.roughnessFactor),
                   np.zeros(3) if emis is None else np.asarray(emis, dtype=np.float64)[:3])
    ext = by_name.get(name, {}).get("extensions", {})
    mat.transmission = float(ext.get("KHR_materials_transmission", {})
                             .get("transmissionFactor", 0.0))
    mat.ior = float(ext.get("KHR_materials_ior", {}).get("ior", 1.5))
    return mat


def load_gltf_scene(path) -> "Scene":  # noqa: F821
    """Load a glTF 2.0 scene.

    Returns
    -------
    rtunit.scenes.Scene
        Options are the defaults (glTF has none); without a camera node one is framed on the
        meshes.

    Raises
    ------
    SceneError
        ``FILE: ELEMENT: PROBLEM``.
    """
    import trimesh

    p = Path(path)
    if not p.is_file():
        raise SceneError(f"{p}: no such file")
    doc = read_gltf_json(p)
    world = world_matrices(doc, p)
    try:
        tscene = trimesh.load(str(p), force="scene", process=False)
    except Exception as e:  # trimesh raises many types; report one line
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise SceneError(f"{p}: meshes: trimesh cannot read them: {msg}") from None
    by_name = {m.get("name"): m for m in doc.get("materials", []) if m.get("name")}
    b = SceneBuilder(p.stem)
    mats: dict[int, int] = {}
    for node in tscene.graph.nodes_geometry:
        tf, gname = tscene.graph[node]
        g = tscene.geometry[gname]
        if not hasattr(g, "faces") or len(g.faces) == 0:
            continue
        tm_mat = getattr(getattr(g, "visual", None), "material", None)
        key = id(tm_mat)
        if key not in mats:
            mats[key] = b.material(_material(tm_mat, by_name))
        b.add(g.vertices, g.faces, mats[key], tf, smooth=False)
    if not b.parts:
        raise SceneError(f"{p}: meshes: the scene contains no triangles")
    b.lights.extend(_lights(doc, world, p))
    return b.build(_camera(doc, world, p), Options())

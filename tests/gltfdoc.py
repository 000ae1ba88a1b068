"""Hand-written glTF 2.0 test scenes: the buffer, buffer views, accessors and meshes packed from
numpy arrays, so a test states only its nodes, materials, lights and camera."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np

FLOAT, USHORT = 5126, 5123          # glTF accessor component types


def gltf_doc(meshes, materials, nodes, cameras, lights=(), scene_nodes=None,
             extensions_used=("KHR_lights_punctual",)) -> dict:
    """A glTF 2.0 document with its geometry in one base64 data-URI buffer.

    Parameters
    ----------
    meshes : list of (str, (V, 3) array, (I,) array, int)
        Name, vertex positions (float32), triangle indices (uint16) and material index of
        each mesh (one primitive each).
    materials, nodes, cameras : list of dict
        As glTF has them (a node names its mesh by index into ``meshes``).
    lights : list of dict
        KHR_lights_punctual lights (none: the extension is not declared).
    scene_nodes : list of int, optional
        The scene's root nodes (default: every node).
    extensions_used : tuple of str
        ``extensionsUsed`` when there are lights.
    """
    blob, views, accessors, gl_meshes = b"", [], [], []
    for name, pos, idx, material in meshes:
        pos = np.ascontiguousarray(pos, dtype=np.float32)
        idx = np.ascontiguousarray(idx, dtype=np.uint16)
        for arr in (pos, idx):
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": arr.nbytes})
            blob += arr.tobytes()
            blob += b"\0" * (-len(blob) % 4)              # accessors aligned to 4 bytes
        accessors.append({"bufferView": len(views) - 2, "componentType": FLOAT,
                          "count": len(pos), "type": "VEC3",
                          "min": pos.min(axis=0).tolist(), "max": pos.max(axis=0).tolist()})
        accessors.append({"bufferView": len(views) - 1, "componentType": USHORT,
                          "count": len(idx), "type": "SCALAR"})
        gl_meshes.append({"name": name, "primitives": [
            {"attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1,
             "material": material}]})
    doc = {"asset": {"version": "2.0"}, "scene": 0,
           "scenes": [{"nodes": list(range(len(nodes))) if scene_nodes is None
                       else list(scene_nodes)}],
           "nodes": list(nodes), "cameras": list(cameras), "meshes": gl_meshes,
           "materials": list(materials),
           "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                        + base64.b64encode(blob).decode()}],
           "bufferViews": views, "accessors": accessors}
    if lights:
        doc["extensionsUsed"] = list(extensions_used)
        doc["extensions"] = {"KHR_lights_punctual": {"lights": list(lights)}}
    return doc


def write_gltf(path: Path, **kw) -> Path:
    """:func:`gltf_doc` written to ``path`` (returned)."""
    path.write_text(json.dumps(gltf_doc(**kw)))
    return path


def quad(size: float = 2.0):
    """A ground quad of half-size ``size`` in y = 0, facing +Y: (4, 3) positions, (6,) indices."""
    s = size
    return (np.array([[-s, 0, -s], [s, 0, -s], [s, 0, s], [-s, 0, s]], dtype=np.float32),
            np.array([0, 2, 1, 0, 3, 2], dtype=np.uint16))


def block(lo, hi):
    """An axis-aligned box from corner ``lo`` to ``hi``: (8, 3) positions, (36,) indices."""
    pos = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])], dtype=np.float32)
    idx = np.array([0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                    2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3], dtype=np.uint16)
    return pos, idx

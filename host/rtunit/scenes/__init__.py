"""Scenes: meshes with transforms and materials, lights, a camera and render options.

One :class:`Scene` model behind every source (docs/effects.md):

- a TOML scene file (``.toml``, :func:`load_toml_scene`),
- a glTF 2.0 scene (``.gltf`` / ``.glb``, :func:`load_gltf_scene`),
- a built-in effect scene (``cornell``, ``ground``, ``room``; rtunit.scenes.builtin),
- a plain mesh file or a classic built-in (``demo``, ``sphere``, ...): a Scene with
  ``plain = True``, rendered normal-shaded as ``rtunit render`` always did.

:func:`load_scene` picks the loader from the argument.
"""

from __future__ import annotations

import os
from pathlib import Path

from .builtin import EFFECT_SCENES, effect_builtin, plain_scene
from .gltf import load_gltf_scene
from .model import (
    LIGHT_KINDS,
    CameraSpec,
    Light,
    Material,
    Options,
    Scene,
    SceneBuilder,
    SceneError,
)
from .tomlscene import load_toml_scene

__all__ = ["Scene", "Material", "Light", "CameraSpec", "Options", "SceneBuilder", "SceneError",
           "LIGHT_KINDS", "EFFECT_SCENES", "load_scene", "load_toml_scene", "load_gltf_scene",
           "effect_builtin", "plain_scene", "is_effect_scene"]


def is_effect_scene(arg: str | os.PathLike) -> bool:
    """True when ``arg`` names a scene with lights and materials (TOML, glTF, cornell, ground)
    rather than a plain mesh or a classic built-in."""
    s = os.fspath(arg)
    if Path(s).suffix.lower() in (".toml", ".gltf", ".glb"):
        return True
    return s.partition(":")[0] in EFFECT_SCENES and not Path(s).exists()


def load_scene(arg: str | os.PathLike) -> Scene:
    """A Scene from a file path or a built-in name.

    Raises
    ------
    SceneError or rtunit.scenes.mesh.MeshError
        One line naming the file, the element and the problem.
    """
    s = os.fspath(arg)
    suffix = Path(s).suffix.lower()
    if suffix == ".toml":
        return load_toml_scene(s)
    if suffix in (".gltf", ".glb"):
        return load_gltf_scene(s)
    if is_effect_scene(s):
        return effect_builtin(s)
    from .mesh import resolve_scene

    return plain_scene(resolve_scene(s))

"""rtunit: host software and bit-exact golden model for the rtunit FPGA ray-tracing unit.

The API (docs/api.md)::

    import rtunit
    with rtunit.open() as dev:            # no port: a simulated board; port="/dev/ttyUSB1"
        dev.upload(mesh)                  # trimesh.Trimesh, rtunit.mesh.Mesh, file, "demo"
        hits = dev.trace(rays)            # (N, 8) rays -> dict of (N,) arrays
    img, stats = rtunit.render("demo", size=(320, 240))

Everything else is in the submodules (device, simulator, golden, bvh, mesh, camera, ...). The
names below are imported on first use, so ``python -m rtunit.protocol`` and the like do not
load the whole package first.
"""

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "open": "api", "render": "api", "trace": "api", "Session": "api", "as_mesh": "api",
    "check_rays": "api", "resolve_precision": "api", "info_dict": "api",
    "ConfigurationError": "api",
    "DeviceError": "device", "SceneTooBig": "device", "DeviceInfo": "device",
    "Mesh": "mesh", "MeshError": "mesh",
}

__all__ = [*_EXPORTS, "__version__"]


def __getattr__(name: str):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'rtunit' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list:
    return sorted({*globals(), *_EXPORTS})

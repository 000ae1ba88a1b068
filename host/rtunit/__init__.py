"""rtunit: host software and bit-exact golden model for the rtunit FPGA ray-tracing unit.

The API (docs/api.md)::

    import rtunit
    with rtunit.open() as dev:            # no port: a simulated board; port="/dev/ttyUSB1"
        dev.upload(mesh)                  # trimesh.Trimesh, rtunit.scenes.mesh.Mesh, file, "demo"
        hits = dev.trace(rays)            # (N, 8) rays -> dict of (N,) arrays
    img, stats = rtunit.render("demo", size=(320, 240))

Everything else is in the subpackages, grouped by concern:

- ``rtunit.link``: the link to a device (protocol, device driver, simulated board, link
  reliability trials and fuzzing)
- ``rtunit.model``: models of the device (bit-exact golden model and its float units, the BVH
  builder and scene-memory packer, q16 boxes)
- ``rtunit.scenes``: meshes and scenes (loaders, built-ins, decimation to a board)
- ``rtunit.renderer``: cameras, spawned rays, shading, the pass renderer and the references
- ``rtunit.measure``: what the device costs: benchmark, board builds, accuracy, numerics

and ``rtunit.api`` (the API), ``rtunit.cli``, ``rtunit.config`` (named configurations). The
names below are imported on first use, so ``python -m rtunit.protocol`` and the like do not
load the whole package first.
"""

from .lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    "open": "api", "render": "api", "trace": "api", "Session": "api", "as_mesh": "api",
    "check_rays": "api", "resolve_precision": "api", "info_dict": "api",
    "ConfigurationError": "api",
    "DeviceError": "link.device", "SceneTooBig": "link.device", "DeviceInfo": "link.device",
    "Mesh": "scenes.mesh", "MeshError": "scenes.mesh",
}

__all__ = [*_EXPORTS, "__version__"]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)

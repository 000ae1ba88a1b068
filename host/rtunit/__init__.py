"""rtunit: host software and bit-exact golden model for the rtunit FPGA ray-tracing unit.

The API (docs/api.md)::

    import rtunit
    with rtunit.open() as dev:            # no port: a simulated board; port="/dev/ttyUSB1"
        dev.upload(mesh)                  # trimesh.Trimesh, rtunit.mesh.Mesh, file, "demo"
        hits = dev.trace(rays)            # (N, 8) rays -> dict of (N,) arrays
    img, stats = rtunit.render("demo", size=(320, 240))

Everything else is in the submodules (device, simulator, golden, bvh, mesh, camera, ...).
"""

__version__ = "0.1.0"

from .api import (ConfigurationError, Session, as_mesh, check_rays, open, render,  # noqa: E402
                  resolve_precision, trace)
from .device import DeviceError, DeviceInfo, SceneTooBig  # noqa: E402
from .mesh import Mesh, MeshError  # noqa: E402

__all__ = ["open", "render", "trace", "Session", "as_mesh", "check_rays", "resolve_precision",
           "ConfigurationError", "DeviceError", "SceneTooBig", "DeviceInfo", "Mesh",
           "MeshError", "__version__"]

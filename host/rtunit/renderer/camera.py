"""The old name of :mod:`rtunit.scenes.camera` (cameras belong to the scenes, below the
renderer): ``rtunit.renderer.camera`` stays importable as that very module."""

import sys

from ..scenes import camera as _camera

sys.modules[__name__] = _camera

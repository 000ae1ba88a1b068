"""The device tracer: a pass's rays through an open rtunit device (board or simulator).

Kept small and on its own so it can move onto the library API (rtunit.api) without touching
the planner. The scene is uploaded once; each ``trace`` clears the device's STATS counters,
streams the batch (credits, ids and the any-hit flag as rtunit.device.Device does) and reads
the counters back, so every pass's cost is what the device measured. Narrow formats (fp20,
fp16) trace in the device frame of rtunit.mesh.Mesh.device_frame (centred, scaled by a power
of two; rtunit.render.tracers.to_device_frame also makes the directions unit there and
scales t back).
"""

from __future__ import annotations

import numpy as np

from .. import golden
from ..bvh import scene_words
from .tracers import from_device_frame, to_device_frame


class DeviceTracer:
    """Trace batches on ``dev`` (an open rtunit.device.Device) in configuration ``prec``.

    Parameters
    ----------
    dev : rtunit.device.Device
    mesh : rtunit.mesh.Mesh, in the scene frame
    prec : rtunit.config.Precision, the device's configuration (already checked against INFO)
    progress : callable(total, label) -> context manager with update(k), optional
        (rtunit.progress.Progress)
    """

    name = "device"

    def __init__(self, dev, mesh, prec, progress=None):
        self.dev, self.mesh, self.prec, self.fmt = dev, mesh, prec, prec.fmt
        self.progress = progress
        info = dev.info()
        self.clock_hz = info.clock_hz
        dmesh, _ = mesh.device_frame(np.zeros((0, 8)), self.fmt.exp_w)
        packed = scene_words(dmesh, self.fmt, stack_depth=info.stack_depth,
                             intersector=prec.intersector, quantized=prec.quantized)
        dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        self.n_tris, self.n_records = packed.n_tris, packed.n_records

    def trace(self, rays, any_hit: bool, label: str = "") -> tuple[dict, dict]:
        r, scale = to_device_frame(self.mesh, rays, self.fmt.exp_w)
        recs = golden.rays_to_words(r, self.fmt, any_hit=any_hit)
        self.dev.stats(clear=True)
        if self.progress is not None:
            with self.progress(len(recs), f"{label} rays") as bar:
                hits = self.dev.trace(recs, progress=bar)
        else:
            hits = self.dev.trace(recs)
        stats = self.dev.stats()
        return from_device_frame(golden.hits_from_words(hits, self.fmt), scale), stats

"""Link reliability trials and the generated docs/reliability.md.

A trial starts the simulated board with seeded link faults (``Simulator(link_faults=...)``:
sim/sim_main.cpp damages the bytes in both directions between the TCP socket and the UART
model, so the device's own frame parser sees the damage), uploads a scene, traces rays and
compares every result bit for bit with the golden model (rtunit.golden, which the fault-free
device matches bit for bit: tests/test_system.py). A result is *lost* if the trace does not
return it (the trace raised) and *wrong* if any field differs.

``python -m rtunit.reliability [--rays N] [--quick] [--out docs/reliability.md]`` runs the
table of fault type x rate and the fuzz campaign (rtunit.fuzz) and writes the page;
``--soak N`` runs one long trial of N rays at 1e-4 per byte (``make soak``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from . import config, golden
from . import protocol as P
from .bvh import scene_words
from .camera import random_rays
from .device import Device, DeviceError
from .mesh import builtin
from .simulator import Simulator, build_sim, link_fault_spec

__all__ = ["Trial", "run_trial", "main"]

BOARD = config.BOARDS["sim"]


@dataclasses.dataclass
class Trial:
    """One trial's figures (see ``run_trial``)."""

    faults: str
    rays: int
    lost: int
    wrong: int
    seconds: float          # upload + trace wall time
    trace_seconds: float
    retried: int
    duplicates: int
    bad_frames: int
    injected: dict          # simulator fault counts, both directions
    error: str = ""


def _binary():
    return build_sim(f"{BOARD.name}-{BOARD.precision}", BOARD.rtl_params(), quiet=True)


def scene_and_rays(n_rays: int, scene: str = "sphere:2", seed: int = 1):
    """The trial's scene (packed for the 'sim' board) and ray records, with golden results."""
    fmt = config.precision(BOARD.precision).fmt
    mesh = builtin(scene)
    packed = scene_words(mesh, fmt, stack_depth=BOARD.stack_depth)
    recs = golden.rays_to_words(random_rays(mesh, n_rays, seed=seed), fmt)
    want = golden.trace(packed.node_words, packed.tri_words, recs, fmt,
                        stack_depth=BOARD.stack_depth)
    return packed, recs, want


def run_trial(faults, packed, recs, want, timeout: float = 20.0, binary=None) -> Trial:
    """Upload ``packed`` and trace ``recs`` through a simulator with ``faults``.

    Parameters
    ----------
    faults : str or dict
        ``link_fault_spec`` form, e.g. ``"drop=1e-3,flip=1e-3,seed=5"`` ("" for none).
    packed : rtunit.bvh.PackedScene
    recs : numpy structured array, shape (n,), dtype protocol.RAY_DTYPE
    want : numpy structured array, shape (n,), dtype protocol.HIT_DTYPE
        The expected (golden) results.
    """
    spec = link_fault_spec(faults)
    binary = binary or _binary()
    err = ""
    hits = None
    t0 = time.monotonic()
    t_trace = 0.0
    with Simulator(binary, clks_per_bit=BOARD.clks_per_bit, link_faults=spec) as sim:
        with Device(sim.url, baud=BOARD.baud, timeout=timeout) as dev:
            try:
                dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
                t1 = time.monotonic()
                hits = dev.trace(recs)
                t_trace = time.monotonic() - t1
            except DeviceError as e:
                err = str(e)
            stats = (dev.retried, dev.duplicates, dev.bad_frames)
    wall = time.monotonic() - t0
    n = len(recs)
    if hits is None:
        lost, wrong = n, 0
    else:
        lost = 0
        bad = np.zeros(n, bool)
        for k in P.HIT_DTYPE.names:
            bad |= hits[k] != want[k]
        wrong = int(bad.sum())
    return Trial(spec or "none", n, lost, wrong, wall, t_trace, *stats,
                 injected=sim.stats.get("faults", {}) if sim.stats else {}, error=err)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.reliability", description=__doc__)
    ap.add_argument("--rays", type=int, default=2000)
    ap.add_argument("--faults", default=None, help="run one trial with these faults")
    args = ap.parse_args(argv)
    packed, recs, want = scene_and_rays(args.rays)
    t = run_trial(args.faults or "", packed, recs, want)
    print(t)
    return 1 if (t.lost or t.wrong) else 0


if __name__ == "__main__":
    raise SystemExit(main())

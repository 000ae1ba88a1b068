"""Hostile input for the device: it must answer with an error and stay usable.

``run_campaign(url)`` sends, through a clean link, random byte blobs, frames cut short,
frames with oversized LEN, unknown command codes, every command with a wrong length, and
malformed scenes (random node and triangle words, declared and traced, which may send the
core anywhere in memory). After each input the device must answer INFO (the host's retries
and the device's inter-byte timeout are allowed to do their work); after the malformed scenes
ABORT must bring the ray path back. At the end a real scene is uploaded and traced and every
result must equal the golden model's. ``python -m rtunit.measure.fuzz`` runs it on a fresh simulator.
"""

from __future__ import annotations

import argparse
import collections
import time

import numpy as np

from .. import protocol as P
from ..link.device import Device, DeviceError

__all__ = ["run_campaign"]


def _frames(rng: np.random.Generator, n: int):
    """(kind, bytes) hostile inputs, ``n`` of each kind."""
    cmds = list(P.CMD.values())
    unknown = [c for c in range(256) if c not in cmds]
    good_len = {P.CMD["INFO"]: 0, P.CMD["SCENE"]: P.SCENE_DTYPE.itemsize, P.CMD["STATS"]: 1,
                P.CMD["ABORT"]: 0, P.CMD["MEMCRC"]: P.MEMCRC_DTYPE.itemsize}
    for i in range(n):
        yield "random bytes", rng.bytes(int(rng.integers(1, 1500)))
        f = P.encode_frame(int(rng.choice(cmds)), i & 0xFF, rng.bytes(int(rng.integers(0, 300))))
        yield "truncated frame", f[:int(rng.integers(1, len(f)))]
        ln = int(rng.integers(P.MAX_PAYLOAD + 1, 1 << 16))
        yield "oversized LEN", bytes([P.SYNC, int(rng.choice(cmds)), i & 0xFF, ln & 0xFF,
                                      ln >> 8]) + rng.bytes(int(rng.integers(0, 64)))
        yield "unknown command", P.encode_frame(int(rng.choice(unknown)), i & 0xFF,
                                                rng.bytes(int(rng.integers(0, 64))))
        c = int(rng.choice(list(good_len)))
        bad = int(rng.integers(0, 40))
        if bad == good_len[c]:
            bad += 1
        yield "wrong length", P.encode_frame(c, i & 0xFF, rng.bytes(bad))
        k = int(rng.integers(1, P.RAYS_PER_FRAME))
        yield "wrong length", P.encode_frame(P.CMD["RAYS"], i & 0xFF,
                                             rng.bytes(k * P.RAY_DTYPE.itemsize + 1 + k % 5))
        yield "wrong length", P.encode_frame(P.CMD["WRITE"], i & 0xFF,
                                             rng.bytes(P.WRITE_HDR_DTYPE.itemsize + 1 + i % 3))


def run_campaign(url: str, n: int = 20, seed: int = 0, timeout: float = 10.0,
                 good_scene=None) -> dict:
    """Fuzz the device at ``url``; return counts per input kind and the checks passed.

    Parameters
    ----------
    url : str
        The device (a simulator's ``socket://`` URL).
    n : int
        Inputs of each kind (seven kinds, plus ``n // 4`` malformed scenes).
    good_scene : tuple, optional
        ``(packed, recs, want)`` as from ``rtunit.measure.reliability.scene_and_rays``: uploaded and
        traced at the end; every result must equal ``want``.

    Returns
    -------
    dict
        ``inputs`` (kind -> count), ``answered`` (INFO answered after each), ``errors`` (frames
        the device sent in answer to the fuzz inputs: ERROR frames, or answers to commands
        that a random blob happened to hold), ``aborts``, ``final_ok`` (the real scene traced right).
    """
    rng = np.random.default_rng(seed)
    inputs: collections.Counter = collections.Counter()
    answered = 0
    errors = 0
    aborts = 0
    with Device(url, timeout=timeout) as dev:
        info = dev.info()
        for kind, blob in _frames(rng, n):
            dev.port.write(blob)
            inputs[kind] += 1
            time.sleep(0.002)
            before = dev.stray_frames
            dev.info()                      # raises if the device stopped answering
            answered += 1
            errors += dev.stray_frames - before   # the device's answers to the fuzz input
        for i in range(max(1, n // 4)):     # malformed scenes
            nn = int(rng.integers(1, min(info.node_capacity, 64)))
            nt = int(rng.integers(1, min(info.tri_capacity, 64)))
            words = lambda k: rng.integers(0, 1 << 32, k, dtype=np.uint64).astype(np.uint32)  # noqa: E731
            dev.upload(words(nn * P.NODE_WORDS), words(nt * P.TRI_WORDS), nn, nt)
            rays = np.zeros(int(rng.integers(1, 50)), P.RAY_DTYPE)
            for name in P.RAY_DTYPE.names:
                rays[name] = rng.integers(0, 256 if name == "flags" else 1 << 32, rays.size,
                                          dtype=np.uint64)
            inputs["malformed scene"] += 1
            try:
                dev.trace(rays)
            except DeviceError:
                pass                        # a garbage scene may keep the core busy: abort
            dev.abort()
            aborts += 1
            dev.info()
            answered += 1
        final_ok = None
        if good_scene is not None:
            packed, recs, want = good_scene
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            hits = dev.trace(recs)
            final_ok = all(np.array_equal(hits[k], want[k]) for k in P.HIT_DTYPE.names)
    return dict(inputs=dict(inputs), answered=answered, errors=errors, aborts=aborts,
                final_ok=final_ok)


def main(argv=None) -> int:
    from ..link.simulator import Simulator
    from .linksetup import BOARD, _binary, scene_and_rays

    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.fuzz", description=__doc__)
    ap.add_argument("-n", type=int, default=20, help="inputs of each kind (default 20)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    with Simulator(_binary(), clks_per_bit=BOARD.clks_per_bit) as sim:
        r = run_campaign(sim.url, args.n, args.seed, good_scene=scene_and_rays(300))
    print(r)
    return 0 if r["final_ok"] and r["answered"] == sum(r["inputs"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())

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


def _frames(rng: np.random.Generator, n: int, seq):
    """(kind, bytes) hostile inputs, ``n`` of each kind; ``seq()`` gives each frame's SEQ
    (away from the host's own, so that no answer to a fuzz frame passes for an INFO answer)."""
    cmds = list(P.CMD.values())
    unknown = [c for c in range(256) if c not in cmds]
    good_len = {P.CMD["INFO"]: 0, P.CMD["SCENE"]: P.SCENE_DTYPE.itemsize, P.CMD["STATS"]: 1,
                P.CMD["ABORT"]: 0, P.CMD["MEMCRC"]: P.MEMCRC_DTYPE.itemsize}
    for i in range(n):
        yield "random bytes", rng.bytes(int(rng.integers(1, 1500)))
        f = P.encode_frame(int(rng.choice(cmds)), seq(), rng.bytes(int(rng.integers(0, 300))))
        yield "truncated frame", f[:int(rng.integers(1, len(f)))]
        ln = int(rng.integers(P.MAX_PAYLOAD + 1, 1 << 16))
        yield "oversized LEN", bytes([P.SYNC, int(rng.choice(cmds)), seq(), ln & 0xFF,
                                      ln >> 8]) + rng.bytes(int(rng.integers(0, 64)))
        yield "unknown command", P.encode_frame(int(rng.choice(unknown)), seq(),
                                                rng.bytes(int(rng.integers(0, 64))))
        c = int(rng.choice(list(good_len)))
        bad = int(rng.integers(0, 40))
        if bad == good_len[c]:
            bad += 1
        yield "wrong length", P.encode_frame(c, seq(), rng.bytes(bad))
        k = int(rng.integers(1, P.RAYS_PER_FRAME))
        yield "wrong length", P.encode_frame(P.CMD["RAYS"], seq(),
                                             rng.bytes(k * P.RAY_DTYPE.itemsize + 1 + k % 5))
        yield "wrong length", P.encode_frame(P.CMD["WRITE"], seq(),
                                             rng.bytes(P.WRITE_HDR_DTYPE.itemsize + 1 + i % 3))


_RESP_NAME = {v: k for k, v in P.RESP.items()}


def _answer(rcmd: int, rpay: bytes) -> str:
    """'ERROR BAD_LENGTH', 'INFO', ... for a frame the device sent."""
    name = _RESP_NAME.get(rcmd, hex(rcmd))
    if rcmd == P.RESP["ERROR"] and rpay:
        name += " " + P.STATUS_NAME.get(rpay[0], str(rpay[0]))
    return name


def run_campaign(url: str, n: int = 20, seed: int = 0, timeout: float = 10.0,
                 good_scene=None) -> dict:
    """Fuzz the device at ``url``; return what it answered to each kind of input.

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
        ``inputs`` (kind -> count); ``answers`` (kind -> {answer: count}: the frames the device
        sent in answer to those inputs, e.g. ``"ERROR UNKNOWN_CMD"``); ``info_same`` (inputs
        after which INFO answered the record it gave first); ``traced`` (malformed scenes whose
        rays all came back; the others ran into ``timeout``); ``dropped`` (rays that the
        device accepted and ABORT dropped unanswered: a RAYS frame of them is sent, not waited
        for, after each malformed scene's trace); ``after_abort`` (the STATS
        counters ``busy_cycles`` and ``hits_out`` summed over the INFO that follows each
        ABORT: 0 when ABORT left no ray in the device); ``aborts``; ``final_ok`` (the real
        scene traced right).
    """
    rng = np.random.default_rng(seed)
    inputs: collections.Counter = collections.Counter()
    answers: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    info_same = traced = aborts = dropped = 0
    after_abort = {"busy_cycles": 0, "hits_out": 0}
    with Device(url, timeout=timeout) as dev:
        info = dev.info()
        for kind, blob in _frames(rng, n, lambda: (dev._seq + 128) & 0xFF):
            dev.strays.clear()
            dev.port.write(blob)
            inputs[kind] += 1
            time.sleep(0.002)
            info_same += dev.info() == info  # raises if the device stopped answering
            for rcmd, _, rpay in dev.strays:     # the device's answers to the fuzz input
                answers[kind][_answer(rcmd, rpay)] += 1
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
                traced += 1
            except DeviceError as e:
                # a garbage scene may keep the core busy (each ray up to its step budget)
                # beyond the timeout; any other failure is the device's and is raised
                if not (str(e).startswith("trace: ") and " went quiet: " in str(e)):
                    raise
            # then a queue's worth of them again, ABORTed at once: it must drop what it holds
            dev.stats(clear=True)
            k = min(int(info.ray_queue), info.rays_per_frame)
            again = np.resize(rays, k)
            again["id"] = np.arange(k)
            dev._send(P.CMD["RAYS"], again.tobytes())
            dev.abort()
            aborts += 1
            s = dev.stats(clear=True)
            dropped += s["rays_in"] - s["hits_out"]
            info_same += dev.info() == info
            s = dev.stats()
            for k in after_abort:
                after_abort[k] += s[k]
        final_ok = None
        if good_scene is not None:
            packed, recs, want = good_scene
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            hits = dev.trace(recs)
            final_ok = all(np.array_equal(hits[k], want[k]) for k in P.HIT_DTYPE.names)
    return dict(inputs=dict(inputs), answers={k: dict(v) for k, v in answers.items()},
                info_same=info_same, traced=traced, after_abort=after_abort, aborts=aborts,
                dropped=dropped,
                final_ok=final_ok)


def main(argv=None) -> int:
    from .. import api
    from .linksetup import BOARD, scene_and_rays

    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.fuzz", description=__doc__)
    ap.add_argument("-n", type=int, default=20, help="inputs of each kind (default 20)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    with api.simulate(BOARD) as sim:          # raw frames: the campaign's own Device on it
        r = run_campaign(sim.url, args.n, args.seed, good_scene=scene_and_rays(300))
    print(r)
    return 0 if r["final_ok"] and r["info_same"] == sum(r["inputs"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())

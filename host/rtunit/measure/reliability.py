"""Link reliability trials and the generated docs/reliability.md.

A trial starts the simulated board with seeded link faults (``Simulator(link_faults=...)``:
sim/sim_main.cpp damages the bytes in both directions between the TCP socket and the UART
model, so the device's own frame parser sees the damage), uploads a scene, traces rays and
compares every result bit for bit with the golden model (rtunit.model.golden, which the fault-free
device matches bit for bit: tests/system/test_system.py). A result is *lost* if the trace does not
return it (the trace raised) and *wrong* if any field differs.

``python -m rtunit.measure.reliability [--rays N] [--soak N] [--out docs/reliability.md]`` runs the
table of fault type x rate and the fuzz campaign (rtunit.measure.fuzz) and writes the page;
``--soak N --fuzz 0`` alone runs one long trial of N rays at drop = flip = 1e-4 per byte in
chunks (``make soak``: 1e6 rays).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from .. import protocol as P
from ..link.device import Device, DeviceError
from ..link.simulator import Simulator, link_fault_spec
from ..model import golden
from ..scenes.camera import random_rays
from ..scenes.mesh import builtin
from . import fuzz as fz
from .linksetup import BOARD, PREC, _binary, _pack, _want, scene_and_rays

__all__ = ["Trial", "run_trial", "main"]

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


def run_trial(faults, packed, recs, want, timeout: float = 20.0, binary=None) -> Trial:
    """Upload ``packed`` and trace ``recs`` through a simulator with ``faults``.

    Parameters
    ----------
    faults : str or dict
        ``link_fault_spec`` form, e.g. ``"drop=1e-3,flip=1e-3,seed=5"`` ("" for none).
    packed : rtunit.model.bvh.PackedScene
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


class DamagingProxy:
    """A TCP proxy on 127.0.0.1 that damages bytes both ways, independent of the simulator.

    Per byte and direction: dropped with probability ``drop``, one random bit flipped with
    probability ``flip``, written twice with probability ``dup`` (numpy's generator, seeded).
    ``url`` is the ``socket://`` URL to give the host; ``target`` is ``(host, port)``.
    """

    def __init__(self, target: tuple[str, int], drop: float = 0.0, flip: float = 0.0,
                 dup: float = 0.0, seed: int = 0) -> None:
        import socket
        import threading

        self.p = (drop, flip, dup)
        self.rng = np.random.default_rng(seed)
        self.counts = {"drop": 0, "flip": 0, "dup": 0}
        self._srv = socket.create_server(("127.0.0.1", 0))
        self.url = f"socket://127.0.0.1:{self._srv.getsockname()[1]}"
        self._target = target
        self._stop = False
        self._threads = [threading.Thread(target=self._serve, daemon=True)]
        self._threads[0].start()

    def _damage(self, data: bytes) -> bytes:
        a = np.frombuffer(data, np.uint8)
        drop, flip, dup = self.p
        r = self.rng.random((3, a.size))
        keep = r[0] >= drop
        a = a.copy()
        fl = r[1] < flip
        a[fl] ^= (1 << self.rng.integers(0, 8, int(fl.sum()))).astype(np.uint8)
        reps = np.where(keep, 1, 0) + (keep & (r[2] < dup))
        self.counts["drop"] += int((~keep).sum())
        self.counts["flip"] += int(fl.sum())
        self.counts["dup"] += int((reps == 2).sum())
        return np.repeat(a, reps).tobytes()

    def _pipe(self, src, dst) -> None:
        try:
            while not self._stop:
                d = src.recv(65536)
                if not d:
                    break
                dst.sendall(self._damage(d))
        except OSError:
            pass
        for s in (src, dst):
            try:
                s.close()
            except OSError:
                pass

    def _serve(self) -> None:
        import socket
        import threading

        try:
            c, _ = self._srv.accept()
        except OSError:
            return
        u = socket.create_connection(self._target)
        for s in (c, u):
            s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        for a, b in ((c, u), (u, c)):
            t = threading.Thread(target=self._pipe, args=(a, b), daemon=True)
            t.start()
            self._threads.append(t)

    def close(self) -> None:
        self._stop = True
        self._srv.close()

    def __enter__(self) -> "DamagingProxy":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def proxy_trial(packed, recs, want, drop=1e-3, flip=1e-3, dup=1e-4, seed=3,
                timeout: float = 20.0) -> Trial:
    """``run_trial`` over a clean simulator link behind a ``DamagingProxy``."""
    err = ""
    hits = None
    t0 = time.monotonic()
    with Simulator(_binary(), clks_per_bit=BOARD.clks_per_bit) as sim:
        port = int(sim.url.rsplit(":", 1)[1])
        with DamagingProxy(("127.0.0.1", port), drop, flip, dup, seed) as px:
            with Device(px.url, baud=BOARD.baud, timeout=timeout) as dev:
                try:
                    dev.upload(packed.node_words, packed.tri_words, packed.n_records,
                               packed.n_tris)
                    hits = dev.trace(recs)
                except DeviceError as e:
                    err = str(e)
                stats = (dev.retried, dev.duplicates, dev.bad_frames)
            counts = dict(px.counts)
    n = len(recs)
    lost = n if hits is None else 0
    wrong = 0 if hits is None else int(sum((hits[k] != want[k]) for k in P.HIT_DTYPE.names)
                                       .astype(bool).sum())
    return Trial(f"proxy drop={drop:g},flip={flip:g},dup={dup:g},seed={seed}", n, lost, wrong,
                 time.monotonic() - t0, 0.0, *stats, injected={"proxy": counts}, error=err)


def soak(n_rays: int, faults: str = "drop=1e-4,flip=1e-4,seed=7", chunk: int = 20000,
         log=print) -> Trial:
    """One simulator, one upload, ``n_rays`` rays traced in chunks (bounded memory)."""
    spec = link_fault_spec(faults)
    fmt = PREC.fmt
    mesh = builtin("sphere:2")
    packed = _pack(mesh)
    lost = wrong = done = 0
    err = ""
    t0 = time.monotonic()
    with Simulator(_binary(), clks_per_bit=BOARD.clks_per_bit, link_faults=spec) as sim:
        with Device(sim.url, baud=BOARD.baud, timeout=60) as dev:
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            for i, a in enumerate(range(0, n_rays, chunk)):
                k = min(chunk, n_rays - a)
                recs = golden.rays_to_words(random_rays(mesh, k, seed=1000 + i), fmt)
                want = _want(packed, recs)
                try:
                    hits = dev.trace(recs)
                except DeviceError as e:
                    lost += n_rays - a
                    err = str(e)
                    break
                bad = np.zeros(k, bool)
                for f in P.HIT_DTYPE.names:
                    bad |= hits[f] != want[f]
                wrong += int(bad.sum())
                done += k
                log(f"soak: {done:,}/{n_rays:,} rays, lost {lost}, wrong {wrong}, "
                    f"{time.monotonic() - t0:.0f} s")
            stats = (dev.retried, dev.duplicates, dev.bad_frames)
    return Trial(spec, n_rays, lost, wrong, time.monotonic() - t0, 0.0, *stats,
                 injected=sim.stats.get("faults", {}) if sim.stats else {}, error=err)


TABLE_FAULTS = [
    ("none", ""),
    ("drop", "drop=1e-4"), ("drop", "drop=1e-3"),
    ("flip", "flip=1e-4"), ("flip", "flip=1e-3"),
    ("dup", "dup=1e-3"),
    ("garbage", "garbage=1e-3"),
    ("stall 20 ms", "stall=20,stall_rate=1e-3"),
    ("all", "drop=1e-3,flip=1e-3,dup=1e-4,garbage=1e-4"),
]


def _injected(t: Trial) -> str:
    f = t.injected or {}
    tot = {k: sum(d.get(k, 0) for d in f.values()) for k in ("drop", "flip", "dup", "garbage",
                                                             "stall")}
    return ", ".join(f"{v} {k}" for k, v in tot.items() if v) or "-"


def table(n_rays: int, seed: int = 5, log=print) -> list[tuple[str, Trial]]:
    """Run the fault table: each row one trial of ``n_rays`` rays (upload included)."""
    binary = _binary()
    packed, recs, want = scene_and_rays(n_rays)
    rows = []
    for kind, spec in TABLE_FAULTS:
        spec = f"{spec},seed={seed}" if spec else ""
        t = run_trial(spec, packed, recs, want, binary=binary)
        log(f"{kind:12s} {t.faults:55s} lost {t.lost} wrong {t.wrong} {t.seconds:.1f} s "
            f"{t.error}")
        rows.append((kind, t))
    t = proxy_trial(packed, recs, want)
    log(f"{'proxy':12s} {t.faults:55s} lost {t.lost} wrong {t.wrong} {t.seconds:.1f} s {t.error}")
    rows.append(("TCP proxy", t))
    return rows


def write_page(path: Path, rows, fuzz: dict, soak: Trial | None, n_rays: int, cmd: str) -> None:
    base = rows[0][1].seconds / rows[0][1].rays      # fault-free seconds per ray
    lines = [
        "# Link reliability",
        "",
        f"Generated by `{cmd}` (rtunit.measure.reliability); do not edit by hand.",
        "",
        "Each row is one trial on the simulated 'sim' board (`rtunit sim --link-faults`: "
        "sim/sim_main.cpp damages the bytes in both directions between the TCP socket and the "
        "UART model, so the device's own parser sees the damage): upload the `sphere:2` scene "
        "(with the MEMCRC check), then trace "
        f"{n_rays:,} random rays and compare every result bit for bit with the golden model. "
        "Rates are per byte and per direction. *lost*: rays without a result; *wrong*: results "
        "that differ from the golden model in any field (both must be 0). *time* is upload "
        "plus trace wall time (simulator start included), *overhead* the time per ray relative "
        "to the fault-free row (wall times on a shared machine: a few tens of percent of "
        "noise). *retried* counts frames resent and rays traced again; *injected* counts the "
        "faults actually applied (both directions; the proxy row: an independent byte-damaging "
        "TCP proxy, rtunit.measure.reliability.DamagingProxy, in front of a clean simulator link).",
        "",
        "| fault | spec | rays | lost | wrong | time (s) | overhead | retried | injected |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    label = "soak (scaled down: `make soak` runs 1,000,000)"
    all_rows = list(rows) + ([(label, soak)] if soak is not None else [])
    for kind, t in all_rows:
        lines.append(f"| {kind} | `{t.faults}` | {t.rays:,} | {t.lost} | {t.wrong} | "
                     f"{t.seconds:.1f} | {t.seconds / t.rays / base:.2f}x | {t.retried} | "
                     f"{_injected(t)} |")
    if fuzz:
        lines += [
            "",
            "## Fuzz campaign",
            "",
            "`python -m rtunit.measure.fuzz` (rtunit.measure.fuzz.run_campaign) through a clean link: after "
            "every hostile input the device must answer INFO; after each malformed scene "
            "(random node and triangle words, declared and traced) ABORT must answer; at the "
            "end a real scene is uploaded and traced and must match the golden model.",
            "",
            "| input | tried | the device answered |",
            "|---|---:|---|",
        ]
        for k, v in fuzz["inputs"].items():
            got = ", ".join(f"{a} x{c}" for a, c in sorted(fuzz["answers"].get(k, {}).items()))
            lines.append(f"| {k} | {v} | {got or 'nothing'} |")
        lines += [
            "",
            f"INFO answered the same record after {fuzz['info_same']} of "
            f"{sum(fuzz['inputs'].values())} inputs; {fuzz['traced']} of the malformed scenes "
            f"traced to the end (the others ran into the timeout); after each of the "
            f"{fuzz['aborts']} ABORTs the device held no ray (busy cycles "
            f"{fuzz['after_abort']['busy_cycles']}, results sent "
            f"{fuzz['after_abort']['hits_out']} while INFO was answered); final trace "
            f"{'bit-exact' if fuzz['final_ok'] else 'WRONG'}.",
        ]
    path.write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.reliability",
                                 description="Link fault trials; writes docs/reliability.md.")
    ap.add_argument("--rays", type=int, default=2000, help="rays per table trial")
    ap.add_argument("--faults", default=None, help="run one trial with these faults only")
    ap.add_argument("--soak", type=int, default=0,
                    help="also run one long trial of N rays at drop=flip=1e-4")
    ap.add_argument("--fuzz", type=int, default=20, help="fuzz inputs of each kind")
    ap.add_argument("--out", default=None, help="write the page here (docs/reliability.md)")
    args = ap.parse_args(argv)
    if args.faults is not None:
        packed, recs, want = scene_and_rays(args.rays)
        t = run_trial(args.faults, packed, recs, want)
        print(t)
        return 1 if (t.lost or t.wrong) else 0
    if args.soak and args.out is None and args.fuzz == 0:
        t = soak(args.soak)
        print(t)
        return 1 if (t.lost or t.wrong) else 0
    rows = table(args.rays)
    soak_t = None
    if args.soak:
        soak_t = soak(args.soak)
        print(f"soak: {soak_t}")
    with Simulator(_binary(), clks_per_bit=BOARD.clks_per_bit) as sim:
        fres = fz.run_campaign(sim.url, args.fuzz, good_scene=scene_and_rays(300))
    print(f"fuzz: {fres}")
    if args.out:
        cmd = "python -m rtunit.measure.reliability " + " ".join(argv if argv is not None else sys.argv[1:])
        write_page(Path(args.out), rows, fres, soak_t, args.rays, cmd.strip())
    bad = any(t.lost or t.wrong for _, t in rows) or (soak_t and (soak_t.lost or soak_t.wrong))
    return 1 if bad or not fres["final_ok"] else 0


if __name__ == "__main__":
    raise SystemExit(main())

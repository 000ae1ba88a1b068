"""Link reliability trials and the generated docs/reliability.md.

A trial opens the simulated board with seeded link faults (``rtunit.api.open(link_faults=...)``:
sim/sim_main.cpp damages the bytes in both directions between the TCP socket and the UART
model, so the device's own frame parser sees the damage), uploads a scene, traces rays and
compares every result bit for bit with the golden model (rtunit.model.golden, which the fault-free
device matches bit for bit: tests/system/test_system.py). A result is *lost* if the trace does not
return it (the trace raised) and *wrong* if any field differs.

``python -m rtunit.measure.reliability [--rays N] [--repeats R] [--soak N] [--out docs/reliability.md]``
runs the table of fault type x rate (each row ``R`` trials with different fault seeds) and the
fuzz campaign (rtunit.measure.fuzz) and writes the page; ``--soak N --fuzz 0`` alone runs one long
trial of N rays at drop = flip = 1e-4 per byte in chunks (``make soak``: 1e6 rays);
``--campaign N`` runs N trials at the documented worst rate (each a full upload of ``--scene``
and a trace), reports the failures, the mean and worst time and the frame sizes the host
settled on, and fails unless every run was exact (``make reliability-soak``: 50 runs).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .. import protocol as P
from ..files import atomic_write, check_output
from .. import api
from ..link.device import DeviceError
from ..link.simulator import link_fault_spec
from ..model import golden
from ..scenes.camera import random_rays
from ..scenes.mesh import builtin
from . import fuzz as fz
from .linksetup import BOARD, PREC, _binary, _pack, _want, scene_and_rays

__all__ = ["Trial", "run_trial", "campaign", "main"]

WORST = "drop=1e-3,flip=1e-3,dup=1e-4,garbage=1e-4"
"""The documented worst link (docs/protocol.md "Guarantees"): about 2.2e-3 damaged bytes per
byte and direction."""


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
    frame_sizes: dict = dataclasses.field(default_factory=dict)   # Device.frame_sizes
    cycles: int = 0         # clock cycles the simulator ran (upload + trace)

    @property
    def ok(self) -> bool:
        """Every ray got its result, bit-exact, and nothing raised."""
        return not (self.error or self.lost or self.wrong)


def run_trial(faults, packed, recs, want, timeout: float = 20.0) -> Trial:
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
    err = ""
    hits = None
    t0 = time.monotonic()
    t_trace = 0.0
    # the raw records go through the session's device: the trial compares HIT words
    with api.open(board=BOARD, timeout=timeout, link_faults=spec) as s:
        dev = s.device
        try:
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            t1 = time.monotonic()
            hits = dev.trace(recs)
            t_trace = time.monotonic() - t1
        except DeviceError as e:
            err = str(e)
    link = s.link_stats()                  # the simulator's final stats, once it stopped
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
    return Trial(spec or "none", n, lost, wrong, wall, t_trace, link["retried"],
                 link["duplicates"], link["bad_frames"], injected=link["injected"], error=err,
                 frame_sizes=link["frame_sizes"], cycles=link["cycles"])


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
    with api.simulate(BOARD) as sim:
        port = int(sim.url.rsplit(":", 1)[1])
        with DamagingProxy(("127.0.0.1", port), drop, flip, dup, seed) as px:
            with api.open(px.url, board=BOARD, timeout=timeout) as s:
                try:
                    s.device.upload(packed.node_words, packed.tri_words, packed.n_records,
                                    packed.n_tris)
                    hits = s.device.trace(recs)
                except DeviceError as e:
                    err = str(e)
                link = s.link_stats()
                stats = (link["retried"], link["duplicates"], link["bad_frames"])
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
    with api.open(board=BOARD, timeout=60, link_faults=spec) as s:
        dev = s.device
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
    link = s.link_stats()
    return Trial(spec, n_rays, lost, wrong, time.monotonic() - t0, 0.0, link["retried"],
                 link["duplicates"], link["bad_frames"], injected=link["injected"], error=err)


TABLE_FAULTS = [
    ("none", ""),
    ("drop", "drop=1e-4"), ("drop", "drop=1e-3"),
    ("flip", "flip=1e-4"), ("flip", "flip=1e-3"),
    ("dup", "dup=1e-3"),
    ("garbage", "garbage=1e-3"),
    ("stall 20 ms", "stall=20,stall_rate=1e-3"),
    ("all at 1e-4", "drop=1e-4,flip=1e-4,dup=1e-5,garbage=1e-5"),
    ("all (worst promised)", WORST),
    ("all at 3e-3 (past the promise)", "drop=3e-3,flip=3e-3,dup=3e-4,garbage=3e-4"),
]


def _injected(trials) -> str:
    tot = {k: 0 for k in ("drop", "flip", "dup", "garbage", "stall")}
    for t in trials:
        for d in (t.injected or {}).values():
            for k in tot:
                tot[k] += d.get(k, 0)
    return ", ".join(f"{v} {k}" for k, v in tot.items() if v) or "-"


def _mean_size(trials, stream: str) -> float:
    """Mean frame size of ``stream`` (Device.frame_sizes) over the trials' frames."""
    units = frames = 0.0
    for t in trials:
        z = t.frame_sizes.get(stream)
        if z and z["frames"]:
            units += z["mean"] * z["frames"]
            frames += z["frames"]
    return units / frames if frames else 0.0


def _size_cell(trials, stream: str, digits: int) -> str:
    """A table cell: the mean frame size of ``stream``, or "-" if the trials did not record it."""
    m = _mean_size(trials, stream)
    return f"{m:.{digits}f}" if m else "-"


def _repeat(spec: str, seeds, run, jobs: int = 1, log=print, label: str = ""):
    """``run(spec_with_seed)`` once per seed (``jobs`` at a time); the trials in seed order."""
    def one(seed):
        full = f"{spec},seed={seed}" if spec else ""
        t = run(full)
        log(f"{label or spec or 'none':24s} seed {seed:3d}: {'ok  ' if t.ok else 'FAIL'} "
            f"lost {t.lost} wrong {t.wrong}, "
            f"{t.seconds:6.1f} s (trace {t.trace_seconds:5.1f} s), retried {t.retried}, rays/frame "
            f"{_mean_size([t], 'rays'):.2f}, words/frame {_mean_size([t], 'write'):.1f}"
            + (f": {t.error}" if t.error else ""))
        return t
    seeds = list(seeds)
    if jobs <= 1 or spec == "":
        return [one(s) for s in seeds]
    with ThreadPoolExecutor(jobs) as ex:
        return list(ex.map(one, seeds))


def table(n_rays: int, seed: int = 5, repeats: int = 1, jobs: int = 1,
          log=print) -> list[tuple[str, list[Trial]]]:
    """Run the fault table: each row ``repeats`` trials of ``n_rays`` rays (upload included),
    fault seeds ``seed, seed + 1, ...`` (the fault-free row once)."""
    _binary()                  # build the simulator once, before trials start it in threads
    packed, recs, want = scene_and_rays(n_rays)
    rows = []
    for kind, spec in TABLE_FAULTS:
        seeds = range(seed, seed + (repeats if spec else 1))
        rows.append((kind, _repeat(spec, seeds, lambda f: run_trial(f, packed, recs, want),
                                   jobs, log, kind)))
    t = proxy_trial(packed, recs, want)
    log(f"{'proxy':12s} {t.faults:55s} lost {t.lost} wrong {t.wrong} {t.seconds:.1f} s {t.error}")
    rows.append(("TCP proxy", [t]))
    return rows


def campaign(runs: int, faults: str = WORST, scene: str = "sphere:4", n_rays: int = 2000,
             first_seed: int = 5, jobs: int = 1, timeout: float = 10.0, log=print) -> dict:
    """``runs`` trials of ``faults`` (fault seeds ``first_seed, first_seed + 1, ...``), each a
    fresh simulator, a full upload of ``scene`` and a trace of ``n_rays`` rays compared bit for
    bit with the golden model (which the fault-free device matches: tests/system/test_system.py).

    Returns
    -------
    dict
        ``runs``, ``failed`` (runs that raised, lost or got a wrong result), ``errors`` (their
        messages), ``mean_s`` / ``worst_s`` (upload + trace wall time), ``mean_trace_s`` /
        ``worst_trace_s``, ``rays_per_frame`` / ``words_per_frame`` / ``ray_window`` (mean
        RAYS and WRITE frame sizes, mean final ray window), ``trials`` (one dict per run).
    """
    _binary()                  # build the simulator once, before trials start it in threads
    packed, recs, want = scene_and_rays(n_rays, scene)
    trials = _repeat(faults, range(first_seed, first_seed + runs),
                     lambda f: run_trial(f, packed, recs, want, timeout=timeout),
                     jobs, log, "campaign")
    secs = [t.seconds for t in trials]
    tr = [t.trace_seconds for t in trials if t.ok]
    wins = [t.frame_sizes["window"]["final"] for t in trials if "window" in t.frame_sizes]
    return {
        "scene": scene, "rays": n_rays, "faults": faults, "timeout": timeout,
        "runs": len(trials), "failed": sum(not t.ok for t in trials),
        "errors": [t.error for t in trials if t.error],
        "mean_s": float(np.mean(secs)), "worst_s": float(np.max(secs)),
        "mean_trace_s": float(np.mean(tr)) if tr else 0.0,
        "worst_trace_s": float(np.max(tr)) if tr else 0.0,
        "rays_per_frame": _mean_size(trials, "rays"),
        "words_per_frame": _mean_size(trials, "write"),
        "ray_window": float(np.mean(wins)) if wins else 0.0,
        "trials": [dataclasses.asdict(t) for t in trials],
    }


def campaign_line(c: dict) -> str:
    """One line summing up a campaign (``campaign``'s result)."""
    return (f"{c['runs']} runs of {c['faults']} ({c['scene']}, {c['rays']:,} rays, --timeout "
            f"{c['timeout']:g} s): {c['failed']} failed; time mean {c['mean_s']:.1f} s, worst "
            f"{c['worst_s']:.1f} s (trace mean {c['mean_trace_s']:.1f} s, worst "
            f"{c['worst_trace_s']:.1f} s); frames settled on {c['rays_per_frame']:.2f} rays per "
            f"RAYS frame, {c['words_per_frame']:.1f} words per WRITE frame, ray window "
            f"{c['ray_window']:.1f}")


def write_page(path: Path, rows, fuzz: dict, soak: Trial | None, n_rays: int, cmd: str,
               ) -> None:
    base = rows[0][1][0].seconds / rows[0][1][0].rays      # fault-free seconds per ray
    lines = [
        "# Link reliability",
        "",
        f"Generated by `{cmd}` (rtunit.measure.reliability); do not edit by hand.",
        "",
        "Each row is one or more trials (*runs*: fault seeds 5, 6, ...) on the simulated 'sim' "
        "board (`rtunit sim --link-faults`: "
        "sim/sim_main.cpp damages the bytes in both directions between the TCP socket and the "
        "UART model, so the device's own parser sees the damage): upload the `sphere:2` scene "
        "(with the MEMCRC check), then trace "
        f"{n_rays:,} random rays and compare every result bit for bit with the golden model. "
        "Rates are per byte and per direction. *failed*: runs that raised; *lost*: rays without "
        "a result; *wrong*: results "
        "that differ from the golden model in any field (all must be 0, summed over the runs). "
        "*time* is the mean upload "
        "plus trace wall time (simulator start included), *overhead* the time per ray relative "
        "to the fault-free row (wall times on a shared machine: a few tens of percent of "
        "noise). *retried* (mean per run) counts frames resent and rays traced again; *RAYS* "
        "and *WRITE* are the mean frame sizes the host's adaptive framing "
        "(rtunit.link.adaptive.FrameSizer) used: rays per RAYS frame (at most 27) and words "
        "per WRITE frame (at most 254); *injected* counts the "
        "faults actually applied (all runs, both directions; the proxy row: an independent "
        "byte-damaging TCP proxy, rtunit.measure.reliability.DamagingProxy, in front of a clean "
        "simulator link).",
        "",
        "| fault | spec | runs | rays | failed | lost | wrong | time (s) | overhead | retried "
        "| RAYS | WRITE | injected |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    label = "soak (scaled down: `make soak` runs 1,000,000)"
    all_rows = list(rows) + ([(label, [soak])] if soak is not None else [])
    for kind, ts in all_rows:
        t0 = ts[0]
        spec = t0.faults if len(ts) == 1 else t0.faults.rsplit(",seed=", 1)[0] + ",seed=5.."
        secs = float(np.mean([t.seconds for t in ts]))
        lines.append(
            f"| {kind} | `{spec}` | {len(ts)} | {t0.rays:,} | {sum(not t.ok for t in ts)} | "
            f"{sum(t.lost for t in ts)} | {sum(t.wrong for t in ts)} | {secs:.1f} | "
            f"{secs / t0.rays / base:.2f}x | {np.mean([t.retried for t in ts]):.0f} | "
            f"{_size_cell(ts, 'rays', 1)} | {_size_cell(ts, 'write', 0)} | {_injected(ts)} |")
    by = dict(rows)
    settle = []
    for rate, kind in (("1e-4", "all at 1e-4"), ("1e-3", "all (worst promised)")):
        if kind in by:
            ts = by[kind]
            settle.append(f"at {rate} ({kind}) {_mean_size(ts, 'rays'):.1f} rays per RAYS "
                          f"frame and {_mean_size(ts, 'write'):.0f} words per WRITE frame")
    if settle:
        lines += [
            "",
            "**Frame sizes.** The host starts every stream at the largest frame (27 rays, 254 "
            "words) and halves a stream's frame on each failure, growing it by a step after "
            "four good frames in a row (rays: one ray; words: 16), so it settles near the size "
            "that delivers the most per byte sent. Averaged over the runs it settled on "
            + "; ".join(settle) + ". The ray window (rays outstanding, which also bounds the "
            "results in one HITS frame: the protocol gives the host no other say in how the "
            "device batches them) halves on a loss and grows by one per good HITS frame.",
        ]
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
    text = "\n".join(lines) + "\n"
    atomic_write(path, lambda fh: fh.write(text.encode()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rtunit.measure.reliability",
                                 description="Link fault trials; writes docs/reliability.md.")
    ap.add_argument("--rays", type=int, default=2000, help="rays per table trial")
    ap.add_argument("--repeats", type=int, default=1,
                    help="trials per faulty table row (fault seeds 5, 6, ...)")
    ap.add_argument("--faults", default=None, help="run one trial with these faults only")
    ap.add_argument("--soak", type=int, default=0,
                    help="also run one long trial of N rays at drop=flip=1e-4")
    ap.add_argument("--fuzz", type=int, default=20, help="fuzz inputs of each kind")
    ap.add_argument("--campaign", type=int, default=0, metavar="N",
                    help=f"run N trials at the worst promised rate ({WORST}) and nothing else")
    ap.add_argument("--scene", default="sphere:4",
                    help="--campaign: mesh file or built-in scene (default sphere:4)")
    ap.add_argument("--timeout", type=float, default=10.0,
                    help="--campaign: the host's --timeout (default 10, the CLI's)")
    ap.add_argument("--json", default=None, help="--campaign: also write the result here")
    ap.add_argument("--jobs", type=int, default=1, help="trials run at once (default 1)")
    ap.add_argument("--out", default=None, help="write the page here (docs/reliability.md)")
    args = ap.parse_args(argv)
    if args.campaign:
        if args.json:
            check_output(args.json, ".json")
        c = campaign(args.campaign, scene=args.scene, n_rays=args.rays, jobs=args.jobs,
                     timeout=args.timeout)
        if args.json:
            atomic_write(args.json, lambda fh: fh.write(json.dumps(c, indent=1).encode()))
        print(campaign_line(c))
        for e in c["errors"]:
            print(f"  failed: {e}")
        return 1 if c["failed"] else 0
    if args.faults is not None:
        packed, recs, want = scene_and_rays(args.rays)
        t = run_trial(args.faults, packed, recs, want)
        print(t)
        return 0 if t.ok else 1
    if args.soak and args.out is None and args.fuzz == 0:
        t = soak(args.soak)
        print(t)
        return 1 if (t.lost or t.wrong) else 0
    if args.out:
        check_output(args.out, ".md")
    rows = table(args.rays, repeats=args.repeats, jobs=args.jobs)
    soak_t = None
    if args.soak:
        soak_t = soak(args.soak)
        print(f"soak: {soak_t}")
    with api.simulate(BOARD) as sim:
        fres = fz.run_campaign(sim.url, args.fuzz, good_scene=scene_and_rays(300))
    print(f"fuzz: {fres}")
    if args.out:
        cmd = "python -m rtunit.measure.reliability " + " ".join(argv if argv is not None else sys.argv[1:])
        write_page(Path(args.out), rows, fres, soak_t, args.rays, cmd.strip())
    bad = any(not t.ok for _, ts in rows for t in ts) or (soak_t and (soak_t.lost or soak_t.wrong))
    return 1 if bad or not fres["final_ok"] else 0


if __name__ == "__main__":
    raise SystemExit(main())

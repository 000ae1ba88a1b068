"""Build and run the simulated board: the Verilated top behind a TCP serial bridge.

``build_sim`` Verilates a top (``rtunit_top`` by default) together with ``sim/sim_main.cpp``
(bit-level UART model on the pins + TCP server) into a binary cached under
``<cache>/sim/<name>-<hash>/``. ``Simulator`` starts that binary on a free port of 127.0.0.1 and
gives its pyserial URL, so the host talks to it exactly as to the board::

    from rtunit.link.simulator import Simulator
    from rtunit.link.device import Device

    with Simulator(params={"CLKS_PER_BIT": 4}) as sim, Device(sim.url) as dev:
        print(dev.info())
    print(sim.cycles_per_second)

Where sources and builds live
-----------------------------
Sources (``rtl/``, ``sim/``, ``fw/``) come from the checkout when the package runs from one
(``host/rtunit`` next to ``rtl/`` and ``sim/``), otherwise from the copies installed with the
package (``rtunit/hw/``). Builds go to ``<cache>``: the checkout's ``build/``, or for an
installed package the user cache directory (``platformdirs.user_cache_dir("rtunit")``, e.g.
``~/.cache/rtunit``); the environment variable ``RTUNIT_CACHE`` overrides both. The build key
hashes file contents and flags, not paths, so the same sources give the same key anywhere.

See docs/simulator.md.
"""

from __future__ import annotations

import hashlib
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..files import built_once
from ..toolchain import (  # noqa: F401  (the toolchain's names stay importable from here)
    BUILD,
    GEN,
    HARNESS,
    IN_CHECKOUT,
    ROOT,
    cache_dir,
    check_build_tools,
    objcache_flags,
    protocol_header,
    rtl_closure,
    rtl_dirs,
    rtl_files,
    rtl_source,
    verilator,
)

SIM_DIR = BUILD / "sim"
DEFAULT_CLKS_PER_BIT = 4


def default_sources() -> list[str]:
    """Every ``rtl/**.v`` plus the harness, as paths relative to the repository root."""
    return [str(p.relative_to(ROOT)) for p in rtl_files(".v")] + [HARNESS]


def sdram_sim_sources() -> list[str]:
    """``default_sources()`` with the SDRAM model and the top that puts it under rtunit_top
    (sim/rtunit_sdram_sim.v), for a board whose scene is in SDRAM (``Board.mem_style`` 2)."""
    srcs = default_sources()
    return srcs[:-1] + ["sim/sdram_model.v", "sim/rtunit_sdram_sim.v", srcs[-1]]


def _estimate_file() -> Path:
    return SIM_DIR / "build_seconds.json"


def _estimate(name: str) -> float:
    try:
        return float(json.loads(_estimate_file().read_text()).get(name, 60.0))
    except (OSError, ValueError):
        return 60.0


def _record_estimate(name: str, seconds: float) -> None:
    try:
        data = json.loads(_estimate_file().read_text())
    except (OSError, ValueError):
        data = {}
    data[name] = round(seconds, 1)
    _estimate_file().write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


def build_sim(name: str = "default", params: dict | None = None, top: str = "rtunit_top",
              sources: list[str] | None = None, *, trace: bool = False,
              quiet: bool = False) -> Path:
    """Verilate ``top`` with the harness into a cached simulator binary.

    Parameters
    ----------
    name : str
        Configuration name; the build directory is ``<cache>/sim/<name>-<hash>/``
        (:func:`cache_dir`).
    params : dict, optional
        Top-level parameter overrides (``-G``). ``CLKS_PER_BIT`` defaults to 4 and is always
        passed, so the harness's UART model (compiled with the same value) matches the RTL.
    top : str
        Top module name.
    sources : list of str, optional
        Source files relative to the repository root (``.v`` and ``.cpp``/``.h``); default
        every ``rtl/**.v`` plus ``sim/sim_main.cpp``. The harness is added if missing.
    trace : bool
        Build with VCD tracing (``--vcd FILE`` at run time).
    quiet : bool
        Do not print the one-line "building simulator" note on stderr.

    Returns
    -------
    Path
        The simulator binary. The hash covers the sources, the generated protocol header,
        ``params``, ``top``, ``trace`` and the build command (with the include directories
        as placeholders), so any change rebuilds and the key does not depend on where the
        sources are.
    """
    params = dict(params or {})
    params.setdefault("CLKS_PER_BIT", DEFAULT_CLKS_PER_BIT)
    cpb = int(params["CLKS_PER_BIT"])
    srcs = list(sources) if sources is not None else default_sources()
    if HARNESS not in srcs:
        srcs.append(HARNESS)
    paths = [ROOT / s for s in srcs]
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(f"simulator source {p} does not exist")
    header = protocol_header()

    vflags = ["--cc", "--exe", "--build", "-O3", "-j", "2", "-Wno-fatal",
              "--top-module", top, "--prefix", "Vtop", "-o", "Vsim",
              "-I<gen>", "-I<rtl>",
              "-CFLAGS", f"-DSIM_CLKS_PER_BIT={cpb}", "-MAKEFLAGS", "OPT_FAST=-O2",
              # the wheel's verilated.mk lacks the precompiled-header flag that a model
              # compiled in several files (rt_core_mt, the SDRAM top) needs
              "-MAKEFLAGS", "CFG_CXXFLAGS_PCH_I=-include"]
    if trace:
        vflags.append("--trace")
    vflags += [f'-G{k}="{v}"' if isinstance(v, str) else f"-G{k}={v}"
               for k, v in sorted(params.items())]

    h = hashlib.sha256()
    for p in paths:
        h.update(p.name.encode() + b"\0" + p.read_bytes())
    h.update(header.read_bytes())
    for gen in ("rt_shade_prog.vh", "rt_srgb_rom.vh"):            # generated beside it
        h.update((header.parent / gen).read_bytes())
    for inc in rtl_files(".vh"):                                   # included headers
        h.update(inc.name.encode() + b"\0" + inc.read_bytes())
    h.update(repr((top, vflags, srcs)).encode())
    rtl_inc = [f"-I{d}" for d in rtl_dirs()]
    vflags = [g for f in vflags for g in ({"-I<gen>": [f"-I{GEN}"], "-I<rtl>": rtl_inc}.get(f, [f]))]
    out = SIM_DIR / f"{name}-{h.hexdigest()[:12]}"
    binary = out / "Vsim"

    def build() -> None:
        check_build_tools()                 # one line if Verilator, a compiler or make is missing
        est = _estimate(name)
        if not quiet:
            print(f"building simulator {out.name} with Verilator (cached afterwards; "
                  f"~{est:.0f} s)...", file=sys.stderr, flush=True)
        cmd = ([verilator()] + vflags + objcache_flags() + ["--Mdir", str(out)]
               + [str(p) for p in paths])
        t0 = time.monotonic()
        log_path = out / "build.log"
        with open(log_path, "w") as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=out)
            _show_build_status(proc, est, quiet)
        text = log_path.read_text(errors="replace")
        if proc.returncode != 0 or not binary.exists():
            errs = [ln for ln in text.splitlines() if ln.startswith("%Error")]
            first = errs[0] if errs else (text.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"simulator build failed for {name} (top {top}): {first} "
                               f"(full log: {log_path})\n{text[-6000:]}")
        _record_estimate(name, time.monotonic() - t0)

    # another process may be building the same binary; only a finished one is handed out
    return built_once(binary, build)


def _show_build_status(proc: subprocess.Popen, est: float, quiet: bool) -> None:
    """Wait for the build ``proc``; on a terminal (or RTUNIT_PROGRESS=1) show the elapsed
    time against the estimate, redrawn once a second."""
    from ..progress import progress_bar

    with progress_bar(max(1, round(est)), "  verilating + compiling", enabled=None if not quiet
                      else False, bar_format="{desc}: {elapsed} elapsed (~{total} s expected)"
                      ) as bar:
        while True:
            try:
                proc.wait(timeout=1.0)
                break
            except subprocess.TimeoutExpired:
                bar.update(1)
            except BaseException:
                proc.kill()
                proc.wait()
                raise


class SimulatorError(RuntimeError):
    """The simulator binary failed to start or died."""


LINK_FAULT_KEYS = ("drop", "flip", "dup", "garbage", "stall", "stall_rate", "seed")


def link_fault_spec(faults) -> str:
    """Normalise link faults to the harness's ``--link-faults`` string.

    Parameters
    ----------
    faults : str or dict or None
        ``"drop=1e-3,flip=1e-3,seed=5"`` or ``{"drop": 1e-3, "seed": 5}``. Keys: drop, flip,
        dup, garbage (probabilities per byte, each direction), stall (milliseconds),
        stall_rate (probability per byte of a stall; default 1e-4 when stall is given), seed.

    Returns
    -------
    str
        The canonical ``key=value,...`` string ("" for no faults).

    Raises
    ------
    ValueError
        One line naming the bad key or value.
    """
    if not faults:
        return ""
    if isinstance(faults, str):
        items = {}
        for part in faults.split(","):
            part = part.strip()
            if not part:
                continue
            if "=" not in part:
                raise ValueError(f"link fault {part!r} is not KEY=VALUE "
                                 f"(keys: {', '.join(LINK_FAULT_KEYS)})")
            k, v = part.split("=", 1)
            items[k.strip()] = v.strip()
    else:
        items = dict(faults)
    out = []
    for k, v in items.items():
        if k not in LINK_FAULT_KEYS:
            raise ValueError(f"unknown link fault {k!r} (keys: {', '.join(LINK_FAULT_KEYS)})")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"link fault {k}={v!r} is not a number") from None
        if k in ("drop", "flip", "dup", "garbage", "stall_rate") and not 0 <= x <= 1:
            raise ValueError(f"link fault {k}={v} must be a probability in 0..1")
        if k == "stall" and not 0 <= x <= 60000:
            raise ValueError(f"link fault stall={v} must be 0..60000 milliseconds")
        if k == "seed":
            if x < 0 or x != int(x):
                raise ValueError(f"link fault seed={v} must be a non-negative integer")
            out.append(f"seed={int(x)}")
        else:
            # the shortest text that reads back as the same double (1e-05, not 1.0000000000000001e-05)
            out.append(f"{k}={int(x)}" if x == int(x) else f"{k}={x!r}")
    return ",".join(out)


class Simulator:
    """A running simulated board; context manager.

    Parameters
    ----------
    binary : Path, optional
        A binary from ``build_sim``; built from ``name``/``params``/``top``/``sources`` if None.
    name, params, top, sources :
        Passed to ``build_sim`` when ``binary`` is None.
    clks_per_bit : int, optional
        Passed as ``--clks-per-bit``; default ``params["CLKS_PER_BIT"]`` (or the compiled value).
    max_seconds : float, optional
        Wall-time limit after which the simulator exits by itself.
    startup_timeout : float
        Seconds to wait for the ``socket://`` line.
    extra_args : list of str
        More command-line options for the binary (e.g. ``["--vcd", "out.vcd"]``).
    board : rtunit.config.Board, optional
        Take the parameters from ``board.rtl_params(precision)`` (explicit ``params`` win) and
        name the build ``<board>-<precision>``.
    precision : str, optional
        Precision name for ``board`` (default: the board's).
    port : int
        TCP port to listen on (0: a free one).
    link_faults : str or dict, optional
        Damage the link in both directions between the socket and the UART model (see
        ``link_fault_spec``; e.g. ``"drop=1e-3,flip=1e-3,seed=5"``). The counts of injected
        faults are in ``stats["faults"]``.

    Attributes
    ----------
    url : str
        ``socket://127.0.0.1:PORT``, for ``Device(url)`` or ``serial.serial_for_url``.
    stats : dict or None
        The harness's stats JSON, after ``stop()`` (or ``poll_stats()``).
    """

    def __init__(self, binary: Path | None = None, *, name: str = "default",
                 params: dict | None = None, top: str = "rtunit_top",
                 sources: list[str] | None = None, clks_per_bit: int | None = None,
                 max_seconds: float | None = None, startup_timeout: float = 30.0,
                 extra_args: list[str] | None = None, board=None, precision: str | None = None,
                 port: int = 0, link_faults=None) -> None:
        if board is not None:
            prec = precision or board.precision
            params = {**board.rtl_params(prec), **(params or {})}
            if name == "default":
                name = f"{board.name}-{prec}"
            if top == "rtunit_top" and board.sim_top != top:   # SDRAM board: model under it
                top = board.sim_top
                sources = sources or sdram_sim_sources()
        self.port = int(port or 0)
        if binary is None:
            binary = build_sim(name, params, top, sources)
        self.binary = Path(binary)
        if clks_per_bit is None and params and "CLKS_PER_BIT" in params:
            clks_per_bit = int(params["CLKS_PER_BIT"])
        self.clks_per_bit = clks_per_bit
        self.max_seconds = max_seconds
        self.startup_timeout = startup_timeout
        self.extra_args = list(extra_args or [])
        self.link_faults = link_fault_spec(link_faults)
        self.url: str | None = None
        self.stats: dict | None = None
        self.returncode: int | None = None
        self._proc: subprocess.Popen | None = None
        self._tmp: tempfile.TemporaryDirectory | None = None

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> "Simulator":
        """Start the binary on a free port and wait for its URL line."""
        if self._proc is not None:
            raise SimulatorError("simulator already started")
        self._tmp = tempfile.TemporaryDirectory(prefix="rtunit-sim-")
        tmp = Path(self._tmp.name)
        self._stats_path = tmp / "stats.json"
        self._stderr_path = tmp / "stderr.log"
        cmd = [str(self.binary), "--port", str(self.port), "--stats", str(self._stats_path),
               "--watch-stdin"]
        if self.clks_per_bit is not None:
            cmd += ["--clks-per-bit", str(self.clks_per_bit)]
        if self.max_seconds:
            cmd += ["--max-seconds", str(self.max_seconds)]
        if self.link_faults:
            cmd += ["--link-faults", self.link_faults]
        cmd += self.extra_args
        self._stderr = open(self._stderr_path, "wb")
        # stdin stays open as a pipe: the harness exits when it closes (e.g. we die).
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=self._stderr)
        self.url = self._read_url()
        return self

    def _read_url(self) -> str:
        assert self._proc is not None and self._proc.stdout is not None
        fd = self._proc.stdout.fileno()
        deadline = time.monotonic() + self.startup_timeout
        buf = b""
        while b"\n" not in buf:
            left = deadline - time.monotonic()
            if left <= 0:
                self._kill()
                raise SimulatorError(f"simulator {self.binary} printed no URL within "
                                     f"{self.startup_timeout:.0f} s{self._stderr_tail()}")
            ready, _, _ = select.select([fd], [], [], min(left, 0.5))
            if ready:
                chunk = os.read(fd, 256)
                if not chunk:
                    rc = self._proc.wait()
                    raise SimulatorError(f"simulator {self.binary} exited with code {rc} before "
                                         f"listening{self._stderr_tail()}")
                buf += chunk
        line = buf.split(b"\n", 1)[0].decode(errors="replace").strip()
        if not line.startswith("socket://127.0.0.1:"):
            self._kill()
            raise SimulatorError(f"unexpected first line from simulator: {line!r}")
        return line

    def _stderr_tail(self) -> str:
        """The harness's stderr for an error message: its last line first (so a one-line
        report shows the reason), then the rest."""
        try:
            self._stderr.flush()
            text = self._stderr_path.read_text(errors="replace").strip()
        except (OSError, AttributeError):
            return ""
        if not text:
            return ""
        lines = text.splitlines()
        return f": {lines[-1]}" + ("\n" + "\n".join(lines[-30:]) if len(lines) > 1 else "")

    @property
    def running(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def poll_stats(self, timeout: float = 2.0) -> dict:
        """Ask the running harness for its stats now (SIGUSR1) and return them."""
        if not self.running:
            raise SimulatorError("simulator is not running")
        before = self._stats_path.stat().st_mtime_ns if self._stats_path.exists() else None
        self._proc.send_signal(signal.SIGUSR1)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self._stats_path.exists() and self._stats_path.stat().st_mtime_ns != before:
                self.stats = json.loads(self._stats_path.read_text())
                return self.stats
            time.sleep(0.005)
        raise SimulatorError(f"simulator did not write stats within {timeout} s")

    def wait(self, timeout: float | None = None) -> int:
        """Block until the simulator exits by itself (or ``timeout``); return its exit code.

        Collects the stats like ``stop()``. KeyboardInterrupt propagates (call ``stop()``).
        """
        if self._proc is None:
            raise SimulatorError("simulator is not running")
        self._proc.wait(timeout)
        self.stop()
        return self.returncode

    def stop(self, timeout: float = 10.0) -> dict | None:
        """Terminate the simulator, wait for it and collect its stats JSON."""
        if self._proc is None:
            return self.stats
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self._kill()
        self.returncode = self._proc.wait()
        for f in (self._proc.stdin, self._proc.stdout):
            try:
                if f:
                    f.close()
            except OSError:
                pass
        self._stderr.close()
        try:
            self.stats = json.loads(self._stats_path.read_text())
        except (OSError, ValueError):
            self.stats = None
        self.stderr_text = self._stderr_path.read_text(errors="replace")
        self._proc = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None
        return self.stats

    def _kill(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()

    @property
    def cycles_per_second(self) -> float | None:
        """Clock cycles per second of simulating time (time blocked idle excluded).

        From the stats of the last ``stop()`` or ``poll_stats()``; None before either.
        """
        return None if self.stats is None else float(self.stats["cycles_per_second"])

    @property
    def cycles(self) -> int | None:
        """Clock cycles simulated (from the last ``stop()`` or ``poll_stats()``)."""
        return None if self.stats is None else int(self.stats["cycles"])

    def __enter__(self) -> "Simulator":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def __del__(self) -> None:  # pragma: no cover - safety net only
        try:
            self._kill()
        except Exception:
            pass

"""Build and run Verilator testbenches for the RTL unit tests.

Every RTL unit test follows one pattern: Python (the golden model) writes stimulus vectors to a
hex file, a small self-checking-free Verilog testbench in ``tests/tb/`` streams them through the
device under test with random idle cycles and backpressure, writes what comes out to another hex
file, and Python compares it bit for bit with the golden model.

``build`` caches binaries under ``build/vsim/<name>-<hash>/`` keyed on the sources, defines and
parameters, so a parameter sweep builds each point once.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
from pathlib import Path

from rtunit.files import built_once
from rtunit.toolchain import (frame_headers, objcache_flags, rtl_closure, rtl_dirs, rtl_files,
                               rtl_source)

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "build"
VERILATOR = os.environ.get("VERILATOR", str(ROOT / ".venv" / "bin" / "verilator-cli"))
GEN = BUILD / "gen"


def rtl(module: str) -> str:
    """The source of RTL module ``module`` relative to the checkout (``rtl/core/rt_box.v``)."""
    return str(rtl_source(module, ROOT).relative_to(ROOT))


def ensure_protocol_header() -> Path:
    """Generate build/gen/rt_protocol.vh if missing (make does this too)."""
    from rtunit import protocol

    out = GEN / "rt_protocol.vh"
    if not out.exists() or out.stat().st_mtime < (ROOT / "fw" / "protocol.toml").stat().st_mtime:
        protocol.main(["verilog", str(out)])
    frame_headers(GEN)                      # rt_frame.v's generated includes
    return out


def build(name: str, top: str, sources: list[str], params: dict | None = None,
          defines: dict | None = None, extra: list[str] | None = None) -> Path:
    """Verilate ``sources`` (paths relative to the repo root) with ``top`` as top module;
    the RTL units they instantiate are added (``rtl_closure``), so a list may stop at the
    testbench and the units it names.

    Returns the path of the built binary.
    """
    ensure_protocol_header()
    params = params or {}
    defines = defines or {}
    srcs = rtl_closure([ROOT / s for s in sources], ROOT)   # + the units they instantiate
    h = hashlib.sha1()
    for s in srcs:
        h.update(s.read_bytes())
    for gen in ("rt_protocol.vh", "rt_shade_prog.vh", "rt_srgb_rom.vh"):
        h.update((GEN / gen).read_bytes())
    for inc in sorted((ROOT / "tests" / "tb").glob("*.vh")) + rtl_files(".vh", ROOT):
        h.update(inc.read_bytes())
    h.update(repr((top, sorted(params.items()), sorted(defines.items()), extra)).encode())
    out = BUILD / "vsim" / f"{name}-{h.hexdigest()[:12]}"
    # another pytest worker may be building it; built_once hands out only finished builds
    return built_once(out / "Vsim", lambda: _verilate(name, top, srcs, out, params, defines,
                                                      extra))


def _verilate(name, top, srcs, out, params, defines, extra) -> None:
    binary = out / "Vsim"
    cmd = [VERILATOR, "--binary", "--timing", "-j", "2", "-O2", "-Wno-fatal", "-Wno-lint",
           "-Wno-style", "--top-module", top, "-o", "Vsim", "--Mdir", str(out),
           f"-I{GEN}", *(f"-I{d}" for d in rtl_dirs(ROOT)), f"-I{ROOT / 'tests' / 'tb'}"]
    cmd += [f"-G{k}={v}" for k, v in params.items()]
    cmd += [f"+define+{k}={v}" for k, v in defines.items()]
    cmd += extra or []
    cmd += objcache_flags()              # Verilator's runtime compiled once (rtunit.objcache)
    cmd += [str(s) for s in srcs]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or not binary.exists():
        raise RuntimeError(f"verilator failed for {name}:\n{r.stdout[-4000:]}\n{r.stderr[-4000:]}")


def run(binary: Path, plusargs: dict | None = None, timeout: float = 600) -> str:
    """Run a built testbench with ``+key=value`` plusargs; return its stdout."""
    args = [str(binary)] + [f"+{k}={v}" for k, v in (plusargs or {}).items()]
    r = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"{binary} failed ({r.returncode}):\n{r.stdout[-4000:]}\n{r.stderr[-4000:]}")
    return r.stdout


def write_hex(path: Path, rows, width_bits: int) -> None:
    """Write an iterable of ints, one zero-padded hex word per line ($readmemh format)."""
    digits = (width_bits + 3) // 4
    with open(path, "w") as f:
        for r in rows:
            f.write(f"{int(r):0{digits}x}\n")


def read_hex(path: Path) -> list[int]:
    """Read hex words, one per line, as written by a testbench's $fwrite."""
    return [int(line, 16) for line in Path(path).read_text().split() if line.strip()]

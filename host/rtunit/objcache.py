"""A compiler wrapper that compiles Verilator's runtime once per cache, not once per model.

Every Verilator build compiles the same runtime files of its include directory
(``verilated.cpp``, ``verilated_timing.cpp``, ``verilated_threads.cpp``, ``verilated_vcd_c.cpp``)
into its own build directory: about 10 of a small testbench's 14 CPU-seconds, for each of the
hundred-odd configurations a test run builds. Verilator's makefile calls every compile as
``$(OBJCACHE) $(CXX) ...``; :func:`rtunit.toolchain.objcache_flags` sets ``OBJCACHE`` to a
launcher of this script, which

- for a runtime file (a source beside ``verilated_config.h``) compiled with ``-c -o OUT``,
  copies ``OUT`` from ``<cache>/objcache/<key>.o`` when it is there, else compiles and stores
  it there (written under a temporary name, then renamed: workers building at once never see
  half a file);
- runs every other command as it is.

The key is a SHA-256 of the command without its ``-o`` operand, the source's bytes, the bytes
of ``verilated_config.h`` (Verilator's version) and the compiler's path, size and mtime; so
another flag, Verilator or compiler compiles again. The model's own files (``Vtop*.cpp``)
always compile: they differ with every configuration, and the build directory already caches
them.

Run as a script (``python objcache.py CACHE_DIR CXX ARGS...``), it imports nothing of rtunit,
so it costs a compile a Python start-up, not a package import.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def cache_key(argv: list[str]) -> tuple[str, str] | None:
    """The cache key and output path of compile command ``argv``, or None when it is not one
    of the runtime compiles this cache keeps (no ``-c``/``-o``, or the source is not beside
    ``verilated_config.h``).

    Parameters
    ----------
    argv : list of str
        The compiler and its arguments, as the makefile runs them.

    Returns
    -------
    (str, str) or None
        ``(key, output path)``.
    """
    if "-c" not in argv or "-o" not in argv:
        return None
    i = argv.index("-o")
    if i + 1 >= len(argv):
        return None
    out = argv[i + 1]
    rest = argv[:i] + argv[i + 2:]
    srcs = [a for a in rest if a.endswith((".cpp", ".cc")) and not a.startswith("-")]
    if len(srcs) != 1:
        return None
    src = Path(srcs[0])
    config = src.parent / "verilated_config.h"
    if not (src.is_file() and config.is_file()):
        return None
    h = hashlib.sha256()
    h.update("\0".join(rest).encode())
    h.update(b"\0src\0" + src.read_bytes())
    h.update(b"\0config\0" + config.read_bytes())
    cxx = shutil.which(argv[0]) or argv[0]
    try:
        st = os.stat(cxx)
        h.update(f"\0cxx\0{os.path.realpath(cxx)}\0{st.st_size}\0{st.st_mtime_ns}".encode())
    except OSError:
        h.update(f"\0cxx\0{cxx}".encode())
    return h.hexdigest()[:32], out


def _copy_atomic(src: Path, dst: Path) -> None:
    """Copy ``src`` to ``dst`` through a temporary file in ``dst``'s folder and a rename."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{dst.name}.", suffix=".tmp", dir=dst.parent)
    os.close(fd)
    try:
        shutil.copyfile(src, tmp)
        os.replace(tmp, dst)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def run(cache: Path, argv: list[str]) -> int:
    """Run compile command ``argv`` through the cache in folder ``cache``.

    Returns
    -------
    int
        The compiler's exit status (0 on a cache hit).
    """
    found = cache_key(argv)
    if found is None:
        return subprocess.call(argv)
    key, out = found
    kept = cache / f"{key}.o"
    if kept.is_file():
        _copy_atomic(kept, Path(out))
        return 0
    rc = subprocess.call(argv)
    if rc == 0 and Path(out).is_file():
        try:
            _copy_atomic(Path(out), kept)
        except OSError:
            pass                            # a cache that cannot be written only costs time
    return rc


def main(args: list[str] | None = None) -> int:
    """``objcache.py CACHE_DIR CXX ARGS...``: see the module docstring."""
    args = sys.argv[1:] if args is None else args
    if len(args) < 2:
        print("usage: objcache.py CACHE_DIR CXX [ARGS...]", file=sys.stderr)
        return 2
    return run(Path(args[0]), args[1:])


if __name__ == "__main__":
    sys.exit(main())

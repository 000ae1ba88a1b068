"""Output and input files for the host: checked before work, written whole, umask respected.

``check_output(path, suffix)`` says in one line why ``path`` cannot be written (wrong suffix,
a directory, an unwritable directory) before any work starts. ``atomic_write(path,
write)`` writes through a temporary file in the same directory and renames it into place, so
a reader never sees half a file, and gives it the permissions a plain ``open()`` would
(0666 & ~umask; ``tempfile.mkstemp`` alone would leave 0600). ``built_once(binary, build)``
builds a cached binary once across concurrent processes and never hands out a half-linked
one. ``npy_error(path, exc)`` turns numpy's loading errors into one line without numpy's
advice to unpickle. ``header_main(argv, prog, what, text)`` is the command line of a generated
Verilog header (``--vh PATH``, written atomically and only when it changed).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from pathlib import Path

__all__ = ["OutputError", "check_output", "atomic_write", "built_once", "npy_error",
           "header_main"]


class OutputError(ValueError):
    """An output path that cannot be written (one-line message)."""


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def check_output(path, suffix: str | None = None) -> Path:
    """Check that ``path`` can be written, before any work is done.

    Parameters
    ----------
    path : str or Path
    suffix : str, optional
        Required file name ending (e.g. ".png"), compared case-insensitively.

    Raises
    ------
    OutputError
    """
    p = Path(path)
    if suffix and p.suffix.lower() != suffix:
        raise OutputError(f"{path}: expected a {suffix} file name")
    if p.is_dir():
        raise OutputError(f"{path}: is a directory")
    parent = p.absolute().parent          # the nearest existing ancestor must be writable
    while not parent.exists():             # (missing directories are created)
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{path}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: directory {parent} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{path}: file is not writable")
    return p


def header_main(argv, prog: str, what: str, text) -> int:
    """``prog --vh PATH``: write ``text()`` to PATH (atomically, only if it differs, so a build
    that depends on the header is not redone for nothing). Returns the exit status, 0.

    Parameters
    ----------
    argv : list of str or None (sys.argv[1:])
    prog, what : the program name and its one-line description for ``--help``
    text : callable returning the header's text
    """
    import argparse

    ap = argparse.ArgumentParser(prog=prog, description=what)
    ap.add_argument("--vh", type=Path, required=True, help="output header path")
    args = ap.parse_args(argv)
    body = text()
    if not args.vh.exists() or args.vh.read_text() != body:
        atomic_write(args.vh, lambda fh: fh.write(body.encode()))
    return 0


def atomic_write(path, write) -> None:
    """Call ``write(fh)`` on a temporary file next to ``path``, then rename it to ``path``.

    The file gets mode 0666 & ~umask (what ``open(path, "wb")`` would give). On any error,
    including KeyboardInterrupt, the temporary file is removed and ``path`` is untouched; an
    OSError of the file system comes out as :class:`OutputError` naming ``path`` (never the
    temporary file).
    """
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    except OSError as e:
        raise OutputError(f"{path}: {e.strerror or e}") from e
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError) and not isinstance(e, OutputError):
            raise OutputError(f"{path}: {e.strerror or e}") from e
        raise


def built_once(binary, build) -> Path:
    """Return ``binary`` (a cached build product), calling ``build()`` first unless a finished
    build of it is there.

    A build counts as finished only once the stamp ``<binary>.done`` exists, written after
    ``build()`` returns: the binary's own existence proves nothing, since a linker creates its
    output before writing it and makes it executable last (a pytest worker that ran a
    half-linked ``Vsim`` got EACCES). Concurrent callers serialize on a lock file beside the
    build directory; the second finds the stamp and returns. If ``build()`` raises, no stamp is
    written and the next call builds again.

    Parameters
    ----------
    binary : str or Path
        The file the build produces; its directory is created.
    build : callable
        Builds it; takes no arguments. Raises on failure.
    """
    b = Path(binary)
    stamp = b.with_name(b.name + ".done")
    if stamp.exists():
        return b
    b.parent.mkdir(parents=True, exist_ok=True)
    with open(b.parent.parent / f".{b.parent.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)          # another process may be building it
        if not stamp.exists():
            build()
            if not b.exists():
                raise RuntimeError(f"build of {b} finished without producing it")
            stamp.touch()
    return b


def npy_error(path, exc: Exception) -> str:
    """One line for a failed ``np.load(path, allow_pickle=False)``."""
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if "pickle" in msg.lower():
        return (f"{path} is not a NumPy .npy array file (rtunit reads plain arrays only and "
                f"never unpickles)")
    return f"cannot read {path}: {msg}"


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every ``with`` block cleans up."""


def terminate_as_interrupt() -> None:
    """Make SIGTERM raise :class:`Terminated` in the main thread (as SIGINT raises
    KeyboardInterrupt): simulators are stopped, temporary files removed, no half file left."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def _raise(signum, frame):
        raise Terminated()

    signal.signal(signal.SIGTERM, _raise)

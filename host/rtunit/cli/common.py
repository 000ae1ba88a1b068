"""What the ``rtunit`` commands share: the one-line user error and ``--size``."""

from __future__ import annotations

import sys


class CliError(Exception):
    """A user-facing error: printed as one line, exit status 1."""


def _eprint(*a) -> None:
    print(*a, file=sys.stderr, flush=True)


def parse_size(s: str) -> tuple[int, int]:
    """``"WxH"`` -> (W, H), each 1..8192; CliError otherwise."""
    parts = s.lower().split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        w, h = (int(x) for x in parts)
    except ValueError:
        raise CliError(f"--size must look like 100x100, got {s!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise CliError(f"--size {s}: width and height must be 1..8192")
    return w, h

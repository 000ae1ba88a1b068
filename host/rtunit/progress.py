"""Progress bars on stderr (tqdm), shown only where someone watches.

A bar is drawn when stderr is a terminal or the environment sets ``RTUNIT_PROGRESS=1``;
``RTUNIT_PROGRESS=0`` silences it even on a terminal. Otherwise the bar is a silent no-op.

Example
-------
>>> with progress_bar(n_rays, "rays") as bar:      # doctest: +SKIP
...     for chunk in chunks:
...         bar.update(len(chunk))
"""

from __future__ import annotations

import os
import sys


def is_enabled(stream=None) -> bool:
    """Whether progress output goes to ``stream`` (default stderr): RTUNIT_PROGRESS decides
    when set (``0``/``no``/``false``/``off`` disable), else whether it is a terminal."""
    env = os.environ.get("RTUNIT_PROGRESS", "").strip()
    if env:
        return env not in ("0", "no", "false", "off")
    stream = sys.stderr if stream is None else stream
    try:
        return stream.isatty()
    except (AttributeError, ValueError, OSError):
        return False


def progress_bar(total: int | None, desc: str = "", enabled: bool | None = None, **kw):
    """A ``tqdm`` bar on stderr (context manager; ``update(n)`` advances it).

    Parameters
    ----------
    total : int or None
        Expected count (None: unknown, no percentage).
    desc : str
        Label in front of the bar (``desc: 40%|####  | 4/10 [...]``).
    enabled : bool, optional
        Draw it; default :func:`is_enabled`.
    **kw
        More ``tqdm`` options (``unit``, ``bar_format``, ...).
    """
    from tqdm import tqdm

    on = is_enabled() if enabled is None else bool(enabled)
    return tqdm(total=total, desc=desc, file=sys.stderr, disable=not on, dynamic_ncols=True,
                mininterval=0.1, **kw)

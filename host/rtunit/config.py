"""Named configurations: arithmetic precisions and boards.

One name selects the same thing everywhere: the RTL parameters a board top or the simulator is
built with, the golden model's float format, and what ``rtunit sim --board NAME`` models.

``PRECISIONS`` maps a ``--precision`` name to its float format; ``BOARDS`` maps a ``--board``
name to its clock, baud rate, memory capacity, queue depths and default precision.
"""

from __future__ import annotations

from dataclasses import dataclass

from .softfloat import FloatFormat


@dataclass(frozen=True)
class Precision:
    """An arithmetic configuration (float format + intersector)."""

    name: str
    exp_w: int
    man_w: int
    intersector: str = "mt"
    doc: str = ""

    @property
    def fmt(self) -> FloatFormat:
        return FloatFormat(self.exp_w, self.man_w)

    @property
    def device_name(self) -> str:
        """The name the device reports in INFO (e.g. ``fp32-mt``)."""
        return f"{self.name}-{self.intersector}"


PRECISIONS: dict[str, Precision] = {
    "fp32": Precision("fp32", 8, 23, doc="IEEE binary32 (DAZ/FTZ, round to nearest even)"),
    "fp24": Precision("fp24", 8, 15, doc="24-bit float: fp32's exponent, 16-bit significand"),
    "fp20": Precision("fp20", 6, 13, doc="20-bit float: 6-bit exponent, 14-bit significand"),
    "fp16": Precision("fp16", 5, 10, doc="binary16 layout: 5-bit exponent, 11-bit significand"),
}


@dataclass(frozen=True)
class Board:
    """A target the design is built for: a real board or the default simulated board."""

    name: str
    clock_hz: int
    baud: int
    node_cap: int          # node records the node memory holds
    tri_cap: int           # triangle records the triangle memory holds
    precision: str = "fp32"
    ray_queue: int = 32
    hit_queue: int = 32
    stack_depth: int = 32
    doc: str = ""

    @property
    def clks_per_bit(self) -> int:
        return self.clock_hz // self.baud

    def rtl_params(self, precision: str | None = None) -> dict:
        """Parameters of ``rtunit_top`` for this board (and precision)."""
        p = PRECISIONS[precision or self.precision]
        return {
            "CLKS_PER_BIT": self.clks_per_bit,
            "CLOCK_HZ": self.clock_hz,
            "BAUD": self.baud,
            "EXP_W": p.exp_w,
            "MAN_W": p.man_w,
            "NODE_CAP": self.node_cap,
            "TRI_CAP": self.tri_cap,
            "RAY_QUEUE": self.ray_queue,
            "HIT_QUEUE": self.hit_queue,
            "STACK_DEPTH": self.stack_depth,
            "NAME": p.device_name,
        }


BOARDS: dict[str, Board] = {
    "sim": Board("sim", clock_hz=12_000_000, baud=3_000_000, node_cap=131072, tri_cap=131072,
                 doc="default simulated board: iCEBreaker clocking, 128 Ki node and triangle "
                     "records of scene memory"),
}


def precision(name: str) -> Precision:
    """Look up a precision by name (one-line ValueError listing the names)."""
    try:
        return PRECISIONS[name]
    except KeyError:
        raise ValueError(f"unknown precision {name!r}; choose from {', '.join(PRECISIONS)}") from None


def board(name: str) -> Board:
    """Look up a board by name (one-line ValueError listing the names)."""
    try:
        return BOARDS[name]
    except KeyError:
        raise ValueError(f"unknown board {name!r}; choose from {', '.join(BOARDS)}") from None

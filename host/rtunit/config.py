"""Named configurations: arithmetic precisions and boards.

One name selects the same thing everywhere: the RTL parameters a board top or the simulator is
built with, the golden model's float format, and what ``rtunit sim --board NAME`` models.

``PRECISIONS`` maps a ``--precision`` name to its float format; ``BOARDS`` maps a ``--board``
name to its clock, baud rate, memory capacity, queue depths and default configuration:
watertight fp32 on the simulated board and every ULX3S (no holes through shared edges and
vertices, docs/numerics.md; q16 node boxes where the scene is in SDRAM), Moller-Trumbore fp16 on the iCEBreaker (fp20 needs 5,303 of the
UP5K's 5,280 logic cells with the hardened link and ray checks; watertight does not fit).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from . import protocol as _protocol
from .model.softfloat import FloatFormat


@dataclass(frozen=True)
class Precision:
    """An arithmetic configuration (float format + intersector)."""

    name: str
    exp_w: int
    man_w: int
    intersector: str = "mt"
    doc: str = ""
    quantized: bool = False    # node boxes as q16 grid indices (rtunit.model.quant; RTL QBOX=1)

    @property
    def fmt(self) -> FloatFormat:
        return FloatFormat(self.exp_w, self.man_w)

    @property
    def device_name(self) -> str:
        """The name the device reports in INFO (e.g. ``fp32-mt``, ``fp20-watertight``)."""
        return f"{self.name}-{self.intersector}"

    @property
    def intersector_id(self) -> int:
        """The RTL ``INTERSECTOR`` parameter / INFO ``intersector`` code of this configuration."""
        return INTERSECTORS[self.intersector]

    def with_intersector(self, intersector: str | None) -> "Precision":
        """The same float format with another intersector (``None`` keeps this one)."""
        if intersector is None or intersector == self.intersector:
            return self
        if intersector not in INTERSECTORS:
            raise ValueError(f"unknown intersector {intersector!r}; choose from "
                             f"{', '.join(INTERSECTORS)}")
        return replace(self, intersector=intersector)


INTERSECTORS: dict[str, int] = dict(_protocol.INTERSECTOR)
"""Ray/triangle intersectors by name, with their ``INTERSECTOR`` code (fw/protocol.toml
``[intersector]``): ``mt`` = Moller-Trumbore on (p0, e1, e2, n) records (rtl/core/rt_tri.v),
``watertight`` = Woop/Benthin/Wald watertight test on (p0, p1, p2, n) records (rtl/core/rt_tri_wt.v)."""


PRECISIONS: dict[str, Precision] = {
    "fp32": Precision("fp32", 8, 23, doc="IEEE binary32 (DAZ/FTZ, round to nearest even)"),
    "fp24": Precision("fp24", 8, 15, doc="24-bit float: fp32's exponent, 16-bit significand"),
    "fp20": Precision("fp20", 6, 13, doc="20-bit float: 6-bit exponent, 14-bit significand"),
    "fp16": Precision("fp16", 5, 10, doc="binary16 layout: 5-bit exponent, 11-bit significand"),
    "q16": Precision("q16", 8, 23, quantized=True,
                     doc="fp32 arithmetic, BVH boxes as 16-bit grid indices on a per-axis "
                         "power-of-two scene grid, rounded outward (8-word node records)"),
}


@dataclass(frozen=True)
class Board:
    """A target the design is built for: a real board or the default simulated board."""

    name: str
    clock_hz: int
    baud: int
    node_cap: int          # node records the node memory holds
    tri_cap: int           # triangle records the triangle memory holds
    precision: str = "fp32-watertight"   # config.precision name, intersector included
    ray_queue: int = 32
    ray_fifo: int = 1      # 0: no ray queue, outstanding rays wait in the RX FIFO (saves EBR)
    tri_rf: int = 0        # 1: rt_tri's register file in block RAM (saves LUTs, +1 cycle/op)
    hit_queue: int = 32
    stack_depth: int = 32
    memcrc: int = 1        # 0: no MEMCRC command (saves ~130 LCs; the host skips the check)
    core: str = "seq"      # "seq": rt_core, one ray at a time; "mt": rt_core_mt (RTL CORE=1)
    n_ctx: int = 32        # rt_core_mt ray contexts
    box_fold: int = 1      # rt_core_mt BOX_FOLD / TRI_FOLD: its box / triangle unit on
    tri_fold: int = 1      # ceil(lanes / FOLD) operators per layer, a test per FOLD cycles
    add_stages: int = 2    # fp_add / fp_mul pipeline stages of the core (rtunit_top
    mul_stages: int = 2    # ADD_STAGES / MUL_STAGES; passed only when not the default 2)
    doc: str = ""
    # scene memory: 0 block RAM (iCE40 SPRAM: ``icebreaker``); 2 the ULX3S's SDRAM behind
    # record caches (rtl/mem/rt_scene_sdram.v, docs/sdram.md) with these sizes in records
    mem_style: int = 0
    cache_lines: tuple[int, int] = (512, 512)    # node, triangle cache lines
    cache_pin: tuple[int, int] = (256, 0)        # pinned node, triangle records
    # SDRAM split (mem_style 2; 0 = from node_cap): words of the node memory, its records at a
    # power-of-two stride (a header stride first for q16); vtx_cap > 0 stores triangles
    # indexed (fw/protocol.toml [ilayout]; watertight only): tri_cap 2-word index records and
    # vtx_cap vertices behind a vertex cache of vtx_lines lines (rtl/mem/rt_tri_gather.v)
    sd_node_words: int = 0
    vtx_cap: int = 0
    vtx_lines: int = 512
    # the frame unit (rtl/core/rt_frame.v, docs/frame.md; RTL FRAME_UNIT / FRAME_PATHS):
    # FRAME, LINE, FSTATS; either core, scene in block RAM (mem_style 0) only so far
    frame_unit: int = 0
    frame_paths: int = 4

    @property
    def sim_top(self) -> str:
        """The Verilated top that models this board: rtunit_top, or with the SDRAM model
        under it (sim/rtunit_sdram_sim.v) for an SDRAM board."""
        return "rtunit_sdram_sim" if self.mem_style == 2 else "rtunit_top"

    def node_records(self, precision: str | None = None) -> int:
        """Node records the node memory holds in ``precision``'s layout (INFO's node_capacity):
        ``node_cap`` 14-word records, or as many 8-word quantized ones after the header."""
        p = _lookup_precision(precision or self.precision)
        if self.sd_node_words:
            rec = _protocol.QNODE_WORDS if p.quantized else NODE_WORDS
            stride = 1 << (rec - 1).bit_length()         # rt_rec_cache's power-of-two stride
            return self.sd_node_words // stride - (1 if p.quantized else 0)
        if not p.quantized:
            return self.node_cap
        return (self.node_cap * NODE_WORDS - _protocol.QHEADER_WORDS) // _protocol.QNODE_WORDS

    def tri_layout(self, precision: str | None = None) -> str:
        """The triangle memory's layout in ``precision`` (INFO ``tri_layout`` by name):
        ``indexed`` (index records plus a vertex memory of ``vtx_cap`` vertices) on a board
        with a vertex memory running the watertight test, else ``records``."""
        p = _lookup_precision(precision or self.precision)
        return "indexed" if self.vtx_cap and p.intersector == "watertight" else "records"

    def tri_records(self, precision: str | None = None) -> int:
        """Triangles the board holds in ``precision`` (INFO's tri_capacity): ``tri_cap``, but
        for Moller-Trumbore on an indexed board, whose whole records (at a 16-word stride)
        take the SDRAM after the node memory."""
        if self.vtx_cap and self.tri_layout(precision) == "records":
            return (SDRAM_WORDS - self.sd_node_words) // (1 << (TRI_WORDS - 1).bit_length())
        return self.tri_cap

    def vtx_records(self, precision: str | None = None) -> int:
        """Vertices the vertex memory holds in ``precision`` (INFO's vtx_capacity; 0: none)."""
        return self.vtx_cap if self.tri_layout(precision) == "indexed" else 0

    def step_budget(self, precision: str | None = None) -> int:
        """Node records one ray may visit before it ends with the BUDGET flag (rt_core
        STEP_BUDGET, which rtunit_top sets from the node capacity): a well-formed BVH visits
        each record at most once, so only a malformed (cyclic) scene reaches it."""
        return min(self.node_records(precision), 0xFFFF)

    def core_for(self, precision: str | None = None) -> str:
        """The core this board runs ``precision`` on: its ``core`` (rt_core_mt runs both
        intersectors: rt_tri_wt_pipe or rt_tri_pipe)."""
        _lookup_precision(precision or self.precision)      # an unknown name is an error
        return self.core

    def fold_params(self) -> dict:
        """rt_core_mt's BOX_FOLD / TRI_FOLD for this board, each only when folded (> 1)."""
        return {k: v for k, v in (("BOX_FOLD", self.box_fold), ("TRI_FOLD", self.tri_fold))
                if v != 1}

    @property
    def clks_per_bit(self) -> int:
        return self.clock_hz // self.baud

    def rtl_params(self, precision: str | None = None) -> dict:
        """Parameters of ``rtunit_top`` for this board (and precision)."""
        p = _lookup_precision(precision or self.precision)
        return {
            "CLKS_PER_BIT": self.clks_per_bit,
            "CLOCK_HZ": self.clock_hz,
            "BAUD": self.baud,
            "EXP_W": p.exp_w,
            "MAN_W": p.man_w,
            "INTERSECTOR": p.intersector_id,
            "QBOX": int(p.quantized),
            "NODE_CAP": self.node_cap,
            "TRI_CAP": self.tri_records(p.device_name),
            "RAY_QUEUE": self.ray_queue,
            "RAY_FIFO": self.ray_fifo,
            "TRI_RF": self.tri_rf,
            "HIT_QUEUE": self.hit_queue,
            "STACK_DEPTH": self.stack_depth,
            "NAME": p.device_name,
            # rtunit_top's MEMCRC defaults to 1; only a board without it passes the parameter
            **({"MEMCRC": self.memcrc} if self.memcrc != 1 else {}),
            # CORE defaults to 0 (rt_core); only an rt_core_mt build passes it
            **({"CORE": 1, "N_CTX": self.n_ctx, **self.fold_params()}
               if self.core_for(p.device_name) == "mt" else {}),
            **({"ADD_STAGES": self.add_stages} if self.add_stages != 2 else {}),
            **({"MUL_STAGES": self.mul_stages} if self.mul_stages != 2 else {}),
            **({"MEM_STYLE": 2, "SD_NODE_LINES": self.cache_lines[0],
                "SD_TRI_LINES": self.cache_lines[1], "SD_NODE_PIN": self.cache_pin[0],
                "SD_TRI_PIN": self.cache_pin[1]} if self.mem_style == 2 else {}),
            **({"SD_NODE_WORDS": self.sd_node_words} if self.sd_node_words else {}),
            **({"VTX_CAP": self.vtx_cap, "SD_VTX_LINES": self.vtx_lines}
               if self.vtx_records(p.device_name) else {}),
            **({"FRAME_UNIT": 1, "FRAME_PATHS": self.frame_paths} if self.frame_unit else {}),
        }


def _ecp5_caps(ebr: int, reserved: int = 8) -> dict:
    """Node / triangle capacity of an ECP5 whose EBR (512 x 32-bit words per DP16KD) holds
    the scene: ``reserved`` blocks stay for the front end (byte FIFO, frame buffer) and the
    core (stack, register file) - 6 at fp32 - plus spare; the
    rest is split ~27 % nodes / 73 % triangles (a BVH of up to 4 triangles per leaf needs
    about one node record per three triangles)."""
    blocks = ebr - reserved
    nb = round(blocks * 0.27)
    return {"node_cap": nb * 512 // NODE_WORDS, "tri_cap": (blocks - nb) * 512 // TRI_WORDS}


NODE_WORDS, TRI_WORDS = _protocol.NODE_WORDS, _protocol.TRI_WORDS   # words per record

SDRAM_WORDS = 32 * 2**20 // 4
"""32-bit words of the ULX3S's 32 MB SDRAM."""

_SDRAM_SPLIT = (3 * 2**20, 2 * 2**20, 3 * 2**20)
"""Words of the 32 MB SDRAM (8 Mi) for the node, triangle and vertex memories of the indexed
layout (rtl/mem/rt_scene_sdram.v; rt_rec_cache pads records to a power-of-two stride)."""

_SDRAM_CAPS = {"sd_node_words": _SDRAM_SPLIT[0],
               "node_cap": _SDRAM_SPLIT[0] // 16,                 # 14-word records, stride 16
               "tri_cap": _SDRAM_SPLIT[1] // _protocol.TRI_IWORDS,
               "vtx_cap": _SDRAM_SPLIT[2] // (1 << (_protocol.VTX_WORDS - 1).bit_length())}
"""The SDRAM board's capacities: 196,608 fp32 node records (393,215 q16 ones after the header
stride), 1,048,576 triangles as 2-word index records, 786,432 vertices at a 4-word stride."""

def _ulx3s_sdram(die: int, lines: int, pin: int) -> "Board":
    """The ULX3S-``die``F with the scene in SDRAM: node, index-record and vertex caches of
    ``lines`` records each, ``pin`` node records pinned."""
    return Board(f"ulx3s-{die}f", clock_hz=30_000_000, baud=3_000_000, **_SDRAM_CAPS,
                 precision="q16-watertight", mem_style=2, cache_lines=(lines, lines),
                 cache_pin=(pin, 0), vtx_lines=lines,
                 doc=f"ULX3S with LFE5U-{die}F: scene in SDRAM, indexed triangles, caches of "
                     f"{lines} node / {lines} index-record / {lines} vertex records, {pin} "
                     f"nodes pinned")


def _ebr_name(die: int, sdram: bool) -> str:
    """The name of the ULX3S-``die``F's block-RAM build: ``ulx3s-NNf-ebr`` beside an SDRAM
    build, else the plain name."""
    return f"ulx3s-{die}f" + ("-ebr" if sdram else "")


_SDRAM_DIES = ((25, 512, 256), (45, 1024, 512), (85, 1024, 512))
"""ULX3S dies whose plain name is the SDRAM build: (die, cache lines, pinned nodes)."""

_EBR_DIES = ((12, 32, False), (25, 56, True), (45, 108, True))
"""ULX3S dies with a block-RAM build of the rt_core: (die, DP16KD, has an SDRAM build). The
12F keeps block RAM as its default: the SDRAM build takes 19,507 TRELLIS_COMB on the 25F
(nextpnr, 512-line caches; docs/boards.md), well over the 12F's 12,288 LUT4; the 85F's block-RAM build is the many-rays one below."""


BOARDS: dict[str, Board] = {
    "sim": Board("sim", clock_hz=12_000_000, baud=3_000_000, node_cap=131072, tri_cap=131072,
                 frame_unit=1,
                 doc="default simulated board: iCEBreaker clocking, 128 Ki node and triangle "
                     "records of scene memory"),
    # iCE40 UP5K: one SPRAM pair (16384 x 32 bits) per scene memory; fp16, the widest format
    # that fit when last tried (fp20 needed 5,303 of 5,280 logic cells, before rt_tri's
    # in-order issue), short queues, no ray queue; the 12 MHz oscillator through the PLL to
    # 15 MHz = 5 clocks per bit at 3 Mbaud (Fmax 17.07 MHz in docs/boards.md; 18 MHz, the
    # next multiple of 3 MHz, does not close)
    "icebreaker": Board("icebreaker", clock_hz=15_000_000, baud=3_000_000,
                        node_cap=16384 // NODE_WORDS, tri_cap=16384 // TRI_WORDS,
                        precision="fp16", ray_queue=8, ray_fifo=0, tri_rf=1, hit_queue=8,
                        memcrc=0, doc="iCEBreaker (iCE40UP5K): 15 MHz (PLL), scene in SPRAM"),
    # ECP5 on the ULX3S: 25 MHz oscillator -> PLL 30 MHz = 10 clocks per bit at 3 Mbaud
    # (fp32 closes ~35 MHz: the 2-stage fp_add of rt_box limits; see docs/boards.md). A
    # ULX3S name with an SDRAM build (_SDRAM_DIES) keeps the scene in the 32 MB SDRAM behind
    # caches (rt_core on rt_rec_words + rt_scene_sdram), triangles indexed (rt_tri_gather),
    # so a 1 M-triangle mesh fits; NAME-ebr, or the plain name of a die whose SDRAM build
    # does not fit (_EBR_DIES), keeps the scene in block RAM (_ecp5_caps)
    **{f"ulx3s-{die}f": _ulx3s_sdram(die, lines, pin) for die, lines, pin in _SDRAM_DIES},
    **{_ebr_name(die, sdram):
       Board(_ebr_name(die, sdram), clock_hz=30_000_000, baud=3_000_000, **_ecp5_caps(ebr),
             doc=f"ULX3S with LFE5U-{die}F: scene in {ebr} EBR")
       for die, ebr, sdram in _EBR_DIES},
    # ... or all in block RAM with the many-rays core (rt_core_mt on rt_rec_bram): every
    # 32-bit bank of a record memory rounds up to whole DP16KD (512 words), and the 32
    # contexts' stacks take 4, so the capacities are 4 and 10 blocks per bank: 2,048 nodes
    # (56 DP16KD), 5,120 triangles (130 DP16KD). The triangle unit is folded by 3 (a test
    # per 3 cycles on 8 adders and 7 multipliers, not 22 and 21): unfolded it is busy a
    # fifth (primary) to a third (random) of the cycles on bunny-class scenes, and the
    # unfolded build did not route; folded by 2 it routed at 30.8 MHz (commit c3aaa33), by 3
    # at 36.2 MHz (docs/boards.md; what was tried toward 40 MHz: docs/architecture.md)
    "ulx3s-85f-ebr": Board("ulx3s-85f-ebr", clock_hz=30_000_000, baud=3_000_000,
                           node_cap=2048, tri_cap=5120, core="mt", tri_fold=3,
                           doc="ULX3S with LFE5U-85F: scene in 208 EBR, many-rays core "
                               "(rt_core_mt)"),
}

ULX3S_85F_FRAME = replace(
    BOARDS["ulx3s-85f-ebr"], tri_cap=4608, frame_unit=1, frame_paths=16,
    doc="ULX3S with LFE5U-85F: many-rays core (rt_core_mt) and the frame unit, 16 paths")
"""The ULX3S-85F many-rays build with the frame unit (issue 24; rtunit.open(board=...) takes
it, the simulator builds it): the unit takes ~25 DP16KD with 16 path contexts (line buffer 6,
material table 4, triangle material indices 3, sRGB 1, lights 1, rt_shade's program 2 and
register file 8), so the triangle banks keep 9 blocks (4,608 triangles). Not yet
``ulx3s-85f-ebr``'s own configuration: it fits the LFE5U-85F (59,750 TRELLIS_COMB, 106
MULT18X18D, 203 DP16KD) but nextpnr estimated 20.9 MHz after placement against the 30 MHz
clock, 27.8 MHz with rt_raygen's hash in three steps (docs/frame.md "Timing on the
ULX3S-85F"; ``make bitstream BOARD=ulx3s-85f-frame`` builds it); the board keeps its tracing
build until the unit closes timing."""

FRAME_BUILDS: dict[str, Board] = {"ulx3s-85f-frame": ULX3S_85F_FRAME}
"""Builds with the frame unit that are not yet a board's own configuration, by the names
``python -m rtunit.measure.frame --board`` and ``make bench`` know them by."""



def precision(name: str, intersector: str | None = None) -> Precision:
    """Look up a precision by name (one-line ValueError listing the names).

    ``name`` is a ``PRECISIONS`` key (MT intersector unless ``intersector`` says otherwise) or
    a device name ``<precision>-<intersector>`` such as ``fp20-watertight``; an explicit
    ``intersector`` overrides the one in the name.
    """
    base, _, isect = name.partition("-")
    try:
        p = PRECISIONS[base]
    except KeyError:
        raise ValueError(f"unknown precision {name!r}; choose from {', '.join(PRECISIONS)}") from None
    if isect and isect not in INTERSECTORS:
        raise ValueError(f"unknown intersector {isect!r} in {name!r}; choose from "
                         f"{', '.join(INTERSECTORS)}")
    return p.with_intersector(intersector or isect or None)


_lookup_precision = precision


def board(name: str) -> Board:
    """Look up a board by name: a :data:`BOARDS` name, or a :data:`FRAME_BUILDS` name (a
    board's build with the frame unit that is not yet its own configuration); one-line
    ValueError listing the names."""
    found = BOARDS.get(name) or FRAME_BUILDS.get(name)
    if found is None:
        raise ValueError(f"unknown board {name!r}; choose from "
                         f"{', '.join(board_names())}") from None
    return found


def board_names() -> list[str]:
    """Every name :func:`board` takes: :data:`BOARDS`, then :data:`FRAME_BUILDS`."""
    return [*BOARDS, *FRAME_BUILDS]


def link_rays_per_second(board: Board) -> float:
    """Rays/s the UART carries at ``board.baud`` (8N1: 10 bits a byte), full duplex.

    Each direction is counted separately and the slower wins: a RAYS frame carries at most
    min(RAYS_PER_FRAME, RAY_QUEUE) 37-byte rays plus header and CRC; a HITS frame at most
    HITS_PER_FRAME 25-byte hits plus header and CRC.
    """
    ray_b, hit_b = _protocol.RAY_DTYPE.itemsize, _protocol.HIT_DTYPE.itemsize
    over = _protocol.HEADER_BYTES + _protocol.CRC_BYTES
    per_up = max(1, min(_protocol.RAYS_PER_FRAME, board.ray_queue))
    per_down = max(1, min(_protocol.HITS_PER_FRAME, board.hit_queue))
    up = ray_b + over / per_up
    down = hit_b + over / per_down
    return board.baud / 10 / max(up, down)

"""Wire protocol and scene-memory layout, loaded from the single source ``fw/protocol.toml``.

The same file generates the Verilog header the RTL includes (``python -m rtunit.protocol
verilog OUT.vh``), so host and device cannot disagree on a constant.

Exports
-------
SPEC : dict
    The parsed TOML.
CMD, RESP, STATUS, MEM : dict[str, int]
    Command, response, status and memory ids.
RAY_DTYPE, HIT_DTYPE, INFO_DTYPE, STATS_DTYPE : numpy.dtype
    Packed little-endian structured dtypes of the wire records; ``RAY_DTYPE.itemsize`` is the
    ray record size in bytes.
crc32(data) -> int
    The frame CRC (CRC-32/ISO-HDLC, zlib's crc32) of a bytes-like object.
encode_frame(cmd, seq, payload) -> bytes
FrameDecoder
    Incremental decoder: feed bytes, get (cmd, seq, payload, crc_ok) tuples.
"""

from __future__ import annotations

import sys
import zlib
from pathlib import Path

import numpy as np

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore


def _spec_path() -> Path:
    pkg = Path(__file__).resolve().parent     # the rtunit package
    for cand in (pkg / "hw" / "fw" / "protocol.toml", pkg.parent.parent / "fw" / "protocol.toml"):
        if cand.is_file():
            return cand
    raise FileNotFoundError("fw/protocol.toml not found next to the rtunit package")


SPEC: dict = tomllib.loads(_spec_path().read_text())

VERSION: int = SPEC["version"]
FRAME = SPEC["frame"]
SYNC: int = FRAME["sync"]
HEADER_BYTES: int = FRAME["header_bytes"]
CRC_BYTES: int = FRAME["crc_bytes"]
MAX_PAYLOAD: int = FRAME["max_payload"]
CMD: dict = SPEC["cmd"]
RESP: dict = SPEC["resp"]
STATUS: dict = SPEC["status"]
STATUS_NAME: dict = {v: k for k, v in STATUS.items()}
MEM: dict = SPEC["mem"]
LAYOUT: dict = SPEC["layout"]
NODE_WORDS: int = LAYOUT["node_words"]
TRI_WORDS: int = LAYOUT["tri_words"]
META_LEAF: int = 1 << LAYOUT["meta_leaf_bit"]
META_COUNT_LSB: int = LAYOUT["meta_count_lsb"]
META_COUNT_MAX: int = (1 << LAYOUT["meta_count_bits"]) - 1
META_INDEX_MASK: int = (1 << LAYOUT["meta_index_bits"]) - 1
QLAYOUT: dict = SPEC["qlayout"]
QHEADER_WORDS: int = QLAYOUT["qheader_words"]
QNODE_WORDS: int = QLAYOUT["qnode_words"]
Q_BITS: int = QLAYOUT["q_bits"]
RAY_ANY_HIT: int = SPEC["ray_flags"]["ANY_HIT"]
HIT_FLAG: int = SPEC["hit_flags"]["HIT"]
INTERSECTOR: dict = SPEC["intersector"]
TRI_LAYOUT: dict = SPEC["tri_layout"]
ILAYOUT: dict = SPEC["ilayout"]
TRI_IWORDS: int = ILAYOUT["tri_iwords"]
VTX_WORDS: int = ILAYOUT["vtx_words"]
VTX_INDEX_BITS: int = ILAYOUT["vtx_index_bits"]

_NP_TYPES = {"u8": "<u1", "u16": "<u2", "u32": "<u4", "f32": "<u4", "u8x16": ("<u1", (16,))}
_SIZES = {"u8": 1, "u16": 2, "u32": 4, "f32": 4, "u8x16": 16}


def _dtype(fields) -> np.dtype:
    # f32 fields travel as raw 32-bit words: the device format is not necessarily IEEE.
    return np.dtype([(name, _NP_TYPES[typ]) for name, typ in fields])


RAY_DTYPE = _dtype(SPEC["ray"]["fields"])
HIT_DTYPE = _dtype(SPEC["hit"]["fields"])
INFO_DTYPE = _dtype(SPEC["info"]["fields"])
STATS_DTYPE = _dtype(SPEC["stats"]["fields"])
WRITE_HDR_DTYPE = _dtype(SPEC["write"]["fields"])
SCENE_DTYPE = _dtype(SPEC["scene"]["fields"])
MEMCRC_DTYPE = _dtype(SPEC["memcrc"]["fields"])
MEMCRC_ANS_DTYPE = _dtype(SPEC["memcrc_ans"]["fields"])
RAYS_PER_FRAME: int = MAX_PAYLOAD // RAY_DTYPE.itemsize
HITS_PER_FRAME: int = MAX_PAYLOAD // HIT_DTYPE.itemsize

# Frames on the chip (docs/frame.md, docs/protocol.md "Frames on the chip"): commands, answers
# and memories of their own sections, so the sections above stay as the RTL implements them.
FRAME_CMD: dict = SPEC["frame_cmd"]
FRAME_RESP: dict = SPEC["frame_resp"]
FRAME_MEM: dict = SPEC["frame_mem"]
FRAME_CAPS: dict = SPEC["frame_caps"]
FRAME_FLAGS: dict = SPEC["frame_flags"]
LIGHT_KIND: dict = SPEC["light_kind"]
MAT_KIND: dict = SPEC["mat_kind"]
FRAME_REQ_DTYPE = _dtype(SPEC["frame_req"]["fields"])
CAMERA_DTYPE = _dtype(SPEC["camera"]["fields"])
LIGHT_DTYPE = _dtype(SPEC["light"]["fields"])
MATERIAL_DTYPE = _dtype(SPEC["material"]["fields"])
LINE_REQ_DTYPE = _dtype(SPEC["line_req"]["fields"])
LINE_HDR_DTYPE = _dtype(SPEC["line_hdr"]["fields"])
FRAME_STATS_DTYPE = _dtype(SPEC["frame_stats"]["fields"])
LIGHT_WORDS: int = LIGHT_DTYPE.itemsize // 4
MAT_WORDS: int = MATERIAL_DTYPE.itemsize // 4
_FRAME_RECORDS = (("FRAME_REQ", FRAME_REQ_DTYPE), ("CAMERA", CAMERA_DTYPE),
                  ("LIGHT", LIGHT_DTYPE), ("MATERIAL", MATERIAL_DTYPE),
                  ("LINE_REQ", LINE_REQ_DTYPE), ("LINE_HDR", LINE_HDR_DTYPE),
                  ("FRAME_STATS", FRAME_STATS_DTYPE))
if LIGHT_DTYPE.itemsize % 4 or MATERIAL_DTYPE.itemsize % 4:
    raise ValueError("fw/protocol.toml: [light] and [material] must be whole 32-bit words")
if set(FRAME_CMD.values()) & set(CMD.values()) or set(FRAME_RESP.values()) & set(RESP.values()):
    raise ValueError("fw/protocol.toml: a [frame_cmd]/[frame_resp] code is already in use")
if set(FRAME_MEM.values()) & set(MEM.values()):
    raise ValueError("fw/protocol.toml: a [frame_mem] id is already a [mem] id")


def _frame_header_lines() -> list[str]:
    """The Verilog localparams of the frame unit's sections (docs/frame.md)."""
    lines = []
    for group, prefix in ((FRAME_CMD, "CMD"), (FRAME_RESP, "RESP")):
        lines += [f"localparam [7:0] {prefix}_{k} = 8'h{v:02X};" for k, v in group.items()]
    lines += [f"localparam [7:0] MEM_{k} = 8'd{v};" for k, v in FRAME_MEM.items()]
    lines += [f"localparam integer FRAME_{k.upper()} = {v};" for k, v in FRAME_CAPS.items()]
    lines += [f"localparam [7:0] FRAME_FLAG_{k} = 8'h{v:02X};" for k, v in FRAME_FLAGS.items()]
    lines += [f"localparam [7:0] LIGHT_{k.upper()} = 8'd{v};" for k, v in LIGHT_KIND.items()]
    lines += [f"localparam [7:0] MAT_{k.upper()} = 8'd{v};" for k, v in MAT_KIND.items()]
    for rec, dt in _FRAME_RECORDS:
        lines.append(f"localparam integer {rec}_BYTES = {dt.itemsize};")
        lines += [f"localparam integer {rec}_OFF_{n.upper()} = {dt.fields[n][1]};"
                  for n in dt.names]
    lines.append(f"localparam integer LIGHT_WORDS = {LIGHT_WORDS};")
    lines.append(f"localparam integer MAT_WORDS = {MAT_WORDS};")
    return lines


# The frame CRC, as fw/protocol.toml defines it: CRC-32/ISO-HDLC (reflected poly 0xEDB88320,
# init and final xor 0xFFFFFFFF), which is zlib.crc32. zlib continues a CRC from a previous
# *final* value, so crc32(b, crc32(a)) == crc32(a + b).
if (FRAME["crc_bytes"], FRAME["crc_poly"], FRAME["crc_init"], FRAME["crc_xorout"]) != \
        (4, 0xEDB88320, 0xFFFFFFFF, 0xFFFFFFFF):
    raise ValueError("fw/protocol.toml [frame] crc_*: zlib.crc32 computes only CRC-32/ISO-HDLC "
                     "(crc_bytes 4, poly 0xEDB88320, init and xorout 0xFFFFFFFF)")
CRC_POLY: int = FRAME["crc_poly"]
CRC_INIT: int = FRAME["crc_init"]
CRC_XOROUT: int = FRAME["crc_xorout"]


def crc32(data: bytes, crc: int = 0) -> int:
    """The frame CRC: CRC-32/ISO-HDLC (zlib.crc32) of ``data``.

    Parameters
    ----------
    data : bytes-like
    crc : int, optional
        The CRC of the bytes before ``data`` (its final value), to continue from; 0 starts.

    Returns
    -------
    int
        The 32-bit CRC; the check value of ``b"123456789"`` is 0xCBF43926.
    """
    return zlib.crc32(bytes(data), crc) & 0xFFFFFFFF


def encode_frame(cmd: int, seq: int, payload: bytes = b"") -> bytes:
    """Build one frame: sync, cmd, seq, len (u16 LE), payload, CRC-32 (u32 LE)."""
    payload = bytes(payload)
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes exceeds max {MAX_PAYLOAD}")
    body = bytes([cmd & 0xFF, seq & 0xFF, len(payload) & 0xFF, len(payload) >> 8]) + payload
    return bytes([SYNC]) + body + crc32(body).to_bytes(CRC_BYTES, "little")


class FrameDecoder:
    """Incremental frame decoder (the host's mirror of the device's frame parser).

    Bytes before a sync byte are skipped and counted in ``skipped``. A candidate frame whose
    LEN exceeds MAX_PAYLOAD, or whose CRC does not match, is given up and the bytes after its
    sync byte are scanned again: a frame that starts inside a damaged one (a lost byte makes
    a frame swallow the next frame's first bytes) is still found. A damaged candidate is
    reported as ``(cmd, seq, payload, False)``. ``flush()`` gives up on an incomplete
    candidate (the line went quiet: its missing bytes are not coming) the same way.
    """

    def __init__(self) -> None:
        self.buf = bytearray()
        self.skipped = 0

    def pending(self) -> bool:
        """True if bytes of an incomplete candidate frame are buffered."""
        return bool(self.buf)

    def feed(self, data: bytes = b"") -> list[tuple[int, int, bytes, bool]]:
        """Add bytes; return the complete frames as (cmd, seq, payload, crc_ok)."""
        self.buf += data
        out = []
        sync = bytes([SYNC])
        while True:
            i = self.buf.find(sync)
            if i < 0:
                self.skipped += len(self.buf)
                self.buf.clear()
                break
            if i:
                self.skipped += i
                del self.buf[:i]
            if len(self.buf) < HEADER_BYTES:
                break
            n = self.buf[3] | (self.buf[4] << 8)
            if n > MAX_PAYLOAD:
                self.skipped += 1
                del self.buf[:1]
                continue
            total = HEADER_BYTES + n + CRC_BYTES
            if len(self.buf) < total:
                break
            body = bytes(self.buf[1:HEADER_BYTES + n])
            got = int.from_bytes(self.buf[total - CRC_BYTES:total], "little")
            ok = crc32(body) == got
            out.append((body[0], body[1], body[4:], ok))
            # a good frame is consumed; a bad one only loses its sync byte (rescan the rest)
            del self.buf[:total if ok else 1]
            if not ok:
                self.skipped += 1
        return out

    def flush(self) -> list[tuple[int, int, bytes, bool]]:
        """Give up on incomplete candidates: rescan the buffered bytes after each one's sync.

        Returns the complete frames found on the way (usually none); afterwards the buffer
        holds nothing that waits for more bytes.
        """
        out = []
        while self.buf:
            if self.buf[0] == SYNC:
                self.skipped += 1
                del self.buf[:1]
            out += self.feed()
        return out


def _verilog_header() -> str:
    lines = [
        "// Generated from fw/protocol.toml by `python -m rtunit.protocol verilog`. Do not edit.",
        "// Included at the top of a file, after `define RT_PROTOCOL_WIDTHS_ONLY, it gives only the",
        "// record-width macros for port lists (RT_<REC>_W = <REC>_BYTES * 8, RT_CRC_W the CRC); included inside a",
        "// module, the macros and the module-scoped localparams (include it in every module).",
        "`ifndef RT_PROTOCOL_WIDTHS",
        "`define RT_PROTOCOL_WIDTHS",
        *(f"`define RT_{rec}_W {dt.itemsize * 8}"
          for rec, dt in (("RAY", RAY_DTYPE), ("HIT", HIT_DTYPE), ("STATS", STATS_DTYPE))),
        f"`define RT_CRC_W {8 * CRC_BYTES}",
        f"`define RT_CRC_POLY {8 * CRC_BYTES}'h{CRC_POLY:08X}",
        "`endif",
        "`ifdef RT_PROTOCOL_WIDTHS_ONLY",
        "`undef RT_PROTOCOL_WIDTHS_ONLY",
        "`else",
        "// verilator lint_off UNUSEDPARAM",
        f"localparam integer PROTO_VERSION = {VERSION};",
        f"localparam [7:0] PROTO_SYNC = 8'h{SYNC:02X};",
        f"localparam integer PROTO_MAX_PAYLOAD = {MAX_PAYLOAD};",
        f"localparam integer PROTO_CRC_BYTES = {CRC_BYTES};",
        f"localparam [{8 * CRC_BYTES - 1}:0] PROTO_CRC_POLY = {8 * CRC_BYTES}'h{CRC_POLY:08X};",
        f"localparam [{8 * CRC_BYTES - 1}:0] PROTO_CRC_INIT = {8 * CRC_BYTES}'h{CRC_INIT:08X};",
        f"localparam [{8 * CRC_BYTES - 1}:0] PROTO_CRC_XOROUT = {8 * CRC_BYTES}'h{CRC_XOROUT:08X};",
    ]
    for group, prefix in ((CMD, "CMD"), (RESP, "RESP")):
        for k, v in group.items():
            lines.append(f"localparam [7:0] {prefix}_{k} = 8'h{v:02X};")
    for k, v in STATUS.items():
        lines.append(f"localparam [7:0] ST_{k} = 8'd{v};")
    for k, v in MEM.items():
        lines.append(f"localparam [7:0] MEM_{k} = 8'd{v};")
    lines.append(f"localparam [7:0] RAY_FLAG_ANY_HIT = 8'h{RAY_ANY_HIT:02X};")
    for k, v in SPEC["hit_flags"].items():
        lines.append(f"localparam [7:0] HIT_FLAG_{k} = 8'h{v:02X};")
    for rec, dt in (("RAY", RAY_DTYPE), ("HIT", HIT_DTYPE), ("INFO", INFO_DTYPE),
                    ("STATS", STATS_DTYPE), ("WRITE_HDR", WRITE_HDR_DTYPE), ("SCENE", SCENE_DTYPE),
                    ("MEMCRC", MEMCRC_DTYPE), ("MEMCRC_ANS", MEMCRC_ANS_DTYPE)):
        lines.append(f"localparam integer {rec}_BYTES = {dt.itemsize};")
        for name in dt.names:
            lines.append(f"localparam integer {rec}_OFF_{name.upper()} = {dt.fields[name][1]};")
    lines.append(f"localparam integer NODE_WORDS = {NODE_WORDS};")
    lines.append(f"localparam integer TRI_WORDS = {TRI_WORDS};")
    lines.append(f"localparam integer META_LEAF_BIT = {LAYOUT['meta_leaf_bit']};")
    lines.append(f"localparam integer META_COUNT_LSB = {META_COUNT_LSB};")
    lines.append(f"localparam integer META_COUNT_BITS = {LAYOUT['meta_count_bits']};")
    lines.append(f"localparam integer META_INDEX_BITS = {LAYOUT['meta_index_bits']};")
    lines.append(f"localparam integer QHEADER_WORDS = {QHEADER_WORDS};")
    lines.append(f"localparam integer QNODE_WORDS = {QNODE_WORDS};")
    lines.append(f"localparam integer Q_BITS = {Q_BITS};")
    for k, v in INTERSECTOR.items():
        lines.append(f"localparam [7:0] ISECT_{k.upper()} = 8'd{v};")
    for k, v in TRI_LAYOUT.items():
        lines.append(f"localparam [7:0] TRI_LAYOUT_{k.upper()} = 8'd{v};")
    lines.append(f"localparam integer TRI_IWORDS = {TRI_IWORDS};")
    lines.append(f"localparam integer VTX_WORDS = {VTX_WORDS};")
    lines.append(f"localparam integer VTX_INDEX_BITS = {VTX_INDEX_BITS};")
    lines += _frame_header_lines()
    lines.append("// verilator lint_on UNUSEDPARAM")
    lines.append("`endif")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m rtunit.protocol verilog OUT.vh``: write the Verilog header."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "verilog":
        print("usage: python -m rtunit.protocol verilog OUT.vh", file=sys.stderr)
        return 2
    import tempfile

    out = Path(argv[1])
    out.parent.mkdir(parents=True, exist_ok=True)
    text = _verilog_header()
    if out.is_file() and out.read_text() == text:
        # unchanged: not rewritten (parallel builds read it); made newer than its sources only
        # when it is older, so make stops regenerating it but the netlists built from it
        # (build/boards/*/synth.json) stay up to date
        if out.stat().st_mtime < max(_spec_path().stat().st_mtime, Path(__file__).stat().st_mtime):
            out.touch()
        return 0
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    with open(fd, "w") as fh:          # a unique name: concurrent writers cannot collide
        fh.write(text)
    Path(tmp).replace(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

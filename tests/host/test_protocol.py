"""protocol.crc32 (zlib.crc32) is the CRC fw/protocol.toml defines; tests/rtl/test_frontend.py
checks the RTL's frame_crc against the same function. Also: the generated Verilog header keeps its
time when unchanged."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rtunit import protocol as P


def crc_from_spec(data: bytes) -> int:
    """Bit-serial CRC straight from the [frame] fields: reflected (LSB first), init, xorout."""
    poly, crc = P.FRAME["crc_poly"], P.FRAME["crc_init"]
    for b in data:
        for k in range(8):
            crc = (crc >> 1) ^ poly if (crc ^ (b >> k)) & 1 else crc >> 1
    return crc ^ P.FRAME["crc_xorout"]


def test_crc32_is_the_spec_crc():
    assert P.crc32(b"123456789") == 0xCBF43926            # CRC-32/ISO-HDLC check value
    rng = np.random.default_rng(3)
    for n in (0, 1, 2, 7, 64, 1000):
        data = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
        assert P.crc32(data) == crc_from_spec(data)
        assert P.crc32(data[n // 2:], P.crc32(data[:n // 2])) == P.crc32(data)   # continues


def _lost_byte_passes(crc, nbytes: int, frames: int, seed: int) -> int:
    """Frames with one byte lost that pass their CRC damaged, as the parser reads them.

    Each of ``frames`` random one-ray RAYS frames (CRC ``crc`` of ``nbytes``) loses, in turn,
    each byte after the sync except the two LEN bytes (those change the length read); the
    next frame's sync byte follows, so the parser reads that as the frame's last CRC byte.
    """
    rng = np.random.default_rng(seed)
    n = P.RAY_DTYPE.itemsize
    passed = 0
    for _ in range(frames):
        body = bytes([P.CMD["RAYS"], int(rng.integers(256)), n, 0]) + rng.bytes(n)
        frame = bytes([P.SYNC]) + body + crc(body).to_bytes(nbytes, "little")
        for i in range(1, len(frame)):
            if i in (3, 4):
                continue
            d = frame[:i] + frame[i + 1:] + bytes([P.SYNC])
            end = P.HEADER_BYTES + n
            passed += (d[1:end] != body and   # (a lost last CRC byte equal to the sync: intact)
                       crc(d[1:end]) == int.from_bytes(d[end:end + nbytes], "little"))
    return passed


def test_crc32_catches_what_crc16_let_through():
    """The hole CRC-16 left (docs/protocol.md): a frame that lost a byte, reading the next
    frame's sync as its last CRC byte, passed once in 2^16 such frames, and a RAYS frame that
    lost a byte ahead of a ray id then delivered a shifted id's wrong result. On 10,000 frames
    x 44 losses CRC-16 lets several through; the frame CRC, CRC-32, none."""
    import binascii

    crc16 = lambda b: binascii.crc_hqx(b, 0xFFFF)    # the protocol-2 frame CRC
    assert _lost_byte_passes(crc16, 2, 10_000, seed=11) >= 1
    assert _lost_byte_passes(P.crc32, P.CRC_BYTES, 10_000, seed=11) == 0


def test_frames_carry_it():
    f = P.encode_frame(P.CMD["INFO"], 5, b"\x01\x02")
    assert P.FrameDecoder().feed(f) == [(P.CMD["INFO"], 5, b"\x01\x02", True)]
    bad = f[:-1] + bytes([f[-1] ^ 1])
    assert P.FrameDecoder().feed(bad)[0][3] is False


def test_verilog_header_is_rewritten_or_touched_only_when_needed(tmp_path):
    """``python -m rtunit.protocol verilog`` runs before every simulator build: an unchanged
    header keeps its time (else every synthesized netlist built from it, build/boards/*,
    would be redone), and one older than its sources is made newer (so make stops
    regenerating it)."""
    out = tmp_path / "rt_protocol.vh"
    assert P.main(["verilog", str(out)]) == 0
    text = out.read_text()
    assert "PROTO_SYNC" in text
    src = max(P._spec_path().stat().st_mtime, Path(P.__file__).stat().st_mtime)
    os.utime(out, (src + 100, src + 100))            # up to date: left alone
    assert P.main(["verilog", str(out)]) == 0
    assert out.stat().st_mtime == src + 100 and out.read_text() == text
    os.utime(out, (src - 100, src - 100))            # older than its sources: touched
    assert P.main(["verilog", str(out)]) == 0
    assert out.stat().st_mtime > src and out.read_text() == text
    out.write_text("stale\n")                        # different: rewritten
    assert P.main(["verilog", str(out)]) == 0
    assert out.read_text() == text


# ------------------------------------------------------------------ frames on the chip


def test_frame_sections_load_with_their_sizes():
    """The frame unit's records (docs/protocol.md "Frames on the chip") as the TOML lists
    them: field order, packed sizes, whole words for the memory tables, codes distinct from
    the existing commands, answers and memories."""
    assert P.FRAME_CMD == {"FRAME": 0x08, "LINE": 0x09, "FSTATS": 0x0A}
    # the direct answers are cmd | 0x80 (LINE frames answer FRAME, as HITS answer RAYS)
    assert P.FRAME_RESP["LINE"] == P.FRAME_CMD["FRAME"] | 0x80
    assert P.FRAME_RESP["LINE_ACK"] == P.FRAME_CMD["LINE"] | 0x80
    assert P.FRAME_RESP["FSTATS"] == P.FRAME_CMD["FSTATS"] | 0x80
    assert not set(P.FRAME_CMD.values()) & set(P.CMD.values())
    assert not set(P.FRAME_RESP.values()) & set(P.RESP.values())
    assert not set(P.FRAME_MEM.values()) & set(P.MEM.values())
    sizes = {"u8": 1, "u16": 2, "u32": 4, "f32": 4}
    for sec, dt in (("frame_req", P.FRAME_REQ_DTYPE), ("camera", P.CAMERA_DTYPE),
                    ("light", P.LIGHT_DTYPE), ("material", P.MATERIAL_DTYPE),
                    ("line_req", P.LINE_REQ_DTYPE), ("line_hdr", P.LINE_HDR_DTYPE),
                    ("frame_stats", P.FRAME_STATS_DTYPE)):
        fields = P.SPEC[sec]["fields"]
        assert list(dt.names) == [n for n, _ in fields]
        assert dt.itemsize == sum(sizes[t] for _, t in fields)
    assert P.CAMERA_DTYPE.itemsize == 12 * 4
    assert P.LIGHT_WORDS * 4 == P.LIGHT_DTYPE.itemsize and P.MAT_WORDS * 4 == P.MATERIAL_DTYPE.itemsize
    # a FRAME (frame_req + camera) and a full RGB888 row of the widest LINE fit a payload
    assert P.FRAME_REQ_DTYPE.itemsize + P.CAMERA_DTYPE.itemsize <= P.MAX_PAYLOAD
    assert P.LINE_HDR_DTYPE.itemsize + 2 * P.FRAME_CAPS["max_width"] > P.MAX_PAYLOAD  # so rows split
    assert set(P.LIGHT_KIND) == {"point", "spot", "directional"}
    assert P.FRAME_FLAGS["JITTER"] & P.FRAME_FLAGS["RGB565"] == 0


def test_frame_records_round_trip_through_bytes():
    rng = np.random.default_rng(7)
    for dt in (P.FRAME_REQ_DTYPE, P.CAMERA_DTYPE, P.LIGHT_DTYPE, P.LINE_HDR_DTYPE):
        rec = np.zeros(3, dt)
        for n in dt.names:
            rec[n] = rng.integers(0, np.iinfo(rec[n].dtype).max, 3, dtype=np.uint64)
        back = np.frombuffer(rec.tobytes(), dt)
        assert back.tobytes() == rec.tobytes() and len(rec.tobytes()) == 3 * dt.itemsize
    rec = np.zeros(1, P.LINE_HDR_DTYPE)
    rec["y"], rec["x0"], rec["n"] = 0x1234, 0x0102, 340
    b = rec.tobytes()
    assert b[1:3] == bytes([0x34, 0x12]) and b[3:5] == bytes([0x02, 0x01])   # little-endian


def test_verilog_header_has_the_frame_constants(tmp_path):
    out = tmp_path / "rt_protocol.vh"
    assert P.main(["verilog", str(out)]) == 0
    text = out.read_text()
    for name, val in (("CMD_FRAME", "8'h08"), ("RESP_LINE", "8'h88"), ("MEM_TMAT", "8'd5"),
                      ("LIGHT_WORDS", str(P.LIGHT_WORDS)), ("MAT_WORDS", str(P.MAT_WORDS)),
                      ("FRAME_REQ_BYTES", str(P.FRAME_REQ_DTYPE.itemsize)),
                      ("FRAME_MAX_SPP", "256"), ("LIGHT_SPOT", "8'd1")):
        assert f" {name} = {val};" in text, name
    off = P.LIGHT_DTYPE.fields["pos_x"][1]
    assert f"localparam integer LIGHT_OFF_POS_X = {off};" in text
    names = [ln.split()[2] if ln.split()[1] == "integer" else ln.split()[2]
             for ln in text.splitlines() if ln.startswith("localparam")]
    assert len(names) == len(set(names)), "a localparam is generated twice"

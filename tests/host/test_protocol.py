"""protocol.crc16 (binascii.crc_hqx) is the CRC fw/protocol.toml defines; tests/rtl/test_frontend.py
checks the RTL's crc16 against the same function. Also: the generated Verilog header keeps its
time when unchanged."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rtunit import protocol as P


def crc_from_spec(data: bytes, crc: int) -> int:
    """Bit-serial CRC straight from the [frame] fields: MSB first, no reflection, no xorout."""
    poly = P.FRAME["crc_poly"]
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ poly if crc & 0x8000 else crc << 1) & 0xFFFF
    return crc


def test_crc16_is_the_spec_crc():
    assert P.crc16(b"123456789") == 0x29B1                # CRC-16/CCITT-FALSE check value
    rng = np.random.default_rng(3)
    for n in (0, 1, 2, 7, 64, 1000):
        data = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
        assert P.crc16(data) == crc_from_spec(data, P.FRAME["crc_init"])
        start = int(rng.integers(0, 1 << 16))
        assert P.crc16(data, start) == crc_from_spec(data, start)
        assert P.crc16(data[n // 2:], P.crc16(data[:n // 2])) == P.crc16(data)   # continues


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

"""rt_ftables: the frame unit's light, material and TMAT tables against a model of the words
written: random writes (every table, to its last word), reads on the light, material (an
index at or beyond n_materials reads material 0) and TMAT (the byte of the record) ports,
MEMCRC read-back, the light kinds' program codes, reads back to back and with gaps."""

from __future__ import annotations

import numpy as np
import pytest

import vsim
from rtunit import protocol as P

SOURCES = ["tests/tb/tb_ftables.v", "rtl/core/rt_ftables.v"]


def word(op: int, a: int = 0, b: int = 0, c: int = 0) -> int:
    return (op << 88) | ((a & 0xFFFFFF) << 64) | ((b & 0xFFFFFFFF) << 32) | (c & 0xFFFFFFFF)


@pytest.mark.parametrize("tri_cap", [30, 1024])
def test_ftables_ports_match_the_written_words(tmp_path, tri_cap):
    rng = np.random.default_rng(tri_cap)
    caps = P.FRAME_CAPS
    size = {1: caps["max_materials"] * P.MAT_WORDS, 2: caps["max_lights"] * P.LIGHT_WORDS,
            3: -(-tri_cap // 4)}
    mem = {t: np.zeros(n, np.uint64) for t, n in size.items()}
    kinds = np.zeros(caps["max_lights"], np.int64)
    code = {P.LIGHT_KIND["point"]: 0, P.LIGHT_KIND["spot"]: 1, P.LIGHT_KIND["directional"]: 2}
    items, want = [], []
    for step in range(3000):
        r = rng.random()
        if r < 0.4 or step < 200:
            t = int(rng.integers(1, 4))
            a = int(rng.integers(0, size[t])) if rng.random() < 0.9 else size[t] - 1
            if t == 2 and a % P.LIGHT_WORDS == 0 and rng.random() < 0.7:
                d = int(rng.choice([0, 1, 2, 3, 7, 1 << 8 | 1]))    # kind words
            else:
                d = int(rng.integers(0, 1 << 32))
            items.append(word(1, t, a, d))
            mem[t][a] = d
            if t == 2 and a % P.LIGHT_WORDS == 0:
                kinds[a // P.LIGHT_WORDS] = code.get(d, 3)
        elif r < 0.55:
            li, w = int(rng.integers(0, caps["max_lights"])), int(rng.integers(0, P.LIGHT_WORDS))
            items.append(word(2, li, w))
            want.append(int(mem[2][li * P.LIGHT_WORDS + w]))
        elif r < 0.7:
            m, w = int(rng.integers(0, 256)), int(rng.integers(0, P.MAT_WORDS))
            nm = int(rng.choice([1, 5, 200, 256, int(rng.integers(1, 257))]))
            items.append(word(3, m, w, nm))
            want.append(int(mem[1][(m if m < nm else 0) * P.MAT_WORDS + w]))
        elif r < 0.82:
            rec = int(rng.integers(0, tri_cap))
            items.append(word(4, rec))
            want.append(int(mem[3][rec // 4] >> (8 * (rec % 4))) & 0xFF)
        elif r < 0.95:
            t = int(rng.integers(1, 4))
            a = int(rng.integers(0, size[t]))
            items.append(word(5, t, a))
            want.append(int(mem[t][a]))
        else:
            items.append(word(6))
            want.append(sum(int(k) << (2 * i) for i, k in enumerate(kinds)))
    binary = vsim.build("tb_ftables", "tb_ftables", SOURCES, params={"TRI_CAP": tri_cap})
    vsim.write_hex(tmp_path / "in.hex", items, 96)
    for gap, seed in ((0, 1), (50, 2)):
        out = tmp_path / f"out{gap}.hex"
        vsim.run(binary, {"in": tmp_path / "in.hex", "out": out, "n": len(items), "gap": gap,
                          "seed": seed})
        assert vsim.read_hex(out) == want

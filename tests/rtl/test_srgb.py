"""rt_srgb: the frame unit's sRGB table, bit for bit rtunit.model.srgb.lookup.

Every value FINISH can leave (random patterns in [+0, 1], every table bucket's edges, the
binade below the table, zeros, subnormals, 1) and the patterns it cannot (negatives, above 1,
infinities, NaNs), in fp32, fp24, fp20 and fp16, through the ROM with input gaps and output
stalls; the codes must come out in order with their tags.
"""

from __future__ import annotations

import numpy as np
import pytest

import vsim
from rtunit.model import srgb
from rtunit.model.softfloat import FloatFormat

SOURCES = ["tests/tb/tb_srgb.v", "rtl/core/rt_srgb.v"]
FORMATS = {"fp32": (8, 23), "fp24": (8, 15), "fp20": (6, 13), "fp16": (5, 10)}


def values(fmt: FloatFormat, rng: np.random.Generator) -> np.ndarray:
    one = fmt.one
    m = (1 << fmt.man_w) - 1
    out = [rng.integers(0, one + 1, 3000, dtype=np.int64)]           # [+0, 1]
    # both ends of every bucket of the table and of the binades around it
    lo_e = fmt.bias - srgb.SRGB_BINADES - 2
    for e in range(max(lo_e, 0), fmt.bias + 2):
        for f in range(1 << srgb.SRGB_FRAC):
            base = (e << fmt.man_w) | (f << (fmt.man_w - srgb.SRGB_FRAC))
            out.append(np.array([base, base | ((1 << (fmt.man_w - srgb.SRGB_FRAC)) - 1)]))
    sign = 1 << (fmt.width - 1)
    inf = ((1 << fmt.exp_w) - 1) << fmt.man_w
    out.append(np.array([0, 1, m, sign, sign | one, one, one + 1, inf, inf | 1, sign | inf,
                         (1 << fmt.width) - 1]))
    out.append(rng.integers(0, 1 << fmt.width, 500, dtype=np.int64))  # any pattern
    return np.concatenate(out).astype(np.int64)


@pytest.mark.parametrize("name", list(FORMATS))
def test_srgb_table_matches_the_model(tmp_path, name):
    exp_w, man_w = FORMATS[name]
    fmt = FloatFormat(exp_w, man_w)
    vsim.GEN.mkdir(parents=True, exist_ok=True)
    srgb.main(["--vh", str(vsim.GEN / "rt_srgb_rom.vh")])
    binary = vsim.build("tb_srgb", "tb_srgb", SOURCES, params={"EXP_W": exp_w, "MAN_W": man_w})
    rng = np.random.default_rng(exp_w * 100 + man_w)
    v = values(fmt, rng)
    assert len(v) < 1 << 16
    want = srgb.lookup(v, fmt)
    assert len(set(want.tolist())) > 200               # the values cover the table
    vsim.write_hex(tmp_path / "in.hex", v, fmt.width)
    for gap, stall, seed in ((0, 0, 1), (40, 50, 2)):
        out = tmp_path / f"out{gap}.txt"
        vsim.run(binary, {"in": tmp_path / "in.hex", "out": out, "n": len(v), "gap": gap,
                          "stall": stall, "seed": seed})
        rows = [ln.split() for ln in out.read_text().split("\n") if ln.strip()]
        tags = np.array([int(t, 16) for t, _ in rows])
        codes = np.array([int(c, 16) for _, c in rows], dtype=np.uint8)
        np.testing.assert_array_equal(tags, np.arange(len(v)) & 0xFFFF)
        np.testing.assert_array_equal(codes, want)

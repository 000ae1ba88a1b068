"""rt_rec_words (rtl/mem/rt_rec_words.v): rt_core's word port onto a record port.

tests/tb/tb_rec_words.v offers word requests as rt_core issues them (runs of a record's words,
header words of a q16 node memory, random single words, repeats) with random gaps to the
adapter, whose record requests go to a model memory that stalls them at random and answers
after 1..12 cycles. The reference is the packed word memory: every word response must be the
word at its address, in request order, one per request; a run of one record's words costs one
record request; after a bank switch with inval_i (a new scene) no word of the kept record of
the old scene may come back.
"""

from __future__ import annotations

import numpy as np
import pytest

import vsim

SOURCES = ["tests/tb/tb_rec_words.v", "rtl/mem/rt_rec_words.v", "rtl/mem/rt_rec_div.v"]
NREC = 64


@pytest.mark.parametrize("rec_words,hdr", [(14, 0), (8, 3)])
def test_words(tmp_path, rec_words, hdr):
    binary = vsim.build("rec_words", "tb_rec_words", SOURCES,
                        params={"REC_WORDS": rec_words, "HDR_WORDS": hdr, "NREC": NREC})
    rng = np.random.default_rng(rec_words)
    rec_w = 32 * rec_words
    recs = rng.integers(0, 1 << 32, (2 * NREC + 2, rec_words), dtype=np.uint64)
    words = [np.concatenate([recs[2 * NREC + b, :hdr], recs[b * NREC:(b + 1) * NREC].ravel()])
             for b in (0, 1)]
    items, expect, runs = [], [], 0
    bank = 0
    for step in range(400):
        r = rng.random()
        if r < 0.03:
            items.append((0, 1, 0))
            bank ^= 1
            continue
        if r < 0.6:                            # a record's words in a run, as rt_core reads
            i = int(rng.integers(0, NREC))
            addrs = hdr + i * rec_words + np.arange(rec_words)
            runs += 1
        elif r < 0.7 and hdr:                  # the q16 scene header
            addrs = np.arange(hdr)
        else:                                  # scattered words, repeats
            addrs = rng.integers(0, hdr + NREC * rec_words, int(rng.integers(1, 4)))
        for a in addrs:
            g = int(rng.integers(0, 4)) if rng.random() < 0.3 else 0
            items.append((g, 0, int(a)))
            expect.append(int(words[bank][a]))
    inp, mem, out = tmp_path / "in.hex", tmp_path / "mem.hex", tmp_path / "out.log"
    vsim.write_hex(inp, [(g << 56) | (k << 52) | a for g, k, a in items], 64)
    vsim.write_hex(mem, [sum(int(w) << (32 * k) for k, w in enumerate(rec)) for rec in recs],
                   rec_w)
    vsim.run(binary, {"in": inp, "mem": mem, "out": out, "n": len(items), "seed": 3, "bp": 30})
    lines = out.read_text().split()
    assert "timeout" not in lines
    got = [int(x, 16) for x in lines[:-4]]
    assert len(got) == len(expect)
    bad = [i for i, (g, e) in enumerate(zip(got, expect)) if g != e]
    assert not bad, f"{len(bad)} wrong words, first #{bad[0]}"
    reqs = int(lines[lines.index("reqs") + 1])
    assert reqs <= len(expect) - runs * (rec_words - 1)     # one request per run at most

"""The many-rays-in-flight core (rt_core_mt) and its units.

- ``rt_rec_bram``: the record-port scene memory. Words uploaded in random order through the
  word-address port land where the packed layout puts them: the MEMCRC read-back returns
  every word by address (header words from their registers), and record requests with
  random idle cycles and backpressure return whole records, in order, with their tags; the
  exact word address -> (record, word) split is exercised on every address of node (14),
  q16 node (8 + 3 header words) and triangle (13) memories, including the last one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
from rtunit import protocol as P

REC_SOURCES = ["tests/tb/tb_rec_bram.v", "rtl/rt_rec_bram.v"]


def run_rec_bram(tmp_path: Path, rec_words: int, hdr_words: int, cap: int, n_rq: int,
                 seed: int, idle: int, bp: int):
    """Upload random words, read them back, request random records; return everything."""
    rng = np.random.default_rng(seed)
    n_words = hdr_words + cap * rec_words
    aw = max(int(n_words - 1).bit_length(), 1)
    words = rng.integers(0, 1 << 32, n_words, dtype=np.uint64)
    order = rng.permutation(n_words)
    rq = rng.integers(0, cap, n_rq)
    rq[:3] = [0, cap - 1, cap - 1]                    # first and last record, twice in a row
    vsim.write_hex(tmp_path / "wr.hex", [(int(a) << 32) | int(words[a]) for a in order], 64)
    vsim.write_hex(tmp_path / "rq.hex", rq, 32)
    binary = vsim.build("tb_rec_bram", "tb_rec_bram", REC_SOURCES,
                        params={"REC_WORDS": rec_words, "HDR_WORDS": hdr_words, "CAP": cap,
                                "AW": aw})
    out = tmp_path / "out.txt"
    vsim.run(binary, {"wr": tmp_path / "wr.hex", "rq": tmp_path / "rq.hex", "out": out,
                      "nwr": n_words, "nw": n_words, "nrq": n_rq, "seed": seed, "idle": idle,
                      "bp": bp})
    lines = out.read_text().split("\n")
    back = [int(ln.split()[1], 16) for ln in lines if ln.startswith("m ")]
    resp = [(int(ln.split()[1], 16), int(ln.split()[2], 16)) for ln in lines
            if ln.startswith("r ")]
    hdr = next(int(ln.split()[1], 16) for ln in lines if ln.startswith("h "))
    cycles = next(int(ln.split()[1]) for ln in lines if ln.startswith("cycles"))
    return words, rq, back, resp, hdr, cycles


def record_int(words: np.ndarray, hdr_words: int, rec_words: int, i: int) -> int:
    """Record i of a packed memory as one integer, word k at bits 32k."""
    base = hdr_words + i * rec_words
    return sum(int(words[base + k]) << (32 * k) for k in range(rec_words))


@pytest.mark.parametrize("rec_words,hdr_words,cap", [
    (P.NODE_WORDS, 0, 37), (P.QNODE_WORDS, P.QHEADER_WORDS, 45), (P.TRI_WORDS, 0, 64)])
def test_rec_bram(tmp_path, rec_words, hdr_words, cap):
    words, rq, back, resp, hdr, _ = run_rec_bram(tmp_path, rec_words, hdr_words, cap,
                                                 n_rq=400, seed=rec_words, idle=30, bp=40)
    assert back == [int(w) for w in words]                       # every word by address
    assert [t for t, _ in resp] == list(range(len(rq)))          # in order, tags carried
    assert [d for _, d in resp] == [record_int(words, hdr_words, rec_words, i) for i in rq]
    want_hdr = sum(int(words[k]) << (32 * k) for k in range(hdr_words))
    assert hdr == want_hdr


def test_rec_bram_one_record_per_cycle(tmp_path):
    _, rq, _, resp, _, cycles = run_rec_bram(tmp_path, P.NODE_WORDS, 0, 16, n_rq=300, seed=5,
                                             idle=0, bp=0)
    assert len(resp) == len(rq)
    assert cycles <= len(rq) + 3                                 # two-cycle latency, no gaps

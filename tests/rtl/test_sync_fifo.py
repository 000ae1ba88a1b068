"""sync_fifo: order, no loss or duplication, count_o and the valid/ready rules.

The testbench (tests/tb/tb_sync_fifo.v) logs every clock cycle; this file re-derives what a
correct FIFO must do from that log alone: the words delivered are exactly the words accepted,
in order; count_o follows accepted-minus-delivered and stays in 0..DEPTH; in_ready_o is
count_o < DEPTH; a held output stays valid and stable; a stored word reaches the output within
two cycles (first-word fall-through).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim

SOURCES = ["tests/tb/tb_sync_fifo.v", "rtl/lib/sync_fifo.v"]


def run_fifo(tmp_path: Path, width: int, depth: int, words: np.ndarray, *, idle: int, bp: int,
             seed: int) -> dict[str, np.ndarray]:
    """Run the FIFO testbench; return the per-cycle log as arrays.

    Returns
    -------
    dict of numpy arrays, each shape (cycles,)
        ``iv ir ov or cnt`` as int64 and ``od`` (output data) as Python ints (object).
    """
    binary = vsim.build("sync_fifo", "tb_sync_fifo", SOURCES,
                        params={"WIDTH": width, "DEPTH": depth})
    vsim.write_hex(tmp_path / "in.hex", words, width)
    out = tmp_path / f"log-{width}-{depth}-{seed}.txt"
    vsim.run(binary, {"in": tmp_path / "in.hex", "out": out, "n": len(words), "seed": seed,
                      "idle": idle, "bp": bp})
    lines = out.read_text().split("\n")
    assert "timeout" not in lines, "testbench timed out: the FIFO stopped moving"
    rows = [ln.split() for ln in lines if ln]
    cols = list(zip(*rows))
    log = {k: np.array([int(x, 16) for x in cols[i]], dtype=np.int64)
           for i, k in enumerate(("iv", "ir", "ov", "or", "cnt"))}
    log["od"] = np.array([int(x, 16) for x in cols[5]], dtype=object)
    return log


def check_log(log: dict[str, np.ndarray], words: np.ndarray, depth: int) -> None:
    """Assert every FIFO property on one run's log."""
    iv, ir, ov, rdy, cnt, od = (log[k] for k in ("iv", "ir", "ov", "or", "cnt", "od"))
    fin = (iv & ir).astype(bool)
    fout = (ov & rdy).astype(bool)
    # no loss, no duplication, order kept
    delivered = [int(x) for x in od[fout]]
    assert fin.sum() == len(words), "not every word was accepted"
    assert delivered == [int(w) for w in words]
    # occupancy is exact and bounded
    assert cnt[0] == 0
    np.testing.assert_array_equal(cnt[1:], cnt[:-1] + fin[:-1] - fout[:-1])
    assert cnt.min() >= 0 and cnt.max() <= depth
    np.testing.assert_array_equal(ir.astype(bool), cnt < depth)
    assert not (ov.astype(bool) & (cnt == 0)).any(), "out_valid with count_o == 0"
    # AXI-Stream source rules on the output
    held = (ov & (1 - rdy)).astype(bool)[:-1]
    assert ov[1:][held].all(), "out_valid dropped without a transfer"
    assert all(a == b for a, b in zip(od[:-1][held], od[1:][held])), "out_data changed while held"
    # fall-through: a stored word moves to a free (or freed) output in the next cycle, so a
    # word accepted in cycle t is offered from cycle t+2
    stored = (cnt - ov) > 0
    free = (ov == 0) | (rdy == 1)
    assert ov[1:][(stored & free)[:-1]].all(), "a stored word did not move to the output"
    assert cnt[-1] == 0 and not ov[-1]


CONFIGS = [(1, 2), (8, 4), (200, 32)]


@pytest.mark.parametrize("width,depth", CONFIGS)
def test_fifo_random_traffic(tmp_path, width, depth):
    rng = np.random.default_rng(width * 1000 + depth)
    n = 600
    words = [int.from_bytes(rng.bytes((width + 7) // 8), "little") & ((1 << width) - 1)
             for _ in range(n)]
    words = np.array(words, dtype=object)
    seen_full = seen_flow = False
    for k, (idle, bp) in enumerate(((0, 0), (50, 10), (10, 70), (60, 60))):
        log = run_fifo(tmp_path, width, depth, words, idle=idle, bp=bp, seed=17 + k)
        check_log(log, words, depth)
        seen_full |= bool((log["cnt"] == depth).any())
        # back-to-back: a transfer in and out in the same cycle with words stored
        seen_flow |= bool(((log["iv"] & log["ir"] & log["ov"] & log["or"]) == 1).any())
    assert seen_full, "backpressure never filled the FIFO: the run did not test capacity"
    assert seen_flow


def test_fifo_full_throughput(tmp_path):
    """No idle, no backpressure: one word per cycle, the first two cycles after it entered."""
    words = np.arange(300, dtype=np.int64) & 0xFF
    log = run_fifo(tmp_path, 8, 4, words, idle=0, bp=0, seed=3)
    check_log(log, words, 4)
    fout = np.nonzero(log["ov"] & log["or"])[0]
    assert fout[-1] - fout[0] == len(words) - 1
    fin = np.nonzero(log["iv"] & log["ir"])[0]
    assert fout[0] - fin[0] == 2

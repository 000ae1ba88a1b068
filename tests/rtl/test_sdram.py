"""sdram_ctrl (rtl/mem/sdram_ctrl.v) against the timing-checking SDRAM model (sim/sdram_model.v).

tests/tb/tb_sdram.v streams requests from a hex file into the controller, with the request
gaps the file gives and random response back-pressure, the controller drives the model's pins,
and every read response is logged. Here a Python array is the reference memory: each read must
return what the writes before it (byte masks applied) left there, in request order. The model
counts every timing or protocol violation (tRCD, tRP, tRAS and its maximum, tRC, tRRD, tWR,
tRFC, tMRD, tREFI, init, bus); a run passes with none. The checker itself is shown to fire
by demanding more than the controller gives (run-time plusargs of the model).

Streams: random reads/writes with gaps and back-pressure; directed row hits, row misses in one
bank, bank interleaving, and a long back-to-back stream that refresh must interrupt. The read
figures (cycles per random / sequential 32-bit read, no gaps, no back-pressure) print with -s
and are quoted in docs/sdram.md (SDRAM_FIGURES=all adds two more clock/CAS configurations).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import vsim

SOURCES = ["tests/tb/tb_sdram.v", "rtl/mem/sdram_ctrl.v", "rtl/lib/sync_fifo.v", "sim/sdram_model.v"]
CLOCK_HZ = 100_000_000
MEM_AW = 16                       # halfwords the model stores
WORDS = 1 << (MEM_AW - 1)         # 32-bit words addressable in the test
COLW_BITS, BANK_BITS = 8, 2       # word address = {row, bank, column/2}: 8 + 2 low bits
ROW_SHIFT = COLW_BITS + BANK_BITS


# the read figures' configurations (clock, CAS latency): the tests' own in `make test`;
# SDRAM_FIGURES=all adds today's ULX3S core clock and a CAS-3 clock (one build each)
FIGURE_CONFIGS = [(CLOCK_HZ, 2)] + ([(30_000_000, 2), (133_000_000, 3)]
                                    if os.environ.get("SDRAM_FIGURES") == "all" else [])


def build(clock_hz: int = CLOCK_HZ, cas: int = 2) -> Path:
    return vsim.build("sdram", "tb_sdram", SOURCES,
                      params={"CLOCK_HZ": clock_hz, "CAS": cas, "MEM_AW": MEM_AW})


@pytest.fixture(scope="module")
def binary() -> Path:
    return build()


def encode(reqs) -> list[int]:
    """(gap, write, mask, addr, data) tuples -> the testbench's 72-bit lines."""
    return [(g << 64) | (w << 60) | (m << 56) | (a << 32) | d for g, w, m, a, d in reqs]


def reference(reqs) -> list[int]:
    """Read data a correct memory returns, in request order (memory starts zeroed)."""
    mem = np.zeros(WORDS, dtype=np.uint64)
    out = []
    for _, w, m, a, d in reqs:
        if w:
            keep = sum(0xFF << (8 * i) for i in range(4) if not (m >> i) & 1)
            mem[a] = (int(mem[a]) & keep) | (d & ~keep & 0xFFFFFFFF)
        else:
            out.append(int(mem[a]))
    return out


def run(binary, tmp_path, reqs, *, bp=0, seed=1, plusargs=None, tag="run") -> dict:
    """Run one stream; returns the read data, the span/errors/refreshes/cycles figures and
    the model's stdout."""
    inp, out = tmp_path / f"{tag}.hex", tmp_path / f"{tag}.log"
    vsim.write_hex(inp, encode(reqs), 72)
    stdout = vsim.run(binary, {"in": inp, "out": out, "n": len(reqs), "seed": seed, "bp": bp,
                               **(plusargs or {})}, timeout=300)
    lines = out.read_text().split()
    assert "timeout" not in lines, "testbench timed out: the controller stopped answering"
    fig = {}
    data = []
    it = iter(lines)
    for tok in it:
        if tok in ("span", "errors", "refreshes", "cycles"):
            fig[tok] = int(next(it))
        else:
            data.append(int(tok, 16))
    return {"data": data, "stdout": stdout, **fig}


def check(binary, tmp_path, reqs, **kw) -> dict:
    res = run(binary, tmp_path, reqs, **kw)
    assert res["errors"] == 0, res["stdout"][-2000:]
    exp = reference(reqs)
    assert len(res["data"]) == len(exp)
    bad = [i for i, (g, e) in enumerate(zip(res["data"], exp)) if g != e]
    assert not bad, f"{len(bad)} wrong reads, first #{bad[0]}: {res['data'][bad[0]]:08x} " \
                    f"!= {exp[bad[0]]:08x}"
    return res


def random_stream(rng, n, *, writes=0.5, gaps=True, addrs=None):
    addrs = rng.integers(0, WORDS, n) if addrs is None else addrs
    wr = rng.random(n) < writes
    mask = np.where(rng.random(n) < 0.7, 0xF, rng.integers(0, 16, n))
    gap = np.where(rng.random(n) < 0.5, 0, rng.integers(0, 8, n)) if gaps else np.zeros(n, int)
    data = rng.integers(0, 1 << 32, n, dtype=np.uint64)
    return [(int(g), int(w), int(m), int(a), int(d))
            for g, w, m, a, d in zip(gap, wr, mask, addrs, data)]


def addr(row, bank, col):
    return (row << ROW_SHIFT) | (bank << COLW_BITS) | col


def test_random_with_stalls(binary, tmp_path):
    rng = np.random.default_rng(12)
    # first fill a small region with writes so that reads return data, then mix
    hot = rng.integers(0, WORDS, 300)
    reqs = [(0, 1, 0xF, int(a), int(rng.integers(0, 1 << 32))) for a in hot]
    reqs += random_stream(rng, 2500, addrs=np.concatenate([rng.choice(hot, 1500),
                                                            rng.integers(0, WORDS, 1000)]))
    res = check(binary, tmp_path, reqs, bp=40, seed=5)
    # the 8 of the power-up sequence (20,000 clocks of 200 us), then one per 7.8 us at most
    assert res["refreshes"] >= 8 + (res["cycles"] - 20_100) // 780


@pytest.mark.parametrize("case", ["row_hit", "row_miss", "interleave"])
def test_directed(binary, tmp_path, case):
    rng = np.random.default_rng(hash(case) % 1000)
    if case == "row_hit":                     # one row, sequential, written then read back
        addrs = [addr(3, 1, c) for c in range(256)]
    elif case == "row_miss":                  # two rows of bank 2, alternating
        addrs = [addr(r, 2, c) for c in range(64) for r in (5, 6)]
    else:                                     # the same row and column in all four banks
        addrs = [addr(7, b, c) for c in range(64) for b in range(4)]
    a = np.array(addrs)
    writes = [(0, 1, 0xF, int(x), int(rng.integers(0, 1 << 32))) for x in a]
    masked = [(0, 1, int(rng.integers(0, 16)), int(x), int(rng.integers(0, 1 << 32))) for x in a]
    reads = [(0, 0, 0, int(x), 0) for x in a]
    check(binary, tmp_path, writes + reads + masked + reads, bp=25, tag=case)


def test_refresh_collision(binary, tmp_path):
    """Back-to-back row-hit reads for many refresh intervals: refresh must cut in between
    requests (the model checks tREFI, and that no burst is cut)."""
    rng = np.random.default_rng(3)
    a = np.arange(6000) % 1024 + addr(2, 0, 0)
    writes = [(0, 1, 0xF, int(x), int(rng.integers(0, 1 << 32))) for x in a[:1024]]
    reads = [(0, 0, 0, int(x), 0) for x in a]
    res = check(binary, tmp_path, writes + reads, tag="refresh")
    assert res["refreshes"] >= 8 + (res["cycles"] - 20_100) // 780


@pytest.mark.parametrize("clock_hz,cas", FIGURE_CONFIGS)
def test_read_figures(tmp_path, clock_hz, cas):
    """Cycles per 32-bit read, back to back, no back-pressure (printed with -s)."""
    binary = build(clock_hz, cas)
    rng = np.random.default_rng(4)
    n = 2000
    rnd = [(0, 0, 0, int(x), 0) for x in rng.integers(0, WORDS, n)]
    seq = [(0, 0, 0, int(x), 0) for x in np.arange(n)]
    r_rnd = check(binary, tmp_path, rnd, tag="fig_rnd")
    r_seq = check(binary, tmp_path, seq, tag="fig_seq")
    c_rnd, c_seq = r_rnd["span"] / n, r_seq["span"] / n
    print(f"\nsdram_ctrl @ {clock_hz / 1e6:g} MHz CL{cas}: {c_rnd:.2f} cycles per random 32-bit "
          f"read, {c_seq:.2f} per sequential read ({n} reads each)")
    assert c_seq < c_rnd
    assert c_seq >= 2.0                       # two beats per word on a 16-bit bus
    # one read takes CAS + 3 clocks from issue to response: fewer clocks per read than that
    # means reads were outstanding together (the response port does not serialise them)
    assert c_seq < cas + 2


@pytest.mark.parametrize("timing,ns", [("trcd", 60), ("trp", 60), ("tras", 120), ("trc", 150),
                                       ("twr", 80), ("trfc", 150), ("trefi", 5000),
                                       ("trasmax", 2000)])
def test_model_flags_violations(binary, tmp_path, timing, ns):
    """The model demands more than the controller gives: it must report that timing."""
    rng = np.random.default_rng(9)
    n = 1500 if timing in ("trefi", "trasmax") else 400
    # tRAS max: sequential reads keep one row open until the next refresh closes it
    addrs = np.arange(n) % 256 if timing == "trasmax" else rng.integers(0, WORDS, n)
    reqs = random_stream(rng, n, gaps=False, addrs=addrs, writes=0.0 if timing == "trasmax"
                         else 0.5)
    res = run(binary, tmp_path, reqs, plusargs={f"sdram_{timing}_ns": ns}, tag=timing)
    name = {"trcd": "tRCD", "trp": "tRP", "tras": "tRAS", "trc": "tRC", "twr": "tWR",
            "trfc": "tRFC", "trefi": "tREFI", "trasmax": "tRAS_max"}[timing]
    assert res["errors"] > 0
    assert f"VIOLATION {name} " in res["stdout"]

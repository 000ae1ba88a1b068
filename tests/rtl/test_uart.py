"""uart_tx and uart_rx (8N1) at several CLKS_PER_BIT values.

* loopback: bytes through uart_tx into uart_rx with random idle gaps; the transmitted line is
  compared cycle by cycle with the ideal 8N1 waveform of the accepted bytes, back-to-back
  bytes must leave with no gap, and the receiver must deliver every byte once;
* a receiver fed from a line model with baud-rate error and per-edge jitter inside the
  tolerance (every edge within (CLKS_PER_BIT-1)//2 - 1 cycles of its ideal place);
* framing errors (stop bit low) and short glitches on an idle line.

``uart_line`` and ``line_levels`` are also used by test_frontend.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim

SOURCES = ["tests/tb/tb_uart.v", "rtl/link/uart_tx.v", "rtl/link/uart_rx.v", "rtl/link/uart_bit_timer.v"]


def uart_line(data: bytes, cpb: int, rng: np.random.Generator | None = None, *,
              rate: float = 0.0, jitter: int = 0, max_gap: int = 0,
              bad_stop: set[int] | None = None,
              stats: dict | None = None) -> list[tuple[int, int]]:
    """8N1 waveform of ``data`` as (level, cycles) runs.

    Parameters
    ----------
    data : bytes, shape (n,)
    cpb : int
        Clock cycles per bit.
    rng : numpy Generator, optional
        Needed when ``rate``, ``jitter`` or ``max_gap`` are non-zero.
    rate : float
        Largest relative bit-period error; each character draws its own in [-rate, rate].
    jitter : int
        Largest extra displacement (cycles) of each bit edge, drawn per edge.
    max_gap : int
        Idle (high) cycles between characters, drawn in 0..max_gap.
    bad_stop : set of int, optional
        Indices of characters whose stop bit is sent low (followed by 2 idle bit times).
    stats : dict, optional
        Filled with ``max_dev``: the largest distance (cycles) of any edge from its ideal
        place k*cpb after its character's start edge.

    Returns
    -------
    list of (level, cycles)
    """
    bad_stop = bad_stop or set()
    runs: list[tuple[int, int]] = [(1, 4 * cpb)]
    for i, b in enumerate(data):
        bits = [0] + [(b >> k) & 1 for k in range(8)] + [0 if i in bad_stop else 1]
        r = rng.uniform(-rate, rate) if rate else 0.0
        edges = [0]
        for k in range(1, 11):
            e = k * cpb * (1.0 + r) + (int(rng.integers(-jitter, jitter + 1)) if jitter else 0)
            edges.append(int(round(e)))
        if stats is not None:
            dev = max(abs(edges[k] - k * cpb) for k in range(11))
            stats["max_dev"] = max(stats.get("max_dev", 0), dev)
        for k in range(10):
            runs.append((bits[k], edges[k + 1] - edges[k]))
        gap = int(rng.integers(0, max_gap + 1)) if max_gap else 0
        if i in bad_stop:
            gap += 2 * cpb
        if gap:
            runs.append((1, gap))
    runs.append((1, 4 * cpb))
    return runs


def line_levels(changes: list[tuple[int, int]], end: int) -> np.ndarray:
    """Per-cycle levels, shape (end,), from (cycle, level) change events (first at cycle 0)."""
    lv = np.ones(end, dtype=np.int8)
    for (c, lvl), nxt in zip(changes, changes[1:] + [(end, None)]):
        lv[c:nxt[0]] = lvl
    return lv


def ideal_tx(accepts: list[tuple[int, int]], cpb: int, end: int) -> np.ndarray:
    """The line uart_tx must produce: byte accepted in cycle c occupies cycles c+1..c+10*cpb."""
    lv = np.ones(end, dtype=np.int8)
    for c, b in accepts:
        bits = [0] + [(b >> k) & 1 for k in range(8)] + [1]
        lv[c + 1:c + 1 + 10 * cpb] = np.repeat(bits, cpb)
    return lv


def run_tb(tmp_path: Path, cpb: int, items, mode: int, idle: int = 0, seed: int = 1,
           tag: str = "") -> dict:
    """Run tb_uart; return its events grouped by kind."""
    binary = vsim.build("uart", "tb_uart", SOURCES, params={"CLKS_PER_BIT": cpb})
    inp = tmp_path / f"in{tag}.hex"
    out = tmp_path / f"out{tag}.txt"
    vsim.write_hex(inp, items, 32 if mode else 8)
    vsim.run(binary, {"in": inp, "out": out, "n": len(items), "mode": mode, "idle": idle,
                      "seed": seed})
    ev: dict = {"acc": [], "tx": [], "rx": [], "ferr": []}
    last = 0
    for ln in out.read_text().split("\n"):
        if not ln:
            continue
        f = ln.split()
        c = int(f[1])
        last = max(last, c)
        if f[0] == "end":
            continue
        if f[0] == "ferr":
            ev["ferr"].append(c)
        else:
            ev[f[0]].append((c, int(f[2], 16) if f[0] in ("acc", "rx") else int(f[2])))
    ev["end"] = last + 1
    return ev


def waveform_items(runs: list[tuple[int, int]]) -> list[int]:
    return [(lvl << 31) | n for lvl, n in runs if n > 0]


@pytest.mark.parametrize("cpb", [4, 5, 16])
def test_loopback(tmp_path, cpb):
    rng = np.random.default_rng(cpb)
    data = bytes([0x00, 0xFF, 0x55, 0xAA, 0x01, 0x80]) + rng.bytes(150)
    for idle, seed in ((0, 1), (70, 2)):
        ev = run_tb(tmp_path, cpb, list(data), mode=0, idle=idle, seed=seed, tag=str(idle))
        accepts = ev["acc"]
        assert bytes(b for _, b in accepts) == data
        # the line, cycle for cycle
        got = line_levels(ev["tx"], ev["end"])
        want = ideal_tx(accepts, cpb, ev["end"])
        bad = np.nonzero(got != want)[0]
        assert bad.size == 0, f"tx line differs from 8N1 at cycles {bad[:10]}"
        acc_c = np.array([c for c, _ in accepts])
        assert (np.diff(acc_c) >= 10 * cpb).all()
        if idle == 0:
            np.testing.assert_array_equal(np.diff(acc_c), 10 * cpb)   # no gap between bytes
        # the receiver: every byte once, during the last bit time of its character
        assert bytes(b for _, b in ev["rx"]) == data and not ev["ferr"]
        rx_c = np.array([c for c, _ in ev["rx"]])
        lat = rx_c - acc_c
        assert lat.min() >= 9 * cpb and lat.max() <= 10 * cpb + 4, (lat.min(), lat.max())


@pytest.mark.parametrize("cpb,rate", [(5, 0.01), (16, 0.02), (16, 0.03)])
def test_rx_tolerates_rate_error_and_jitter(tmp_path, cpb, rate):
    tol = (cpb - 1) // 2 - 1                 # any edge may sit this many cycles off
    drift = int(np.ceil(10 * cpb * rate))
    jit = tol - drift
    assert jit >= 0
    rng = np.random.default_rng(100 + cpb)
    data = bytes([0x00, 0xFF, 0x55, 0xAA]) + rng.bytes(300)
    st: dict = {}
    runs = uart_line(data, cpb, rng, rate=rate, jitter=jit, max_gap=2 * cpb, stats=st)
    # the waveform stays inside the tolerance and uses (nearly) all of it
    assert min(n for _, n in runs) >= 1
    assert tol - 1 <= st["max_dev"] <= tol, st
    ev = run_tb(tmp_path, cpb, waveform_items(runs), mode=1, tag=f"j{rate}")
    assert bytes(b for _, b in ev["rx"]) == data
    assert not ev["ferr"]


def test_rx_exact_timing_cpb4_random_gaps(tmp_path):
    rng = np.random.default_rng(4)
    data = rng.bytes(300)
    ev = run_tb(tmp_path, 4, waveform_items(uart_line(data, 4, rng, max_gap=9)), mode=1)
    assert bytes(b for _, b in ev["rx"]) == data and not ev["ferr"]


@pytest.mark.parametrize("cpb", [5, 16])
def test_rx_framing_error_and_glitch(tmp_path, cpb):
    rng = np.random.default_rng(7 * cpb)
    data = bytes([0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE])
    bad = {1, 4, 5}
    runs = uart_line(data, cpb, rng, bad_stop=bad)
    # glitches shorter than half a bit on the idle line in front: false starts, ignored
    off = (cpb - 1) // 2
    glitch = []
    for w in range(1, max(2, off - 1)):
        glitch += [(0, w), (1, 2 * cpb)]
    runs = runs[:1] + glitch + runs[1:]
    ev = run_tb(tmp_path, cpb, waveform_items(runs), mode=1, tag="ferr")
    want = bytes(b for i, b in enumerate(data) if i not in bad)
    assert bytes(b for _, b in ev["rx"]) == want
    assert len(ev["ferr"]) == len(bad)
    # each error is reported in the stop bit of its character: between the neighbours' bytes
    rx_c = [c for c, _ in ev["rx"]]
    assert rx_c[0] < ev["ferr"][0] < rx_c[1]
    assert rx_c[2] < ev["ferr"][1] < ev["ferr"][2] < rx_c[3]

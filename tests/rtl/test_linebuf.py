"""rt_linebuf against its model, rtunit.link.linebuf.LineBuffer (docs/frame.md "Line buffer").

The testbench (tests/tb/tb_rt_linebuf.v) writes one frame's pixels in a random order within
the window (a pixel of row y may come after pixels of rows up to y + WINDOW - 1), plays a host
that acknowledges the rows it saw (lagging at random) and asks for random rows (below, inside
and beyond the window, sent or not yet), and takes the output with random backpressure. Its
log is replayed through the model in cycle order: before every frame body the RTL starts
(one cycle after it decided), the model is given the pixels and requests the RTL had taken by
then and must send exactly the same bytes, and at the end it must have nothing left to send;
every pixel written must have been inside the model's window when the RTL took it, and the
FSTATS counters must agree. One run renders several frames one after another (a new start
after the last frame's final acknowledgement, another pixel format).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vsim
from conftest import full
from rtunit import protocol as P
from rtunit.link.linebuf import LineBuffer

SOURCES = ["tests/tb/tb_rt_linebuf.v", "rtl/link/rt_linebuf.v"]


def write_order(rng, width: int, height: int, window: int) -> np.ndarray:
    """(n, 2) (x, y) in a random order that never puts a pixel of row y + window before
    every pixel of row y is written (the writer's rule: only window rows)."""
    y, x = np.divmod(np.arange(width * height), width)
    key = y + rng.uniform(0, window, y.size)
    o = np.argsort(key, kind="stable")
    return np.stack([x[o], y[o]], axis=1)


def run_linebuf(tmp_path: Path, *, width, height, flags=0, max_width=64, window=4,
                max_payload=P.MAX_PAYLOAD, seed=1, idle=20, bp=30, rq=10, frames=1,
                flags2=None):
    """Run the testbench; returns the log and, per frame, the pixel order and values."""
    rng = np.random.default_rng(seed)
    order = np.concatenate([write_order(rng, width, height, window) for _ in range(frames)])
    rgb = rng.integers(0, 1 << 24, len(order), dtype=np.int64)
    words = [(int(y) << 40) | (int(x) << 24) | int(c) for (x, y), c in zip(order, rgb)]
    binary = vsim.build("rt_linebuf", "tb_rt_linebuf", SOURCES,
                        params={"MAX_WIDTH": max_width, "WINDOW": window,
                                "MAX_PAYLOAD": max_payload})
    vsim.write_hex(tmp_path / "wr.hex", words, 56)
    out = tmp_path / f"log-{seed}.txt"
    vsim.run(binary, {"wr": tmp_path / "wr.hex", "out": out, "n": len(words), "width": width,
                      "height": height, "flags": flags, "seed": seed, "idle": idle, "bp": bp,
                      "rq": rq, "frames": frames,
                      "flags2": flags if flags2 is None else flags2})
    text = out.read_text()
    assert "timeout" not in text, "testbench timed out: the line buffer stopped"
    return text, order, rgb


def replay(text: str, order, rgb, *, width, height, flags, window, max_width, max_payload,
           flags2=None):
    """Check the log against the model; returns (model, requests seen)."""
    writes, reqs, starts, bodies, cur, end, frames = [], [], [], [], [], None, []
    for line in text.splitlines():
        f = line.split()
        if f[0] == "S":
            frames.append(int(f[1]))
        elif f[0] == "W":
            writes.append((int(f[1]), int(f[2]), int(f[3])))
        elif f[0] == "R":
            reqs.append(tuple(int(v) for v in f[1:]))
        elif f[0] == "B":
            starts.append(int(f[1]))
        elif f[0] == "O":
            cur.append(int(f[1], 16))
            if f[2] == "1":
                bodies.append(bytes(cur))
                cur = []
        elif f[0] == "E":
            end = tuple(int(v) for v in f[1:])
    assert end is not None and not cur
    assert len(starts) == len(bodies)
    assert len(writes) == len(order), "not every pixel was taken"
    # the k-th pixel taken is the k-th of the file (held until taken)
    for (c, x, y), (ox, oy) in zip(writes, order):
        assert (x, y) == (ox, oy)
    n = width * height
    lb = LineBuffer(window, max_width, max_payload)
    wi = ri = si = 0
    expect: list = []

    def feed(upto: int) -> None:
        """Give the model, in cycle order, what the RTL took at cycles <= ``upto``."""
        nonlocal wi, ri, si
        while True:
            nxt = [(frames[si], 0) if si < len(frames) else (1 << 63, 0),
                   (writes[wi][0], 1) if wi < len(writes) else (1 << 63, 1),
                   (reqs[ri][0], 2) if ri < len(reqs) else (1 << 63, 2)]
            c, kind = min(nxt)
            if c > upto:
                return
            if kind == 0:                   # a frame starts (nothing else happens then)
                assert not expect
                lb.start(7 + si, width, height,
                         flags if si == 0 or flags2 is None else flags2)
                si += 1
            elif kind == 1:
                _, x, y = writes[wi]
                v = int(rgb[wi])
                assert si == wi // n + 1, "a pixel was taken outside its frame"
                lb.write(x, y, (v & 0xFF, (v >> 8) & 0xFF, v >> 16))   # raises outside the window
                wi += 1
            else:
                lb.request(*reqs[ri][1:])
                ri += 1

    for c, body in zip(starts, bodies):
        if not expect:
            feed(c - 2)                     # what the RTL held when it decided (cycle c - 1)
            expect = lb.next_frame()
            assert expect, f"cycle {c}: the RTL sent a frame the model would not send yet"
        cmd, seq, pay = expect.pop(0)
        want = bytes([cmd, seq, len(pay) & 0xFF, len(pay) >> 8]) + pay
        assert body == want, f"cycle {c}: frame body differs from the model's"
    assert not expect, "the RTL stopped inside a row"
    feed(1 << 62)
    assert lb.next_frame() == [] and not lb.requests, "the RTL left something unsent"
    assert not lb.active and lb.frames == len(frames) == len(order) // n
    assert end == (lb.pixels_out, lb.lines_resent, lb.frames, 0)
    return lb, reqs


CASES = [
    # width, height, flags, max_width, window, max_payload
    (20, 12, 0, 32, 4, P.MAX_PAYLOAD),                     # one LINE frame a row
    (30, 9, P.FRAME_FLAGS["RGB565"], 32, 2, 64),           # RGB565, rows split (28 a frame)
    (41, 7, P.FRAME_FLAGS["JITTER"], 64, 4, 64),           # RGB888 split at 18, 36
    (700, 3, 0, 1024, 4, P.MAX_PAYLOAD),                   # the default caps: 338 + 338 + 24
]


@pytest.mark.parametrize("width,height,flags,max_width,window,max_payload", CASES)
@pytest.mark.parametrize("seed", [1, full(2, id="2")])
def test_linebuf_matches_model(tmp_path, width, height, flags, max_width, window, max_payload,
                               seed):
    text, order, rgb = run_linebuf(tmp_path, width=width, height=height, flags=flags,
                                   max_width=max_width, window=window,
                                   max_payload=max_payload, seed=seed,
                                   rq=4 if width > 100 else 12)
    lb, reqs = replay(text, order, rgb, width=width, height=height, flags=flags,
                      window=window, max_width=max_width, max_payload=max_payload)
    # the random host did ask for rows again and outside the window, so those paths ran
    wants = [w for _, _, _, w in reqs if w != 0xFFFF]
    assert wants
    if width < 100:
        assert lb.lines_resent > 0
        assert any(b"\xff" == bytes([body[0]]) for body in _bodies(text))   # an ERROR


def _bodies(text: str) -> list[bytes]:
    out, cur = [], []
    for line in text.splitlines():
        f = line.split()
        if f[0] == "O":
            cur.append(int(f[1], 16))
            if f[2] == "1":
                out.append(bytes(cur))
                cur = []
    return out


def test_linebuf_without_backpressure_or_gaps(tmp_path):
    """Full speed both sides, no requests but the last: rows in order, each once."""
    text, order, rgb = run_linebuf(tmp_path, width=16, height=10, idle=0, bp=0, rq=0)
    lb, _ = replay(text, order, rgb, width=16, height=10, flags=0, window=4, max_width=64,
                   max_payload=P.MAX_PAYLOAD)
    assert lb.lines_resent == 0 and lb.pixels_out == 160


def test_linebuf_frames_one_after_another(tmp_path):
    """Three frames in a row (RGB888, RGB565, RGB565), each started once the last is over:
    every frame's rows from its own pixels, counters adding up, the frame number in line_hdr."""
    kw = dict(width=13, height=5, flags=0, max_width=16, window=2, max_payload=32)
    text, order, rgb = run_linebuf(tmp_path, frames=3, flags2=P.FRAME_FLAGS["RGB565"],
                                   rq=15, **kw)
    lb, _ = replay(text, order, rgb, flags2=P.FRAME_FLAGS["RGB565"], **kw)
    assert lb.frames == 3 and lb.frame == 9

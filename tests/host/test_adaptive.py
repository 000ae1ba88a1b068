"""rtunit.link.adaptive.FrameSizer on its own: its rules, and the goodput it reaches on a
model of a damaged link (a seeded per-byte error channel; no simulator, no clock)."""

from __future__ import annotations

import numpy as np
import pytest

from rtunit import protocol as P
from rtunit.link.adaptive import FrameSizer

OVER = P.HEADER_BYTES + P.CRC_BYTES          # frame overhead on the wire


def test_starts_at_the_largest_size_and_halves_to_the_floor():
    z = FrameSizer(27)
    assert z.size == 27 and z.step == 1
    for want in (13, 6, 3, 1, 1):
        z.bad()
        assert z.size == want
    assert z.at_floor and z.smallest == 1 and z.bad_frames == 5


def test_grows_by_a_step_after_a_run_of_good_frames_up_to_the_largest():
    z = FrameSizer(254, start=10, grow_after=4, step=16)
    for _ in range(3):
        z.good()
    assert z.size == 10                      # three good frames are not a run of four
    z.good()
    assert z.size == 26
    z.bad()                                  # a failure restarts the run
    for _ in range(3):
        z.good()
    assert z.size == 13
    for _ in range(200):
        z.good()
    assert z.size == 254


def test_one_burst_over_frames_in_flight_halves_once():
    z = FrameSizer(100, grow_after=1)
    sent = [z.take(1000) for _ in range(4)]  # four frames of 100 in flight
    assert sent == [100] * 4 and z.frames == 4 and z.units == 400
    for k in sent:                           # all four lost to one burst
        z.bad(k)
    assert z.size == 50                      # not 100 / 16
    z.bad(z.take(1000))                      # a frame of the new size fails: halve again
    assert z.size == 25


def test_take_is_limited_by_what_is_available():
    z = FrameSizer(27)
    assert z.take(5) == 5 and z.take(0) == 0 and z.take(100) == 27
    assert z.frames == 2 and z.mean == 16.0


@pytest.mark.parametrize("lo, hi", [(0, 5), (5, 4)])
def test_bad_bounds_are_refused(lo, hi):
    with pytest.raises(ValueError):
        FrameSizer(hi, lo=lo)


def _channel(p: float, unit: int, over: int, hi: int, step: int, frames: int = 20000):
    """Frames through a link damaging each byte with probability ``p`` (seeded): the
    controller's goodput (payload bytes delivered per byte sent) and the best fixed size's."""
    rng = np.random.default_rng(1)
    z = FrameSizer(hi, step=step)
    got = sent = 0
    for u in rng.random(frames):
        k = z.take(1 << 30)
        n_bytes = over + unit * k
        sent += n_bytes
        if u < (1.0 - p) ** n_bytes:
            z.good()
            got += unit * k
        else:
            z.bad(k)
    k = np.arange(1, hi + 1)
    fixed = unit * k * (1.0 - p) ** (over + unit * k) / (over + unit * k)
    return got / sent, fixed, z


# RAYS (37-byte rays; the HITS answer's 25 bytes a ray counted against the frame) and WRITE
# (4-byte words, 5-byte header, 8-byte answer)
STREAMS = {
    "rays": (P.RAY_DTYPE.itemsize + P.HIT_DTYPE.itemsize, OVER, P.MAX_PAYLOAD // P.RAY_DTYPE.itemsize, 1),
    "write": (4, OVER + P.WRITE_HDR_DTYPE.itemsize + OVER + 1,
              (P.MAX_PAYLOAD - P.WRITE_HDR_DTYPE.itemsize) // 4, 16),
}


@pytest.mark.parametrize("stream", sorted(STREAMS))
@pytest.mark.parametrize("p", [0.0, 1e-4, 1e-3, 2.2e-3, 3e-3])
def test_goodput_stays_near_the_best_fixed_size(stream, p):
    unit, over, hi, step = STREAMS[stream]
    good, fixed, z = _channel(p, unit, over, hi, step)
    assert good >= 0.9 * fixed.max(), (good, fixed.max(), int(fixed.argmax()) + 1, z)
    if p == 0:
        assert z.size == hi and z.bad_frames == 0
    if p >= 1e-3:                            # full frames would waste most of the link
        assert good > 1.8 * fixed[-1] and z.mean < hi / 3

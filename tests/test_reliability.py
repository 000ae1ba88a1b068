"""Exactly-once results through a damaged link, recovery, and hostile input (reduced set).

The simulated 'sim' board with seeded link faults (sim/sim_main.cpp ``--link-faults``) and,
independently, behind a byte-damaging TCP proxy: every ray's result must equal the golden
model's bit for bit (rtunit.link.reliability). The long runs are ``python -m rtunit.link.reliability``
(docs/reliability.md), ``make soak`` and ``make reliability-soak`` (50 runs at the worst
promised rate, each a full upload and a trace).
"""

from __future__ import annotations

import time

import pytest

from rtunit.link import reliability as R
from rtunit.link.device import Device, DeviceError
from rtunit.link.simulator import Simulator


@pytest.fixture(scope="module")
def workload():
    return R.scene_and_rays(400)


@pytest.fixture(scope="module")
def binary():
    return R._binary()


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_worst_promised_link_gives_exact_results(workload, binary, seed):
    # several fault seeds of the documented worst link (make reliability-soak: 50 runs)
    packed, recs, want = workload
    t = R.run_trial(f"{R.WORST},seed={seed}", packed, recs, want, timeout=10, binary=binary)
    assert t.error == "" and t.lost == 0 and t.wrong == 0
    f = t.injected
    assert f["to_device"]["drop"] > 10 and f["to_device"]["flip"] > 10
    assert f["to_host"]["drop"] + f["to_host"]["flip"] > 5
    assert t.retried > 0                      # the damage did hit frames
    # the frames followed the link: far shorter than the largest on average
    assert t.frame_sizes["rays"]["mean"] < 27 / 3 and t.frame_sizes["write"]["mean"] < 254 / 3


def test_past_the_promise_the_trace_finishes_only_slower(workload, binary):
    # 3e-3 per byte of each kind, three times the promise: every result still exact; the
    # cost is simulated time (clock cycles, not wall time) and resent frames
    packed, recs, want = workload
    clean = R.run_trial("", packed, recs, want, timeout=10, binary=binary)
    bad = R.run_trial("drop=3e-3,flip=3e-3,dup=3e-4,garbage=3e-4,seed=11", packed, recs, want,
                      timeout=10, binary=binary)
    assert clean.ok and bad.ok, bad.error
    assert clean.retried == 0 and bad.retried > clean.retried
    assert bad.cycles > 1.5 * clean.cycles
    assert bad.frame_sizes["rays"]["mean"] < clean.frame_sizes["rays"]["mean"]


def test_independent_proxy_gives_exact_results(workload):
    packed, recs, want = workload
    t = R.proxy_trial(packed, recs, want, drop=1e-3, flip=1e-3, dup=1e-4, seed=3)
    assert t.error == "" and t.lost == 0 and t.wrong == 0
    assert t.injected["proxy"]["drop"] > 10


def test_stalls_are_survived(workload, binary):
    packed, recs, want = workload
    t = R.run_trial("stall=30,stall_rate=2e-3,seed=2", packed, recs, want, binary=binary)
    assert t.error == "" and t.lost == 0 and t.wrong == 0
    assert t.injected["to_device"]["stall"] + t.injected["to_host"]["stall"] > 0


def test_vanished_device_is_one_error_within_timeout(workload, binary):
    packed, recs, _ = workload
    sim = Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit).start()
    try:
        with Device(sim.url, timeout=3.0) as dev:
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            t0 = [None]

            def kill_once(n):
                if t0[0] is None:
                    t0[0] = time.monotonic()
                    sim._proc.kill()

            with pytest.raises(DeviceError) as e:
                dev.trace(recs, progress=kill_once)
            assert time.monotonic() - t0[0] < 3.0 + 0.5
    finally:
        sim.stop()
    msg = str(e.value)
    assert "\n" not in msg and msg.count(sim.url) == 1, msg


def test_fuzz_leaves_the_device_usable(workload, binary):
    from rtunit.link.fuzz import run_campaign

    with Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit) as sim:
        r = run_campaign(sim.url, n=4, seed=1, good_scene=workload)
    assert r["answered"] == sum(r["inputs"].values())
    assert r["final_ok"] is True and r["aborts"] >= 1

"""Exactly-once results through a damaged link, recovery, and hostile input (reduced set).

The simulated 'sim' board with seeded link faults (sim/sim_main.cpp ``--link-faults``) and,
independently, behind a byte-damaging TCP proxy: every ray's result must equal the golden
model's bit for bit (rtunit.link.reliability). The long runs are ``python -m rtunit.link.reliability``
(docs/reliability.md) and ``make soak``.
"""

from __future__ import annotations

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


def test_done_when_fault_mix_gives_exact_results(workload, binary):
    packed, recs, want = workload
    t = R.run_trial("drop=1e-3,flip=1e-3,dup=1e-4,garbage=1e-4,seed=5", packed, recs, want,
                    binary=binary)
    assert t.error == "" and t.lost == 0 and t.wrong == 0
    f = t.injected
    assert f["to_device"]["drop"] > 10 and f["to_device"]["flip"] > 10
    assert f["to_host"]["drop"] + f["to_host"]["flip"] > 5
    assert t.retried > 0                      # the damage did hit frames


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


def test_vanished_device_is_one_error_at_once(workload, binary):
    packed, recs, _ = workload
    sim = Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit).start()
    try:
        with Device(sim.url, timeout=3.0) as dev:
            dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
            killed = []

            def kill_once(n):
                if not killed:
                    killed.append(n)
                    sim._proc.kill()

            with pytest.raises(DeviceError) as e:
                dev.trace(recs, progress=kill_once)
    finally:
        sim.stop()
    msg = str(e.value)
    assert "\n" not in msg and msg.count(sim.url) == 1, msg
    # the closed socket ends it at once: it is not waited out as a silent device
    assert msg.startswith(f"lost the connection to {sim.url}") and "--timeout" not in msg, msg
    assert killed


def test_fuzz_leaves_the_device_usable(workload, binary):
    from rtunit.link.fuzz import run_campaign

    with Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit) as sim:
        r = run_campaign(sim.url, n=4, seed=1, good_scene=workload)
    assert r["answered"] == sum(r["inputs"].values())
    assert r["final_ok"] is True and r["aborts"] >= 1

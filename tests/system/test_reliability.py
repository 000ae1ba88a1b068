"""Exactly-once results through a damaged link, recovery, and hostile input (reduced set).

The simulated 'sim' board with seeded link faults (sim/sim_main.cpp ``--link-faults``) and,
independently, behind a byte-damaging TCP proxy: every ray's result must equal the golden
model's bit for bit (rtunit.measure.reliability). The long runs are ``python -m rtunit.measure.reliability``
(docs/reliability.md), ``make soak`` and ``make reliability-soak`` (50 runs at the worst
promised rate, each a full upload and a trace).
"""

from __future__ import annotations

import numpy as np
import pytest

from rtunit import protocol as P
from rtunit.measure import reliability as R
from rtunit.link.device import Device, DeviceError
from rtunit.link.simulator import Simulator


@pytest.fixture(scope="module")
def workload():
    return R.scene_and_rays(400)


@pytest.fixture(scope="module")
def binary():
    return R._binary()


@pytest.mark.slow
@pytest.mark.parametrize("seed", [5, pytest.param(6, marks=pytest.mark.full),
                                  pytest.param(7, marks=pytest.mark.full)])
def test_worst_promised_link_gives_exact_results(workload, binary, seed):
    # fault seeds of the documented worst link: one in `make test`, three in `make test-full`
    # (make reliability-soak: 50 runs)
    packed, recs, want = workload
    t = R.run_trial(f"{R.WORST},seed={seed}", packed, recs, want, timeout=30)
    assert t.error == "" and t.lost == 0 and t.wrong == 0
    f = t.injected
    assert f["to_device"]["drop"] > 10 and f["to_device"]["flip"] > 10
    assert f["to_host"]["drop"] + f["to_host"]["flip"] > 5
    assert t.retried > 0                      # the damage did hit frames
    # the frames followed the link: far shorter than the largest on average
    assert t.frame_sizes["rays"]["mean"] < 27 / 3 and t.frame_sizes["write"]["mean"] < 254 / 3


@pytest.mark.full           # beyond the promised fault rates (~1 min): the full tier
def test_past_the_promise_the_trace_finishes_only_slower(workload, binary):
    # 3e-3 per byte of each kind, three times the promise: every result still exact; the
    # cost is simulated time (clock cycles, not wall time) and resent frames
    packed, recs, want = workload
    # timeout: the patience of a loaded CI machine (the cost asserted is in cycles, not seconds)
    clean = R.run_trial("", packed, recs, want, timeout=30)
    bad = R.run_trial("drop=3e-3,flip=3e-3,dup=3e-4,garbage=3e-4,seed=11", packed, recs, want,
                      timeout=30)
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
    t = R.run_trial("stall=30,stall_rate=2e-3,seed=2", packed, recs, want)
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
    from rtunit.measure.fuzz import run_campaign

    with Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit) as sim:
        r = run_campaign(sim.url, n=4, seed=1, good_scene=workload)
    n_in = sum(r["inputs"].values())
    assert r["info_same"] == n_in                 # INFO's own record after every input
    a = r["answers"]
    # a well-formed frame of an unknown command, or of a wrong length, gets its ERROR
    assert a["unknown command"] == {"ERROR UNKNOWN_CMD": r["inputs"]["unknown command"]}
    assert a["wrong length"] == {"ERROR BAD_LENGTH": r["inputs"]["wrong length"]}
    assert a["oversized LEN"].get("ERROR TOO_LONG", 0) >= r["inputs"]["oversized LEN"]
    # ABORT empties the ray path: no core cycle and no result after it
    assert r["aborts"] == r["inputs"]["malformed scene"]
    assert r["dropped"] > 0                       # there was something to abort
    assert r["after_abort"] == {"busy_cycles": 0, "hits_out": 0}
    assert r["final_ok"] is True


def test_memcrc_finds_corrupt_scene_memory_and_the_rewrite_mends_it(workload, binary):
    """Scene words that reach the simulated memory wrong (as a WRITE damaged on the way that
    still passed its frame CRC would leave them) are found by MEMCRC and written again by
    Device.upload: the trace that follows is bit-exact."""
    packed, recs, want = workload
    with Simulator(binary, clks_per_bit=R.BOARD.clks_per_bit) as sim, \
            Device(sim.url, timeout=20) as dev:
        write = dev.write_mem
        spoiled = []

        def spoil_first_write(mem, addr, words, progress=None):
            words = np.array(words, np.uint32).ravel()
            if addr == 0 and mem not in spoiled:    # each memory's first (whole) write
                spoiled.append(mem)
                words = words.copy()
                words[words.size // 2] ^= np.uint32(1 << 7)
                words[-1] ^= np.uint32(0x80000000)
            write(mem, addr, words, progress)

        dev.write_mem = spoil_first_write
        dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        assert len(spoiled) == 2 and dev.verified is True
        assert dev.corrupt_blocks >= 2                  # one block per memory, or more
        hits = dev.trace(recs)
    for k in P.HIT_DTYPE.names:
        np.testing.assert_array_equal(hits[k], want[k], err_msg=k)

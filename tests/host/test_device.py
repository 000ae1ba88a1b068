"""rtunit.link.device.Device against the pure-Python fake device (tests/fakedev.py) over TCP."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtunit import protocol as P
from rtunit.link.device import Device, DeviceError, DeviceInfo, SceneTooBig
from fakedev import FakeDevice

WORDS_PER_WRITE = (P.MAX_PAYLOAD - P.WRITE_HDR_DTYPE.itemsize) // 4


@pytest.fixture
def fake():
    with FakeDevice() as f:
        yield f


def random_scene(rng, n_records, n_tris):
    # Byte values below 0x80 only, so a payload never contains the SYNC byte: a fault test
    # that drops a byte then resynchronises the same way every run.
    nodes = rng.integers(0, 2**32, n_records * P.NODE_WORDS, dtype=np.uint64).astype(np.uint32)
    tris = rng.integers(0, 2**32, n_tris * P.TRI_WORDS, dtype=np.uint64).astype(np.uint32)
    return nodes & np.uint32(0x7F7F7F7F), tris & np.uint32(0x7F7F7F7F)


def random_rays(rng, n):
    rays = np.zeros(n, P.RAY_DTYPE)
    for name in P.RAY_DTYPE.names:
        hi = 256 if name == "flags" else 2**32
        rays[name] = rng.integers(0, hi, n, dtype=np.uint64)
    return rays


def echo_trace(rays):
    """A trace function whose result fields are functions of the ray, to check the mapping."""
    hits = np.zeros(len(rays), P.HIT_DTYPE)
    hits["id"] = rays["id"]
    hits["flags"] = rays["flags"] & 1
    hits["t"] = rays["ox"]
    hits["u"] = rays["dy"]
    hits["v"] = rays["tmax"]
    hits["prim"] = rays["oz"] ^ np.uint32(0xDEADBEEF)
    hits["nodes"] = rays["dx"] & np.uint32(0xFFFF)
    hits["tris"] = rays["tmin"] >> np.uint32(16)
    return hits


def check_echo(rays, hits):
    assert hits.dtype == P.HIT_DTYPE and hits.shape == rays.shape
    np.testing.assert_array_equal(hits["id"], rays["id"])
    np.testing.assert_array_equal(hits["t"], rays["ox"])
    np.testing.assert_array_equal(hits["u"], rays["dy"])
    np.testing.assert_array_equal(hits["v"], rays["tmax"])
    np.testing.assert_array_equal(hits["prim"], rays["oz"] ^ np.uint32(0xDEADBEEF))
    np.testing.assert_array_equal(hits["nodes"], rays["dx"] & 0xFFFF)
    np.testing.assert_array_equal(hits["tris"], rays["tmin"] >> 16)
    np.testing.assert_array_equal(hits["flags"], rays["flags"] & 1)


# ---------------------------------------------------------------------------------- INFO


def test_info_decodes_all_fields():
    over = dict(name="unit-test-cfg", ray_queue=7, node_capacity=123, tri_capacity=456,
                stack_depth=24, exp_w=5, man_w=10, clock_hz=25_000_000, baud=1_000_000)
    with FakeDevice(info=over) as fake, Device(fake.url, timeout=2) as dev:
        info = dev.info()
    assert isinstance(info, DeviceInfo)
    for k, v in over.items():
        assert getattr(info, k) == v
    assert info.version == P.VERSION
    assert info.max_payload == P.MAX_PAYLOAD
    assert info.rays_per_frame == P.MAX_PAYLOAD // P.RAY_DTYPE.itemsize
    assert dev.last_info == info


def test_info_small_max_payload_limits_rays_per_frame():
    with FakeDevice(info={"max_payload": 200}) as fake, Device(fake.url, timeout=2) as dev:
        assert dev.info().rays_per_frame == 200 // P.RAY_DTYPE.itemsize


def test_info_version_mismatch_is_refused():
    with FakeDevice(info={"version": P.VERSION + 1}) as fake, Device(fake.url, timeout=2) as dev:
        with pytest.raises(DeviceError, match="protocol version"):
            dev.info()


def test_info_retried_after_damaged_answer(fake):
    fake.inject("corrupt", "INFO", direction="tx")
    with Device(fake.url, timeout=0.3) as dev:
        assert dev.info().name == "fake"
        assert dev.bad_frames == 1
        assert dev.retried == 1


def test_info_from_a_slow_device_is_not_given_up_half_received():
    """A device whose answer trickles in (16 bytes every 0.15 s, as a gate-level simulation
    sends them) is answered without retries: the host gives up a half-received frame only
    after a silence scaled to the round trip, not after a fixed 0.1 s (which discarded every
    INFO answer of the simulated ULX3S netlist)."""
    with FakeDevice(slow_tx=0.15) as fake, Device(fake.url, timeout=5) as dev:
        for _ in range(2):                  # before and after the round trip is measured
            assert dev.info().name == "fake"
        assert (dev.retried, dev.bad_frames) == (0, 0)
        assert fake.frames["INFO"] == 2


def test_trace_on_a_slow_device_waits_for_the_first_answer():
    """Results that trickle in (16 bytes every 0.15 s: two seconds for one HITS frame) are
    waited for: before the first result the host allows what a frame takes at the byte rate
    INFO's round trip showed, instead of aborting after a fixed 0.25 s and sending the rays
    again behind the ABORT (on a simulated gate-level netlist, a few dozen bytes a second,
    that queued more than the link ever drained)."""
    rng = np.random.default_rng(12)
    rays = random_rays(rng, 8)
    with FakeDevice(slow_tx=0.15, trace_fn=echo_trace) as fake, \
            Device(fake.url, timeout=10) as dev:
        dev.info()
        hits = dev.trace(rays)
        assert (dev.retried, fake.frames["ABORT"], fake.frames["RAYS"]) == (0, 0, 1)
    check_echo(rays, hits)


def test_sequence_numbers_increment_per_frame(fake):
    with Device(fake.url, timeout=2) as dev:
        seqs = []
        for _ in range(3):
            seqs.append(dev._seq)
            dev.info()
        dev.stats()
    assert seqs == [0, 1, 2]
    assert fake.frames["INFO"] == 3 and fake.frames["STATS"] == 1


def test_unknown_url_gives_device_error():
    with pytest.raises(DeviceError, match="cannot open"):
        Device("socket://127.0.0.1:1", timeout=0.5)


# ---------------------------------------------------------------------------------- upload


def test_upload_chunks_and_writes_memory(fake):
    rng = np.random.default_rng(1)
    n_records, n_tris = 300, 250
    nodes, tris = random_scene(rng, n_records, n_tris)
    done = []
    with Device(fake.url, timeout=2) as dev:
        dev.upload(nodes, tris, n_records, n_tris, progress=done.append)
    np.testing.assert_array_equal(fake.node_mem[:nodes.size], nodes)
    np.testing.assert_array_equal(fake.tri_mem[:tris.size], tris)
    assert not fake.node_mem[nodes.size:].any() and not fake.tri_mem[tris.size:].any()
    assert (fake.scene_nodes, fake.scene_tris) == (n_records, n_tris)
    expect_frames = math.ceil(nodes.size / WORDS_PER_WRITE) + math.ceil(tris.size / WORDS_PER_WRITE)
    assert fake.frames["WRITE"] == expect_frames
    assert fake.max_payload_seen <= P.MAX_PAYLOAD
    assert sum(done) == nodes.size + tris.size
    assert fake.frames["SCENE"] == 1


def test_upload_progress_object_with_update(fake):
    class Bar:
        n = 0

        def update(self, k):
            self.n += k

    rng = np.random.default_rng(2)
    nodes, tris = random_scene(rng, 10, 10)
    bar = Bar()
    with Device(fake.url, timeout=2) as dev:
        dev.upload(nodes.reshape(10, P.NODE_WORDS), tris.reshape(10, P.TRI_WORDS), 10, 10,
                   progress=bar)
    assert bar.n == nodes.size + tris.size
    np.testing.assert_array_equal(fake.tri_mem[:tris.size], tris)


def test_upload_refuses_scene_too_big_before_writing():
    with FakeDevice(info={"node_capacity": 2000, "tri_capacity": 2700}) as fake, \
            Device(fake.url, timeout=2) as dev:
        nodes = np.zeros(9000 * P.NODE_WORDS, np.uint32)
        tris = np.zeros(20000 * P.TRI_WORDS, np.uint32)
        with pytest.raises(SceneTooBig) as e:
            dev.upload(nodes, tris, 9000, 20000)
        msg = str(e.value)
        assert msg == ("scene needs 20000 triangles / 9000 nodes; device holds "
                       "2700 triangles / 2000 nodes")
        assert "\n" not in msg
        assert fake.frames["WRITE"] == 0 and fake.frames["SCENE"] == 0


def test_upload_one_dimension_too_big():
    with FakeDevice(info={"node_capacity": 50, "tri_capacity": 5000}) as fake, \
            Device(fake.url, timeout=2) as dev:
        with pytest.raises(SceneTooBig, match="51 nodes"):
            dev.upload(np.zeros(51 * P.NODE_WORDS, np.uint32), np.zeros(P.TRI_WORDS, np.uint32),
                       51, 1)
        assert fake.frames["WRITE"] == 0


def test_scene_too_big_answer_from_device(fake):
    rng = np.random.default_rng(3)
    nodes, tris = random_scene(rng, 4, 30)
    with Device(fake.url, timeout=2) as dev:
        dev.info()                       # the host believes 2700 triangles fit ...
        fake.info["tri_capacity"] = 20   # ... but the device now says otherwise
        with pytest.raises(SceneTooBig, match="scene needs 30 triangles"):
            dev.upload(nodes, tris, 4, 30)
    assert fake.scene_tris == 0


def test_upload_rejects_inconsistent_word_counts(fake):
    with Device(fake.url, timeout=2) as dev:
        with pytest.raises(ValueError, match="node words"):
            dev.upload(np.zeros(13, np.uint32), np.zeros(0, np.uint32), 1, 0)


def test_write_out_of_range_raises_one_line(fake):
    cap_words = fake.info["node_capacity"] * P.NODE_WORDS
    with Device(fake.url, timeout=2) as dev:
        with pytest.raises(DeviceError) as e:
            dev.write_mem("node", cap_words - 10, np.arange(20, dtype=np.uint32))
    assert "OUT_OF_RANGE" in str(e.value) and "\n" not in str(e.value)


def test_write_rejects_values_that_are_not_words(fake):
    with Device(fake.url, timeout=2) as dev:
        with pytest.raises(ValueError):
            dev.write_mem("tri", 0, np.array([-1]))
        with pytest.raises(ValueError):
            dev.write_mem("bogus", 0, np.array([1], np.uint32))


@pytest.mark.parametrize("window", [1, 4])
def test_write_retries_bad_crc(fake, window):
    rng = np.random.default_rng(4)
    nodes, tris = random_scene(rng, 100, 100)
    fake.inject("corrupt", "WRITE", count=3)
    with Device(fake.url, timeout=2, write_window=window) as dev:
        dev.upload(nodes, tris, 100, 100)
        assert dev.retried == 3
    assert [s for s, _ in fake.errors] == [P.STATUS["BAD_CRC"]] * 3
    np.testing.assert_array_equal(fake.node_mem[:nodes.size], nodes)
    np.testing.assert_array_equal(fake.tri_mem[:tris.size], tris)


def test_write_gives_up_after_retries(fake):
    fake.inject("corrupt", "WRITE", count=100)
    with Device(fake.url, timeout=2, retries=3) as dev:
        with pytest.raises(DeviceError, match=r"after 4 attempts at the smallest frame "
                                              r"\(1 word\): device reported BAD_CRC"):
            dev.write_mem("node", 0, np.arange(10, dtype=np.uint32))
    assert len(fake.errors) >= 4


def test_write_recovers_from_lost_answer(fake):
    fake.inject("corrupt", "WRITE", direction="tx")
    words = np.arange(600, dtype=np.uint32)
    with Device(fake.url, timeout=0.3) as dev:
        dev.write_mem("tri", 5, words)
        assert dev.bad_frames == 1 and dev.retried >= 1
    np.testing.assert_array_equal(fake.tri_mem[5:605], words)


def test_write_recovers_from_dropped_byte(fake):
    rng = np.random.default_rng(5)
    nodes, _ = random_scene(rng, 60, 0)
    fake.inject("drop", "WRITE")
    with Device(fake.url, timeout=0.3, write_window=1) as dev:
        dev.write_mem("node", 0, nodes)
        assert dev.retried >= 1
        assert dev.info().name == "fake"     # the link is usable afterwards
    np.testing.assert_array_equal(fake.node_mem[:nodes.size], nodes)


def test_write_error_frame_other_than_crc_raises(fake):
    fake.inject("error", "WRITE", status="UNKNOWN_CMD")
    with Device(fake.url, timeout=2) as dev:
        with pytest.raises(DeviceError, match="refused by device: UNKNOWN_CMD"):
            dev.write_mem("node", 0, np.arange(4, dtype=np.uint32))


# ---------------------------------------------------------------------------------- trace


def test_trace_default_misses(fake):
    rng = np.random.default_rng(6)
    rays = random_rays(rng, 100)
    with Device(fake.url, timeout=2) as dev:
        hits = dev.trace(rays)
    np.testing.assert_array_equal(hits["id"], rays["id"])
    assert (hits["flags"] & P.HIT_FLAG == 0).all()
    assert (hits["t"] == 0x7F800000).all() and (hits["prim"] == 0xFFFFFFFF).all()


@pytest.mark.parametrize("ray_queue", [1, 20, 64])
def test_trace_order_and_credit_limit(ray_queue):
    rng = np.random.default_rng(ray_queue)
    rays = random_rays(rng, 200 if ray_queue == 1 else 700)
    rays["id"][:50] = 7                       # caller ids need not be unique
    got = []
    with FakeDevice(info={"ray_queue": ray_queue}, trace_fn=echo_trace, ray_latency=0.001,
                    shuffle=True, seed=ray_queue) as fake, Device(fake.url, timeout=2) as dev:
        hits = dev.trace(rays, progress=got.append)
        assert dev.max_outstanding <= ray_queue
    check_echo(rays, hits)
    assert fake.credit_violations == 0
    # the first RAYS frame alone fills min(queue, frame) credits; never more than the queue
    assert min(ray_queue, P.RAYS_PER_FRAME) <= fake.max_outstanding <= ray_queue
    assert fake.outstanding == 0
    assert sum(got) == rays.size
    assert fake.counters["rays_in"] == rays.size


def test_trace_accepts_equivalent_structured_dtype(fake):
    fake.trace_fn = echo_trace
    rng = np.random.default_rng(7)
    rays = random_rays(rng, 40)
    aligned = np.zeros(40, np.dtype([(n, "<u4") for n in P.RAY_DTYPE.names], align=True))
    for n in P.RAY_DTYPE.names:
        aligned[n] = rays[n]
    with Device(fake.url, timeout=2) as dev:
        check_echo(rays, dev.trace(aligned))
        with pytest.raises(TypeError):
            dev.trace(np.zeros(3, np.uint32))


def test_trace_empty(fake):
    with Device(fake.url, timeout=2) as dev:
        assert dev.trace(np.zeros(0, P.RAY_DTYPE)).shape == (0,)
    assert fake.frames["RAYS"] == 0


@pytest.mark.parametrize("count, timeout", [(2, 2.0), (1000, 0.3)])
def test_trace_error_frame_resends_that_frame(fake, count, timeout):
    # count=1000: far more refused frames than --timeout 0.3 s of them; the device is alive
    # (each ERROR names a frame), so the trace is slower, not failed, and its frames shrink
    rng = np.random.default_rng(8)
    fake.trace_fn = echo_trace
    fake.inject("error", "RAYS", status="BAD_CRC", count=count)
    rays = random_rays(rng, 500 if count < 10 else 200)
    with Device(fake.url, timeout=timeout) as dev:
        check_echo(rays, dev.trace(rays))
        assert dev.retried >= count
        z = dev.frame_sizes["rays"]
    assert [s for s, _ in fake.errors] == [P.STATUS["BAD_CRC"]] * count
    assert z["bad"] >= count and z["smallest"] == max(1, 27 >> count)
    assert fake.outstanding == 0


def test_trace_persistent_error_gives_one_line_within_timeout(fake):
    rng = np.random.default_rng(8)
    fake.inject("error", "RAYS", status="BAD_LENGTH", count=10**6)
    with Device(fake.url, timeout=1.0) as dev:
        with pytest.raises(DeviceError) as e:
            dev.trace(random_rays(rng, 100))
        retried = dev.retried
    msg = str(e.value)
    # the --timeout rule ends it (not a retry count), and names the last problem
    # (BAD_LENGTH names no damaged frame: the device refuses the rays, which is no progress)
    assert msg.startswith(f"trace: {fake.url} went quiet: no results and no answer naming a "
                          "damaged frame for --timeout 1 s; ")
    assert "BAD_LENGTH" in msg and "0/100 results arrived" in msg and "\n" not in msg
    assert retried >= 100                           # it sent the rays again before giving up


def test_write_frames_shrink_on_damage_and_grow_back(fake):
    words = np.arange(20000, dtype=np.uint32)
    fake.inject("corrupt", "WRITE", count=4)      # the first four frames, all in flight
    with Device(fake.url, timeout=2) as dev:
        dev.write_mem("tri", 0, words)
        z = dev.frame_sizes["write"]
    # one burst over the frames in flight halves the size once; good answers grow it back
    assert z["bad"] == 4 and z["smallest"] == 127 and z["final"] == 254
    np.testing.assert_array_equal(fake.tri_mem[:words.size], words)


def test_trace_recovers_from_a_truncated_rays_frame(fake):
    rng = np.random.default_rng(9)
    fake.trace_fn = echo_trace
    fake.inject("drop", "RAYS")                 # the first RAYS frame never completes
    rays = random_rays(rng, 100)
    with Device(fake.url, timeout=2) as dev:
        check_echo(rays, dev.trace(rays))
        assert dev.retried >= 1


def test_trace_silent_device_fails_within_timeout(fake):
    rng = np.random.default_rng(9)
    fake.inject("drop", "RAYS", count=10**6)    # no RAYS frame ever completes
    with Device(fake.url, timeout=0.8) as dev:
        with pytest.raises(DeviceError, match=r"went quiet: no results and no answer naming "
                                              r"a damaged frame for --timeout 0.8 s; 0/100 "
                                              r"results arrived"):
            dev.trace(random_rays(rng, 100))


def test_trace_recovers_damaged_hits_frames(fake):
    rng = np.random.default_rng(10)
    fake.trace_fn = echo_trace
    fake.inject("corrupt", "HITS", direction="tx", count=3)
    rays = random_rays(rng, 50)
    with Device(fake.url, timeout=10) as dev:       # patience for a loaded machine
        check_echo(rays, dev.trace(rays))
        assert dev.bad_frames >= 1 and dev.retried >= 1


def test_trace_rejects_unknown_result_ids(fake):
    def wrong_ids(rays):
        hits = echo_trace(rays)
        hits["id"] += np.uint32(100000)
        return hits

    fake.trace_fn = wrong_ids
    with Device(fake.url, timeout=1) as dev:
        with pytest.raises(DeviceError, match="ids not outstanding"):
            dev.trace(random_rays(np.random.default_rng(11), 30))


# ---------------------------------------------------------------------------------- stats / reconnect


def test_stats_and_clear(fake):
    rng = np.random.default_rng(12)
    with Device(fake.url, timeout=2) as dev:
        dev.trace(random_rays(rng, 90))
        st = dev.stats(clear=True)
        assert set(st) == set(P.STATS_DTYPE.names)
        assert st["rays_in"] == 90 and st["hits_out"] == 90 and st["node_visits"] == 90
        assert dev.stats()["rays_in"] == 0


def test_reconnect_keeps_device_state(fake):
    words = np.arange(100, 400, dtype=np.uint32)
    with Device(fake.url, timeout=2) as dev:
        dev.write_mem("node", 0, words)
    with Device(fake.url, timeout=2) as dev:
        assert dev.info().name == "fake"
    assert fake.connections == 2
    np.testing.assert_array_equal(fake.node_mem[:300], words)


def test_trace_chunks_streams_in_order(fake):
    fake.trace_fn = echo_trace
    rng = np.random.default_rng(13)
    parts = [random_rays(rng, k) for k in (5, 70, 1, 33)]
    got = []
    with Device(fake.url, timeout=2) as dev:
        outs = list(dev.trace_chunks(iter(parts), progress=got.append))
    for r, h in zip(parts, outs):
        check_echo(r, h)
    assert sum(got) == sum(len(p) for p in parts)

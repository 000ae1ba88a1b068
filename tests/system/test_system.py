"""The whole device end to end: rtl/rtunit_top.v Verilated as the simulated board.

The board runs with its real UART RX/TX at the 'sim' board's clock-to-baud ratio, bridged to
TCP by sim/sim_main.cpp; the host talks to it through rtunit.link.device.Device on
``socket://127.0.0.1:PORT`` (the same pyserial path as a board's /dev/ttyUSB*). Results are
compared bit for bit with the golden model (rtunit.model.golden), which defines what the RTL must
compute, and the bunny render with Embree.

The simulator is built once per session (cached under build/sim/, shared with ``rtunit``'s
automatic simulator) and started once for this module. Run with ``-s`` to see the measured
cycles per ray (device STATS) and simulated cycles per second (harness stats).
"""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from rtunit import config
from rtunit.model import golden
from rtunit.renderer import cost, reference
from rtunit import protocol as P
from rtunit.model.bvh import scene_words
from rtunit.scenes.camera import frame_mesh, random_rays
from rtunit.link.device import Device, DeviceError, SceneTooBig
from rtunit.scenes.mesh import builtin, load_mesh
from rtunit.renderer.shade import normal_image
from rtunit.link.simulator import ROOT, Simulator, build_sim

TOP = ROOT / "rtl" / "rtunit_top.v"
pytestmark = pytest.mark.skipif(not TOP.exists(),
                                reason="rtl/rtunit_top.v does not exist yet (board top missing)")

BOARD = config.BOARDS["sim"]
PREC = config.precision(BOARD.precision)
FMT = PREC.fmt
ISECT = PREC.intersector            # the board's own (watertight on sim)
RTUNIT = [sys.executable, "-m", "rtunit"]


@pytest.fixture(scope="module")
def binary():
    """The simulated 'sim' board (same name and parameters as ``rtunit``'s own simulator)."""
    t0 = time.monotonic()
    b = build_sim(f"{BOARD.name}-{BOARD.precision}", BOARD.rtl_params())
    print(f"\n[system] simulator binary {b.parent.name} ready in {time.monotonic() - t0:.1f} s")
    return b


@pytest.fixture(scope="module")
def sim(binary):
    with Simulator(binary, clks_per_bit=BOARD.clks_per_bit) as s:
        yield s
    st = s.stats
    print(f"\n[system] module simulator: {st['cycles']:,} cycles simulated in "
          f"{st['wall_seconds']:.1f} s wall ({st['idle_seconds']:.1f} s idle); "
          f"{st['cycles_per_second'] / 1e6:.2f} M cycles/s while clocking; "
          f"framing errors {st['framing_errors']}")
    assert st["framing_errors"] == 0 and st["bytes_dropped"] == 0


@pytest.fixture
def dev(sim):
    with Device(sim.url, baud=BOARD.baud, timeout=20) as d:
        yield d


def upload(dev, mesh):
    info = dev.info()
    packed = scene_words(mesh, FMT, stack_depth=info.stack_depth, intersector=ISECT)
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
    return packed


def traced(dev, sim, recs, label):
    """Trace on the device; print board-time and simulator-speed figures; return hits, stats."""
    dev.stats(clear=True)
    s0 = sim.poll_stats()
    t0 = time.monotonic()
    hits = dev.trace(recs)
    wall = time.monotonic() - t0
    st = dev.stats()
    s1 = sim.poll_stats()
    n = len(recs)
    cyc = s1["cycles"] - s0["cycles"]
    busy_s = (s1["wall_seconds"] - s1["idle_seconds"]) - (s0["wall_seconds"] - s0["idle_seconds"])
    print(f"\n[system] {label}: {n} rays; device {st['busy_cycles'] / n:.0f} busy cycles/ray, "
          f"{st['cycles'] / n:.0f} cycles/ray incl. the {BOARD.baud} baud link "
          f"({n * BOARD.clock_hz / st['cycles']:,.0f} rays/s of board time at "
          f"{BOARD.clock_hz / 1e6:g} MHz); {st['node_visits'] / n:.1f} nodes, "
          f"{st['tri_tests'] / n:.1f} tri tests per ray; wall {wall:.2f} s, simulator "
          f"{cyc / max(busy_s, 1e-9) / 1e6:.2f} M cycles/s")
    return hits, st


def assert_bit_exact(hits, want):
    assert hits.dtype == P.HIT_DTYPE and hits.shape == want.shape
    for k in P.HIT_DTYPE.names:
        bad = np.flatnonzero(hits[k] != want[k])
        assert bad.size == 0, (f"{k} differs from the golden model for {bad.size} of "
                               f"{hits.size} rays, first ray {bad[:5]}: device "
                               f"{hits[bad[:5]]} golden {want[bad[:5]]}")


def special_rays(mesh, rng) -> np.ndarray:
    """Edge-case rays: axis-aligned (1/0 = inf in the slab test), signed zeros, a zero
    direction, NaN/inf components, rays starting inside the bounds, short [tmin, tmax]."""
    b = mesh.bounds()
    c = 0.5 * (b[0] + b[1])
    ext = float((b[1] - b[0]).max())
    rays = []
    for axis in range(3):
        for sgn in (1.0, -1.0):
            o = c.copy()
            o[axis] -= sgn * 2 * ext
            d = np.zeros(3)
            d[axis] = sgn
            rays.append([*o, *d, 0.0, np.inf])
            o2 = o.copy()
            o2[(axis + 1) % 3] = b[0][(axis + 1) % 3]     # grazing the bounding box face
            rays.append([*o2, *d, 0.0, np.inf])
    rays.append([*c, -0.0, 1.0, -0.0, 0.0, np.inf])        # from the centre, signed zeros
    rays.append([*c, 0.0, 0.0, 0.0, 0.0, np.inf])           # zero direction
    rays.append([np.nan, c[1], c[2], 1.0, 0.0, 0.0, 0.0, np.inf])
    rays.append([*(c - 2 * ext), np.inf, 1.0, 1.0, 0.0, np.inf])
    rays.append([*(c - 2 * ext), 1.0, 1.0, 1.0, 0.0, 0.0])  # empty interval
    inner = random_rays(mesh, 30, seed=int(rng.integers(1 << 30)), aimed=0.0, pad=-0.3)
    short = random_rays(mesh, 30, seed=int(rng.integers(1 << 30)))
    short[:, 6] = rng.uniform(0.0, 1.0, len(short))
    short[:, 7] = short[:, 6] + rng.uniform(0.0, 2.0, len(short))
    return np.concatenate([np.array(rays), inner, short])


# ------------------------------------------------------------------------------------ tests


def test_info_matches_board(dev):
    info = dev.info()
    want = dict(version=P.VERSION, exp_w=PREC.exp_w, man_w=PREC.man_w,
                intersector=P.INTERSECTOR[PREC.intersector], stack_depth=BOARD.stack_depth,
                node_capacity=BOARD.node_cap, tri_capacity=BOARD.tri_cap,
                clock_hz=BOARD.clock_hz, baud=BOARD.baud, ray_queue=BOARD.ray_queue,
                hit_queue=BOARD.hit_queue, max_payload=P.MAX_PAYLOAD)
    got = {k: getattr(info, k) for k in want}
    assert got == want
    assert info.name.startswith(PREC.name), info.name


@pytest.mark.parametrize("scene", ["sphere:2", "random:400"])
def test_trace_bit_exact_with_golden(dev, sim, scene):
    mesh = builtin(scene)
    packed = upload(dev, mesh)
    rng = np.random.default_rng(7)
    rays = np.concatenate([random_rays(mesh, 300, seed=11), special_rays(mesh, rng)])
    recs = golden.rays_to_words(rays, FMT)
    any_hit = rng.random(len(recs)) < 0.25                  # per-ray flag, mixed in one stream
    recs["flags"][any_hit] = P.RAY_ANY_HIT
    hits, st = traced(dev, sim, recs, f"{scene} ({packed.n_tris} tris)")
    want = golden.trace(packed.node_words, packed.tri_words, recs, FMT,
                        stack_depth=dev.last_info.stack_depth, intersector=ISECT)
    assert_bit_exact(hits, want)
    hit = (hits["flags"] & P.HIT_FLAG) != 0
    assert 0.1 * len(recs) < hit.sum() < len(recs)           # the rays test something
    # the device's counters agree with the per-ray step counts it reported (exactly when no
    # RAYS frame was sent again: a loaded machine can delay answers past the host's estimate,
    # and a re-traced ray counts twice)
    if dev.rays_sent == len(recs):
        assert st["rays_in"] == st["hits_out"] == len(recs)
        assert st["node_visits"] == int(hits["nodes"].astype(np.int64).sum())
        assert st["tri_tests"] == int(hits["tris"].astype(np.int64).sum())
    else:
        assert len(recs) <= st["rays_in"] <= dev.rays_sent
        assert st["node_visits"] >= int(hits["nodes"].astype(np.int64).sum())
    assert 0 < st["busy_cycles"] <= st["cycles"]


def test_scene_too_big_is_rejected(dev, sim):
    info = dev.info()
    n_tris = info.tri_capacity + 1
    before = sim.poll_stats()["bytes_from_host"]
    with pytest.raises(SceneTooBig) as e:
        dev.upload(np.zeros(P.NODE_WORDS, np.uint32), np.zeros(n_tris * P.TRI_WORDS, np.uint32),
                   1, n_tris)
    msg = str(e.value)
    assert "\n" not in msg and f"{n_tris} triangles" in msg and str(info.tri_capacity) in msg
    # refused before writing: nothing beyond a few small frames crossed the link
    assert sim.poll_stats()["bytes_from_host"] - before < 64
    # the device's own checks: SCENE beyond capacity, WRITE beyond the memory
    with pytest.raises(SceneTooBig, match="TOO_BIG"):
        dev.declare_scene(1, n_tris)
    with pytest.raises(SceneTooBig, match="TOO_BIG"):
        dev.declare_scene(info.node_capacity + 1, 1)
    with pytest.raises(DeviceError, match="OUT_OF_RANGE") as e:
        dev.write_mem("tri", info.tri_capacity * P.TRI_WORDS - 2, np.arange(4, dtype=np.uint32))
    assert "\n" not in str(e.value)
    # and it still works afterwards
    mesh = builtin("cube")
    packed = upload(dev, mesh)
    recs = golden.rays_to_words(random_rays(mesh, 50, seed=5), FMT)
    assert_bit_exact(dev.trace(recs), golden.trace(packed.node_words, packed.tri_words, recs,
                                                   FMT, intersector=ISECT))


def test_cli_against_simulated_board(binary, tmp_path):
    env = dict(os.environ, RTUNIT_PROGRESS="0")
    # `rtunit sim`: URL first on stdout, then serves until SIGINT
    # SIGINT back to its default in the child: a process started with it ignored (any
    # background job of a non-interactive shell, as CI scripts start make) keeps it ignored
    # through exec, and Python then installs no KeyboardInterrupt handler - Ctrl-C is what
    # this test means to send, and a terminal's Ctrl-C reaches a foreground job
    p = subprocess.Popen(RTUNIT + ["sim", "--board", BOARD.name], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
                         preexec_fn=functools.partial(signal.signal, signal.SIGINT,
                                                      signal.SIG_DFL))
    try:
        url = p.stdout.readline().strip()
        assert url.startswith("socket://127.0.0.1:"), url
        r = subprocess.run(RTUNIT + ["info", "--port", url], capture_output=True, text=True,
                           env=env, timeout=60)
        assert r.returncode == 0, r.stderr
        fields = dict(line.split(None, 1) for line in r.stdout.strip().splitlines())
        assert int(fields["tri_capacity"].split()[0]) == BOARD.tri_cap
        assert int(fields["baud"].split()[0]) == BOARD.baud
        out = tmp_path / "sphere.png"
        r = subprocess.run(RTUNIT + ["render", "sphere:2", "--size", "32x24", "--out", str(out),
                                     "--port", url], capture_output=True, text=True, env=env,
                           timeout=120)
        assert r.returncode == 0, r.stderr
        print(f"\n[system] rtunit render via rtunit sim: {r.stderr.strip()}")
    finally:
        p.send_signal(signal.SIGINT)
        try:
            rest, err = p.communicate(timeout=60)  # it exits in 0.3 s when run on its own
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate()
            pytest.fail("rtunit sim did not exit within 60 s of SIGINT")
    assert p.returncode == 0, err
    assert rest == ""                                  # the URL was the only stdout line
    assert "cycles" in err
    mesh = builtin("sphere:2")
    rays = frame_mesh(mesh, aspect=32 / 24).rays(32, 24)
    packed = scene_words(mesh, FMT, intersector=ISECT)
    res = golden.hits_from_words(golden.trace(packed.node_words, packed.tri_words,
                                              golden.rays_to_words(rays, FMT), FMT,
                                              intersector=ISECT), FMT)
    np.testing.assert_array_equal(np.asarray(Image.open(out)),
                                  normal_image(res["hit"], res["prim"], mesh, 32, 24))

    # no --port: the CLI starts (the cached build of) the board itself and stops it again
    assert Simulator(board=BOARD).binary == binary
    rays = random_rays(builtin("cube"), 64, seed=9)
    np.save(tmp_path / "rays.npy", rays.astype(np.float32))
    r = subprocess.run(RTUNIT + ["trace", "cube", "--rays", str(tmp_path / "rays.npy"),
                                 "--out", str(tmp_path / "h.npz")],
                       capture_output=True, text=True, env=env, timeout=180)
    assert r.returncode == 0, r.stderr
    assert "started simulated board" in r.stderr and "M cycles/s" in r.stderr
    got = np.load(tmp_path / "h.npz")
    packed = scene_words(builtin("cube"), FMT, intersector=ISECT)
    want = golden.hits_from_words(golden.trace(
        packed.node_words, packed.tri_words,
        golden.rays_to_words(rays.astype(np.float32).astype(np.float64), FMT), FMT,
        intersector=ISECT), FMT)
    for k in ("hit", "t", "u", "v", "prim"):
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)


@pytest.mark.slow
@pytest.mark.full           # the shared bunny (not part of the project; ~2 min)
def test_bunny_render_matches_embree(dev, sim, bunny_path, tmp_path):
    mesh = load_mesh(bunny_path)
    t0 = time.monotonic()
    packed = upload(dev, mesh)
    t_up = time.monotonic() - t0
    words = packed.node_words.size + packed.tri_words.size
    print(f"\n[system] bunny upload: {packed.n_tris} triangles, {packed.n_records} node records, "
          f"{4 * words / 1e6:.2f} MB in {t_up:.1f} s wall")
    w = h = 100
    rays = frame_mesh(mesh).rays(w, h)
    recs = golden.rays_to_words(rays, FMT)
    hits, _ = traced(dev, sim, recs, "bunny 100x100")
    res = golden.hits_from_words(hits, FMT)
    ref = reference.embree_trace(mesh, rays)
    same_mask = float(np.mean(res["hit"] == ref["hit"]))
    both = res["hit"] & ref["hit"]
    same_prim = float(np.mean(res["prim"][both] == ref["prim"][both]))
    print(f"[system] bunny vs Embree: hit mask agrees on {100 * same_mask:.2f}% of pixels, "
          f"prim on {100 * same_prim:.2f}% of the pixels both hit "
          f"({int(res['hit'].sum())} hit pixels)")
    assert 0.1 < res["hit"].mean() < 0.9
    assert same_mask >= 0.999
    assert same_prim >= 0.995
    # and the device is exactly the golden model on a real mesh
    assert_bit_exact(hits, golden.trace(packed.node_words, packed.tri_words, recs, FMT,
                                        intersector=ISECT))
    img = normal_image(res["hit"], res["prim"], mesh, w, h)
    assert np.all(img[~res["hit"].reshape(h, w)] == 0)


@pytest.mark.slow
@pytest.mark.parametrize("board_name", ["icebreaker", "ulx3s-85f", "ulx3s-85f-ebr"])
def test_board_models_are_the_boards(board_name):
    """``rtunit sim --board NAME`` is that board: its clock-to-baud ratio, capacities, queues
    and arithmetic in INFO, its core options (the iCEBreaker: no ray queue, rt_tri's register
    file in block RAM) in the RTL, and results bit for bit with the golden model (on the
    many-rays core, busy cycles within 15 % of the effects' cost model); a scene over its
    capacity is refused with both numbers."""
    b = config.BOARDS[board_name]
    prec = config.precision(b.precision)
    with Simulator(board=b) as s, Device(s.url, baud=b.baud, timeout=30) as d:
        info = d.info()
        assert (info.clock_hz, info.baud) == (b.clock_hz, b.baud)
        assert (info.node_capacity, info.tri_capacity) == (b.node_records(), b.tri_cap)
        assert (info.ray_queue, info.hit_queue) == (b.ray_queue, b.hit_queue)
        assert (info.exp_w, info.man_w, info.name) == (prec.exp_w, prec.man_w, prec.device_name)
        mesh = builtin("sphere:2")                      # fits the smallest board
        m, rays = mesh.device_frame(random_rays(mesh, 120, seed=21), prec.exp_w, prec.man_w)
        packed = scene_words(m, prec.fmt, stack_depth=info.stack_depth,
                             intersector=prec.intersector, quantized=prec.quantized)
        d.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
        recs = golden.rays_to_words(rays, prec.fmt)
        recs["flags"][::6] = P.RAY_ANY_HIT
        d.stats(clear=True)
        got = d.trace(recs)
        busy = d.stats()["busy_cycles"]
        want = golden.trace(packed.node_words, packed.tri_words, recs, prec.fmt,
                            stack_depth=info.stack_depth, intersector=prec.intersector,
                            quantized=prec.quantized)
        for k in P.HIT_DTYPE.names:
            assert np.array_equal(got[k], want[k]), k
        assert (want["flags"] & P.HIT_FLAG).any()
        if b.core == "mt":
            # the effects' cost model of rt_core_mt (fitted on cornell) predicts these rays
            est = cost.estimate_busy(b, len(recs), int(want["nodes"].sum()),
                                     int(want["tris"].sum()))
            assert busy == pytest.approx(est, rel=0.15), (busy, est)
        with pytest.raises(SceneTooBig, match=f"{info.tri_capacity} triangles"):
            big = info.tri_capacity + 1                 # refused before anything is written
            d.upload(packed.node_words, np.zeros(big * P.TRI_WORDS, np.uint32),
                     packed.n_records, big)

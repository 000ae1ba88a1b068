"""The frame unit on the simulated boards: rtl/rtunit_top.v with FRAME_UNIT = 1 Verilated,
driven through the link by Session.frame, against the golden model - the 'sim' board (rt_core,
one ray at a time) and the ULX3S-85F's many-rays build with the unit, config.ULX3S_85F_FRAME
(rt_core_mt, 32 rays in flight, results out of order, the record words on rt_rec_bram's word
port; 16 paths).

A small lit scene (a floor and a box under a point light, a spot and a directional light,
two materials, one emissive, a background): the device's image equals
rtunit.renderer.onchip.golden_frame bit for bit at 1 and 2 samples per pixel, jittered and at
the pixel centres, and under link faults (drop and flip 1e-3: every row arrives once, the
same bits); FSTATS's primary and shadow rays equal the model's counters and pixels_out the
pixels sent. On the many-rays board the reduced forms run (one image, the faults, host rays
beside a frame); the rest are its `full` forms.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rtunit
from rtunit import config
from rtunit.renderer import onchip
from rtunit.scenes.model import Light

BOARD = config.BOARDS["sim"]
MT_BOARD = config.ULX3S_85F_FRAME
pytestmark = pytest.mark.skipif(not BOARD.frame_unit, reason="the sim board has no frame unit")


def mt_marks(full: bool = False) -> list:
    """The marks of a test on the many-rays board (`full`: a long form)."""
    return [pytest.mark.skipif(not MT_BOARD.frame_unit or MT_BOARD.core != "mt",
                               reason="ULX3S_85F_FRAME has no frame unit on rt_core_mt"),
            pytest.mark.slow] + ([pytest.mark.full] if full else [])


def mt_param(*values, full: bool = False):
    """A parameter set on the many-rays board (`full`: a long form)."""
    return pytest.param(MT_BOARD, *values, marks=mt_marks(full), id="ulx3s-85f-frame")


def boards(full_on_mt: bool = False):
    """The boards a test runs on: 'sim', and the many-rays board (`full`: a long form)."""
    return pytest.mark.parametrize("board", ["sim", mt_param(full=full_on_mt)])


def lit_scene():
    """tests/host/test_frame_link.py's small scene (a floor and a box under a point light and
    a spot, two materials, one emissive, a background) plus a directional light."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "host"))
    from test_frame_link import small_scene

    sc = small_scene()
    sc.lights = list(sc.lights) + [Light("directional", intensity=0.8,
                                         direction=np.array([-0.3, -1.0, -0.2]))]
    return sc


@pytest.fixture(scope="module")
def scene():
    return lit_scene()


def golden(sess, scene, w, h, **kw):
    inp = onchip.frame_inputs(scene, sess.precision, w, h, stack_depth=sess.info.stack_depth,
                              **kw)
    return onchip.golden_frame(inp)


FRAMES = [(16, 12, 1, False), (12, 9, 2, True), (10, 8, 2, False)]


@pytest.mark.parametrize("board,w,h,spp,jitter", [
    *[("sim", *f) for f in FRAMES],
    *[mt_param(*f, full=i > 0) for i, f in enumerate(FRAMES)]])
def test_frame_equals_the_golden_frame(scene, board, w, h, spp, jitter):
    with rtunit.open(board=board) as sess:
        img, st = sess.frame(scene, (w, h), spp=spp, jitter=jitter, seed=7)
        ref = golden(sess, scene, w, h, spp=spp, jitter=jitter, seed=7)
    np.testing.assert_array_equal(img, ref.codes)
    f = st["fstats"]
    assert f["primary_rays"] == ref.stats["primary_rays"] == w * h * spp
    assert f["shadow_rays"] == ref.stats["shadow_rays"] > 0
    assert f["pixels_out"] == w * h + w * f["lines_resent"]
    assert f["frames"] == 1
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10      # lit, shadowed, background


@boards(full_on_mt=True)
def test_frame_under_link_faults_is_identical(scene, board):
    w, h = 16, 12
    with rtunit.open(board=board, link_faults="drop=1e-3,flip=1e-3,seed=3") as sess:
        img, st = sess.frame(scene, (w, h), spp=1, seed=7)
        ref = golden(sess, scene, w, h, spp=1, seed=7)
    np.testing.assert_array_equal(img, ref.codes)
    assert st["fstats"]["primary_rays"] == ref.stats["primary_rays"]
    assert st["fstats"]["shadow_rays"] == ref.stats["shadow_rays"]


@pytest.mark.parametrize("board,precision", [
    ("sim", "fp32"), pytest.param("sim", "fp16", marks=pytest.mark.full),
    mt_param("fp32", full=True)])
def test_frame_other_precisions(scene, board, precision):
    """The board built for another arithmetic (its own simulator build): Moller-Trumbore
    records (HIT_MT) in fp32, and fp16 (raygen's narrower pixel coordinates); on the
    many-rays board Moller-Trumbore (rt_core_mt's rt_tri_pipe)."""
    w, h = 12, 9
    with rtunit.open(board=board, precision=precision) as sess:
        img, st = sess.frame(scene, (w, h), spp=2, jitter=True, seed=11)
        ref = golden(sess, scene, w, h, spp=2, jitter=True, seed=11)
    np.testing.assert_array_equal(img, ref.codes)
    assert st["fstats"]["shadow_rays"] == ref.stats["shadow_rays"]


@boards(full_on_mt=True)
def test_host_rays_during_a_frame_then_abort(scene, board):
    """A FRAME left running (its rows unacknowledged: the window fills and rendering waits)
    while the host traces its own rays on the same core: the host's results are the golden
    model's; ABORT ends the frame (a LINE then finds none); the next frame is bit for bit.
    (On the many-rays core the host's rays and the frame's are in flight together.)"""
    from rtunit import protocol as P
    from rtunit.model import golden as G

    w, h = 16, 12
    with rtunit.open(board=board) as sess:
        sess.frame(scene, (w, h), spp=1, seed=7)          # the scene and the tables
        dev = sess.device
        inp = onchip.frame_inputs(scene, sess.precision, w, h, spp=2, jitter=True, seed=5,
                                  stack_depth=sess.info.stack_depth)
        fmt = inp.precision.fmt
        dev._send(P.FRAME_CMD["FRAME"], inp.req.tobytes() + inp.camera.tobytes())
        # camera rays of the same frame from the host, through the pixel centres
        cam = inp.camera[0]
        vec = lambda n: np.asarray(fmt.to_float(np.array(  # noqa: E731
            [int(cam[f"{n}_{k}"]) for k in "xyz"], dtype=np.uint64)), np.float64).reshape(3)
        ys, xs = np.mgrid[0:h, 0:w]
        d = (vec("c00")[None] + xs.reshape(-1, 1) * vec("du")[None]
             + ys.reshape(-1, 1) * vec("dv")[None])
        rays = np.zeros(len(d), P.RAY_DTYPE)
        for i, k in enumerate("xyz"):
            rays["o" + k] = int(cam[f"eye_{k}"])
            rays["d" + k] = fmt.from_float(d[:, i])
        rays["tmin"], rays["tmax"] = 0, fmt.pos_inf
        rays["id"] = np.arange(len(d))
        p = inp.packed
        want = G.trace(p.node_words, p.tri_words, rays, fmt, stack_depth=sess.info.stack_depth,
                       intersector=inp.precision.intersector)
        hits = dev.trace(rays)
        for k in P.HIT_DTYPE.names:
            np.testing.assert_array_equal(hits[k], want[k], err_msg=k)
        lines = [s for s in dev.strays if s[0] == P.FRAME_RESP["LINE"]]
        assert lines                                   # the frame was rendering meanwhile
        dev.abort()
        with pytest.raises(Exception, match="OUT_OF_RANGE"):
            dev._transact(P.FRAME_CMD["LINE"], np.array([(0, 0)], P.LINE_REQ_DTYPE).tobytes(),
                          answer=P.FRAME_RESP["LINE_ACK"])
        img, st = sess.frame(scene, (w, h), spp=2, jitter=True, seed=5)
        ref = onchip.golden_frame(inp)
    np.testing.assert_array_equal(img, ref.codes)


@boards(full_on_mt=True)
def test_a_frame_replaces_a_running_one(scene, board):
    """A FRAME sent while another renders (its window full, rays in the core, the scene and
    tables uploaded again with MEMCRC meanwhile) starts over: the new frame is bit for bit."""
    from rtunit import protocol as P
    import time

    w, h = 16, 12
    with rtunit.open(board=board) as sess:
        sess.frame(scene, (w, h), spp=1, seed=7)          # the scene and the tables
        old = onchip.frame_inputs(scene, sess.precision, w, h, spp=3, jitter=True, seed=9,
                                  stack_depth=sess.info.stack_depth)
        sess.device._send(P.FRAME_CMD["FRAME"], old.req.tobytes() + old.camera.tobytes())
        time.sleep(0.3)
        img, st = sess.frame(scene, (w, h), spp=2, jitter=True, seed=5)
        ref = golden(sess, scene, w, h, spp=2, jitter=True, seed=5)
    np.testing.assert_array_equal(img, ref.codes)

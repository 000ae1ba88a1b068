"""rtunit's Python API (rtunit.api): sessions on the simulator, a fake device and the golden
model; the device frame of narrow formats; the names the package exports."""

from __future__ import annotations

import importlib
import pkgutil

import numpy as np
import pytest

import rtunit
from rtunit import api
from rtunit.scenes.camera import frame_mesh, random_rays
from fakedev import FakeDevice
from rtunit.scenes.mesh import builtin


def test_exports_survive_importing_every_submodule():
    """``rtunit.open``/``render``/``trace`` stay the API functions even after every submodule
    (and subpackage) is imported: a submodule named like one would replace it."""
    for m in pkgutil.walk_packages(rtunit.__path__, "rtunit."):
        if not m.name.endswith("__main__"):
            importlib.import_module(m.name)
    assert rtunit.open is api.open and rtunit.render is api.render and rtunit.trace is api.trace


def test_simulator_is_stopped_on_exception():
    with pytest.raises(ZeroDivisionError):
        with rtunit.open() as s:
            sim = s.simulator
            assert sim.running and s.info.name == "fp32-watertight"   # the sim board's own
            1 / 0
    assert not sim.running


@pytest.mark.slow
def test_link_faults_are_survived_and_counted_by_the_session():
    """``open(link_faults=...)`` damages the simulated board's link both ways (seeded): the
    results still equal the golden model's, and ``link_stats`` counts the faults the simulator
    put in, the frames the driver sent again and the bytes it sent (after close too)."""
    mesh = builtin("sphere:1")
    rays = random_rays(mesh, 200, seed=3)
    with rtunit.open(link_faults="drop=2e-3,flip=2e-3,seed=4", timeout=60) as s:
        s.upload(mesh, progress=False)
        hits = s.trace(rays, progress=False)
        running = s.link_stats()
    with rtunit.open(golden=True) as g:
        g.upload(mesh, progress=False)
        want = g.trace(rays, progress=False)
    for k in api.HIT_KEYS:
        np.testing.assert_array_equal(hits[k], want[k], err_msg=k)
    done = s.link_stats()                              # from the stopped simulator's stats
    inj = done["injected"]
    assert inj["to_device"]["drop"] + inj["to_device"]["flip"] > 0, inj
    assert done["retried"] > 0 and done["sent_bytes"] >= running["sent_bytes"] > 0
    assert done["cycles"] >= running["cycles"] > 0
    assert set(done["frame_sizes"]) >= {"write", "rays"}


def test_simulate_starts_a_board_another_session_connects_to():
    """``api.simulate`` makes the simulated board without connecting; ``open(sim.url)`` then
    talks to it as to a board (no simulator of its own: no simulator figures)."""
    with api.simulate("sim") as sim:
        assert sim.running
        with rtunit.open(sim.url) as s:
            assert s.simulator is None and s.info.name == "fp32-watertight"
            assert s.link_stats()["sent_bytes"] > 0 and "injected" not in s.link_stats()
    assert not sim.running


def test_open_takes_a_board_and_refuses_misplaced_link_faults():
    import dataclasses

    from rtunit import config

    seq = dataclasses.replace(config.BOARDS["ulx3s-85f-ebr"], core="seq")
    with rtunit.open(golden=True, board=seq) as s:
        assert s.board is seq and s.device.board is seq
        s.upload(builtin("cube"), progress=False)
        s.trace(random_rays(builtin("cube"), 10, seed=1), progress=False)
        # the golden model has no link: nothing sent, nothing retried
        assert s.link_stats() == {"sent_bytes": 0, "retried": 0, "duplicates": 0,
                                  "bad_frames": 0, "frame_sizes": {}}
    for kw in ({"golden": True}, {"port": "socket://127.0.0.1:1"}):
        with pytest.raises(ValueError, match="link_faults"):
            rtunit.open(link_faults="drop=1e-3", **kw)
    with pytest.raises(ValueError, match="unknown board 'nope'; choose from .*ulx3s-85f-frame"):
        api.board_of("nope")
    # a build with the frame unit that is not yet its board's own configuration, by name
    assert api.board_of("ulx3s-85f-frame") is config.ULX3S_85F_FRAME
    assert config.board_names()[:len(config.BOARDS)] == list(config.BOARDS)


def test_mismatched_device_is_refused_and_closed():
    with FakeDevice(info={"exp_w": 5, "man_w": 10}) as f:
        with pytest.raises(api.ConfigurationError, match="fp32"):
            rtunit.open(f.url, precision="fp32")
        with rtunit.open(f.url) as s:                       # adopted: the device's own format
            assert s.precision.name == "fp16"
        assert f.connections == 2


def test_bad_inputs_are_one_line_errors():
    with rtunit.open(golden=True) as s:
        with pytest.raises(RuntimeError, match="upload"):
            s.trace(np.zeros((1, 8)))
        s.upload(builtin("cube"))
        for bad in (np.zeros((3, 7)), np.zeros((2, 8), np.int64)):
            with pytest.raises(ValueError, match=r"\(N, 8\)"):
                s.trace(bad)
        assert s.trace(np.zeros((0, 8)))["t"].shape == (0,)
    with pytest.raises(rtunit.MeshError):
        rtunit.as_mesh(42)
    with pytest.raises(ValueError, match="size"):
        rtunit.render("cube", size=(0, 4), golden=True)
    with pytest.raises(TypeError, match="open"):
        rtunit.trace("cube", np.zeros((1, 8)), prot="x")
    with pytest.raises(ValueError, match="no port"):
        rtunit.open("socket://127.0.0.1:1", golden=True)


@pytest.mark.parametrize("prec", ["fp16", "fp20"])
def test_narrow_format_frame_keeps_t_and_honours_tmax(prec):
    """A 2 cm scene in fp16/fp20: hits, primitives and t in the caller's units agree with fp32;
    a tmax just short of each hit turns it into a miss in both."""
    small = builtin("sphere:2")
    small.vertices *= 0.01
    rays = frame_mesh(small).rays(12, 12)
    with rtunit.open(golden=True, precision=prec) as n, rtunit.open(golden=True) as w:
        n.upload(small)
        w.upload(small)
        hn, hw = n.trace(rays), w.trace(rays)
        hit = hw["hit"]
        assert hit.sum() > 30 and (hn["hit"] == hit).all()
        # Moller-Trumbore's edge tolerance (docs/arithmetic.md) may give a ray next to an edge
        # the neighbouring face in a narrow format: a face sharing a vertex, never another one
        pn, pw = hn["prim"][hit], hw["prim"][hit]
        assert (pn == pw).mean() > 0.9
        for a, b in zip(pn[pn != pw], pw[pn != pw]):
            assert set(small.faces[a]) & set(small.faces[b]), (a, b)
        np.testing.assert_allclose(hn["t"][hit], hw["t"][hit], rtol=2 ** -7)
        short = rays.copy()
        short[hit, 7] = hw["t"][hit] * 0.9
        assert not n.trace(short)["hit"].any() and not w.trace(short)["hit"].any()


@pytest.mark.parametrize("prec,shift", [("fp24", 1e4), ("fp24", 1e5), ("fp32", 1e7)])
def test_scene_far_from_the_origin_keeps_its_hits(prec, shift):
    """A unit sphere far out (against its size, for the format's fraction bits): the session
    centres it (Mesh.device_transform) and it is hit where the float64 intersector hits it."""
    from rtunit.renderer.reference import mesh_f64

    far = builtin("sphere:2")
    far.vertices += shift
    rays = frame_mesh(far).rays(12, 12)
    ref = mesh_f64(far, rays)
    with rtunit.open(golden=True, precision=f"{prec}-watertight") as s:
        s.upload(far)
        h = s.trace(rays)
    assert ref["hit"].sum() > 30
    assert (h["hit"] == ref["hit"]).mean() > 0.97, (int(h["hit"].sum()), int(ref["hit"].sum()))


def test_one_shot_trace_and_golden_stats():
    mesh = builtin("sphere:1")
    rays = random_rays(mesh, 100, seed=5)
    hits, rep = rtunit.trace(mesh, rays, golden=True)
    assert rep["rays"] == 100 and rep["hits"] == int(hits["hit"].sum()) > 0
    assert rep["n_tris"] == mesh.n_tris
    with rtunit.open(golden=True) as s:
        s.upload((mesh.vertices, mesh.faces))
        again = s.trace(rays.astype(np.float32).astype(np.float64))
        st = s.stats(clear=True)
        assert st["node_visits"] == int(again["nodes"].sum()) and st["rays_in"] == 100
        assert s.stats()["rays_in"] == 0
    for k in api.HIT_KEYS:
        np.testing.assert_array_equal(hits[k], again[k], err_msg=k)


def test_render_in_bands_equals_render_at_once(monkeypatch):
    """A large image is traced a band of rows at a time (bounded memory); the image and the
    figures are those of one batch."""
    with rtunit.open(golden=True) as s:
        whole, st1 = s.render("sphere:1", size=(37, 23))
        monkeypatch.setattr(api, "RENDER_BAND_RAYS", 37 * 4)       # 4 rows per band: 6 bands
        banded, st2 = s.render("sphere:1", size=(37, 23))
    assert np.array_equal(whole, banded)
    assert st2["passes"][0]["rays"] == st1["passes"][0]["rays"] == 37 * 23
    assert st2["passes"][0]["hits"] == st1["passes"][0]["hits"] > 0


def test_golden_session_holds_the_golden_device():
    """A golden session traces through rtunit.link.golden.GoldenDevice, which answers as the
    board: its INFO, its capacity, golden.trace's results with the board's parameters."""
    from rtunit import config
    from rtunit.link.device import SceneTooBig
    from rtunit.link.golden import GoldenDevice
    from rtunit.model import golden

    mesh = builtin("sphere:2")
    rays = random_rays(mesh, 200, seed=4)
    with rtunit.open(golden=True, board="icebreaker") as s:
        assert isinstance(s.device, GoldenDevice) and s.golden
        assert s.info == s.device.info() and s.info.name == s.precision.device_name
        packed = s.upload(mesh)
        got = s.trace(rays)
        st = s.stats()
    b = config.BOARDS["icebreaker"]
    p = config.precision(b.precision)
    dev = GoldenDevice(b, p)
    dev.upload(packed.node_words, packed.tri_words, packed.n_records, packed.n_tris)
    recs = golden.rays_to_words(rays, p.fmt)
    want = golden.trace(packed.node_words, packed.tri_words, recs, p.fmt,
                        stack_depth=b.stack_depth, intersector=p.intersector,
                        quantized=p.quantized, step_budget=b.step_budget(p.device_name))
    assert np.array_equal(dev.trace(recs), want)
    assert st["rays_in"] == 200 and st["node_visits"] == int(got["nodes"].sum()) > 0
    assert st["cycles"] == 0
    with pytest.raises(SceneTooBig, match="icebreaker holds"):
        GoldenDevice("icebreaker").upload(*_too_big(b))


def _too_big(board):
    from rtunit import protocol as P

    n = board.tri_cap + 1
    return np.zeros(P.NODE_WORDS, np.uint32), np.zeros(n * P.TRI_WORDS, np.uint32), 1, n


def test_closed_session_says_it_is_closed():
    mesh = builtin("cube")
    s = rtunit.open(golden=True)
    s.upload(mesh)
    s.close()
    rays = random_rays(mesh, 4, seed=1)
    for call in (lambda: s.trace(rays), lambda: s.upload(mesh), lambda: s.stats()):
        with pytest.raises(RuntimeError, match="session is closed"):
            call()


def test_any_hit_must_be_a_bool():
    mesh = builtin("cube")
    with rtunit.open(golden=True) as s:
        s.upload(mesh)
        rays = random_rays(mesh, 4, seed=1)
        with pytest.raises(TypeError, match="any_hit"):
            s.trace(rays, any_hit="yes")
        assert s.trace(rays, any_hit=np.bool_(True))["hit"].shape == (4,)

"""The ``rtunit`` command line (rtunit.cli) against the pure-Python fake device.

Every device command runs with ``--port`` pointing at a FakeDevice whose trace function is the
golden model on the scene the CLI uploaded, so trace/render go through the real upload, credit
and HITS path in well under a second. The error tests check the contract: one line on stderr,
a non-zero exit status, and no output file (not even a temporary one) left behind.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from rtunit import config as cfg
from rtunit.model import golden
from rtunit import protocol as P
from rtunit.model.bvh import scene_words
from rtunit.scenes.camera import frame_mesh, random_rays
from rtunit.cli import main
from fakedev import FakeDevice
from rtunit.scenes.mesh import builtin
from rtunit.renderer.shade import normal_image
from rtunit.model.softfloat import FP32


@pytest.fixture
def fake():
    """A fake device that traces with the golden model against what was uploaded.

    A deep ray queue lets the host send full RAYS frames, so the golden model runs on fewer,
    larger batches (it is the slow part of these tests)."""
    with FakeDevice(info={"ray_queue": 128}) as f:
        f.trace_fn = lambda rays: golden.trace(f.scene()[0], f.scene()[1], rays, FP32)
        yield f


@pytest.fixture(autouse=True)
def no_progress(monkeypatch):
    monkeypatch.setenv("RTUNIT_PROGRESS", "0")


def run(capsys, *argv):
    """Run the CLI in-process; return (exit status, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as e:          # argparse usage errors
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, *words):
    assert code not in (0, None)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("rtunit: error:"), lines[0]
    for w in words:
        assert w in lines[0], lines[0]


def save_rays(tmp_path, rays, name="rays.npy"):
    p = tmp_path / name
    np.save(p, rays)
    return p


def expected(mesh, rays, any_hit=False, intersector="mt"):
    packed = scene_words(mesh, FP32, intersector=intersector)
    recs = golden.rays_to_words(rays, FP32, any_hit=any_hit)
    return golden.hits_from_words(golden.trace(packed.node_words, packed.tri_words, recs, FP32,
                                               intersector=intersector))


# ------------------------------------------------------------------------------ error paths


def test_bad_mesh_path(tmp_path, capsys, fake):
    rays = save_rays(tmp_path, random_rays(builtin("cube"), 8))
    out = tmp_path / "hits.npz"
    code, _, err = run(capsys, "trace", tmp_path / "nope.ply", "--rays", rays, "--out", out,
                       "--port", fake.url)
    assert_one_line_error(code, err, "nope.ply")
    assert not out.exists()
    assert fake.frames["WRITE"] == 0 and fake.frames["RAYS"] == 0


def test_unknown_builtin_scene(tmp_path, capsys, fake):
    out = tmp_path / "img.png"
    code, _, err = run(capsys, "render", "no_such_scene", "--size", "8x8", "--out", out,
                       "--port", fake.url)
    assert_one_line_error(code, err, "no_such_scene")
    assert not out.exists()


@pytest.mark.parametrize("bad", [np.zeros((5, 7)), np.zeros(8), np.zeros((4, 8), np.int32),
                                 np.zeros((0, 8))], ids=["5x7", "1d", "int32", "empty"])
def test_bad_rays_array(tmp_path, capsys, fake, bad):
    rays = save_rays(tmp_path, bad)
    out = tmp_path / "hits.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", rays, "--out", out, "--port", fake.url)
    assert_one_line_error(code, err, "rays")
    assert not out.exists()
    assert fake.frames["RAYS"] == 0


def test_rays_file_missing_or_not_npy(tmp_path, capsys, fake):
    out = tmp_path / "hits.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", tmp_path / "none.npy", "--out", out,
                       "--port", fake.url)
    assert_one_line_error(code, err, "none.npy")
    junk = tmp_path / "junk.npy"
    junk.write_bytes(b"this is not numpy")
    code, _, err = run(capsys, "trace", "cube", "--rays", junk, "--out", out, "--port", fake.url)
    assert_one_line_error(code, err, "junk.npy")
    assert not out.exists()


@pytest.mark.parametrize("size", ["100", "0x10", "10x0", "axb", "10x10x10", "9000x10", "-4x4"])
def test_bad_size(tmp_path, capsys, fake, size):
    out = tmp_path / "img.png"
    code, _, err = run(capsys, "render", "cube", "--size", size, "--out", out, "--port", fake.url)
    assert_one_line_error(code, err, "--size")
    assert not out.exists()
    assert fake.connections == 0


def test_usage_error_is_one_line(tmp_path, capsys):
    code, _, err = run(capsys, "trace", "cube", "--out", tmp_path / "x.npz")   # no --rays
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "--rays" in err


def test_unreachable_port(tmp_path, capsys):
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()                                         # nothing listens there now
    out = tmp_path / "img.png"
    code, _, err = run(capsys, "render", "cube", "--size", "4x4", "--out", out,
                       "--port", f"socket://127.0.0.1:{port}")
    assert_one_line_error(code, err, str(port))
    assert not out.exists()


def test_scene_too_big_for_device(tmp_path, capsys):
    with FakeDevice(info={"tri_capacity": 100}) as f:
        out = tmp_path / "img.png"
        code, _, err = run(capsys, "render", "sphere:2", "--size", "4x4", "--out", out,
                           "--port", f.url)
        assert f.frames["WRITE"] == 0
    assert_one_line_error(code, err, "320 triangles", "100 triangles")
    assert not out.exists()


def test_device_error_during_trace_writes_nothing(tmp_path, capsys, fake):
    fake.inject("error", "RAYS", status="BAD_LENGTH", count=10**6)   # every RAYS frame
    rays = save_rays(tmp_path, random_rays(builtin("cube"), 50))
    out = tmp_path / "hits.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", rays, "--out", out, "--port", fake.url,
                       "--timeout", "1")
    assert_one_line_error(code, err, "BAD_LENGTH")
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["rays.npy"]


def test_precision_mismatch_is_refused(tmp_path, capsys):
    with FakeDevice(info={"exp_w": 5, "man_w": 10}) as f:
        code, _, err = run(capsys, "render", "cube", "--size", "4x4", "--out",
                           tmp_path / "i.png", "--port", f.url, "--precision", "fp32")
    assert_one_line_error(code, err, "fp32")
    assert not (tmp_path / "i.png").exists()


def test_device_configuration_is_adopted_without_precision(tmp_path, capsys):
    """A board running fp16 (the iCEBreaker) renders without naming its precision."""
    with FakeDevice(info={"exp_w": 5, "man_w": 10}) as f:
        code, out, err = run(capsys, "render", "cube", "--size", "4x4", "--out",
                             tmp_path / "i.png", "--port", f.url)
    assert code == 0, err
    assert (tmp_path / "i.png").exists()


def test_unknown_device_format_is_one_line(tmp_path, capsys):
    with FakeDevice(info={"exp_w": 7, "man_w": 9}) as f:
        code, _, err = run(capsys, "render", "cube", "--size", "4x4", "--out",
                           tmp_path / "i.png", "--port", f.url)
    assert_one_line_error(code, err, "7-bit-exponent")


# ------------------------------------------------------------------------------ working paths


def test_info(capsys, fake):
    code, out, err = run(capsys, "info", "--port", fake.url)
    assert code == 0, err
    fields = dict(line.split(None, 1) for line in out.strip().splitlines())
    assert fields["name"] == "fake"
    assert fields["node_capacity"] == f"{fake.info['node_capacity']} node records"
    assert fields["ray_queue"].split()[0] == str(fake.info["ray_queue"])
    assert fields["precision"].startswith("fp32 (8-bit exponent, 23-bit fraction)")
    assert fields["intersector"] == "mt (Moller-Trumbore)"
    assert fields["clock_hz"] == "12000000 Hz (12 MHz)"
    assert int(fields["version"].split()[0]) == P.VERSION


def test_info_json(capsys):
    import json

    with FakeDevice(info={"exp_w": 6, "man_w": 13, "intersector": 1, "name": "fp20-watertight"}) \
            as f:
        code, out, err = run(capsys, "info", "--json", "--port", f.url)
    assert code == 0, err
    d = json.loads(out)
    assert d["precision"] == "fp20" and d["intersector"] == "watertight"
    assert d["tri_capacity"] == f.info["tri_capacity"] and d["baud"] == f.info["baud"]
    assert d["rays_per_frame"] == P.RAYS_PER_FRAME


@pytest.mark.parametrize("any_hit", [False, True])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_trace_matches_golden(tmp_path, capsys, fake, any_hit, dtype):
    mesh = builtin("sphere:1")
    rays = random_rays(mesh, 300, seed=3).astype(dtype)
    path = save_rays(tmp_path, rays)
    out = tmp_path / "sub" / "hits.npz"
    argv = ["trace", "sphere:1", "--rays", path, "--out", out, "--port", fake.url]
    code, stdout, err = run(capsys, *(argv + (["--any-hit"] if any_hit else [])))
    assert code == 0, err
    assert str(out) in stdout and "300 rays" in err
    assert fake.frames["RAYS"] >= 300 // P.RAYS_PER_FRAME
    got = np.load(out)
    assert set(got.files) >= {"hit", "t", "u", "v", "prim"}
    assert got["hit"].dtype == bool and got["prim"].dtype == np.int64
    for k in ("t", "u", "v"):
        assert got[k].dtype == np.float32 and got[k].shape == (300,)
    want = expected(mesh, rays.astype(np.float64), any_hit)
    for k in ("hit", "t", "u", "v", "prim", "nodes", "tris"):
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    assert 0 < got["hit"].sum() < 300
    assert np.all(np.isinf(got["t"][~got["hit"]])) and np.all(got["prim"][~got["hit"]] == -1)
    assert np.all(np.isfinite(got["t"][got["hit"]]))


def test_trace_overwrites_atomically(tmp_path, capsys, fake):
    mesh = builtin("cube")
    path = save_rays(tmp_path, random_rays(mesh, 20, seed=1))
    out = tmp_path / "hits.npz"
    out.write_bytes(b"old")
    code, _, err = run(capsys, "trace", "cube", "--rays", path, "--out", out, "--port", fake.url)
    assert code == 0, err
    assert np.load(out)["hit"].shape == (20,)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hits.npz", "rays.npy"]


def test_render_matches_golden_image(tmp_path, capsys, fake):
    mesh = builtin("sphere:2")
    out = tmp_path / "img.png"
    code, _, err = run(capsys, "render", "sphere:2", "--size", "24x16", "--out", out,
                       "--port", fake.url)
    assert code == 0, err
    img = np.asarray(Image.open(out))
    assert img.shape == (16, 24, 3) and img.dtype == np.uint8
    rays = frame_mesh(mesh, aspect=24 / 16).rays(24, 16)
    want = expected(mesh, rays)
    np.testing.assert_array_equal(img, normal_image(want["hit"], want["prim"], mesh, 24, 16))
    bg = ~want["hit"].reshape(16, 24)
    assert bg.any() and (~bg).any()
    assert np.all(img[bg] == 0)                        # black background
    assert np.all(img[~bg].max(axis=1) > 0)


def test_progress_bar_when_enabled(tmp_path, capsys, fake, monkeypatch):
    monkeypatch.setenv("RTUNIT_PROGRESS", "1")
    code, _, err = run(capsys, "render", "cube", "--size", "8x8", "--out", tmp_path / "c.png",
                       "--port", fake.url)
    assert code == 0
    assert "render rays:" in err and "64/64" in err and "upload words:" in err


def test_golden_mode_needs_no_device(tmp_path, capsys):
    mesh = builtin("cube")
    rays = random_rays(mesh, 40, seed=2)
    path = save_rays(tmp_path, rays)
    out = tmp_path / "g.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", path, "--out", out, "--golden")
    assert code == 0, err
    isect = cfg.precision(cfg.board("sim").precision).intersector     # the default board's
    assert isect == "watertight"
    np.testing.assert_array_equal(np.load(out)["t"], expected(mesh, rays, intersector=isect)["t"])


def test_invalid_rays_counted_flagged_and_refused_with_strict(tmp_path, capsys):
    """Invalid rays: one warning line naming them, misses flagged INVALID in the .npz, counted
    in the summary; --strict refuses them before tracing and writes nothing."""
    rays = random_rays(builtin("cube"), 10, seed=3)
    rays[2, 0] = np.nan                         # NaN origin
    rays[5, 3:6] = 0.0                          # zero direction
    rays[7, 6:8] = (5.0, 1.0)                   # tmin > tmax
    path = save_rays(tmp_path, rays)
    out = tmp_path / "g.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", path, "--out", out, "--golden")
    assert code == 0, err
    assert "3 invalid rays" in err and ": 2, 5, 7" in err
    assert "flags: 3 invalid, 0 overflow, 0 budget" in err
    got = np.load(out)
    inv = (got["flags"] & P.SPEC["hit_flags"]["INVALID"]) != 0
    assert inv.tolist() == [i in (2, 5, 7) for i in range(10)]
    assert not got["hit"][inv].any() and (got["nodes"][inv] == 0).all()
    out2 = tmp_path / "s.npz"
    code, _, err = run(capsys, "trace", "cube", "--rays", path, "--out", out2, "--golden",
                       "--strict")
    assert_one_line_error(code, err, "--strict: 3 invalid rays")
    assert not out2.exists()


def test_sim_unknown_board_is_usage_error(capsys):
    code, out, err = run(capsys, "sim", "--board", "no-such-board")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "no-such-board" in err


def test_render_checks_out_before_any_work(tmp_path, capsys):
    """An effect scene's --out is checked first (before loading or tracing), in one line."""
    d = tmp_path / "dir.png"
    d.mkdir()
    for argv in (["render", "cornell", "--golden", "--out", str(d)],
                 ["render", "cornell", "--golden"], ["render", "demo", "--golden"]):
        assert main(argv) == 1
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "None" not in err and ".tmp" not in err, err
        assert "--out" in err


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_timeout_must_be_positive(value, capsys):
    with pytest.raises(SystemExit) as e:
        main(["info", "--timeout", value])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--timeout" in err and "above 0" in err and "started" not in err


def test_toml_bound_message_names_only_its_bound(tmp_path):
    from rtunit.scenes import SceneError, load_scene

    p = tmp_path / "s.toml"
    p.write_text('[[mesh]]\nsource = "cube"\n[[light]]\ntype = "directional"\n'
                 'direction = [0, -1, 0]\nintensity = -5\n')
    with pytest.raises(SceneError) as e:
        load_scene(p)
    assert "None" not in str(e.value) and "-5" in str(e.value)

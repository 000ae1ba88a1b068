"""Frames on the chip over the link: Device.frame against the fake device's frame unit
(tests/fakedev.py: the golden model's frame in the line buffer's model), exactly once."""

from __future__ import annotations

import numpy as np
import pytest

from rtunit import protocol as P
from rtunit.link.device import Device, DeviceError
from rtunit.link.frames import decode_pixels
from rtunit.link.linebuf import pixels_per_line
from rtunit.model.frame import rgb565
from rtunit.renderer import onchip
from rtunit.scenes.builtin import _quad
from rtunit.scenes.model import CameraSpec, Light, Material, Options, SceneBuilder
from fakedev import FakeDevice


def small_scene():
    """A floor and a box under a point light and a spot: a few dozen triangles, so the golden
    frame is quick, with shadows, two materials and a background."""
    b = SceneBuilder("frame-test")
    floor = b.material(Material("floor", np.array([0.7, 0.7, 0.7])))
    red = b.material(Material("red", np.array([0.7, 0.1, 0.1]),
                              emissive=np.array([0.02, 0.0, 0.0])))
    b.add(*_quad((-2, 0, -2), (0, 0, 4), (4, 0, 0), n=2), floor)
    for p, eu, ev in (((-.5, 0, .5), (1, 0, 0), (0, 1, 0)), ((.5, 0, -.5), (-1, 0, 0), (0, 1, 0)),
                      ((-.5, 0, -.5), (0, 0, 1), (0, 1, 0)), ((.5, 0, .5), (0, 0, -1), (0, 1, 0)),
                      ((-.5, 1, .5), (1, 0, 0), (0, 0, -1))):
        b.add(*_quad(p, eu, ev, n=1), red)
    b.lights = [Light("point", intensity=6.0, position=np.array([1.5, 3.0, 1.5])),
                Light("spot", intensity=4.0, position=np.array([-2.0, 2.5, 2.0]),
                      direction=np.array([0.6, -0.7, -0.5]), inner_deg=20, outer_deg=35)]
    cam = CameraSpec(np.array([0.5, 2.2, 4.0]), np.array([0.0, 0.4, 0.0]), yfov_deg=50)
    return b.build(cam, Options(background=np.array([0.1, 0.2, 0.4]), ambient=0.05))


@pytest.fixture(scope="module")
def scene():
    return small_scene()


_GOLD: dict = {}


def gold(scene, w, h, **kw):
    """The frame's inputs and the golden frame (cached per size and options)."""
    key = (w, h, tuple(sorted(kw.items())))
    if key not in _GOLD:
        inp = onchip.frame_inputs(scene, "fp32", w, h, **kw)
        _GOLD[key] = inp, onchip.golden_frame(inp)
    return _GOLD[key]


def run_frame(fake, inp, timeout=10, **kw):
    with Device(fake.url, timeout=timeout) as dev:
        p = inp.packed
        dev.upload(p.node_words, p.tri_words, p.n_records, p.n_tris)
        before = dev.frame_stats()
        img = dev.frame(inp.req, inp.camera, inp.lights, inp.materials, inp.tri_mat, **kw)
        after = dev.frame_stats()
        return img, {k: after[k] - before[k] for k in after}, dict(dev.last_frame), dev


def test_frame_equals_the_golden_codes_and_rows_are_split(scene):
    """A row longer than one payload leaves in pieces split at x0; the image equals
    render_frame's codes bit for bit, every pixel sent once, no row resent."""
    w, h = pixels_per_line(0) + 22, 5
    inp, g = gold(scene, w, h)
    seen = []
    with FakeDevice() as fake:
        img, st, rep, _ = run_frame(fake, inp, progress=seen.append)
    assert img.dtype == np.uint8 and img.shape == (h, w, 3)
    np.testing.assert_array_equal(img, g.codes)
    assert g.codes.std() > 10            # a real image: lit, shadowed and background pixels
    # no link damage: a row is sent again only if a quiet spell made the host ask (a loaded
    # machine), never for a gap
    assert st["lines_resent"] <= rep["probes"] and st["frames"] == 1
    assert st["pixels_out"] == w * (h + st["lines_resent"])
    assert st["primary_rays"] == g.stats["primary_rays"] == w * h
    assert st["shadow_rays"] == g.stats["shadow_rays"] > 0
    assert rep["lines"] == 2 * (h + st["lines_resent"])
    assert rep["duplicates"] == 2 * st["lines_resent"]
    assert sum(seen) == w * h


@pytest.mark.parametrize("faults,w,h", [("drop=1e-3,flip=1e-3,seed=5", 96, 24),
                                        ("drop=2e-3,flip=2e-3,dup=1e-3,garbage=5e-4,seed=7",
                                         48, 30)])
def test_frame_is_identical_under_link_faults(scene, faults, w, h):
    """Bytes dropped, flipped (and harsher: duplicated, garbage) both ways: every pixel still
    arrives once with the fault-free bits; rows were asked for and sent again. (A LINE frame
    is one row, up to a payload: the harsher link gets narrower rows, or few would pass.)"""
    inp, g = gold(scene, w, h)
    with FakeDevice(link_faults=faults) as fake:
        img, st, rep, dev = run_frame(fake, inp, timeout=20)
        inj = fake.injected
    np.testing.assert_array_equal(img, g.codes)
    assert inj["tx"]["drop"] + inj["tx"]["flip"] > 0 and inj["rx"]["bytes"] > 0
    assert st["lines_resent"] > 0 and rep["wants"] > 0
    assert st["pixels_out"] > w * h and st["frames"] == 1


def test_rgb565_frame(scene):
    w, h = 40, 12
    inp, g = gold(scene, w, h, rgb565=True)
    with FakeDevice() as fake:
        img, st, rep, _ = run_frame(fake, inp)
    assert img.shape == (h, w, 3)
    np.testing.assert_array_equal(rgb565(img), rgb565(g.codes))          # the device's bits
    raw = rgb565(g.codes).astype("<u2").view(np.uint8).reshape(h, w * 2)
    np.testing.assert_array_equal(img, decode_pixels(raw, w, P.FRAME_FLAGS["RGB565"]))
    assert st["pixels_out"] == w * (h + st["lines_resent"]) and rep["lines"] >= h


def test_lost_last_line_is_recovered(scene):
    """The last LINE frame is lost: nothing later shows the gap, so the host asks after a
    quiet spell; the row is sent again once."""
    w, h = 16, 6
    inp, g = gold(scene, w, h)

    def last(pay):
        hdr = np.frombuffer(pay[:P.LINE_HDR_DTYPE.itemsize], P.LINE_HDR_DTYPE)[0]
        return int(hdr["y"]) == h - 1

    with FakeDevice() as fake:
        fake.inject("drop", "LINE", direction="tx", match=last)
        img, st, rep, _ = run_frame(fake, inp)
    np.testing.assert_array_equal(img, g.codes)
    assert st["lines_resent"] >= 1 and rep["probes"] >= 1, (st, rep)


def test_lost_frame_lost_acks_and_a_damaged_line_are_recovered(scene):
    w, h = 16, 9
    inp, g = gold(scene, w, h)
    with FakeDevice(frame_caps={"line_window": 2}) as fake:
        fake.inject("drop", "FRAME")                  # the first FRAME never arrives
        fake.inject("drop", "LINE", count=3)          # nor the first three LINE requests
        fake.inject("corrupt", "LINE", direction="tx",
                    match=lambda pay: pay[1] == 2)    # row 2's LINE frame fails its CRC
        img, st, rep, _ = run_frame(fake, inp)
    np.testing.assert_array_equal(img, g.codes)
    assert rep["frames_sent"] == 2 and st["lines_resent"] >= 1 and st["frames"] == 1


def test_slow_rows_wait_for_the_window(scene):
    """Rows that take a while each (the window paces rendering): no row is lost or asked for
    twice needlessly, every pixel once."""
    w, h = 12, 10
    inp, g = gold(scene, w, h)
    with FakeDevice(row_latency=0.03, frame_caps={"line_window": 2}) as fake:
        img, st, rep, _ = run_frame(fake, inp)
        assert fake.linebuf.base == h and not fake.linebuf.active
    np.testing.assert_array_equal(img, g.codes)
    assert st["pixels_out"] == w * h + w * st["lines_resent"]


def test_frame_beyond_the_caps_is_one_line(scene):
    inp, _ = gold(scene, 24, 4)
    with FakeDevice(frame_caps={"max_width": 16}) as fake:
        with pytest.raises(DeviceError, match=r"OUT_OF_RANGE") as e:
            run_frame(fake, inp)
    msg = str(e.value)
    assert "\n" not in msg and "24x4" in msg and "frame_caps" in msg


def test_device_without_the_frame_unit_is_one_line(scene):
    inp, _ = gold(scene, 24, 4)
    with FakeDevice(frame_unit=False) as fake, Device(fake.url, timeout=3) as dev:
        assert dev.has_frame_unit() is False
        with pytest.raises(DeviceError, match="no frame unit") as e:
            dev.frame(inp.req, inp.camera)
        assert "\n" not in str(e.value)
        with pytest.raises(DeviceError, match="no frame unit"):
            dev.frame_stats()


def test_tables_are_written_and_checked(scene):
    inp, _ = gold(scene, 8, 4)
    with FakeDevice() as fake, Device(fake.url, timeout=3) as dev:
        assert dev.has_frame_unit() is True
        dev.upload_tables(inp.lights, inp.materials, inp.tri_mat)
        assert dev.verified_tables is True
        n = len(inp.tri_mat)
        np.testing.assert_array_equal(np.frombuffer(fake.tmat_mem.tobytes(), np.uint8)[:n],
                                      inp.tri_mat)
        got = np.frombuffer(fake.light_mem[:len(inp.lights) * P.LIGHT_WORDS].tobytes(),
                            P.LIGHT_DTYPE)
        assert got.tobytes() == inp.lights.tobytes()


def test_session_frame_on_the_fake_and_the_golden_device(scene):
    """Session.frame: a Scene in, the golden image and FSTATS out, on a device with the frame
    unit and on the golden model alike; a device without the unit is one line."""
    import rtunit

    w, h = 20, 8
    _, g = gold(scene, w, h)
    with FakeDevice() as fake, rtunit.open(port=fake.url, timeout=5) as s:
        img, st = s.frame(scene, (w, h), progress=False)
        np.testing.assert_array_equal(img, g.codes)
        fs = st["fstats"]
        assert fs["pixels_out"] == w * (h + fs["lines_resent"]) and fs["frames"] == 1
        assert st["fstats"]["primary_rays"] == w * h and st["n_tris"] == len(scene.mesh.faces)
        assert st["link"]["lines"] >= h
    with rtunit.open(golden=True) as s:
        img, st = s.frame(scene, (w, h))
        np.testing.assert_array_equal(img, g.codes)
        assert st["fstats"]["shadow_rays"] == g.stats["shadow_rays"]
    with FakeDevice(frame_unit=False) as fake, rtunit.open(port=fake.url, timeout=5) as s:
        with pytest.raises(DeviceError, match="no frame unit") as e:
            s.frame(scene, (w, h))
        assert "\n" not in str(e.value)


SCENE_TOML = """
[options]
size = [16, 8]
background = [0.1, 0.2, 0.4]
[camera]
eye = [0.5, 2.2, 4.0]
target = [0, 0.4, 0]
fov = 50
[materials.red]
base_color = [0.7, 0.1, 0.1]
[[mesh]]
source = "cube"
material = "red"
scale = 0.5
translate = [0, 0.5, 0]
[[mesh]]
source = "grid:2"
scale = 2
[[light]]
type = "point"
position = [1.5, 3.0, 1.5]
intensity = 6.0
"""


def test_render_json_says_where_each_pass_runs(tmp_path, capsys):
    """``rtunit render --json``: on a device with the frame unit the scene's primary and
    shadow passes run on the chip (FSTATS counts, pixels on the link); without the unit (the
    golden model's boards, a device without it), for passes the unit has no program for, and
    in ``--plan``, on the host; the PNG is the golden frame in the first case."""
    import json

    from PIL import Image

    from rtunit.cli import main
    from rtunit.scenes import load_scene

    p = tmp_path / "s.toml"
    p.write_text(SCENE_TOML)
    out = tmp_path / "chip.png"
    with FakeDevice() as fake:
        assert main(["render", str(p), "--port", fake.url, "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert [(q["name"], q["where"]) for q in res["passes"]] == [("primary", "chip"),
                                                                 ("shadow", "chip")]
    assert res["passes"][0]["rays"] == 16 * 8 and res["passes"][1]["rays"] > 0
    assert res["passes"][0]["link_bytes"] > 16 * 8 * 3 and res["out"] == str(out)
    assert res["board_s"] == pytest.approx(sum(q["board_s"] for q in res["passes"]))
    gold_img = onchip.golden_frame(onchip.frame_inputs(load_scene(str(p)), "fp32", 16, 8)).codes
    np.testing.assert_array_equal(np.asarray(Image.open(out).convert("RGB")), gold_img)

    import rtunit
    from rtunit.cli.render import chip_blocker

    scene = load_scene(str(p))
    with FakeDevice(frame_unit=False) as fake, rtunit.open(port=fake.url, timeout=5) as s:
        assert "no frame unit" in chip_blocker(scene, s, 16, 8)
    with FakeDevice() as fake, rtunit.open(port=fake.url, timeout=5) as s:
        assert chip_blocker(scene, s, 16, 8) is None
        assert "exceeds" in chip_blocker(scene, s, P.FRAME_CAPS["max_width"] + 1, 8)
        assert "reflection" in chip_blocker(onchip.cornell_frame_scene(), s, 16, 8)
    assert main(["render", str(p), "--golden", "--out", str(tmp_path / "h.png"),
                 "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert {q["where"] for q in res["passes"]} == {"host"}
    prim = next(q for q in res["passes"] if q["name"] == "primary")
    assert prim["rays"] == 16 * 8
    assert prim["link_bytes"] >= 16 * 8 * (P.RAY_DTYPE.itemsize + P.HIT_DTYPE.itemsize)

    assert main(["render", str(p), "--plan", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["out"] is None and {q["where"] for q in res["passes"]} == {"host"}
    assert res["board_s"] > 0


def test_a_device_that_sends_no_rows_is_a_one_line_timeout(scene):
    """Every LINE frame lost (the device answers the probes, but no row comes): after
    --timeout without a LINE frame the host gives up, in one line naming the rows it has."""
    inp, _ = gold(scene, 8, 4)
    with FakeDevice() as fake:
        fake.inject("drop", "LINE", direction="tx", count=10**6)     # LINE_ACKs pass
        with pytest.raises(DeviceError, match="went quiet") as e:
            run_frame(fake, inp, timeout=1.5)
    assert "\n" not in str(e.value) and "0/4 rows" in str(e.value)

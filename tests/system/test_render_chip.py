"""``rtunit render`` of a lit scene on the simulated board's frame unit, as a user runs it.

A TOML scene and a glTF scene (KHR_lights_punctual), each with a point and a spot light and
only diffuse materials: the CLI renders both passes on the chip (the JSON says ``chip`` for
each), the device's counters agree (FSTATS made one primary ray per pixel; STATS counted no
ray from the link: none crossed it), the PNG equals the golden model's frame bit for bit,
and a board behind a damaged link (drop and flip 1e-3 per byte) writes the same PNG.
"""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest
from PIL import Image

import rtunit
from rtunit import config
from rtunit.api import simulate
from rtunit.cli import main
from rtunit.renderer import onchip
from rtunit.scenes import load_scene

from gltfdoc import block, quad, write_gltf

BOARD = config.BOARDS["sim"]
pytestmark = pytest.mark.skipif(not BOARD.frame_unit, reason="the sim board has no frame unit")

W, H = 20, 14

SCENE_TOML = textwrap.dedent("""\
    [options]
    ambient = 0.05
    background = [0.1, 0.1, 0.15]
    [camera]
    eye = [0, 1.2, 3]
    target = [0, 0.3, 0]
    fov = 40
    [materials.floor]
    base_color = [0.7, 0.7, 0.7]
    [materials.clay]
    base_color = [0.8, 0.5, 0.3]
    [materials.glow]
    base_color = [0.2, 0.2, 0.2]
    emissive = [1.5, 1.2, 0.4]
    [[mesh]]
    source = "grid:6"
    material = "floor"
    scale = 1.5
    [[mesh]]
    source = "sphere:1"
    material = "clay"
    scale = 0.45
    translate = [-0.3, 0.45, 0]
    [[mesh]]
    source = "cube"
    material = "glow"
    scale = 0.15
    translate = [0.6, 0.15, 0.4]
    [[light]]
    type = "point"
    position = [0.8, 1.6, 1.0]
    intensity = 2.5
    [[light]]
    type = "spot"
    position = [-1.2, 1.8, 0.8]
    direction = [0.8, -1.2, -0.5]
    inner_angle = 15
    outer_angle = 30
    intensity = 4
    """)


def _gltf(path):
    """A glTF 2.0 file: a floor quad and a raised block under a KHR_lights_punctual point
    light and spot light (the spot shines down its node's -Z, turned to point down), a
    perspective camera node."""
    down = [-0.7071068, 0, 0, 0.7071068]          # -Z turned to -Y (x-axis rotation, -90 deg)
    return write_gltf(
        path,
        meshes=[("floor", *quad(), 0), ("block", *block((-0.4, 0.0, -0.4), (0.4, 0.6, 0.4)), 1)],
        lights=[{"type": "point", "color": [1, 0.9, 0.8], "intensity": 3.0},
                {"type": "spot", "color": [0.8, 0.9, 1.0], "intensity": 6.0,
                 "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}],
        nodes=[
            {"name": "floor", "mesh": 0},
            {"name": "block", "mesh": 1, "translation": [0.3, 0, 0]},
            {"name": "lamp", "translation": [-0.8, 1.5, 0.8],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "spot", "translation": [0.3, 2.0, 0.0], "rotation": down,
             "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"name": "cam", "camera": 0, "translation": [0, 1.0, 3.5]},
        ],
        cameras=[{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
        materials=[
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1],
                                                       "metallicFactor": 0.0}},
            {"name": "block", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.5, 0.8, 1],
                                                       "metallicFactor": 0.0}}])


@pytest.fixture(params=["toml", "gltf"])
def scene_file(request, tmp_path):
    if request.param == "toml":
        p = tmp_path / "lit.toml"
        p.write_text(SCENE_TOML)
        return p
    return _gltf(tmp_path / "lit.gltf")


def _golden_codes(path, board=BOARD) -> np.ndarray:
    s = load_scene(str(path))
    return onchip.golden_frame(onchip.frame_inputs(s, board.precision.split("-")[0], W, H,
                                                   stack_depth=board.stack_depth)).codes


def _render(capsys, path, out, *extra, timeout=60) -> dict:
    """``rtunit render PATH --json`` in-process; its JSON object. (A command's first
    retransmission waits a quarter of --timeout before its round trip is measured: behind a
    damaged link a shorter one keeps the test quick.)"""
    code = main(["render", str(path), "--size", f"{W}x{H}", "--out", str(out), "--json",
                 "--timeout", str(timeout), *extra])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    return json.loads(cap.out)


def test_render_of_a_lit_scene_runs_on_the_chip(scene_file, tmp_path, capsys):
    s = load_scene(str(scene_file))
    assert sorted(li.kind for li in s.lights) == ["point", "spot"]
    out = tmp_path / "chip.png"
    res = _render(capsys, scene_file, out)
    assert [(q["name"], q["where"]) for q in res["passes"]] == [("primary", "chip"),
                                                                ("shadow", "chip")]
    assert res["passes"][0]["rays"] == W * H and res["passes"][1]["rays"] > 0
    assert res["board_s"] > 0 and res["out"] == str(out)
    img = np.asarray(Image.open(out).convert("RGB"))
    gold = _golden_codes(scene_file)
    np.testing.assert_array_equal(img, gold)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10      # lit, shadowed, background


@pytest.mark.slow
def test_render_on_the_85f_frame_build_by_name(tmp_path, capsys):
    """``--board ulx3s-85f-frame``: the 85F's many-rays build with the frame unit
    (config.FRAME_BUILDS), simulated, renders the same PNG as its golden model."""
    p = tmp_path / "lit.toml"
    p.write_text(SCENE_TOML)
    res = _render(capsys, p, tmp_path / "mt.png", "--board", "ulx3s-85f-frame")
    assert [(q["name"], q["where"]) for q in res["passes"]] == [("primary", "chip"),
                                                                ("shadow", "chip")]
    img = np.asarray(Image.open(tmp_path / "mt.png").convert("RGB"))
    np.testing.assert_array_equal(img, _golden_codes(p, config.ULX3S_85F_FRAME))


def test_chip_frame_counters_say_no_ray_crossed_the_link(tmp_path):
    p = tmp_path / "lit.toml"
    p.write_text(SCENE_TOML)
    with rtunit.open(board="sim") as sess:
        sess.stats(clear=True)
        img, st = sess.frame(load_scene(str(p)), (W, H))
    assert st["link_rays"] == 0
    assert st["fstats"]["primary_rays"] == W * H
    assert st["fstats"]["pixels_out"] >= W * H
    # the link carried the frame request and pixels: far less than a host pass's rays and hits
    from rtunit.cli.render import host_link_bytes

    assert 3 * W * H <= st["link_bytes"] < host_link_bytes(W * H) // 4


@pytest.mark.slow
def test_render_behind_a_damaged_link_writes_the_same_png(tmp_path, capsys):
    p = tmp_path / "lit.toml"
    p.write_text(SCENE_TOML)
    with simulate("sim", link_faults="drop=1e-3,flip=1e-3,seed=5") as sim:
        res = _render(capsys, p, tmp_path / "faults.png", "--port", sim.url, timeout=20)
    assert {q["where"] for q in res["passes"]} == {"chip"}
    img = np.asarray(Image.open(tmp_path / "faults.png").convert("RGB"))
    np.testing.assert_array_equal(img, _golden_codes(p))


@pytest.mark.slow
def test_board_time_figures_are_what_the_device_counted(tmp_path):
    """docs/performance.md's frame rows (rtunit.measure.frame.board_time, ``make bench``): a
    small frame on the simulated board, its figures from the device's own counters and
    consistent with each other, the image the golden model's."""
    from rtunit.measure.frame import BOARD_TIME_HEAD, board_time, board_time_row

    p = tmp_path / "lit.toml"
    p.write_text(SCENE_TOML)
    r = board_time("sim", str(p), (16, 12))
    assert r["bit_exact"] and r["link_rays"] == 0
    assert r["primary_rays"] == 16 * 12 and r["shadow_rays"] > 0
    assert r["cycles"] > 0 and r["board_s"] == pytest.approx(r["cycles"] / r["clock_hz"])
    assert r["rx_bytes"] >= 16 * 12 * 3 and r["tx_bytes"] > 0
    assert r["link_s"] == pytest.approx(max(r["tx_bytes"], r["rx_bytes"]) * 10 / r["baud"])
    assert 0 < r["link_share"] < 1          # the sequential core, not the link, sets the time
    assert r["rays_per_s"] * r["board_s"] == pytest.approx(r["primary_rays"] + r["shadow_rays"])
    row = board_time_row(r)
    assert row.count("|") == BOARD_TIME_HEAD.splitlines()[0].count("|") and "| yes |" in row
    with pytest.raises(ValueError, match="no frame unit"):
        board_time("icebreaker", "room", (4, 4))

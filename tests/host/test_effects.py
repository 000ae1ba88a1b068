"""Scenes with lights and materials, the pass planner, and the effects (rtunit.scenes,
rtunit.renderer).

Most tests trace with the float64 Embree reference or the bit-exact golden model (which the
RTL matches bit for bit, tests/rtl/test_rt_core.py); the tests marked by the ``sim`` fixture run
the real RTL in the simulated board and check the passes against the device's STATS counters.
Images are small (32x24 .. 64x48) to keep the suite short.
"""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from rtunit import config
from rtunit.cli import main
from rtunit.renderer import cost
from rtunit.measure.plan import check_counts
from rtunit.renderer.passes import MIN_WEIGHT, Renderer, plan, to_srgb8
from rtunit.api import GoldenTracer
from rtunit.renderer.tracers import EmbreeTracer, ReferenceTracer
from rtunit.scenes import SceneError, load_scene
from rtunit.scenes.model import face_normals
from rtunit.renderer.shade import psnr
from rtunit.link.simulator import ROOT

from gltfdoc import quad, write_gltf

W, H = 32, 24


def render(scene, tracer=None, w=W, h=H, precision="fp32"):
    r = Renderer(scene, tracer or ReferenceTracer(scene.mesh), precision, w, h)
    return r.render(), r


def toml_scene(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


NO_LIGHT = """
    [options]
    size = [32, 24]
    ambient = 1.0
    [materials.red]
    base_color = [0.8, 0.2, 0.2]
    [[mesh]]
    source = "cube"
    material = "red"
    [[mesh]]
    source = "grid:4"
    scale = 4
    translate = [0, -1, 0]
"""


def primary_hits(scene, w=W, h=H):
    """Embree primary hits: (camera rays, result)."""
    rays = scene.camera.rays(w, h)
    res, _ = EmbreeTracer(scene.mesh).trace(rays, False)
    return rays, res


# ------------------------------------------------------------------------------- planning


def test_plan_follows_the_scene(tmp_path):
    assert plan(load_scene("cornell")) == ["primary", "shadow", "reflection", "refraction"]
    assert plan(load_scene("ground")) == ["primary", "shadow"]
    assert plan(load_scene("ground:mirror")) == ["primary", "shadow", "reflection"]
    assert plan(load_scene(toml_scene(tmp_path, NO_LIGHT))) == ["primary"]
    s = load_scene("cornell")
    s.options.ao_samples, s.options.indirect = 2, True
    assert plan(s) == ["primary", "shadow", "reflection", "refraction", "ao", "indirect"]
    s.options.max_depth = 0
    assert plan(s) == ["primary", "shadow", "ao"]
    # a perfect mirror has no diffuse part: a light alone calls for no shadow pass
    chrome = toml_scene(tmp_path, """
        [materials.chrome]
        metallic = 1.0
        roughness = 0.0
        [[mesh]]
        source = "sphere:1"
        material = "chrome"
        [[light]]
        type = "point"
        position = [0, 3, 0]
    """, "chrome.toml")
    assert plan(load_scene(chrome)) == ["primary", "reflection"]


def test_no_light_and_no_specular_trace_only_what_is_planned(tmp_path):
    img, r = render(load_scene(toml_scene(tmp_path, NO_LIGHT)), GoldenTracer(
        load_scene(toml_scene(tmp_path, NO_LIGHT)).mesh))
    assert list(r.records) == ["primary"] and r.records["primary"].rays == W * H
    _, r = render(load_scene("ground"))
    assert set(r.records) == {"primary", "shadow"}


def test_secondary_rays_only_from_hits_that_need_them():
    """max_depth 1: one reflection ray per mirror or glass primary hit, one refraction ray per
    glass hit without total internal reflection, shadow rays only from surfaces facing a
    light sample."""
    s = load_scene("cornell")
    s.options.max_depth = 1
    rays, res = primary_hits(s)
    kinds = s.kinds()[np.where(res["hit"], res["prim"], 0)]
    mirror = res["hit"] & (kinds == "mirror")
    glass = res["hit"] & (kinds == "glass")
    _, r = render(s)
    assert r.records["reflection"].rays == mirror.sum() + glass.sum()
    assert 0 < r.records["refraction"].rays <= glass.sum()
    # primary only: shadow rays at most one per light sample from each diffuse hit below
    # the light (the ceiling faces away from the downward-emitting area light; mirror and
    # glass hits have no diffuse part)
    diffuse = res["hit"] & (kinds == "diffuse")
    n = s.lights[0].n_samples
    s2 = load_scene("cornell")
    s2.options.max_depth = 0
    _, r0 = render(s2)
    p = rays[:, 0:3] + res["t"][:, None] * rays[:, 3:6]
    below_light = diffuse & (p[:, 1] < 0.995)
    assert r0.records["shadow"].rays <= n * below_light.sum()
    assert r0.records["shadow"].rays >= 0.5 * n * below_light.sum()


# ------------------------------------------------------------------------------- effects


def test_shadowed_ground_is_darker_than_lit_ground_at_the_same_distance():
    s = load_scene("ground")
    img, _ = render(s, w=64, h=48)
    rays, res = primary_hits(s, 64, 48)
    ground = res["hit"] & (s.face_material[np.where(res["hit"], res["prim"], 0)] == 0)
    p = rays[:, 0:3] + res["t"][:, None] * rays[:, 3:6]
    light = s.lights[0].position
    p = np.where(ground[:, None], p, 0.0)
    to_l = light - p
    dist = np.linalg.norm(to_l, axis=1)
    sh = np.concatenate([p + 1e-4 * np.array([0, 1, 0]), to_l / dist[:, None],
                         np.zeros((len(p), 1)), dist[:, None]], axis=1)
    blocked, _ = EmbreeTracer(s.mesh).trace(np.where(ground[:, None], sh, rays), True)
    lum = img.reshape(-1, 3).mean(axis=1)
    lit, shadowed = ground & ~blocked["hit"], ground & blocked["hit"]
    assert shadowed.sum() > 10 and lit.sum() > 10
    bins = np.digitize(dist, np.linspace(dist[ground].min(), dist[ground].max(), 8))
    compared = 0
    for b in np.unique(bins[shadowed]):
        a, c = shadowed & (bins == b), lit & (bins == b)
        if a.sum() >= 2 and c.sum() >= 2:
            assert lum[a].mean() < 0.5 * lum[c].mean(), b
            compared += 1
    assert compared >= 1


def test_mirror_shows_the_reflected_wall_colour():
    s = load_scene("cornell")
    img, _ = render(s, w=64, h=48)
    rays, res = primary_hits(s, 64, 48)
    prim = np.where(res["hit"], res["prim"], 0)
    mirror = res["hit"] & (s.kinds()[prim] == "mirror")
    d = rays[:, 3:6]
    n = face_normals(s.mesh.vertices, s.mesh.faces)[prim]
    refl = d - 2 * np.einsum("ij,ij->i", d, n)[:, None] * n
    p = rays[:, 0:3] + res["t"][:, None] * d + 1e-4 * n
    r2 = np.concatenate([p, refl, np.zeros((len(p), 1)), np.full((len(p), 1), np.inf)], axis=1)
    sec, _ = EmbreeTracer(s.mesh).trace(r2, False)
    names = np.array([m.name for m in s.materials])[s.face_material[np.where(sec["hit"],
                                                                           sec["prim"], 0)]]
    px = img.reshape(-1, 3)
    sees_red = mirror & sec["hit"] & (names == "red")
    sees_green = mirror & sec["hit"] & (names == "green")
    assert sees_red.sum() >= 3 and sees_green.sum() >= 3
    assert (px[sees_red, 0] > 1.5 * px[sees_red, 1]).mean() > 0.8
    assert (px[sees_green, 1] > 1.5 * px[sees_green, 0]).mean() > 0.8


def test_glass_carries_light_through_refraction():
    s = load_scene("cornell")
    _, res = primary_hits(s)
    glass = (res["hit"] & (s.kinds()[np.where(res["hit"], res["prim"], 0)] == "glass"))
    img, r = render(s)
    s.options.max_depth = 0
    flat, _ = render(s)
    lum, lum0 = img.reshape(-1, 3).mean(1), flat.reshape(-1, 3).mean(1)
    assert glass.sum() > 5 and r.records["refraction"].rays > 0
    assert lum0[glass].max() < 0.02 and lum[glass].mean() > 0.05


def test_soft_shadow_from_area_light_samples():
    """One sample gives a hard shadow (two levels per surface point); 16 give a penumbra."""
    def shadow_fractions(n):
        s = load_scene(f"cornell:{n}")
        s.options.max_depth = 0
        s.options.ambient = 0.0
        img, r = render(s, w=48, h=36)
        return img, r
    hard, rh = shadow_fractions(1)
    soft, rs = shadow_fractions(16)
    assert rs.records["shadow"].rays > 10 * rh.records["shadow"].rays
    floor_dark_hard = (hard.mean(axis=2) == 0).sum()
    floor_dark_soft = (soft.mean(axis=2) == 0).sum()
    assert floor_dark_soft < floor_dark_hard          # the umbra shrinks, a penumbra appears


def test_ambient_occlusion_darkens_near_contact(tmp_path):
    p = toml_scene(tmp_path, NO_LIGHT.replace("ambient = 1.0", "ambient = 1.0\nao_samples = 8\n"
                                              "ao_radius = 0.8"))
    s = load_scene(p)
    img, r = render(s, w=48, h=36)
    rays, res = primary_hits(s, 48, 36)
    pt = rays[:, 0:3] + res["t"][:, None] * rays[:, 3:6]
    ground = res["hit"] & (np.abs(pt[:, 1] + 1) < 1e-6)
    gap = np.max(np.abs(pt[:, [0, 2]]), axis=1) - 1          # distance outside the cube base
    lum = img.reshape(-1, 3).mean(1)
    near, far = ground & (gap > 0) & (gap < 0.3), ground & (gap > 1.5)
    assert near.sum() > 3 and far.sum() > 3
    assert lum[near].mean() < 0.8 * lum[far].mean()
    assert r.records["ao"].rays <= 8 * res["hit"].sum()


def test_indirect_light_reaches_the_ceiling():
    s = load_scene("cornell")
    s.options.ambient = 0.0
    s.options.max_depth = 1
    base, _ = render(s)
    s.options.indirect, s.options.spp = True, 4
    ind, r = render(s)
    rays, res = primary_hits(s)
    pt = rays[:, 0:3] + res["t"][:, None] * rays[:, 3:6]
    ceiling = res["hit"] & (pt[:, 1] > 0.999)
    assert ceiling.sum() > 5
    assert base.reshape(-1, 3)[ceiling].max() == 0           # no direct light up there
    assert ind.reshape(-1, 3)[ceiling].mean() > 0.005
    assert r.records["indirect"].rays > 0


@pytest.mark.parametrize("name", [pytest.param("cornell", marks=pytest.mark.slow),
                                  "ground:mirror"])
def test_golden_fp32_image_against_the_reference(name):
    s = load_scene(name)
    ref, _ = render(s)
    img, r = render(s, GoldenTracer(s.mesh, "fp32"))
    assert psnr(to_srgb8(img), to_srgb8(ref)) >= 40.0
    assert set(r.records) == set(plan(s))


def test_random_sequences_do_not_depend_on_ray_order():
    """Same keys -> same samples: the reference and a tracer returning hits for reversed
    batches agree exactly."""
    s = load_scene("cornell:2")

    class Reversed(ReferenceTracer):
        def trace(self, rays, any_hit, label=""):
            res, st = super().trace(rays[::-1], any_hit, label)
            return {k: v[::-1] for k, v in res.items()}, st
    a, _ = render(s)
    b, _ = render(s, Reversed(s.mesh))
    assert np.array_equal(a, b)


def test_min_weight_culls_paths():
    assert 0 < MIN_WEIGHT < 1 / 255


# ------------------------------------------------------------------------------- formats


def test_toml_scene_renders_through_the_cli(tmp_path, capsys):
    p = toml_scene(tmp_path, """
        [options]
        size = [32, 24]
        max_depth = 2
        background = [0.1, 0.1, 0.2]
        [camera]
        eye = [0, 2, 5]
        target = [0, 0, 0]
        fov = 40
        [materials.chrome]
        base_color = [0.9, 0.9, 0.9]
        metallic = 1.0
        roughness = 0.0
        [materials.floor]
        base_color = [0.5, 0.6, 0.5]
        [[mesh]]
        source = "sphere:2"
        material = "chrome"
        smooth = true
        [[mesh]]
        source = "grid:4"
        material = "floor"
        scale = 3
        translate = [0, -1, 0]
        [[light]]
        type = "spot"
        position = [0, 4, 0]
        direction = [0, -1, 0]
        inner_angle = 20
        outer_angle = 35
        intensity = 30
        [[light]]
        type = "directional"
        direction = [-1, -1, -1]
        intensity = 0.5
        [[light]]
        type = "sphere"
        position = [2, 2, 2]
        radius = 0.3
        samples = 2
    """)
    s = load_scene(p)
    assert [li.kind for li in s.lights] == ["spot", "directional", "sphere"]
    assert s.options.width == 32 and s.materials[0].kind == "mirror"
    out = tmp_path / "t.png"
    code = main(["render", str(p), "--golden", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0 and out.exists()
    for name in ("primary", "shadow", "reflection"):
        assert name in text
    assert "refraction" not in text


def _gltf(tmp_path, light_index=0, extra_nodes=()):
    """A hand-written glTF 2.0 file: a ground quad and a glass triangle pair, a camera node
    and a point light under a translated parent node."""
    pos, idx = quad()
    return write_gltf(
        tmp_path / "scene.gltf",
        meshes=[("quad", pos, idx, 0), ("quad2", pos, idx, 1)],
        lights=[{"type": "point", "color": [1, 0.9, 0.8], "intensity": 3.0}],
        extensions_used=("KHR_lights_punctual", "KHR_materials_transmission"),
        scene_nodes=[0, 1, 3, 4, *extra_nodes],
        nodes=[
            {"name": "ground", "mesh": 0},
            {"name": "lift", "translation": [0, 1, 0], "children": [2]},
            {"name": "lamp", "translation": [0.5, 1, 0],
             "extensions": {"KHR_lights_punctual": {"light": light_index}}},
            {"name": "cam", "camera": 0, "translation": [0, 1, 4]},
            {"name": "pane", "mesh": 1, "translation": [0, 0.5, 0], "scale": [0.2, 1, 0.2],
             "rotation": [0.7071068, 0, 0, 0.7071068]},
        ],
        cameras=[{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        materials=[
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.6, 0.2, 1],
                                                       "metallicFactor": 0.0}},
            {"name": "glass", "pbrMetallicRoughness": {"metallicFactor": 0.0,
                                                       "roughnessFactor": 0.0},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                            "KHR_materials_ior": {"ior": 1.45}}}])


def test_gltf_scene_with_a_point_light(tmp_path, capsys):
    s = load_scene(_gltf(tmp_path))
    assert len(s.lights) == 1 and s.lights[0].kind == "point"
    assert np.allclose(s.lights[0].position, [0.5, 2, 0])       # parent translation applied
    assert np.allclose(s.camera.eye, [0, 1, 4]) and np.allclose(s.camera.target, [0, 1, 3])
    assert s.camera.yfov_deg == pytest.approx(np.rad2deg(0.8))
    kinds = sorted(m.kind for m in s.materials)
    assert kinds == ["diffuse", "glass"]
    floor = next(m for m in s.materials if m.name == "floor")
    assert np.allclose(floor.base_color, [0.2, 0.6, 0.2], atol=0.01)
    glass = next(m for m in s.materials if m.name == "glass")
    assert glass.ior == pytest.approx(1.45)
    lo, hi = s.mesh.bounds()
    assert hi[1] == pytest.approx(0.5 + 0.2 * 2, abs=1e-6)     # pane rotated upright, scaled
    img, r = render(s)
    assert set(r.records) == {"primary", "shadow", "reflection", "refraction"}
    lum = img.mean(axis=2)
    assert lum.max() > 0.05
    out = tmp_path / "g.png"
    assert main(["render", str(tmp_path / "scene.gltf"), "--golden", "--size", "24x16",
                 "--out", str(out)]) == 0
    assert out.exists()


@pytest.mark.parametrize("text, words", [
    ("[[mesh]]\nsource = 'cube'\n[[light]]\ntype = 'laser'\nposition = [0, 1, 0]\n",
     ["light[0].type", "laser"]),
    ("[[mesh]]\nsource = 'nosuch.ply'\n", ["mesh[0].source", "nosuch.ply"]),
    ("[[mesh]]\nsource = 'cube'\nmaterial = 'gold'\n", ["mesh[0].material", "gold"]),
    ("[options]\nsize = [0, 3]\n[[mesh]]\nsource = 'cube'\n", ["options.size"]),
    ("[[mesh]]\nsource = 'cube'\ncolour = 1\n", ["mesh[0]", "unknown key 'colour'"]),
    ("[materials.m]\nmetallic = 2\n[[mesh]]\nsource = 'cube'\n", ["materials.m.metallic"]),
    ("[[light]]\ntype = 'point'\n", ["mesh", "at least one"]),
    ("[[mesh]]\nsource = 'cube'\n[[light]]\ntype = 'point'\n", ["light[0]", "position"]),
    ("[camera]\neye = [1, 2]\ntarget = [0, 0, 0]\n[[mesh]]\nsource = 'cube'\n",
     ["camera.eye", "3"]),
    ("this is not toml = = \n", ["not valid TOML"]),
])
def test_toml_errors_name_file_element_problem(tmp_path, capsys, text, words):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(SceneError) as e:
        load_scene(p)
    msg = str(e.value)
    assert msg.startswith(str(p)) and "\n" not in msg
    for w in words:
        assert w in msg, msg
    code = main(["render", str(p), "--golden", "--out", str(tmp_path / "x.png")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "bad.toml" in err[0]
    assert not (tmp_path / "x.png").exists()


def test_gltf_errors_name_file_element_problem(tmp_path):
    with pytest.raises(SceneError, match=r"scene\.gltf: nodes\[2\]\.extensions"
                                         r"\.KHR_lights_punctual: light index 5"):
        load_scene(_gltf(tmp_path, light_index=5))
    p = tmp_path / "v1.gltf"
    p.write_text(json.dumps({"asset": {"version": "1.0"}}))
    with pytest.raises(SceneError, match=r"v1\.gltf: asset\.version"):
        load_scene(p)
    with pytest.raises(SceneError, match=r"nodes\[9\]: node index out of range"):
        load_scene(_gltf(tmp_path, extra_nodes=[9]))


def test_plain_mesh_stays_normal_shaded(tmp_path):
    s = load_scene("sphere:1")
    assert s.plain and not s.lights


# ------------------------------------------------------------------------------- --plan


def test_plan_prints_passes_and_opens_no_device(tmp_path, capsys):
    # a port nobody listens on: --plan must not open it
    code = main(["render", "cornell", "--plan", "--board", "icebreaker", "--size", "40x30",
                 "--port", "socket://127.0.0.1:9"])
    out = capsys.readouterr().out
    assert code == 0, out
    for name in ("primary", "shadow", "reflection", "refraction"):
        assert f"\n{name} " in out
    assert "ao " not in out and "indirect" not in out
    assert "icebreaker" in out and "fp16" in out and "link" in out


def test_cost_rows_are_link_or_core_bound():
    board = config.BOARDS["ulx3s-85f"]
    from rtunit.renderer.passes import PassRecord

    rec = PassRecord("primary")
    rec.add(1000, {"rays_in": 1000, "node_visits": 6000, "tri_tests": 2000})
    row = cost.rows([rec], board)[0]
    assert row.link_s == pytest.approx(1000 / cost.link_rays_per_second(board))
    assert row.board_s == max(row.link_s, row.core_s)
    assert row.bound == "link"


# ------------------------------------------------------------------------------- device

TOP = ROOT / "rtl" / "rtunit_top.v"


@pytest.fixture(scope="module")
def session():
    import rtunit

    with rtunit.open(board="sim", precision="fp32", timeout=60) as s:
        yield s


def device_render(session, scene, w=W, h=H):
    from rtunit.renderer.tracers import SessionTracer

    r = Renderer(scene, SessionTracer(session, scene.mesh), session.precision.device_name, w, h)
    img = r.render()
    check_counts(r.records.values())
    return img, r


def counted(rec, n=None) -> bool:
    """A pass's rays all reached the device, none more often than the host sent it: ``n``
    (default the pass's rays) <= STATS rays_in <= rays sent (resends of damaged or overdue
    RAYS frames included: a loaded machine delays answers past the host's estimate)."""
    n = rec.rays if n is None else n
    return n <= rec.stats["rays_in"] <= max(n, rec.stats.get("rays_sent", n))


def test_device_no_lights_means_no_shadow_rays(session, tmp_path):
    s = load_scene(toml_scene(tmp_path, NO_LIGHT))
    session.stats(clear=True)
    _, r = device_render(session, s)
    assert list(r.records) == ["primary"]
    assert r.records["primary"].rays == W * H and counted(r.records["primary"])
    # the device's own total since the clear is the primary batch's count: no shadow (or
    # any other) batch reached the device
    assert session.stats()["rays_in"] == r.records["primary"].stats["rays_in"]


def test_device_no_mirror_or_glass_means_no_secondary_rays(session, tmp_path):
    s = load_scene(toml_scene(tmp_path, NO_LIGHT + """
        [[light]]
        type = "point"
        position = [2, 3, 2]
        intensity = 20
    """))
    img, r = device_render(session, s, 24, 18)
    assert set(r.records) == {"primary", "shadow"}
    assert r.records["primary"].rays == 24 * 18 and counted(r.records["primary"])
    assert r.records["shadow"].rays > 0 and counted(r.records["shadow"])


def test_device_cornell_matches_the_reference(session):
    s = load_scene("cornell")
    img, r = device_render(session, s)
    ref, rr = render(s)
    db = psnr(to_srgb8(img), to_srgb8(ref))
    print(f"\n[effects] cornell {W}x{H} fp32 device vs float64 reference: {db:.1f} dB")
    assert db >= 40.0
    assert set(r.records) == {"primary", "shadow", "reflection", "refraction"}
    for name, rec in r.records.items():
        assert counted(rec)
        assert rec.stats["busy_cycles"] > 0 and rec.stats["cycles"] >= rec.stats["busy_cycles"]
    table = cost.format_table(cost.rows(r.records.values(), config.BOARDS["sim"],
                                        clock_hz=12e6), W, H, "cornell")
    assert "measured" in table


def test_spot_light_lights_only_its_cone(tmp_path):
    s = load_scene(toml_scene(tmp_path, """
        [options]
        ambient = 0.0
        [camera]
        eye = [0, 6, 0.01]
        target = [0, 0, 0]
        fov = 60
        [[mesh]]
        source = "grid:8"
        scale = 4
        [[light]]
        type = "spot"
        position = [0, 2, 0]
        direction = [0, -1, 0]
        inner_angle = 20
        outer_angle = 30
        intensity = 4
    """))
    img, _ = render(s, w=32, h=32)
    rays, res = primary_hits(s, 32, 32)
    p = rays[:, 0:3] + res["t"][:, None] * rays[:, 3:6]
    ang = np.degrees(np.arctan2(np.hypot(p[:, 0], p[:, 2]), 2.0))
    lum = img.reshape(-1, 3).mean(1)
    inside, outside = res["hit"] & (ang < 18), res["hit"] & (ang > 32)
    assert inside.sum() > 5 and outside.sum() > 5
    assert lum[inside].min() > 0.01 and lum[outside].max() == 0


def test_glb_scene_loads_like_the_gltf(tmp_path):
    import struct

    doc = json.loads(_gltf(tmp_path).read_text())
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js)) + \
        struct.pack("<II", len(js), 0x4E4F534A) + js
    p = tmp_path / "scene.glb"
    p.write_bytes(glb)
    a, b = load_scene(tmp_path / "scene.gltf"), load_scene(p)
    assert np.allclose(a.lights[0].position, b.lights[0].position)
    assert a.mesh.n_tris == b.mesh.n_tris and sorted(m.kind for m in b.materials) == \
        ["diffuse", "glass"]
    (tmp_path / "bad.glb").write_bytes(b"glTF" + b"\0" * 30)
    with pytest.raises(SceneError, match=r"bad\.glb: header"):
        load_scene(tmp_path / "bad.glb")


def test_cli_renders_cornell_on_a_simulated_board(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RTUNIT_PROGRESS", "0")
    out = tmp_path / "x.png"
    # --timeout: the patience of a loaded CI machine (the default 10 s is for a user's board)
    code = main(["render", "cornell", "--size", "16x12", "--timeout", "60", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0 and out.exists(), text
    rows = {ln.split()[0]: ln.split() for ln in text.splitlines()
            if ln.split() and ln.split()[0] in ("primary", "shadow", "reflection", "refraction")}
    assert set(rows) == {"primary", "shadow", "reflection", "refraction"}
    for r in rows.values():
        # device STATS rays_in counts every host ray (resends: more; render checks <= sent)
        assert int(r[3].replace(",", "")) >= int(r[1].replace(",", ""))
    assert rows["primary"][1] == f"{16 * 12}"
    assert "measured" in text


def test_device_counts_every_pass_kind(session):
    """All six passes on the device, each confirmed by STATS, image equal to the golden one."""
    s = load_scene("cornell:1")
    s.options.ao_samples, s.options.indirect, s.options.spp, s.options.max_depth = 1, True, 1, 1
    img, r = device_render(session, s, 16, 12)
    assert list(sorted(r.records)) == sorted(["primary", "shadow", "reflection", "refraction",
                                              "ao", "indirect"])
    for rec in r.records.values():
        assert rec.rays > 0 and counted(rec)
    gold, _ = render(s, GoldenTracer(s.mesh, "fp32"), 16, 12)
    assert np.array_equal(to_srgb8(img), to_srgb8(gold))


def test_api_render_plans_passes_for_effect_scenes(tmp_path):
    import rtunit

    img, st = rtunit.render(toml_scene(tmp_path, NO_LIGHT), size=(16, 12), golden=True)
    assert img.shape == (12, 16, 3) and img.dtype == np.uint8
    assert [p["name"] for p in st["passes"]] == ["primary"]
    img, st = rtunit.render("cornell", size=(16, 12), golden=True)
    names = [p["name"] for p in st["passes"]]
    assert names == ["primary", "shadow", "reflection", "refraction"]
    assert all(p["stats"]["rays_in"] == p["rays"] for p in st["passes"])
    _, st = rtunit.render("demo", size=(8, 8), golden=True)         # a mesh: normal shading
    assert [p["name"] for p in st["passes"]] == ["primary"]


def test_cost_table_columns_stay_apart_at_any_size():
    """An 8192x8192 plan's figures (hundreds of millions of rays, tens of thousands of
    seconds) keep a gap between every two columns: each line splits into its cells."""
    big = cost.CostRow("shadow", 270_765_449, 270_765_449, 1e10, 1e10, 179_531_595_054.0,
                       33_628.4, 14_960.966, 33_628.4, True)
    table = cost.format_table([big, big], 8192, 8192, "big").splitlines()
    assert table[1].split() == ["pass", "rays", "rays/px", "STATS", "rays_in", "busy",
                                "cycles", "link", "s", "core", "s", "board", "s", "share",
                                "bound"]
    for row in table[2:4]:
        assert row.split() == ["shadow", "270,765,449", "4.03", "270,765,449",
                               "179,531,595,054", "33628.400", "14960.966", "33628.400",
                               "50.0%", "link"]
    assert table[4].split()[0] == "total" and len(table[4].split()) == 8


# `make test` checks the model of the sequential core in block RAM and the iCEBreaker's;
# `make test-full` (marker full) also the SDRAM board's and the many-rays core's (the slowest
# simulators; the many-rays core's model is also checked by tests/system/test_system.py's
# test_board_models_are_the_boards, within the same 15 %)
COST_BOARDS = [b if k in ("fp32", "icebreaker") else pytest.param(b, marks=pytest.mark.full)
               for k, b in cost.FIT_BOARDS.items()]


@pytest.mark.parametrize("board_name", COST_BOARDS)
def test_cost_model_projects_each_cores_busy_cycles(board_name):
    """cost.CORE_MODEL (fitted on cost.FIT_SCENES at cost.FIT_SIZE) gives, from the device's
    own node visits and triangle tests, each pass's busy cycles within 15 % of what the
    simulated board's STATS count, on a render it was not fitted to: cornell with 2 shadow
    samples at 20x15, on the board of each core (sequential in block RAM, the iCEBreaker's;
    with the full set also on the SDRAM and the many-rays core)."""
    import rtunit
    from rtunit.renderer.tracers import SessionTracer

    board = config.BOARDS[board_name]
    s = load_scene("cornell:2")
    with rtunit.open(board=board_name, timeout=120) as session:
        r = Renderer(s, SessionTracer(session, s.mesh), session.precision.device_name, 20, 15)
        r.render()
    check_counts(r.records.values())
    got = {}
    for name, rec in r.records.items():
        st = rec.stats
        est = cost.estimate_busy(board, st["rays_in"], st["node_visits"], st["tri_tests"])
        got[name] = round(est / st["busy_cycles"], 3)
    print(f"\n[effects] {board_name} ({cost.model_key(board)}): projected / measured busy "
          f"cycles per pass {got}")
    assert set(got) == {"primary", "shadow", "reflection", "refraction"}
    assert all(0.85 <= v <= 1.15 for v in got.values()), got


def test_reference_chooses_its_own_hits_in_float64():
    """Two parallel squares 2e-8 apart just above z = 1 round to the same float32 plane:
    Embree breaks that tie its own way (the farther square for some ray, in one of the two
    face orders), the effects' reference always takes the nearer one, at its float64 t."""
    from rtunit.scenes.mesh import Mesh

    sq = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    near, far = 1.0 + 1e-8, 1.0 + 3e-8
    xy = np.stack(np.meshgrid(np.linspace(-0.9, 0.9, 9), np.linspace(-0.8, 0.8, 7)),
                  -1).reshape(-1, 2)
    rays = np.zeros((len(xy), 8))
    rays[:, 0:2], rays[:, 5], rays[:, 7] = xy, 1.0, np.inf
    embree_wrong = 0
    for z_first, z_second in ((near, far), (far, near)):
        v = np.concatenate([sq + [0, 0, z_first], sq + [0, 0, z_second]])
        faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
        mesh = Mesh(v, faces, name="twin squares")
        near_faces = (0, 1) if z_first == near else (2, 3)
        ref, _ = ReferenceTracer(mesh).trace(rays, False)
        assert ref["hit"].all() and np.isin(ref["prim"], near_faces).all()
        np.testing.assert_allclose(ref["t"], near, rtol=0, atol=1e-15)
        emb, _ = EmbreeTracer(mesh).trace(rays, False)
        assert emb["hit"].all()
        embree_wrong += int((~np.isin(emb["prim"], near_faces)).sum())
    assert embree_wrong > 0                 # float32 does pick wrongly here

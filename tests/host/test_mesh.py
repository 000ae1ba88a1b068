"""Mesh loading and the built-in scenes."""

from collections import Counter

import numpy as np
import pytest
import trimesh

from rtunit.scenes import mesh as M


def edge_use(faces):
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return Counter(map(tuple, e.tolist()))


@pytest.mark.parametrize("name", M.BUILTIN_SCENES)
def test_builtin_is_deterministic_and_valid(name):
    a, b = M.builtin(name), M.builtin(name)
    assert a.vertices.dtype == np.float64 and a.faces.dtype == np.int64
    assert a.vertices.shape[1] == 3 and a.faces.shape[1] == 3
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    assert a.faces.min() >= 0 and a.faces.max() < len(a.vertices)
    c = a.triangles()
    area = np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1)
    assert (area > 0).all(), "no degenerate triangles"
    assert a.name.startswith(name)


def test_builtin_sizes_and_params():
    for n in range(4):
        assert M.builtin(f"sphere:{n}").n_tris == 20 * 4 ** n
    assert M.builtin("sphere", 2).n_tris == 320
    assert M.builtin("grid:7").n_tris == 2 * 49
    assert M.builtin("random:123").n_tris == 123
    assert M.builtin("cube").n_tris == 12
    assert 2000 <= M.builtin("demo").n_tris <= 10000
    with pytest.raises(M.MeshError, match="built-ins: demo"):
        M.builtin("teapot")
    with pytest.raises(M.MeshError):
        M.builtin("sphere:x")
    with pytest.raises(M.MeshError):
        M.builtin("sphere:12")
    # Different seeds/params give different scenes.
    r50, r51 = M.builtin("random:50").vertices, M.builtin("random:51").vertices
    assert not np.array_equal(r50, r51[:150])


def test_sphere_is_closed_and_outward():
    m = M.builtin("sphere:3")
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1.0)
    use = edge_use(m.faces)
    assert set(use.values()) == {2}, "every edge shared by exactly two faces"
    c = m.triangles()
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    assert (np.einsum("ij,ij->i", n, c.mean(axis=1)) > 0).all()
    tm = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert tm.is_watertight and tm.volume > 4.0


def test_grid_shares_edges():
    n = 9
    m = M.builtin(f"grid:{n}")
    assert len(m.vertices) == (n + 1) ** 2, "vertices shared, not duplicated"
    use = edge_use(m.faces)
    counts = Counter(use.values())
    boundary = 4 * n
    assert counts[1] == boundary and set(use.values()) == {1, 2}
    assert np.all(m.vertices[:, 1] == 0.0)
    # Consistent winding: all normals point the same way (+y).
    c = m.triangles()
    ny = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])[:, 1]
    assert (ny > 0).all() or (ny < 0).all()


def test_cube_and_demo_orientation():
    for v, f in (M.box(), M.torus(), M.icosphere(1)):
        tm = trimesh.Trimesh(v, f, process=False)
        assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "glb"])
def test_load_keeps_face_order(tmp_path, ext):
    m = M.builtin("random:40")
    path = tmp_path / f"soup.{ext}"
    trimesh.Trimesh(m.vertices, m.faces, process=False).export(path)
    got = M.load_mesh(path)
    assert got.n_tris == m.n_tris
    assert got.name == "soup"
    assert got.faces.dtype == np.int64 and got.vertices.dtype == np.float64
    # Same triangles in the same order (STL/GLB store float32 coordinates).
    assert np.allclose(got.triangles(), m.triangles(), atol=1e-6)


def test_load_errors(tmp_path):
    with pytest.raises(M.MeshError, match="no such file"):
        M.load_mesh(tmp_path / "missing.obj")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat nonsense\n\x00\x01garbage")
    with pytest.raises(M.MeshError, match="bad.ply") as ei:
        M.load_mesh(bad)
    assert "\n" not in str(ei.value)
    pts = tmp_path / "points.obj"
    pts.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(M.MeshError, match="no triangles"):
        M.load_mesh(pts)
    with pytest.raises(M.MeshError, match="not a file"):
        M.load_mesh(tmp_path)


def test_resolve_scene(tmp_path):
    assert M.resolve_scene("sphere:1").n_tris == 80
    assert M.resolve_scene("demo").name == "demo"
    p = tmp_path / "c.obj"
    trimesh.Trimesh(*M.box(), process=False).export(p)
    assert M.resolve_scene(str(p)).n_tris == 12
    with pytest.raises(M.MeshError, match="built-ins: demo, sphere, grid, random, cube"):
        M.resolve_scene("nothing-here")
    with pytest.raises(M.MeshError, match="no such file"):
        M.resolve_scene(str(tmp_path / "nope.ply"))


def test_device_frame_keeps_t_and_prim_and_rescues_fp16():
    """Narrow-exponent formats trace a rescaled scene; hits (t, prim) stay the same."""
    from rtunit.scenes import camera
    from rtunit.model import golden
    from rtunit.model.bvh import scene_words
    from rtunit.renderer.reference import mesh_f64
    from rtunit.model.softfloat import FloatFormat

    from rtunit.scenes import mesh as meshmod

    m = meshmod.builtin("sphere", 3)
    small = meshmod.Mesh(m.vertices * 0.01, m.faces)          # a 2 cm sphere
    rays = camera.random_rays(small, 500, seed=4)
    assert small.device_frame(rays, 8, 23)[0] is small         # fp32: untouched
    m2, r2 = small.device_frame(rays, 5, 10)
    a, b = mesh_f64(small, rays), mesh_f64(m2, r2)
    assert (a["hit"] == b["hit"]).all() and (a["prim"] == b["prim"]).all()
    assert np.allclose(a["t"][a["hit"]], b["t"][b["hit"]], rtol=1e-12)
    f16 = FloatFormat(5, 10)

    def hits(mesh, r):
        p = scene_words(mesh, f16)
        h = golden.trace(p.node_words, p.tri_words, golden.rays_to_words(r, f16), f16)
        return (h["flags"] & 1) != 0

    assert hits(small, rays).sum() < 0.5 * a["hit"].sum()       # underflow: most hits lost
    # rescaled, with unit directions there (what rtunit.api sends: 1/det stays in range)
    ru, _ = meshmod.transform_rays(rays, small.device_transform(5, 10), unit_dirs=True)
    assert np.mean(hits(m2, ru) == a["hit"]) > 0.99             # they are back

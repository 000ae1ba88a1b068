"""``rtunit fit`` (rtunit.scenes.fit): decimate a mesh to a board's node and triangle capacity.

A generated mesh larger than the iCEBreaker holds is decimated for it, and the result is
uploaded through the real host path to a fake device reporting the iCEBreaker's INFO (the
device driver refuses a scene over capacity with SceneTooBig, before writing anything, and the
fake answers SCENE with TOO_BIG too). A golden session of the same board takes it as well; as
a golden session does not check capacity itself, the packed sizes are compared with its INFO.
"""

from __future__ import annotations

import dataclasses

import pytest

import rtunit
from rtunit import api
from rtunit import config as cfg
from rtunit.cli import main
from rtunit.scenes.fit import FitError, fit_mesh
from rtunit.scenes.mesh import Mesh, icosphere, load_mesh

from fakedev import FakeDevice


@pytest.fixture(scope="module")
def big_mesh() -> Mesh:
    """20,480 triangles: 16x what the iCEBreaker's triangle memory holds."""
    return Mesh(*icosphere(5), name="ico5")


def _board_info(board: str) -> dict:
    b = cfg.board(board)
    info = dataclasses.asdict(api.golden_info(b, api.resolve_precision(board=board)))
    info.pop("rays_per_frame")
    return info


def test_fit_icebreaker_uploads(big_mesh):
    res = fit_mesh(big_mesh, "icebreaker")
    b = cfg.board("icebreaker")
    assert res.tris_before == big_mesh.n_tris
    assert res.tris_after == res.mesh.n_tris
    assert res.tris_after <= b.tri_cap < big_mesh.n_tris
    assert res.tris_after >= 0.9 * b.tri_cap          # not decimated needlessly far
    assert res.nodes <= b.node_records()
    with rtunit.open(golden=True, board="icebreaker") as s:
        packed = s.upload(res.mesh)
        assert packed.n_tris <= s.info.tri_capacity
        assert packed.n_records <= s.info.node_capacity
        assert packed.n_records == res.nodes
    with FakeDevice(info=_board_info("icebreaker")) as fake:
        with rtunit.open(port=fake.url, board="icebreaker") as s:
            s.upload(res.mesh)                         # raises SceneTooBig if over capacity
        assert fake.scene()[0].size == packed.node_words.size


def test_fake_device_refuses_the_undecimated_mesh(big_mesh):
    """The check the previous test relies on does refuse a scene over capacity."""
    with FakeDevice(info=_board_info("icebreaker")) as fake:
        with rtunit.open(port=fake.url, board="icebreaker") as s:
            with pytest.raises(rtunit.link.device.SceneTooBig):
                s.upload(big_mesh)


def test_fit_node_bound(big_mesh):
    """On the ULX3S-12F with the scene in block RAM the node memory binds first (219 nodes for
    708 triangles): the target is lowered until the built tree fits."""
    res = fit_mesh(big_mesh, "ulx3s-12f")
    assert res.nodes <= res.node_capacity
    assert res.tris_after <= res.tri_capacity
    assert res.attempts >= 2


def test_mesh_that_fits_is_kept():
    m = Mesh(*icosphere(2), name="ico2")                 # 320 triangles
    res = fit_mesh(m, "icebreaker")
    assert res.mesh is m and res.tris_after == 320 and res.attempts == 1


@pytest.mark.parametrize("target", [5000, 2])
def test_impossible_target_refused(big_mesh, target):
    with pytest.raises(FitError):
        fit_mesh(big_mesh, "icebreaker", target=target)


def test_cli_fit(tmp_path, capsys, big_mesh):
    src, out = tmp_path / "ico5.ply", tmp_path / "small.ply"
    import trimesh

    trimesh.Trimesh(big_mesh.vertices, big_mesh.faces, process=False).export(src)
    assert main(["fit", str(src), "--board", "icebreaker", "--out", str(out),
                 "--triangles", "500"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    small = load_mesh(out)
    assert small.n_tris <= 500 and f"-> {small.n_tris} triangles" in line
    bad = tmp_path / "bad.ply"
    assert main(["fit", str(src), "--board", "icebreaker", "--out", str(bad),
                 "--triangles", "99999"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exceeds" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ico5.ply", "small.ply"]


def test_bunny_fits_icebreaker(bunny_path):
    res = fit_mesh(load_mesh(bunny_path), "icebreaker")
    assert res.tris_after <= res.tri_capacity and res.nodes <= res.node_capacity


def test_golden_session_refuses_a_scene_its_board_cannot_hold():
    import rtunit
    from rtunit.link.device import SceneTooBig

    with rtunit.open(golden=True, board="icebreaker") as s:
        with pytest.raises(SceneTooBig, match="icebreaker holds"):
            s.upload("sphere:5")                 # 20,480 triangles > 1,260

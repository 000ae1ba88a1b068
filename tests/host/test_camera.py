"""Cameras, random rays, normal shading, PNG output and the progress bar."""

import io

import numpy as np
import pytest

from conftest import BUNNY

from rtunit.scenes import camera as C
from rtunit.scenes import mesh as M
from rtunit.renderer import shade as S
from rtunit.progress import is_enabled, progress_bar



def test_look_at_rays_geometry():
    w, h, fov = 7, 5, 40.0
    eye, target = np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, -2.0])
    r = C.look_at_rays(w, h, eye, target, fov_deg=fov)
    assert r.shape == (w * h, 8) and r.dtype == np.float64
    assert np.allclose(r[:, 0:3], eye)
    assert (r[:, 6] == 0).all() and np.isinf(r[:, 7]).all()
    d = r[:, 3:6]
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    img = d.reshape(h, w, 3)
    # Centre pixel looks straight at the target (-z here); top-left is up and left.
    assert np.allclose(img[h // 2, w // 2], [0, 0, -1])
    assert img[0, 0, 1] > 0 and img[0, 0, 0] < 0
    assert img[-1, -1, 1] < 0 and img[-1, -1, 0] > 0
    # Rows go down, columns go right.
    assert (np.diff(img[:, 3, 1]) < 0).all() and (np.diff(img[2, :, 0]) > 0).all()
    # Vertical field of view: the pixel-centre rays of the top and bottom rows.
    half = np.tan(np.deg2rad(fov) / 2) * (1 - 1 / h)
    ang = np.arccos(np.clip(img[0, 3] @ img[-1, 3], -1, 1))
    assert np.isclose(ang, 2 * np.arctan(half))
    with pytest.raises(ValueError):
        C.look_at_rays(4, 4, eye, eye + [0, 1, 0], up=(0, 1, 0))


def project(cam, pts, w, h):
    """Pixel coordinates of points for a Camera (x right, y down)."""
    eye, tgt = np.array(cam.eye), np.array(cam.target)
    fwd = (tgt - eye) / np.linalg.norm(tgt - eye)
    right = np.cross(fwd, cam.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    q = pts - eye
    z = q @ fwd
    th = np.tan(np.deg2rad(cam.fov_deg) / 2)
    x = (q @ right) / z / (th * w / h)
    y = (q @ up) / z / th
    return z, (x + 1) / 2 * w, (1 - y) / 2 * h


@pytest.mark.parametrize("name", ["demo", "sphere", "random"])
def test_frame_mesh_fits_the_mesh(name):
    m = M.builtin(name)
    w, h = 96, 64
    cam = C.frame_mesh(m, aspect=w / h)
    z, px, py = project(cam, m.vertices, w, h)
    assert (z > 0).all()
    assert (px >= 0).all() and (px <= w).all() and (py >= 0).all() and (py <= h).all()
    # And it is not needlessly far: the mesh spans a good part of the image.
    assert max(np.ptp(px) / w, np.ptp(py) / h) > 0.5


def test_frame_bunny_from_front():
    if not BUNNY.is_file():
        pytest.skip(f"bunny scene not found at {BUNNY}")
    m = M.load_mesh(BUNNY)
    cam = C.frame_mesh(m)
    b = m.bounds()
    assert cam.eye[2] > b[1][2], "camera on the +z (front) side"
    assert abs(cam.eye[2] - cam.target[2]) > abs(cam.eye[0] - cam.target[0])


def test_random_rays():
    m = M.builtin("sphere:2")
    a = C.random_rays(m, 1000, seed=3)
    assert a.shape == (1000, 8)
    assert np.array_equal(a, C.random_rays(m, 1000, seed=3))
    assert not np.array_equal(a, C.random_rays(m, 1000, seed=4))
    b = m.bounds()
    pad = 0.25 * (b[1] - b[0])
    assert (a[:, 0:3] >= b[0] - pad).all() and (a[:, 0:3] <= b[1] + pad).all()
    assert (np.linalg.norm(a[:, 3:6], axis=1) > 0.4).all()
    # The aimed half passes within the sphere (radius 1); most of them hit.
    o, d = a[:500, 0:3], a[:500, 3:6]
    tc = -np.einsum("ij,ij->i", o, d) / np.einsum("ij,ij->i", d, d)
    closest = np.linalg.norm(o + tc[:, None] * d, axis=1)
    assert (closest <= 1.0 + 1e-9).mean() > 0.99
    # A flat mesh still gets origins off its plane.
    g = C.random_rays(M.builtin("grid:4"), 500, seed=1)
    assert np.ptp(g[:, 1]) > 1.0 and (np.abs(g[:, 1]) > 0.1).mean() > 0.7


def test_normal_image_and_png(tmp_path):
    m = M.builtin("cube")
    w, h = 4, 3
    hit = np.zeros(w * h, bool)
    prim = np.full(w * h, -1)
    hit[[0, 5, 11]] = True
    prim[[0, 5, 11]] = [0, 2, 10]         # faces x = -1, x = +1, z = +1
    img = S.normal_image(hit, prim, m, w, h)
    assert img.shape == (h, w, 3) and img.dtype == np.uint8
    assert img[0, 0].tolist() == [0, 128, 128]
    assert img[1, 1].tolist() == [255, 128, 128]
    assert img[2, 3].tolist() == [128, 128, 255]
    assert img.reshape(-1, 3)[~hit].max() == 0
    with pytest.raises(ValueError):
        S.normal_image(hit, np.where(hit, 99, -1), m, w, h)
    p = tmp_path / "sub" / "img.png"
    S.save_png(img, p)
    from PIL import Image

    back = np.asarray(Image.open(p))
    assert np.array_equal(back, img)
    assert [q.name for q in p.parent.iterdir()] == ["img.png"], "no temp file left behind"


def test_psnr():
    a = np.zeros((8, 8, 3), np.uint8)
    assert S.psnr(a, a) == float("inf")
    b = a.copy()
    b[0, 0, 0] = 255
    mse = 255.0 ** 2 / a.size
    assert np.isclose(S.psnr(a, b), 10 * np.log10(255.0 ** 2 / mse))
    with pytest.raises(ValueError):
        S.psnr(a, a[:4])


def test_progress(monkeypatch, capsys):
    monkeypatch.setenv("RTUNIT_PROGRESS", "1")
    with progress_bar(200, "rays") as bar:
        bar.update(50)
        bar.update(150)
    err = capsys.readouterr().err
    assert "rays" in err and "200/200" in err and "100%" in err
    monkeypatch.setenv("RTUNIT_PROGRESS", "0")
    with progress_bar(10, "x") as bar:
        bar.update(10)
    assert capsys.readouterr().err == ""
    monkeypatch.delenv("RTUNIT_PROGRESS")
    assert not is_enabled(io.StringIO())          # not a terminal: silent by default
    with progress_bar(10, "x", enabled=False) as bar:
        bar.update(5)
    assert capsys.readouterr().err == ""

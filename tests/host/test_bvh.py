"""BVH builder and scene packer: structure, conservative boxes, depth bound, layout, traversal."""


import numpy as np
import pytest

from conftest import BUNNY

from rtunit.model import bvh as B
from rtunit.scenes import camera as C
from rtunit.scenes import mesh as M
from rtunit.renderer import reference as R
from rtunit.protocol import (
    META_COUNT_LSB,
    META_COUNT_MAX,
    META_INDEX_MASK,
    META_LEAF,
    NODE_WORDS,
    TRI_WORDS,
)

F32 = B.NumpyFP32()


# ------------------------------------------------------------------ an independent decoder
def f32(words):
    """fp32 words -> float64, asserting no subnormal pattern was packed."""
    w = np.asarray(words, dtype=np.uint32)
    sub = ((w & 0x7F800000) == 0) & ((w & 0x007FFFFF) != 0)
    assert not sub.any(), "packed a subnormal pattern"
    return w.view(np.float32).astype(np.float64)


def decode_tree(node_words, n_tris):
    """Walk the packed records from record 0.

    Returns a list of leaves (box (6,), first, count, depth) and the number of records reached.
    Asserts every record is reached exactly once and meta words are well formed.
    """
    nw = np.asarray(node_words, dtype=np.uint32).reshape(-1, NODE_WORDS)
    seen = np.zeros(nw.shape[0], dtype=int)
    leaves, inner_boxes = [], []
    stack = [(0, 1)]                       # (record, depth of its children)
    while stack:
        r, dep = stack.pop()
        seen[r] += 1
        for c in range(2):
            box = f32(nw[r, 6 * c:6 * c + 6])
            meta = int(nw[r, 12 + c])
            if meta & META_LEAF:
                cnt = (meta >> META_COUNT_LSB) & META_COUNT_MAX
                first = meta & META_INDEX_MASK
                assert meta == META_LEAF | (cnt << META_COUNT_LSB) | first
                if cnt == 0:
                    assert first == 0
                    assert (box[0::2] == np.inf).all() and (box[1::2] == -np.inf).all()
                    continue
                assert first + cnt <= n_tris
                leaves.append((box, first, cnt, dep))
            else:
                assert meta & ~META_INDEX_MASK == 0
                assert 0 < meta < nw.shape[0]
                inner_boxes.append((box, meta))
                stack.append((meta, dep + 1))
    assert (seen == 1).all(), "every record reached exactly once"
    return leaves, inner_boxes


def decode_tris(tri_words):
    tw = np.asarray(tri_words, dtype=np.uint32).reshape(-1, TRI_WORDS)
    return f32(tw[:, :12]).reshape(-1, 4, 3), tw[:, 12].astype(np.int64)


def contains(box, pts):
    """Exact float64 check that the (6,) lo/hi box contains all points (K, 3)."""
    return bool(((pts >= box[0::2]) & (pts <= box[1::2])).all())


SCENES = ["cube", "sphere:2", "grid:20", "random:1500", "demo:2"]


@pytest.fixture(scope="module", params=SCENES)
def scene(request):
    m = M.builtin(request.param)
    return m, B.scene_words(m, F32)


# ------------------------------------------------------------------ builder structure
@pytest.mark.parametrize("name", SCENES)
def test_every_triangle_in_exactly_one_leaf(name):
    m = M.builtin(name)
    b = B.build_bvh(m.vertices, m.faces)
    leaf = b.is_leaf
    got = np.concatenate([b.order[s:s + c] for s, c in zip(b.start[leaf], b.count[leaf])])
    assert np.array_equal(np.sort(got), np.arange(m.n_tris))
    assert np.array_equal(np.sort(b.order), np.arange(m.n_tris))
    assert (b.count[leaf] >= 1).all() and (b.count[leaf] <= META_COUNT_MAX).all()
    # Children partition their parent's range.
    inner = np.flatnonzero(~leaf)
    L, Rt = b.left[inner], b.right[inner]
    assert np.array_equal(b.start[L], b.start[inner])
    assert np.array_equal(b.start[Rt], b.start[inner] + b.count[L])
    assert np.array_equal(b.count[L] + b.count[Rt], b.count[inner])
    assert np.array_equal(b.depth[L], b.depth[inner] + 1)
    # Float64 node boxes bound the triangles and nest.
    tri = m.vertices[m.faces[b.order]]
    for n in range(b.n_nodes):
        pts = tri[b.start[n]:b.start[n] + b.count[n]].reshape(-1, 3)
        assert np.array_equal(pts.min(0), b.lo[n]) and np.array_equal(pts.max(0), b.hi[n])


def test_sah_beats_median_on_clustered_scene():
    # Two far-apart clusters: SAH must separate them at the root.
    a = M.icosphere(2, 0.1, (-5, 0, 0))
    c = M.icosphere(2, 0.1, (5, 0, 0))
    v, f = M.concat([a, c])
    b = B.build_bvh(v, f)
    left = b.order[b.start[b.left[0]]:b.start[b.left[0]] + b.count[b.left[0]]]
    side = v[f[left]][:, :, 0].mean(axis=1) > 0
    assert side.all() or (~side).all()
    st = b.stats()
    assert set(st) >= {"nodes", "leaves", "max_depth", "avg_leaf_size", "sah_cost"}
    assert st["nodes"] == 2 * st["leaves"] - 1
    assert st["avg_leaf_size"] <= 4


def test_degenerate_centroids_split_by_median():
    # 200 identical triangles: no SAH plane exists; median splits must still terminate.
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    f = np.zeros((200, 3), dtype=np.int64) + np.array([0, 1, 2])
    b = B.build_bvh(v, f, max_leaf=4)
    assert b.count[b.is_leaf].max() <= META_COUNT_MAX
    assert b.max_depth >= 5


def chain_scene(n):
    """Adversarial for SAH depth: geometrically shrinking triangles along x."""
    x = 2.0 ** -np.arange(n, dtype=float) * 1e3
    s = x * 0.3
    v = np.stack([np.stack([x, np.zeros(n), np.zeros(n)], 1),
                  np.stack([x + s, np.zeros(n), np.zeros(n)], 1),
                  np.stack([x, s, s], 1)], axis=1).reshape(-1, 3)
    return M.Mesh(v, np.arange(3 * n).reshape(n, 3), "chain")


def test_depth_bound_on_adversarial_scene():
    m = chain_scene(600)
    free = B.build_bvh(m.vertices, m.faces, max_depth=200)
    assert free.max_depth > 30, "the scene must be adversarial for the unbounded build"
    for md in (12, 6, 3):
        b = B.build_bvh(m.vertices, m.faces, max_depth=md)
        assert b.max_depth <= md
        assert b.count[b.is_leaf].max() <= META_COUNT_MAX
        leaf = b.is_leaf
        got = np.concatenate([b.order[s:s + c] for s, c in zip(b.start[leaf], b.count[leaf])])
        assert np.array_equal(np.sort(got), np.arange(m.n_tris))
    # Traversal with the matching stack never overflows and finds the brute-force hits.
    ps = B.scene_words(m, F32, stack_depth=5)
    assert ps.depth <= B.max_depth_for_stack(5)
    rays = C.random_rays(m, 400, seed=3)
    tr = R.traverse_f64(ps, rays, stack_depth=5)
    bf = R.brute_f64(ps, rays)
    assert not tr["overflow"].any()
    assert tr["max_stack"].max() <= 5
    assert np.array_equal(tr["hit"], bf["hit"]) and np.array_equal(tr["t"], bf["t"])


def test_too_many_triangles_for_depth():
    m = M.builtin("random:300")
    with pytest.raises(B.BVHError, match="do not fit"):
        B.build_bvh(m.vertices, m.faces, max_depth=1)
    with pytest.raises(B.BVHError):
        B.build_bvh(m.vertices, m.faces, max_leaf=0)
    with pytest.raises(B.BVHError):
        B.build_bvh(m.vertices, np.zeros((0, 3), int))


# ------------------------------------------------------------------ rounding
def test_round_outward_is_tight_and_conservative():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(size=2000) * 10.0 ** rng.integers(-40, 39, 2000),
                        [0.0, -0.0, 1.0, -1.0, 1e-45, -1e-45, 1e-39, -1e-39, 3e38, -3e38,
                         1.2e-38, -1.2e-38, 0.1, -0.1]])
    for fmt in [F32] + ([B.default_format()] if not isinstance(B.default_format(), B.NumpyFP32)
                        else []):
        lo, hi = B.round_outward(fmt, x, x)
        lv, hv = f32(lo.astype(np.uint32)), f32(hi.astype(np.uint32))
        assert (lv <= x).all() and (hv >= x).all()
        # Tight: one step further inward would not be conservative (no normal float between).
        min_norm = float(np.finfo(np.float32).tiny)
        up_l = np.nextafter(lv.astype(np.float32), np.float32(np.inf)).astype(np.float64)
        dn_h = np.nextafter(hv.astype(np.float32), np.float32(-np.inf)).astype(np.float64)
        up_l = np.where((lv >= 0) & (lv < min_norm), min_norm, up_l)
        up_l = np.where((lv < 0) & (lv > -min_norm * 1.5), 0.0, up_l)
        dn_h = np.where((hv <= 0) & (hv > -min_norm), -min_norm, dn_h)
        dn_h = np.where((hv > 0) & (hv < min_norm * 1.5), 0.0, dn_h)
        assert (up_l > x).all() and (dn_h < x).all()


def test_numpy_fp32_matches_softfloat():
    try:
        from rtunit.model.softfloat import FP32
    except ImportError:
        pytest.skip("rtunit.model.softfloat not present")
    rng = np.random.default_rng(2)
    x = rng.normal(size=5000) * 10.0 ** rng.integers(-45, 39, 5000)
    assert np.array_equal(B.encode(F32, x), B.encode(FP32, x))
    m = M.builtin("demo:1")
    a = B.scene_words(m, F32)
    b = B.scene_words(m, FP32)
    assert np.array_equal(a.node_words, b.node_words)
    assert np.array_equal(a.tri_words, b.tri_words)


# ------------------------------------------------------------------ packing
def test_pack_round_trip(scene):
    m, ps = scene
    b = ps.bvh
    assert ps.node_words.dtype == np.uint32 and ps.tri_words.dtype == np.uint32
    assert ps.node_words.size == ps.n_records * NODE_WORDS
    assert ps.tri_words.size == m.n_tris * TRI_WORDS
    leaves, inner = decode_tree(ps.node_words, m.n_tris)
    # Same leaves as the BVH (record ranges = BVH order ranges) and same depth.
    got = sorted((first, cnt) for _, first, cnt, _ in leaves)
    want = sorted(zip(b.start[b.is_leaf].tolist(), b.count[b.is_leaf].tolist()))
    assert got == want
    assert max(d for *_, d in leaves) == ps.depth == b.max_depth
    assert ps.n_records == int((~b.is_leaf).sum()) or (ps.n_records == 1 and b.is_leaf[0])
    # Triangle records: p0 rounded once, e1/e2 the float64 differences of the rounded
    # vertices rounded once, n from the rounded edges.
    tri, prim = decode_tris(ps.tri_words)
    assert np.array_equal(prim, b.order)
    c = m.vertices[m.faces[prim]]
    r32 = lambda a: a.astype(np.float32).astype(np.float64)  # noqa: E731
    assert np.array_equal(tri[:, 0], r32(c[:, 0]))
    assert np.array_equal(tri[:, 1], r32(r32(c[:, 1]) - r32(c[:, 0])))
    assert np.array_equal(tri[:, 2], r32(r32(c[:, 2]) - r32(c[:, 0])))
    assert np.array_equal(tri[:, 3], r32(np.cross(tri[:, 1], tri[:, 2])))
    # Every child box contains all its triangles' vertices (mesh and device corners).
    dev = np.stack([tri[:, 0], tri[:, 0] + tri[:, 1], tri[:, 0] + tri[:, 2]], axis=1)
    for box, first, cnt, _ in leaves:
        assert contains(box, c[first:first + cnt].reshape(-1, 3))
        assert contains(box, dev[first:first + cnt].reshape(-1, 3))
    # Inner child boxes contain the boxes of their children.
    nw = ps.node_words.reshape(-1, NODE_WORDS)
    for box, rec in inner:
        for k in range(2):
            cb = f32(nw[rec, 6 * k:6 * k + 6])
            if np.isfinite(cb).all():
                assert (cb[0::2] >= box[0::2]).all() and (cb[1::2] <= box[1::2]).all()


def test_one_leaf_scene_uses_child0_and_empty_child1():
    m = M.builtin("cube")
    ps = B.scene_words(m, F32, max_leaf=12)
    assert ps.n_records == 1 and ps.depth == 0
    nw = ps.node_words.reshape(-1, NODE_WORDS)
    assert nw[0, 12] == META_LEAF | (12 << META_COUNT_LSB) | 0
    assert nw[0, 13] == META_LEAF
    assert (f32(nw[0, 6:12:2]) == np.inf).all() and (f32(nw[0, 7:12:2]) == -np.inf).all()
    assert np.array_equal(f32(nw[0, 0:6]), [-1, 1, -1, 1, -1, 1])
    rays = C.random_rays(m, 300, seed=1)
    tr, bf = R.traverse_f64(ps, rays), R.brute_f64(ps, rays)
    assert np.array_equal(tr["hit"], bf["hit"]) and np.array_equal(tr["t"], bf["t"])
    assert (tr["nodes"] == 1).all()


# ------------------------------------------------------------------ traversal vs brute force
def test_traversal_matches_brute_force(scene):
    m, ps = scene
    rays = C.random_rays(m, 1200, seed=11)
    # Some rays with a finite range and a positive tmin.
    rays[::5, 7] = 1.5
    rays[1::7, 6] = 0.4
    tr = R.traverse_f64(ps, rays)
    bf = R.brute_f64(ps, rays)
    assert bf["hit"].mean() > 0.3, "the ray set must hit often"
    assert np.array_equal(tr["hit"], bf["hit"])
    assert np.array_equal(tr["t"], bf["t"])
    same = tr["prim"] == bf["prim"]
    # A different prim is only allowed as a tie at exactly the same t (a shared edge).
    assert same.mean() > 0.99
    if not same.all():
        idx = np.flatnonzero(~same)
        tt = R.t_f64(m, tr["prim"][idx], rays[idx])
        assert np.allclose(tt, bf["t"][idx], rtol=1e-6)
    assert tr["max_stack"].max() <= max(ps.depth - 1, 0)
    assert not tr["overflow"].any()
    # Culling works: far fewer triangle tests than triangles on average.
    if m.n_tris > 500:
        assert tr["tris"].mean() < 0.1 * m.n_tris


def test_bunny():
    if not BUNNY.is_file():
        pytest.skip(f"bunny scene not found at {BUNNY} (shared/scenes is not part of the repo)")
    m = M.load_mesh(BUNNY)
    assert m.n_tris == 16301
    ps = B.scene_words(m, F32)
    st = ps.stats
    assert st["max_depth"] <= B.max_depth_for_stack(B.DEFAULT_STACK_DEPTH)
    leaves, _ = decode_tree(ps.node_words, m.n_tris)
    assert sum(c for _, _, c, _ in leaves) == m.n_tris
    rays = C.frame_mesh(m).rays(48, 48)
    tr = R.traverse_f64(ps, rays)
    em = R.embree_trace(m, rays)
    assert tr["hit"].mean() > 0.2
    assert (tr["hit"] == em["hit"]).mean() > 0.995
    both = tr["hit"] & em["hit"]
    assert (tr["prim"][both] == em["prim"][both]).mean() > 0.99


def test_reduced_format_packing_is_conservative():
    try:
        from rtunit.model.softfloat import FloatFormat
    except ImportError:
        pytest.skip("rtunit.model.softfloat not present")
    fmt = FloatFormat(6, 9)                # a narrow format: rounding is coarse
    m = M.builtin("sphere:2")
    ps = B.scene_words(m, fmt)
    nw = ps.node_words.reshape(-1, NODE_WORDS)
    assert (nw[:, :12] >> (fmt.exp_w + fmt.man_w + 1) == 0).all(), "floats in the low bits"
    b = ps.bvh
    rec = B.record_order(b)
    inner = np.flatnonzero(~b.is_leaf)
    for n in inner:
        for k, child in enumerate((b.left[n], b.right[n])):
            box = B.decode(nw[rec[n], 6 * k:6 * k + 6], fmt.exp_w, fmt.man_w)
            pts = m.vertices[m.faces[b.order[b.start[child]:b.start[child] + b.count[child]]]]
            assert contains(box, pts.reshape(-1, 3))
    rays = C.random_rays(m, 500, seed=8)
    tr, bf = R.traverse_f64(ps, rays), R.brute_f64(ps, rays)
    assert np.array_equal(tr["hit"], bf["hit"]) and np.array_equal(tr["t"], bf["t"])


def test_overflowing_coordinates_rejected():
    m = M.builtin("cube")
    big = M.Mesh(m.vertices * 1e39, m.faces, "huge")
    with pytest.raises(B.BVHError, match="overflow"):
        B.scene_words(big, F32)
    bad = M.Mesh(np.where(m.vertices > 0, np.nan, m.vertices), m.faces, "nan")
    with pytest.raises(B.BVHError, match="finite"):
        B.scene_words(bad, F32)

"""Indexed triangles (fw/protocol.toml [ilayout]): the host's conversion, the RTL gather unit,
the SDRAM board's capacities and the host's refusal of a scene over any of them.

- ``rtunit.model.bvh.index_triangles`` / ``expand_indexed``: watertight records become index
  records plus a vertex buffer and back exactly (p0 p1 p2, n = 0, prim = record index);
- ``rtl/mem/rt_tri_gather.v`` (tests/tb/tb_tri_gather.v): random and directed requests with
  random stalls, out-of-order vertex answers and response back-pressure, against
  ``expand_indexed`` of the same memories;
- the SDRAM ULX3S-85F holds >= 1,000,000 triangles, and a golden session of it refuses a
  scene with more vertices than its vertex memory.
The simulated board end to end (bit-exact with the golden model, the MEMCRC read-back of all
three memories, cache counts) is tests/rtl/test_cache.py::test_sdram_board_bit_exact_with_misses.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import vsim
from rtunit import config
from rtunit import protocol as P
from rtunit.model import bvh

SOURCES = ["tests/tb/tb_tri_gather.v", "rtl/mem/rt_tri_gather.v"]


def _sphere_records(sub=2):
    from rtunit.scenes.mesh import builtin

    return bvh.scene_words(builtin(f"sphere:{sub}"), intersector="watertight")


def test_index_roundtrip():
    ps = _sphere_records()
    idx, vtx, prim = bvh.index_triangles(ps.tri_words)
    t = ps.tri_words.reshape(-1, P.TRI_WORDS)
    assert idx.size == ps.n_tris * P.TRI_IWORDS
    n_vtx = vtx.size // P.VTX_WORDS
    assert n_vtx < ps.n_tris                        # vertices are shared: fewer than triangles
    assert len(np.unique(vtx.reshape(-1, P.VTX_WORDS), axis=0)) == n_vtx   # each stored once
    e = bvh.expand_indexed(idx, vtx).reshape(-1, P.TRI_WORDS)
    assert np.array_equal(e[:, :9], t[:, :9])
    assert not e[:, 9:12].any()
    assert np.array_equal(e[:, 12], np.arange(ps.n_tris))
    assert np.array_equal(prim, t[:, 12])
    # first-use numbering: the first record's vertices are 0, 1, 2
    assert np.array_equal(bvh.expand_indexed(idx[:P.TRI_IWORDS], vtx[:3 * P.VTX_WORDS])[:9],
                          t[0, :9])
    bad = idx.copy()
    bad[1] |= np.uint32(0x7FFFFFFF)                 # index 2 of record 0 far beyond the buffer
    with pytest.raises(bvh.BVHError, match="names vertex"):
        bvh.expand_indexed(bad, vtx)


@pytest.mark.parametrize("bp", [0, 40])
def test_gather(tmp_path, bp):
    binary = vsim.build("tri_gather", "tb_tri_gather", SOURCES)
    rng = np.random.default_rng(bp + 1)
    ntri, nvtx = 256, 256
    vtx = rng.integers(0, 1 << 32, (nvtx, P.VTX_WORDS), dtype=np.uint64).astype(np.uint32)
    vi = rng.integers(0, nvtx, (ntri, 3))
    vi[0] = [7, 7, 7]                                 # directed: one vertex three times
    vi[1] = [nvtx - 1, 0, nvtx - 1]                   # the last and the first vertex
    packed = sum(vi[:, k].astype(np.uint64) << np.uint64(k * P.VTX_INDEX_BITS) for k in range(3))
    idx = np.stack([packed & np.uint64(0xFFFFFFFF), packed >> np.uint64(32)], 1).astype(np.uint32)
    want = bvh.expand_indexed(idx.reshape(-1), vtx.reshape(-1)).reshape(ntri, P.TRI_WORDS)
    reqs = [0, 1, 1, 1, ntri - 1] + [int(x) for x in rng.integers(0, ntri, 300)]
    tags = rng.integers(0, 16, len(reqs))
    gaps = np.where(rng.random(len(reqs)) < 0.5, 0, rng.integers(0, 6, len(reqs)))
    inp, im, vm, out = (tmp_path / f for f in ("in.hex", "i.hex", "v.hex", "out.log"))
    vsim.write_hex(inp, [(int(g) << 24) | (int(t) << 20) | r
                         for g, t, r in zip(gaps, tags, reqs)], 32)
    vsim.write_hex(im, [int(r[0]) | int(r[1]) << 32 for r in idx], 64)
    vsim.write_hex(vm, [sum(int(w) << (32 * k) for k, w in enumerate(r)) for r in vtx],
                   32 * P.VTX_WORDS)
    vsim.run(binary, {"in": inp, "imem": im, "vmem": vm, "out": out, "n": len(reqs),
                      "seed": 7 + bp, "bp": bp})
    lines = out.read_text().splitlines()
    assert "timeout" not in lines
    got = [ln.split() for ln in lines if " " in ln and not ln.startswith(("maxv", "cycles"))]
    assert len(got) == len(reqs)                  # one response per request, in order
    for i, ((tag, rec), r, t) in enumerate(zip(got, reqs, tags)):
        words = [(int(rec, 16) >> (32 * k)) & 0xFFFFFFFF for k in range(P.TRI_WORDS)]
        assert int(tag, 16) == t, i
        assert words == [int(w) for w in want[r]], f"response {i} (record {r})"
    maxv = int(next(ln for ln in lines if ln.startswith("maxv")).split()[1])
    assert maxv == 3                              # the three vertex reads are outstanding at once


def test_sdram_board_capacity():
    b = config.BOARDS["ulx3s-85f"]
    prec = b.precision
    assert b.tri_layout(prec) == "indexed"
    assert b.tri_records(prec) >= 1_000_000
    assert b.vtx_records(prec) >= 500_000           # a 1 M-triangle mesh has ~0.5 M vertices
    assert b.node_records("q16-watertight") >= 340_000
    sd = config.SDRAM_WORDS
    # the three memories fit the 32 MB at their power-of-two strides
    nstride = 1 << (P.QNODE_WORDS - 1).bit_length()
    assert ((b.node_records("q16-watertight") + 1) * nstride + b.tri_records(prec) * 2
            + b.vtx_records(prec) * 4) <= sd
    # Moller-Trumbore on the same board: whole records, no vertex memory
    assert b.tri_layout("fp32") == "records" and b.vtx_records("fp32") == 0
    assert b.rtl_params("fp32").get("VTX_CAP", 0) == 0
    assert b.rtl_params(prec)["VTX_CAP"] == b.vtx_cap
    # block-RAM boards keep the record layout
    for name in ("icebreaker", "ulx3s-85f-ebr", "sim"):
        assert config.BOARDS[name].tri_layout() == "records"


def test_golden_refuses_too_many_vertices():
    from rtunit.api import Session
    from rtunit.link.golden import GoldenDevice
    from rtunit.link.device import SceneTooBig
    from rtunit.scenes.mesh import builtin

    b = config.BOARDS["ulx3s-85f"]
    prec = config.precision(b.precision)
    mesh = builtin("sphere:2")                         # 320 triangles, 162 vertices
    small = replace(b, vtx_cap=161)
    s = Session(GoldenDevice(small, prec), precision=prec, board=small)
    with pytest.raises(SceneTooBig, match="162 vertices.*161 vertices"):
        s.upload(mesh)
    ok = replace(b, vtx_cap=162)
    s = Session(GoldenDevice(ok, prec), precision=prec, board=ok)
    s.upload(mesh)
    from rtunit.scenes.camera import random_rays

    rays = random_rays(mesh, 64, seed=2)
    got = s.trace(rays)
    ref = Session(GoldenDevice("sim", prec), precision=prec, board=config.BOARDS["sim"])
    ref.upload(mesh)
    want = ref.trace(rays)
    for k in ("hit", "t", "u", "v", "prim"):
        assert np.array_equal(got[k], want[k]), k     # the same original primitive ids
    assert got["hit"].sum() > 10


def test_device_refuses_too_many_vertices_before_writing():
    """A device reporting indexed triangles gets index records and vertices; the driver
    refuses, in one line and before any WRITE, a scene with more vertices than it holds."""
    from fakedev import FakeDevice
    from rtunit.link.device import Device, SceneTooBig

    ps = _sphere_records()
    n_vtx = bvh.index_triangles(ps.tri_words)[1].size // P.VTX_WORDS
    info = {"node_capacity": 2000, "tri_capacity": 2700, "vtx_capacity": n_vtx - 1,
            "tri_layout": P.TRI_LAYOUT["indexed"], "intersector": P.INTERSECTOR["watertight"]}
    with FakeDevice(info=info) as fake, Device(fake.url, timeout=2) as dev:
        images, nv, prim = dev.scene_images(ps.node_words, ps.tri_words, ps.n_records,
                                            ps.n_tris)
        assert [m for m, _ in images] == [P.MEM["NODE"], P.MEM["TRI"], P.MEM["VTX"]]
        assert nv == n_vtx and images[1][1].size == ps.n_tris * P.TRI_IWORDS
        with pytest.raises(SceneTooBig) as e:
            dev.upload(ps.node_words, ps.tri_words, ps.n_records, ps.n_tris)
        assert str(e.value) == (f"scene needs {ps.n_tris} triangles / {ps.n_records} nodes / "
                                f"{n_vtx} vertices; device holds 2700 triangles / 2000 nodes / "
                                f"{n_vtx - 1} vertices")
        assert fake.frames["WRITE"] == 0 and fake.frames["SCENE"] == 0


def test_fit_bounds_the_vertices(monkeypatch):
    """rtunit fit on an indexed board also decimates to what its vertex memory holds."""
    from rtunit.scenes.fit import fit_mesh
    from rtunit.scenes.mesh import builtin

    b = config.BOARDS["ulx3s-85f"]
    monkeypatch.setitem(config.BOARDS, "ulx3s-85f", replace(b, vtx_cap=1000))
    mesh = builtin("sphere:4")                         # 5,120 triangles, 2,562 vertices
    res = fit_mesh(mesh, "ulx3s-85f")
    packed = bvh.scene_words(res.mesh, intersector="watertight")
    n_vtx = bvh.index_triangles(packed.tri_words)[1].size // P.VTX_WORDS
    assert 800 <= n_vtx <= 1000 and res.tris_after < mesh.n_tris


def test_device_writes_the_indexed_images():
    """Upload to a device reporting indexed triangles: it receives the node words, index
    records and vertices (MEMCRC-checked), SCENE with the vertex count, and the bytes the
    driver sends (``Device.tx_bytes``) are exactly sdramfig.write_frame_bytes' count (the
    upload-time figure)."""
    from fakedev import FakeDevice
    from rtunit.link.device import Device
    from rtunit.measure.sdramfig import write_frame_bytes

    ps = _sphere_records(3)
    idx, vtx, prim = bvh.index_triangles(ps.tri_words)
    info = {"node_capacity": 2000, "tri_capacity": 2700, "vtx_capacity": 1000,
            "tri_layout": P.TRI_LAYOUT["indexed"], "intersector": P.INTERSECTOR["watertight"]}
    with FakeDevice(info=info) as fake, Device(fake.url, timeout=2) as dev:
        dev.info()
        dev.tx_bytes = 0
        dev.upload(ps.node_words, ps.tri_words, ps.n_records, ps.n_tris)
        assert dev.verified and dev.corrupt_blocks == 0 and dev.retried == 0
        np.testing.assert_array_equal(fake.node_mem[:ps.node_words.size], ps.node_words)
        np.testing.assert_array_equal(fake.tri_mem[:idx.size], idx)
        np.testing.assert_array_equal(fake.vtx_mem[:vtx.size], vtx)
        assert not fake.tri_mem[idx.size:].any() and not fake.vtx_mem[vtx.size:].any()
        assert np.array_equal(dev.prim_map, prim)
        scene = P.HEADER_BYTES + P.SCENE_DTYPE.itemsize + P.CRC_BYTES
        assert dev.tx_bytes == sum(write_frame_bytes(w.size)
                                   for w in (ps.node_words, idx, vtx)) + scene


def test_bunny_upload_within_two_seconds():
    """The bunny's upload to the SDRAM 85F in its configuration (q16 boxes, indexed
    triangles) is at most 2 s of line time at 3 Mbaud (the frames the driver sends; issue
    12's target), a third of the old layout's."""
    from pathlib import Path

    from rtunit.measure.sdramfig import write_frame_bytes
    from rtunit.scenes.mesh import load_mesh

    path = Path("/work/shared/scenes/bunny.ply")
    if not path.is_file():
        pytest.skip("bunny.ply not available")
    b = config.BOARDS["ulx3s-85f"]
    prec = config.precision(b.precision)
    mesh = load_mesh(path)
    new = bvh.scene_words(mesh, prec.fmt, intersector=prec.intersector, quantized=True)
    old = bvh.scene_words(mesh, prec.fmt, intersector=prec.intersector)
    idx, vtx, _ = bvh.index_triangles(new.tri_words)
    line_s = 10 / b.baud
    t_new = sum(write_frame_bytes(w.size) for w in (new.node_words, idx, vtx)) * line_s
    t_old = sum(write_frame_bytes(w.size) for w in (old.node_words, old.tri_words)) * line_s
    assert t_new <= 2.0 and t_new < t_old / 2.5


@pytest.mark.slow
def test_sdram_board_holds_its_last_records():
    """The simulated SDRAM ULX3S-85F (q16 nodes, indexed triangles) stores and reads back the
    last node record, the last index record (of 1,048,576) and the last vertex its INFO
    declares: random words written there alone (no full scene), each MEMCRC over that record
    equal to the host's CRC, the words between them untouched by the write (a record
    aliased to a lower address would change the CRC of the first record), and one word
    past each memory refused with OUT_OF_RANGE."""
    from rtunit.link.device import Device, DeviceError
    from rtunit.link.simulator import Simulator

    b = config.BOARDS["ulx3s-85f"]
    rng = np.random.default_rng(12)
    with Simulator(board=b) as sim, Device(sim.url, baud=b.baud, timeout=60) as dev:
        info = dev.info()
        assert info.tri_capacity == b.tri_records() >= 1_048_576
        assert info.node_capacity == b.node_records() and info.vtx_capacity == b.vtx_records()
        last = {"node": (P.QHEADER_WORDS + (info.node_capacity - 1) * P.QNODE_WORDS,
                         P.QNODE_WORDS),
                "tri": ((info.tri_capacity - 1) * P.TRI_IWORDS, P.TRI_IWORDS),
                "vtx": ((info.vtx_capacity - 1) * P.VTX_WORDS, P.VTX_WORDS)}
        first = {}
        for mem, (addr, n) in last.items():
            w0 = rng.integers(0, 1 << 32, n, dtype=np.uint64).astype(np.uint32)
            dev.write_mem(mem, 0, w0)
            first[mem] = P.crc32(w0.tobytes())
        for mem, (addr, n) in last.items():
            w = rng.integers(0, 1 << 32, n, dtype=np.uint64).astype(np.uint32)
            dev.write_mem(mem, addr, w)
            assert dev.memcrc(mem, addr, addr + n) == P.crc32(w.tobytes()), mem
            assert dev.memcrc(mem, 0, n) == first[mem], mem       # the first record kept
            with pytest.raises(DeviceError, match="OUT_OF_RANGE"):
                dev.write_mem(mem, addr + n, np.zeros(1, np.uint32))

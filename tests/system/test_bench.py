"""rtunit.measure.bench (``rtunit bench``): the saturated core testbench, its golden check and figures.

One small run per core (a built-in scene, 150 random rays, the ULX3S-85F configuration; ``seq``
rt_core and ``mt`` rt_core_mt, the latter also on fp32-mt: rt_tri_pipe) through the command
line with --json; the figures must be
consistent with each other and the results bit-exact.
The comparison itself must catch a single flipped bit and a lost result; the Fmax comes from
the tables in docs/boards.md and docs/accuracy.md.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from rtunit.measure import bench
from rtunit import cli
from rtunit.model import golden
from rtunit import protocol as P
from rtunit.link.simulator import ROOT


@pytest.mark.slow
@pytest.mark.parametrize("core,prec", [pytest.param("seq", "fp32-watertight",
                                                    marks=pytest.mark.full),
                                       ("mt", "fp32-watertight"),
                                       pytest.param("mt", "fp32-mt", marks=pytest.mark.full)])
def test_bench_cli_json(tmp_path, capsys, core, prec):
    out = tmp_path / "bench.json"
    extra = [] if prec == "fp32-watertight" else ["--precision", prec]   # the 85F's own
    rc = cli.main(["bench", "sphere", "--board", "ulx3s-85f-ebr", "--rays", "random", "--n", "150",
                   "--core", core, "--json", str(out), *extra])
    text = capsys.readouterr().out
    assert rc == 0, text
    r = json.loads(out.read_text())
    assert r["bit_exact"] is True and r["core"] == core
    assert r["n_rays"] == 150 and r["board"] == "ulx3s-85f-ebr" and r["precision"] == prec
    assert r["cycles_per_ray"] == pytest.approx(r["counters"]["cycles"] / 150)
    u = r["utilization"]
    assert all(0 < u[k] < 1 for k in ("setup", "box", "tri"))
    if core == "seq":
        # a ray costs at least its setup and one cycle per node and triangle record word
        assert r["cycles_per_ray"] > 14 * r["nodes_per_ray"] + 13 * r["tris_per_ray"]
        assert u["setup"] + u["box"] + u["tri"] <= u["busy"] <= 1.0      # one phase at a time
    else:
        # the units' busy cycles are their operations: one node, triangle, division each
        c = r["counters"]
        assert c["box"] == c["visits"] and c["tri"] == c["tests"]     # no any-hit rays here
        # 3 x 1/d, and Sx, Sy for watertight
        assert c["setup"] == (5 if prec == "fp32-watertight" else 3) * 150
        assert u["busy"] <= 1.0
    assert r["rays_per_s"] == pytest.approx(30e6 / r["cycles_per_ray"])
    if r["fmax_mhz"] is not None:
        assert r["rays_per_s_fmax"] == pytest.approx(r["fmax_mhz"] * 1e6 / r["cycles_per_ray"])
    assert "cycles/ray" in text and "bit-exact with the golden model: yes" in text


def test_bit_exact_catches_differences():
    want = np.zeros(5, dtype=P.HIT_DTYPE)
    want["id"] = np.arange(5)
    want["t"] = np.arange(5) * 7
    got = want[::-1].copy()                       # any order is fine
    assert bench.bit_exact(got, want)
    bad = got.copy()
    bad["t"][2] ^= 1
    assert not bench.bit_exact(bad, want)
    assert not bench.bit_exact(got[:4], want)     # a lost result
    dup = got.copy()
    dup["id"][0] = dup["id"][1]                   # one ray twice, another never
    assert not bench.bit_exact(dup, want)


def test_ray_and_hit_hex_are_the_stream_words():
    recs = golden.rays_to_words(np.array([[1.0, 2, 3, 4, 5, 6, 0, np.inf]]))
    recs["flags"] = 1
    word = int(bench.ray_hex(recs), 16)
    fields = ("ox", "oy", "oz", "dx", "dy", "dz", "tmin", "tmax", "id")
    assert word == sum(int(recs[f][0]) << (32 * k) for k, f in enumerate(fields)) | 1 << 288
    h = np.zeros(1, dtype=P.HIT_DTYPE)
    h[0] = (7, 1, 0x3F800000, 2, 3, 0xFFFFFFFF, 9, 4)
    w = 7 | 1 << 32 | 0x3F800000 << 40 | 2 << 72 | 3 << 104 | 0xFFFFFFFF << 136 | 9 << 168 | 4 << 184
    assert bench.hits_from_hex([f"{w:x}"])[0] == h[0]


def test_fmax_from_the_reports(tmp_path):
    md = tmp_path / "boards.md"
    md.write_text("# Boards\n\n| board | used | Fmax (nextpnr) | x |\n| --- | --- | --- | --- |\n"
                  "| **icebreaker**<br>iCE40UP5K | a | 14.8 MHz | 1 |\n"
                  "| **ulx3s-85f**<br>LFE5U-85F | b | - | 2 |\n")
    acc = tmp_path / "accuracy.md"
    acc.write_text("# x\n\n| config | intersector | board | Fmax MHz |\n|---|---|---|---|\n"
                   "| fp32 | watertight | ulx3s-85f | 33.5 |\n| fp32 | mt | ulx3s-85f | 30.8 |\n")
    kw = {"boards_md": md, "accuracy_md": acc}
    assert bench.fmax_mhz("icebreaker", **kw) == 14.8
    assert bench.fmax_mhz("icebreaker", "fp16-mt", **kw) == 14.8        # its own configuration
    assert bench.fmax_mhz("ulx3s-85f", **kw) is None                    # not built
    assert bench.fmax_mhz("ulx3s-85f", "q16-watertight", **kw) is None   # its own: boards.md
    assert bench.fmax_mhz("ulx3s-85f", "fp32-watertight", **kw) == 33.5  # another one
    assert bench.fmax_mhz("ulx3s-85f", "fp32-mt", **kw) == 30.8          # another one
    assert bench.fmax_mhz("ulx3s-85f", "fp16-watertight", **kw) is None
    assert bench.fmax_mhz("icebreaker", boards_md=tmp_path / "no.md") is None
    assert bench.fmax_mhz("ulx3s-85f") is not None                       # the repository's table


def test_bench_bad_rays_is_one_line_error(tmp_path, capsys):
    bad = tmp_path / "r.npy"
    np.save(bad, np.zeros((3, 5)))
    assert cli.main(["bench", "sphere", "--rays", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "expected primary, random or an .npy file" in err[0]


def test_unit_lanes_are_the_rtl_layers():
    """bench.UNIT_LANES (what folding divides, for the utilization figures) lists each unit's
    fp_lanes layers as the RTL instantiates them, in order."""
    files = {"box": "rt_box_pipe.v", "watertight": "rt_tri_wt_pipe.v", "mt": "rt_tri_pipe.v"}
    scale = (ROOT / "rtl" / "core" / "rt_tri_scale.v").read_text()
    for unit, name in files.items():
        text = (ROOT / "rtl" / "core" / name).read_text()
        # the triangle units' last layers are rt_tri_scale's: read them where it is instantiated
        at = text.find("rt_tri_scale #(")
        if at >= 0:
            text = text[:at] + scale + text[at:]
        nb = re.search(r"localparam integer NB = (\d+);", text)
        lanes = [int(nb.group(1)) if v == "NB" else int(v)
                 for v in re.findall(r"fp_lanes #\(\.OP\(\d\), \.LANES\((\w+)\)", text)]
        assert tuple(lanes) == bench.UNIT_LANES[unit], unit


def test_fold_interval_is_the_most_phases():
    assert bench.fold_interval("watertight", 1) == 1
    assert bench.fold_interval("watertight", 3) == 3
    assert bench.fold_interval("watertight", 4) == 3      # 9 lanes on 3 operators, as by 3
    assert bench.fold_interval("box", 5) == 4             # 12 lanes on 3 operators
    assert bench.fold_interval("mt", 2) == 2

"""docs/boards.md's SDRAM parts and the ULX3S board list, without building or simulating:
the per-module area parser on a small Yosys ``stat`` text, the "Scene in SDRAM" table on a
fake result dict, and the board names (every SDRAM ULX3S holds >= 1 M triangles and keeps
its block-RAM build as NAME-ebr)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from rtunit import config
from rtunit.measure import boardreport as br

STAT = r"""
=== $paramod$abc\leaf ===

        +----------Local Count, excluding submodules.
        |
       12 cells
       10   LUT4
        3   CCU2C
        1   DP16KD

=== top ===

        +----------Local Count, excluding submodules.
        |
        5 cells
        4   LUT4
        2   MULT18X18D
        2 submodules
        2   $paramod$abc\leaf

=== design hierarchy ===

        +----------Count including submodules.
        |
       29 top
"""


def test_module_areas_sums_submodule_instances():
    rows = {r["path"]: r for r in br.module_areas(STAT)}
    assert set(rows) == {"top", "top/leaf[0]", "top/leaf[1]"}
    top = rows["top"]
    assert (top["LUT4"], top["CCU2C"], top["DP16KD"], top["MULT18X18D"]) == (24, 6, 2, 2)
    assert top["lut"] == 24 + 2 * 6
    assert rows["top/leaf[1]"]["lut"] == 16
    assert br.module_areas(STAT)[0]["path"] == "top"            # largest first


BOARD_STAT = STAT.replace("=== top ===", "=== $paramod$def\\rtunit_top ===") + r"""
=== ulx3s_top ===

        +----------Local Count, excluding submodules.
        |
        1 cells
        1   LUT4
        1 submodules
        1   $paramod$def\rtunit_top
"""


def test_area_lines_name_the_largest_units():
    lines = br.area_lines("ulx3s-85f", br.module_areas(BOARD_STAT))
    assert lines[0].startswith("- **ulx3s-85f**: 36 LUT4 + 2 x CCU2C in rtunit_top")
    assert "2 DP16KD, 2 MULT18X18D" in lines[0]
    assert lines[1:] == ["  leaf[0] 16, 1 DP16KD;", "  leaf[1] 16, 1 DP16KD."]


def test_hier_script_is_noflatten_stat_only():
    text = br.yosys_script("ulx3s-25f", hier=True)
    assert "synth_ecp5 -top ulx3s_top -noflatten" in text
    assert "hier.stat stat -top ulx3s_top" in text
    assert "write_json" not in text
    assert "-noflatten" not in br.yosys_script("ulx3s-25f")


def _run(cpr: float, tris: int = 2000, exact: bool = True) -> dict:
    return {"cycles_per_ray": cpr, "tris": tris, "bit_exact": exact}


def test_sdram_section_formats_capacity_hits_and_ratio():
    bunny = {"node_hits": 900, "node_misses": 100, "tri_hits": 3, "tri_misses": 1,
             "tris": 16301, "full_tris": 16301}
    fig = {"board": "ulx3s-45f", "ebr": "ulx3s-45f-ebr", "size": 50,
           "cache": _run(1240.0), "ebr_run": _run(1000.0)}
    lines = br.sdram_section([{"board": "ulx3s-45f", "bunny": bunny, "fig": fig},
                              {"board": "ulx3s-85f", "bunny": dict(bunny, node_hits=0,
                                                                   node_misses=0),
                               "fig": dict(fig, cache=_run(1.0, exact=False))}])
    assert lines[0] == "## Scene in SDRAM"
    rows = [ln for ln in lines if ln.startswith("| **")]
    assert len(rows) == 2
    b = config.board("ulx3s-45f")
    assert f"{b.node_records():,} / {b.tri_records():,} / {b.vtx_records():,}" in rows[0]
    assert "90.0 % / 75.0 %" in rows[0]
    assert "1,240 vs 1,000 (`ulx3s-45f-ebr`): 1.24x" in rows[0]
    assert "bit-exact: yes" in rows[0] and "bit-exact: NO" in rows[1]
    assert "| - / 75.0 %" in rows[1]                            # no node requests
    assert br.sdram_section([]) == []


@pytest.mark.parametrize("name", [n for n in br.board_names() if n.startswith("ulx3s")])
def test_ulx3s_boards(name):
    b = config.board(name)
    assert br.fpga_of(name) is br.FPGAS[name.removesuffix("-ebr")]
    if b.mem_style == 2:
        assert b.tri_records() >= 1_000_000 and b.vtx_records() > 0
        assert f"{name}-ebr" in config.BOARDS                    # block RAM stays selectable
        lines = b.cache_lines + (b.vtx_lines,)
        assert all(n & (n - 1) == 0 for n in lines)
    else:
        assert name.endswith("-ebr") or f"{name}-ebr" not in config.BOARDS
        assert b.tri_cap < 1_000_000


def test_report_from_stored_results(tmp_path):
    """report(measure=False) on stored bunny.json / sdram.json of every board (no builds):
    the SDRAM boards' capacity column and their "Scene in SDRAM" rows."""
    import json

    for name in br.board_names():
        d = tmp_path / name
        d.mkdir()
        bunny = {"board": name, "scene": "bunny", "tris": 16301, "nodes": 5000,
                 "full_tris": 16301, "rays": 10000, "cycles_per_ray": 500.0,
                 "link_cycles_per_ray": 900.0, "nodes_per_ray": 10.0, "tris_per_ray": 5.0,
                 "node_hits": 99, "node_misses": 1, "tri_hits": 1, "tri_misses": 1,
                 "bit_exact": True, "wall_seconds": 1.0}
        (d / "bunny.json").write_text(json.dumps(bunny))
        if config.board(name).mem_style == 2:
            fig = {"board": name, "ebr": f"{name}-ebr", "size": 50,
                   "cache": _run(620.0), "ebr_run": _run(500.0)}
            (d / "sdram.json").write_text(json.dumps(fig))
    (tmp_path / "ulx3s-85f" / "hier.stat").write_text(BOARD_STAT)
    text = br.report(tmp_path / "boards.md", build=tmp_path, measure=False)
    sdram = [n for n in br.board_names() if config.board(n).mem_style == 2]
    assert sdram and "## Scene in SDRAM" in text
    section = text.split("## Scene in SDRAM")[1].split("## Notes")[0]
    for n in sdram:
        assert f"| **{n}** |" in section
        assert f"(`{n}-ebr`): 1.24x" in section
    assert "1,048,576 tris" in text and "32 MB SDRAM + caches" in text
    assert "99.0 % / 50.0 %" in section
    assert "Where the LUTs go:" in section and "- **ulx3s-85f**: 36 LUT4" in section


def test_makefile_builds_every_board():
    """`make bitstreams` (BOARDS_ALL) builds every board the report lists, and no other."""
    import re

    text = (br.ROOT / "Makefile").read_text()
    names = set()
    for var in ("BOARDS_ICE40", "BOARDS_ECP5"):
        names |= set(re.search(rf"^{var}\s*:=\s*(.*)$", text, re.M).group(1).split())
    assert names == set(br.board_names())


def test_unfinished_pnr_reports_its_last_estimate(tmp_path):
    """A build whose nextpnr was stopped (no ERROR, no normal end) is reported as unfinished,
    with the last placement estimate, and its placed resources; one that failed names the
    error."""
    d = tmp_path / "ulx3s-85f-ebr"
    d.mkdir()
    log = ("Info: \t        TRELLIS_COMB:   51836/  83640    61%\n"
           "Info: Max frequency for clock '$glbnet$clk': 21.80 MHz (FAIL at 30.00 MHz)\n"
           "Info: Max frequency for clock '$glbnet$clk': 36.40 MHz (PASS at 30.00 MHz)\n"
           "Info: Routing..\n")
    (d / "pnr.log").write_text(log)
    s = br._summary_or_failure("ulx3s-85f-ebr", build=tmp_path)
    assert not s["ok"]
    assert s["error"] == "nextpnr did not finish (placement estimate 36.40 MHz)"
    assert s["resources"]["TRELLIS_COMB"] == [51836, 83640]
    (d / "pnr.log").write_text(log + "ERROR: Max frequency 28.1 MHz misses 30 MHz\n")
    assert br._summary_or_failure("ulx3s-85f-ebr", build=tmp_path)["error"].startswith("Max freq")


def test_pnr_options_per_board_and_stage_params():
    """The 85F many-rays build routes with router2, every other board with nextpnr's default;
    a board's fp_add / fp_mul depth reaches rtunit_top only when it is not the default 2."""
    assert br.pnr_options("ulx3s-85f-ebr")[-2:] == ["--router", "router2"]
    assert br.pnr_options("ulx3s-85f-ebr@fp32-mt")[-2:] == ["--router", "router2"]
    assert "--router" not in br.pnr_options("ulx3s-85f")
    assert br.pnr_options("icebreaker") == list(br.FPGAS["icebreaker"].pnr_args)
    b = config.board("ulx3s-85f-ebr")
    assert "ADD_STAGES" not in b.rtl_params() and "MUL_STAGES" not in b.rtl_params()
    deep = dataclasses.replace(b, add_stages=3, mul_stages=4)
    assert deep.rtl_params()["ADD_STAGES"] == 3 and deep.rtl_params()["MUL_STAGES"] == 4


def test_pnr_that_runs_past_its_timeout_fails_in_one_line(tmp_path):
    """A nextpnr still running after ``timeout`` seconds is stopped and the build fails
    (router2 has no iteration limit), leaving no bitstream config behind."""
    import sys

    name = "ulx3s-85f-ebr"
    (tmp_path / name).mkdir()
    out = tmp_path / name / "pnr.config"
    out.write_text("stale\n")
    slow = f'"{sys.executable}" -c "import time; time.sleep(60)"'
    with pytest.raises(SystemExit, match=r"nextpnr did not finish within 0.02 min"):
        br.pnr(name, slow, out, build=tmp_path, timeout=1.2)
    assert not out.exists()
    assert float((tmp_path / name / "pnr.seconds").read_text()) < 30


def test_report_refreshes_one_board_and_keeps_the_rest(tmp_path):
    """``report --boards NAME`` rewrites NAME's table row and note from its build and keeps
    every other line of docs/boards.md as it was; a board without a line fails."""
    name = "ulx3s-85f-ebr"
    d = tmp_path / name
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({
        "ok": True, "fmax_mhz": 41.25, "pnr_seconds": 1234.0, "critical": ["a.b", "c"],
        "resources": {"TRELLIS_COMB": [40000, 83640], "DP16KD": [191, 208],
                      "MULT18X18D": [109, 156]}}))
    (d / "bunny.json").write_text(json.dumps({
        "cycles_per_ray": 60.0, "tris": 5111, "full_tris": 16301, "link_cycles_per_ray": 70.0,
        "bit_exact": True, "nodes_per_ray": 5.8, "tris_per_ray": 1.7}))
    old = ["# Boards", "", "| board | x |", "| --- | --- |",
           "| **ulx3s-12f**<br>LFE5U-12F | kept row |",
           f"| **{name}**<br>LFE5U-85F | **build fails: old** |", "", "## Notes", "",
           "- **ulx3s-12f**: kept note.", f"- **{name}**: old note.", ""]
    out = tmp_path / "boards.md"
    out.write_text("\n".join(old))
    text = br.report(out, build=tmp_path, measure=False, only=[name]).split("\n")
    assert text[:5] == old[:5] and text[6:10] == old[6:10] and text[-1] == ""
    assert text[5].startswith(f"| **{name}**<br>") and "41.2 MHz" in text[5]
    assert "build fails" not in text[5] and "DSP (18x18) 109 / 156" in text[5]
    # the many-rays core's busy cycles over the UART are a latency, not a rate it sustains
    assert "500,000" not in text[5] and "saturated: docs/performance.md" in text[5]
    assert text[10].startswith(f"- **{name}**: ") and "nextpnr 1234 s" in text[10]
    assert out.read_text().split("\n") == text
    out.write_text("\n".join(old[:5] + old[6:]))
    with pytest.raises(ValueError, match="no line"):
        br.report(out, build=tmp_path, measure=False, only=[name])
    with pytest.raises(ValueError, match="unknown board"):
        br.report(out, build=tmp_path, measure=False, only=["nope"])


def test_frame_builds_build_by_name():
    """`make bitstream BOARD=ulx3s-85f-frame`: a config.FRAME_BUILDS name is a build on its
    board's FPGA, in the build's own configuration (the frame unit's parameters reach the
    top), with its board's nextpnr options, in build/boards/NAME/."""
    for name, b in config.FRAME_BUILDS.items():
        assert br.fpga_of(name) is br.FPGAS[b.name.removesuffix("-ebr")]
        assert br.board_for(name) == b
        p = br.top_params(name)
        assert p["FRAME_UNIT"] == 1 and p["FRAME_PATHS"] == b.frame_paths
        assert p["TRI_CAP"] == b.tri_cap
        assert br.pnr_options(name) == br.pnr_options(b.name)
        assert f"build/boards/{name}/synth.json" in br.yosys_script(name)
        assert name not in br.board_names()          # not a board of docs/boards.md's list
    with pytest.raises(ValueError, match="unknown board"):
        br.split_build("ulx3s-85f-framex")

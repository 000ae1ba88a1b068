"""The accuracy/time report end to end in its quick form: configurations are built as
simulated boards, traced, checked bit for bit against the golden model (report.cycles raises
otherwise) and measured against the float64 reference.

``make test`` runs three of the ten configurations, both intersectors, the float formats
at both ends and the quantized boxes (``REDUCED``: fp32-watertight is the default simulator's
build, fp16-mt the iCEBreaker's own configuration); ``make test-full`` (marker ``full``) runs
all ten, each a simulator build of its own (a minute or two each from cold)."""

from __future__ import annotations

import numpy as np
import pytest

from rtunit import config as cfg
from rtunit.measure import accuracy as report


REDUCED = [("fp32", "watertight"), ("fp16", "mt"), ("q16", "watertight")]
EVERY = [(p, i) for p in cfg.PRECISIONS for i in cfg.INTERSECTORS]


def test_reduced_set_has_both_ends_and_intersectors():
    assert {"fp32", "fp16", "q16"} <= {p for p, _ in REDUCED} <= set(cfg.PRECISIONS)
    assert {i for _, i in REDUCED} == set(cfg.INTERSECTORS)
    assert (cfg.board("icebreaker").precision, "mt") in REDUCED


@pytest.mark.slow
@pytest.mark.parametrize("pairs", [pytest.param(REDUCED, id="reduced"),
                                   pytest.param(EVERY, id="every", marks=pytest.mark.full)])
def test_quick_report_covers_the_configurations(tmp_path, pairs):
    md, png = tmp_path / "accuracy.md", tmp_path / "accuracy.png"
    rows = report.run(True, list(cfg.PRECISIONS), list(cfg.INTERSECTORS), ["icebreaker"], md,
                      png, n_cycle_rays=64, log=print, pairs=pairs)
    sim_rows = [r for r in rows if r["board"] == "sim"]
    assert [(r["precision"], r["intersector"]) for r in sim_rows] == pairs
    for r in sim_rows:
        assert np.isfinite(r["cycles_primary"]) and r["cycles_primary"] > 0
        assert 0 <= r["hit_disagree"] < 0.05          # every configuration renders the scene
        assert r["grid_rays"] > 0
        if r["intersector"] == "watertight":
            assert r["grid_misses"] == 0, r          # no cracks between shared edges
    text = md.read_text()
    for p, _ in pairs:
        assert f"| {p} |" in text
    assert png.stat().st_size > 1000
    # the iCEBreaker's own build (make test builds it before pytest) gives its row board
    # figures and cycles from a simulation of its own core: the sim board's units at that
    # precision plus the board's resource options (no ray queue; rt_tri's register file in
    # block RAM, which costs no cycle since rt_tri reads operands a stage before issue), so
    # never faster than the sim board's
    ice = [r for r in rows if r["board"] == "icebreaker"]
    if (report.BOARD_BUILD / "icebreaker" / "summary.json").is_file():
        mine = (cfg.board("icebreaker").precision, "mt")
        own = [r for r in ice if (r["precision"], r["intersector"]) == mine]
        assert len(own) == 1 and own[0]["lut"] > 0
        assert own[0]["fmax_mhz"] >= cfg.board("icebreaker").clock_hz / 1e6
        sim_own = [r for r in sim_rows if (r["precision"], r["intersector"]) == mine]
        assert own[0]["cycles_primary"] >= sim_own[0]["cycles_primary"]

"""The code blocks of docs/api.md run as written (in order, in one namespace, in a temporary
working directory). A block preceded by an ``<!-- not run: why -->`` comment is skipped."""

from __future__ import annotations

import re

import pytest

from conftest import ROOT

FENCE = re.compile(r"(<!--\s*not run:[^>]*-->\s*\n)?```python\n(.*?)```", re.S)


def blocks(path):
    """(line number, source) of every fenced python block of ``path`` that is to be run."""
    text = path.read_text()
    return [(text.count("\n", 0, m.start(2)) + 1, m.group(2)) for m in FENCE.finditer(text)
            if not m.group(1)]


def test_api_md_examples_run(tmp_path, monkeypatch, capsys):
    doc = ROOT / "docs" / "api.md"
    todo = blocks(doc)
    assert len(todo) >= 5, "docs/api.md lost its examples"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("RTUNIT_PROGRESS", "0")
    ns: dict = {"__name__": "docs_api"}
    for line, src in todo:
        try:
            exec(compile(src, f"{doc}:{line}", "exec"), ns)
        except Exception as e:
            pytest.fail(f"docs/api.md block at line {line} failed: {type(e).__name__}: {e}")
    assert list(tmp_path.iterdir()) == []              # the examples write no files
    out = capsys.readouterr().out
    assert "of the rays hit" in out and "fp16" in out


def _cells(doc: str, board: str) -> list[str]:
    """The table cells of ``board``'s first row in ``doc``."""
    for line in (ROOT / "docs" / doc).read_text().splitlines():
        if line.startswith(f"| **{board}**") or line.startswith(f"| {board} |"):
            return [c.strip() for c in line.strip("|").split("|")]
    raise AssertionError(f"no row of {board} in {doc}")


def test_performance_figures_say_what_they_measure():
    """The README's performance line gives the many-rays core's saturated cycles per ray as
    docs/performance.md measures them, says that it is the core alone, and gives the end to
    end rate of docs/boards.md's link column; docs/boards.md does not present that core's
    busy cycles over the UART (a ray's latency) as a rate it sustains."""
    import re

    readme = " ".join((ROOT / "README.md").read_text().split())
    m = re.search(r"its core alone, saturated [^;]*?takes ([\d.]+) cycles per primary ray", readme)
    assert m, "README: the many-rays core's figure is not said to be the core alone, saturated"
    perf = [ln for ln in (ROOT / "docs" / "performance.md").read_text().splitlines()
            if ln.startswith("| ulx3s-85f-ebr | fp32-watertight | mt | primary")]
    assert perf and [c.strip() for c in perf[0].strip("|").split("|")][5] == m.group(1)
    e2e = re.search(r"end to end over the 3 Mbaud UART every board delivers about (\d+) k "
                    r"rays/s, ([\d,]+) at most", readme)
    assert e2e, "README: no end-to-end rate"
    link = _cells("boards.md", "ulx3s-85f-ebr")[9].split("<br>")[0]
    assert e2e.group(2) == link and int(e2e.group(1)) == round(int(link.replace(",", "")) / 1e3)
    boards = _cells("boards.md", "ulx3s-85f-ebr")
    busy = float(boards[7].split("<br>")[0])
    assert not boards[8][0].isdigit(), (f"docs/boards.md gives clock / {busy:g} busy cycles as "
                                        f"the many-rays core's rate: {boards[8]}")

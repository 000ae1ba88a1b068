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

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


@pytest.mark.slow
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


# ------------------------------------------------------------------ shell commands

SHELL_FENCE = re.compile(r"```(?:sh|bash|)\n(.*?)```", re.S)
INLINE = re.compile(r"`([^`\n]+)`")
COMMAND = re.compile(r"^(?:\.venv/bin/)?(rtunit [a-z].*|python -m rtunit\S*.*)$")
DOCS = ["README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))]


def commands(name: str) -> list[tuple[str, str]]:
    """(where, command) of every ``rtunit ...`` / ``python -m rtunit...`` command in the
    shell blocks and inline code of ``name``, comments cut off."""
    text = (ROOT / name).read_text()
    found = []
    for m in SHELL_FENCE.finditer(text):
        found += [ln.split("  #")[0].strip() for ln in m.group(1).splitlines()]
    found += [m.group(1).strip() for m in INLINE.finditer(text)]
    return [(name, c) for c in found if COMMAND.match(c)]


def _template(argv: list[str]) -> bool:
    """A usage pattern, not a command (placeholders, alternatives, optional parts)."""
    return any("|" in a or "[" in a or "..." in a or re.fullmatch(r"[A-Z][A-Za-z]*", a)
               for a in argv)


def test_docs_commands_parse_and_their_modules_exist(capsys):
    """Every rtunit command of the README and docs/ parses as the CLI reads it (no unknown
    command, flag or choice; a mention such as `rtunit trace` or `rtunit sim --link-faults` may
leave out what is required),
    and every ``python -m`` module it names exists (a moved module is caught here)."""
    import importlib.util
    import shlex

    from rtunit.cli import _parser

    checked = 0
    for where, cmd in (c for d in DOCS for c in commands(d)):
        argv = shlex.split(COMMAND.match(cmd).group(1))
        if argv[0] == "python":
            mod = argv[2]
            assert importlib.util.find_spec(mod) is not None, f"{where}: no module {mod}: {cmd}"
            checked += 1
            continue
        if _template(argv[1:]) or argv[1:] in (["--help"], ["--version"]):
            continue
        try:
            _parser().parse_args(argv[1:])
        except SystemExit:
            err = capsys.readouterr().err
            mention = ("arguments are required" in err or           # `rtunit trace`
                       ("expected one argument" in err and argv[-1].startswith("--")))
            if not mention:
                pytest.fail(f"{where}: `{cmd}` does not parse: {err.strip()}")
        checked += 1
    assert checked >= 20


def test_docs_dotted_names_exist():
    """Every ``rtunit.a.b.c`` the README and docs name in inline code is there."""
    import importlib

    missing = []
    for d in DOCS:
        for m in INLINE.finditer((ROOT / d).read_text()):
            name = re.match(r"rtunit(?:\.\w+)+", m.group(1))
            if not name or name.group(0) != m.group(1).split("(")[0].strip():
                continue
            parts = name.group(0).split(".")
            for k in range(len(parts), 0, -1):          # the longest importable prefix
                try:
                    obj = importlib.import_module(".".join(parts[:k]))
                    break
                except ImportError:
                    continue
            for attr in parts[k:]:
                obj = getattr(obj, attr, None)
                if obj is None:
                    missing.append(f"{d}: {name.group(0)}")
                    break
    assert not missing, missing


@pytest.mark.slow
def test_readme_commands_run(tmp_path, monkeypatch, capsys):
    """The README's first command block, as a new user types it, on built-in scenes: the
    render, trace and fit commands run (at tiny sizes, on the golden model, so no simulator
    build is needed) and write what they say; the rest must parse (the test above)."""
    import shlex

    from rtunit.cli import main

    block = SHELL_FENCE.findall((ROOT / "README.md").read_text())
    first = next(b for b in block if "rtunit render" in b)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("RTUNIT_PROGRESS", "0")
    ran = 0
    for line in first.splitlines():
        cmd = line.split("  #")[0].strip()
        argv = shlex.split(cmd)
        if argv[:2] == [".venv/bin/python", "-c"]:
            exec(compile(argv[2], "README.md", "exec"), {"__name__": "readme"})
            continue
        if not argv or argv[0] != ".venv/bin/rtunit" or argv[1] not in ("render", "trace", "fit"):
            continue
        args = argv[1:]
        if "--size" in args:
            args[args.index("--size") + 1] = "8x6"
        elif "--plan" in args:
            args += ["--size", "8x6"]
        if args[0] != "fit" and "--golden" not in args:
            args.append("--golden")
        assert main(args) == 0, f"README: `{cmd}` failed: {capsys.readouterr().err}"
        ran += 1
        if "--out" in args:
            assert (tmp_path / args[args.index("--out") + 1]).is_file(), cmd
    assert ran >= 5


def test_build_files_name_modules_that_exist():
    """Every ``python -m rtunit...`` of the Makefile and the CI workflows names a module."""
    import importlib.util

    files = [ROOT / "Makefile", *sorted((ROOT / ".github" / "workflows").glob("*.yml"))]
    mods = {m for f in files for m in re.findall(r"-m (rtunit[\w.]*)", f.read_text())}
    assert "rtunit.protocol" in mods
    assert [m for m in sorted(mods) if importlib.util.find_spec(m) is None] == []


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

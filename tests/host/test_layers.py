"""The host package's layers (docs/architecture.md, "Host layers"): read from the imports of
host/rtunit (ast, every import statement, also those inside functions), no module imports one
of a higher layer, and no modules import each other in a circle."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "host" / "rtunit"

LAYERS = [
    ("base", ["rtunit", "rtunit.protocol", "rtunit.files", "rtunit.progress", "rtunit.lazy",
              "rtunit.objcache"]),
    ("model", ["rtunit.model"]),
    ("config", ["rtunit.config"]),
    ("link", ["rtunit.link", "rtunit.toolchain"]),
    ("scenes", ["rtunit.scenes"]),
    ("renderer", ["rtunit.renderer"]),
    ("api", ["rtunit.api"]),
    ("measure", ["rtunit.measure"]),
    ("cli", ["rtunit.cli", "rtunit.__main__"]),
]
"""Bottom to top: a module may import its own layer and those below."""


def modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        if "hw" in p.relative_to(PKG).parts:
            continue
        parts = ("rtunit",) + p.relative_to(PKG).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The rtunit modules ``name`` (at ``path``) imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:              # ``from pkg import submodule``
                sub = f"{mod}.{a.name}"
                found.add(sub if sub in known else mod)
    out = set()
    for m in found:
        while m and m not in known:           # a name inside a module -> the module
            m = m.rpartition(".")[0]
        if m.startswith("rtunit") and m != name:
            out.add(m)
    return out


def layer_of(name: str) -> int:
    best, depth = None, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for pre in prefixes:
            if (name == pre or name.startswith(pre + ".")) and pre.count(".") > depth:
                best, depth = i, pre.count(".")
    if best is None:
        raise AssertionError(f"{name} is in no layer of tests/host/test_layers.py")
    return best


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    mods = modules()
    return {n: imports(n, p, set(mods)) for n, p in mods.items()}


def test_every_module_has_a_layer(graph):
    for name in graph:
        layer_of(name)


def test_no_import_runs_up_a_layer(graph):
    up = sorted(f"{a} ({LAYERS[layer_of(a)][0]}) imports {b} ({LAYERS[layer_of(b)][0]})"
                for a, deps in graph.items() for b in deps if layer_of(b) > layer_of(a))
    assert not up, "imports from a lower layer to a higher one:\n" + "\n".join(up)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle(graph):
    assert cycles(graph) == []


def test_the_checks_see_a_cycle_and_an_arrow_up():
    """The checks themselves: a made-up graph with a circle and an upward import fails both."""
    g = {"rtunit.api": {"rtunit.renderer.tracers"}, "rtunit.renderer.tracers": {"rtunit.api"}}
    assert cycles(g) == [["rtunit.api", "rtunit.renderer.tracers"]]
    assert layer_of("rtunit.renderer.tracers") < layer_of("rtunit.api")
    assert layer_of("rtunit.link.device") < layer_of("rtunit.measure.reliability")
    src = PKG / "model" / "bvh.py"
    assert "rtunit.protocol" in imports("rtunit.model.bvh", src, set(modules()))

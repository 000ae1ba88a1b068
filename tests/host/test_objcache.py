"""rtunit.objcache: Verilator's runtime is compiled once per cache, the model's own files every
time, and nothing wrong is handed out (another flag or source compiles again; a failed
compile is not kept)."""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

from rtunit import objcache, toolchain


def fake_compiler(tmp_path: Path) -> tuple[Path, Path]:
    """A 'compiler' that writes its arguments to the -o file and counts its runs (fails when
    an argument is -DFAIL)."""
    log = tmp_path / "runs.txt"
    cc = tmp_path / "fakecc"
    cc.write_text(f"""#!{sys.executable}
import sys
args = sys.argv[1:]
open({str(log)!r}, "a").write(" ".join(args) + "\\n")
if "-DFAIL" in args:
    sys.exit(3)
out = args[args.index("-o") + 1]
open(out, "w").write("obj of " + " ".join(a for a in args if a.endswith(".cpp")) + " "
                     + " ".join(a for a in args if a.startswith("-D")))
""")
    cc.chmod(cc.stat().st_mode | stat.S_IXUSR)
    return cc, log


def runs(log: Path) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def test_runtime_compiled_once_model_every_time(tmp_path, monkeypatch):
    cc, log = fake_compiler(tmp_path)
    inc = tmp_path / "include"
    inc.mkdir()
    (inc / "verilated_config.h").write_text("#define VERILATOR_VERSION 1\n")
    (inc / "verilated.cpp").write_text("int x;\n")
    model = tmp_path / "Vtop__ALL.cpp"
    model.write_text("int y;\n")
    cache = tmp_path / "cache"
    build1, build2 = tmp_path / "b1", tmp_path / "b2"
    for b in (build1, build2):
        b.mkdir()

    def compile_in(build: Path, src: Path, *flags: str) -> int:
        monkeypatch.chdir(build)
        return objcache.run(cache, [str(cc), "-Os", *flags, "-c", "-o", "out.o", str(src)])

    assert compile_in(build1, inc / "verilated.cpp") == 0
    assert runs(log) == 1
    assert compile_in(build2, inc / "verilated.cpp") == 0          # from the cache
    assert runs(log) == 1
    assert (build2 / "out.o").read_bytes() == (build1 / "out.o").read_bytes()

    assert compile_in(build2, inc / "verilated.cpp", "-DVM_TRACE=1") == 0   # another flag
    assert runs(log) == 2
    assert "VM_TRACE=1" in (build2 / "out.o").read_text()

    (inc / "verilated.cpp").write_text("int x2;\n")                  # another source
    assert compile_in(build1, inc / "verilated.cpp") == 0
    assert runs(log) == 3
    (inc / "verilated_config.h").write_text("#define VERILATOR_VERSION 2\n")   # another Verilator
    assert compile_in(build1, inc / "verilated.cpp") == 0
    assert runs(log) == 4

    assert compile_in(build1, model) == 0 and compile_in(build2, model) == 0   # never cached
    assert runs(log) == 6

    before = sorted(os.listdir(cache))
    assert compile_in(build1, inc / "verilated.cpp", "-DFAIL") == 3   # failure passed on ...
    assert sorted(os.listdir(cache)) == before                       # ... and not kept


def test_launcher_is_written_once_and_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setattr(toolchain, "BUILD", tmp_path)
    flags = toolchain.objcache_flags()
    assert flags[0] == "-MAKEFLAGS" and flags[1].startswith("OBJCACHE=")
    launcher = Path(flags[1].split("=", 1)[1])
    assert launcher.is_file() and os.access(launcher, os.X_OK)
    mtime = launcher.stat().st_mtime_ns
    assert toolchain.objcache_flags() == flags and launcher.stat().st_mtime_ns == mtime
    monkeypatch.setenv("RTUNIT_OBJCACHE", "0")
    assert toolchain.objcache_flags() == []

"""The simulated board's harness (sim/sim_main.cpp) with the test-only sim/loopback_top.v.

loopback_top is a real 8N1 UART receiver + transmitter at CLKS_PER_BIT clocks per bit that
echoes byte i XOR (i mod 256), i counted since reset: bytes only come back right if the
harness's serializer and mid-bit sampler keep the UART timing, and the XOR shows that device
state survives a host reconnect.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time

import numpy as np
import pytest
import serial

from rtunit.link.simulator import ROOT, Simulator, SimulatorError, build_sim
from rtunit.toolchain import verilator

LOOP_SOURCES = ["sim/loopback_top.v", "sim/sim_main.cpp"]
CPB = 4


@pytest.fixture(scope="module")
def binary():
    return build_sim("loopback", {"CLKS_PER_BIT": CPB}, top="loopback_top", sources=LOOP_SOURCES)


def scrambled(data: bytes, offset: int) -> bytes:
    a = np.frombuffer(data, np.uint8)
    k = ((np.arange(a.size) + offset) & 0xFF).astype(np.uint8)
    return (a ^ k).tobytes()


def read_exact(port, n: int, timeout: float = 30.0) -> bytes:
    out = bytearray()
    deadline = time.monotonic() + timeout
    while len(out) < n and time.monotonic() < deadline:
        out += port.read(n - len(out))
    return bytes(out)


def open_port(url):
    return serial.serial_for_url(url, baudrate=3_000_000, timeout=1)


def test_loopback_top_lints_clean():
    r = subprocess.run([verilator(), "--lint-only", "-Wall", "--top-module", "loopback_top",
                        "sim/loopback_top.v"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "%Warning" not in r.stderr + r.stdout


def test_build_is_cached(binary):
    mtime = binary.stat().st_mtime_ns
    again = build_sim("loopback", {"CLKS_PER_BIT": CPB}, top="loopback_top",
                      sources=LOOP_SOURCES)
    assert again == binary and again.stat().st_mtime_ns == mtime
    assert binary.parent.parent == ROOT / "build" / "sim"
    assert binary.parent.name.startswith("loopback-")


def test_roundtrip_all_byte_values(binary):
    rng = np.random.default_rng(0)
    data = bytes(range(256)) * 2 + rng.integers(0, 256, 5000, dtype=np.uint8).tobytes()
    with Simulator(binary) as sim:
        assert sim.url.startswith("socket://127.0.0.1:")
        with open_port(sim.url) as port:
            port.write(data)
            got = read_exact(port, len(data))
    assert got == scrambled(data, 0)
    st = sim.stats
    assert sim.returncode == 0
    assert st["bytes_from_host"] == st["bytes_to_device"] == len(data)
    assert st["bytes_from_device"] == st["bytes_to_host"] == len(data)
    assert st["framing_errors"] == 0 and st["clks_per_bit"] == CPB
    # every byte costs 10 bit times on each wire; the echo overlaps the next byte's reception
    assert st["cycles"] >= 10 * CPB * len(data)
    assert sim.cycles_per_second > 0


def test_reconnect_keeps_device_state(binary):
    a = os.urandom(300)
    b = os.urandom(200)
    with Simulator(binary) as sim:
        with open_port(sim.url) as port:
            port.write(a)
            assert read_exact(port, len(a)) == scrambled(a, 0)
        with open_port(sim.url) as port:          # same board, new host session
            port.write(b)
            assert read_exact(port, len(b)) == scrambled(b, len(a))
    assert sim.stats["connections"] == 2
    assert sim.stats["bytes_to_host"] == len(a) + len(b)


def test_burst_is_buffered_not_lost(binary):
    # Write everything before reading anything: the harness must buffer both directions.
    data = os.urandom(150_000)
    with Simulator(binary) as sim:
        with open_port(sim.url) as port:
            port.write(data)
            got = read_exact(port, len(data), timeout=60)
    assert len(got) == len(data)
    assert got == scrambled(data, 0)


def test_idle_harness_does_not_clock(binary):
    with Simulator(binary) as sim:
        with open_port(sim.url) as port:
            port.write(b"xyz")
            assert read_exact(port, 3) == scrambled(b"xyz", 0)
            s1 = sim.poll_stats()
            time.sleep(0.3)
            s2 = sim.poll_stats()
    # Once idle_o is high and the UART lines are quiet the harness blocks in poll(): the
    # cycle count stands still however long the host waits.
    assert s2["cycles"] == s1["cycles"]
    assert s2["idle_seconds"] > s1["idle_seconds"]


def test_max_seconds_exits_cleanly(binary):
    sim = Simulator(binary, max_seconds=0.3).start()
    assert sim.wait(timeout=20) == 0
    assert sim.stats is not None and sim.stats["cycles"] >= 16   # reset cycles at least


def test_stdin_eof_exits(binary, tmp_path):
    stats = tmp_path / "s.json"
    p = subprocess.Popen([str(binary), "--watch-stdin", "--stats", str(stats)],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.readline().decode().startswith("socket://127.0.0.1:")
    p.stdin.close()
    assert p.wait(timeout=20) == 0
    p.stdout.close()
    p.stderr.close()
    assert json.loads(stats.read_text())["connections"] == 0


def test_clks_per_bit_mismatch_is_refused(binary):
    with pytest.raises(SimulatorError, match="does not match the Verilated CLKS_PER_BIT"):
        Simulator(binary, clks_per_bit=CPB + 1).start()


def test_bad_option_is_reported(binary):
    with pytest.raises(SimulatorError, match="unknown option"):
        Simulator(binary, extra_args=["--bogus"]).start()


def test_port_in_use_is_one_line_reason(binary):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(SimulatorError) as e:
            Simulator(binary, port=port).start()
    first = str(e.value).splitlines()[0]
    assert "exited with code 2" in first and f"bind 127.0.0.1:{port}" in first


def _faulty_echo(binary, spec, data):
    with Simulator(binary, link_faults=spec) as sim:
        with open_port(sim.url) as port:
            port.timeout = 0.3
            port.write(data)
            got = bytearray()
            while True:
                c = port.read(65536)
                if not c:
                    break
                got += c
    return bytes(got), sim.stats["faults"]


def test_link_faults_damage_both_directions_reproducibly(binary):
    data = bytes(range(256)) * 40
    spec = "drop=0.01,flip=0.01,dup=0.01,garbage=0.002,seed=3"
    got, f = _faulty_echo(binary, spec, data)
    again, f2 = _faulty_echo(binary, spec, data)
    assert got == again and f == f2                  # the seed fixes the damage
    other, _ = _faulty_echo(binary, spec.replace("seed=3", "seed=4"), data)
    assert other != got
    for d in ("to_device", "to_host"):
        n = f[d]["bytes"]
        assert n >= len(data) * 0.97
        for k, p in (("drop", 0.01), ("flip", 0.01), ("dup", 0.01)):
            assert 0.5 * p * n < f[d][k] < 1.6 * p * n, (d, k, f[d])
        assert f[d]["garbage"] > 0
    assert got != scrambled(data, 0)
    # every delivered byte is accounted for: drops remove one, dups and garbage add
    assert f["to_device"]["bytes"] == len(data)


def test_link_faults_stall_delays_but_keeps_bytes(binary):
    data = os.urandom(4000)
    got, f = _faulty_echo(binary, "stall=20,stall_rate=0.002,seed=1", data)
    assert got == scrambled(data, 0)
    assert f["to_device"]["stall"] + f["to_host"]["stall"] > 0


def test_bad_link_fault_spec_is_one_line():
    from rtunit.link.simulator import link_fault_spec

    assert link_fault_spec({"drop": 1e-3, "seed": 5}) == "drop=0.001,seed=5"
    for bad, msg in (("drop=2", "probability"), ("bogus=1", "unknown link fault"),
                     ("drop", "KEY=VALUE"), ("seed=-1", "non-negative")):
        with pytest.raises(ValueError, match=msg):
            link_fault_spec(bad)


@pytest.mark.parametrize("missing", ["compiler", "make"])
def test_missing_build_tool_is_one_line(tmp_path, monkeypatch, missing):
    """Without a C++ compiler (or make) on the machine, a simulator build says so in one
    line before it starts, instead of Verilator's failed compile log."""
    from rtunit.link import simulator

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    if missing == "make":                        # a compiler, but no make
        (bin_dir / "g++").symlink_to(shutil.which("g++"))
    monkeypatch.setenv("PATH", str(bin_dir))
    monkeypatch.delenv("CXX", raising=False)
    monkeypatch.setattr(simulator, "SIM_DIR", tmp_path / "sim")   # nothing cached
    with pytest.raises(RuntimeError) as e:
        simulator.build_sim("missing-tools", quiet=True)
    msg = str(e.value)
    assert "\n" not in msg and ("C++ compiler" if missing == "compiler" else "make") in msg

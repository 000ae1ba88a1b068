"""rtunit.model.shade, the compiler of the frame unit's programs into rt_shade's ROM: the
scheduled order computes exactly what the programs compute, the registers fit and do not
collide, and the generated header is deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from rtunit.model import frame as F
from rtunit.model import shade as S
from rtunit.model.softfloat import FloatFormat


def _inputs(fmt, prog, rng, n=300):
    regs = {}
    for name in S._inputs(F.PROGRAMS[prog]):
        bits = rng.integers(0, 1 << fmt.width, n, dtype=np.uint64)
        vals = fmt.from_float(rng.normal(size=n) * 2.0 ** rng.uniform(-4, 4, n))
        regs[name] = np.where(rng.random(n) < 0.2, bits, vals).astype(np.uint64)
    return regs


@pytest.mark.parametrize("fmt", [FloatFormat(8, 23), FloatFormat(5, 10)], ids=["fp32", "fp16"])
def test_scheduled_programs_compute_the_same(fmt, monkeypatch):
    """Every program in its scheduled (ROM) order gives every register bit for bit what the
    model's order gives, NaNs and infinities included."""
    rng = np.random.default_rng(fmt.man_w)
    for prog in S.PROGRAM_IDS:
        regs = _inputs(fmt, prog, rng)
        want = F.run(prog, dict(regs), fmt)
        sched = S.schedule(F.PROGRAMS[prog])
        assert sorted(sched) == sorted(F.PROGRAMS[prog])        # the same rows
        monkeypatch.setitem(F.PROGRAMS, prog, sched)
        got = F.run(prog, dict(regs), fmt)
        monkeypatch.undo()
        for k, v in want.items():
            assert np.array_equal(np.asarray(got[k]), np.asarray(v)), (prog, k)


def test_register_allocation_has_no_collisions():
    """A scratch register is never overwritten while a later row still reads its name, and
    persistent names have one number each, below the scratch bank."""
    c = S.compile_programs()
    assert len(set(c.regs.values())) == len(c.regs) and max(c.regs.values()) < 1 << S.P_W
    for prog in S.PROGRAM_IDS:
        rows = S.schedule(F.PROGRAMS[prog])
        local = c.scratch[prog]
        holder = {}                          # register -> the name whose value it holds
        for dst, _op, *args in rows:
            for a in args:
                if a in local:
                    assert holder.get(local[a]) == a, (prog, a)
            if dst in local:
                holder[local[dst]] = dst
    assert sum(len(F.PROGRAMS[p]) + 1 for p in S.PROGRAM_IDS) == len(c.rows)


def test_header_is_deterministic_and_complete(tmp_path):
    text = S.vh_text()
    assert text == S.vh_text()
    for p in S.PROGRAM_IDS:
        assert f"SH_PROG_{p} " in text
    for n in S.OUTPUTS:
        assert f"SH_REG_{n.upper()} " in text
    out = tmp_path / "gen" / "rt_shade_prog.vh"
    assert S.main(["--vh", str(out)]) == 0 and out.read_text() == text

"""The plan's duration predicts the dry run (issue 7 item 9): every thermal method shipped.

Every example method and grammar sample that soaks a chamber, and every stdlib procedure that
does (called with its defaults), is checked against ``examples/rigs/virtual.toml`` and dry-run on
its FMUs. Planned and simulated durations agree within 10 % in total and for each soak: the
checker predicts soaks from the rig file's thermal model (``[devices.X.thermal]``), which is
what the chamber and DUT FMUs simulate. A dry run takes a fraction of a second here.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl import ast as A
from inertest_dsl.check import check_source
from inertest_dsl.check.library import stdlib
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL = ROOT / "examples" / "rigs" / "virtual.toml"
TOLERANCE = 0.10
# values for procedure parameters without a default, by type (the grid temperatures)
REQUIRED = {"temperature": ["-40 degC", "70 degC", "-10 degC"]}
ROLE_ARGS = {"chamber": "chamber", "rotary_axis": "head", "channel": "meter",
             "rate_axis": "table"}
ROLE_BY_NAME = {"gyro": "rate_gyro"}  # a gyro channel parameter records the rate gyro


def _has_soak(text: str) -> bool:
    return ".soak until" in text


def _file_methods() -> list[tuple[str, str]]:
    """Shipped methods that check on the virtual rig and soak (also through a ``use`` file)."""
    files = sorted((ROOT / "examples" / "methods").glob("*.itm")) \
        + sorted((ROOT / "grammar" / "samples" / "valid").glob("*.itm"))
    rig = load_rig(VIRTUAL)
    out = []
    for p in files:
        res = check_source(SourceText.from_path(p), rig)
        if res.plan is not None and any(s.op == "soak" for s in res.plan.commands()):
            out.append((str(p.relative_to(ROOT)), p.read_text("utf-8")))
    return out


def _stdlib_methods() -> list[tuple[str, str]]:
    out = []
    procs, _ = stdlib()
    for pid, pdef in sorted(procs.items()):
        body = pdef.source.text[_offset(pdef.source.text, pdef.proc.span.line):]
        if not _has_soak(body.split("\nprocedure ", 1)[0]):
            continue
        args, temps = [], iter(REQUIRED["temperature"])
        for prm in pdef.proc.params:
            if prm.type.name in ROLE_ARGS:
                role = ROLE_BY_NAME.get(prm.name, ROLE_ARGS[prm.type.name])
                args.append(f"{prm.name}: {role}")
            elif prm.default is None:
                args.append(f"{prm.name}: {next(temps)}")
        text = ('method "duration of ' + pid + '"\nversion 1.0.0\npurpose "plan vs dry run"\n'
                'dut accelerometer {\n  model "AK-10"\n  serial required\n}\n'
                "rig {\n  head : dividing_head(axes: 1, spindle: horizontal)\n"
                "  chamber : climatic_chamber\n  meter : voltmeter\n"
                "  table : rate_table(axes: 1)\n  rate_gyro : voltmeter\n}\n"
                f"sequence {{\n  r = {pid}({', '.join(args)})\n}}\n")
        out.append((pid, text))
    return out


def _offset(text: str, line: int) -> int:
    return sum(len(ln) for ln in text.splitlines(keepends=True)[: line - 1])


CASES = _file_methods() + _stdlib_methods()


def test_cases_cover_the_thermal_library():
    names = [n for n, _ in CASES]
    assert {"examples/methods/ak10_acceptance.itm", "grammar/samples/valid/06_use_procedure.itm",
            "grammar/samples/valid/13_thermal.itm"} <= set(names)
    assert {"thermal.accel_linear", "thermal.accel_piecewise", "thermal.accel_cubic"} <= set(names)


@pytest.fixture(scope="module")
def rig():
    from rigs.fmu.build import build_all

    build_all()
    return load_rig(VIRTUAL)


@pytest.mark.parametrize("name,text", CASES, ids=[n for n, _ in CASES])
def test_planned_duration_matches_dry_run(rig, name, text):
    from rigs.fmu.rig import FmuRig

    res = check_source(SourceText(str(ROOT / name) if "/" in name else f"{name}.itm", text), rig)
    assert res.ok, res.sink.render()
    plan = res.plan
    steps = list(plan.commands())
    assert any(s.op == "soak" for s in steps)
    starts: list[float] = []
    fr = FmuRig(rig, seed=3)
    try:
        run = Executor(plan, fr, Operator(), keep_raw=False,
                       progress=lambda i, n, step, ex: starts.append(fr.clock.now())).run()
    finally:
        fr.close()
    assert run.status == "completed", run.fault
    assert len(starts) == len(steps)
    actual = starts[1:] + [run.t_virtual]
    for k, s in enumerate(steps):
        if s.op == "soak":
            took = actual[k] - starts[k]
            assert abs(s.duration - took) <= max(TOLERANCE * took, 60.0), \
                (f"{name}: soak at {s.where.file}:{s.where.line} (step {k + 1}) planned "
                 f"{s.duration:.0f} s, took {took:.0f} s")
    assert abs(plan.duration - run.t_virtual) <= TOLERANCE * run.t_virtual, \
        f"{name}: planned {plan.duration:.0f} s, dry run {run.t_virtual:.0f} s"


def test_fallback_without_thermal_model_is_the_ramp_rule(tmp_path):
    """A rig file without ``thermal`` tables keeps the old estimate: ramp time + window."""
    text = VIRTUAL.read_text("utf-8")
    bare = "\n".join(ln for ln in text.splitlines()
                     if not ln.startswith(("[devices.ch1.thermal]", "[devices.ak10.thermal]",
                                           "start =", "tau_fixture =", "tau =")))
    p = tmp_path / "bare.toml"
    p.write_text(bare, encoding="utf-8")
    bare_rig = load_rig(p)
    assert not bare_rig.devices["ch1"].thermal
    method = ('method "m"\nversion 1.0.0\npurpose "p"\ndut accelerometer { model "A"\n'
              'serial required }\nrig { chamber : climatic_chamber\n meter : voltmeter }\n'
              "sequence {\n  chamber.temperature -35 degC ramp 2 K/min\n"
              "  chamber.soak until stable within 0.3 K over 10 min timeout 3 h\n}\n")
    res = check_source(SourceText("m.itm", method), bare_rig)
    soak = next(s for s in res.plan.commands() if s.op == "soak")
    assert soak.duration == pytest.approx(60.0 / 2 * 60 + 600)  # 60 K at 2 K/min + window
    modelled = check_source(SourceText("m.itm", method), load_rig(VIRTUAL))
    soak2 = next(s for s in modelled.plan.commands() if s.op == "soak")
    assert soak2.duration > soak.duration + 1800  # two 10-min lags behind the air

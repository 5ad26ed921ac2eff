"""The optical-gyro example methods: both check clean on the virtual rig (observability and
predicted u reported) and dry-run with shortened parameters to passing verdicts."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

REPO = Path(__file__).resolve().parents[2]
RIG = REPO / "examples" / "rigs" / "virtual.toml"
SHORT = {
    "fog_bias_noise": {"runs     : int = 2": "runs     : int = 3",
                       "segments : int = 36": "segments : int = 3",
                       "segment  : time = 100 s": "segment  : time = 20 s",
                       "warmup   : time = 10 min": "warmup   : time = 1 s",
                       "off_time : time = 10 min": "off_time : time = 1 s",
                       "[1 deg/s, 10 deg/s, 100 deg/s, 300 deg/s]": "[10 deg/s, 100 deg/s, 300 deg/s]",
                       "[1, 1, 6, 17]": "[1, 1, 1]", "sf_steps : int = 4": "sf_steps : int = 3",
                       "noise_record : time = 2 h": "noise_record : time = 5 min",
                       "monte_carlo: 20": "monte_carlo: 4"},
    "rlg_lockin": {"fine            : int = 40": "fine            : int = 20",
                   "dwell           : time = 10 s": "dwell           : time = 5 s"},
}


@pytest.mark.parametrize("name", sorted(SHORT))
def test_example_checks_and_dry_runs(name, tmp_path):
    from rigs.fmu.build import build_all

    build_all()
    rig = load_rig(RIG)
    path = REPO / "examples" / "methods" / f"{name}.itm"
    text = path.read_text(encoding="utf-8")
    full = check_source(SourceText(str(path), text), rig)
    assert full.plan is not None and not [d for d in full.sink.items if d.severity == "error"]
    for a, b in SHORT[name].items():
        assert a in text, a
        text = text.replace(a, b)
    if name == "rlg_lockin":
        text = text.replace("fine: fine,", "fine: fine, fine_step: lockin_expected / 10,")
    res = check_source(SourceText(str(path), text), rig)
    assert res.plan is not None, res.sink.render()
    r = run_method(res.plan, str(RIG), dut={"serial": "EX-1"}, out=tmp_path, seed=2)
    assert r.status == "completed", r.fault
    assert r.verdicts and all(v.outcome == "PASS" for v in r.verdicts), \
        [(v.text, v.value, v.outcome) for v in r.verdicts]
    assert (r.folder / "raw.h5").is_file()

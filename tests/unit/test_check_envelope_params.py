"""A rig-file model parameter that is not a number never makes the envelope check raise (the
coil-current rule reads the coil constants from the parameters; a fuzzed rig had a string)."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

REPO = Path(__file__).resolve().parents[2]


def test_text_coil_constant_is_ignored_not_raised(tmp_path):
    text = (REPO / "examples/rigs/virtual.toml").read_text(encoding="utf-8")
    bad = text.replace("par_coil_constant_1 = 1.0e-4", 'par_coil_constant_1 = "1e309 sec"')
    assert bad != text
    p = tmp_path / "rig.toml"
    p.write_text(bad.replace('"../../rigs/', f'"{REPO}/rigs/'), encoding="utf-8")
    method = (REPO / "examples/methods/magnetic_susceptibility.itm").read_text(encoding="utf-8")
    res = check_source(SourceText("m.itm", method), load_rig(p))   # must not raise
    assert res.ok, res.sink.render()   # the other two pairs' constants still bound the current

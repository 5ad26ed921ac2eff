"""The band spectrum of ``level``: the plan's parameters and the located E368-E371."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.check.acoustic_spectrum import OCTAVE, THIRD_OCTAVE, overall_db
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.dialects import DIALECT_DIR

RIG = """name = "spectrum"
[devices.ac1]
kind = "acoustic"
{binding}
[devices.ac1.envelope]
level = "150 dB_SPL"
frequency = ["{f_lo}", "10 kHz"]

[devices.dmm1]
kind = "voltmeter"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::10.0.0.9::5025::SOCKET" }}

[roles]
horn = "ac1"
meter = "dmm1"
"""
FMU = 'fmu = "acoustic_chamber"'


def driver(dialect: str = "generic-acoustic") -> str:
    return (f'driver = {{ transport = "scpi", dialect = "{dialect}", '
            f'resource = "TCPIP::10.0.0.8::5025::SOCKET" }}')


# an octave spectrum whose energetic sum is 140.0 dB
OCT = [128.0, 131.0, 134.0, 135.0, 133.5, 131.0, 128.0, 124.0]
OCT140 = [x + 140.0 - overall_db(OCT) for x in OCT]


def method(spectrum: str, level: str = "140 dB_SPL") -> str:
    return ('method "spectrum"\nversion 1.0.0\npurpose "check"\n'
            'dut accelerometer { model "AV-20" serial required }\n'
            "rig { horn : acoustic  meter : voltmeter }\n"
            f"sequence {{\n  horn.level {level} spectrum {spectrum} for 1 s\n  horn.off\n}}\n")


def levels(xs) -> str:
    return "[" + ", ".join(f"{x:.6f} dB_SPL" for x in xs) + "]"


def check(tmp_path: Path, text: str, binding: str = FMU, f_lo: str = "45 Hz"):
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(binding=binding, f_lo=f_lo), encoding="utf-8")
    res = check_source(SourceText("m.itm", text), load_rig(p))
    errs = [(d.code, d.message, d.span.line, d.span.column) for d in res.sink.items
            if d.severity == "error"]
    step = res.plan.sequence[0] if res.plan is not None else None
    return errs, step


@pytest.mark.parametrize("shape, slope", [("pink", -1.0), ("white", 0.0)])
def test_a_shape_is_carried_in_the_plan(tmp_path, shape, slope) -> None:
    errs, step = check(tmp_path, method(f'"{shape}"'))
    assert errs == [] and step.params == {"level": 140.0, "spectrum": shape,
                                          "spectrum_slope": slope}


@pytest.mark.parametrize("bands", [OCTAVE, THIRD_OCTAVE])
def test_band_levels_are_carried_in_the_plan(tmp_path, bands) -> None:
    xs = [120.0 - 0.2 * k for k in range(len(bands))]
    xs = [x + 140.0 - overall_db(xs) for x in xs]
    errs, step = check(tmp_path, method(levels(xs)))
    assert errs == []
    assert step.params["band_fc"] == pytest.approx(list(bands))
    assert step.params["band_spl"] == pytest.approx(xs)


def test_an_unknown_shape_or_a_wrong_list_is_e368_at_the_operand(tmp_path) -> None:
    errs, _ = check(tmp_path, method('"blue"'))
    assert [(c, ln, col) for c, _, ln, col in errs] == [("E368", 7, 34)] and "'blue'" in errs[0][1]
    errs, _ = check(tmp_path, method("[130 dB_SPL, 131 dB_SPL]"))
    assert [c for c, *_ in errs] == ["E368"] and "a list of 2" in errs[0][1]
    errs, _ = check(tmp_path, method("[" + ", ".join(["5 g"] * 8) + "]"))
    assert [c for c, *_ in errs] == ["E368"] and "non-level" in errs[0][1]


def test_a_band_outside_the_frequency_range_is_e369_at_its_element(tmp_path) -> None:
    errs, step = check(tmp_path, method(levels(OCT140)), f_lo="100 Hz")
    assert [c for c, *_ in errs] == ["E369"] and step is None
    # the 62.5 Hz band, the first element of the list
    assert errs[0][2:] == (7, 35) and "63 Hz" in errs[0][1]


def test_band_levels_that_do_not_sum_to_the_level_are_e370(tmp_path) -> None:
    errs, _ = check(tmp_path, method(levels(OCT140), level="136 dB_SPL"))
    assert [c for c, *_ in errs] == ["E370"] and "140.00 dB SPL" in errs[0][1]
    errs, _ = check(tmp_path, method(levels(OCT140), level="139.2 dB_SPL"))
    assert errs == []  # within the spl_stable band


def test_a_dialect_without_the_spectrum_commands_is_e371(tmp_path) -> None:
    assert check(tmp_path, method(levels(OCT140)), binding=driver())[0] == []
    assert check(tmp_path, method('"pink"'), binding=driver())[0] == []
    lines = (DIALECT_DIR / "generic-acoustic.toml").read_text().splitlines()
    mine = tmp_path / "old-acoustic.toml"
    mine.write_text("\n".join(ln for ln in lines if not ln.startswith(("set_band_spl",
                                                                       "set_shape"))) + "\n")
    errs, _ = check(tmp_path, method(levels(OCT140)), binding=driver(str(mine)))
    assert [c for c, *_ in errs] == ["E371"] and "no set_band_spl" in errs[0][1]
    errs, _ = check(tmp_path, method('"white"'), binding=driver(str(mine)))
    assert [c for c, *_ in errs] == ["E371"] and "no set_shape" in errs[0][1]
    # a level without a spectrum needs none of them
    errs, _ = check(tmp_path, method("x").replace(" spectrum x", ""), binding=driver(str(mine)))
    assert errs == []

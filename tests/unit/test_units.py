"""Every DSL unit to SI, to 12 significant digits, against hand-computed factors."""

from __future__ import annotations

import math

import pytest

from inertest_dsl import units as U
from inertest_dsl.check import check_source
from inertest_dsl.estimates import register_estimator
from inertest_dsl.parse import parser
from inertest_dsl.source import SourceText

PI = math.pi
DEG = PI / 180.0
G0 = 9.80665  # standard gravity, m/s^2 (CGPM 1901)
MMHG = 13.5951 * G0 * 1000 * 1e-3  # conventional mmHg: 13.5951 g/cm^3 * g0 * 1 mm = Pa


# outputs need an estimator (E218): a stand-in for the criteria-unit test below
@register_estimator("tests.units_probe",
                    outputs={"temp": "K", "sens": "V/(m/s^2)", "gsens": "V/(rad/s)"})
def _probe(rows):  # pragma: no cover - never run, only checked
    """Test stand-in: outputs in K, V/(m/s^2) and V/(rad/s) for the criteria-unit test."""
    raise NotImplementedError

# unit text -> (SI factor, dimension name or None for a compound without a name)
TABLE = {
    "deg": (DEG, "angle"), "°": (DEG, "angle"), "arcmin": (DEG / 60, "angle"),
    "arcsec": (DEG / 3600, "angle"), "rad": (1.0, "angle"), "rev": (2 * PI, "angle"),
    "rpm": (2 * PI / 60, "angular_rate"), "deg/s": (DEG, "angular_rate"),
    "deg/h": (DEG / 3600, "angular_rate"), "deg/s^2": (DEG, "angular_acceleration"),
    "deg/√h": (DEG / 60, None), "deg/sqrt(h)": (DEG / 60, None),
    "g": (G0, "acceleration"), "mg": (G0 * 1e-3, "acceleration"),
    "µg": (G0 * 1e-6, "acceleration"), "ug": (G0 * 1e-6, "acceleration"),
    "m/s^2": (1.0, "acceleration"), "ppm": (1e-6, "dimensionless"), "%": (1e-2, "dimensionless"),
    "K": (1.0, "temperature"), "K/min": (1 / 60, "temperature_rate"),
    "Hz": (1.0, "frequency"), "kHz": (1e3, "frequency"), "oct/min": (1 / 60, "sweep_rate"),
    "dB": (1.0, "level"), "dB_SPL": (1.0, "sound_level"), "mT": (1e-3, "magnetic_field"),
    "µT": (1e-6, "magnetic_field"), "uT": (1e-6, "magnetic_field"), "nT": (1e-9, "magnetic_field"),
    "mmHg": (MMHG, "pressure"), "hPa": (100.0, "pressure"), "kPa": (1e3, "pressure"),
    "%RH": (1e-2, "humidity"), "V": (1.0, "voltage"), "mV": (1e-3, "voltage"),
    "µV": (1e-6, "voltage"), "mA": (1e-3, "current"), "A": (1.0, "current"),
    "V/g": (1 / G0, None), "mV/g": (1e-3 / G0, None), "mV/(deg/s)": (1e-3 / DEG, None),
    "V/(rad/s)": (1.0, None), "mV/K": (1e-3, None), "s": (1.0, "time"), "ms": (1e-3, "time"),
    "us": (1e-6, "time"), "µs": (1e-6, "time"), "min": (60.0, "time"), "h": (3600.0, "time"),
    "mm": (1e-3, "length"), "m": (1.0, "length"), "N": (1.0, "force"), "kg": (1.0, "mass"),
    "W": (1.0, "power"), "cpm": (1 / 60, "frequency"),
}


def close12(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)


def test_hand_constants():
    assert close12(MMHG, 133.322387415)
    assert close12(DEG / 3600, 4.84813681109536e-6)  # 1 deg/h in rad/s
    assert close12(DEG / 60, 2.90888208665722e-4)  # 1 deg/√h in rad/√s
    assert close12(1e-3 / DEG, 0.0572957795130823)  # 1 mV/(deg/s) in V/(rad/s)


@pytest.mark.parametrize("unit", sorted(TABLE))
def test_factor_to_12_digits(unit):
    factor, dim = TABLE[unit]
    info = U.unit_info(unit)
    assert close12(info.factor, factor), (unit, info.factor, factor)
    assert info.offset == 0.0
    assert close12(U.to_si(2.5, unit), 2.5 * factor)
    assert close12(U.from_si(U.to_si(7.25, unit), unit), 7.25)
    if dim is not None:
        assert info.dimension == dim
        assert info.dims == U.dims_of_dimension(dim)


@pytest.mark.parametrize("unit", sorted(TABLE))
def test_quantity_is_one_token(unit):
    toks = list(parser().lex(f"12.5 {unit}"))
    assert [t.type for t in toks] == ["QUANTITY"], (unit, toks)
    toks = list(parser().lex(f"3{unit}"))  # without a blank too
    assert [t.type for t in toks] == ["QUANTITY"], (unit, toks)


def test_root_forms_agree():
    a, b = U.unit_info("deg/√h"), U.unit_info("deg/sqrt(h)")
    assert a.dims == b.dims and close12(a.factor, b.factor)
    assert dict(a.dims) == {"[angle]": 1.0, "[time]": -0.5}


def test_micro_sign_and_u_agree():
    for a, b in (("µg", "ug"), ("µT", "uT"), ("µV", "uV"), ("µs", "us")):
        assert U.unit_info(a).dims == U.unit_info(b).dims
        assert U.unit_info(a).factor == U.unit_info(b).factor


def test_degc_is_absolute_alone_and_a_difference_in_compounds():
    c = U.unit_info("degC")
    assert (c.factor, c.offset, c.dimension) == (1.0, 273.15, "temperature")
    assert close12(U.to_si(25, "degC"), 298.15)
    assert close12(U.to_si(-40, "degC"), 233.15)
    assert close12(U.from_si(298.15, "degC"), 25.0)
    assert close12(U.from_si(10.0, "degC", difference=True), 10.0)
    r = U.unit_info("degC/min")
    assert r.offset == 0.0 and close12(r.factor, 1 / 60) and r.dimension == "temperature_rate"
    assert U.unit_info("mV/degC").offset == 0.0 and close12(U.unit_info("mV/degC").factor, 1e-3)


@pytest.mark.parametrize("bad", ["sec", "furlong", "deg/", "V/(", "mK/min/", "deg**", "1//s"])
def test_unknown_units_raise_unit_error(bad):
    with pytest.raises(U.UnitError):
        U.unit_info(bad)


def test_display_uses_customary_units():
    assert U.display(math.radians(30), "angular_rate") == "30 deg/s"
    assert U.display(373.15, "temperature") == "100 degC"
    assert U.display(3 / 60, "temperature_rate") == "3 K/min"
    assert U.display(G0 * 50, "acceleration") == "50 g"


# ------------------------------------------------------------ units through the checker
METHOD = '''method "units"
version 1.0.0
purpose "units through the checker"
dut accelerometer {
  model "X"
  serial required
}
rig {
  chamber : climatic_chamber
  meter   : voltmeter
}
conditions {
  temperature 25 degC ± %s
  pressure    750 mmHg ± 30 mmHg
  humidity    65 %%RH ± 15 %%RH
}
parameters {
  temps : list[temperature] = [-40 degC, 25 degC]
}
procedure t.probe(meter: channel)
  estimator tests.units_probe
  outputs { temp: "K", sens: "V/(m/s^2)", gsens: "V/(rad/s)" }
{
  record meter for 1 s as zero
}
sequence {
  chamber.temperature 70 degC ramp 1 degC/min
  chamber.soak until stable within %s over 1 min timeout 1 h
  r = t.probe(meter: meter)
}
criteria {
  r.temp within 25 degC ± %s
  r.sens within 1 V/g ± 500 ppm
  r.gsens within 10 mV/(deg/s) ± 2 %%
}
'''


@pytest.mark.parametrize("tol", ["10 K", "10 degC"])
def test_degc_tolerances_are_differences(tol):
    small = tol.replace("10", "0.5")
    text = METHOD % (tol, small, small.replace("0.5", "2"))
    res = check_source(SourceText("u.itm", text), None)
    assert res.ok, res.sink.render()
    plan = res.plan
    cond = {c.name: c for c in plan.conditions}
    assert close12(cond["temperature"].nominal, 298.15)
    assert close12(cond["temperature"].tolerance, 10.0)
    assert close12(cond["pressure"].nominal, 750 * MMHG)
    assert close12(cond["pressure"].tolerance, 30 * MMHG)
    assert close12(cond["humidity"].nominal, 0.65) and close12(cond["humidity"].tolerance, 0.15)
    assert plan.parameters["temps"] == pytest.approx([233.15, 298.15], rel=1e-12)
    temp, soak = [s for s in plan.sequence if s.op in ("temperature", "soak")]
    assert close12(temp.setpoint, 343.15) and close12(temp.ramp, 1 / 60)
    assert close12(soak.tolerance, 0.5) and close12(soak.target, 343.15)
    by = {c.parameter: c for c in plan.criteria}
    assert by["temp"].validator == "within"
    assert close12(by["temp"].args["nominal"], 298.15)
    assert close12(by["temp"].args["tolerance"], 2.0)
    assert by["sens"].validator == "within_percent"
    assert close12(by["sens"].args["nominal"], 1 / G0) and close12(by["sens"].args["fraction"], 5e-4)
    assert close12(by["gsens"].args["nominal"], 1e-2 / DEG)
    assert close12(by["gsens"].args["fraction"], 0.02)

"""`inertest estimate` never returns a wrong number with exit 0 (issue 7 items 12-16).

One test per class of bad input; each asserts exit 1 (or 2 for usage) and one ``error:`` line,
or, where the input is acceptable (a UTF-8 BOM), the same numbers as the clean file.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from inertest_dsl import estimates
from inertest_dsl.cli import main
from inertest_dsl.estimates import Estimate, ParameterEstimate, estimator, estimator_ids

G = 9.80665
OK = "angle [deg],u [V],u_u [V]\n270,{d!r},1e-5\n90,{u!r},1e-5\n"
B0, K = 0.012, 0.05


def tumble_csv(tmp_path, text=None, name="t.csv"):
    p = tmp_path / name
    p.write_text(text if text is not None else OK.format(d=B0 - K * G, u=B0 + K * G))
    return p


def run(capsys, *args):
    rc = main(["estimate", *map(str, args)])
    out = capsys.readouterr()
    return rc, out.out, out.err


def one_error(rc, err, *words):
    assert rc == 1, err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)


def test_clean_tumble_gives_the_truth(tmp_path, capsys):
    rc, out, err = run(capsys, "accel.tumble_2pos", "--data", tumble_csv(tmp_path), "--json")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["parameters"]["bias_x"]["value"] == pytest.approx(B0, rel=1e-12)
    assert doc["parameters"]["scale_factor_x"]["value"] == pytest.approx(K, rel=1e-12)


def test_column_unit_of_the_wrong_dimension(tmp_path, capsys):
    p = tumble_csv(tmp_path, "angle [deg],u [degC],u_u [V]\n270,1,1e-5\n90,2,1e-5\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "t.csv:1", "column 'u'",
              "'degC' is not a unit of the channel output (V)")
    p = tumble_csv(tmp_path, "angle [m/s^2],u [V]\n270,1\n90,2\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "'m/s^2' is not a unit of angle")


def test_dimensioned_column_without_unit_says_which_unit(tmp_path, capsys):
    p = tumble_csv(tmp_path, "angle,u [V],u_u [V]\n270,1,1e-5\n90,2,1e-5\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2],
              "column 'angle' has no unit", "write 'angle [deg]'")
    p = tumble_csv(tmp_path, "angle [deg],u,u_u [V]\n270,1,1e-5\n90,2,1e-5\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "write 'u [V]'")


def test_text_column_takes_no_unit(tmp_path, capsys):
    p = tumble_csv(tmp_path, "mounting [V],angle [deg],u [V],u_u [V]\nS_z,270,1,1e-5\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "'mounting' is text")


@pytest.mark.parametrize("setting, words", [
    ("gravity=9.8 deg", "'deg' is not a unit of acceleration"),
    ("gravity=9.8", "has no unit"),
    ("gravity=nan", "'nan' is not a number"),
    ("gravity=inf m/s^2", "not a number"),
    ("gravity=1e999 m/s^2", "not a finite number"),
    ("unit=furlong", "unknown unit 'furlong'"),
    ("unit=degC", "not a usable output unit"),
    ("pendulous=maybe", "'maybe' is not true or false"),
    ("weights=heavy", "'heavy' is not one of auto, absolute, relative"),
    ("nope=1", "has no parameter 'nope'"),
])
def test_set_values_are_checked(tmp_path, capsys, setting, words):
    one_error(*run(capsys, "accel.tumble_2pos", "--data", tumble_csv(tmp_path), "--set",
                   setting)[::2], words)


def test_set_int_bool_and_units_convert(tmp_path, capsys):
    rc, out, err = run(capsys, "accel.tumble_2pos", "--data", tumble_csv(tmp_path), "--json",
                       "--set", "gravity=9806.65 mm/s^2", "--set", "pendulous=yes")
    assert rc == 0, err
    assert json.loads(out)["parameters"]["scale_factor_x"]["value"] == pytest.approx(K, 1e-12)
    p = tumble_csv(tmp_path, "angle [deg],u [V],u_u [V]\n" + "".join(
        f"{a},{B0 + K * G * np.sin(np.radians(a))!r},1e-5\n" for a in range(0, 360, 30)))
    one_error(*run(capsys, "accel.sequential_rotations", "--data", p, "--set",
                   "harmonics=1.5")[::2], "not a whole number")


def test_duplicated_column(tmp_path, capsys):
    p = tumble_csv(tmp_path, "angle [deg],u [V],u [V]\n270,1,1\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2],
              "column 'u' appears twice (columns 2 and 3)")


def test_bad_encodings_and_bom(tmp_path, capsys):
    text = OK.format(d=B0 - K * G, u=B0 + K * G)
    for name, data, words in [("u16.csv", text.encode("utf-16"), "UTF-16"),
                              ("u16le.csv", text.encode("utf-16-le"), "NUL bytes"),
                              ("latin.csv", ("# é\n" + text).encode("latin-1"), "not UTF-8")]:
        p = tmp_path / name
        p.write_bytes(data)
        one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], name, words)
    p = tmp_path / "bom.csv"
    p.write_bytes(b"\xef\xbb\xbf" + text.encode())
    rc, out, err = run(capsys, "accel.tumble_2pos", "--data", p, "--json")
    assert rc == 0, err
    ref = run(capsys, "accel.tumble_2pos", "--data", tumble_csv(tmp_path), "--json")[1]
    assert json.loads(out) == json.loads(ref)


def test_newline_in_quoted_cell(tmp_path, capsys):
    p = tumble_csv(tmp_path, 'mounting,angle [deg],u [V],u_u [V]\n"S\n_z",270,1,1e-5\n')
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "t.csv:2",
              "quoted cell runs over a line break")


@pytest.mark.parametrize("cell", ["nan", "inf", "-Infinity", "1e999", "0x10", "12 V", "1,5"])
def test_cells_must_be_finite_numbers(tmp_path, capsys, cell):
    p = tumble_csv(tmp_path, f'angle [deg],u [V],u_u [V]\n270,"{cell}",1e-5\n90,1,1e-5\n')
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "t.csv:2", "column 'u'")


def test_missing_required_column_and_unused_columns(tmp_path, capsys):
    p = tumble_csv(tmp_path, "angle [deg],u_u [V]\n270,1e-5\n90,1e-5\n")
    one_error(*run(capsys, "accel.tumble_2pos", "--data", p)[::2], "needs the column(s) u")
    p = tumble_csv(tmp_path, OK.format(d=B0 - K * G, u=B0 + K * G).replace(
        "u_u [V]\n", "u_u [V],closure\n").replace("1e-5\n", "1e-5,no\n"))
    rc, out, err = run(capsys, "accel.tumble_2pos", "--data", p)
    assert rc == 0 and "column(s) closure are not inputs" in err


@pytest.fixture
def fake_estimator():
    """A registered estimator whose result the test chooses (removed afterwards)."""
    box = {}

    @estimates.register_estimator("test.fake", outputs={"a": "V"},
                                  columns={"u": estimates.Column("x", "channel", True)})
    def fake(rows):
        """A fake for the CLI tests."""
        return box["make"](rows)

    yield box
    estimates._REGISTRY.pop("test.fake", None)


def test_json_is_valid_with_non_finite_results(tmp_path, capsys, fake_estimator):
    fake_estimator["make"] = lambda rows: Estimate(
        "test.fake", {"a": ParameterEstimate("a", float("nan"), math.inf, "V")},
        residuals=np.array([np.nan, 1.0]))
    p = tumble_csv(tmp_path, "u [V]\n1\n2\n")
    rc, out, err = run(capsys, "test.fake", "--data", p, "--json")
    assert rc == 1 and "no finite result for a" in err
    doc = json.loads(out, parse_constant=lambda c: pytest.fail(f"bare {c} in JSON"))
    assert doc["parameters"]["a"]["value"] is None and doc["parameters"]["a"]["u"] is None
    assert "non_finite" in doc["parameters"]["a"]["flags"] and "non_finite" in doc["flags"]
    assert doc["residuals"] == [None, 1.0]


def test_estimator_crash_is_one_line(tmp_path, capsys, fake_estimator):
    fake_estimator["make"] = lambda rows: 1 / 0
    one_error(*run(capsys, "test.fake", "--data", tumble_csv(tmp_path, "u [V]\n1\n"))[::2],
              "test.fake cannot estimate from these data (ZeroDivisionError")


def _imu_csv(tmp_path, rows):
    cols = ["accel_x", "accel_y", "accel_z"]
    lines = ["mounting,angle [deg]," + ",".join(f"{c} [V],{c}_u [V]" for c in cols)]
    for r in rows:
        lines.append(f"{r['mounting']},{float(np.degrees(r['angle']))!r}," + ",".join(
            f"{float(r[c])!r},2e-6" for c in cols))
    p = tmp_path / "imu.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_json_has_flags_dof_chi2_condition_residuals(tmp_path, capsys):
    from tests.verification.test_estimators_synthetic import G as GS
    from tests.verification.test_estimators_synthetic import case_8pos

    rows, _, truth, _ = case_8pos()
    rc, out, err = run(capsys, "imu.accel_triad_8pos", "--data", _imu_csv(tmp_path, rows),
                       "--json", "--set", f"gravity={GS!r} m/s^2")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["dof"] == 24 - 12 and doc["chi2"] == pytest.approx(0.0, abs=1e-6)
    assert 1.0 <= doc["condition"] < 10
    assert np.shape(doc["residuals"]) == (8, 3)
    for name, tv in truth.items():
        p = doc["parameters"][name]
        assert {"value", "u", "U", "unit", "dof", "flags"} <= set(p)
        assert p["value"] == pytest.approx(tv, rel=1e-9, abs=1e-15)


def test_lists_and_fixed_mappings(tmp_path, capsys):
    from tests.verification.test_estimators_synthetic import G as GS
    from tests.verification.test_estimators_synthetic import case_8pos

    rows, _, truth, _ = case_8pos()
    data = _imu_csv(tmp_path, rows)
    base = ["imu.general_lsq", "--data", data, "--json", "--set", f"gravity={GS!r} m/s^2"]
    rc, out, err = run(capsys, *base, "--set", "blocks=bias,linear")
    assert rc == 0, err
    free = json.loads(out)["parameters"]
    assert free["bias_x"]["value"] == pytest.approx(truth["bias_x"], rel=1e-9)
    bx = float(truth["bias_x"]) * 1e3
    rc, out, err = run(capsys, *base, "--set", "blocks=bias,linear",
                       "--fix", f"bias_x={bx!r} mV±0.001")
    assert rc == 0, err
    fixed = json.loads(out)["parameters"]
    assert "bias_x" not in fixed or fixed["bias_x"]["value"] == pytest.approx(truth["bias_x"])
    assert fixed["scale_factor_x"]["value"] == pytest.approx(truth["scale_factor_x"], rel=1e-9)
    rc2, out2, _ = run(capsys, *base, "--set", "blocks=bias,linear",
                       "--set", f"fixed=bias_x={bx!r} mV±0.001 mV")
    assert rc2 == 0 and json.loads(out2)["parameters"] == fixed
    one_error(*run(capsys, *base, "--fix", "bias_x=1 deg")[::2], "'deg' is not a unit of")
    one_error(*run(capsys, *base, "--fix", "nope=1 V")[::2], "has no output 'nope'")
    one_error(*run(capsys, *base, "--set", "blocks=bias,,linear")[::2], "comma-separated list")


def test_thermal_from_a_csv_of_inner_results(tmp_path, capsys):
    a, b, T0 = 2e-4, 3e-5, 298.15
    lines = ["T [degC],bias_x [mV],bias_x_u [mV],scale_factor_x [V/(m/s^2)],"
             "scale_factor_x_u [V/(m/s^2)]"]
    for T in (25.0, 65.0, 25.0, -15.0):
        dT = T + 273.15 - T0
        lines.append(f"{T},{(0.01 + a * dT) * 1e3!r},0.01,{0.5 + b * dT!r},1e-6")
    p = tmp_path / "inner.csv"
    p.write_text("\n".join(lines) + "\n")
    rc, out, err = run(capsys, "thermal.accel_linear", "--data", p, "--json",
                       "--set", "nominal=25 degC", "--set", "T_u=0 K")
    assert rc == 0, err
    ps = json.loads(out)["parameters"]
    assert ps["bias_tempco_x"]["value"] == pytest.approx(a, rel=1e-9)
    assert ps["scale_factor_tempco_x"]["value"] == pytest.approx(b, rel=1e-9)
    assert ps["bias_x"]["value"] == pytest.approx(0.01, rel=1e-12)
    bad = tmp_path / "bad.csv"
    bad.write_text("T [degC],bias_x [degC]\n25,1\n")
    one_error(*run(capsys, "thermal.accel_linear", "--data", bad)[::2], "column 'bias_x'")
    bad.write_text("T,bias_x [V]\n25,1\n")
    one_error(*run(capsys, "thermal.accel_linear", "--data", bad)[::2], "write 'T [degC]'")


def test_help_lists_every_estimator_and_marks_required_columns(capsys):
    assert main(["estimate", "--help"]) == 0
    out = capsys.readouterr().out
    for pid in estimator_ids():
        line = next(ln for ln in out.splitlines() if ln.strip().startswith(pid + " "))
        assert len(line.split(None, 1)[1]) > 10, line   # a one-line summary
    assert main(["estimate", "accel.tumble_2pos", "--help"]) == 0
    out = capsys.readouterr().out
    assert "  u                    (required)" in out
    assert "  u_u                  (optional)" in out
    assert all(c.required for k, c in estimator("accel.tumble_2pos").columns.items() if k == "u")

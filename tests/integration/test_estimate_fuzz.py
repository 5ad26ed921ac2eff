"""Fuzz `inertest estimate` with hostile CSVs: bad encodings, wrong or missing units, NaN and
huge numbers, ragged rows, quotes, duplicated columns, hostile --set values.

Whatever the input, the command returns 0, 1 or 2 and no exception escapes; a refusal is one
``error:`` line; a success under --json is strictly valid JSON whose numbers are all finite
unless flagged ``non_finite`` (then the exit code is 1). Bounded to about 20 s.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inertest_dsl.cli import main
from tests.fuzz_profiles import examples

# a numpy warning printed on the user's terminal is a finding too (overflow, 0/0)
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

PROCS = ["accel.tumble_2pos", "accel.cross_coupling_6pos", "accel.sequential_rotations",
         "imu.accel_triad_8pos", "imu.general_lsq", "imu.gyro_triad_rates",
         "thermal.accel_linear", "thermal.accel_cubic"]
NAMES = ["angle", "u", "u_u", "mounting", "position", "f_x", "f_y", "f_z", "accel_x", "accel_y",
         "accel_z", "accel_x_u", "gyro_x", "gyro_y", "gyro_z", "omega_x", "omega_y", "omega_z",
         "axis", "rate", "t", "T", "bias_x", "bias_x_u", "scale_factor_x", "junk", "1bad", ""]
UNITS = ["", "V", "mV", "deg", "rad", "degC", "K", "m/s^2", "g", "deg/s", "rad/s", "s", "furlong",
         "V/(m/s^2)", "[", "µV", "%", "1/0"]
CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "NaN", "inf", "-inf", "1e309", "-1e308", "1e-320", "0", "", "A", "B",
                     "C", "S_z", "x", "-x", "+y_up", "3", "١", "0x1f", '"', "1,5", "  7  "]),
    st.integers(-10**30, 10**30).map(str),
    st.text(max_size=6))
SETS = st.sampled_from([
    None, "gravity=9.81 m/s^2", "gravity=nan", "gravity=1e400 m/s^2", "gravity=9.8 deg",
    "unit=mV", "unit=furlong", "pendulous=maybe", "weights=relative", "weights=absolute",
    "blocks=bias,rate", "blocks=b", "latitude=50 deg", "latitude=50", "nominal=25 degC",
    "T_u=0 K", "degree=2", "select_degree=true", "fixed=bias_x=1 V±1 mV", "harmonics=1",
    "triad=gyro", "squares=full", "drift_term=true"])


def _text(header, rows) -> str:
    def cell(c):
        return f'"{c}"' if ("," in c or "\n" in c) and '"' not in c else c

    return "\n".join([",".join(header)] + [",".join(cell(c) for c in r) for r in rows]) + "\n"


@st.composite
def tables(draw):
    n = draw(st.integers(1, 6))
    cols = [f"{draw(st.sampled_from(NAMES))}" + (f" [{u}]" if (u := draw(st.sampled_from(UNITS)))
                                                  else "") for _ in range(n)]
    rows = draw(st.lists(st.lists(CELLS, min_size=n - 1, max_size=n + 1), max_size=10))
    text = _text(cols, rows)
    enc = draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "utf-16-le", "latin-1", "cp1252",
                                "raw"]))
    if enc == "raw":
        return draw(st.binary(max_size=200))
    return text.encode(enc, errors="replace")


VALID = {  # a clean table per procedure family; mutations start from it
    "accel": (["angle [deg]", "u [V]", "u_u [V]"],
              [["270", "-0.4783", "1e-5"], ["90", "0.5023", "1e-5"], ["0", "0.012", "1e-5"],
               ["180", "0.012", "1e-5"], ["270", "-0.4783", "1e-5"], ["45", "0.36", "1e-5"]]),
    "imu": (["mounting", "angle [deg]", "accel_x [V]", "accel_y [V]", "accel_z [V]",
             "accel_x_u [V]", "accel_y_u [V]", "accel_z_u [V]"],
            [[m, str(a), "0.01", "0.02", "0.98", "2e-6", "2e-6", "2e-6"]
             for m in "AB" for a in (0, 90, 180, 270)]),
    "gyro": (["axis", "rate [deg/s]", "gyro_x [V]", "gyro_y [V]", "gyro_z [V]"],
             [[ax, str(r), "0.1", "0.2", "0.3"] for ax in ("x", "y", "z", "-x")
              for r in (-10, 10, 30)]),
    "thermal": (["T [degC]", "bias_x [V]", "bias_x_u [mV]", "scale_factor_x [V/(m/s^2)]",
                 "scale_factor_x_u [V/(m/s^2)]"],
                [[str(T), "0.01", "0.01", "0.05", "1e-7"] for T in (25, -40, 0, 70, 25)]),
}
FAMILY = {"accel.tumble_2pos": "accel", "accel.cross_coupling_6pos": "accel",
          "accel.sequential_rotations": "accel", "imu.accel_triad_8pos": "imu",
          "imu.general_lsq": "imu", "imu.gyro_triad_rates": "gyro",
          "thermal.accel_linear": "thermal", "thermal.accel_cubic": "thermal"}


@st.composite
def mutated(draw, family):
    header, rows = VALID[family]
    header, rows = list(header), [list(r) for r in rows]
    for _ in range(draw(st.integers(0, 3))):
        what = draw(st.sampled_from(["cell", "unit", "dup", "drop_row", "ragged", "quote"]))
        if what == "cell" and rows:
            r = draw(st.integers(0, len(rows) - 1))
            rows[r][draw(st.integers(0, len(header) - 1))] = draw(CELLS)
        elif what == "unit":
            k = draw(st.integers(0, len(header) - 1))
            header[k] = header[k].split(" [")[0] + (f" [{u}]" if (u := draw(st.sampled_from(
                UNITS))) else "")
        elif what == "dup":
            header.append(header[0])
            for r in rows:
                r.append(r[0])
        elif what == "drop_row" and rows:
            rows.pop(draw(st.integers(0, len(rows) - 1)))
        elif what == "ragged" and rows:
            rows[draw(st.integers(0, len(rows) - 1))].append("1")
        elif what == "quote" and rows:
            rows[0][0] = '"' + rows[0][0] + '\n1"'
    text = "\n".join([",".join(header)] + [",".join(r) for r in rows]) + "\n"
    enc = draw(st.sampled_from(["utf-8", "utf-8", "utf-8", "utf-8-sig", "utf-16"]))
    return text.encode(enc, errors="replace")


@st.composite
def cases(draw):
    proc = draw(st.sampled_from(PROCS))
    data = draw(st.one_of(tables(), mutated(FAMILY[proc])))
    return proc, data


@settings(max_examples=examples(200), suppress_health_check=list(HealthCheck))
@given(case=cases(), setting=SETS, as_json=st.booleans())
def test_hostile_csv_never_escapes(case, setting, as_json):
    _estimate_refuses_or_answers(*case, setting, as_json)


def _estimate_refuses_or_answers(proc: str, data: bytes, setting: str | None,
                                 as_json: bool) -> None:
    """``inertest estimate`` returns 0, 1 or 2: a refusal is one ``error:`` line, an answer
    under --json is valid JSON with finite values."""
    import contextlib
    import io

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "x.csv"
        p.write_bytes(data)
        args = ["estimate", proc, "--data", str(p)] + (["--json"] if as_json else []) + \
            (["--set", setting] if setting else [])
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(args)
    assert rc in (0, 1, 2)
    errs = [ln for ln in err.getvalue().splitlines() if ln.startswith("error:")]
    assert "Traceback" not in err.getvalue()
    if rc == 1:
        assert len(errs) == 1, err.getvalue()
    if rc == 0 and as_json:
        doc = json.loads(out.getvalue(), parse_constant=lambda c: (_ for _ in ()).throw(
            AssertionError(f"bare {c}")))
        for prm in doc["parameters"].values():
            assert isinstance(prm["value"], float) and math.isfinite(prm["value"])
            assert isinstance(prm["u"], float) and math.isfinite(prm["u"])


@pytest.mark.filterwarnings("error")
def test_an_uncertainty_whose_square_underflows_is_refused(tmp_path, capsys):
    """Found by the exploring fuzzer: u_u = 1e-320 V is positive, but 1/u^2 overflowed (a numpy
    warning, then an infinite weight in the fit); it is a one-line refusal now."""
    header, rows = VALID["accel"]
    rows = [list(r) for r in rows]
    rows[1][2] = "1e-320"
    p = tmp_path / "x.csv"
    p.write_text(_text(header, rows), encoding="utf-8")
    assert main(["estimate", "accel.tumble_2pos", "--data", str(p)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "too small" in err[0], err


# every registered estimator on tables of its own declared columns (required ones always, the
# others by chance), in the columns' display units: breadth over all procedures' CSV paths,
# where the tables above go deep into eight
_UNIT_OF = {"angle": "deg", "acceleration": "g", "angular_rate": "deg/s", "temperature": "degC",
            "time": "s", "frequency": "Hz", "voltage": "V", "channel": "V", "current": "A",
            "magnetic_field": "T", "sound_level": "dB_SPL"}
_TEXT = st.sampled_from(["A", "B", "C", "x", "y", "z", "-x", "+y", "S_z", "S_y", "up", "down",
                         "N", "S", "E", "W", "1", ""])
_NUMBER = st.one_of(st.integers(-400, 400).map(str),
                    st.floats(-1e3, 1e3, allow_nan=False).map(repr),
                    st.floats(1e-7, 1e-3).map(repr),
                    st.sampled_from(["0", "-0", "1e-300", "1e300", "1e-320", "90", "180", "270"]))


@st.composite
def declared_tables(draw):
    from inertest_dsl.estimates import estimator, estimator_ids

    proc = draw(st.sampled_from(estimator_ids()))
    cols = [(n, c) for n, c in estimator(proc).columns.items() if c.required or draw(st.booleans())]
    header = [f"{n} [{_UNIT_OF[c.dimension]}]" if c.dimension in _UNIT_OF else n for n, c in cols]
    rows = draw(st.lists(st.tuples(*[_NUMBER if c.dimension else _TEXT for _, c in cols]),
                         min_size=1, max_size=30))
    return proc, _text(header, [list(r) for r in rows]).encode("utf-8")


@settings(max_examples=examples(150), suppress_health_check=list(HealthCheck))
@given(case=declared_tables(), as_json=st.booleans())
def test_every_estimator_refuses_or_answers_its_own_columns(case, as_json):
    _estimate_refuses_or_answers(*case, None, as_json)

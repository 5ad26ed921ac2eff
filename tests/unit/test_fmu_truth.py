"""The FMU rig says which injected value an estimate estimates (no model names in the core)."""

from __future__ import annotations

import pytest

from inertest_dsl.rig import TruthLabels
from rigs.fmu.rig import FmuRig
from rigs.fmu.truth import expected_value, load_truth
from tests.integration.lab_support import REPO

IMU = {"imu1": load_truth(REPO / "rigs/truth/imu_nominal.toml")}
AK10 = {"dmm1": load_truth(REPO / "rigs/truth/ak10_nominal.toml")}


@pytest.mark.parametrize("proc, name, want", [
    ("imu.accel_triad_8pos", "bias_y", -0.0031),
    ("imu.accel_triad_8pos", "scale_factor_x", 0.10211),
    ("imu.accel_triad_8pos", "cross_coupling_xy", 2.1e-5),
    ("imu.accel_triad_8pos", "cross_coupling_yx", -1.8e-5),
    ("imu.accel_triad_8pos", "noise_x", None),
])
def test_triad_names(proc, name, want):
    assert expected_value(IMU, proc, name) == want
    assert expected_value(AK10, proc, name) is None, "a single-axis truth is not a triad's"


def test_gyro_triad_reads_the_gyro_parameters():
    t = IMU["imu1"]
    assert expected_value(IMU, "imu.gyro_triad_rates", "bias_z") == t.get("B_w_3", 0.0)
    assert expected_value(IMU, "imu.gyro_triad_rates", "scale_factor_y") == t.get("S_22", 1.0)


def test_single_axis_values_at_the_dut_temperature():
    k1, K0, a, b = 0.10197162, 24.516625, 5.0e-5, 5.0e-5
    assert expected_value(AK10, "accel.tumble_4pos", "bias_x") == pytest.approx(k1 * K0)
    at_m40 = expected_value(AK10, "accel.tumble_4pos", "bias_x", T_dut=233.15)
    assert at_m40 == pytest.approx(k1 * K0 + a * (233.15 - 298.15))
    assert expected_value(AK10, "accel.tumble_4pos", "scale_factor_x", 233.15) == \
        pytest.approx(k1 * (1 + b * (233.15 - 298.15)))
    assert expected_value(AK10, "thermal.accel_linear", "bias_x", 233.15) == \
        pytest.approx(k1 * K0), "thermal results are at the reference temperature"
    assert expected_value(AK10, "accel.tumble_4pos", "cross_coupling_xz") == \
        pytest.approx(-k1 * -1.5e-4)
    assert expected_value(AK10, "imu.accel_triad_8pos", "bias_x") is None


def test_the_fmu_rig_exposes_it(tmp_path):
    from rigs.fmu.build import build_all
    from tests.integration.lab_support import THERMAL_RIG, write_rig

    build_all()
    rig = FmuRig(write_rig(tmp_path, THERMAL_RIG))
    rig.close()  # the truth stays readable after the run
    assert isinstance(rig, TruthLabels)
    # k1 is a [parameters] value of the rig file, not in a truth file: it was injected all the same
    assert rig.expected_value("accel.tumble_4pos", "scale_factor_x") == pytest.approx(0.10197162)
    assert rig.expected_value("accel.tumble_4pos", "bias_x") == pytest.approx(2.5, rel=1e-6)


def _truth_error(path) -> str:
    from inertest_dsl.errors import ConfigError

    with pytest.raises(ConfigError) as exc:
        load_truth(path)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{path}: cannot read truth file (")
    return msg


def test_a_truth_file_that_is_not_a_small_utf8_file_is_one_line(tmp_path):
    assert "not a regular file" in _truth_error("/dev/zero")  # never read (it has no end)
    assert "not a regular file" in _truth_error(tmp_path)
    huge = tmp_path / "huge.toml"
    with open(huge, "wb") as fh:
        fh.truncate(64 * 2**20)  # sparse: costs no disk
    assert "too large" in _truth_error(huge)
    latin = tmp_path / "latin1.toml"
    latin.write_bytes("# température\nk1 = 0.1\n".encode("latin-1"))
    assert "not UTF-8 text (byte 0xe9 at line 1, column 7)" in _truth_error(latin)
    assert "No such file" in _truth_error(tmp_path / "missing.toml")

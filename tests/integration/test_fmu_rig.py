"""FmuRig kinematics and equipment against closed forms (conventions §5-§7, 30-imu §2.1, 01-equipment).

Noise-free unit triads (K = S = I, B = 0) read f^b and omega^b directly, so the rig's kinematic
chain, mount, Earth rate and gravity are checked through the real FMUs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl import kinematics as K
from inertest_dsl.rigfile import load_rig

OMEGA_E = 7.2921150e-5
G = 9.8107
X, Y, Z = np.eye(3)
E, N, U = np.eye(3)

RIG = """name = "fmu-rig test"
[site]
latitude = "{lat!r} deg"
gravity = "{g!r} m/s^2"
azimuth = "0 deg"

[devices.odg5]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
[devices.odg5.envelope]
angle = ["-720 deg", "720 deg"]
rate = "30 deg/s"
accel = "60 deg/s^2"

[devices.rt1]
kind = "rate_table"
spindle = "vertical"
fmu = "positioner"
[devices.rt1.envelope]
angle = ["-1e9 deg", "1e9 deg"]
rate = "500 deg/s"
accel = "200 deg/s^2"

[devices.ch1]
kind = "climatic_chamber"
fmu = "climatic_chamber"
[devices.ch1.envelope]
temperature = ["-70 degC", "100 degC"]
ramp = "10 K/min"
{chamber}

[devices.ak10]
kind = "accelerometer"
fmu = "accel_single_axis"
channels = ["u"]

[devices.imu1]
kind = "imu"
fmu = "imu_triads"
channels = ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"]

[roles]
head = "odg5"
table = "rt1"
chamber = "ch1"
meter = "ak10.u"
imu = "imu1"
"""


@pytest.fixture(scope="module", autouse=True)
def _built():
    from rigs.fmu.build import build_all

    build_all()


def make_rig(tmp_path, lat=50.45, chamber="", truth=None, seed=1):
    from rigs.fmu.rig import FmuRig

    p = tmp_path / f"rig_{lat}_{abs(hash(chamber)) % 1000}.toml"
    p.write_text(RIG.format(lat=lat, g=G, chamber=chamber))
    return FmuRig(load_rig(p), truth=truth or {}, seed=seed)


def means(block, prefix):
    return np.array([block.channels[f"{prefix}_{j}"].mean() for j in "xyz"])


def mount(b1, b2, l1, l2):
    return K.triad(b1, b2, l1, l2)


@pytest.mark.parametrize("lat", [-66.5, -23.4, 0.0, 35.0, 50.45, 80.0])
def test_earth_rate_projection_table_at_rest(tmp_path, lat):
    rig = make_rig(tmp_path, lat)
    try:
        phi = math.radians(lat)
        w_l = OMEGA_E * np.array([0.0, math.cos(phi), math.sin(phi)])
        for C in (np.eye(3), mount(X, Y, U, N), mount(Z, X, E, U),
                  K.rot((1, 2, 3), 0.7) @ K.rot((0, 1, 0), -1.1)):
            rig.mount("table", C)
            blk = rig.device("imu").acquire(1.0)
            C_b_l = K.rot((0, 0, 1), rig.device("table").angle()) @ C
            np.testing.assert_allclose(means(blk, "gyro"), C_b_l.T @ w_l, rtol=0, atol=1e-17)
            np.testing.assert_allclose(means(blk, "accel"), G * C_b_l[2], atol=1e-13)
    finally:
        rig.close()


MOUNTS = {"A": mount(X, Z, N, U), "B": mount(Y, Z, N, U), "C": mount(Z, Y, N, U)}
d = math.radians(45.0)
sd, cd = math.sin(d), math.cos(d)
POSITIONS = [  # 30-imu §2.1: (mounting, theta, u^b, omega_ie^b / Omega_E as a function of lat)
    ("A", 0, (0, 0, 1), lambda c, s: (c, 0, s)), ("A", 90, (0, 1, 0), lambda c, s: (c, s, 0)),
    ("A", 180, (0, 0, -1), lambda c, s: (c, 0, -s)), ("A", 270, (0, -1, 0), lambda c, s: (c, -s, 0)),
    ("B", 0, (0, 0, 1), lambda c, s: (0, c, s)), ("B", 90, (-1, 0, 0), lambda c, s: (-s, c, 0)),
    ("B", 180, (0, 0, -1), lambda c, s: (0, c, -s)), ("B", 270, (1, 0, 0), lambda c, s: (s, c, 0)),
    ("A", 45, (0, sd, cd), lambda c, s: (c, s * sd, s * cd)),
    ("B", 45, (-sd, 0, cd), lambda c, s: (-s * sd, c, s * cd)),
    ("C", 45, (sd, cd, 0), lambda c, s: (s * sd, s * cd, c)),
]


def test_specific_force_at_the_standard_positions(tmp_path):
    lat = 50.45
    rig = make_rig(tmp_path, lat)
    c, s = math.cos(math.radians(lat)), math.sin(math.radians(lat))
    try:
        head = rig.device("head")
        for i, (m, th, ub, wb) in enumerate(POSITIONS, start=1):
            rig.mount("head", MOUNTS[m])
            head.move_to(math.radians(th), math.radians(30))
            assert head.angle() == pytest.approx(math.radians(th), abs=1e-12)
            blk = rig.device("imu").acquire(0.5)
            np.testing.assert_allclose(means(blk, "accel"), G * np.array(ub, float), atol=1e-12,
                                       err_msg=f"position {i}")
            np.testing.assert_allclose(means(blk, "gyro"), OMEGA_E * np.array(wb(c, s), float),
                                       atol=1e-17, err_msg=f"position {i}")
            np.testing.assert_allclose(blk.context["angle:odg5:0"], math.radians(th), atol=1e-12)
    finally:
        rig.close()


@pytest.mark.parametrize("lat,rate_deg", [(50.45, 36.0), (-33.0, -72.0)])
def test_rate_run_whole_revolutions(tmp_path, lat, rate_deg):
    rig = make_rig(tmp_path, lat)
    try:
        rig.mount("table", mount(X, Y, U, N))  # body +x up along the table axis
        w = math.radians(rate_deg)
        table = rig.device("table")
        table.set_rate(w)
        assert table.rate() == pytest.approx(w, rel=1e-12)
        rev = 2 * math.pi / abs(w)
        blk = rig.device("imu").acquire(2 * rev)
        assert len(blk.t) == round(200 * rev)
        expect = (w + OMEGA_E * math.sin(math.radians(lat))) * X
        np.testing.assert_allclose(means(blk, "gyro"), expect, atol=1e-12 * abs(w))
        np.testing.assert_allclose(blk.context["rate:rt1:0"], w, rtol=1e-12)
        ang = blk.context["angle:rt1:0"]
        np.testing.assert_allclose(np.diff(ang), w / 100.0, rtol=1e-9)
        np.testing.assert_allclose(means(blk, "accel"), G * X, atol=1e-12)
        table.stop()
        assert abs(table.rate()) < 1e-12
    finally:
        rig.close()


@pytest.mark.parametrize("delta_deg", [90.0, 10.0, 200.0])
def test_servo_move_time_is_the_trapezoid(tmp_path, delta_deg):
    rig = make_rig(tmp_path)
    try:
        head = rig.device("head")
        r, a = math.radians(30), math.radians(60)
        dlt = math.radians(delta_deg)
        t_move = dlt / r + r / a if dlt >= r * r / a else 2 * math.sqrt(dlt / a)
        t0 = rig.t
        head.move_to(dlt, r)
        elapsed = rig.t - t0
        # in position is polled every 0.1 s of virtual time
        assert t_move - 1e-9 <= elapsed <= t_move + 0.2 + 1e-9, (t_move, elapsed)
        assert head.angle() == pytest.approx(dlt, abs=1e-12) and head.settled()
        assert abs(head.rate()) < 1e-12
    finally:
        rig.close()


def test_chamber_ramp_and_dut_lag(tmp_path):
    tau1, tau2, r = 300.0, 200.0, 1.0 / 60.0
    T0, T1 = 296.15, 316.15
    rig = make_rig(tmp_path, chamber=f"[devices.ch1.parameters]\npar_tau_out = {tau1}\n",
                   truth={"ak10": {"tau_th": tau2, "T_sensor_noise": 0.0}})
    try:
        ch = rig.device("chamber")
        ch.set_temperature(T1, r)
        ts, air, out, dut = [], [], [], []
        for _ in range(120):
            rig.clock.wait(10.0)
            ts.append(rig.t)
            air.append(ch.air_temperature())
            out.append(rig.chambers["ch1"].true_out())
            dut.append(ch.out_temperature())
        t = np.array(ts)
        ramp = np.minimum(T0 + r * t, T1)
        np.testing.assert_allclose(air, ramp, atol=0.05)  # the air follows the ramp
        on = t <= (T1 - T0) / r
        lag1 = T0 + r * (t - tau1 * (1 - np.exp(-t / tau1)))
        np.testing.assert_allclose(np.array(out)[on], lag1[on], atol=0.05)
        # the DUT sensor: a second first-order lag (tau_th) behind the chamber's OUT node
        lag2 = T0 + r * (t - tau1 - tau2 + (tau1**2 * np.exp(-t / tau1) - tau2**2 * np.exp(-t / tau2))
                         / (tau1 - tau2))
        np.testing.assert_allclose(np.array(dut)[on], lag2[on], atol=0.08)
        assert np.all(np.diff(dut) > 0) and dut[-1] < out[-1] < T1
    finally:
        rig.close()


@pytest.mark.parametrize("T_c", [25.0, -20.0, 60.0])
def test_accelerometer_output_at_orientations_and_temperatures(tmp_path, T_c):
    tr = {"k1": 0.102, "K0": 0.31, "delta_o": 3e-4, "delta_p": -2e-4, "bias_tempco": 4e-5,
          "scale_factor_tempco_rel": -6e-5, "tau_th": 0.0, "allan_N": 0.0, "T_sensor_noise": 0.0}
    rig = make_rig(tmp_path, chamber="[devices.ch1.parameters]\npar_tau_out = 20.0\n"
                   "par_stage_logic = false\npar_ramp_max = 0.0\n", truth={"ak10": tr})
    try:
        ch = rig.device("chamber")
        ch.set_temperature(273.15 + T_c, 1.0)
        rig.clock.wait(3600.0)
        rig.mount("head", mount(Z, Y, N, U))  # S_z: f^b = g (sin th, cos th, 0)
        head = rig.device("head")
        do, dp = tr["delta_o"], tr["delta_p"]
        e_i = np.array([math.cos(dp) * math.cos(do), math.cos(dp) * math.sin(do), -math.sin(dp)])
        for th in (0.0, 90.0, 180.0, 270.0, 30.0):
            head.move_to(math.radians(th), math.radians(30))
            blk = rig.device("meter").acquire(1.0)
            T = float(blk.context["T_dut"].mean())
            assert T == pytest.approx(273.15 + T_c, abs=0.05)
            dT = T - 298.15
            f = G * np.array([math.sin(math.radians(th)), math.cos(math.radians(th)), 0.0])
            u = (tr["k1"] * tr["K0"] + tr["bias_tempco"] * dT
                 + tr["k1"] * (1 + tr["scale_factor_tempco_rel"] * dT) * float(e_i @ f))
            np.testing.assert_allclose(blk.channels["u"], u, rtol=1e-12)
    finally:
        rig.close()

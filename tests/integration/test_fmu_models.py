"""The inertest FMUs (rigs/fmu/) against closed-form expectations.

Builds every model once (cached in rigs/fmu/_build or $INERTEST_FMU_DIR), validates it with
fmpy, and drives it through rigs.fmu.slave.FmuInstance (fmpy's FMU2Slave underneath).
"""

from __future__ import annotations

import math
import multiprocessing as mp
from pathlib import Path

import numpy as np
import pytest

from inertest_dsl.errors import ConfigError, RigError
from rigs.fmu import build
from rigs.fmu.slave import FmuInstance, check_names, model_variables

MODELS = ["positioner", "climatic_chamber", "accel_single_axis", "imu_triads"]
G = 9.80665


@pytest.fixture(scope="module", autouse=True)
def _built() -> dict[str, Path]:
    return {m: build.build_fmu(m) for m in MODELS}


def run(fmu: FmuInstance, t_end: float, h: float,
        names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    g = fmu.getter(*names)
    n = int(round((t_end - fmu.time) / h))
    ts, ys = [], []
    for _ in range(n):
        fmu.step(h)
        ts.append(fmu.time)
        ys.append(g())
    return np.array(ts), np.array(ys, dtype=float)


# ---- build and validation ------------------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_fmu_validates(model: str, _built: dict[str, Path]) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(_built[model])) == []


def test_build_is_cached(_built: dict[str, Path]) -> None:
    path = _built["imu_triads"]
    mtime = path.stat().st_mtime_ns
    assert build.build_fmu("imu_triads") == path
    assert path.stat().st_mtime_ns == mtime
    assert build.source_hash("imu_triads") == build.source_hash("imu_triads")


def _build_in(out: str) -> str:
    return str(build.build_fmu("imu_triads", Path(out)))


def test_concurrent_builds_are_safe(tmp_path: Path) -> None:
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        paths = pool.map(_build_in, [str(tmp_path)] * 2)
    assert paths[0] == paths[1]
    from fmpy.validation import validate_fmu

    assert validate_fmu(paths[0]) == []
    assert not list(tmp_path.glob(".tmp-*"))


def test_unknown_model_and_names() -> None:
    with pytest.raises(ConfigError, match="unknown FMU model"):
        FmuInstance("no_such_model")
    with pytest.raises(ConfigError, match="did you mean 'par_n_axes'"):
        check_names("positioner", ["par_n_axis"], source="truth.toml")
    with pytest.raises(ConfigError, match="is an output"):
        FmuInstance("positioner", {"true_angle_1": 1.0})
    v = model_variables("accel_single_axis")
    assert v["k1"] == ("parameter", "Real", 0.1)
    assert v["u"][0] == "output"
    assert v["power_on"] == ("input", "Boolean", True)


def test_fmi_errors_become_rig_errors() -> None:
    with pytest.raises(RigError) as ei:
        FmuInstance("positioner", {"par_n_axes": 4})
    e = ei.value
    assert (e.rig, e.command, e.function, e.status) == ("fmu", "initialize",
                                                       "fmi2ExitInitializationMode", "error")
    assert "par_n_axes" in str(e)
    p = FmuInstance("positioner")
    with pytest.raises(RigError) as ei:
        p.set(par_rate_max_1=1.0)  # parameters are fixed after initialization
    assert ei.value.function == "fmi2SetReal" and "parameter" in str(ei.value)
    p.set(cmd_mode_1=7)
    with pytest.raises(RigError) as ei:
        p.step(0.01)
    assert (ei.value.command, ei.value.function) == ("doStep", "fmi2DoStep")
    assert "cmd_mode_1" in str(ei.value)
    p.terminate()
    p.terminate()  # idempotent


# ---- positioner ------------------------------------------------------------------------------

def trapezoid_time(d: float, vmax: float, amax: float) -> float:
    d = abs(d)
    return d / vmax + vmax / amax if d >= vmax**2 / amax else 2.0 * math.sqrt(d / amax)


@pytest.mark.parametrize("target", [math.pi / 2, 0.1])  # trapezoid and triangle
def test_positioner_step_response(target: float) -> None:
    vmax, amax = 0.5, 1.0
    p = FmuInstance("positioner", {"par_rate_max_1": 2.0, "par_accel_max_1": amax})
    p.set(cmd_angle_1=target, cmd_rate_1=vmax)
    T = trapezoid_time(target, vmax, amax)
    names = ("true_angle_1", "true_rate_1", "true_accel_1", "sts_in_position_1")
    t, y = run(p, T + 1.0, 0.01, names)
    inpos = y[:, 3].astype(bool)
    assert np.max(y[:, 1]) == pytest.approx(min(vmax, math.sqrt(target * amax)), abs=amax * 0.01)
    assert np.max(np.abs(y[:, 2])) == pytest.approx(amax)
    first = t[np.argmax(inpos)]
    assert inpos[t >= T + 1e-9].all() and not inpos[t < T - 0.011].any()
    assert abs(first - T) <= 0.011
    assert y[-1, 0] == target and y[-1, 1] == 0.0  # settles exactly (no error terms)


def test_positioner_any_step_size_is_exact() -> None:
    def final(h: float) -> list[float]:
        p = FmuInstance("positioner", {"par_n_axes": 1})
        p.set(cmd_angle_1=2.0, cmd_rate_1=1.0)
        run(p, 1.5, h, ("true_angle_1",))
        return p.get("true_angle_1", "true_rate_1")

    ref = final(0.001)
    for h in (0.01, 0.5, 1.5):
        assert final(h) == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_positioner_rate_mode_reaches_rate_at_accel_limit() -> None:
    r, a = 1.0, 2.0
    p = FmuInstance("positioner", {"par_accel_max_1": a})
    p.set(cmd_mode_1=1, cmd_rate_1=r)
    t, y = run(p, 3.0, 0.05, ("true_angle_1", "true_rate_1", "true_accel_1", "meas_rate_1"))
    tr = r / a
    ramp = t < tr - 1e-9
    np.testing.assert_allclose(y[ramp, 1], a * t[ramp], rtol=1e-12)
    np.testing.assert_allclose(y[ramp, 2], a)
    np.testing.assert_allclose(y[~ramp, 1], r, rtol=1e-12)
    np.testing.assert_allclose(y[-1, 0], 0.5 * a * tr**2 + r * (t[-1] - tr), rtol=1e-12)
    assert p.get("sts_rate_stable_1", "sts_in_position_1") == [True, False]
    # back to position mode: decelerates and holds at the commanded angle
    p.set(cmd_mode_1=0, cmd_angle_1=10.0)
    run(p, 20.0, 0.5, ("true_angle_1",))
    assert p.get("true_angle_1", "sts_in_position_1") == [10.0, True]


def test_positioner_error_model() -> None:
    lsb, sigma, zero = 1e-4, 2e-4, 3e-5
    start = {"par_encoder_lsb_1": lsb, "par_angle_sigma_1": sigma, "par_zero_offset_1": zero,
             "par_rng_seed": 7}
    p = FmuInstance("positioner", start)
    errs, meas_err = [], []
    for k in range(200):
        target = 0.01 * (k + 1) + 0.123456
        p.set(cmd_angle_1=target)
        p.step(1.0)
        true, meas, inpos = p.get("true_angle_1", "meas_angle_1", "sts_in_position_1")
        assert inpos
        errs.append(true - target - zero)
        meas_err.append(meas - target)
    errs, meas_err = np.array(errs), np.array(meas_err)
    assert np.all(np.abs(meas_err) <= lsb / 2 + 1e-15)  # E3: quantised readout
    assert len(np.unique(errs)) == len(errs)  # E2: a new draw per move
    assert np.std(errs) == pytest.approx(sigma, rel=0.2)
    assert abs(np.mean(errs)) < 4 * sigma / math.sqrt(len(errs))
    # same seed, same sequence; reset restores it
    p.reset()
    p.set(cmd_angle_1=0.01 + 0.123456)
    p.step(1.0)
    assert p.get("true_angle_1")[0] - (0.01 + 0.123456) - zero == errs[0]
    q = FmuInstance("positioner", {**start, "par_rng_seed": 8})
    q.set(cmd_angle_1=0.01 + 0.123456)
    q.step(1.0)
    assert q.get("true_angle_1")[0] - (0.01 + 0.123456) - zero != errs[0]


def test_positioner_disturbance_is_stable_at_large_steps() -> None:
    p = FmuInstance("positioner", {"par_dist_accel_1": 0.5, "par_ripple_1": 0.2, "par_rng_seed": 3})
    p.set(cmd_mode_1=1, cmd_rate_1=0.3)
    t, y = run(p, 20.0, 1.0, ("true_angle_1", "true_rate_1"))
    ideal = 0.3 * t - 0.5 * 0.3**2 / math.radians(200)
    assert np.all(np.isfinite(y))
    assert np.max(np.abs(y[:, 0] - ideal)) < 1e-3
    assert np.max(np.abs(y[:, 1] - 0.3)) < 1e-2


def test_positioner_two_axes() -> None:
    p = FmuInstance("positioner", {"par_n_axes": 2, "par_tilt_x": 1e-5})
    p.set(cmd_angle_1=1.0, cmd_mode_2=1, cmd_rate_2=-0.2, cmd_angle_3=5.0)
    run(p, 10.0, 0.1, ("true_angle_1",))
    a1, a2, r2, a3 = p.get("true_angle_1", "true_angle_2", "true_rate_2", "true_angle_3")
    assert a1 == 1.0 and r2 == pytest.approx(-0.2) and a3 == 0.0
    assert a2 == pytest.approx(-0.2 * 10.0 + 0.5 * 0.2**2 / math.radians(200))
    assert p.get("par_tilt_x") == [1e-5]


# ---- climatic chamber ----------------------------------------------------------------------------

def test_chamber_ramp_and_out_lag() -> None:
    r, tau, T0, T1 = 1.0 / 60.0, 600.0, 296.15, 316.15
    c = FmuInstance("climatic_chamber", {"par_T_env": T0, "par_tau_out": tau})
    c.set(cmd_T_set=T1, cmd_ramp=r)
    names = ("true_T_air", "true_T_out", "meas_T_set", "sts_ramp_done")
    t, y = run(c, 1200.0, 10.0, names)
    np.testing.assert_allclose(y[:, 2], np.minimum(T0 + r * t, T1), atol=1e-9)
    np.testing.assert_allclose(y[:, 0], y[:, 2], atol=0.02)   # air follows the ramp
    out = T0 + r * (t - tau * (1 - np.exp(-t / tau)))        # first-order lag of a ramp
    np.testing.assert_allclose(y[:, 1], out, atol=0.02)
    assert y[-1, 3] == 1 and not y[:-1, 3].any()
    lag = T1 - y[-1, 1]
    t2, y2 = run(c, 2400.0, 60.0, names)                      # hold: exponential approach
    np.testing.assert_allclose(T1 - y2[:, 1], lag * np.exp(-(t2 - 1200.0) / tau), atol=0.02)


def test_chamber_step_size_independent() -> None:
    def final(h: float) -> list[float]:
        c = FmuInstance("climatic_chamber", {"par_ramp_max": 0.05})
        c.set(cmd_T_set=253.15)
        run(c, 1800.0, h, ("true_T_air",))
        return c.get("true_T_air", "true_T_wall", "true_T_out", "sts_stage", "sts_compressor_on")

    ref = final(1.0)
    assert ref[3] == 2 and ref[4]          # cascade stage below -5 degC
    assert ref[0] == pytest.approx(253.15, abs=0.05)
    assert final(60.0) == pytest.approx(ref, abs=1e-6)


def test_chamber_noise_seeded() -> None:
    def seq(seed: int) -> np.ndarray:
        c = FmuInstance("climatic_chamber", {"par_sensor_noise": 0.05, "par_rng_seed": seed})
        return run(c, 200.0, 1.0, ("meas_T_air", "true_T_air"))[1]

    a, b, d = seq(1), seq(1), seq(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:, 0], d[:, 0])
    assert np.std(a[:, 0] - a[:, 1]) == pytest.approx(0.05, rel=0.25)


# ---- accelerometer ------------------------------------------------------------------------------

ACC = dict(K0=2e-3, k1=0.12, K2=1e-4, K3=-2e-6, K4=3e-8, delta_o=4e-4, delta_p=-3e-4,
           K_ip=5e-5, K_io=-6e-5, K_po=7e-5, K_pp=8e-5, K_oo=0.0, dyn_model=0)


def accel_expected(f: np.ndarray, c: dict, dT: float = 0.0) -> float:
    ni, npa, no = np.eye(3)
    so, co = math.sin(c["delta_o"]), math.cos(c["delta_o"])
    sp, cp = math.sin(c["delta_p"]), math.cos(c["delta_p"])
    ei = cp * co * ni + cp * so * npa - sp * no
    ai, ap, ao = f @ ni, f @ npa, f @ no
    d = (ei @ f + c["K2"] * ai**2 + c["K3"] * ai**3 + c["K4"] * ai**4 + c["K_ip"] * ai * ap
         + c["K_io"] * ai * ao + c["K_po"] * ap * ao + c["K_pp"] * ap**2 + c["K_oo"] * ao**2)
    bias = (c.get("bias_tempco", 0) * dT + c.get("bias_tempco_2", 0) * dT**2
            + c.get("bias_tempco_3", 0) * dT**3)
    bias += (c.get("bias_tempco_below", 0) if dT < 0 else c.get("bias_tempco_above", 0)) * dT
    side = "scale_factor_tempco_rel_below" if dT < 0 else "scale_factor_tempco_rel_above"
    rel = 1 + c.get("scale_factor_tempco_rel", 0) * dT + c.get(side, 0) * dT
    return c["k1"] * c["K0"] + bias + c["k1"] * rel * d


def set_f(a: FmuInstance, f: np.ndarray) -> None:
    a.set(f_ref_b_x=f[0], f_ref_b_y=f[1], f_ref_b_z=f[2])


def test_accel_six_positions_exact() -> None:
    a = FmuInstance("accel_single_axis", ACC)
    for axis in range(3):
        for sign in (1, -1):
            f = np.zeros(3)
            f[axis] = sign * G
            set_f(a, f)
            a.step(0.01)
            assert a.get("u")[0] == pytest.approx(accel_expected(f, ACC), rel=1e-12, abs=1e-15)
    f = np.array([3.1, -5.2, 7.3])  # and an arbitrary direction
    set_f(a, f)
    a.step(0.01)
    assert a.get("u")[0] == pytest.approx(accel_expected(f, ACC), rel=1e-12)


@pytest.mark.parametrize("T", [233.15, 298.15, 343.15])
def test_accel_temperature_model_exact(T: float) -> None:
    c = {**ACC, "tau_th": 0.0, "bias_tempco": 1e-4, "bias_tempco_2": -2e-6, "bias_tempco_3": 3e-8,
         "scale_factor_tempco_rel": 5e-5, "bias_tempco_below": 2e-5, "bias_tempco_above": -1e-5,
         "scale_factor_tempco_rel_below": 1e-5, "scale_factor_tempco_rel_above": -2e-5}
    a = FmuInstance("accel_single_axis", {**c, "T_case": T, "f_ref_b_x": G})
    a.step(0.01)
    u, Ts = a.get("u", "T_sensor")
    assert Ts == T
    assert u == pytest.approx(accel_expected(np.array([G, 0, 0]), c, T - 298.15), rel=1e-12)


def test_accel_thermal_lag() -> None:
    a = FmuInstance("accel_single_axis", {"tau_th": 600.0, "T_case": 298.15})
    a.set(T_case=318.15)
    t, y = run(a, 1200.0, 10.0, ("T_sensor",))
    np.testing.assert_allclose(y[:, 0], 298.15 + 20.0 * (1 - np.exp(-t / 600.0)), rtol=1e-12)


@pytest.mark.parametrize("xi", [0.1, 0.5, 1.0, 2.0])
def test_accel_step_response(xi: float) -> None:
    f0 = 20.0
    w = 2 * math.pi * f0
    a = FmuInstance("accel_single_axis", {"dyn_model": 1, "f0": f0, "xi": xi})
    a.set(f_ref_b_x=G)
    t, y = run(a, 0.3, 0.001, ("q_ind",))
    if xi < 1:
        wd = w * math.sqrt(1 - xi**2)
        h = 1 - np.exp(-xi * w * t) * (np.cos(wd * t) + xi / math.sqrt(1 - xi**2) * np.sin(wd * t))
    elif xi == 1:
        h = 1 - np.exp(-w * t) * (1 + w * t)
    else:
        wd = w * math.sqrt(xi**2 - 1)
        r = xi / math.sqrt(xi**2 - 1)
        h = 1 - np.exp(-xi * w * t) * (np.cosh(wd * t) + r * np.sinh(wd * t))
    np.testing.assert_allclose(y[:, 0], G * h, rtol=1e-9, atol=1e-9 * G)


def test_accel_noise_sigma_and_seed() -> None:
    N, h, k1 = 1e-3, 0.01, 0.1

    def seq(seed: int) -> np.ndarray:
        a = FmuInstance("accel_single_axis",
                        {"allan_N": N, "rng_seed": seed, "k1": k1, "dyn_model": 0})
        return run(a, 40.0, h, ("u",))[1][:, 0]

    u1, u2, u3 = seq(11), seq(11), seq(12)
    np.testing.assert_array_equal(u1, u2)
    assert not np.array_equal(u1, u3)
    assert np.std(u1) == pytest.approx(k1 * N / math.sqrt(h), rel=0.05)
    assert abs(np.corrcoef(u1[:-1], u1[1:])[0, 1]) < 0.05  # independent per step


def test_accel_output_stage() -> None:
    a = FmuInstance("accel_single_axis", {"dyn_model": 0, "k1": 0.1, "adc_lsb": 1e-3, "range": 50.0,
                                          "f_ref_b_x": 1.23456})
    a.step(0.01)
    assert a.get("u", "saturated") == [pytest.approx(0.123), False]
    a.set(f_ref_b_x=80.0)
    a.step(0.01)
    assert a.get("u", "saturated") == [pytest.approx(5.0), True]
    a.set(power_on=False)
    a.step(0.01)
    assert a.get("u") == [0.0]


# ---- IMU triads --------------------------------------------------------------------------------

def test_imu_exact_model() -> None:
    rng = np.random.default_rng(5)
    K = np.eye(3) * 0.5 + rng.normal(0, 1e-3, (3, 3))
    M, Nm = rng.normal(0, 1e-5, (3, 3)), rng.normal(0, 1e-5, (3, 3))
    S = np.eye(3) * 2.0 + rng.normal(0, 1e-3, (3, 3))
    Mg, M2g, Mg2 = (rng.normal(0, 1e-4, (3, 3)) for _ in range(3))
    Ba, Bw = rng.normal(0, 1e-2, 3), rng.normal(0, 1e-4, 3)
    start: dict[str, float] = {"T": 308.15, "B_a_tc_2": 1e-4, "B_w_tc_3": -2e-5}
    mats = [("K", K), ("M", M), ("N", Nm), ("S", S), ("Mg", Mg), ("M2g", M2g), ("Mg2", Mg2)]
    for name, mat in mats:
        start.update({f"{name}_{j + 1}{c + 1}": mat[j, c] for j in range(3) for c in range(3)})
    start.update({f"B_a_{j + 1}": Ba[j] for j in range(3)})
    start.update({f"B_w_{j + 1}": Bw[j] for j in range(3)})
    imu = FmuInstance("imu_triads", start)
    get = imu.getter("accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z")
    dT = 10.0
    for _ in range(5):
        f, w = rng.normal(0, 10, 3), rng.normal(0, 1, 3)
        imu.set(f_x=f[0], f_y=f[1], f_z=f[2], w_x=w[0], w_y=w[1], w_z=w[2])
        imu.step(0.01)
        q = np.array([f[0] * f[1], f[1] * f[2], f[2] * f[0]])
        s = f**2
        ua = Ba + np.array([0, 1e-4, 0]) * dT + K @ f + M @ q + Nm @ s
        uw = Bw + np.array([0, 0, -2e-5]) * dT + S @ w + Mg @ f + M2g @ q + Mg2 @ s
        np.testing.assert_allclose(get(), np.concatenate([ua, uw]), rtol=1e-12, atol=1e-15)


def test_imu_noise_sigma_and_seed() -> None:
    def seq(seed: int, h: float = 0.01) -> np.ndarray:
        imu = FmuInstance("imu_triads", {"accel_sigma": 0.01, "gyro_sigma": 0.002, "rng_seed": seed,
                                         "fs": 100.0})
        names = ("accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z")
        return run(imu, 3000 * h, h, names)[1]

    a, b, c = seq(1), seq(1), seq(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    np.testing.assert_allclose(a.std(axis=0), [0.01] * 3 + [0.002] * 3, rtol=0.06)
    corr = np.corrcoef(a.T)
    assert np.max(np.abs(corr - np.eye(6))) < 0.06  # channels independent
    # sigma refers to fs: a step of 4/fs averages four samples
    np.testing.assert_allclose(seq(1, 0.04).std(axis=0)[:3], [0.005] * 3, rtol=0.06)


def test_accel_lever_arm_supply_and_field() -> None:
    # §1.13 recipe 6: spin about z, proof mass at rho = (R, 0, 0), IA = -x reads +Omega^2 R
    W, R = 3.0, 0.2
    a = FmuInstance("accel_single_axis", {"dyn_model": 0, "k1": 1.0, "ia_b_x": -1.0, "pa_b_y": -1.0,
                                          "lever_arm_b_x": R, "omega_b_z": W})
    a.step(0.01)
    assert a.get("u")[0] == pytest.approx(W**2 * R, rel=1e-12)
    c = {"dyn_model": 0, "k1": 0.1, "K0": 0.01, "V_nom": 15.0, "supply_sens_bias": 1e-3,
         "supply_sens_sf_rel": 2e-3, "mag_sens_bias_y": 50.0, "mag_sens_sf_z": 10.0,
         "f_ref_b_x": G, "V_supply": 16.0, "B_b_y": 1e-4, "B_b_z": 2e-4}
    a = FmuInstance("accel_single_axis", c)
    a.step(0.01)
    u0 = 0.1 * (0.01 + 50.0 * 1e-4) + 1e-3 * 1.0
    k1 = 0.1 * (1 + 2e-3 * 1.0 + 10.0 * 2e-4)
    assert a.get("u")[0] == pytest.approx(u0 + k1 * G, rel=1e-12)
    a = FmuInstance("accel_single_axis", {**c, "ratiometric": True})
    a.step(0.01)
    ratio = (0.1 * (0.01 + 50.0 * 1e-4) + 0.1 * (1 + 10.0 * 2e-4) * G) * 16 / 15
    assert a.get("u")[0] == pytest.approx(ratio, rel=1e-12)

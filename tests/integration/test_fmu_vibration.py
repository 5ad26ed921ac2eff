"""Shaker, acoustic chamber and the accelerometer's vibration inputs against closed forms.

The accelerometer integrates the shaker's excitation inside its doStep: a dwell is exact for any
communication step, so steady-state phasors and rectified means meet the second-order formulas
of the model to rounding; the acoustic tone meets the textbook's closed-form transient.
"""

from __future__ import annotations

import cmath
import math
from pathlib import Path

import numpy as np
import pytest

from rigs.fmu import build
from rigs.fmu.slave import FmuInstance

MODELS = ["shaker", "acoustic_chamber", "accel_single_axis"]


@pytest.fixture(scope="module", autouse=True)
def _built() -> dict[str, Path]:
    return {m: build.build_fmu(m) for m in MODELS}


@pytest.mark.parametrize("model", ["shaker", "acoustic_chamber"])
def test_equipment_fmus_validate(model: str, _built: dict[str, Path]) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(_built[model])) == []


def mu_psi(f: float, f0: float, xi: float) -> complex:
    z = f / f0
    return 1 / (1 - z * z + 2j * xi * z)


def dut(**kw) -> FmuInstance:
    start = dict(k1=1.5, K0=0.2, f0=400.0, xi=0.2, dyn_model=1)
    start.update(kw)
    return FmuInstance("accel_single_axis", start, "dut")


def steps(fmu: FmuInstance, n: int, h: float, *names: str) -> np.ndarray:
    g = fmu.getter(*names)
    out = []
    for _ in range(n):
        fmu.step(h)
        out.append(g())
    return np.array(out, dtype=float)


@pytest.mark.parametrize("xi", [0.05, 0.7071, 1.0, 2.0])  # 2.0: over-damped, sqrt(xi^2 - 1)
@pytest.mark.parametrize("f", [37.0, 400.0, 1234.5])
def test_dwell_phasor_is_h_of_jw_with_delay(f: float, xi: float) -> None:
    """Tracking-filter phasor / control phasor = k1 H(jw) e^{-jw tau}, settled, to 1e-9."""
    m = dut(xi=xi, delay=3e-5)
    m.set(vib_kind=1, vib_freq=f, vib_amp=7.0, vib_dir_b_x=1.0, vib_t0=0.0)
    settle = int(math.ceil(25 / (xi * 2 * math.pi * 400.0) / 0.01)) + 5
    v = steps(m, settle, 0.01, "u_dre", "u_dim", "u_ctrl_re", "u_ctrl_im", "u_freq")[-1]
    H = complex(v[0], v[1]) / complex(v[2], v[3])
    expect = 1.5 * mu_psi(f, 400.0, xi) * cmath.exp(-2j * math.pi * f * 3e-5)
    assert abs(H / expect - 1) < 1e-9
    assert v[4] == f
    m.terminate()


def test_dwell_is_exact_for_any_step() -> None:
    """The same dwell stepped at 10 ms and at 37 ms lands on the same state (exact path)."""
    vals = []
    for h, n in ((0.01, 37), (0.037, 10)):
        m = dut()
        m.set(vib_kind=1, vib_freq=173.0, vib_amp=5.0, vib_dir_b_x=1.0)
        vals.append(steps(m, n, h, "q_ind")[-1, 0])
        m.terminate()
    assert vals[0] == pytest.approx(vals[1], rel=1e-11, abs=1e-11)


def test_rectified_mean_and_k3_with_static_input() -> None:
    """Mean shift k1 (K2 + 3 K3 a_s) A^2 / 2 on top of the static reading, exactly."""
    k1, K2, K3, A, a_s = 1.5, 2e-3, 1e-4, 10.0, 9.81
    m = dut(K2=K2, K3=K3)
    m.set(f_ref_b_x=a_s)
    base = steps(m, 100, 0.01, "u_mean")[-1, 0]
    m.set(vib_kind=1, vib_freq=50.0, vib_amp=A, vib_dir_b_x=1.0, vib_t0=1.0)
    on = steps(m, 400, 0.01, "u_mean")[200:, 0].mean()  # 100 whole cycles
    assert on - base == pytest.approx(k1 * (K2 + 3 * K3 * a_s) * A * A / 2, rel=1e-9)
    m.terminate()


def test_vibropendulous_term_needs_in_phase_ia_and_pa_motion() -> None:
    """Vibration at theta in the IA-PA plane: mean shift k1 A^2/2 (K2 c^2 + K_ip s c + K_pp s^2)."""
    k1, K2, Kip, Kpp, A = 1.2, 1e-3, 3e-3, 5e-4, 8.0
    for th in (math.pi / 4, -math.pi / 4, 0.3):
        m = dut(k1=k1, K2=K2, K_ip=Kip, K_pp=Kpp, f0=2000.0)
        m.set(vib_kind=1, vib_freq=100.0, vib_amp=A, vib_dir_b_x=math.cos(th),
              vib_dir_b_y=math.sin(th))
        u = steps(m, 200, 0.01, "u_mean")[100:, 0].mean()
        c, s = math.cos(th), math.sin(th)
        assert u - k1 * 0.2 == pytest.approx(k1 * A * A / 2 * (K2 * c * c + Kip * s * c + Kpp * s * s),
                                             rel=1e-9)
        m.terminate()


def test_log_sweep_frequency_and_phase_law() -> None:
    """f = f_s e^{k t}; the reported tracking frequency is its mean over the step (the phasor's
    averaging interval), not its value at the step end."""
    m = dut(f0=3000.0)
    k = math.log(2) / 60.0
    m.set(vib_kind=1, vib_freq=25.0, vib_sweep_k=k, vib_amp=1.0, vib_dir_b_x=1.0)
    f = steps(m, 600, 0.1, "u_freq")[:, 0]
    t = 0.1 * np.arange(1, 601)
    assert np.allclose(f, 25.0 * (np.exp(k * t) - np.exp(k * (t - 0.1))) / (k * 0.1), rtol=1e-12)
    assert not np.allclose(f, 25.0 * np.exp(k * t), rtol=1e-5)


def test_sweep_matches_dwell_far_from_resonance() -> None:
    """A slow sweep's phasor at f equals the dwell's (quasi-stationary response)."""
    m = dut(f0=1000.0, xi=0.5)
    k = math.log(2) / 60.0
    m.set(vib_kind=1, vib_freq=100.0, vib_sweep_k=k, vib_amp=1.0, vib_dir_b_x=1.0)
    v = steps(m, 300, 0.01, "u_dre", "u_dim", "u_ctrl_re", "u_freq")[-1]
    H = complex(v[0], v[1]) / v[2]
    assert abs(H / (1.5 * mu_psi(v[3], 1000.0, 0.5)) - 1) < 1e-3


def test_acoustic_tone_matches_textbook_closed_form() -> None:
    """Constant a_x plus a decaying tone from rest (10-accel §1.9 oracle), xi < 1 and xi > 1."""
    for xi in (0.3, 1.6):
        f0, a_x, S, mass, P = 300.0, 2.0, 4e-4, 0.05, 356.0
        n0, fa, al, be = S * P / mass, 220.0, 15.0, 0.4
        m = FmuInstance("accel_single_axis", dict(k1=1.0, f0=f0, xi=xi, dyn_model=1,
                                                 acoustic_area=S, acoustic_mass=mass), "dut")
        m.set(ac_kind=2, ac_p=P, ac_tone_f=fa, ac_tone_decay=al, ac_tone_phase=be,
              f_ref_b_x=a_x)  # the step in a_x and the tone both start at t = 0
        q = steps(m, 50, 0.002, "q_ind")[:, 0]
        w0, w, t = 2 * math.pi * f0, 2 * math.pi * fa, 0.002 * np.arange(1, 51)
        a = xi * w0
        R = w0 ** 2 - w ** 2 + al ** 2 - 2 * xi * w0 * al
        Ii = 2 * w * (xi * w0 - al)
        D, eps = R * R + Ii * Ii, math.atan2(Ii, R)
        Si, Ci = R * math.sin(be) - Ii * math.cos(be), R * math.cos(be) + Ii * math.sin(be)
        if xi < 1:
            wd = w0 * math.sqrt(1 - xi * xi)
            c, s = np.cos(wd * t), np.sin(wd * t)
            h = 1 - np.exp(-a * t) * (c + xi / math.sqrt(1 - xi * xi) * s)
        else:
            wd = w0 * math.sqrt(xi * xi - 1)
            c, s = np.cosh(wd * t), np.sinh(wd * t)
            h = 1 - np.exp(-a * t) * (c + xi / math.sqrt(xi * xi - 1) * s)
        x = (a_x / w0 ** 2 * h - np.exp(-a * t) * n0 / D * (Si * c + ((xi * w0 - al) * Si + w * Ci) / wd * s)
             + n0 / math.sqrt(D) * np.exp(-al * t) * np.sin(w * t + be - eps))
        # the static step enters the ZOH path from the initial state at rest: model starts at
        # a_x = 0, so compare the model's q with w0^2 x
        assert np.max(np.abs(q - w0 ** 2 * x)) < 1e-9 * max(1.0, np.max(np.abs(w0 ** 2 * x)))
        m.terminate()


def test_random_mean_square_and_rectification() -> None:
    """Random vibration: sensed rms near k1 sigma below resonance, shift k1 K2 sigma^2 (the
    record mean of a^2 of a line synthesis scatters with the beats of neighbouring lines)."""
    m = dut(K2=1e-3, f0=5000.0, xi=0.7)
    m.set(vib_kind=2, vib_amp=5.0, vib_band_lo=200.0, vib_band_hi=2000.0, vib_dir_b_x=1.0)
    v = steps(m, 500, 0.01, "u_mean", "u_ms")
    shift = v[:, 0].mean() - 1.5 * 0.2
    assert shift == pytest.approx(1.5 * 1e-3 * 25.0, rel=0.05)
    assert math.sqrt(v[:, 1].mean()) == pytest.approx(1.5 * 5.0, rel=0.05)


def test_shock_pulse_velocity_change() -> None:
    """A half-sine pulse through a wide-band DUT: the integral of q is the pulse's 2 P T / pi."""
    P, T = 200.0, 0.011
    m = dut(k1=1.0, K0=0.0, f0=5000.0, xi=0.7)
    m.set(vib_kind=3, vib_amp=P, vib_pulse_T=T, vib_dir_b_x=1.0, vib_t0=0.005)
    v = steps(m, 10, 0.01, "u_mean")[:, 0]
    assert np.sum(v) * 0.01 == pytest.approx(2 * P * T / math.pi, rel=1e-3)


def test_shaker_plant_and_limits() -> None:
    """Steady-state drive from X/U(jw); a stroke limit holds the level and raises the alarm."""
    sh = FmuInstance("shaker", {"par_rng_seed": 1}, "shk")
    sh.set(cmd_mode=1, cmd_freq=200.0, cmd_level=50.0)
    v = steps(sh, 100, 0.01, "true_a", "drive_U", "disp_pk", "vel_pk", "force_pk",
              "sts_level_reached", "sts_alarm")[-1]
    w = 2 * math.pi * 200.0
    m_, Bl = 7.5, 50.0
    XU = Bl / ((2e5 - m_ * w * w + 1j * 200.0 * w) * (0.5 + 1j * w * 1e-3) + 1j * w * Bl * Bl)
    assert v[0] == pytest.approx(50.0, rel=1e-6)
    assert v[1] == pytest.approx(50.0 / (w * w * abs(XU)), rel=1e-6)
    assert v[2] == pytest.approx(50.0 / w ** 2) and v[3] == pytest.approx(50.0 / w)
    assert v[4] == pytest.approx(m_ * 50.0) and v[5] == 1 and v[6] == 0
    sh.set(cmd_mode=1, cmd_freq=5.0, cmd_level=50.0, cmd_t0=1.0)
    v = steps(sh, 200, 0.01, "true_a", "disp_pk", "sts_level_reached", "sts_alarm")[-1]
    assert v[3] == 1 and v[2] == 0
    assert v[1] == pytest.approx(0.0125)  # held at the stroke limit
    sh.terminate()


def test_shaker_control_error_and_transverse_motion() -> None:
    sh = FmuInstance("shaker", {"par_ctrl_sens_error": 0.02, "par_cross_ratio": 0.05,
                                "par_cross_angle": 0.5}, "shk")
    sh.set(cmd_mode=1, cmd_freq=100.0, cmd_level=10.0)
    v = steps(sh, 100, 0.01, "true_a", "meas_a", "cross_1", "cross_2")[-1]
    assert v[1] == pytest.approx(10.0, rel=1e-6) and v[0] == pytest.approx(10.0 / 1.02, rel=1e-6)
    assert math.hypot(v[2], v[3]) == pytest.approx(0.05) and math.atan2(v[3], v[2]) == pytest.approx(0.5)
    sh.terminate()


def test_acoustic_chamber_spl_pressure_and_bands() -> None:
    """P = 2e-5 Pa 10^(L/20); the octave bands of the pink spectrum add up to the overall level."""
    ac = FmuInstance("acoustic_chamber", {"par_tau": 0.5, "par_f_lo": 44.2,
                                          "par_f_hi": 11314.0}, "ac")
    ac.set(cmd_spl=140.0)
    v = steps(ac, 2000, 0.01, "true_p_rms", "meas_spl", "sts_spl_stable",
              *[f"band_spl_{k}" for k in range(1, 9)])[-1]
    assert v[0] == pytest.approx(2e-5 * 10 ** 7, rel=1e-9) and v[2] == 1
    bands = v[3:]
    # nominal octave centres: the bands overlap by < 1 %
    assert 10 * math.log10(np.sum(10 ** (bands / 10))) == pytest.approx(140.0, abs=1e-3)
    assert np.ptp(bands) < 0.05  # pink: equal level per octave
    ac.set(cmd_spl=0.0)
    assert steps(ac, 1, 0.01, "true_p_rms")[-1, 0] == 0.0
    ac.terminate()


@pytest.mark.parametrize("cfg", [dict(dyn_model=1, f0=400.0, xi=0.3),
                                 dict(dyn_model=1, f0=300.0, xi=0.7, nl_placement=1, K2=1e-3,
                                      K3=1e-4, range=10.0),
                                 dict(dyn_model=0, noise_placement=1)])
def test_idle_vibration_inputs_leave_the_output_bitwise_unchanged(cfg: dict) -> None:
    """Shaker and acoustic inputs present but off (kind 0, stale amplitudes, directions and
    profiles set) give the output of a run that never sets them, bit for bit: the noise terms,
    dynamics, nonlinearity and range clipping of the model are untouched at default inputs."""
    noise = dict(k1=1.2, K0=0.01, allan_N=1e-4, allan_B=1e-5, allan_K=1e-6, allan_R=1e-8,
                 allan_Q=1e-5, rng_seed=11, **cfg)
    stale = {"vib_kind": 0, "vib_freq": 80.0, "vib_amp": 30.0, "vib_dir_b_x": 1.0,
             "vib_cross_b_y": 0.01, "vib_fix_fn": 900.0, "vib_fix_q": 10.0, "vib_ctrl_gain": 1.1,
             "vib_psd_n": 2, "vib_psd_f_1": 20.0, "vib_psd_S_1": 0.01, "vib_psd_f_2": 2000.0,
             "vib_psd_S_2": 0.01, "vib_pulse_T": 0.01, "ac_kind": 0, "ac_p": 300.0,
             "ac_f_lo": 100.0, "ac_f_hi": 8000.0, "ac_tone_f": 500.0}
    names = ("u", "q_ind", "T_sensor", "saturated")
    runs = []
    for inputs in ({}, stale):
        m = FmuInstance("accel_single_axis", noise, "dut")
        g = m.getter(*names)
        if inputs:
            m.set(**inputs)
        out = []
        for k in range(1500):
            m.set(f_ref_b_x=11.0 * math.sin(0.01 * k), f_ref_b_y=1.0, omega_b_z=0.1,
                  T_case=300.0 + 1e-3 * k)
            m.step(0.01 if k % 7 else 0.003)  # uneven steps
            out.append(g())
        runs.append(np.array(out, dtype=float))
    assert np.array_equal(runs[0], runs[1])
    assert np.std(runs[0][:, 0]) > 1.0  # the output moved (the comparison is not vacuous)
    if "range" in cfg:
        assert runs[0][:, 3].any()  # the clipping path was exercised

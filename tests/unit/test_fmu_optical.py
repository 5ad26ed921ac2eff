"""The optical_gyro FMU: the Adler lock-in solution, counts, dither, quantisation, saturation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rigs.fmu.build import build_fmu
from rigs.fmu.slave import FmuInstance

DEG = math.pi / 180
H = 4 * 0.005625 / (0.3 * 632.8e-9)
RLG = {"gyro_type": 1, "wavelength": 632.8e-9, "k_c": 4}


@pytest.fixture(scope="module", autouse=True)
def _built():
    build_fmu("optical_gyro")


def _run(start, w, T=2.0, fs=100.0):
    f = FmuInstance("optical_gyro", start, "og")
    try:
        f.setter("w_z")(w)
        rd = f.getter("omega_out", "counts", "h_nom")
        n = int(round(T * fs))
        out = np.empty((n, 3))
        for i in range(n):
            f.do_step(i / fs, 1 / fs)
            out[i] = rd()
        return out
    finally:
        f.terminate()


@pytest.mark.parametrize("w_deg", [0.051, 0.06, 0.2, -0.08, 5.0])
def test_mean_beat_follows_the_lockin_characteristic(w_deg):
    OL, eps, w0 = 0.05 * DEG, 2e-5, 1e-5
    w = w_deg * DEG
    out = _run({**RLG, "Omega_L": OL, "eps_S": eps, "omega0": w0, "psi0": 0.4}, w, T=5.0)
    a = (1 + eps) * (w + w0)
    beat = math.copysign(H * math.sqrt(a * a - OL * OL), a)
    counts = out[:, 1].sum()
    assert abs(counts - 4 * beat * 5.0) <= 4.0 + 1e-9  # one fringe of end-of-window phase
    assert out[0, 2] == pytest.approx(H)
    # the rate word telescopes to counts / (k_c h T)
    assert out[:, 0].mean() == pytest.approx(counts / (4 * H * 5.0), rel=1e-12, abs=1e-15)


def test_inside_the_band_no_counts():
    out = _run({**RLG, "Omega_L": 0.05 * DEG, "psi0": 1.0}, 0.03 * DEG, T=5.0)
    # the phase settles at the stable point (at most one count of transient), then holds
    assert abs(out[:, 1].sum()) <= 1
    assert np.all(out[10:, 1] == 0) and np.all(out[10:, 0] == 0)


def test_closed_form_matches_integration_of_the_adler_equation():
    """psi after 20 ms (two samples) against RK4 of dpsi/dt = 2 pi h (a - b sin(psi + psi0))."""
    OL, w, psi0 = 0.05 * DEG, 0.0512 * DEG, 0.7
    out = _run({**RLG, "Omega_L": OL, "psi0": psi0, "k_c": 1}, w, T=0.4)
    k, phi = 2 * math.pi * H, psi0
    n = 400000
    dt = 0.4 / n
    f = lambda p: k * (w - OL * math.sin(p))  # noqa: E731
    for _ in range(n):
        k1 = f(phi); k2 = f(phi + dt * k1 / 2); k3 = f(phi + dt * k2 / 2); k4 = f(phi + dt * k3)  # noqa: E702
        phi += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
    fringes = math.floor((phi - psi0) / (2 * math.pi))
    assert out[:, 1].sum() == fringes


def test_dither_removes_lockin_and_is_stripped():
    start = {**RLG, "Omega_L": 0.05 * DEG, "dither": True}
    out = _run(start, 0.01 * DEG, T=4.0)
    assert abs(out[:, 0].mean() - 0.01 * DEG) < 2 / (4 * H * 4.0)  # within two counts
    fast = _run(start, 0.01 * DEG, T=0.1, fs=1000.0)  # 1 ms samples: inside a dither period
    assert np.abs(fast[:, 1]).max() > 100  # raw counts carry the dither...
    assert np.abs(fast[:, 0]).max() < 0.05  # ...the stripped rate word does not (1.2 rad/s pk)


def test_fog_scale_factor_bias_white_angle_quantisation_and_saturation():
    q = 1e-6
    out = _run({"eps_S": 1e-4, "omega0": 1e-5, "allan_Q": q / math.sqrt(12)}, 0.2, T=20.0)
    assert out[:, 0].mean() == pytest.approx((1 + 1e-4) * (0.2 + 1e-5), abs=2 * q / 20)
    d = out[:, 0] / 100  # angle increments: white angle error of width q differenced
    assert np.std(d) == pytest.approx(q / math.sqrt(6), rel=0.1)
    assert out[0, 2] == pytest.approx(2 * math.pi * 1000 * 0.1 / (1.55e-6 * 299792458.0))
    sat = _run({"rate_range": 1.0}, 2.0, T=0.5)
    assert np.all(sat[:, 0] == pytest.approx(1.0))


def test_bad_gyro_type_is_an_error():
    from inertest_dsl.errors import RigError

    with pytest.raises(RigError):
        _run({"gyro_type": 3}, 0.0, T=0.1)


def test_arw_unit_has_its_square_root():
    """Erratum 11 (the printed noise units lose the square root): N in rad/sqrt(s) gives a
    per-sample rate SD of N sqrt(fs); 0.005 deg/sqrt(h) is 0.005 (pi/180)/60 rad/sqrt(s)."""
    N = 0.005 * DEG / 60
    out = _run({"allan_N": N}, 0.0, T=40.0, fs=100.0)
    assert np.std(out[:, 0]) == pytest.approx(N * math.sqrt(100.0), rel=0.05)

"""The accelerometer's acoustic band noise and its mean-square channel ``u_ms``.

The model's band noise is replayed in Python from its generator (tests/verification/
acoustic_lines.py): noise-free, the step mean and mean square of the output meet the replay to
rounding; with the DUT's white noise, ``u_ms`` is the step's mean square of the acoustic part
plus the noise that ``u_mean`` carries (an AC rms meter's reading), so its record mean is the
sample variance of ``u`` with the source off. ``vib.accel_acoustic`` subtracts that floor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rigs.fmu import build
from rigs.fmu.slave import FmuInstance
from tests.verification import acoustic_lines as AL

AREA, MASS = 4e-4, 0.05
BAND = (45.0, 2000.0, -1.0)


@pytest.fixture(scope="module", autouse=True)
def _built() -> None:
    build.build_fmu("accel_single_axis")


def dut(seed: int, **kw) -> FmuInstance:
    start = dict(k1=1.3, K0=0.0, dyn_model=0, rng_seed=seed, acoustic_area=AREA,
                 acoustic_mass=MASS)
    start.update(kw)
    return FmuInstance("accel_single_axis", start, "dut")


def replay(seed: int, p: float, h: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Per step: the mean and the mean square of the acoustic input (midpoint ZOH samples)."""
    r = AL.vib_rng(seed)
    f, a, ph = AL.power_law_lines(r, *BAND, AREA / MASS)
    n = math.ceil(h * f.max() * 16)
    t = (np.arange(steps * n) + 0.5) * (h / n)
    x = p * AL.band_noise(r, f, a, ph, BAND[0], t).reshape(steps, n)
    return x.mean(axis=1), (x * x).mean(axis=1)


def test_band_noise_meets_its_replay_noise_free() -> None:
    """Step means and mean squares to 1e-12 over 40 steps (several phase frames)."""
    seed, p, h, k1 = 1234, 3.0, 0.02, 1.3
    m = dut(seed)
    m.set(ac_kind=1, ac_p=p, ac_f_lo=BAND[0], ac_f_hi=BAND[1], ac_slope=BAND[2], ac_t0=0.0)
    g = m.getter("u_mean", "u_ms")
    got = np.array([(m.step(h), g())[1] for _ in range(40)], dtype=float)
    qm, qms = replay(seed, p, h, 40)
    scale = k1 * p * AREA / MASS
    assert np.max(np.abs(got[:, 0] - k1 * qm)) < 1e-12 * scale
    assert np.max(np.abs(got[:, 1] - k1 * k1 * qms)) < 1e-12 * scale ** 2
    m.terminate()


def test_u_ms_carries_the_white_noise_of_the_step() -> None:
    """u_ms = k1^2 (q_ms + 2 nw q_mean + nw^2) with nw the step's noise in u_mean, exactly;
    with the source off its mean is the variance of u (the floor, k1^2 N^2 / h)."""
    seed, p, h, k1, N = 77, 2.0, 0.01, 1.3, 2e-3
    m = dut(seed, allan_N=N)
    g = m.getter("u", "u_mean", "u_ms")
    off = np.array([(m.step(h), g())[1] for _ in range(4000)], dtype=float)
    assert np.allclose(off[:, 2], off[:, 1] ** 2, rtol=1e-13, atol=0)  # u0 = 0: u_mean = k1 nw
    floor = k1 * k1 * N * N / h
    assert off[:, 2].mean() == pytest.approx(floor, rel=4 * math.sqrt(2 / 4000))
    assert off[:, 2].mean() == pytest.approx(off[:, 0].var(), rel=0.01)
    m.terminate()
    m = dut(seed, allan_N=N)  # the source on from t = 0 (the replay's time origin)
    g = m.getter("u_mean", "u_ms")
    m.set(ac_kind=1, ac_p=p, ac_f_lo=BAND[0], ac_f_hi=BAND[1], ac_slope=BAND[2], ac_t0=0.0)
    on = np.array([(m.step(h), g())[1] for _ in range(30)], dtype=float)
    qm, qms = replay(seed, p, h, 30)
    nw = on[:, 0] / k1 - qm
    assert np.std(nw) == pytest.approx(N / math.sqrt(h), rel=0.5)  # the noise is in
    assert np.max(np.abs(on[:, 1] - k1 * k1 * (qms + 2 * nw * qm + nw * nw))) < 1e-12 * on[:, 1].max()
    m.terminate()


def test_the_slow_noise_terms_stay_out_of_u_ms() -> None:
    """Rate random walk and ramp move u_mean, not u_ms (an AC meter removes them)."""
    m = dut(5, allan_K=0.05, allan_R=0.01)
    g = m.getter("u_mean", "u_ms")
    v = np.array([(m.step(0.01), g())[1] for _ in range(200)], dtype=float)
    assert np.ptp(v[:, 0]) > 1e-3 and np.all(v[:, 1] == 0.0)
    m.terminate()


def test_the_realised_lines_differ_from_the_continuous_band() -> None:
    """Why the coverage truth is the realised line set: over 200 seeds the band rms of mu over
    a 64-line set scatters 0.2 % about the continuous band value (up to 0.5 %), the order of the
    rms increase's own u from a 5 s reading (~0.5 %), not << u."""
    from stdlib_procedures.accel_acoustic import band_mu_rms

    c = band_mu_rms(*BAND, 800.0, 0.3)
    d = np.array([AL.line_mu_rms(*AL.power_law_lines(AL.vib_rng(s), *BAND, 1.0)[:2], 800.0, 0.3)
                  / c - 1 for s in range(200)])
    assert abs(d.mean()) < 5e-4 and 1e-3 < d.std() < 4e-3


def _rows(ms_on: float, ms_off: float, u: float) -> list[dict]:
    common = dict(u_mean=0.1, u_mean_u=1e-5, n=500, u_ms_u=u)
    return [{**common, "state": "baseline", "spl": 0.0, "u_ms": ms_off},
            {**common, "state": "on", "spl": 140.0, "u_ms": ms_on},
            {**common, "state": "recovery", "spl": 0.0, "u_ms": ms_off}]


def test_the_rms_increase_is_over_the_noise_floor() -> None:
    """sqrt(ms_on - ms_floor), u through the sqrt; within 2 u of the floor: clipped at 0,
    flagged, u the k = 2 detection limit."""
    from stdlib_procedures.accel_acoustic import acoustic

    kw = dict(scale_factor=0.1, area=AREA, mass=MASS)
    est = acoustic(_rows(4e-4 + 1e-6, 1e-6, 2e-6), **kw)
    p = est.parameters["acoustic_rms_increase_x"]
    u_x = math.sqrt(2e-6 ** 2 + (2e-6 / math.sqrt(2)) ** 2)  # the floor: two readings
    assert p.value == pytest.approx(0.02, rel=1e-12) and p.u == pytest.approx(u_x / 0.04, rel=1e-9)
    assert est.extra["noise_floor_ms"] == pytest.approx(1e-6)
    assert "rms_increase_not_significant" not in est.flags
    for on in (1e-6 + 1e-6, 1e-6 - 1e-6):  # above the floor by < 2 u, and below it
        est = acoustic(_rows(on, 1e-6, 2e-6), **kw)
        p = est.parameters["acoustic_rms_increase_x"]
        assert "rms_increase_not_significant" in est.flags and "not_significant" in p.flags
        assert p.value == pytest.approx(math.sqrt(max(on - 1e-6, 0.0)), abs=1e-15)
        assert p.u == pytest.approx(math.sqrt(2 * u_x), rel=1e-9)


def test_a_band_spectrum_reaches_the_lines_band_by_band() -> None:
    """ac_nbands > 0: the lines of each third-octave band carry exactly its share of the power
    (the replay meets the model's step means and mean squares to 1e-12), and none lies outside
    its band; a notch band holds its -25 dB."""
    from inertest_dsl.check.acoustic_spectrum import THIRD_OCTAVE
    from rigs.fmu.vibration import band_psd

    seed, p, h, k1 = 99, 2.0, 0.01, 1.3
    levels = [130.0 - (25.0 if 600 < c < 1300 else 0.0) for c in THIRD_OCTAVE]
    spec = {"cmd_nbands": 24.0, "cmd_band_ratio": THIRD_OCTAVE[1] / THIRD_OCTAVE[0],
            **{f"cmd_band_fc_{k + 1}": c for k, c in enumerate(THIRD_OCTAVE)},
            **{f"cmd_band_spl_{k + 1}": x for k, x in enumerate(levels)}}
    inp = band_psd(spec)
    fc = np.array(THIRD_OCTAVE)
    S = np.array([inp[f"ac_band_S_{k + 1}"] for k in range(24)])
    q = math.sqrt(inp["ac_band_ratio"])
    assert np.sum(S * fc * (q - 1 / q)) == pytest.approx(1.0, rel=1e-12)
    m = dut(seed)
    m.set(ac_kind=1, ac_p=p, ac_f_lo=fc[0] / q, ac_f_hi=fc[-1] * q, ac_slope=-1.0, ac_t0=0.0,
          **inp)
    g = m.getter("u_mean", "u_ms")
    got = np.array([(m.step(h), g())[1] for _ in range(25)], dtype=float)
    r = AL.vib_rng(seed)
    f, a, ph = AL.band_lines(r, fc, S, inp["ac_band_ratio"], AREA / MASS)
    n = math.ceil(h * f.max() * 16)
    t = (np.arange(25 * n) + 0.5) * (h / n)
    x = p * AL.band_noise(r, f, a, ph, fc[0] / q, t).reshape(25, n)
    scale = k1 * p * AREA / MASS
    assert np.max(np.abs(got[:, 0] - k1 * x.mean(axis=1))) < 1e-12 * scale
    assert np.max(np.abs(got[:, 1] - k1 * k1 * (x * x).mean(axis=1))) < 1e-12 * scale ** 2
    band = np.repeat(np.arange(24), 2)
    assert len(f) == 48 and np.all((f > fc[band] / q) & (f < fc[band] * q))
    share = np.bincount(band, a * a / 2) / np.sum(a * a / 2)
    want = 10 ** (np.array(levels) / 10)
    assert share == pytest.approx(want / want.sum(), rel=1e-12)
    m.terminate()

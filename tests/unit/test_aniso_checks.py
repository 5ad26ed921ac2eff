"""The two consistency checks of the anisoelastic schemes on exact synthetic dwells: slopes
that do not depend on the vibration frequency pass and a frequency-dependent rectification is
flagged; the static intercepts agree with the gyro.tf_polar coefficients they were made from and
a shifted bias is reported with its significance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, ParameterEstimate
from stdlib_procedures import _floated as F
from stdlib_procedures import gyro_aniso as GA
from tests.unit.test_estimators_gyro_aniso import LAT, TH, G, rows

PROC = "vib.gyro_aniso_horizontal_I"


def two_freq_rows(extra_slope_80=0.0, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for f in (50.0, 80.0):
        for r in rows(PROC, ["I-N"]):
            if r["level"] == 0 and f == 80.0:
                continue  # the static dwells once
            r = dict(r, freq=f if r["level"] else 0.0)
            if f == 80.0:
                r["i_tm"] += extra_slope_80 * r["level"] ** 2 * math.cos(2 * r["angle"]) / -0.04
            r["i_tm"] += noise * rng.standard_normal() / 0.04
            r["i_tm_u"] = max(noise, 1e-16) / 0.04
            out.append(r)
    return out


def _est(rs, **kw):
    return GA.estimate(PROC, rs, latitude=LAT, torquer_scale=-0.04, torquer_scale_u=0.0,
                       symmetric_bearing=False, gravity=G, **kw)


def test_frequency_independent_slopes_pass_and_a_dependent_one_is_flagged():
    est = _est(two_freq_rows(noise=1e-9, seed=1))
    ft = est.extra["frequency_test"]
    assert ft["dof"] == 5 and ft["frequencies_hz"] == [50.0, 80.0] and ft["kind"] == "chi2"
    assert "frequency_dependent" not in est.flags
    # a rectification of 4e-12 (rad/s)/(m/s^2)^2 in the cos 2a harmonic at 80 Hz only
    est = _est(two_freq_rows(extra_slope_80=4e-12, noise=1e-9, seed=1))
    assert "frequency_dependent" in est.flags and est.extra["frequency_test"]["p_value"] < 1e-6
    assert any("change with the vibration frequency" in w for w in est.warnings)
    per = est.extra["frequency_test"]["per_frequency"]["I-N"]
    d = per["80 Hz"]["slopes"][4] - per["50 Hz"]["slopes"][4]
    assert d == pytest.approx(4e-12, rel=0.05)


def test_false_alarm_rate_of_the_frequency_test():
    flags = [("frequency_dependent" in _est(two_freq_rows(noise=1e-9, seed=s)).flags)
             for s in range(40)]
    assert np.mean(flags) <= 0.15  # alpha = 0.05; 40 trials


def tf_polar_estimate(theta, u=1e-12, shift_bias=0.0):
    params = {n: ParameterEstimate(name=n, value=theta[n] + (shift_bias if n == "bias" else 0.0),
                                   u=u if n == "bias" else u / 100, unit=F.UNITS[n], dof=None,
                                   flags=()) for n in F.NAMES}
    return Estimate(procedure="gyro.tf_polar", parameters=params)


def test_static_intercepts_agree_with_the_tf_polar_coefficients():
    est = _est(two_freq_rows(), static=tf_polar_estimate(TH))
    for j in range(5):
        assert abs(est.parameters[f"static_diff_{j}"].value) < 1e-18, j
    assert "static_inconsistent" not in est.flags
    sc = est.extra["static_check"]
    assert sc["dof"] == 5 and sc["against"] == "gyro.tf_polar"
    # a tf_polar bias 1e-10 rad/s off (100 u): the difference and its significance
    est = _est(two_freq_rows(), static=tf_polar_estimate(TH, shift_bias=1e-10))
    d0 = est.parameters["static_diff_0"]
    assert d0.value == pytest.approx(-1e-10, rel=1e-6)
    assert "not_significant" not in d0.flags and "static_inconsistent" in est.flags
    with pytest.raises(ProcedureError, match="gyro.tf_polar result"):
        _est(two_freq_rows(), static=Estimate(procedure="gyro.tf_oa_vertical",
                                              parameters=tf_polar_estimate(TH).parameters))


def test_static_check_includes_the_earth_rate_on_a_turning_ia():
    # vertical scheme III: the IA turns in the horizontal plane and sees Omega_E cos(lat)
    proc = "vib.gyro_aniso_vertical"
    S, e = GA.X.static_pattern(proc, GA.frames, "III", LAT, G)
    assert math.hypot(e[1], e[2]) == pytest.approx(F.OMEGA_E * math.cos(LAT), rel=1e-12)
    S, e = GA.X.static_pattern(PROC, GA.frames, "I-N", LAT, G)
    assert np.allclose(e, 0.0, atol=1e-20)  # IA perpendicular to Earth's axis

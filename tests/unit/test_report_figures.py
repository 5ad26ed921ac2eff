"""Report helpers that need no run: rounding per the two-digit rule, the Allan deviation."""

from __future__ import annotations

import numpy as np
import pytest

from inertest_dsl.report.plots import allan_deviation, channel_columns
from inertest_dsl.report.render import rounded


def test_rounding_follows_U_to_two_significant_digits():
    r = rounded(0.102110562, 3.16e-7, "V/(m/s^2)")  # reported in V/g
    assert r["unit"] == "V/g" and r["U"] == "6.2e-06" and r["value"] == "1.0013625"
    r = rounded(0.0052012813, 1.267e-6, "V")
    assert (r["value"], r["u"], r["U"]) == ("0.0052013", "1.3e-06", "2.5e-06")
    assert rounded(float("nan"), 1.0, "V")["value"] == "not finite"
    assert rounded(1.5, 0.0, "V")["U"] == "-"


def test_allan_deviation_of_white_noise():
    """White noise of sigma at dt: sigma_A(tau) = sigma sqrt(dt / tau)."""
    rng = np.random.default_rng(3)
    dt, sigma = 0.01, 2.0
    tau, adev = allan_deviation(rng.normal(0.0, sigma, 2**16), dt)
    assert tau[0] == pytest.approx(dt) and np.all(np.diff(tau) > 0)
    expected = sigma * np.sqrt(dt / tau)
    good = tau < tau[-1] / 8  # enough clusters for a ~10 % estimate
    assert np.allclose(adev[good], expected[good], rtol=0.12)


def test_channel_columns_are_those_with_an_uncertainty():
    assert channel_columns([{"angle": 1.0, "u": 2.0, "u_u": 0.1, "f_x": 9.8}]) == ["u"]
    assert channel_columns([]) == []

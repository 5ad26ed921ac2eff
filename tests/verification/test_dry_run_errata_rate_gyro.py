"""Convention errata of the rate-table procedures at the dry-run level (noise-free rate_gyro).

* The textbook's rate-table procedure omits the Earth rate: the output on a static base is not
  the bias. The static dwell reads u0 + S U sin(lat); gyro.rate_table's bias is u0.
* Southern hemisphere: the vertical Earth rate points down (sin(lat) < 0), IA up sees -|U sin(lat)|.
* The straight-line closed form of textbook Appendix 2 (sums s1..s4, determinants) equals the LS
  line of the estimator on the same readings, with x the input rate including the Earth rate.
"""

from __future__ import annotations

import math

import pytest

OMEGA_E = 7.2921150e-5
ROLES = ["table", "rate_gyro"]
CALL = ("  cal = gyro.rate_table(table: table, gyro: rate_gyro, rates: [5 deg/s, 45 deg/s, "
        "90 deg/s], average: 2 s, zero_dwell: 2 s, settle: 0.1 s, settle_revs: 0{extra})")
TRUTH = {"S0": 0.5729578, "u0": 2.5, "sigma_u": 0.0}


def _run(kit, tmp_path, latitude, extra=""):
    rig = kit.write_rig(tmp_path, ROLES, latitude=latitude)
    plan = kit.compile_plan(kit.method_text(ROLES, CALL.format(extra=extra), dut="gyro"), rig)
    return kit.dry_run(plan, rig, {"rg1": dict(TRUTH)})


@pytest.mark.parametrize("latitude", [50.45, -35.0])
def test_static_output_is_not_the_bias(kit, tmp_path, latitude):
    r = _run(kit, tmp_path, latitude, ", ia_down: true")
    est = r.estimates["cal"]
    U = OMEGA_E * math.sin(math.radians(latitude))
    static_up = r.readings[0].row["u"]                       # table at rest, IA up
    assert static_up == pytest.approx(TRUTH["u0"] + TRUTH["S0"] * U, rel=1e-13)
    assert abs(static_up - TRUTH["u0"]) > 1e-6                # the textbook's "bias"
    assert est["bias"].value == pytest.approx(TRUTH["u0"], rel=1e-12)
    assert est["a0"].value == pytest.approx(static_up, rel=1e-12)
    assert est["earth_rate_ia"].value == pytest.approx(U, rel=1e-8)
    assert (est["earth_rate_ia"].value < 0) == (latitude < 0)


def test_appendix2_closed_form_equals_the_line(kit, tmp_path):
    r = _run(kit, tmp_path, 50.45)
    est = r.estimates["cal"]
    x = [rd.row["omega_x"] for rd in r.readings]
    y = [rd.row["u"] for rd in r.readings]
    n = len(x)
    s1, s2, s3, s4 = sum(x), sum(v * v for v in x), sum(y), sum(a * b for a, b in zip(x, y))
    D, D0, D1 = n * s2 - s1**2, s3 * s2 - s1 * s4, n * s4 - s1 * s3
    assert D0 / D == pytest.approx(est["bias"].value, rel=1e-12)
    assert D1 / D == pytest.approx(est["scale_factor"].value, rel=1e-12)
    # with the table rate (relative to Earth) as x instead, the intercept is the raw a0
    xt = [rd.row["rate"] for rd in r.readings]
    s1, s2, s4 = sum(xt), sum(v * v for v in xt), sum(a * b for a, b in zip(xt, y))
    D, D0 = n * s2 - s1**2, s3 * s2 - s1 * s4
    assert D0 / D == pytest.approx(est["a0"].value, rel=1e-12)

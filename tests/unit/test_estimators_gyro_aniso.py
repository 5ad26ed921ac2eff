"""Anisoelastic vibration estimators on exact synthetic dwells: the slope patterns from the
geometry against the spec's reconstructed tables (errata: eqs 3.107, 3.109, 3.111 missing from
the print, the vertical section's <w_v^2> = w_m^2/2), exact recovery, the guards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from stdlib_procedures import _floated as F
from stdlib_procedures import gyro_aniso as GA

LAT = math.radians(50.45)
G = 9.8107
D = math.pi / 180 / 3600
TH = dict(bias=0.5 * D, g_sens_O=0.1 * D / 9.80665, g_sens_I=0.3 * D / 9.80665,
          g_sens_S=-0.2 * D / 9.80665, g2_OS=0.03 * D / 9.80665 ** 2,
          g2_SS=0.04 * D / 9.80665 ** 2, g2_IO=-0.02 * D / 9.80665 ** 2,
          g2_II=-0.06 * D / 9.80665 ** 2, g2_IS=0.025 * D / 9.80665 ** 2)
# columns (kOS, kSS, kIO, kII, kIS)
c2, s2 = math.cos(LAT) ** 2, math.sin(2 * LAT)
SPEC = {
    ("vib.gyro_aniso_horizontal_I", "I-N"): {0: {"g2_SS": .25, "g2_II": .25}, 3: {"g2_IS": .25},
                                             4: {"g2_II": .25, "g2_SS": -.25}},
    ("vib.gyro_aniso_horizontal_I", "I-S"): {0: {"g2_SS": .25, "g2_II": .25}, 3: {"g2_IS": -.25},
                                             4: {"g2_II": .25, "g2_SS": -.25}},
    ("vib.gyro_aniso_horizontal_II", "II"): {0: {"g2_II": .25}, 3: {"g2_IO": .25},
                                             4: {"g2_II": -.25}},
    ("vib.gyro_aniso_vertical", "I"): {0: {"g2_SS": c2 / 4, "g2_II": c2 / 4},
                                       1: {"g2_IO": s2 / 4}, 2: {"g2_OS": s2 / 4},
                                       3: {"g2_IS": c2 / 4},
                                       4: {"g2_SS": c2 / 4, "g2_II": -c2 / 4}},
    ("vib.gyro_aniso_vertical", "III"): {0: {"g2_SS": .5}},
}


@pytest.mark.parametrize("key", list(SPEC))
def test_slope_patterns_match_the_reconstructed_tables(key):
    proc, pos = key
    S = GA.slope_pattern(proc, pos, LAT)[:, 4:]
    want = np.zeros((5, 5))
    for j, terms in SPEC[key].items():
        for n, v in terms.items():
            want[j, GA.Q9.index(n)] = v
    assert np.allclose(S, want, atol=1e-12), np.round(S, 4)


def rows(proc, positions, levels=(0.0, 2 * G, 4 * G), angles=8, theta=TH):
    th = np.array([theta[n] for n in F.NAMES])
    out = []
    for pos in positions:
        C0, t, v = GA.frames(proc, pos, LAT)
        for w in levels:
            for a in np.arange(angles) * 2 * math.pi / angles:
                C = F.rot(t, np.array([a]))[0] @ C0
                r = F.regressors(G * C[2, :])[0]
                r[4:] += 0.5 * w * w * F.regressors(C.T @ v)[0][4:]
                out.append(dict(position=pos, level=w, angle=a, i_tm=float(th @ r) / -0.04,
                                i_tm_u=1e-10, n=100))
    return out


CASES = [("vib.gyro_aniso_horizontal_I", ["I-N"]), ("vib.gyro_aniso_horizontal_I", ["I-N", "I-S"]),
         ("vib.gyro_aniso_horizontal_II", ["II"]), ("vib.gyro_aniso_vertical", ["I"]),
         ("vib.gyro_aniso_vertical", ["III"])]


@pytest.mark.parametrize("proc,positions", CASES)
def test_exact_recovery_without_symmetry(proc, positions):
    est = GA.estimate(proc, rows(proc, positions), latitude=LAT, torquer_scale=-0.04,
                      torquer_scale_u=0.0, symmetric_bearing=False)
    got = {n: p.value for n, p in est.parameters.items() if n in TH}
    assert got
    for n, v in got.items():
        assert v == pytest.approx(TH[n], rel=1e-9), n


def test_symmetric_bearing_and_the_b0_check():
    th = dict(TH, g2_II=-TH["g2_SS"])
    proc = "vib.gyro_aniso_horizontal_I"
    est = GA.estimate(proc, rows(proc, ["I-N"], theta=th), latitude=LAT, torquer_scale=-0.04,
                      torquer_scale_u=0.0, symmetric_bearing=True)
    assert est.parameters["g2_II"].value == pytest.approx(th["g2_II"], rel=1e-9)
    assert est.parameters["g2_SS"].value == pytest.approx(th["g2_SS"], rel=1e-9)
    assert abs(est.parameters["vib_slope_0"].value) < 1e-20  # b0 = 0 under symmetry
    # broken symmetry: b0 != 0 is detected (the spec's self-check)
    est = GA.estimate(proc, rows(proc, ["I-N"]), latitude=LAT, torquer_scale=-0.04,
                      torquer_scale_u=0.0, symmetric_bearing=False)
    b0 = est.parameters["vib_slope_0"]
    assert abs(b0.value) > 2 * b0.u
    assert b0.value == pytest.approx((TH["g2_SS"] + TH["g2_II"]) / 4, rel=1e-9)


def test_vertical_scheme_II_is_refused():
    proc = "vib.gyro_aniso_vertical"
    with pytest.raises(ProcedureError, match="OA vertical: no rectified"):
        GA.estimate(proc, rows(proc, ["II"]), latitude=LAT, torquer_scale=-0.04,
                    torquer_scale_u=0.0, symmetric_bearing=False)
    # and scheme II really has zero slopes for any truth (the spec's self-check)
    assert np.allclose(GA.slope_pattern(proc, "II", LAT), 0.0, atol=1e-15)


def test_guards_levels_and_angles():
    proc = "vib.gyro_aniso_horizontal_I"
    with pytest.raises(ProcedureError, match="at least 3 levels including 0"):
        GA.estimate(proc, rows(proc, ["I-N"], levels=(0.0, 2 * G)), latitude=LAT,
                    torquer_scale=-0.04, torquer_scale_u=0.0, symmetric_bearing=False)
    with pytest.raises(ProcedureError, match="five harmonics"):
        GA.estimate(proc, rows(proc, ["I-N"], angles=4), latitude=LAT, torquer_scale=-0.04,
                    torquer_scale_u=0.0, symmetric_bearing=False)


def test_nonzero_b1_warns_of_a_fixture_resonance():
    proc = "vib.gyro_aniso_horizontal_I"
    rs = rows(proc, ["I-N"])
    for r in rs:  # an extra slope of the sin a harmonic (no coefficient produces it)
        r["i_tm"] += 1e-12 * r["level"] ** 2 * math.sin(r["angle"]) / -0.04
    est = GA.estimate(proc, rs, latitude=LAT, torquer_scale=-0.04, torquer_scale_u=0.0,
                      symmetric_bearing=False)
    assert any("slope b1" in w and "structural resonance" in w for w in est.warnings)

"""A band spectrum reaches the accelerometer model itself, not its best power law (issue 11).

Closed loop: ``vib.accel_acoustic`` with ``spectrum: "bands"`` and 24 third-octave levels
notched 25 dB around the DUT's resonance (f0 = 800 Hz, xi = 0.3) -> acoustic_chamber and
accel_single_axis FMUs -> run -> estimator. The DUT's rms increase meets the truth of its
realised band lines within its u, the band prediction within u (ratio 1), and the prediction of
the chamber's least-squares power law for those bands misses it by far more than u, as the DUT
would have followed that power law before (the model took the power law only).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from inertest_dsl.check.acoustic_spectrum import THIRD_OCTAVE, overall_db
from tests.verification import acoustic_lines as AL
from tests.verification import vib_kit as V
from tests.verification.test_dry_run_vibration import compile_plan

AREA, MASS, F0, XI = 4e-4, 0.05, 800.0, 0.3
NOTCH = [130.0 - (25.0 if 600 < c < 1300 else 0.0) for c in THIRD_OCTAVE]
SEED = 4242
MC_RUNS = int(os.environ.get("INERTEST_VIB_MC", "20"))  # 200 in make verify


@pytest.fixture(scope="module")
def setup():
    import tempfile
    from pathlib import Path

    from inertest_dsl.rigfile import load_rig
    from rigs.fmu.build import build_all

    build_all()
    d = Path(tempfile.mkdtemp(prefix="acband_"))
    V.write_rig(d)
    p = d / "vib_rig.toml"
    p.write_text(p.read_text().replace("[devices.ac1.envelope]", "[devices.ac1.parameters]\n"
                                       "par_tau = 0.0\n[devices.ac1.envelope]"))
    rig = load_rig(p)
    L = round(overall_db(NOTCH), 3)
    bands = ", ".join(f"{x:g} dB_SPL" for x in NOTCH)
    call = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
            f"levels: [{L} dB_SPL], reversed_level: {L} dB_SPL, scale_factor: {V.K1!r} V/(m/s^2), "
            f"natural_freq: {F0} Hz, damping_ratio: {XI}, spectrum: \"bands\", "
            f"band_levels: [{bands}], dwell: 5 s, settle: 0.3 s)")
    return compile_plan(V.method(["head", "horn", "meter"], call), rig), rig, L


@pytest.fixture(scope="module")
def run(setup):
    plan, rig, L = setup
    t = V.truth(None, acoustic_area=AREA, acoustic_mass=MASS, rng_seed=SEED, f0=F0, xi=XI)
    return V.run(plan, rig, t, seed=5), L


def _truth(L: float, seed: int = SEED, k1: float = V.K1, f0: float = F0) -> float:
    """k1 (S/m) p sqrt(sum a_i^2 mu_i^2 / sum a_i^2) over the DUT's realised band lines."""
    fc = np.array(THIRD_OCTAVE)
    w = 10 ** (np.array(NOTCH) / 10)
    r = 2 ** (1 / 3)
    S = w / w.sum() / (fc * (math.sqrt(r) - 1 / math.sqrt(r)))
    f, a, _ = AL.band_lines(AL.vib_rng(seed), fc, S, r, 1.0)
    return k1 * AREA / MASS * 2e-5 * 10 ** (L / 20) * AL.line_mu_rms(f, a, f0, XI)


def test_the_dut_follows_the_bands_not_their_power_law(run) -> None:
    from stdlib_procedures.accel_acoustic import acoustic, band_mu_rms, band_spectrum

    r, L = run
    est = r.estimates["cal"]
    rms = est.parameters["acoustic_rms_increase_x"]
    ratio = est.parameters["acoustic_ratio_x"]
    assert est.extra["spectrum"] == "bands"
    assert abs(rms.value - _truth(L)) < 3 * rms.u, (rms.value, _truth(L), rms.u)
    assert abs(ratio.value - 1.0) < 3 * ratio.u + 0.003, (ratio.value, ratio.u)
    # the chamber's best power law of these bands (the DUT's input before): its prediction
    rows = [x.row for x in r.readings]
    fc = np.array(THIRD_OCTAVE)
    q = 2 ** (1 / 6)
    y = np.log(10 ** (np.array(NOTCH) / 10) / (fc * (q - 1 / q)))
    slope = float(np.polyfit(np.log(fc), y, 1)[0])
    law = acoustic(rows, scale_factor=V.K1, area=AREA, mass=MASS, natural_freq=F0,
                   damping_ratio=XI, f_lo=fc[0] / q, f_hi=fc[-1] * q, slope=slope, dwell=5.0)
    off = abs(law.parameters["acoustic_ratio_x"].value - 1.0)
    assert off > 10 * ratio.u and off > 0.1, (off, ratio.u)
    # the band prediction itself: 14 % under the power law's for this notch
    b = band_spectrum(NOTCH, F0, XI)[0]
    assert b / band_mu_rms(fc[0] / q, fc[-1] * q, slope, F0, XI) == pytest.approx(0.861, abs=0.01)


def test_a_bad_spectrum_argument_is_refused_before_the_run(tmp_path) -> None:
    """'bands' with 7 levels: a located diagnostic at the level statement of the plan (the
    spectrum check, E368); an unknown shape: at the argument (the estimator's check, E374,
    tests/unit/test_acoustic_spectrum_args.py); no run."""
    from inertest_dsl.check import check_source
    from inertest_dsl.source import SourceText

    rig = V.write_rig(tmp_path)
    for arg, code in (('spectrum: "bands", band_levels: [130 dB_SPL, 130 dB_SPL, 130 dB_SPL, '
                       '130 dB_SPL, 130 dB_SPL, 130 dB_SPL, 130 dB_SPL]', "E368"),
                      ('spectrum: "brown"', "E374")):
        call = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
                f"levels: [140 dB_SPL], reversed_level: 140 dB_SPL, {arg}, dwell: 1 s)")
        res = check_source(SourceText("m.itm", V.method(["head", "horn", "meter"], call)), rig)
        codes = [d.code for d in res.sink.items if d.severity == "error"]
        assert code in codes and res.plan is None, res.sink.render()


def test_band_spectrum_coverage(kit, setup):
    """k = 2 coverage of the rms increase (truth: the realised band lines) and the mean shift
    (truth 0) under the notched bands, DUT f0 700-900 Hz: 20 runs in the suite (no gross
    under-coverage), 200 in make verify (Coverage.check: 95 +- 3 %)."""
    plan, rig, L = setup
    cov = kit.Coverage("vib.accel_acoustic (bands)")
    rng = np.random.default_rng(31)
    for i in range(MC_RUNS):
        k1, f0, seed = V.K1 * (1 + rng.uniform(-0.02, 0.02)), rng.uniform(700, 900), 9000 + i
        t = V.truth(None, k1=k1, K0=rng.uniform(-0.5, 0.5), acoustic_area=AREA,
                    acoustic_mass=MASS, rng_seed=seed, f0=f0, xi=XI)
        est = V.run(plan, rig, t, seed=31000 + i).estimates["cal"]
        z = V.z(est, {"acoustic_rms_increase_x": _truth(L, seed, k1, f0),
                      "acoustic_mean_shift_x": 0.0})
        cov.add(z, {n: est.parameters[n].dof for n in z})
        assert max(z.values()) < 6, (i, z)
    print("per output:", cov.per_parameter())
    if MC_RUNS >= 200:
        cov.check()
    else:
        print(cov.summary())
        assert cov.coverage >= 0.75, cov.summary()


def test_a_named_shape_is_predicted_with_its_exponent(setup) -> None:
    """spectrum: "white": the source plays slope 0 across its band and the prediction takes
    that exponent (the measured-over-predicted ratio 1 within u), where the rig's pink slope
    would predict it 30 % off."""
    from stdlib_procedures.accel_acoustic import acoustic

    _, rig, _ = setup
    call = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
            f"levels: [140 dB_SPL], reversed_level: 140 dB_SPL, scale_factor: {V.K1!r} V/(m/s^2), "
            f"natural_freq: 2000 Hz, damping_ratio: {XI}, spectrum: \"white\", dwell: 2 s, "
            "settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "horn", "meter"], call), rig)
    t = V.truth(None, acoustic_area=AREA, acoustic_mass=MASS, rng_seed=77, f0=2000.0, xi=XI)
    r = V.run(plan, rig, t, seed=6)
    est = r.estimates["cal"]
    ratio = est.parameters["acoustic_ratio_x"]
    assert est.extra["spectrum"] == "white"
    assert abs(ratio.value - 1.0) < 3 * ratio.u + 0.01, (ratio.value, ratio.u)
    pink = acoustic([x.row for x in r.readings], scale_factor=V.K1, area=AREA, mass=MASS,
                    natural_freq=2000.0, damping_ratio=XI, dwell=2.0)
    assert abs(pink.parameters["acoustic_ratio_x"].value - 1.0) > 0.2

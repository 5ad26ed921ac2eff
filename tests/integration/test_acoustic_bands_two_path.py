"""Two-path agreement of ``vib.accel_acoustic`` with a band spectrum (issue 11): the same plan
on the FMU rig and through the drivers on the virtual lab (the horn behind
``generic-acoustic``, the DUT's step means read by a 34465A DMM).

The method plays 8 octave-band levels with the power in the 63 Hz band (the others 40 dB
down); the source's own band (``par_f_lo`` / ``par_f_hi``, what it plays without a spectrum)
is 2 - 8 kHz. A DMM reads means only, so what both paths record is the step means of the DUT:

* the mean shift (truth 0: the acoustic load enters the model linearly) and its u;
* the u of each reading's mean, by batch means: with the source on it carries the 63 Hz band
  through the 20 ms sample aperture (the 20 ms steps of a 50 Hz instrument on both paths, the
  DMM's sample interval); the rig band 2 - 8 kHz would leave nothing of it. Both paths take
  500 samples per reading (50 batches, 49 dof each) and the same realisation of the band lines
  (the DUT's ``rng_seed``), so the batch variances of a reading estimate the same quantity.

Tolerances, from the reported uncertainties: the estimates of the two runs differ by less than
4 combined u; the mean shift is within 4 u of 0 on each path; a batch-means variance u^2 of nu
dof has var(ln u^2) = trigamma(nu / 2), so the 'on' and 'reversed' readings' ln u^2 differ
between paths by less than 4 sqrt(trigamma_a + trigamma_b) and exceed the baseline's by more
than that (the band reached the DUT); the microphone level is the statement's within the
source's stable band of 1 dB (the check's E370 band).
"""

from __future__ import annotations

import math

import pytest
from scipy.special import polygamma

from inertest_dsl.check.acoustic_spectrum import OCTAVE, OVERALL_TOLERANCE, overall_db
from inertest_dsl.reduction import batch_dof
from tests.integration.lab_dynamic import AV20_AREA as AREA, AV20_K1 as K1, AV20_MASS as MASS
from tests.integration.lab_dynamic import SITE_AND_HEAD, horn_and_av20
from tests.integration.lab_support import both_paths

pytestmark = pytest.mark.wallclock

HORN_BAND = 'par_f_lo = "2 kHz"\npar_f_hi = "8 kHz"'  # what it plays without a spectrum
BANDS = [140.0] + [100.0] * 7  # dB SPL per octave band, 63 Hz ... 8 kHz
LEVEL = round(overall_db(BANDS), 3)

RIG = f"""
name = "two-path acoustic bands"
{SITE_AND_HEAD}
{horn_and_av20("50 Hz", horn=HORN_BAND, dut="rng_seed = 4242")}
[roles]
head = "odg5"
horn = "ac1"
meter = "av20.u_mean"
"""

_LEVELS = ", ".join(f"{x:g} dB_SPL" for x in BANDS)
METHOD = f"""method "two-path acoustic band spectrum"
version 1.0.0
purpose "the same band-spectrum plan on both paths"
dut accelerometer {{ model "AV-20" serial required }}
rig {{ head : dividing_head(axes: 1, spindle: horizontal)  horn : acoustic  meter : voltmeter }}
sequence {{
  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, levels: [{LEVEL} dB_SPL],
                           reversed_level: {LEVEL} dB_SPL, scale_factor: {K1!r} V/(m/s^2),
                           area: {AREA!r} m^2, mass: {MASS!r} kg, natural_freq: 2000 Hz,
                           damping_ratio: 0.6, spectrum: "bands", band_levels: [{_LEVELS}],
                           dwell: 10 s, settle: 0.3 s)
}}
teardown {{ horn.off }}
"""


def _rows(r) -> dict[str, dict]:
    """The call's readings by state (one each)."""
    out = {}
    for rd in r.readings:
        state = rd.row.get("state")
        assert state not in out, state
        out[state] = rd.row
    return out


def _ln_u2(row: dict) -> tuple[float, float]:
    """ln u^2 of a reading's mean and its variance trigamma(nu / 2) (nu: batch-means dof)."""
    nu = batch_dof(int(row["n"]))
    assert nu is not None and nu >= 40, row["n"]  # the plan's dwell gives 50 batches
    return math.log(row["u_mean_u"] ** 2), float(polygamma(1, nu / 2))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    r_fmu, r_drv, trace = both_paths(tmp_path_factory.mktemp("bands"), RIG, METHOD, 10.0)
    for r in (r_fmu, r_drv):
        assert not r.estimate_errors, r.estimate_errors
    return r_fmu, r_drv, trace


def test_the_mean_shift_and_the_microphone_agree(runs) -> None:
    r_fmu, r_drv, _ = runs
    a, b = r_fmu.estimates["cal"], r_drv.estimates["cal"]
    ratios = {n: abs(p.value - b.parameters[n].value) / math.hypot(p.u, b.parameters[n].u)
              for n, p in a.parameters.items() if p.u > 0}
    assert "acoustic_mean_shift_x" in ratios and max(ratios.values()) < 4.0, ratios
    for est in (a, b):
        assert est.extra["spectrum"] == "bands"
        shift = est.parameters["acoustic_mean_shift_x"]
        assert abs(shift.value) < 4 * shift.u, (shift.value, shift.u)
        # both predict from their microphone, which holds the bands' overall
        assert est.extra["spl_used"] == "measured"
        assert abs(est.extra["spl_level"] - LEVEL) <= OVERALL_TOLERANCE
        # a DMM reads the mean: no rms on either path, said so
        assert "rms_not_recorded" in est.flags and "acoustic_rms_increase_x" not in est.parameters
    # n0 from each path's level: as far apart as the two levels (20 dB per decade)
    na, nb = (e.parameters["acoustic_equiv_accel"].value for e in (a, b))
    assert abs(20 * math.log10(na / nb)) == pytest.approx(
        abs(a.extra["spl_level"] - b.extra["spl_level"]), abs=1e-9)


def test_the_bands_reach_the_dut_on_both_paths(runs) -> None:
    r_fmu, r_drv, _ = runs
    fmu, drv = _rows(r_fmu), _rows(r_drv)
    for rows in (fmu, drv):
        base, v_base = _ln_u2(rows["baseline"])
        for state in ("on", "reversed"):
            x, v = _ln_u2(rows[state])
            assert x - base > 4 * math.sqrt(v + v_base), (state, rows[state], rows["baseline"])
    for state in ("on", "reversed", "baseline", "recovery"):
        (xa, va), (xb, vb) = _ln_u2(fmu[state]), _ln_u2(drv[state])
        assert abs(xa - xb) < 4 * math.sqrt(va + vb), (state, fmu[state], drv[state])


def test_the_driver_sent_the_bands_before_the_level_and_left_the_source_off(runs) -> None:
    *_, trace = runs
    sent = [t["command"] for t in trace if t["device"] == "ac1" and t["kind"] == "write"]
    k = sent.index("BAND:COUN 8")
    expect = [c for fc, L in zip(OCTAVE, BANDS) for c in (f"BAND:FREQ {OCTAVE.index(fc) + 1},"
                                                          f"{fc:.9g}",
                                                          f"BAND:SPL {OCTAVE.index(fc) + 1},{L:g}")]
    assert sent[k + 1:k + 17] == expect
    assert sent[k + 17:k + 19] == [f"SOUR:SPL {LEVEL:.9g}", "SOUR:INIT"]
    assert sent.count("BAND:COUN 8") == 2  # the 'on' level and the reversed one
    assert sent[-1] == "ABOR"

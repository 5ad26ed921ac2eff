"""The acoustic chamber FMU applies a commanded spectrum; its microphone is a record channel.

A ``level ... spectrum`` statement's bands (or shape) reach the ``acoustic_chamber`` model
through the FMU rig: the microphone's octave bands follow the commanded band levels, the band
handed to the DUT models is the bands' outer edges with their least-squares PSD exponent; every
record carries the control microphone's level (``spl_meas``), which ``vib.accel_acoustic`` uses
instead of the command and against which it rejects readings more than 3 dB off the target.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from rigs.fmu.vibration import spectrum_inputs
from tests.verification import vib_kit as V
from tests.verification.test_dry_run_vibration import compile_plan

OCT_FC = [1000.0 * 2.0 ** k for k in range(-4, 4)]


def rig_with(tmp_path, **ac_params):
    """The vibration dry-run rig, the acoustic source without lag or errors unless given."""
    V.write_rig(tmp_path)
    p = tmp_path / "vib_rig.toml"
    pars = {"par_tau": 0.0, **ac_params}
    text = p.read_text().replace('[devices.ac1.envelope]', "[devices.ac1.parameters]\n" + "\n".join(
        f"{k} = {v!r}" for k, v in pars.items()) + "\n[devices.ac1.envelope]")
    p.write_text(text)
    from inertest_dsl.rigfile import load_rig

    return load_rig(p)


@pytest.fixture(scope="module")
def built():
    from rigs.fmu.build import build_all

    build_all()


def chamber(rig, params):
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth=V.truth(None, noise=False), seed=1)
    exc = fr.exciters["ac1"]
    exc.excite("level", params)
    bands = exc.fmu.getter(*[f"band_spl_{k}" for k in range(1, 9)])()
    band = exc.fmu.getter("f_lo", "f_hi", "slope", "meas_spl")()
    fr.close()
    return np.array(bands, float), band


def test_octave_band_levels_reach_the_microphone_bands(built, tmp_path) -> None:
    rig = rig_with(tmp_path)
    spl = [126.0, 129.0, 132.0, 133.0, 132.0, 130.0, 127.0, 123.0]
    L = 10 * math.log10(sum(10 ** (x / 10) for x in spl))
    bands, (lo, hi, slope, meas) = chamber(rig, {"level": L, "band_fc": OCT_FC, "band_spl": spl})
    assert meas == pytest.approx(L, abs=1e-9)
    assert bands == pytest.approx(spl, abs=1e-9)
    assert (lo, hi) == pytest.approx((62.5 / math.sqrt(2), 8000 * math.sqrt(2)))
    # equal octave levels are a pink spectrum: the fitted exponent is -1 exactly
    flat = [130.0] * 8
    bands, (_, _, slope, _) = chamber(rig, {"level": 130 + 10 * math.log10(8), "band_fc": OCT_FC,
                                            "band_spl": flat})
    assert slope == pytest.approx(-1.0, abs=1e-12) and bands == pytest.approx(flat, abs=1e-9)


def test_a_named_shape_sets_the_exponent_across_the_rig_band(built, tmp_path) -> None:
    rig = rig_with(tmp_path)
    bands, (lo, hi, slope, _) = chamber(rig, {"level": 140.0, "spectrum": "white",
                                              "spectrum_slope": 0.0})
    assert slope == 0.0 and (lo, hi) == (45.0, 10000.0)
    # white: equal level per hertz, so each octave 3 dB above the one below (inside the band)
    assert np.diff(bands[1:-1]) == pytest.approx([10 * math.log10(2)] * 5, abs=1e-9)
    assert spectrum_inputs({"level": 140.0})["cmd_nbands"] == 0.0


ACOUSTIC = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
            f"levels: [140 dB_SPL], reversed_level: 140 dB_SPL, scale_factor: {V.K1!r} V/(m/s^2), "
            "natural_freq: 800 Hz, damping_ratio: 0.3, dwell: 1 s, settle: 0.3 s)")


def test_the_microphone_is_recorded_and_used(built, tmp_path) -> None:
    """A3 microphone error 0.8 dB (inside the stable band): every record with the source on has spl_meas, showing it, and
    the prediction uses the microphone's level; 3 dB off the target, a reading is rejected."""
    rig = rig_with(tmp_path, par_mic_error=0.8)
    plan = compile_plan(V.method(["head", "horn", "meter"], ACOUSTIC), rig)
    t = V.truth(None, acoustic_area=4e-4, acoustic_mass=0.05)
    r = V.run(plan, rig, t, seed=3)
    rows = [x.row for x in r.readings]
    on = [x for x in rows if x["state"] == "on"]
    assert on and all(x["spl_meas"] == pytest.approx(140.8, abs=1e-9) for x in on)
    assert all("spl_meas" not in x for x in rows if x["state"] == "baseline")  # source off
    est = r.estimates["cal"]
    assert est.extra["spl_used"] == "measured" and est.extra["spl_level"] == pytest.approx(140.8)
    assert est.parameters["acoustic_equiv_accel"].value == pytest.approx(
        4e-4 * 2e-5 * 10 ** (140.8 / 20) / 0.05, rel=1e-12)
    from stdlib_procedures.accel_vibration import acoustic

    bad = [{**x, "spl_meas": x["spl_meas"] + 2.5} if x["state"] == "on" else x for x in rows]
    with pytest.raises(ProcedureError, match="more than 3 dB off"):
        acoustic(bad, scale_factor=V.K1, area=4e-4, mass=0.05)
    # two readings at the level, one of them off: that one is rejected, the other kept
    one = [{**x, "spl_meas": x["spl_meas"] + 2.5} if x is on[0] else x for x in rows] + \
        [dict(on[0])]
    est = acoustic(one, scale_factor=V.K1, area=4e-4, mass=0.05)
    assert "spl_out_of_tolerance" in est.flags


def test_the_gyro_rate_table_test_uses_the_microphone(built, tmp_path) -> None:
    """A1 band-level error (one draw per run, seen by the DUT and the microphone alike): the
    source runs a1 off its command; dyn.acoustic_gyro_rate_table takes p^2 from the microphone
    and recovers c0, c1 noise-free, where the commanded level leaves them off by 10^(a1/10)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
    import gyroenv_kit as K
    from inertest_dsl.api import run_method
    from inertest_dsl.rigfile import load_rig
    from rigs.fmu.rig import FmuRig
    from stdlib_procedures.gyro_acoustic import acoustic_gyro_rate_table

    K.write_rig(tmp_path, "acoustic")
    path = next(tmp_path.glob("acoustic_*.toml"))
    path.write_text(path.read_text().replace("par_tau = 0.0", "par_tau = 0.0\npar_band_error = 0.5"))
    rig = load_rig(path)
    call = ("dyn.acoustic_gyro_rate_table(table: rt, horn: horn, fgyro: gyro, record_time: 2 s, "
            "rate_stable: 1 s, spl_stable: 0.5 s)")
    plan = K.plan_for(rig, "acoustic", call)
    t = K.truth(None, noise=False, ac_c0=2e-9, ac_c1=3e-6)
    fr = FmuRig(rig, truth={"fg1": dict(t)}, seed=1)
    try:
        r = run_method(plan, fr, dut={"serial": "FG-1"}, seed=1)
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    rows = [x.row for x in r.readings]
    a1 = {round(x["spl_meas"] - x["spl"], 9) for x in rows if x.get("spl", 0) > 0}
    assert len(a1) == 1 and 0.1 < abs(next(iter(a1))) < 1.0, a1  # this seed's draw
    est = r.estimates["r"]
    assert est.extra["spl_used"] == "measured"
    assert est.parameters["acoustic_c0"].value == pytest.approx(2e-9, rel=1e-8)
    assert est.parameters["acoustic_c1"].value == pytest.approx(3e-6, rel=1e-8)
    cmd = acoustic_gyro_rate_table([{k: v for k, v in x.items() if k != "spl_meas"}
                                    for x in rows], latitude=plan.site["latitude"])
    assert cmd.extra["spl_used"] == "commanded"
    assert cmd.parameters["acoustic_c0"].value == pytest.approx(
        2e-9 * 10 ** (next(iter(a1)) / 10), rel=1e-6)

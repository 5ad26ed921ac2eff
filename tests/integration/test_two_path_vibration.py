"""Two-path agreement of a shaker method and an acoustic method: the same plan on the FMU rig
and through the drivers on the virtual lab (dividing head behind an Acutrol-style controller,
shaker behind ``generic-vcs``, horn behind ``generic-acoustic``, the DUT's step mean read by a
34465A DMM: the acoustic method's mean shift and prediction, no rms on either path).

Tolerance rule (as the centrifuge's, test_driver_centrifuge.py): each estimated parameter of
the two runs (independent noise seeds) differs by less than 4 combined standard
uncertainties, |a - b| < 4 sqrt(u_a^2 + u_b^2), the pooled mean of the squared ratios stays
below 4, and both runs recover the injected truth within 4 u.
"""

from __future__ import annotations

import math

import pytest

from tests.integration.lab_dynamic import AV20_AREA as AREA, AV20_K1 as K1, AV20_MASS as MASS
from tests.integration.lab_dynamic import SITE_AND_HEAD, horn_and_av20
from tests.integration.lab_support import both_paths
from tests.integration.test_driver_acoustic import LAB_SCALE as ACOUSTIC_LAB_SCALE

pytestmark = pytest.mark.wallclock

K2, K3 = 2.0e-6, 1.0e-8
NONLINEAR = f"K2 = {K2!r}\nK3 = {K3!r}"

RIG = f"""
name = "two-path shaker and horn"
{SITE_AND_HEAD}
[devices.shk1]
kind = "shaker"
fmu = "shaker"
spindle = "vertical"
driver = {{ transport = "scpi", dialect = "generic-vcs", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.shk1.envelope]
frequency = ["5 Hz", "3 kHz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "7.5 kg"

{horn_and_av20(dut=NONLINEAR)}
[roles]
head = "odg5"
vib = "shk1"
horn = "ac1"
meter = "av20.u_mean"
"""

HEAD = ('method "two-path {what}"\nversion 1.0.0\npurpose "the same plan on both paths"\n'
        'dut accelerometer {{ model "AV-20" serial required }}\n'
        "rig {{ head : dividing_head(axes: 1, spindle: horizontal)  {role}  meter : voltmeter }}\n"
        "sequence {{\n{call}\n}}\nteardown {{ {off} }}\n")
SHAKER = HEAD.format(what="shaker rectification", role="vib : shaker", off="vib.off", call=(
    "  cal = vib.accel_rectification(vib: vib, head: head, meter: meter, levels: [10 g, 20 g], "
    "static_dwell: 1 s, vib_dwell: 2 s, settle: 0.3 s)"))
ACOUSTIC = HEAD.format(what="acoustic", role="horn : acoustic", off="horn.off", call=(
    f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, levels: [140 dB_SPL], "
    f"reversed_level: 140 dB_SPL, scale_factor: {K1!r} V/(m/s^2), area: {AREA!r} m^2, "
    f"mass: {MASS!r} kg, natural_freq: 2000 Hz, damping_ratio: 0.6, dwell: 2 s, settle: 0.5 s)"))


def two_paths(tmp_path, method: str, time_scale: float = 20.0):
    r_fmu, r_drv, trace = both_paths(tmp_path, RIG, method, time_scale)
    for r in (r_fmu, r_drv):
        assert not r.estimate_errors, r.estimate_errors
    return r_fmu, r_drv, trace


def agree(a, b) -> dict[str, float]:
    ratios = {n: abs(p.value - b.parameters[n].value) / math.hypot(p.u, b.parameters[n].u)
              for n, p in a.parameters.items() if p.u > 0}
    assert ratios and max(ratios.values()) < 4.0, ratios
    assert sum(r * r for r in ratios.values()) / len(ratios) < 4.0, ratios
    return ratios


def test_shaker_rectification_two_paths_agree(tmp_path) -> None:
    r_fmu, r_drv, trace = two_paths(tmp_path, SHAKER)
    a, b = r_fmu.estimates["cal"], r_drv.estimates["cal"]
    agree(a, b)
    for est in (a, b):
        for n, v in (("nonlin_2_x", K2), ("nonlin_3_x", K3)):
            p = est.parameters[n]
            assert abs(p.value - v) < 4 * p.u, (n, p.value, p.u)
    cmds = [t["command"] for t in trace if t["device"] == "shk1"]
    assert cmds and any(t["kind"] == "safe_state" for t in trace if t["device"] == "shk1")


def test_acoustic_two_paths_agree(tmp_path) -> None:
    # the acoustic band costs the lab's DUT model 16 samples per period of its top; the lab
    # must keep up with its clock on a loaded machine (test_driver_acoustic.LAB_SCALE)
    r_fmu, r_drv, trace = two_paths(tmp_path, ACOUSTIC, time_scale=ACOUSTIC_LAB_SCALE)
    a, b = r_fmu.estimates["cal"], r_drv.estimates["cal"]
    agree(a, b)
    # both predict from their microphone: the driver path's read back around each record
    for est in (a, b):
        assert est.extra["spl_used"] == "measured"
        assert est.extra["spl_level"] == pytest.approx(140.0, abs=1.0)
        assert abs(est.parameters["acoustic_mean_shift_x"].value) < \
            4 * est.parameters["acoustic_mean_shift_x"].u
    assert a.parameters["acoustic_equiv_accel"].value == pytest.approx(
        b.parameters["acoustic_equiv_accel"].value, rel=0.12)  # within 1 dB
    # a DMM reads the mean: no rms on either path, said so
    assert all("rms_not_recorded" in e.flags and "acoustic_rms_increase_x" not in e.parameters
               for e in (a, b))
    assert any(t["command"] == "MEAS:SPL?" for t in trace if t["device"] == "ac1")

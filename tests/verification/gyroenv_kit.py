"""Closed-loop helpers of the environmental floated-gyro procedures (centrifuge, magnetic field):
rig files with the FG-1 floated gyro, a method calling one procedure, a dry run with an injected
truth on the FMU rig, and the k = 2 coverage bookkeeping of the Monte-Carlo tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import RigFile, load_rig
from inertest_dsl.source import SourceText

D = np.pi / 180 / 3600  # deg/h in rad/s
GN = 9.80665
G = 9.8107

_SITE = """name = "gyro environment rig"
[site]
latitude = "{lat!r} deg"
gravity = "{g!r} m/s^2"
azimuth = "0 deg"
"""
_GYRO = """
[devices.fg1]
kind = "floated_gyro"
fmu = "floated_gyro"
channels = ["i_tm", "omega_ind", "u_po", "vib_re", "vib_im", "vib_f"]
[devices.fg1.envelope]
sample_rate = "100 Hz"
{extra}
"""
CENTRIFUGE = """
[devices.cf1]
kind = "centrifuge"
fmu = "centrifuge"
[devices.cf1.envelope]
radius = "1.0 m"
rate = "600 rpm"
acceleration = "60 g"
accel = "20 rad/s^2"
[devices.cf1.parameters]
par_rate_noise = {rate_noise!r}
"""
TABLE = """
[devices.tt2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
settle = "0.1 s"
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "100 deg/s"
accel = "500 deg/s^2"
"""
COILS = """
[devices.hc1]
kind = "helmholtz"
fmu = "helmholtz"
[devices.hc1.envelope]
field = "2 mT"
current = "20 A"
[devices.hc1.parameters]
par_coil_constant_1 = 1.0e-4
par_coil_constant_2 = 1.0e-4
par_coil_constant_3 = 1.0e-4
"""
SHAKER_V = """
[devices.shk1]
kind = "shaker"
fmu = "shaker"
spindle = "vertical"
[devices.shk1.envelope]
frequency = ["5 Hz", "3 kHz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "7.5 kg"
[devices.shk1.parameters]
psd_nav = "20 0.002, 80 0.01, 350 0.01, 2000 0.002"
psd_transport = "10 0.01, 40 0.02, 500 0.002"
"""
SLIP = """
[devices.slip1]
kind = "shaker"
fmu = "shaker"
spindle = "horizontal"
axis = [1.0, 0.0, 0.0]
[devices.slip1.envelope]
frequency = ["5 Hz", "2 kHz"]
acceleration = "30 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "12 kg"
"""
HEAD = """
[devices.vfx1]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
settle = "0.1 s"
[devices.vfx1.envelope]
angle = ["-720 deg", "720 deg"]
rate = "30 deg/s"
accel = "60 deg/s^2"
"""
RATE_TABLE = """
[devices.rt1]
kind = "rate_table"
spindle = "vertical"
fmu = "positioner"
settle = "0.1 s"
[devices.rt1.envelope]
angle = ["-1e9 deg", "1e9 deg"]
rate = "500 deg/s"
accel = "200 deg/s^2"
"""
HORN = """
[devices.ac1]
kind = "acoustic"
fmu = "acoustic_chamber"
[devices.ac1.envelope]
level = "160 dB_SPL"
[devices.ac1.parameters]
par_tau = {tau!r}
"""
SUPPLY = """
[devices.ps1]
kind = "power_supply"
fmu = "power_supply"
[devices.ps1.envelope]
voltage = ["0 V", "30 V"]
current = "2 A"
[devices.ps1.parameters]
cmd_V = 27.0
"""
# vib.gyro_random_life (operating or not) takes the DUT's supply
LIFE = (TABLE + SHAKER_V + HEAD + SUPPLY,
        'vib = "shk1"\nhead = "vfx1"\ntable = "tt2"\nsupply = "ps1"\ngyro = "fg1"\n',
        "  vib : shaker\n  head : dividing_head\n  table : table_2axis\n"
        "  supply : power_supply\n  gyro : channel\n")
VIB_SETUPS = {
    "horizontal": (TABLE + SLIP, 'vib = "slip1"\ntable = "tt2"\ngyro = "fg1"\n',
                   "  vib : shaker\n  table : table_2axis\n  gyro : channel\n"),
    "vertical": (TABLE + SHAKER_V, 'vib = "shk1"\ntable = "tt2"\ngyro = "fg1"\n',
                 "  vib : shaker\n  table : table_2axis\n  gyro : channel\n"),
    "life": LIFE, "life_off": LIFE,
    "acoustic": (RATE_TABLE + HORN, 'rt = "rt1"\nhorn = "ac1"\ngyro = "fg1"\n',
                 "  rt : rate_table\n  horn : acoustic\n  gyro : channel\n"),
}

ROLES = {"centrifuge": 'arm = "cf1"\ngyro = "fg1"\n',
         "magnetic": 'table = "tt2"\ncoils = "hc1"\ngyro = "fg1"\n'}
RIG_BLOCK = {"centrifuge": "  arm : centrifuge\n  gyro : channel\n",
             "magnetic": "  table : table_2axis\n  coils : helmholtz\n  gyro : channel\n"}


def write_rig(dir_: Path, which: str, lat: float = 50.45, rate_noise: float = 0.0,
              gyro_envelope: str = "", horn_tau: float = 0.0) -> RigFile:
    body = _SITE.format(lat=lat, g=G)
    if which in VIB_SETUPS:
        body += VIB_SETUPS[which][0].format(tau=horn_tau)
    else:
        body += (CENTRIFUGE.format(rate_noise=rate_noise) if which == "centrifuge"
                 else TABLE + COILS)
    roles = VIB_SETUPS[which][1] if which in VIB_SETUPS else ROLES[which]
    body += _GYRO.format(extra=gyro_envelope) + "[roles]\n" + roles
    p = Path(dir_) / f"{which}_{lat:g}_{rate_noise:g}_{len(gyro_envelope)}.toml"
    p.write_text(body, encoding="utf-8")
    return load_rig(p)


def method(which: str, call: str) -> str:
    block = VIB_SETUPS[which][2] if which in VIB_SETUPS else RIG_BLOCK[which]
    return ('method "gyro environment"\nversion 1.0.0\npurpose "closed loop"\n'
            'dut gyro { model "FG-1" serial required }\n'
            f"rig {{\n{block}}}\nsequence {{\n  r = {call}\n}}\n")


def check(rig: RigFile, which: str, call: str):
    return check_source(SourceText("genv.itm", method(which, call)), rig)


def plan_for(rig: RigFile, which: str, call: str):
    res = check(rig, which, call)
    assert res.plan is not None, res.sink.render()
    return res.plan


def truth(rng: np.random.Generator | None = None, noise: bool = True, **over: float) -> dict:
    """FG-1 (floated_gyro FMU names, SI): nominal, or random around it with ``rng``."""
    nom = dict(w0=0.5 * D, kO=0.1 * D / GN, kI=0.3 * D / GN, kS=-0.2 * D / GN,
               kOS=0.03 * D / GN ** 2, kSS=0.04 * D / GN ** 2, kIO=-0.02 * D / GN ** 2,
               kIS=0.025 * D / GN ** 2, kII=-0.06 * D / GN ** 2)
    if rng is not None:
        nom = {k: v * rng.uniform(0.5, 1.5) * rng.choice([-1.0, 1.0]) for k, v in nom.items()}
    nom.update(H=0.05, k_TM=2e-3, drift_N=5.8e-7 if noise else 0.0,
               i_sigma=2e-6 if noise else 0.0)
    nom.update(over)
    return nom


def dry_run(plan, rig: RigFile, t: Mapping[str, Any], seed: int = 1):
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={"fg1": dict(t)}, seed=seed)
    try:
        r = run_method(plan, fr, dut={"serial": "FG-1"}, keep_raw=False, seed=seed)
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    assert not r.estimate_errors, r.estimate_errors
    return r.estimates["r"]


FLOATED = {"bias": "w0", "g_sens_O": "kO", "g_sens_I": "kI", "g_sens_S": "kS", "g2_OS": "kOS",
           "g2_SS": "kSS", "g2_IO": "kIO", "g2_II": "kII", "g2_IS": "kIS"}


def normalised_errors(est, t: Mapping[str, float], names: Mapping[str, str]) -> dict[str, float]:
    """(estimate - truth) / u per output."""
    out = {}
    for n, k in names.items():
        p = est.parameters[n]
        out[n] = (p.value - float(t.get(k, 0.0))) / p.u
    return out


def coverage(z: Iterable[Mapping[str, float]]) -> float:
    """Fraction of |z| <= 2 over every output of every trial."""
    v = np.array([abs(x) for d in z for x in d.values()])
    return float(np.mean(v <= 2.0))

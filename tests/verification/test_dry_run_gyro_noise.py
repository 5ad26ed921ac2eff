"""noise.gyro_allan closed loop on the single-axis gyros (rate_gyro, optical_gyro FMUs on
noise_terms.h): truth -> FMU -> static record -> Allan fit -> the injected Q, N, B, K, R.

CI records are minutes long: they identify N (and the FOG's Q) and must report the slower
terms consistent with the truth or as upper bounds. INERTEST_NOISE_LONG=1 (``make verify``):
10-h records at 10 Hz identify B and K as well (K to about 40 %).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import optical_kit as ok
from rigs.fmu.rig import FmuRig

LONG = os.environ.get("INERTEST_NOISE_LONG") == "1"
TERMS = ("Q", "N", "B", "K", "R")
DEG_H = ok.DEG_H
FOG = {"eps_S": 1.2e-4, "omega0": 0.05 * DEG_H, "allan_Q": 2e-6, "allan_N": 1.5e-6,
       "allan_B": 0.1 * DEG_H, "allan_B_tau_min": 1.0, "allan_B_tau_max": 3600.0,
       "allan_K": 2e-8, "allan_R": 0.0}
# a rate gyro without dead zone, threshold and play (those would hide the rate noise at rest)
RATE = {"S0": 0.5729578, "u0": 2.5, "d": 0.0, "t_th": 0.0, "h": 0.0, "tau_th": 0.0,
        "allan_N": 5e-5, "allan_B": 5 * DEG_H, "allan_B_tau_min": 1.0,
        "allan_B_tau_max": 3600.0, "allan_K": 8e-7, "sigma_u": 3e-5, "fs": 10.0}


def _consistent(p, truth: float, k: float = 3.0) -> bool:
    if abs(p.value - truth) <= k * p.u:
        return True
    return bool({"not_identifiable", "present", "absent"} & set(p.flags)) and \
        truth <= p.value + k * p.u


def _run(kit, rig, device, truth, call, seed=3):
    plan = kit.compile_plan(ok.method(call), rig)
    r = kit.dry_run(plan, rig, {device: truth}, seed=seed)
    fr = FmuRig(rig, truth={device: dict(truth)}, seed=seed)
    try:
        exp = {t: fr.expected_value("noise.gyro_allan", f"allan_{t}") for t in TERMS}
    finally:
        fr.close()
    return r.estimates["nz"], exp


def _call(scale: float, minutes: float, mc: int) -> str:
    return (f"nz = noise.gyro_allan(gyro: gyro, duration: {minutes:g} min, interval: 100 ms, "
            f"warmup: 1 s, scale_factor: {scale!r}, monte_carlo: {mc})")


def _rate_rig(tmp_path):
    from inertest_dsl.rigfile import load_rig

    p = tmp_path / "rate_noise.toml"
    p.write_text(ok._RIG.replace('kind = "{kind}"\nfmu = "optical_gyro"\nchannels = '
                                 '["omega_out", "counts"]', 'kind = "gyro"\nfmu = "rate_gyro"\n'
                                 'channels = ["u"]').format(lat=ok.LAT_DEG, dev="rg9", kind="gyro",
                                                             fs=10.0), encoding="utf-8")
    return load_rig(p)


@pytest.mark.parametrize("which", ["fog", "rate"])
def test_gyro_allan_recovers_injected_terms(kit, tmp_path, which):
    minutes = 600 if LONG else 20
    if which == "fog":
        rig, dev, truth, scale = ok.write_rig(tmp_path, "fog", fs=10.0), "fog1", FOG, 1.0
    else:
        rig, dev, truth, scale = _rate_rig(tmp_path), "rg9", RATE, RATE["S0"]
    est, exp = _run(kit, rig, dev, truth, _call(scale, minutes, 20 if LONG else 6))
    assert exp["N"] > truth["allan_N"] * (1 - 1e-12)  # the rate gyro's pickoff noise adds to N
    for t in TERMS:
        assert _consistent(est[f"allan_{t}"], exp[t]), (which, t, est[f"allan_{t}"], exp[t])
    # what the record length identifies, and to what relative u (10 h: K to about 40 %)
    identified = {"N": 0.3, "B": 0.3, "K": 0.6} if LONG else {"N": 0.3}
    if which == "fog":
        identified["Q"] = 0.3
    for t, rel in identified.items():
        p = est[f"allan_{t}"]
        assert "dominant" in p.flags and p.u < rel * p.value, (which, t, p)

"""Closed-loop dry runs of the noise procedures: noise.allan and noise.psd on the AK-10
(accel_single_axis) and noise.gyro_allan on the IMU gyro triad (imu_triads), with the five
Allan terms injected through the truth (rigs/fmu/common/noise_terms.h).

method text -> check_source -> Executor on FmuRig -> estimates vs. the injected truth
(``FmuRig.expected_value``). CI records are short (minutes): there the record identifies Q and
N (and B) and must report K and R as not identifiable or consistent with the truth; the long
records (``INERTEST_NOISE_LONG=1``, ``make verify``) identify all five.
"""

from __future__ import annotations

import math
import os
import tomllib

import numpy as np
import pytest

from rigs.fmu.rig import FmuRig
from tests.integration.lab_support import REPO

LONG = os.environ.get("INERTEST_NOISE_LONG") == "1"
AK10 = tomllib.loads((REPO / "rigs/truth/ak10_noise.toml").read_text())
IMU = tomllib.loads((REPO / "rigs/truth/imu_noise.toml").read_text())
TERMS = ("Q", "N", "B", "K", "R")


def _consistent(p, truth: float, k: float = 2.0) -> bool:
    """Within k u of the truth, or reported unidentifiable with the truth below its bound."""
    if abs(p.value - truth) <= k * p.u:
        return True
    # a term that is not identifiable or never dominant is only an upper bound
    return bool({"not_identifiable", "present"} & set(p.flags)) and truth <= p.value + k * p.u


def _run(kit, tmp_path, roles, call, truth, dut, seed=3):
    rig = kit.write_rig(tmp_path, roles)
    plan = kit.compile_plan(kit.method_text(roles, call, dut=dut), rig)
    r = kit.dry_run(plan, rig, truth, seed=seed)
    fr = FmuRig(rig, truth={k: dict(v) for k, v in truth.items()}, seed=seed)
    try:
        return r, lambda proc, name: fr.expected_value(proc, name)
    finally:
        fr.close()


def test_noise_allan_recovers_injected_terms(kit, tmp_path):
    minutes = 600 if LONG else 4
    call = (f"  av = noise.allan(meter: meter, duration: {minutes} min, interval: 10 ms, "
            f"warmup: 1 s, scale_factor: {AK10['k1']!r}, monte_carlo: {40 if LONG else 8})")
    r, expected = _run(kit, tmp_path, ["meter"], call, {"ak10": AK10}, "accelerometer")
    est = r.estimates["av"]
    for t in TERMS:
        p, want = est[f"allan_{t}"], expected("noise.allan", f"allan_{t}")
        assert want == AK10[f"allan_{t}"]
        assert _consistent(p, want), (t, p, want)
    # the short record tells Q and N to a few percent; the long one all five
    for t in (TERMS if LONG else ("Q", "N")):
        p = est[f"allan_{t}"]
        assert "not_identifiable" not in p.flags and p.u < 0.3 * p.value, (t, p)
    assert "monte_carlo" in est["allan_N"].flags


def test_noise_free_ramp_is_exact(kit, tmp_path):
    # a deterministic ramp alone: the Allan variance is R^2 tau^2 / 2 exactly, so the fit is too
    truth = {"ak10": {"k1": 0.1, "K0": 0.3, "allan_R": 3e-6}}
    call = ("  av = noise.allan(meter: meter, duration: 60 s, interval: 10 ms, warmup: 1 s, "
            "scale_factor: 0.1, monte_carlo: 0)")
    r, _ = _run(kit, tmp_path, ["meter"], call, truth, "accelerometer")
    est = r.estimates["av"]
    assert est["allan_R"].value == pytest.approx(3e-6, rel=1e-9)
    for t in ("Q", "N", "B", "K"):
        assert est[f"allan_{t}"].value < 1e-9 * 3e-6 * 60, t


def test_noise_free_record_reports_all_absent(kit, tmp_path):
    truth = {"ak10": {"k1": 0.1, "K0": 0.3}}
    call = ("  av = noise.allan(meter: meter, duration: 20 s, interval: 10 ms, warmup: 1 s, "
            "scale_factor: 0.1, monte_carlo: 0)")
    est = _run(kit, tmp_path, ["meter"], call, truth, "accelerometer")[0].estimates["av"]
    for t in TERMS:  # float rounding of a constant output only
        assert est[f"allan_{t}"].value < 1e-20, (t, est[f"allan_{t}"])


def test_noise_psd_matches_allan(kit, tmp_path):
    truth = {"ak10": {**AK10, "allan_B": 0.0, "allan_K": 0.0, "allan_R": 0.0}}
    call = (f"  ps = noise.psd(meter: meter, duration: 4 min, interval: 10 ms, warmup: 1 s, "
            f"scale_factor: {AK10['k1']!r})")
    est = _run(kit, tmp_path, ["meter"], call, truth, "accelerometer")[0].estimates["ps"]
    N = AK10["allan_N"]
    assert abs(est["psd_allan_N"].value - N) <= 3 * est["psd_allan_N"].u + 0.01 * N
    assert abs(est["allan_psd_ratio_N"].value - 1) <= 3 * est["allan_psd_ratio_N"].u + 0.01
    # two-sided white level N^2 (a one-sided reading would be 2 N^2)
    assert est["psd_white_level"].value == pytest.approx(N**2, rel=0.05)


def test_noise_gyro_allan_on_the_imu_gyros(kit, tmp_path):
    minutes = 600 if LONG else 4
    sf = ", ".join(repr(IMU[f"S_{i}{i}"]) for i in (1, 2, 3))
    call = (f"  gn = noise.gyro_allan(gyro: imu, duration: {minutes} min, interval: 10 ms, "
            f"warmup: 1 s, scale_factors: [{sf}], monte_carlo: {40 if LONG else 8})")
    r, expected = _run(kit, tmp_path, ["imu"], call, {"imu1": IMU}, "imu")
    est = r.estimates["gn"]
    for ax in "xyz":
        for t in TERMS:
            p = est[f"allan_{t}_{ax}"]
            want = expected("noise.gyro_allan", f"allan_{t}_{ax}")
            assert _consistent(p, want), (ax, t, p, want)
        # RLG-like: quantisation Q separated from the angle random walk N
        q, n = est[f"allan_Q_{ax}"], est[f"allan_N_{ax}"]
        assert "dominant" in q.flags and "dominant" in n.flags
        assert q.u < 0.2 * q.value and n.u < 0.2 * n.value
    n_z = math.hypot(IMU["gyro_allan_N"], IMU["gyro_sigma"] / 10.0) / IMU["S_33"]
    assert expected("noise.gyro_allan", "allan_N_z") == pytest.approx(n_z)

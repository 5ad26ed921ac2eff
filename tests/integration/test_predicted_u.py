"""`inertest check` predicts the standard uncertainties that a dry run then reports."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_file
from inertest_dsl.executor import Executor
from inertest_dsl.rigfile import load_rig
from rigs.fmu.rig import FmuRig

REPO = Path(__file__).resolve().parents[2]


def test_predicted_u_matches_the_dry_run():
    rig_path = REPO / "examples/rigs/virtual.toml"
    res = check_file(REPO / "examples/methods/imu_accel_8pos.itm", rig_path)
    (info,) = res.observability.values()
    pred = info["predicted_u"]
    assert set(pred) >= {"bias_x", "scale_factor_z", "cross_coupling_xy"}
    fmu = FmuRig(load_rig(rig_path), seed=5)
    try:
        est = Executor(res.plan, fmu).run().estimates["acc"]
    finally:
        fmu.close()
    for name, u in pred.items():
        ratio = est[name].u / u
        assert 0.7 < ratio < 1.4, (name, ratio)
    # z is vertical in 4 of the 8 positions (plus the closure reading): u(k_33) < u(k_11)
    # (sqrt 2 smaller without the closure, 30-imu noise propagation)
    assert pred["scale_factor_z"] < pred["scale_factor_x"] / 2 ** 0.5


def test_no_noise_prior_no_prediction(tmp_path):
    text = (REPO / "examples/rigs/virtual.toml").read_text()
    text = "\n".join(ln for ln in text.splitlines() if not ln.startswith("noise"))
    text = text.replace("../../rigs/truth", str(REPO / "rigs/truth"))
    p = tmp_path / "rig.toml"
    p.write_text(text)
    res = check_file(REPO / "examples/methods/imu_accel_8pos.itm", p)
    (info,) = res.observability.values()
    assert info["predicted_u"] == {}

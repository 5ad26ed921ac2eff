"""Seeded ``fit_triad`` cases whose full results were frozen before the stacked-solve work.

``python -m tests.unit._lsq_speed_cases`` (run on the commit before the change, f5077d8) wrote
``tests/fixtures/general_lsq_speed_ref.json`` at full precision; ``test_general_lsq_speed.py``
compares today's estimators with it to 1e-12 relative (values, u, dof, covariance, residuals,
observability, diagnostics).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tests.unit._scaling_cases import G, LAT, POS8, POS11, accel_rows, cases as scaling_cases, \
    gyro_rate_rows

REF = Path(__file__).resolve().parents[1] / "fixtures" / "general_lsq_speed_ref.json"
G0 = 9.80665


def _rot(axis: int, th: np.ndarray) -> np.ndarray:
    c, s = np.cos(th), np.sin(th)
    R = np.zeros((th.size, 3, 3))
    i, j = [a for a in range(3) if a != axis]
    R[:, axis, axis] = 1
    R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
    return R


def ferraris_rows(seed: int = 0, n_static: int = 500, n_turn: int = 400, with_u: bool = False):
    """Region means of Ferraris data (6 positions + 3 turns, as bench/estimators.py): accel rows
    (6 positions) and gyro rows (6 positions + 3 turns)."""
    rng = np.random.default_rng(seed)
    Ka = np.diag([1.02, 0.98, 1.01]) + rng.uniform(-0.01, 0.01, (3, 3))
    ba = rng.uniform(-0.2, 0.2, 3)
    Kg = np.diag([0.99, 1.03, 1.0]) + rng.uniform(-0.01, 0.01, (3, 3))
    bg = rng.uniform(-0.02, 0.02, 3)
    Kga = rng.uniform(-1e-3, 1e-3, (3, 3))
    acc, gyr = [], []
    for k in range(3):
        for sg in (1, -1):
            f = np.zeros(3)
            f[k] = sg * G0
            a = ba + Ka @ f + rng.normal(0, 2e-3, (n_static, 3)).mean(axis=0)
            g = bg + Kga @ f + rng.normal(0, 1e-3, (n_static, 3)).mean(axis=0)
            nom = {"f_x": f[0], "f_y": f[1], "f_z": f[2]}
            acc.append({**nom, **{f"accel_{j}": a[i] for i, j in enumerate("xyz")}})
            gyr.append({**nom, "omega_x": 0.0, "omega_y": 0.0, "omega_z": 0.0,
                        **{f"gyro_{j}": g[i] for i, j in enumerate("xyz")}})
    rate = -2 * np.pi / 4.0
    for k in range(3):
        th = rate * (np.arange(n_turn) + 0.5) / 100.0
        up0 = np.array([0, 0, G0]) if k != 2 else np.array([G0, 0, 0])
        f = np.einsum("kji,j->ki", _rot(k, th), up0).mean(axis=0)
        w = np.zeros(3)
        w[k] = rate
        g = bg + Kg @ w + Kga @ f + rng.normal(0, 1e-3, (n_turn, 3)).mean(axis=0)
        gyr.append({"f_x": f[0], "f_y": f[1], "f_z": f[2], "omega_x": w[0], "omega_y": w[1],
                    "omega_z": w[2], **{f"gyro_{j}": g[i] for i, j in enumerate("xyz")}})
    if with_u:
        for r in acc:
            r.update({f"accel_{j}_u": 2e-3 / np.sqrt(n_static) * (1 + 0.1 * i) for i, j in enumerate("xyz")})
        for r in gyr:
            r.update({f"gyro_{j}_u": 1e-3 / np.sqrt(n_static) * (1 + 0.2 * i) for i, j in enumerate("xyz")})
    return acc, gyr


def cases():
    """name -> (estimator id, rows, kwargs): the scaling cases plus Ferraris-style ones."""
    acc, gyr = ferraris_rows()
    accu, gyru = ferraris_rows(1, with_u=True)
    gb = ("bias", "linear", "rate")
    out = {k: v for k, v in scaling_cases().items() if k != "8pos_repeats_120"}
    out.update({
        "ferraris_accel": ("imu.general_lsq", acc, {"gravity": G0}),
        "ferraris_gyro": ("imu.general_lsq", gyr, {"triad": "gyro", "blocks": gb, "gravity": G0}),
        "ferraris_accel_u": ("imu.general_lsq", accu, {"gravity": G0, "gravity_u": 1e-5}),
        "ferraris_gyro_u": ("imu.general_lsq", gyru, {"triad": "gyro", "blocks": gb, "gravity": G0,
                                                      "gravity_u": 1e-5}),
        "ferraris_gyro_fixed": ("imu.general_lsq", gyru,
                                {"triad": "gyro", "blocks": gb, "gravity": G0, "gravity_u": 1e-5,
                                 "fixed": {"g_sens_matrix_xy": (1e-4, 1e-5),
                                           "bias_z": (0.01, 1e-4)}}),
        "ferraris_accel_relative": ("imu.general_lsq", accu + acc,
                                    {"gravity": G0, "weights": "relative"}),
        "8pos_tags_drift_u": ("imu.general_lsq", accel_rows(POS8 + [("A", 0)], 11),
                              {"gravity": G, "drift_term": True, "gravity_u": 1e-6}),
        "11pos_structural_general": ("imu.general_lsq", accel_rows(POS11 * 2, 12, products=True),
                                     {"gravity": G, "blocks": ("bias", "linear", "products"),
                                      "squares": "structural"}),
        "gyro_tags_earth_rate": ("imu.general_lsq", gyro_rate_rows(13, with_u=False),
                                 {"triad": "gyro", "blocks": ("bias", "rate"), "latitude": LAT}),
        "accel_outlier": ("imu.accel_triad_8pos", _outlier(accel_rows(POS8 * 2, 14)), {"gravity": G}),
    })
    return out


def error_cases():
    """name -> (estimator id, rows, kwargs) that must raise: the message is frozen too."""
    acc, gyr = ferraris_rows()
    return {
        "one_mounting": ("imu.accel_triad_8pos", accel_rows([p for p in POS8 if p[0] == "A"], 20),
                         {"gravity": G}),
        "gyro_no_rate_excitation": ("imu.general_lsq", gyr[:6],
                                    {"triad": "gyro", "blocks": ("bias", "linear", "rate")}),
        "accel_squares_full": ("imu.general_lsq", acc, {"squares": "full"}),
        "too_few_for_relative": ("imu.general_lsq", acc[:4], {"weights": "relative"}),
    }


def _outlier(rows):
    rows[3]["accel_y"] += 1e-4
    return rows


def summary(e) -> dict:
    return {"parameters": {k: {"value": p.value, "u": p.u, "dof": p.dof, "flags": list(p.flags),
                               "unit": p.unit} for k, p in e.parameters.items()},
            "cov_names": list(e.cov_names), "covariance": np.asarray(e.covariance).tolist(),
            "residuals": np.asarray(e.residuals).tolist(), "flags": list(e.flags),
            "warnings": list(e.warnings), "procedure": e.procedure,
            "extra": {k: v for k, v in e.extra.items()}}


def _json(x):
    return json.loads(json.dumps(x, default=lambda o: list(o) if isinstance(o, tuple) else (
        o.tolist() if isinstance(o, np.ndarray) else float(o))))


def compute() -> dict:
    from inertest_dsl.estimates import estimator

    from inertest_dsl.errors import ProcedureError

    out = {name: _json(summary(estimator(est).func(rows, **kw)))
           for name, (est, rows, kw) in cases().items()}
    for name, (est, rows, kw) in error_cases().items():
        try:
            estimator(est).func(rows, **kw)
        except ProcedureError as e:
            out["error:" + name] = str(e)
    return out


if __name__ == "__main__":
    REF.write_text(json.dumps(compute()))
    print("wrote", REF, REF.stat().st_size)

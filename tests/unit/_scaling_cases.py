"""Seeded estimator cases whose results were frozen from main before the scaling work.

``python -m tests.unit._scaling_cases`` (run on the commit before the change) rewrote
``tests/fixtures/estimator_scaling_ref.json``; ``test_estimator_scaling.py`` compares today's
estimators with it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tests.synthetic_geometry import EX, EY, EZ, N, U, rodrigues, triad

REF = Path(__file__).resolve().parents[1] / "fixtures" / "estimator_scaling_ref.json"
G = 9.8062
LAT = np.radians(48.1)
OM = 7.2921150e-5
MOUNT = {"A": (triad(EX, EZ, N, U), EX), "B": (triad(EY, EZ, N, U), EY), "C": (triad(EZ, EY, N, U), EZ)}
POS8 = [("A", 0), ("A", 90), ("A", 180), ("A", 270), ("B", 0), ("B", 90), ("B", 180), ("B", 270)]
POS11 = POS8 + [("A", 45), ("B", 45), ("C", 45)]


def _orient(m, deg):
    C0, ax = MOUNT[m]
    return C0 @ rodrigues(ax, np.radians(deg))


def accel_rows(positions, seed, u=1e-6, noise=True, with_u=True, products=False):
    rng = np.random.default_rng(seed)
    B = rng.uniform(-0.05, 0.05, 3)
    K = np.diag([0.1, 0.12, 0.09]) + rng.uniform(-1e-4, 1e-4, (3, 3))
    M = rng.uniform(-2e-5, 2e-5, (3, 3)) if products else np.zeros((3, 3))
    rows = []
    for t, (m, a) in enumerate(positions):
        f = _orient(m, a).T @ np.array([0, 0, G])
        q = np.array([f[0] * f[1], f[1] * f[2], f[2] * f[0]])
        ua = u * rng.uniform(0.5, 2.0, 3)
        Ua = B + K @ f + M @ q + (rng.normal(0, ua) if noise else 0.0)
        r = {"mounting": m, "angle": np.radians(a), "t": 60.0 * t,
             **{f"accel_{j}": Ua[i] for i, j in enumerate("xyz")}}
        if with_u:
            r.update({f"accel_{j}_u": ua[i] for i, j in enumerate("xyz")})
        rows.append(r)
    return rows


def gyro_rate_rows(seed, rates=(-1.0, -0.5, 0.5, 1.0), with_u=True):
    """Rate runs about each body axis up and down (omega columns), Ferraris-style rotations."""
    rng = np.random.default_rng(seed)
    B = rng.uniform(-0.01, 0.01, 3)
    S = np.diag([0.5, 0.6, 0.55]) + rng.uniform(-1e-3, 1e-3, (3, 3))
    rows = []
    for ax in "xyz":
        for sg in (1, -1):
            for w in rates:
                om = np.zeros(3)
                om["xyz".index(ax)] = sg * (w + OM * np.sin(LAT))
                u = 1e-5 * rng.uniform(0.5, 2.0, 3)
                y = B + S @ om + rng.normal(0, u)
                r = {"axis": ("-" if sg < 0 else "") + ax, "rate": w,
                     **{f"omega_{j}": om[i] for i, j in enumerate("xyz")},
                     **{f"gyro_{j}": y[i] for i, j in enumerate("xyz")}}
                if with_u:
                    r.update({f"gyro_{j}_u": u[i] for i, j in enumerate("xyz")})
                rows.append(r)
    return rows


def cases():
    """name -> (estimator id, rows, kwargs)."""
    rep = POS8 * 15
    return {
        "8pos": ("imu.accel_triad_8pos", accel_rows(POS8 + [("A", 0)], 1), {"gravity": G, "gravity_u": 2e-6}),
        "8pos_relative": ("imu.accel_triad_8pos", accel_rows(POS8 * 2, 2, with_u=False), {"gravity": G}),
        "8pos_repeats_120": ("imu.accel_triad_8pos", accel_rows(rep, 3), {"gravity": G}),
        "8pos_drift": ("imu.accel_triad_8pos", accel_rows(POS8 + [("A", 0)], 4),
                       {"gravity": G, "drift_term": True}),
        "11pos": ("imu.pendulous_triad_11pos", accel_rows(POS11 + [("A", 45)], 5, products=True),
                  {"gravity": G, "gravity_u": 1e-6, "squares": "structural"}),
        "general_products": ("imu.general_lsq", accel_rows(POS11 * 2, 6, products=True),
                             {"gravity": G, "blocks": ("bias", "linear", "products")}),
        "general_fixed": ("imu.general_lsq", accel_rows(POS8 * 2, 7),
                          {"gravity": G, "gravity_u": 3e-6,
                           "fixed": {"bias_x": (0.01, 1e-6), "cross_coupling_yz": (2e-5, 1e-7)}}),
        "general_gyro": ("imu.general_lsq", gyro_rate_rows(8),
                         {"triad": "gyro", "blocks": ("bias", "rate"), "latitude": LAT}),
        "general_gyro_relative": ("imu.general_lsq", gyro_rate_rows(9, with_u=False),
                                  {"triad": "gyro", "blocks": ("bias", "rate"), "latitude": LAT}),
        "gyro_rates": ("imu.gyro_triad_rates", gyro_rate_rows(10),
                       {"latitude": LAT, "rate_scale_u": 1e-5}),
    }


def summary(e) -> dict:
    return {"parameters": {k: {"value": p.value, "u": p.u, "dof": p.dof, "flags": list(p.flags)}
                           for k, p in e.parameters.items()},
            "cov_names": list(e.cov_names), "covariance": np.asarray(e.covariance).tolist(),
            "residuals": np.asarray(e.residuals).tolist(), "flags": list(e.flags),
            "warnings": list(e.warnings),
            "repeats": e.extra.get("repeats"),
            "observability": {j: {k: v for k, v in r.items()} for j, r in
                              e.extra.get("observability", {}).items()}}


def compute() -> dict:
    from inertest_dsl.estimates import estimator

    return {name: summary(estimator(est).func(rows, **kw)) for name, (est, rows, kw) in cases().items()}


if __name__ == "__main__":
    REF.write_text(json.dumps(compute(), indent=None, default=lambda o: list(o) if isinstance(o, tuple) else float(o)))
    print("wrote", REF)

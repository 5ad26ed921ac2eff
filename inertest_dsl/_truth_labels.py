"""Interim: which injected FMU value an estimated parameter estimates (moves into the FMU rig)."""

from __future__ import annotations

import re


def truth_value(est, name: str, truth: dict[str, dict]) -> float | None:
    """The injected value a parameter estimates, where the mapping to the model is direct.

    Single-axis accelerometer values are evaluated at the mean DUT temperature of the estimate
    (``extra["T_dut"]``), so results at -40 degC compare with the model at -40 degC.
    """
    proc = est.procedure
    for t in truth.values():
        triad = any(k in t for k in ("K_11", "B_a_1", "S_11", "B_w_1", "accel_sigma"))
        if triad != proc.startswith("imu."):
            continue
        if triad:
            m = re.fullmatch(r"(bias|scale_factor|cross_coupling)_([xyz])([xyz])?", name)
            if not m:
                return None
            kind, i, j = m.group(1), "xyz".index(m.group(2)) + 1, m.group(3)
            accel = not proc.startswith("imu.gyro")
            if kind == "bias":
                return t.get(f"B_a_{i}" if accel else f"B_w_{i}", 0.0)
            jj = i if kind == "scale_factor" else "xyz".index(j) + 1
            return t.get(f"K_{i}{jj}" if accel else f"S_{i}{jj}", 1.0 if i == jj else 0.0)
        k1, K0 = t.get("k1", 0.1), t.get("K0", 0.0)
        a, b = t.get("bias_tempco", 0.0), t.get("scale_factor_tempco_rel", 0.0)
        at_TH = proc.startswith("thermal.")
        dT = 0.0 if at_TH else float(est.extra.get("T_dut", t.get("T_H", 298.15))) - t.get("T_H", 298.15)
        return {"bias_x": k1 * K0 + a * dT, "scale_factor_x": k1 * (1 + b * dT),
                "cross_coupling_xy": k1 * t.get("delta_o", 0.0),
                "cross_coupling_xz": -k1 * t.get("delta_p", 0.0),
                "bias_tempco_x": a, "scale_factor_tempco_rel_x": b,
                "scale_factor_tempco_x": k1 * b}.get(name)
    return None

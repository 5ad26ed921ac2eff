"""Console output of a finished run: estimates beside the injected truth, and the verdicts.

Values are shown in the customary report units of conventions §12, rounded per §11.4.
"""

from __future__ import annotations

import math
import re

from .units import UnitError, unit_info

# SI unit -> report unit (conventions §12 report units)
REPORT_UNITS = {"V/(m/s^2)": "V/g", "m/s^2": "mg", "V/(m/s^2)^2": "V/g^2", "rad": "arcsec",
                "V/(rad/s)": "mV/(deg/s)", "1/K": "ppm/K", "V/K": "mV/K",
                "V/(m/s^2)/K": "V/g/K", "rad/s": "deg/h", "V": "V"}


def report(value: float, u: float, si_unit: str) -> tuple[str, str, str]:
    """(value, u, unit) strings in the customary report unit, rounded per conventions §11.4."""
    unit = REPORT_UNITS.get(si_unit.replace(" ", ""), si_unit)
    try:
        f = unit_info(unit).factor if unit else 1.0
    except UnitError:
        unit, f = si_unit, 1.0
    v, uu = value / f, u / f
    if uu > 0 and math.isfinite(uu):
        digits = max(0, 1 - int(math.floor(math.log10(uu))))
        return f"{v:.{digits}f}", f"{uu:.2g}", unit
    return f"{v:.6g}", f"{uu:.2g}", unit


def _truth_value(est, name: str, truth: dict[str, dict]) -> float | None:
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


def print_summary(result, truth: dict, quiet: bool) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(width=150)
    est_table = Table(title="estimates (k = 2 uncertainties are 2u)")
    for col in ("result", "parameter", "value", "u", "unit", "injected truth", "|Δ|/u"):
        est_table.add_column(col, justify="left" if col in ("result", "parameter") else "right")
    for target, index, est in result.estimate_log:
        label = target if index is None else f"{target}[{_index(index)}]"
        for p in est.parameters.values():
            v, u, unit = report(p.value, p.u, p.unit)
            tv = _truth_value(est, p.name, truth)
            if tv is not None:
                tvs = report(tv, p.u, p.unit)[0]
                dz = f"{abs(p.value - tv) / p.u:.2f}" if p.u > 0 else "-"
            else:
                tvs, dz = "", ""
            est_table.add_row(label, p.name, v, u, unit, tvs, dz)
    if not quiet:
        console.print(est_table)
    if result.verdicts:
        vt = Table(title=f"criteria — overall {result.outcome}")
        for col in ("criterion", "value", "U", "outcome"):
            vt.add_column(col)
        for v in result.verdicts:
            if v.value is None:
                vt.add_row(v.text, "-", "-", v.outcome)
                continue
            unit_si = ""
            for t, i, e in result.estimate_log:
                if t == v.target and v.parameter in e.parameters:
                    unit_si = e.parameters[v.parameter].unit
            val, uu, unit = report(v.value, (v.u or 0.0), unit_si)
            vt.add_row(v.text, f"{val} {unit}", f"{2 * float(uu):.2g}" if uu else "-",
                       v.outcome)
        console.print(vt)


def _index(i) -> str:
    return f"{i - 273.15:g} degC" if isinstance(i, float) and 150 < i < 500 else str(i)

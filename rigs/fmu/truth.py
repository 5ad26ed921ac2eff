"""What the FMU models were given (truth files) and which injected value an estimate estimates.

``load_truth`` reads a truth TOML (FMU parameter names -> values). ``expected_value`` maps an
estimated parameter (``bias_x`` of ``imu.accel_triad_8pos``, ``scale_factor_x`` of
``accel.*``) to the model value it estimates, so a console can show "truth" beside a dry-run
result without knowing any model's parameter names.
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from typing import Any, Mapping

from inertest_dsl.errors import ConfigError
from inertest_dsl.source import decode_utf8, read_bounded

MAX_TRUTH_BYTES = 2**20  # a truth file is a few dozen parameters; more is the wrong file
TRIAD_KEYS = ("K_11", "B_a_1", "S_11", "B_w_1", "accel_sigma")  # an imu_triads truth


def load_truth(path: str | Path, base: Path | None = None) -> dict[str, Any]:
    """Read a truth TOML (FMU parameter names -> values); one-line ConfigError on problems."""
    p = Path(path)
    if not p.is_absolute() and base is not None and not p.exists():
        p = base / p
    try:
        data = tomllib.loads(decode_utf8(read_bounded(p, MAX_TRUTH_BYTES)))
    except OSError as e:  # includes not a regular file, too large, not UTF-8 (InputFileError)
        raise ConfigError(f"{path}: cannot read truth file ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None
    for k, v in data.items():
        if not isinstance(v, (int, float, bool)):
            raise ConfigError(f"{path}: {k}: expected a number, got {v!r}")
    return data


def expected_value(truth: Mapping[str, Mapping[str, Any]], procedure: str, parameter: str,
                   T_dut: float | None = None) -> float | None:
    """The injected value ``parameter`` of ``procedure`` estimates, where the mapping is direct.

    Triad procedures (``imu.*``) read ``B_a_i``/``K_ij`` (accelerometers) or ``B_w_i``/``S_ij``
    (gyros); single-axis accelerometer procedures read ``k1``, ``K0``, the temperature
    coefficients and misalignments, evaluated at ``T_dut`` K (the estimate's mean DUT
    temperature), except ``thermal.*`` results, which are at the reference temperature ``T_H``.
    """
    for t in truth.values():
        if "gyro_type" in t:  # an optical_gyro truth (gyro.optical_*, gyro.rlg_*)
            if procedure.startswith(("gyro.optical", "gyro.rlg")):
                return optical_expected(t, parameter, T_dut)
            continue
        triad = any(k in t for k in TRIAD_KEYS)
        if triad != procedure.startswith("imu."):
            continue
        if triad:
            m = re.fullmatch(r"(bias|scale_factor|cross_coupling)_([xyz])([xyz])?", parameter)
            if not m:
                return None
            kind, i, j = m.group(1), "xyz".index(m.group(2)) + 1, m.group(3)
            accel = not procedure.startswith("imu.gyro")
            if kind == "bias":
                return t.get(f"B_a_{i}" if accel else f"B_w_{i}", 0.0)
            jj = i if kind == "scale_factor" else "xyz".index(j) + 1
            return t.get(f"K_{i}{jj}" if accel else f"S_{i}{jj}", 1.0 if i == jj else 0.0)
        k1, K0 = t.get("k1", 0.1), t.get("K0", 0.0)
        a, b = t.get("bias_tempco", 0.0), t.get("scale_factor_tempco_rel", 0.0)
        T_H = t.get("T_H", 298.15)
        at_TH = procedure.startswith("thermal.") or T_dut is None
        dT = 0.0 if at_TH else float(T_dut) - T_H
        return {"bias_x": k1 * K0 + a * dT, "scale_factor_x": k1 * (1 + b * dT),
                "cross_coupling_xy": k1 * t.get("delta_o", 0.0),
                "cross_coupling_xz": -k1 * t.get("delta_p", 0.0),
                "bias_tempco_x": a, "scale_factor_tempco_rel_x": b,
                "scale_factor_tempco_x": k1 * b}.get(parameter)
    return None


OPTICAL_DEFAULTS = {"eps_S": 0.0, "asym": 0.0, "omega0": 0.0, "bias_tc": 0.0, "sf_tc": 0.0,
                    "T_H": 298.15, "S_area": 0.005625, "L_path": 0.3, "wavelength": 1.55e-6,
                    "L_fibre": 1000.0, "D_coil": 0.1, "Omega_L": 0.0, "rate_range": 0.0}


def optical_h(t: Mapping[str, Any]) -> float:
    """Nominal Sagnac factor of an optical_gyro truth: RLG 4 S / (L lambda) Hz per rad/s, FOG
    2 pi L D / (lambda c) rad per rad/s."""
    v = {**OPTICAL_DEFAULTS, **t}
    if int(v.get("gyro_type", 0)) == 1:
        return 4 * v["S_area"] / (v["L_path"] * v["wavelength"])
    return 2 * math.pi * v["L_fibre"] * v["D_coil"] / (v["wavelength"] * 299792458.0)


def optical_expected(t: Mapping[str, Any], parameter: str, T_dut: float | None) -> float | None:
    """What an optical-gyro estimate estimates of the optical_gyro model at ``T_dut`` K."""
    v = {**OPTICAL_DEFAULTS, **t}
    dT = 0.0 if T_dut is None else float(T_dut) - v["T_H"]
    s = 1 + v["eps_S"] + v["sf_tc"] * dT
    w0 = v["omega0"] + v["bias_tc"] * dT
    a = v["asym"]
    return {"scale_factor": s, "scale_factor_error": s - 1, "bias": w0,
            "scale_factor_pos": s * (1 + a / 2), "scale_factor_neg": s * (1 - a / 2),
            "scale_factor_asymmetry": a, "Omega_L": v["Omega_L"] / s, "band_centre": -w0,
            "h": optical_h(t) * s, "h_ratio": s,
            "input_rate_range": (v["rate_range"] / s) or None}.get(parameter)

"""What the FMU models were given (truth files) and which injected value an estimate estimates.

``load_truth`` reads a truth TOML (FMU parameter names -> values). ``expected_value`` maps an
estimated parameter (``bias_x`` of ``imu.accel_triad_8pos``, ``scale_factor_x`` of
``accel.*``) to the model value it estimates, so a console can show "truth" beside a dry-run
result without knowing any model's parameter names.
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping

from inertest_dsl.truthfile import load_truth  # re-exported: the FMU rig and its tests use it here

from .block_truth import block_expected, is_block_truth

TRIAD_KEYS = ("K_11", "B_a_1", "S_11", "B_w_1", "accel_sigma")  # an imu_triads truth
FLOATED_PROCEDURES = ("gyro.servo_", "gyro.tf_", "gyro.centrifuge", "vib.gyro_aniso_")
#: emc.gyro_magnetic output -> floated_gyro FMU parameter
MAG_NAMES = {"mag_sens_bias_x": "mag_s_O", "mag_sens_bias_y": "mag_s_I",
             "mag_sens_bias_z": "mag_s_S", "mag_sens_bias_quad": "mag_quad"}
#: floated-gyro output name -> floated_gyro FMU parameter
FLOATED_NAMES = {"bias": "w0", "g_sens_O": "kO", "g_sens_I": "kI", "g_sens_S": "kS",
                 "g2_OS": "kOS", "g2_SS": "kSS", "g2_IO": "kIO", "g2_II": "kII",
                 "g2_IS": "kIS"}
G_N = 9.80665
DTG_KEYS = ("dX0", "dZ0", "S_TM_x", "tau_loop")  # a dtg truth


def expected_value(truth: Mapping[str, Mapping[str, Any]], procedure: str, parameter: str,
                   T_dut: float | None = None, gravity: float | None = None) -> float | None:
    """The injected value ``parameter`` of ``procedure`` estimates, where the mapping is direct.

    Triad procedures (``imu.*``) read ``B_a_i``/``K_ij`` (accelerometers) or ``B_w_i``/``S_ij``
    (gyros); single-axis accelerometer procedures read ``k1``, ``K0``, the temperature
    coefficients and misalignments, evaluated at ``T_dut`` K (the estimate's mean DUT
    temperature), except ``thermal.*`` results, which are at the reference temperature ``T_H``.
    Noise procedures (``noise.*``) read the Allan terms (:func:`noise_expected`). A
    ``gyro_block`` truth answers the ``imu.gyro_*`` outputs with its derived block matrices
    (:mod:`rigs.fmu.block_truth`).
    """
    if procedure.startswith("noise."):
        return noise_expected(truth, procedure, parameter)
    if procedure == "emc.gyro_magnetic":
        t = next((t for t in truth.values() if "kSS" in t), None)
        return None if t is None or parameter not in MAG_NAMES else \
            float(t.get(MAG_NAMES[parameter], 0.0))
    if procedure.startswith(FLOATED_PROCEDURES):
        t = next((t for t in truth.values() if "kSS" in t), None)
        return None if t is None else floated_expected(t, parameter, gravity)
    for t in truth.values():
        if is_block_truth(t):  # a gyro_block truth: the block matrices of 20-gyros A.4
            if procedure.startswith("imu.gyro"):
                return block_expected(t, parameter)
            continue
        if "S0" in t:  # a rate_gyro truth
            if procedure.startswith("gyro.rate"):
                return rate_gyro_expected(t, parameter, T_dut, procedure)
            continue
        if "gyro_type" in t:  # an optical_gyro truth (gyro.optical_*, gyro.rlg_*)
            if procedure.startswith(("gyro.optical", "gyro.rlg")):
                return optical_expected(t, parameter, T_dut)
            continue
        if any(k in t for k in DTG_KEYS):
            if not procedure.startswith("gyro.dtg"):
                continue
            m = re.fullmatch(r"bias_([xz])|g_sens_([xz])([xyz])|g2_([xz])_([xyz]{2})", parameter)
            if not m:
                return None
            ch = (m.group(1) or m.group(2) or m.group(4)).upper()
            term = "0" if m.group(1) else (m.group(3) or m.group(5))
            return t.get(f"d{ch}{term}", 0.0)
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
                "scale_factor_tempco_x": k1 * b,
                # centrifuge polynomial and influence sensitivities (model parameters as such)
                "poly_k2_x": k1 * t.get("K2", 0.0), "poly_k3_x": k1 * t.get("K3", 0.0),
                "nonlin_2_x": t.get("K2", 0.0), "nonlin_3_x": t.get("K3", 0.0),
                "supply_sens_bias": t.get("supply_sens_bias", 0.0),
                "supply_sens_sf_rel": t.get("supply_sens_sf_rel", 0.0)}.get(parameter)
    return None


def noise_expected(truth: Mapping[str, Mapping[str, Any]], procedure: str,
                   parameter: str) -> float | None:
    """The injected Allan coefficient ``allan_<Q|N|B|K|R>`` a noise procedure estimates.

    Single-axis accelerometer (unsuffixed names): the model's ``allan_*`` (m/s^2 based).
    Triad channels (``allan_N_z`` ...): ``gyro_allan_*`` (``noise.gyro_allan``) or
    ``accel_allan_*`` (``noise.allan``), output units divided by the diagonal scale factor, so
    rad/s- or m/s^2-based; N includes the per-sample white sigma (``sigma / sqrt(fs)``).
    """
    m = re.fullmatch(r"allan_([QNBKR])(?:_([xyz]))?", parameter)
    if not m:
        return None
    term, axis = m.group(1), m.group(2)
    for t in truth.values():
        triad = any(k in t for k in TRIAD_KEYS)
        if triad != (axis is not None):
            continue
        if not triad:
            value = float(t.get(f"allan_{term}", 0.0))
            if term == "N" and "S0" in t:  # rate gyro: its white pickoff noise, in input units
                fs, sigma = float(t.get("fs", 100.0)), float(t.get("sigma_u", 0.0))
                white = sigma / (abs(float(t["S0"])) * fs**0.5) if fs > 0 else 0.0
                value = (value**2 + white**2) ** 0.5
            return value
        gyro = procedure == "noise.gyro_allan"
        pre, sf = ("gyro", "S") if gyro else ("accel", "K")
        i = "xyz".index(axis) + 1
        scale = float(t.get(f"{sf}_{i}{i}", 1.0))
        value = float(t.get(f"{pre}_allan_{term}", 0.0))
        if term == "N":
            fs = float(t.get("fs", 100.0))
            sigma = float(t.get(f"{pre}_sigma", 0.0))
            value = (value**2 + (sigma**2 / fs if fs > 0 else 0.0)) ** 0.5
        return value / scale


def floated_expected(t: Mapping[str, Any], parameter: str,
                     gravity: float | None = None) -> float | None:
    """A floated-gyro drift coefficient, or the combination ``bias_plus_g2_II_g2`` (at site g)."""
    if parameter in FLOATED_NAMES:
        return float(t.get(FLOATED_NAMES[parameter], 0.0))
    if parameter == "bias_plus_g2_II_g2" and gravity is not None:
        return float(t.get("w0", 0.0)) + float(t.get("kII", 0.0)) * gravity ** 2
    return None


def rate_gyro_expected(t: Mapping[str, Any], parameter: str, T_dut: float | None = None,
                       procedure: str = "gyro.rate_table") -> float | None:
    """The A.1 value a ``gyro.rate_*`` output estimates, at ``T_dut`` K (temperature fits: at
    ``T0``). Characteristic outputs are the model's own coefficients; fitted quantities whose
    value depends on the rate design (line fit of a nonlinear sensor) are not mapped."""
    S0, A, u0 = t.get("S0", 1.0), t.get("A", 0.0), t.get("u0", 0.0)
    kS, k0, T0 = t.get("kappa_S", 0.0), t.get("kappa_0", 0.0), t.get("T0", 298.15)
    dT = 0.0 if T_dut is None or procedure == "gyro.rate_sf_temperature" else float(T_dut) - T0
    S, b = S0 * (1 + kS * dT), u0 + k0 * dT
    return {"bias": b, "scale_factor": S, "bias_in": b / S, "scale_factor_plus": S * (1 + A / 2),
            "scale_factor_minus": S * (1 - A / 2), "scale_factor_asymmetry": A,
            "poly_c0": b, "poly_c1": S, "poly_c2": t.get("c2", 0.0), "poly_c3": t.get("c3", 0.0),
            "poly_c4": t.get("c4", 0.0), "dead_zone": t.get("d", 0.0),
            "threshold": t.get("t_th", 0.0), "dead_zone_plus": t.get("d", 0.0),
            "dead_zone_minus": t.get("d", 0.0), "threshold_plus": t.get("t_th", 0.0),
            "threshold_minus": t.get("t_th", 0.0), "hysteresis": 2 * t.get("h", 0.0),
            "h_play": t.get("h", 0.0), "scale_factor_tempco_rel": kS, "bias_tempco": k0,
            "scale_factor_sd_rel": t.get("sigma_S_run", 0.0),
            "bias_sd": t.get("sigma_u0_run", 0.0)}.get(parameter)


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

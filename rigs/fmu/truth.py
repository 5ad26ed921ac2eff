"""What the FMU models were given (truth files) and which injected value an estimate estimates.

``load_truth`` reads a truth TOML (FMU parameter names -> values). ``expected_value`` maps an
estimated parameter (``bias_x`` of ``imu.accel_triad_8pos``, ``scale_factor_x`` of
``accel.*``) to the model value it estimates, so a console can show "truth" beside a dry-run
result without knowing any model's parameter names.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any, Mapping

from inertest_dsl.errors import ConfigError
from inertest_dsl.source import decode_utf8, read_bounded

MAX_TRUTH_BYTES = 2**20  # a truth file is a few dozen parameters; more is the wrong file
TRIAD_KEYS = ("K_11", "B_a_1", "S_11", "B_w_1", "accel_sigma")  # an imu_triads truth
DTG_KEYS = ("dX0", "dZ0", "S_TM_x", "tau_loop")  # a dtg truth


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
    Noise procedures (``noise.*``) read the Allan terms (:func:`noise_expected`).
    """
    if procedure.startswith("noise."):
        return noise_expected(truth, procedure, parameter)
    for t in truth.values():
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
                "scale_factor_tempco_x": k1 * b}.get(parameter)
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
            return float(t.get(f"allan_{term}", 0.0))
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
    return None

"""Deterministic scenarios of the dtg FMU and the sha256 of its outputs, bit for bit
(``test_dtg_noise_terms.py``; the digests were recorded with the model on the older noise.h
generators, before it moved to noise_terms.h).

Every scenario has the coefficients whose meaning changed (B, K) at zero; white N keeps its
draws, so some scenarios have it on: its stream must be unchanged too. The scenarios vary the
loop lag (first-order, and instantaneous), the step length (the N draw scales with it) and
drive every drift term through time-varying inputs.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from rigs.fmu.slave import FmuInstance

DEG = math.pi / 180
BASE = {"dX0": 2.4e-6, "dXx": 1.1e-7, "dXy": -2.2e-7, "dXz": 3.0e-7, "dXxy": 4.0e-9,
        "dXyz": -3.0e-9, "dXzx": 2.0e-9, "dXxx": 1.5e-9, "dXyy": -1.0e-9, "dXzz": -1.5e-9,
        "dZ0": -1.7e-6, "dZx": -2.5e-7, "dZy": 1.8e-7, "dZz": 0.9e-7, "dZxy": -2.0e-9,
        "dZyz": 3.5e-9, "dZzx": 1.0e-9, "dZxx": -2.0e-9, "dZyy": 1.2e-9, "dZzz": 2.0e-9,
        "S_TM_x": 0.01, "S_TM_z": 0.0102, "rng_seed": 13}
SCENARIOS = {  # name -> (start values, step length s)
    "quiet_lag": ({**BASE, "tau_loop": 0.05}, 0.01),
    "N_lag": ({**BASE, "tau_loop": 0.05, "allan_N": 2e-6}, 0.01),
    "N_instant_coarse": ({**BASE, "tau_loop": 0.0, "allan_N": 5e-6, "rng_seed": 3}, 0.1),
    "N_zero_torquer": ({**BASE, "tau_loop": 0.2, "allan_N": 1e-6, "S_TM_z": 0.0}, 0.02),
}


def _inputs(t: float) -> tuple[float, ...]:
    g = 9.81
    a, b = 0.3 * t, 0.11 * t
    return (g * math.sin(a) * math.cos(b), g * math.cos(a), g * math.sin(a) * math.sin(b),
            2 * DEG * math.sin(1.3 * t) + 7.29e-5, -4e-5, 0.5 * DEG * math.cos(0.7 * t),
            298.15)


def dtg_record(start: dict, h: float, n: int = 1500) -> np.ndarray:
    f = FmuInstance("dtg", start, "dtg")
    try:
        setter = f.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T")
        get = f.getter("rate_x", "rate_z", "i_x", "i_z")
        out = np.empty((n + 1, 4))
        out[0] = get()
        for i in range(n):
            setter(*_inputs(i * h))
            f.do_step(i * h, h)
            out[i + 1] = get()
        return out
    finally:
        f.terminate()


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def all_digests() -> dict[str, str]:
    return {f"dtg:{k}": digest(dtg_record(s, h)) for k, (s, h) in SCENARIOS.items()}


if __name__ == "__main__":
    from rigs.fmu.build import build_fmu

    build_fmu("dtg")
    for k, v in all_digests().items():
        print(f'    "{k}": "{v}",')

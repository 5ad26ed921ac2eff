"""Deterministic scenarios of the rate_gyro and optical_gyro FMUs and the sha256 of their
outputs, bit for bit (``test_gyro_noise_terms.py``; the digests were recorded with the models
on the older noise.h generators, before they moved to noise_terms.h).

Every scenario has all the noise_terms.h coefficients that changed meaning at zero (B, K, R);
white N and the models' own quantisation paths (Q) keep their draws, so some scenarios have
them on: their streams must be unchanged too.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from rigs.fmu.slave import FmuInstance

DEG = math.pi / 180
RATE_BASE = {"S0": 1.1e-2 / DEG, "A": 2e-3, "c2": 1e-4, "c3": -2e-5, "c4": 3e-7, "u0": 0.02,
             "d": 0.01 * DEG, "t_th": 0.03 * DEG, "h": 0.005 * DEG, "kappa_S": 1e-4,
             "kappa_0": 2e-4, "T0": 298.15, "omega_max": 150 * DEG, "delta_y": 1e-3,
             "delta_z": -2e-3, "m_g_x": 1e-5, "m_g_y": -2e-5, "m_g_z": 3e-6, "tau_th": 20.0,
             "sigma_u": 1e-4, "sigma_u0_run": 1e-3, "sigma_S_run": 1e-4, "rng_seed": 7,
             "fs": 100.0}
RATE_SCENARIOS = {
    "voltage_quiet": {**RATE_BASE, "output_kind": 0},
    "voltage_N_Q": {**RATE_BASE, "output_kind": 0, "allan_N": 3e-5, "allan_Q": 2e-6},
    "frequency_N": {**RATE_BASE, "output_kind": 2, "S0": 5.0 / DEG, "allan_N": 1e-5},
}
FOG = {"gyro_type": 0, "eps_S": 1.2e-4, "asym": 3e-5, "nl3": 1e-6, "omega0": 2e-7,
       "bias_tc": 1e-9, "sf_tc": 2e-6, "rate_range": 100 * DEG, "rng_seed": 11}
RLG = {"gyro_type": 1, "wavelength": 6.328e-7, "S_area": 0.005625, "L_path": 0.3, "k_c": 4,
       "psi0": 0.3, "eps_S": 5e-6, "omega0": 1e-5, "Omega_L": 0.05 * DEG, "rng_seed": 5}
OPTICAL_SCENARIOS = {
    "fog_quiet": dict(FOG),
    "fog_N_Q": {**FOG, "allan_N": 1.45e-6, "allan_Q": 1e-6},
    "rlg_lockin_N": {**RLG, "allan_N": 5.8e-7},
    "rlg_dither": {**RLG, "dither": True, "theta_A": 2e-3, "f_d": 400.0, "n_sub": 16},
}


def _rate_inputs(i: int, fs: float) -> tuple[float, ...]:
    t = i / fs
    w = 160 * DEG * math.sin(2 * math.pi * 0.37 * t) + 0.02 * DEG * math.cos(7.1 * t)
    return (w, -2e-3, 1e-3 * math.sin(t), 0.1, 0.2 * math.cos(0.5 * t), 9.81,
            298.15 + 5 * math.sin(0.05 * t), 1, i // 400)


def rate_record(start: dict, n: int = 1200) -> np.ndarray:
    f = FmuInstance("rate_gyro", start, "rg")
    try:
        names = ("omega_b_x", "omega_b_y", "omega_b_z", "f_b_x", "f_b_y", "f_b_z", "T_case",
                 "power_on", "run_index")
        setter = f.setter(*names)
        get = f.getter("u", "T_sensor", "saturated", "omega_in")
        fs = float(start.get("fs", 100.0))
        out = np.empty((n, 4))
        for i in range(n):
            setter(*_rate_inputs(i, fs))
            f.do_step(i / fs, 1 / fs)
            out[i] = get()
        return out
    finally:
        f.terminate()


def optical_record(start: dict, n: int = 1500, fs: float = 100.0) -> np.ndarray:
    f = FmuInstance("optical_gyro", start, "og")
    try:
        setter = f.setter("w_x", "w_y", "w_z", "T")
        get = f.getter("omega_out", "dtheta", "counts", "h_nom")
        out = np.empty((n, 4))
        for i in range(n):
            t = i / fs
            w = 0.04 * DEG + 0.2 * DEG * math.sin(0.9 * t) + (150 * DEG if i > 1300 else 0.0)
            setter(1e-5, -2e-5, w, 298.15 + 0.5 * math.sin(0.1 * t))
            f.do_step(t, 1 / fs)
            out[i] = get()
        return out
    finally:
        f.terminate()


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def all_digests() -> dict[str, str]:
    d = {f"rate_gyro:{k}": digest(rate_record(v)) for k, v in RATE_SCENARIOS.items()}
    d.update({f"optical_gyro:{k}": digest(optical_record(v)) for k, v in OPTICAL_SCENARIOS.items()})
    return d


if __name__ == "__main__":
    from rigs.fmu.build import build_all

    build_all()
    for k, v in all_digests().items():
        print(f'    "{k}": "{v}",')

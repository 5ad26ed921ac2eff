"""Deterministic scenarios of the floated_gyro FMU and the sha256 of their outputs, bit for bit
(``test_floated_noise_terms.py``; the digests were recorded with the model on the older noise.h
generators, before it moved to noise_terms.h).

Every scenario has the drift coefficients that changed meaning at zero (drift_B, drift_K,
drift_R); the white drift noise N, the torquer-current noise and the environmental draws (the
acoustic noise) keep their random streams, so most scenarios have them on: their streams must be
unchanged too. The scenarios cover the three modes, steps of 0 (evaluation only) to 1 s, and
every environmental input (field, acoustic, dwell, log sweep with structural modes, random
vibration, the dose and its passport shifts).
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from rigs.fmu.slave import FmuInstance

BASE = {"w0": 2.4e-6, "kO": 4.9e-8, "kI": 1.5e-7, "kS": -9.9e-8, "kOS": 1.5e-9, "kSS": 2e-9,
        "kIO": -1e-9, "kII": -2e-9, "kIS": 1.3e-9, "H": 0.05, "k_TM": 2e-3, "I_float": 1e-4,
        "f_d": 0.05, "rng_seed": 7}
NOISY = {**BASE, "drift_N": 5.8e-7, "i_sigma": 2e-6, "fs": 100.0}
ENV = {"mag_s_O": 2e-3, "mag_s_I": -1e-3, "mag_s_S": 5e-4, "mag_quad": 0.4, "ac_c0": 1e-9,
       "ac_c1": 2e-6, "ac_sigma": 3e-9, "res_fn_1": 40.0, "res_q_1": 12.0, "res_gI_1": 1e-6,
       "res_gS_1": -4e-7, "res_fn_2": 180.0, "res_q_2": 25.0, "res_gO_2": 6e-7,
       "dmg_dose": 50.0, "dmg_w0": 3e-7, "dmg_kO": 1e-8, "dmg_kI": -2e-8, "dmg_kS": 5e-9}
SCENARIOS = {
    "open_loop_quiet": ({**BASE, "mode": 0}, None),
    "torque_feedback_quiet": ({**BASE, "mode": 1}, None),
    "servo_quiet": ({**BASE, "mode": 2, "c_spring": 0.2}, None),
    "open_loop_N": ({**NOISY, "mode": 0}, None),
    "torque_feedback_N_i": ({**NOISY, "mode": 1}, None),
    "servo_N": ({**NOISY, "mode": 2}, None),
    "tf_field_acoustic": ({**NOISY, **ENV, "mode": 1}, "field_acoustic"),
    "tf_dwell_dose": ({**NOISY, **ENV, "mode": 1}, "dwell"),
    "tf_log_sweep_modes": ({**NOISY, **ENV, "mode": 1}, "sweep"),
    "open_loop_random_vib": ({**NOISY, **ENV, "mode": 0}, "random"),
}
OUTPUTS = ("i_tm", "omega_ind", "beta", "u_po", "omega_float", "vib_re", "vib_im", "vib_dose")


def _env_inputs(kind: str | None, k: int) -> dict[str, float | int]:
    if kind is None:
        return {}
    if kind == "field_acoustic":
        return {"B_b_x": 3e-4 * math.sin(0.1 * k), "B_b_y": -1e-4, "B_b_z": 2e-4,
                "ac_kind": 1, "ac_p": 20.0 + (k % 3)}
    common = {"vib_dir_b_x": 0.3, "vib_dir_b_y": 0.8, "vib_dir_b_z": math.sqrt(1 - 0.73),
              "vib_t0": 0.5}
    if kind == "dwell":
        return {**common, "vib_kind": 1, "vib_freq": 37.0, "vib_amp": 30.0}
    if kind == "sweep":
        return {**common, "vib_kind": 1, "vib_freq": 20.0, "vib_sweep_k": 0.05, "vib_amp": 10.0}
    return {**common, "vib_kind": 2, "vib_amp": 25.0}


def record(start: dict, kind: str | None, n: int = 400) -> np.ndarray:
    fmu = FmuInstance("floated_gyro", start, "fg")
    try:
        get = fmu.getter(*OUTPUTS)
        out = np.empty((n, len(OUTPUTS)))
        t = 0.0
        for k in range(n):
            fmu.set(f_x=9.81 * (k % 7) / 7, f_y=-3.0 + 0.01 * k, f_z=1.5, w_y=1e-5 * (k % 5),
                    i_cmd=1e-4 if start["mode"] == 0 else 0.0, **_env_inputs(kind, k))
            hh = (0.0, 0.01, 0.1, 1.0)[k % 4]
            fmu.do_step(t, hh)
            t += hh
            out[k] = get()
        return out
    finally:
        fmu.terminate()


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def all_digests() -> dict[str, str]:
    return {k: digest(record(start, kind)) for k, (start, kind) in SCENARIOS.items()}


if __name__ == "__main__":
    from rigs.fmu.build import build_fmu

    build_fmu("floated_gyro")
    for k, v in all_digests().items():
        print(f'    "{k}": "{v}",')

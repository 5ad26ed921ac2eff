"""The block of mechanical gyros (textbook eq. 3.120): its matrices from the per-gyro truth.

A ``gyro_block`` truth gives each gyro i (1, 2, 3 = the gyro whose input axis is nearest block
x, y, z) its case axes ``eO_i_c``, ``eI_i_c``, ``eS_i_c`` (components c = 1..3 in block axes),
scale factor ``S_i``, electrical null ``u0_i`` and the drift coefficients ``w0_i``, ``kO_i`` ...
``kIS_i`` (the floated-gyro names). The rows rule turns them into the block model

    U = B_w + M_w w + M_g f + M_2g [f_x f_y, f_y f_z, f_x f_z] + M_g2 [f_x^2, f_y^2, f_z^2]

(note the cross-product order xy, yz, xz): B_w[i] = u0_i + S_i w0_i, M_w[i,:] = S_i e_I^T,
M_g[i,:] = S_i (kO e_O + kI e_I + kS e_S)^T, and with Q = kOS e_O e_S^T + kSS e_S e_S^T +
kIO e_O e_I^T + kII e_I e_I^T + kIS e_I e_S^T, Q_s = (Q + Q^T)/2: M_g2[i,:] = S_i diag(Q),
M_2g[i,:] = S_i [2 Q_s,xy, 2 Q_s,yz, 2 Q_s,xz].

M_w = diag(S) Gamma holds with Gamma's rows the input axes; for small misalignments Delta_ij
(axis i rotated about axis j) it is the reconstructed matrix of :func:`gamma` to first order
(the textbook prints no K matrix for eq. 3.4).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from inertest_dsl.errors import ConfigError

AXES = "xyz"
#: nominal case axes (O, I, S) of gyros 1, 2, 3: I along block x, y, z, right-handed O x I = S
NOMINAL = {1: ("z", "x", "y"), 2: ("x", "y", "z"), 3: ("y", "z", "x")}
COEFS = ("w0", "kO", "kI", "kS", "kOS", "kSS", "kIO", "kII", "kIS")
BLOCK_KEYS = ("eI_1_1", "eI_2_2", "kSS_1", "kI_1", "u0_1")  # a gyro_block truth
AXIS_TOL = 1e-6
#: block-matrix product column -> (a, b) of f_a f_b, in the spec's order [xy, yz, xz]
PRODUCTS = (("xy", 0, 1), ("yz", 1, 2), ("xz", 0, 2))


def is_block_truth(t: Mapping[str, Any]) -> bool:
    return any(k in t for k in BLOCK_KEYS)


def axes(t: Mapping[str, Any], i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e_O, e_I, e_S of gyro ``i`` (defaults: :data:`NOMINAL`)."""
    out = []
    for name, nom in zip(("eO", "eI", "eS"), NOMINAL[i]):
        out.append(np.array([float(t.get(f"{name}_{i}_{c}", 1.0 if AXES[c - 1] == nom else 0.0))
                             for c in (1, 2, 3)]))
    return out[0], out[1], out[2]


def check_block_truth(t: Mapping[str, Any], source: str = "truth") -> None:
    """One-line ConfigError unless each gyro's axes are unit, orthogonal and right-handed."""
    for i in (1, 2, 3):
        eO, eI, eS = axes(t, i)
        for nm, e in (("eO", eO), ("eI", eI), ("eS", eS)):
            if abs(float(e @ e) - 1.0) > AXIS_TOL:
                raise ConfigError(f"{source}: gyro {i}: {nm}_{i}_* = {e.tolist()} is not a unit "
                                  f"vector (|e| = {np.linalg.norm(e):.9g})")
        for (na, a), (nb, b) in ((("eO", eO), ("eI", eI)), (("eI", eI), ("eS", eS)),
                                 (("eO", eO), ("eS", eS))):
            if abs(float(a @ b)) > AXIS_TOL:
                raise ConfigError(f"{source}: gyro {i}: {na}_{i}_* and {nb}_{i}_* are not "
                                  f"perpendicular (dot product {float(a @ b):.3g})")
        if float(np.cross(eO, eI) @ eS) < 0:
            raise ConfigError(f"{source}: gyro {i}: the axes are left-handed: e_O x e_I must "
                              "be e_S (case axes x = O, y = I, z = S)")


def block_matrices(t: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """B_w (3,), M_w, M_g, M_2g (columns xy, yz, xz), M_g2 (columns xx, yy, zz) by the rows rule."""
    B, Mw, Mg, M2g, Mg2 = np.zeros(3), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)), \
        np.zeros((3, 3))
    for i in (1, 2, 3):
        eO, eI, eS = axes(t, i)
        S = float(t.get(f"S_{i}", 1.0))
        k = {c: float(t.get(f"{c}_{i}", 0.0)) for c in COEFS}
        B[i - 1] = float(t.get(f"u0_{i}", 0.0)) + S * k["w0"]
        Mw[i - 1] = S * eI
        Mg[i - 1] = S * (k["kO"] * eO + k["kI"] * eI + k["kS"] * eS)
        Q = (k["kOS"] * np.outer(eO, eS) + k["kSS"] * np.outer(eS, eS)
             + k["kIO"] * np.outer(eO, eI) + k["kII"] * np.outer(eI, eI)
             + k["kIS"] * np.outer(eI, eS))
        Qs = (Q + Q.T) / 2
        Mg2[i - 1] = S * np.diag(Q)
        M2g[i - 1] = S * np.array([2 * Qs[a, b] for _, a, b in PRODUCTS])
    return {"B_w": B, "M_w": Mw, "M_g": Mg, "M_2g": M2g, "M_g2": Mg2}


def as_triad(t: Mapping[str, Any]) -> dict[str, float]:
    """The block matrices as imu_triads gyro parameters (B_w_i, S_ij, Mg_ij, M2g_ij with the
    triad's column order xy, yz, zx, Mg2_ij): the same outputs from the matrix model."""
    m = block_matrices(t)
    out: dict[str, float] = {}
    for i in range(3):
        out[f"B_w_{i + 1}"] = float(m["B_w"][i])
        for c in range(3):
            out[f"S_{i + 1}{c + 1}"] = float(m["M_w"][i, c])
            out[f"Mg_{i + 1}{c + 1}"] = float(m["M_g"][i, c])
            out[f"M2g_{i + 1}{c + 1}"] = float(m["M_2g"][i, c])   # zx = xz: the same product
            out[f"Mg2_{i + 1}{c + 1}"] = float(m["M_g2"][i, c])
    return out


def gamma(delta: Mapping[str, float]) -> np.ndarray:
    """The reconstructed misalignment matrix of A.4 from the six small angles ``delta['xz']``
    ... (Delta_ij: axis i rotated about axis j)."""
    d = {k: float(delta.get(k, 0.0)) for k in ("xy", "xz", "yx", "yz", "zx", "zy")}
    return np.array([[1.0, d["xz"], -d["xy"]],
                     [-d["yz"], 1.0, d["yx"]],
                     [d["zy"], -d["zx"], 1.0]])


def block_expected(t: Mapping[str, Any], parameter: str) -> float | None:
    """The block-matrix element an ``imu.gyro_*`` output estimates (``bias_x``,
    ``scale_factor_y``, ``cross_coupling_xz``, ``g_sens_matrix_xy``, ``g2_matrix_x_zx``,
    ``g2sq_matrix_y_yy``, ``g_drift_per_g_xy``, ``g2_drift_per_g2_x_xy``)."""
    import re

    m = block_matrices(t)
    r = re.fullmatch(r"(bias|scale_factor|cross_coupling|g_sens_matrix|g_drift_per_g)_"
                     r"([xyz])([xyz])?|(g2_matrix|g2sq_matrix|g2_drift_per_g2)_([xyz])_([xyz]{2})",
                     parameter)
    if not r:
        return None
    if r.group(1):
        kind, i = r.group(1), AXES.index(r.group(2))
        c = AXES.index(r.group(3)) if r.group(3) else i
        if kind == "bias":
            return None if r.group(3) else float(m["B_w"][i])
        if kind == "g_sens_matrix":
            return float(m["M_g"][i, c])
        if kind == "g_drift_per_g":
            return float(m["M_g"][i, c] * 9.80665 / m["M_w"][i, i])
        return float(m["M_w"][i, c])
    kind, i, pair = r.group(4), AXES.index(r.group(5)), r.group(6)
    if kind == "g2sq_matrix":
        return float(m["M_g2"][i, AXES.index(pair[0])]) if pair[0] == pair[1] else None
    col = {"xy": 0, "yz": 1, "zx": 2, "xz": 2}.get(pair)
    if col is None:
        return None
    v = float(m["M_2g"][i, col])
    return v * 9.80665**2 / float(m["M_w"][i, i]) if kind == "g2_drift_per_g2" else v

"""The regressor layout of a triad's three channels (vector mode of ``imu.general_lsq``).

Each channel ``j`` is linear in its parameters, ``U_jp = phi_j(p)^T theta_j``, with the regressor
blocks (in this order) bias ``1``, linear ``f_x, f_y, f_z``, products ``f_x f_y, f_y f_z, f_z f_x``,
squares ``f_x^2, f_y^2, f_z^2``, rate ``omega_x, omega_y, omega_z`` (gyro) and drift ``t``.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from ._rows import AXES, G_N, angular_rate, check_rows, col, has, specific_force

BLOCKS = ("bias", "linear", "products", "squares", "rate", "drift")
_PROD = ("xy", "yz", "zx")
_STRUCT_ZERO = {"x": "zz", "y": "xx", "z": "yy"}   # n13 = n21 = n32 = 0 (10-accel §1.5)
_MIS = {  # misalignment name -> (numerator coefficient (row, col), sign, diagonal row)
    "misalignment_xz": (("x", "y"), 1), "misalignment_xy": (("x", "z"), -1),
    "misalignment_yz": (("y", "x"), -1), "misalignment_yx": (("y", "z"), 1),
    "misalignment_zy": (("z", "x"), 1), "misalignment_zx": (("z", "y"), -1),
}


def _kname(j: str, m: str) -> str:
    return f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"


@lru_cache(maxsize=512)
def _layout(j: str, triad: str, blocks: tuple[str, ...], squares: str):
    """Regressor sources ``(R key, column)``, parameter names and g-powers of channel ``j``."""
    src, names, pw = [], [], []
    for blk in BLOCKS:
        if blk not in blocks:
            continue
        if blk == "bias":
            src.append(("1", None)), names.append(f"bias_{j}"), pw.append(0)
        elif blk == "linear":
            for k, m in enumerate(AXES):
                src.append(("f", k)), pw.append(1)
                names.append(_kname(j, m) if triad == "accel" else f"g_sens_matrix_{j}{m}")
        elif blk == "products":
            for k, pr in enumerate(_PROD):
                src.append(("q", k)), pw.append(2)
                names.append(f"cross_product_{j}_{pr}" if triad == "accel" else f"g2_matrix_{j}_{pr}")
        elif blk == "squares" and squares != "none":
            for k, m in enumerate(AXES):
                if squares == "structural" and triad == "accel" and _STRUCT_ZERO[j] == m + m:
                    continue
                src.append(("s", k)), pw.append(2)
                names.append(f"square_{j}_{m}{m}" if triad == "accel" else f"g2sq_matrix_{j}_{m}{m}")
        elif blk == "rate":
            for k, m in enumerate(AXES):
                src.append(("w", k)), names.append(_kname(j, m)), pw.append(0)
        elif blk == "drift":
            src.append(("t", None)), names.append(f"bias_drift_{j}"), pw.append(0)
    return tuple(src), tuple(names), tuple(pw)


def _source(R: Mapping[str, np.ndarray], key: str, k: int | None) -> np.ndarray:
    if key == "1":
        return np.ones(len(R["f"]))
    return R[key] if k is None else R[key][:, k]


def channel_columns(j: str, triad: str, blocks: Sequence[str], squares: str, R: Mapping[str, np.ndarray]):
    """Design columns, parameter names and g-powers of channel ``j``."""
    src, names, pw = _layout(j, triad, tuple(blocks), squares)
    return np.column_stack([_source(R, key, k) for key, k in src]), list(names), list(pw)


def channel_designs(triad: str, blocks: Sequence[str], squares: str, R: Mapping[str, np.ndarray]):
    """:func:`channel_columns` of the three channels, from one matrix of the regressors."""
    lays = [_layout(j, triad, tuple(blocks), squares) for j in AXES]
    keys = list(dict.fromkeys(sk for lay in lays for sk in lay[0]))
    M = np.column_stack([_source(R, key, k) for key, k in keys])
    if all(lay[0] == tuple(keys) for lay in lays):
        return [(M, list(names), list(pw)) for _, names, pw in lays]
    at = {sk: i for i, sk in enumerate(keys)}
    return [(M[:, [at[sk] for sk in src]], list(names), list(pw)) for src, names, pw in lays]


def regressors(rows, proc: str, blocks: Sequence[str], gravity: float, latitude: float | None):
    if {"linear", "products", "squares"} & set(blocks):
        f = specific_force(rows, proc, gravity)
    elif all(r.get("axis") is not None for r in rows):
        # rate-table series: body +m up (or down for '-m'); f is not a regressor here
        f = np.zeros((len(rows), 3))
        for i, r in enumerate(rows):
            s = str(r.get("axis")).strip().lower()
            if s.lstrip("+-") in AXES:
                f[i, AXES.index(s.lstrip("+-"))] = -gravity if s.startswith("-") else gravity
    elif has(rows, "f_x", "f_y", "f_z") or (has(rows, "angle")
                                            and all(r.get("mounting") is not None for r in rows)):
        f = specific_force(rows, proc, gravity)
    else:  # attitude not given and not needed (rate and bias blocks only): no f regressor
        f = np.zeros((len(rows), 3))
    R = {"f": f, "q": np.column_stack([f[:, 0] * f[:, 1], f[:, 1] * f[:, 2], f[:, 2] * f[:, 0]]),
         "s": f**2}
    if "rate" in blocks:
        R["w"] = angular_rate(rows, proc, latitude)
    if "drift" in blocks:
        R["t"] = col(rows, "t", proc)
    return R


def _check_blocks(proc: str, triad: str, blocks: Sequence[str], squares: str) -> None:
    if triad not in ("accel", "gyro"):
        raise ProcedureError(f"{proc}: triad must be 'accel' or 'gyro'; got {triad!r}")
    bad = [b for b in blocks if b not in BLOCKS]
    if bad:
        raise ProcedureError(f"{proc}: unknown block {bad[0]!r} (blocks: {', '.join(BLOCKS)})")
    if triad == "accel" and "rate" in blocks:
        raise ProcedureError(f"{proc}: the rate block belongs to the gyro triad")
    if squares not in ("none", "structural", "full"):
        raise ProcedureError(f"{proc}: squares must be 'none', 'structural' or 'full'; got {squares!r}")


def prepared(rows, proc: str, triad: str, blocks: Sequence[str], squares: str, drift_term: bool,
             gravity: float, latitude: float | None):
    """The blocks (with ``drift`` and ``squares`` added as asked), the checked rows and their
    regressors: what the design and the fit both start from."""
    blocks = tuple(blocks) + (("drift",) if drift_term and "drift" not in blocks else ())
    if squares != "none" and "squares" not in blocks:
        blocks = blocks + ("squares",)
    _check_blocks(proc, triad, blocks, squares)
    rows = check_rows(rows, proc)
    return blocks, rows, regressors(rows, proc, blocks, gravity, latitude)


def triad_design(rows, *, triad: str = "accel", blocks: Sequence[str] = ("bias", "linear"),
                 squares: str = "none", gravity: float = G_N, latitude: float | None = None,
                 drift_term: bool = False, proc: str = "imu.general_lsq", mode: str = "vector",
                 **_: Any):
    """Block-diagonal design of the three channels from the nominal rows, and the names
    (``mode='scalar'``: the 9-column scalar design, one row per observation)."""
    if mode == "scalar":
        from .imu_scalar import scalar_design

        return scalar_design(rows, triad=triad, gravity=gravity, latitude=latitude, proc=proc)
    blocks, rows, R = prepared(rows, proc, triad, blocks, squares, drift_term, gravity, latitude)
    parts = channel_designs(triad, blocks, squares, R)
    n, m = len(rows), sum(p[0].shape[1] for p in parts)
    A = np.zeros((3 * n, m))
    c = 0
    for k, (Aj, _, _) in enumerate(parts):
        A[k * n:(k + 1) * n, c:c + Aj.shape[1]] = Aj
        c += Aj.shape[1]
    return A, [nm for p in parts for nm in p[1]]

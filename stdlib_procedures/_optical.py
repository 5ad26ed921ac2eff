"""Shared pieces of the optical-gyro estimators: the input rate about the IA and the output.

The output of an optical gyro is read as a rate word ``omega_out`` (rad/s: the output angle over
the window divided by its length, i.e. counts / (k_c h_nom T) for an RLG) or as beat ``counts``
per sample. The input rate about the IA is taken from the rows' mean kinematics ``omega_x..z``
(the measured table rate plus the Earth rate) projected on the IA, or else from the tag ``rate``
(table rate) plus the Earth-rate projection of a vertical IA: ``+U sin(lat)`` with the IA up,
``-U sin(lat)`` with the IA down (tag ``ia``).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.reduction import batch_dof

from ._result import Builder, jacobian
from ._rows import OMEGA_E, _num, col, has

AXIS_VECTORS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def ia_vector(ia: str, proc: str) -> np.ndarray:
    """Body unit vector of the IA named ``'x'``, ``'-z'`` ... ."""
    s = str(ia).strip().lower()
    sign = -1.0 if s.startswith("-") else 1.0
    key = s.lstrip("+-")
    if key not in AXIS_VECTORS:
        raise ProcedureError(f"{proc}: ia must be 'x', 'y' or 'z' (optionally signed); got {ia!r}")
    return sign * np.array(AXIS_VECTORS[key])


def ia_sense(row: Mapping[str, Any], proc: str, i: int) -> float:
    """+1 for the IA up (tag ``ia`` absent or 'up'), -1 for 'down'."""
    s = str(row.get("ia", "up")).strip().lower()
    if s not in ("up", "down"):
        raise ProcedureError(f"{proc}: reading {i + 1}: tag 'ia' must be 'up' or 'down'; got {s!r}")
    return 1.0 if s == "up" else -1.0


def earth_term(rows: Sequence[Mapping[str, Any]], proc: str, latitude: float | None) -> np.ndarray:
    """e_I . Omega_E per row for a vertical IA (up or down), rad/s."""
    if latitude is None:
        raise ProcedureError(f"{proc} needs the site latitude (parameter 'latitude', rad) for "
                             "the Earth-rate term")
    return np.array([ia_sense(r, proc, i) * OMEGA_E * np.sin(latitude)
                     for i, r in enumerate(rows)])


def input_rate(rows: Sequence[Mapping[str, Any]], proc: str, latitude: float | None,
               ia: str = "z") -> tuple[np.ndarray, np.ndarray | None]:
    """Mean inertial rate about the IA per row, and the Earth-rate part of it (None when the
    rows carry measured kinematics, whose Earth part is then ``earth_term``'s if known)."""
    if has(rows, "omega_x", "omega_y", "omega_z"):
        w = np.column_stack([col(rows, f"omega_{a}", proc) for a in "xyz"])
        return w @ ia_vector(ia, proc), None
    if not has(rows, "rate"):
        raise ProcedureError(f"{proc}: every reading needs the mean rates omega_x, omega_y, "
                             "omega_z or the tag 'rate' (table rate, rad/s)")
    e = earth_term(rows, proc, latitude)
    sense = np.array([ia_sense(r, proc, i) for i, r in enumerate(rows)])
    return sense * col(rows, "rate", proc) + e, e


def output(rows: Sequence[Mapping[str, Any]], proc: str, channel: str = "omega_out"
           ) -> tuple[np.ndarray, np.ndarray | None]:
    """Channel means and their u (None when absent)."""
    y = col(rows, channel, proc)
    u = None
    if has(rows, channel + "_u"):
        u = col(rows, channel + "_u", proc)
        if np.any(u <= 0):
            raise ProcedureError(f"{proc}: column '{channel}_u' must be positive")
    return y, u


def tag(rows: Sequence[Mapping[str, Any]], key: str, default: float | None = None
        ) -> np.ndarray | None:
    vals = [_num(r.get(key)) for r in rows]
    if any(v is None for v in vals):
        return None if default is None else np.array([default if v is None else v for v in vals])
    return np.array(vals, dtype=float)


def reading_dofs(rows: Sequence[Mapping[str, Any]]) -> np.ndarray | None:
    """Degrees of freedom of each row's batch-means u (from its sample count ``n``), or None
    when a row has no ``n`` (u of unknown origin: taken as exact)."""
    n = tag(rows, "n")
    if n is None:
        return None
    d = [batch_dof(int(k)) for k in n]
    return np.array([np.inf if x is None else float(x) for x in d])


def reading_ws_dof(b: Builder, sl: slice | Sequence[slice], dofs: np.ndarray
                   ) -> dict[str, float | None]:
    """Welch-Satterthwaite dof of every output of ``b`` when the readings in ``b.z[sl]`` (one
    slice, or several slices of the same rows: one per channel) carry independent u of their own
    dof (absolute weights) and the other base values are Type B:
    nu = u_c^4 / sum_i (c_i^2 u_i^2)^2 / nu_i, with the Type B part counted in u_c only."""
    slices = [sl] if isinstance(sl, slice) else list(sl)
    z = np.asarray(b.z, float)
    cov = b.covA + b.covB
    J = jacobian(b.values, z, np.sqrt(np.clip(np.diag(cov), 0, None)))
    out: dict[str, float | None] = {}
    for k, name in enumerate(b.names()):
        uc2 = float(J[k] @ cov @ J[k])
        den = sum(float(np.sum((J[k, s] ** 2 * np.diag(b.covA)[s]) ** 2 / dofs)) for s in slices)
        out[name] = float(uc2**2 / den) if den > 0 and uc2 > 0 else None
    return out

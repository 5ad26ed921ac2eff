"""IMU triads: ``imu.general_lsq`` and the accelerometer-triad schemes.

Vector mode of ``imu.general_lsq``: each channel ``j`` of one triad is linear in its parameters,
``U_jp = phi_j(p)^T theta_j``, with the regressor blocks (in this order) bias ``1``, linear
``f_x, f_y, f_z``, products ``f_x f_y, f_y f_z, f_z f_x``, squares ``f_x^2, f_y^2, f_z^2``, rate
``omega_x, omega_y, omega_z`` (gyro) and drift ``t``. Readings are the columns ``accel_x`` ... /
``gyro_x`` ... with ``<ch>_u``; kinematics from ``f_*`` / ``omega_*`` or the tags ``mounting``
(A/B/C) + ``angle`` (rad). Covariance with absolute weights ``(Phi^T W Phi)^-1``
when the ``_u`` columns exist, else sigma-hat from the residuals. The three channels are solved
together (``_triad_fit.fit_triad``; layout in ``_triad_design``, solve in ``_triad_solve``).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._rows import AXES, G_N, check_rows, col, has
from ._triad_design import (  # noqa: F401 - the names other modules import from here
    _MIS, _PROD, _STRUCT_ZERO, BLOCKS, _kname, channel_columns, channel_designs, regressors,
    triad_design)
from ._triad_fit import REPEAT_GROUP_MAX, fit_triad  # noqa: F401


_ACC_OUT = {**{f"bias_{j}": "V" for j in AXES},
            **{_kname(j, m): "V/(m/s^2)" for j in AXES for m in AXES},
            **{nm: "rad" for nm in _MIS}}
_PROD_OUT = {f"cross_product_{j}_{p}": "V/(m/s^2)^2" for j in AXES for p in _PROD}
_SQ_OUT = {f"square_{j}_{m}{m}": "V/(m/s^2)^2" for j in AXES for m in AXES if _STRUCT_ZERO[j] != m + m}
_COLS = {**{f"accel_{j}": Column(f"channel {j} mean", "channel", True) for j in AXES},
         **{f"accel_{j}_u": Column(f"standard uncertainty of accel_{j}", "channel") for j in AXES},
         "mounting": Column("dividing-head mounting A, B or C, with angle"),
         "angle": Column("head angle (or the f_* columns)", "angle"),
         "f_x": Column("nominal specific force, body x (with f_y, f_z: instead of the tags)",
                       "acceleration"),
         "f_y": Column("... y", "acceleration"), "f_z": Column("... z", "acceleration")}
_PARAMS = {"gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
           "gravity_u": Param("u(g) [m/s^2], default 0", "acceleration"),
           "weights": "'auto' (absolute when <ch>_u given), 'absolute' or 'relative'",
           "unit": "output unit of the channels, default 'V'"}


_DRIFT_OUT = {f"bias_drift_{j}": "V/s" for j in AXES}
_SCALAR_OUT = {**{f"bias_norm_{j}": "1" for j in AXES},
               **{f"scale_factor_error_{j}": "1" for j in AXES},
               **{f"misalignment_diff_{k}": "rad" for k in (1, 2, 3)}}
_GYRO_OUT = {**{f"bias_{j}": "V" for j in AXES},
             **{_kname(j, m): "V/(rad/s)" for j in AXES for m in AXES},
             **{f"g_sens_matrix_{j}{m}": "V/(m/s^2)" for j in AXES for m in AXES},
             **{f"g2_matrix_{j}_{p}": "V/(m/s^2)^2" for j in AXES for p in _PROD},
             **{f"g2sq_matrix_{j}_{m}{m}": "V/(m/s^2)^2" for j in AXES for m in AXES}}


@register_estimator(
    "imu.general_lsq", outputs={**_ACC_OUT, **_PROD_OUT, **_SQ_OUT, **_DRIFT_OUT,
                                **{f"square_{j}_{m}{m}": "V/(m/s^2)^2" for j in AXES for m in AXES},
                                **{k: v for k, v in _GYRO_OUT.items() if k not in _ACC_OUT},
                                **{k: v for k, v in _SCALAR_OUT.items() if k not in _ACC_OUT}},
    columns={
        **{k: Column(c.description, c.dimension) for k, c in _COLS.items()},
        **{f"gyro_{j}": Column(f"gyro channel {j} mean (triad='gyro')", "channel") for j in AXES},
        **{f"gyro_{j}_u": Column(f"standard uncertainty of gyro_{j}", "channel") for j in AXES},
        **{f"omega_{j}": Column(f"mean inertial rate, body {j}", "angular_rate") for j in AXES},
        "t": Column("reading time (drift_term)", "time"),
        "axis": Column("rate-table series axis ('x', '-x' = down, ...)"),
        "rate": Column("table rate (with axis)", "angular_rate")},
    design=triad_design,
    params={**_PARAMS, "triad": "'accel' or 'gyro'", "blocks": "regressor blocks, a list of bias, linear, products, squares, rate, drift",
            "squares": "'none', 'structural' or 'full'", "drift_term": "add the regressor t",
            "latitude": Param("site latitude [rad] (Earth rate, gyro)", "angle"),
            "fixed": "outputs held fixed: name=value±u;name2=... (or --fix NAME=VALUE±U)",
            "mode": "'vector' (per channel, default) or 'scalar' (|f| = g or |w| as reference: "
                    "b, e, delta; linear form)"})
def general_lsq(rows, *, triad: str = "accel", blocks: Sequence[str] | None = None,
                squares: str = "none", gravity: float = G_N, gravity_u: float = 0.0,
                latitude: float | None = None, weights: str = "auto", drift_term: bool = False,
                fixed: Mapping[str, tuple[float, float]] | None = None, unit: str = "V",
                mode: str = "vector") -> Estimate:
    """Any-plan LS calibration of one triad (vector mode, or the scalar mode)."""
    if mode not in ("vector", "scalar"):
        raise ProcedureError(f"imu.general_lsq: mode must be 'vector' or 'scalar'; got {mode!r}")
    if mode == "scalar":
        from .imu_scalar import fit_scalar

        w = "relative" if weights == "relative" else "auto"
        return fit_scalar(rows, "imu.general_lsq", triad=triad, gravity=gravity,
                          gravity_u=gravity_u, latitude=latitude, variant="linear", unit=unit,
                          weights=w).estimate()
    blocks = tuple(blocks) if blocks else (("bias", "linear") if triad == "accel" else ("bias", "rate"))
    b, _ = fit_triad(rows, "imu.general_lsq", triad=triad, blocks=blocks, squares=squares,
                     gravity=gravity, gravity_u=gravity_u, latitude=latitude, weights=weights,
                     drift_term=drift_term, fixed=fixed, unit=unit, lazy_outputs=True)
    return b.estimate()


def _design_8pos(rows, gravity: float = G_N, **_: Any):
    return triad_design(rows, gravity=gravity, proc="imu.accel_triad_8pos")


@register_estimator("imu.accel_triad_8pos", outputs={**_ACC_OUT, **_DRIFT_OUT}, columns=_COLS, design=_design_8pos,
                    params={**_PARAMS, "pendulous": "note the N-term bias when True",
                            "drift_term": "add the regressor t (needs the closure reading)"})
def accel_triad_8pos(rows, *, gravity: float = G_N, gravity_u: float = 0.0, weights: str = "auto",
                     pendulous: bool = False, drift_term: bool = False, unit: str = "V") -> Estimate:
    """B_a and K by LS on [1, f] (= the corrected closed form of eq. 4.10 for the nominal plan)."""
    b, _ = fit_triad(rows, "imu.accel_triad_8pos", triad="accel", blocks=("bias", "linear"),
                     gravity=gravity, gravity_u=gravity_u, weights=weights, drift_term=drift_term,
                     unit=unit, lazy_outputs=True)
    if pendulous:
        b.flag("even_terms_in_bias")
        b.warnings.append("pendulous triad: bias contains g^2 (n_j1 + n_j2 + 2 n_j3)/4")
    return b.estimate()


def _design_11pos(rows, gravity: float = G_N, squares: str = "none", **_: Any):
    return triad_design(rows, gravity=gravity, blocks=("bias", "linear", "products"),
                        squares=squares, proc="imu.pendulous_triad_11pos")


@register_estimator("imu.pendulous_triad_11pos", outputs={**_ACC_OUT, **_PROD_OUT, **_SQ_OUT, **_DRIFT_OUT},
                    columns=_COLS, design=_design_11pos,
                    params={**_PARAMS, "squares": "'none' (textbook) or 'structural'",
                            "drift_term": "add the regressor t"})
def pendulous_triad_11pos(rows, *, gravity: float = G_N, gravity_u: float = 0.0,
                          weights: str = "auto", squares: str = "none", drift_term: bool = False,
                          unit: str = "V") -> Estimate:
    """B_a, K and M (cross products) by LS on [1, f, f_x f_y, f_y f_z, f_z f_x] (+ squares);
    equals the two-step closed form with the corrected eq. 4.15 on the nominal plan."""
    proc = "imu.pendulous_triad_11pos"
    if squares == "full":
        raise ProcedureError(f"{proc}: squares = 'full' is always rank-deficient in a 1 g field "
                             "(f_x^2 + f_y^2 + f_z^2 = g^2); use 'structural'")
    rows = check_rows(rows, proc)
    warns = []
    if has(rows, "angle"):
        for a in col(rows, "angle", proc):
            if abs(np.sin(2 * a)) > 1e-9:
                if abs(np.sin(2 * a)) < 0.1:
                    raise ProcedureError(f"{proc}: tilt angle {np.degrees(a):g} deg makes the scheme "
                                         "singular (|sin 2 delta| < 0.1)")
                if not 30 <= np.degrees(a) % 90 <= 60:
                    warns.append(f"tilt angle {np.degrees(a):g} deg outside 30-60 deg")
    b, info = fit_triad(rows, proc, triad="accel", blocks=("bias", "linear", "products"),
                        squares=squares, gravity=gravity, gravity_u=gravity_u, weights=weights,
                        drift_term=drift_term, unit=unit, lazy_outputs=True)
    b.warnings.extend(warns)
    q = info["R"]["q"]
    seen = (np.abs(q) > 1e-9 * gravity**2).sum(axis=0)
    dof0 = {}
    per = {}
    for k, pr in enumerate(_PROD):
        if seen[k] <= 1:
            for j in AXES:
                dof0[f"cross_product_{j}_{pr}"] = 0.0
                per[f"cross_product_{j}_{pr}"] = ("no_internal_check",)
    if dof0:
        b.warnings.append("cross products seen at one position only: dof = 0 (no internal check); "
                          "consider redundant_tilts")
    return b.estimate(per_flags=per, dof_override=dof0)

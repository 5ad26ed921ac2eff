"""Scalar calibration of a triad: ``imu.accel_scalar`` (|f| = g) and ``imu.gyro_scalar``
(|w| = table rate), and the scalar mode of ``imu.general_lsq``.

Nine parameters: normalised biases b_j, relative scale-factor errors e_j and three misalignment
differences delta_1..3; the common rotation of the triad is not observable (the individual angles
need a vector method). Attitude errors enter at second order. Outputs are functions of the
readings (and g, the rate-scale error, a fixed M_g) through one solve, so the delta method carries
every correlation; non-convergence of the exact form is a flag and a warning (the linear estimate
is then primary), not an error.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, EstimateInput, Param, register_estimator

from . import _scalar as SC
from ._chain import from_estimate
from ._result import Builder
from ._rows import AXES, G_N, angular_rate, check_rows, readings, specific_force

VARIANTS = ("exact", "linear", "attitude_free")
_G = [f"g_sens_matrix_{j}{m}" for j in AXES for m in AXES]


def _outputs(unit_bias: str, unit_sf: str) -> dict[str, str]:
    return {**{f"bias_norm_{j}": "1" for j in AXES}, **{f"bias_{j}": unit_bias for j in AXES},
            **{f"scale_factor_error_{j}": "1" for j in AXES},
            **{f"scale_factor_{j}": unit_sf for j in AXES},
            **{f"misalignment_diff_{k}": "rad" for k in (1, 2, 3)}}


def _kinematics(rows, triad: str, proc: str, gravity: float, latitude: float | None):
    """(directions v, reference magnitudes, vectors): up vectors (accel) or w/|w| (gyro)."""
    vec = specific_force(rows, proc, gravity) if triad == "accel" else \
        angular_rate(rows, proc, latitude)
    mag = np.linalg.norm(vec, axis=1)
    if np.any(mag <= 0):
        raise ProcedureError(f"{proc}: reading {int(np.argmin(mag)) + 1} has a zero "
                             f"{'specific force' if triad == 'accel' else 'rate'}")
    return vec / mag[:, None], mag, vec


def scalar_design(rows, *, triad: str = "accel", gravity: float = G_N,
                  latitude: float | None = None, proc: str = "imu.general_lsq", **_: Any):
    v, _, _ = _kinematics(check_rows(rows, proc), triad, proc, gravity, latitude)
    return SC.gamma(v), list(SC.NAMES)


def _nominal(U: np.ndarray, v: np.ndarray, ref: np.ndarray, given, proc: str) -> np.ndarray:
    if given is not None:
        s = np.broadcast_to(np.asarray(given, float).ravel(), (3,)).astype(float)
        if np.any(s == 0) or not np.all(np.isfinite(s)):
            raise ProcedureError(f"{proc}: scale_factor_nominal must be non-zero and finite")
        return s
    # LS slope of U_j on its input component (a starting nominal only)
    x = v * ref[:, None]
    xc, yc = x - x.mean(axis=0), U - U.mean(axis=0)
    den = np.sum(xc**2, axis=0)
    s = np.sum(xc * yc, axis=0) / np.where(den > 0, den, np.inf)
    if np.any(np.abs(s) < 1e-300):
        raise ProcedureError(f"{proc}: cannot infer the nominal scale factors (a channel sees no "
                             "input): give scale_factor_nominal")
    return s


def fit_scalar(rows, proc: str, *, triad: str, gravity: float = G_N, gravity_u: float = 0.0,
               latitude: float | None = None, rate_scale_u: float = 0.0,
               scale_factor_nominal=None, variant: str = "exact", g_drift: Estimate | None = None,
               unit: str = "V", weights: str = "auto") -> Builder:
    """The scalar solve as Builder outputs (base: readings, reference scale, fixed M_g)."""
    if variant not in VARIANTS:
        raise ProcedureError(f"{proc}: variant must be one of {', '.join(VARIANTS)}; got {variant!r}")
    rows = check_rows(rows, proc)
    pre = "accel_" if triad == "accel" else "gyro_"
    v0, mag0, vec0 = _kinematics(rows, triad, proc, gravity, latitude)
    n = len(rows)
    rep = SC.observability(v0)
    if rep["rank"] < 9:
        raise ProcedureError(f"{proc}: the attitudes do not determine the 9 scalar parameters "
                             f"(rank {rep['rank']} of 9; unobservable: "
                             f"{', '.join(rep['unobservable'])}); {SC.null_space_text(rep)}")
    Y, Us = [], []
    for j in AXES:
        y, u = readings(rows, pre + j, proc)
        Y.append(y), Us.append(u)
    U0 = np.column_stack(Y)
    have_u = all(u is not None for u in Us) and weights != "relative"
    b = Builder(proc)
    fA = specific_force(rows, proc, gravity) if g_drift is not None else None
    Mg0, MgC = (np.zeros(9), np.zeros((9, 9)))
    if g_drift is not None:
        vals, (_, MgC) = from_estimate(g_drift, _G, proc, "input 'g_drift'")
        Mg0 = np.array([vals[k][0] for k in _G])
    ref0 = float(np.mean(mag0))
    nominal: list[np.ndarray] = []

    def model(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        U = z[:3 * n].reshape(3, n).T
        if triad == "accel":
            g = z[3 * n]
            ref = mag0 * g / gravity
            rr = np.ones(n)
            r0 = ref0 * g / gravity
        else:
            ref = mag0 * (1.0 + z[3 * n])
            rr = ref0 / mag0
            r0 = ref0 * (1.0 + z[3 * n])
            if fA is not None:
                U = U - fA @ z[3 * n + 1:3 * n + 10].reshape(3, 3).T
        if not nominal:  # a constant: e_j is relative to it (data-derived once, at z0)
            nominal.append(_nominal(U, v0, ref, scale_factor_nominal, proc))
        S0 = nominal[0]
        return U / (S0[None, :] * ref[:, None]), S0, rr, np.array([r0])

    # weights of the equations from u(U) at the nominal point (var y_p = sum a_j^2 u(a_j)^2)
    if have_u:
        uu = np.column_stack(Us)
        covU = np.diag((uu.T.ravel()) ** 2)
    else:
        covU = np.zeros((3 * n, 3 * n))
    z0 = np.concatenate([U0.T.ravel(), [gravity if triad == "accel" else 0.0], Mg0 if fA is not None else []])
    a0, S00, rr0, _ = model(z0)
    ua = (np.column_stack(Us) / (S00[None, :] * mag0[:, None])) if have_u else np.ones((n, 3)) * 1.0
    w = 1.0 / np.maximum(np.sum(a0**2 * ua**2, axis=1), 1e-300)
    memo: dict = {}
    warm: list = []

    def run(z):
        key = z.tobytes()
        if key not in memo:
            memo.clear()
            a, S0, rr, r0 = model(z)
            fit = SC.solve(a, None if variant == "attitude_free" else v0, rr, w, variant,
                           start=warm[0] if warm else None)
            p = fit.linear if fit.exact is None or not fit.converged else fit.exact
            memo[key] = (np.concatenate([p, p[:3] * S0 * r0[0], S0 * (1 + p[3:6])]), fit)
        return memo[key]

    fit0 = run(z0)[1]
    if fit0.converged and fit0.x is not None:
        warm.append(fit0.x)
    dof = None
    if not have_u:
        if n <= 9:
            raise ProcedureError(f"{proc} needs the reading uncertainty columns '<ch>_u' when "
                                 f"there are no residual degrees of freedom ({n} readings)")
        s2 = float(np.sum(w * fit0.residuals**2) / (n - 9))
        covU = np.diag(np.repeat(s2 * S00**2, n) * np.tile(mag0**2, 3))
        dof = n - 9
    b.add_base(U0.T.ravel(), covU, dof=dof)
    scale_u = gravity_u if triad == "accel" else rate_scale_u
    b.add_base([z0[3 * n]], np.zeros((1, 1)), np.array([[scale_u**2]]))
    if fA is not None:
        b.add_base(Mg0, np.zeros((9, 9)), MgC)
    names = SC.NAMES + [f"bias_{j}" for j in AXES] + [f"scale_factor_{j}" for j in AXES]
    units = _outputs(unit, f"{unit}/(m/s^2)" if triad == "accel" else f"{unit}/(rad/s)")
    for k, nm in enumerate(names):
        b.out(nm, units[nm], lambda z, k=k: run(z)[0][k])
    b.residuals = fit0.residuals
    b.extra.update(variant=variant, iterations=fit0.iterations, converged=fit0.converged,
                   reference=ref0, condition=rep["condition"], rank=rep["rank"],
                   linear={nm: float(x) for nm, x in zip(SC.NAMES, fit0.linear)},
                   scale_factor_nominal=[float(x) for x in S00],
                   note="individual misalignment angles not observable")
    if fit0.exact is not None:
        d = fit0.exact - fit0.linear
        b.extra["linearisation_error"] = {nm: float(x) for nm, x in zip(SC.NAMES, d)}
    if not fit0.converged:
        b.flag("not_converged")
        b.warnings.extend(fit0.notes or ["the exact scalar fit did not converge"])
        b.warnings.append("the linear estimate is reported")
    b.warnings.extend(w_ for w_ in rep["warnings"])
    if triad == "gyro" and np.max(np.abs(fit0.linear[:3])) > 1e-2:
        raise ProcedureError(f"{proc}: normalised bias {np.max(np.abs(fit0.linear[:3])):.3g} "
                             "> 1e-2: the linearisation fails; increase the table rate")
    return b


def _lin_guard(b: Builder, est: Estimate, variant: str) -> Estimate:
    if variant != "exact":
        return est
    lin, d = b.extra["linear"], b.extra.get("linearisation_error", {})
    big = max(abs(x) for x in lin.values()) > 5e-3
    off = [nm for nm, x in d.items() if abs(x) > 0.1 * est.parameters[nm].u]
    if big or off:
        import dataclasses

        return dataclasses.replace(est, flags=tuple(est.flags) + ("linear_estimate_inaccurate",),
                                   warnings=tuple(est.warnings) + (
                                       "the linear estimate differs from the exact one by more "
                                       "than 0.1 u (or a parameter exceeds 5e-3): the exact "
                                       "estimate is primary",))
    return est


_COMMON = {"variant": "'exact' (Gauss-Newton, default), 'linear' or 'attitude_free'",
           "scale_factor_nominal": "nominal scale factor(s) S_j (SI, one or three); default: "
                                   "from the readings",
           "weights": "'auto' (absolute when <ch>_u given) or 'relative'",
           "unit": "output unit of the channels, default 'V'"}


def _cols(triad: str) -> dict:
    pre = "accel_" if triad == "accel" else "gyro_"
    out = {**{f"{pre}{j}": Column(f"channel {j} mean", "channel", True) for j in AXES},
           **{f"{pre}{j}_u": Column(f"standard uncertainty of {pre}{j}", "channel") for j in AXES}}
    if triad == "accel":
        out.update({"mounting": Column("dividing-head mounting A, B or C, with angle"),
                    "angle": Column("head angle (or the f_* columns)", "angle"),
                    **{f"f_{j}": Column(f"specific force, body {j}", "acceleration") for j in AXES}})
    else:
        out.update({f"omega_{j}": Column(f"mean inertial rate, body {j} (Earth rate included)",
                                         "angular_rate", True) for j in AXES})
        out.update({f"f_{j}": Column(f"specific force, body {j} (with g_drift)", "acceleration")
                    for j in AXES})
    return out


@register_estimator(
    "imu.accel_scalar", outputs=_outputs("V", "V/(m/s^2)"), columns=_cols("accel"),
    design=lambda rows, **kw: scalar_design(rows, triad="accel", proc="imu.accel_scalar", **kw),
    params={**_COMMON, "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
            "gravity_u": Param("u(g) [m/s^2]: shifts every e_j, fully correlated", "acceleration")})
def accel_scalar(rows, *, gravity: float = G_N, gravity_u: float = 0.0, variant: str = "exact",
                 scale_factor_nominal: Sequence[float] | float | None = None,
                 weights: str = "auto", unit: str = "V") -> Estimate:
    """Accelerometer triad from |f| = g: b_j, e_j and delta_1..3 (9 parameters, rank 9 needed).

    Linear LS on y = (|a|^2 - 1)/2, then the exact Gauss-Newton form (default primary); the
    common rotation of the triad is not observable.
    """
    b = fit_scalar(rows, "imu.accel_scalar", triad="accel", gravity=gravity,
                   gravity_u=gravity_u, variant=variant, scale_factor_nominal=scale_factor_nominal,
                   weights=weights, unit=unit)
    return _lin_guard(b, b.estimate(), variant)


@register_estimator(
    "imu.gyro_scalar", outputs=_outputs("V", "V/(rad/s)"), columns=_cols("gyro"),
    design=lambda rows, **kw: scalar_design(rows, triad="gyro", proc="imu.gyro_scalar", **kw),
    inputs={"g_drift": EstimateInput("the g-sensitivity M_g to subtract (imu.gyro_g_drift_8pos)",
                                     tuple(_G), required=False,
                                     units={n: "V/(m/s^2)" for n in _G})},
    params={**_COMMON, "latitude": Param("site latitude [rad] (without omega_* columns)", "angle"),
            "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
            "rate_scale_u": "relative standard uncertainty of the table rate scale (shifts e_j)",
            "g_sensitivity": "'negligible' (optical gyros) or 'unknown' (default: warns unless "
                             "g_drift is given)"})
def gyro_scalar(rows, *, g_drift: Estimate | None = None, latitude: float | None = None,
                gravity: float = G_N, rate_scale_u: float = 0.0, variant: str = "exact",
                scale_factor_nominal: Sequence[float] | float | None = None,
                g_sensitivity: str = "unknown", weights: str = "auto", unit: str = "V") -> Estimate:
    """Gyro triad from |w| = table rate (Earth rate included): b_j, e_j and delta_1..3.

    Mixed magnitudes scale the bias regressors by w_ref/w_p; bias_j is at the mean magnitude.
    M_g from ``g_drift`` is subtracted first (its covariance propagated).
    """
    proc = "imu.gyro_scalar"
    if g_sensitivity not in ("negligible", "unknown"):
        raise ProcedureError(f"{proc}: g_sensitivity must be 'negligible' or 'unknown'; got "
                             f"{g_sensitivity!r}")
    b = fit_scalar(rows, proc, triad="gyro", gravity=gravity, latitude=latitude,
                   rate_scale_u=rate_scale_u, variant=variant,
                   scale_factor_nominal=scale_factor_nominal, g_drift=g_drift, weights=weights,
                   unit=unit)
    if g_drift is None and g_sensitivity != "negligible":
        b.flag("g_sensitivity_uncorrected")
        b.warnings.append("g-dependent drift not corrected: give g_drift (imu.gyro_g_drift_8pos) "
                          "or declare g_sensitivity: 'negligible'")
    return _lin_guard(b, b.estimate(), variant)

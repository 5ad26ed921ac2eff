"""Dynamically tuned gyro: ``gyro.dtg_polar`` (20 drift coefficients) and
``gyro.dtg_drift_stability`` (systematic and random drift).

Readings are the indicated rates ``rate_x``, ``rate_z`` (torquer conversion times current) with
``_u``, and the recorded kinematics ``f_*``, ``omega_*`` in case axes (x, z sensitive, y spin).
The drift of channel j is the reading minus the rate about its axis (``omega_j``: Earth rate in
the scheme-II positions, zero in the polar ones). ``gyro.dtg_polar`` fits, per channel, all
positions stacked (the E2 form): ``[1, f_x, f_y, f_z, f_x f_y, f_y f_z, f_z f_x, f_x^2 - f_z^2,
f_y^2]`` with the symmetric-suspension constraint d_jxx = -d_jzz; the specific-force convention
(f = +g up), so the linear terms have the opposite sign of a gravity-vector projection. The
Fourier closed forms of the polar test are here for the cross-check.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, EstimateInput, Param, register_estimator

from ._linfit import LinearFit
from ._optical import reading_dofs, reading_ws_dof, tag
from ._result import Builder
from ._rows import G_N, OMEGA_E, check_rows, col, has, readings, weighting

CH = "xz"
_TERMS = ("x", "y", "z")
_PROD = ("xy", "yz", "zx")


def names(j: str) -> list[str]:
    """The fitted parameters of channel j (g2_j_zz = -g2_j_xx is derived)."""
    return ([f"bias_{j}"] + [f"g_sens_{j}{m}" for m in _TERMS] + [f"g2_{j}_{p}" for p in _PROD]
            + [f"g2_{j}_xx", f"g2_{j}_yy"])


ALL = [n for j in CH for n in names(j) + [f"g2_{j}_zz"]]
_POW = [0, 1, 1, 1, 2, 2, 2, 2, 2]


def _units(n: str) -> str:
    return "rad/s" if n.startswith("bias") else (
        "rad/s/(m/s^2)" if n.startswith("g_sens") else "rad/s/(m/s^2)^2")


def _force(rows, proc: str) -> np.ndarray:
    if not has(rows, "f_x", "f_y", "f_z"):
        raise ProcedureError(f"{proc} needs the specific force columns f_x, f_y, f_z (case axes)")
    return np.column_stack([col(rows, f"f_{a}", proc) for a in "xyz"])


def _rate(rows, j: str, proc: str) -> np.ndarray:
    if has(rows, f"omega_{j}"):
        return col(rows, f"omega_{j}", proc)
    raise ProcedureError(f"{proc} needs the column omega_{j} (rate about the sensitive axis, "
                         "Earth rate included) to subtract it")


def design_rows(f: np.ndarray) -> np.ndarray:
    fx, fy, fz = f.T
    return np.column_stack([np.ones(len(f)), fx, fy, fz, fx * fy, fy * fz, fz * fx,
                            fx**2 - fz**2, fy**2])


def _design(rows, **_: Any):
    f = _force(check_rows(rows, "gyro.dtg_polar"), "gyro.dtg_polar")
    A = design_rows(f)
    n = len(f)
    out = np.zeros((2 * n, 18))
    out[:n, :9], out[n:, 9:] = A, A
    return out, names("x") + names("z")


_COLS = {**{f"rate_{j}": Column(f"indicated rate, channel {j.upper()}", "angular_rate", True)
            for j in CH},
         **{f"rate_{j}_u": Column(f"standard uncertainty of rate_{j}", "angular_rate") for j in CH},
         **{f"f_{a}": Column(f"specific force, case {a}", "acceleration", True) for a in "xyz"},
         **{f"omega_{a}": Column(f"inertial rate, case {a} (Earth rate)", "angular_rate",
                                 a in CH) for a in "xyz"},
         "scheme": Column("position: I-N, I-S, II-down, II-up"),
         "angle": Column("table angle", "angle")}


@register_estimator(
    "gyro.dtg_polar", outputs={n: _units(n) for n in ALL}, columns=_COLS, design=_design,
    params={"gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
            "gravity_u": Param("u(g) [m/s^2], default 0", "acceleration"),
            "weights": "'auto' (absolute when rate_<j>_u given), 'absolute' or 'relative'",
            "tilt_1": Param("measured tilt of H toward case x (eps_1) [rad], default 0", "angle"),
            "tilt_2": Param("measured tilt of H toward case z (eps_2) [rad], default 0", "angle"),
            "drift_budget": Param("drift budget [rad/s]: a tilt leaking more Earth rate is "
                                  "flagged (eps_max = budget / U); default none",
                                  "angular_rate")})
def dtg_polar(rows, *, gravity: float = G_N, gravity_u: float = 0.0,
              weights: str = "auto", tilt_1: float = 0.0, tilt_2: float = 0.0,
              drift_budget: float | None = None) -> Estimate:
    """The 20 drift coefficients of a DTG (10 per channel) from the polar test and scheme II.

    Per channel one LS over all positions (drift = reading - rate about the axis) on the ten
    terms with d_jxx = -d_jzz; the polar positions alone confound d_j0 with d_jyy, scheme II
    separates them.
    """
    proc = "gyro.dtg_polar"
    rows = check_rows(rows, proc, min_rows=10)
    f = _force(rows, proc)
    A = design_rows(f)
    b = Builder(proc)
    fits, ys = [], []
    nu = reading_dofs(rows)
    # equal dwells of one white-noise channel: pool their batch-means variances (weights from
    # 9-dof u's favour the readings whose u came out low, and the LS covariance then
    # under-states u: 91.9 % k=2 coverage over 200 trials)
    pool = nu is not None and len(set(tag(rows, "n").tolist())) == 1
    for j in CH:
        U, u = readings(rows, f"rate_{j}", proc)
        y = U - _rate(rows, j, proc)
        if pool and u is not None:
            u = np.full_like(u, np.sqrt(np.mean(u**2)))
        w, absolute = weighting(u, len(y), 9, proc, weights, policy="absolute")
        fits.append(LinearFit(proc, A, y, names(j), w, absolute, powers=_POW, g0=gravity))
        ys.append(y)
    sl = [b.add_base(y, fit.cov_y, dof=fit.dof) for fit, y in zip(fits, ys)]
    gi = b.add_base([gravity], np.zeros((1, 1)), np.array([[gravity_u**2]])).start
    for j, fit, s in zip(CH, fits, sl):
        for k, n in enumerate(names(j)):
            b.out(n, _units(n), lambda z, fit=fit, s=s, k=k: fit.coef(z[s], z[gi])[k])
        b.out(f"g2_{j}_zz", _units("g2"), lambda z, fit=fit, s=s: -fit.coef(z[s], z[gi])[7])
        b.warnings.extend(f"channel {j}: {m}" for m in fit.res.warnings)
    b.residuals = np.column_stack([fit.res.residuals for fit in fits])
    b.extra["sigma_hat"] = {j: fit.sigma_out for j, fit in zip(CH, fits)}
    ii = [i for i, r in enumerate(rows) if str(r.get("scheme", "")).startswith("II")]
    if len(ii) == 2:  # scheme-II cross-check of the linear term along the spin-normal z
        up = max(ii, key=lambda i: f[i, 2])
        dn = min(ii, key=lambda i: f[i, 2])
        b.extra["g_sens_z_scheme_II"] = {j: float((y[up] - y[dn]) / (f[up, 2] - f[dn, 2]))
                                         for j, y in zip(CH, ys)}
    tilt_guard(b, tilt_1, tilt_2, drift_budget)
    if nu is not None and fits[0].dof is None:
        # absolute weights: the batch-means dof of the dwells (9 for short ones), pooled
        nu_eff = np.full(len(nu), float(np.sum(nu))) if pool else nu
        return b.estimate(dof_override={k: v for k, v in reading_ws_dof(b, sl, nu_eff).items()
                                        if v is not None})
    return b.estimate()


def tilt_leakage(tilt_1: float, tilt_2: float) -> dict[str, float]:
    """Earth rate leaked into the channels by tilts eps_1, eps_2 of H relative to the base axes
    (H polar): d_omega_x = U sin eps_1, d_omega_z = -U cos eps_1 sin eps_2."""
    return {"x": OMEGA_E * float(np.sin(tilt_1)),
            "z": -OMEGA_E * float(np.cos(tilt_1) * np.sin(tilt_2))}


def tilt_guard(b: Builder, tilt_1: float, tilt_2: float, budget: float | None) -> None:
    """The equipment-tilt guard: the predicted leakage in the record, a flag and a warning when
    it exceeds the drift budget (the measured tilt is beyond eps_max = budget / U)."""
    leak = tilt_leakage(tilt_1, tilt_2)
    b.extra["tilt_leakage"] = {**leak, "tilt_1": float(tilt_1), "tilt_2": float(tilt_2),
                               "tilt_max": None if budget is None else float(budget) / OMEGA_E}
    if budget is None:
        return
    if budget <= 0:
        raise ProcedureError(f"gyro.dtg_polar: drift_budget must be positive; got {budget:g}")
    over = [j for j in CH if abs(leak[j]) > budget]
    if over:
        b.flag("tilt_exceeds_budget")
        b.warnings.append(
            "equipment tilt leaks Earth rate beyond the drift budget into channel(s) "
            f"{', '.join(j.upper() for j in over)} ("
            + ", ".join(f"{abs(leak[j]):.3g} rad/s" for j in over)
            + f" > {budget:.3g} rad/s; tilt limit {budget / OMEGA_E:.3g} rad): re-level the "
            "fixture before trusting the drift coefficients")


def fourier(alpha: np.ndarray, y: np.ndarray) -> np.ndarray:
    """C0..C4 of y = C0 + C1 sin a + C2 cos a + C3 sin 2a + C4 cos 2a (LS)."""
    A = np.column_stack([np.ones_like(alpha), np.sin(alpha), np.cos(alpha), np.sin(2 * alpha),
                         np.cos(2 * alpha)])
    return np.linalg.lstsq(A, y, rcond=None)[0]


def polar_closed_form(CN: np.ndarray, CS: np.ndarray, up: float, down: float, gravity: float,
                      latitude: float) -> dict[str, float]:
    """Closed forms of the polar test for one channel (this module's sign convention, channel-generic names
    with j = the channel): C tables of I-N and I-S, the scheme-II drifts (Oz up / down)."""
    g, s, c = gravity, np.sin(latitude), np.cos(latitude)
    d = {"y": (CN[0] - CS[0]) / (2 * g * s), "x": (CS[1] - CN[1]) / (2 * g * c),
         "xy": -(CN[1] + CS[1]) / (g**2 * np.sin(2 * latitude)),
         "z": -(CN[2] + CS[2]) / (2 * g * c), "yz": (CS[2] - CN[2]) / (g**2 * np.sin(2 * latitude)),
         "zx": (CN[3] - CS[3]) / (g**2 * c**2), "zz": (CN[4] + CS[4]) / (2 * g**2 * c**2)}
    d["xx"] = -d["zz"]
    d["0"] = 0.5 * (up + down) - d["zz"] * g**2
    d["yy"] = (0.5 * (CN[0] + CS[0]) - d["0"]) / (g**2 * s**2)
    return d


_COEF = EstimateInput("the 20 drift coefficients (gyro.dtg_polar) to subtract the g-dependent "
                      "terms", tuple(n for n in ALL if not n.startswith("bias")),
                      required=False, units={n: _units(n) for n in ALL if not n.startswith("bias")})


@register_estimator(
    "gyro.dtg_drift_stability",
    outputs={f"{k}_{j}": "rad/s" for j in CH for k in ("systematic_drift",
                                                       "systematic_drift_mean",
                                                       "random_drift_sigma")},
    columns={**{k: v for k, v in _COLS.items() if not k.startswith(("scheme", "angle"))},
             "k": Column("window number")},
    design=lambda rows, **_: (np.ones((len(rows), 1)), ["systematic_drift_mean_x"]),
    inputs={"coefficients": _COEF},
    params={"min_windows": "fewest windows for a random drift, default 20"})
def dtg_drift_stability(rows, *, coefficients: Estimate | None = None,
                        min_windows: int = 20) -> Estimate:
    """Systematic drift (first window, and the mean of all) and random drift (SD of the window
    means) per channel, after subtracting the rate about the axis and, with ``coefficients``,
    the g-dependent drift terms.
    """
    proc = "gyro.dtg_drift_stability"
    rows = check_rows(rows, proc, min_rows=2)
    n = len(rows)
    b = Builder(proc)
    A = np.zeros((n, 8))
    cn = [nm for j in CH for nm in names(j)[1:]]
    ci = None
    if coefficients is not None:  # the g terms, with the coefficients' covariance propagated
        from ._chain import from_estimate

        A = design_rows(_force(rows, proc))[:, 1:]
        vals, (_, C) = from_estimate(coefficients, cn, proc, "input 'coefficients'")
        ci = b.add_base([vals[nm][0] for nm in cn], np.zeros((16, 16)), C)
        b.extra["g_terms_subtracted"] = True
    firsts: list[slice] = []
    for c, j in enumerate(CH):
        U, u = readings(rows, f"rate_{j}", proc)
        y = U - _rate(rows, j, proc)
        g = (A @ np.array(b.z[ci][8 * c:8 * c + 8])) if ci is not None else np.zeros(n)
        sd = float(np.std(y - g, ddof=1))
        u0 = float(u[0]) if u is not None else sd
        s = b.add_base([y[0]], np.array([[u0**2]]))
        firsts.append(s)
        m = b.add_base([float(np.mean(y))], np.array([[sd**2 / n]]), dof=n - 1)
        r = b.add_base([sd], np.array([[sd**2 / (2 * (n - 1))]]), dof=n - 1)

        def gterm(z, rows_=slice(None), c=c):
            return 0.0 if ci is None else A[rows_] @ z[ci][8 * c:8 * c + 8]

        b.out(f"systematic_drift_{j}", "rad/s",
              lambda z, s=s, gt=gterm: z[s.start] - float(np.atleast_1d(gt(z, slice(0, 1)))[0]))
        b.out(f"systematic_drift_mean_{j}", "rad/s",
              lambda z, m=m, gt=gterm: z[m.start] - float(np.mean(gt(z))))
        # an SD of the window means: u = value / sqrt(2 (n - 1)) describes a chi, not a
        # normal, spread (4u excursions below the truth): a statistic, as elsewhere
        b.out(f"random_drift_sigma_{j}", "rad/s", r.start, flags=("statistic",))
        b.extra[f"window_means_{j}"] = [float(x) for x in y - g]
    if n < min_windows:
        b.flag("few_windows")
        b.warnings.append(f"{n} windows (< {min_windows}): the random drift is poorly determined")
    nu = reading_dofs(rows[:1])
    if nu is None or not has(rows, "rate_x_u", "rate_z_u"):
        return b.estimate()
    # the first window's u is its own batch-means u (9 dof for a short window), not the
    # scatter of the n windows: its dof, not n - 1 (4u excursions of a t_9 otherwise)
    ws = reading_ws_dof(b, firsts, nu)
    return b.estimate(dof_override={f"systematic_drift_{j}": ws[f"systematic_drift_{j}"]
                                    for j in CH if ws.get(f"systematic_drift_{j}")})


__all__: Sequence[str] = ("dtg_polar", "dtg_drift_stability", "polar_closed_form", "fourier")

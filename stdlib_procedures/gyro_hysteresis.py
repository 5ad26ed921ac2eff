"""Hysteresis of a rate gyro's static characteristic: ``gyro.rate_hysteresis``.

Rows: dwell means ``u`` at table rates (tag ``rate``) on an ascending and a descending branch
(tag ``branch``: ``up`` / ``down``), each level approached monotonically along its branch. Per
level visited on both branches ΔU = U_up - U_down; the scale factor a1 is the line fit over the
level means of the two branches (the play cancels in them). ``hysteresis`` = max |ΔU| / |a1|
over the interior levels (the turn levels ±ω_h are visited once per turn and excluded), with
u = sqrt(u_up² + u_down²)/|a1| at that level; ``h_play`` = hysteresis / 2 (play half-width);
``hysteresis_fs`` = hysteresis / ω_h. ``hysteresis_mean`` = |mean ΔU| / |a1| over the interior
levels is the unbiased estimate of 2h when the play is constant (the maximum of noisy levels
reads high).

The reading u are the dwells' batch-means u pooled over all steps (one per-sample variance on
the dof of every step, :mod:`._pooled`; each step's own u when Bartlett's test says the steps
differ), so every output carries many dof; the line keeps a lack-of-fit test (flag
``lack_of_fit``, u scaled by its reduced chi-square when it fails at 1 %).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._gyro_rows import nominal_rates, rate_rows
from ._linfit import LinearFit
from ._pooled import lack_of_fit, reading_u
from ._result import param
from ._rows import weighting

PROC = "gyro.rate_hysteresis"


def _design(rows, latitude: float | None = None, **_: Any):
    w = nominal_rates(rows, PROC, latitude)
    br = [str(r.get("branch", "")).strip() for r in rows]
    if "up" not in br or "down" not in br:
        raise ValueError("the plan needs readings on both branches (tag branch: 'up', 'down')")
    return np.column_stack([np.ones_like(w), w]), ["bias", "scale_factor"]


@register_estimator(
    PROC,
    outputs={"hysteresis": "rad/s", "h_play": "rad/s", "hysteresis_fs": "1",
             "hysteresis_mean": "rad/s", "scale_factor": "V/(rad/s)", "bias": "V"},
    columns={"u": Column("dwell mean of the gyro output", "channel", True),
             "u_u": Column("its standard uncertainty", "channel", True),
             "rate": Column("commanded table rate, signed", "angular_rate", True),
             "branch": Column("'up' (ascending) or 'down' (descending)", None, True),
             "omega_x": Column("mean inertial rate on the IA (Earth rate included)",
                               "angular_rate")},
    design=_design,
    params={"latitude": Param("site latitude [rad] (for rows without omega_x)", "angle"),
            "unit": "output unit of the channel, default 'V'"})
def rate_hysteresis(rows: Sequence[Mapping[str, Any]], *, latitude: float | None = None,
                    unit: str = "V") -> Estimate:
    """Width of the hysteresis loop of the characteristic, in input-rate units."""
    R = rate_rows(rows, PROC, latitude, min_rows=4)
    if R.u is None:
        raise ProcedureError(f"{PROC} needs the reading uncertainties 'u_u'")
    br = np.array([str(r.get("branch", "")).strip().lower() for r in R.rows])
    bad = sorted(set(br) - {"up", "down"})
    if bad:
        raise ProcedureError(f"{PROC}: tag 'branch' must be 'up' or 'down'; got {bad[0]!r}")
    U = reading_u(R.rows, R.u)
    uy = U.u if U is not None else R.u
    span = float(np.max(np.abs(R.w_table)))
    levels = []  # (table rate, dU, u(dU), level mean w_in, level mean U)
    for key in sorted({round(x, 12) for x in R.w_table}):
        same = np.isclose(R.w_table, key, atol=1e-12)
        i_up = list(np.flatnonzero(same & (br == "up")))
        i_dn = list(np.flatnonzero(same & (br == "down")))
        if not i_up or not i_dn or np.isclose(abs(key), span):
            continue
        iu, idn = i_up[-1], i_dn[-1]
        levels.append((key, float(R.y[iu] - R.y[idn]), float(np.hypot(uy[iu], uy[idn])),
                       (R.w_in[iu] + R.w_in[idn]) / 2, (R.y[iu] + R.y[idn]) / 2, iu, idn))
    if len(levels) < 2:
        raise ProcedureError(f"{PROC} needs at least 2 interior levels visited on both branches; "
                             f"got {len(levels)}")
    # the line over the level means: the play cancels in the mean of the two branches
    xm = np.array([lv[3] for lv in levels])
    ym = np.array([lv[4] for lv in levels])
    um = np.array([lv[2] / 2 for lv in levels])
    A = np.column_stack([np.ones_like(xm), xm])
    flags: list[str] = []
    warnings: list[str] = []
    extra: dict[str, Any] = {}
    if U is None:
        w, absolute = weighting(um, xm.size, 2, PROC)
        lin = LinearFit(PROC, A, ym, ["bias", "scale_factor"], w, absolute)
        cov, lin_dof, rd_dof = lin.P @ lin.cov_y @ lin.P.T, lin.dof, None
    else:
        lin = LinearFit(PROC, A, ym, ["bias", "scale_factor"], 1.0 / um**2, True)
        cov = lin.P @ lin.cov_y @ lin.P.T
        rd_dof = U.dof if U.pooled else _ws_levels(levels, uy, U.step_dof)
        nu = int(lin.res.dof)
        p_lof = lack_of_fit(float(lin.res.chi2), nu, rd_dof)
        lof = p_lof is not None and p_lof < 0.01
        lin_dof = float(nu) if lof else rd_dof
        if lof:
            cov = cov * float(lin.res.chi2) / nu
            flags.append("lack_of_fit")
            warnings.append(f"line over the level means: chi2 = {lin.res.chi2:.4g} on {nu} dof "
                            f"(p = {p_lof:.2g}): u scaled by the reduced chi-square")
        extra.update(reading_u=U.summary(), lack_of_fit={"line": {
            "chi2": float(lin.res.chi2), "dof": nu, "p": p_lof, "lack_of_fit": lof}})
        if not U.pooled:
            warnings.append(f"the steps' noise differs (Bartlett p = {U.bartlett_p:.2g}): each "
                            "step keeps its own u (Welch-Satterthwaite dof)")
    c = lin.coef(ym)
    a1 = float(c[1])
    if not levels:
        raise ProcedureError(f"{PROC}: no interior level was visited on both branches")
    k = int(np.argmax([abs(lv[1]) for lv in levels]))
    H, uH = abs(levels[k][1]) / abs(a1), levels[k][2] / abs(a1)
    dUs = np.array([lv[1] for lv in levels])
    uDs = np.array([lv[2] for lv in levels])
    Hm = abs(float(np.mean(dUs))) / abs(a1)
    uHm = float(np.sqrt(np.sum(uDs**2))) / len(levels) / abs(a1)
    if np.all(np.abs(dUs) < 2 * uDs):
        flags.append("not_significant")
        warnings.append("hysteresis not significant: |dU| < 2 u(dU) at every level")
    nf = ("not_significant",) if "not_significant" in flags else ()
    dk = rd_dof if U is None or U.pooled else _ws_levels(levels[k:k + 1], uy, U.step_dof)
    params = {
        "hysteresis": param("hysteresis", H, uH, "rad/s", dk, flags=nf),
        "h_play": param("h_play", H / 2, uH / 2, "rad/s", dk, flags=nf),
        "hysteresis_fs": param("hysteresis_fs", H / span, uH / span, "1", dk, flags=nf),
        "hysteresis_mean": param("hysteresis_mean", Hm, uHm, "rad/s", rd_dof),
        "scale_factor": param("scale_factor", a1, float(np.sqrt(cov[1, 1])), f"{unit}/(rad/s)",
                              lin_dof),
        "bias": param("bias", float(c[0]), float(np.sqrt(cov[0, 0])), unit, lin_dof),
    }
    return Estimate(procedure=PROC, parameters=params, flags=tuple(flags),
                    warnings=tuple(warnings),
                    extra={**extra, "T_dut": R.T, "level_rate": [lv[0] for lv in levels],
                           "level_dU": dUs.tolist(), "level_u_dU": uDs.tolist(),
                           "max_level_rate": levels[k][0]})


def _ws_levels(levels: list, u: np.ndarray, nu: np.ndarray) -> float:
    """Welch-Satterthwaite dof of a sum over the levels' two readings (equal sensitivities)."""
    i = np.array([j for lv in levels for j in lv[5:7]])
    v = u[i] ** 2
    return float(np.sum(v) ** 2 / np.sum(v**2 / nu[i]))

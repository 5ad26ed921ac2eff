"""The two-step closed form of the gyro g-drift schemes (``solution='closed_form'``).

Step 1: B_w and M_g by least squares over the balanced static positions (no cross products, no
closure reading), S w fixed: on the standard 8 positions this is eq. 4.42 exactly, whatever the
readings, so the squares M_g2 alias as the scheme's text states (B_w absorbs
g^2 (n_j1 + n_j2 + 2 n_j3)/4, M_g none). Step 2: M_2g from the residuals of the tilted positions
after subtracting B_w + S w + M_g f (eqs. 4.45-4.47 on the standard tilts; with redundant tilts
the mean of each pair). Both steps share one base vector, so the covariance of the readings, of
S and of g is propagated through both (exact gradients).

The closure reading then only checks drift (closure minus the first reading of its attitude
against 2 sqrt(2) u); with ``drift_term`` it enters step 1 with the regressor t instead.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from ._result import Builder
from ._rows import AXES, readings
from .imu_accel import _PROD, _kname, regressors

TILT_MIN = 0.01  # |f_a f_b| / g^2 above this: a tilted position (standard tilts: 0.5)
SOLUTIONS = ("closed_form", "lsq")


def check_solution(solution: str, proc: str) -> None:
    if solution not in SOLUTIONS:
        raise ProcedureError(f"{proc}: solution must be 'closed_form' or 'lsq'; got {solution!r}")


def is_closure(row: Any) -> bool:
    return str(row.get("closure", "")).strip().lower() in ("yes", "true", "1")


def split_rows(rows: Sequence[Any], proc: str, gravity: float,
               drift_term: bool) -> tuple[list[int], list[int], list[int]]:
    """Indices of (step-1 rows, tilted rows, closure rows left out of step 1)."""
    R = regressors(rows, proc, ("bias", "linear", "products"), gravity, None)
    tilted = np.abs(R["q"]).max(axis=1) > TILT_MIN * gravity**2
    clos = [i for i, r in enumerate(rows) if is_closure(r) and not tilted[i]]
    step1 = [i for i in range(len(rows)) if not tilted[i] and (drift_term or i not in clos)]
    return step1, [i for i in range(len(rows)) if tilted[i]], ([] if drift_term else clos)


def equal_weights(rows: Sequence[Any], proc: str) -> tuple[list, list]:
    """Rows whose ``gyro_<j>_u`` is the channel's RMS u (the closed form weighs the positions
    equally), and the original u per channel (None without a u column) for :func:`restore_u`."""
    us = [readings(rows, f"gyro_{j}", proc)[1] for j in AXES]
    if all(u is None for u in us):
        return list(rows), us
    out = [dict(r) for r in rows]
    for j, u in zip(AXES, us):
        if u is not None:
            rms = float(np.sqrt(np.mean(u**2)))
            for r in out:
                r[f"gyro_{j}_u"] = rms
    return out, us


def restore_u(b: Builder, info: dict, us: Sequence[Any]) -> None:
    """The readings' own variances back into the base (the equal-weight solution's covariance
    is P diag(u^2) P^T)."""
    for sl, u, fit in zip(info["sl"], us, info["fits_list"]):
        if u is not None and fit.dof is None:
            b.set_cov(sl, np.asarray(u, float) ** 2)


def closure_check(b: Builder, rows: Sequence[Any], closure: Sequence[int], proc: str,
                  gravity: float) -> None:
    """Closure reading minus the first reading of the same attitude and mounting (drift)."""
    if not closure:
        return
    f = regressors(rows, proc, ("bias", "linear"), gravity, None)["f"]
    mount = [str(r.get("mounting", "")) for r in rows]
    out = []
    for c in closure:
        first = next((i for i in range(c) if mount[i] == mount[c] and not is_closure(rows[i])
                      and np.allclose(f[i], f[c], atol=1e-6 * gravity)), None)
        if first is None:
            continue
        for j in AXES:
            y, u = readings(rows, f"gyro_{j}", proc)
            d = float(y[c] - y[first])
            lim = None if u is None else float(2 * np.hypot(u[c], u[first]))
            out.append({"readings": (first + 1, c + 1), "channel": j, "kind": "closure",
                        "difference": d, "U": lim})
            if lim is not None and abs(d) > lim:
                b.flag("drift")
                b.warnings.append(f"channel {j}: closure difference of readings {first + 1} and "
                                  f"{c + 1} exceeds 2*sqrt(2)*u")
    b.extra["closure"] = out


def tilt_step(b: Builder, info: dict, rows_t: Sequence[Any], proc: str, gravity: float,
              latitude: float | None, drift_term: bool, unit: str) -> dict[str, Any]:
    """Step 2: declare ``g2_matrix_j_<xy|yz|zx>`` from the tilted readings; returns their
    value functions by name (also added to ``info['coef_fn']``)."""
    blocks = ("bias", "linear", "products", "rate") + (("drift",) if drift_term else ())
    R = regressors(rows_t, proc, blocks, gravity, latitude)
    q0 = R["q"]
    rank = np.linalg.matrix_rank(q0, tol=1e-9 * gravity**2) if len(q0) else 0
    if rank < 3:
        seen = [p for k, p in enumerate(_PROD) if np.any(np.abs(q0[:, k]) > 1e-9 * gravity**2)]
        miss = [f"g2_matrix_{j}_{p}" for j in AXES for p in _PROD if p not in seen]
        raise ProcedureError(f"{proc}: the tilted positions do not determine "
                             f"{', '.join(miss) or 'the cross products'} (rank {rank} of 3)")
    Q0 = np.linalg.pinv(q0)                       # 3 x n_t, at the nominal gravity
    u_t, w_t = R["f"] / gravity, R["w"]
    t_t = R.get("t")
    coef, cjac, fi, fnames, gi = (info["coef_fn"], info["coef_jac"], info["fi"],
                                  info["fnames"], info["gi"])
    fits = info["fits"]
    made: dict[str, Any] = {}
    for j in AXES:
        y, u = readings(rows_t, f"gyro_{j}", proc)
        fit = fits[j]
        if u is not None:
            var, dof = u**2, None
        else:  # relative weights: the tilted readings get the step-1 residual variance
            s2 = float(fit.var_y[0]) if len(fit.var_y) else 0.0
            var, dof = np.full(len(y), s2), fit.dof
        sl = b.add_base(y, var, dof=dof)
        spos = [fi.start + fnames.index(_kname(j, m)) for m in AXES]
        gname = [f"g_sens_matrix_{j}{m}" for m in AXES]
        memo: dict = {}

        def resid(z, sl=sl, j=j, spos=spos, gname=gname, memo=memo):
            key = z.tobytes()
            if key in memo:
                return memo[key]
            memo.clear()
            g = z[gi]
            r = (z[sl] - coef[f"bias_{j}"](z) - (u_t * g) @ np.array([coef[n](z) for n in gname])
                 - w_t @ z[spos])
            if t_t is not None:
                r = r - t_t * coef[f"bias_drift_{j}"](z)
            memo[key] = out = ((gravity / g) ** 2 * (Q0 @ r), r)
            return out

        def jac(z, k, sl=sl, j=j, spos=spos, gname=gname, resid=resid):
            # l_k = c Q0[k] r, c = (g0/g)^2: linear in the readings, B, M_g, S; g by the chain rule
            g = z[gi]
            c = (gravity / g) ** 2
            l, _ = resid(z)
            qk = c * Q0[k]
            segs = [(sl.start, qk)]
            terms = [(f"bias_{j}", float(qk.sum()))]
            terms += [(n, float(qk @ (u_t[:, m] * g))) for m, n in enumerate(gname)]
            if t_t is not None:
                terms.append((f"bias_drift_{j}", float(qk @ t_t)))
            for n, w in terms:
                segs += [(st, -w * np.atleast_1d(v)) for st, v in cjac[n](z)]
            segs += [(p, np.array([-float(qk @ w_t[:, m])])) for m, p in enumerate(spos)]
            Mg = np.array([coef[n](z) for n in gname])
            segs.append((gi, np.array([-2.0 / g * l[k] - float(qk @ (u_t @ Mg))])))
            return segs

        for k, p in enumerate(_PROD):
            name = f"g2_matrix_{j}_{p}"
            made[name] = fn = (lambda z, k=k, resid=resid: float(resid(z)[0][k]))
            cjac[name] = jk = (lambda z, k=k, jac=jac: jac(z, k))
            b.out(name, f"{unit}/(m/s^2)^2", fn, jac=jk)
    coef.update(made)
    return made

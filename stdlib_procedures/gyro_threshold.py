"""Threshold and dead zone of a rate gyro from a fine scan near zero: ``gyro.rate_threshold``.

Rows: dwell means ``u`` at table rates (tag ``rate``; ``scan`` = +1 / -1 for the outward scan of
each sign, 0 for the zero-rate dwells), the input rate being the measured ``omega_x`` (Earth rate
included). Per sign s the breakpoint model

    u = a0 + a1 phi(w_in - s h_play; d, t),  phi = 0 inside d, linear from 0 at d to t at t,
                                              identity beyond t

is fitted by least squares over 0 <= d <= t: a grid of half the scan step, then a bounded
refinement, with a0 and a1 profiled (linear) at every (d, t). ``h_play`` (the play half-width,
from gyro.rate_hysteresis; default 0) is the lag of an outward branch. Uncertainties come from
the curvature (Gauss-Newton) of the weighted SSE at the minimum, never below step/sqrt(12).
Weights (``weights: 'auto'``): the dwells' batch-means u pooled over all steps (one per-sample
variance on the dof of every step, :mod:`._pooled`), absolute, with a lack-of-fit test per
side (flag ``lack_of_fit`` and u scaled by the reduced chi-square when it fails at 1 %); each
step's own u (Welch-Satterthwaite dof) when the steps' noise differs; without sample counts
``n``, sigma from the residuals (n - 4 dof per side). Every output carries its dof.
Also reported: the rule-based quick look (3 sigma_u detection bands) and the ratio metrics
r = (u - a0)/(a1 w) (dead band r < 0.1, threshold r >= 0.5), labelled as such.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from scipy import optimize

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._gyro_rows import RateRows, nominal_rates, rate_rows
from ._pooled import lack_of_fit, reading_u
from ._result import param
from ._rows import col, has

PROC = "gyro.rate_threshold"
_SIDES = {1.0: "plus", -1.0: "minus"}


def phi(w: np.ndarray, d: float, t: float) -> np.ndarray:
    """The dead-zone / threshold characteristic (t <= d: a pure dead zone)."""
    a = np.abs(w)
    out = np.where(a <= d, 0.0, w)
    if t > d:
        mid = (a > d) & (a < t)
        out = np.where(mid, np.sign(w) * (a - d) * t / (t - d), out)
    return out


def _scan(rows: Sequence[Mapping[str, Any]], R: RateRows) -> np.ndarray:
    if has(rows, "scan"):
        return np.sign(col(rows, "scan", PROC))
    return np.sign(np.where(np.abs(R.w_table) > 0, R.w_table, 0.0))


def _design(rows, latitude: float | None = None, **_: Any):
    w = nominal_rates(rows, PROC, latitude)
    rs = [r.get("rate", 0.0) for r in rows]
    for s in (1.0, -1.0):
        n = sum(1 for r in rs if np.sign(float(r)) == s)
        if n < 6:
            raise ValueError(f"the {_SIDES[s]} scan has {n} steps; the breakpoint fit needs at "
                             "least 6 (3 inside the threshold, 3 beyond)")
    return np.column_stack([np.ones_like(w), w]), ["bias", "scale_factor"]


class _SideFit:
    """Breakpoint LS on one sign's rows (zero dwells included)."""

    def __init__(self, w: np.ndarray, y: np.ndarray, wt: np.ndarray, s: float, h: float) -> None:
        self.w, self.y, self.wt, self.s = w, y, wt, s
        self.x = w - s * h
        self.sw = np.sqrt(wt)

    def lin(self, d: float, t: float) -> tuple[np.ndarray, float]:
        A = np.column_stack([np.ones_like(self.x), phi(self.x, d, t)]) * self.sw[:, None]
        c, *_ = np.linalg.lstsq(A, self.y * self.sw, rcond=None)
        r = self.y * self.sw - A @ c
        return c, float(r @ r)

    def sse(self, p: np.ndarray) -> float:
        d, t = float(p[0]), float(p[1])
        if d < 0 or t < d:
            return np.inf
        return self.lin(d, t)[1]

    def fit(self, step: float) -> tuple[float, float]:
        top = float(np.max(np.abs(self.x)))
        grid = np.arange(0.0, top + step / 4, step / 2)
        best = (np.inf, 0.0, 0.0)
        for i, d in enumerate(grid):
            for t in grid[i:]:
                e = self.sse(np.array([d, t]))
                if e < best[0]:
                    best = (e, d, t)
        _, d0, t0 = best
        # Gauss-Newton refinement of (d, t - d) from the best grid node: the SSE is smooth
        # while no scan step crosses a breakpoint, so it converges to the exact minimum
        def res(q):
            c, _ = self.lin(q[0], q[0] + q[1])
            A = np.column_stack([np.ones_like(self.x), phi(self.x, q[0], q[0] + q[1])])
            return (self.y - A @ c) * self.sw

        sol = optimize.least_squares(res, x0=[d0, t0 - d0], bounds=([0, 0], [top, top]),
                                     x_scale=[step, step], xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                     diff_step=1e-7)
        q = sol.x if self.sse(np.array([sol.x[0], sol.x.sum()])) <= best[0] else [d0, t0 - d0]
        return float(q[0]), float(q[0] + q[1])

    def sse_many(self, d: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Weighted SSE with a0, a1 profiled, for many (d, t) pairs at once (closed-form 2 x 2)."""
        a = np.abs(self.x)[None, :]
        dd, tt = d[:, None], t[:, None]
        mid = (a > dd) & (a < tt)
        ph = np.where(a <= dd, 0.0, self.x[None, :])
        ramp = np.sign(self.x)[None, :] * (a - dd) * tt / np.where(tt > dd, tt - dd, 1.0)
        ph = np.where(mid & (tt > dd), ramp, ph)
        w, y = self.wt[None, :], self.y[None, :]
        Sw, Sp, Spp = w.sum(1), (w * ph).sum(1), (w * ph * ph).sum(1)
        Sy, Spy, Syy = (w * y).sum(1), (w * ph * y).sum(1), (w * y * y).sum(1)
        det = Sw * Spp - Sp**2
        ok = det > 1e-300 * np.maximum(Sw * Spp, 1e-300)
        fit = np.where(ok, (Spp * Sy**2 - 2 * Sp * Sy * Spy + Sw * Spy**2) / np.where(ok, det, 1),
                       Sy**2 / Sw)
        return Syy - fit

    def profile_u(self, which: int, d: float, t: float, u0: float, scale: float) -> float:
        """u of d (which = 0) or t (1) from its profile (the other breakpoint and a0, a1
        re-fitted): half the half-width of the Delta chi^2 = 4 interval, i.e. u where the
        profile is parabolic. The SSE has kinks where a breakpoint crosses a scan step and, for
        a short ramp, a second minimum a few steps away: there its curvature at the minimum
        states too little u, while the k = 2 interval this gives spans both minima."""
        top = float(np.max(np.abs(self.x)))
        v0 = (d, t)[which]
        # fine near the minimum, coarse over the whole scan: the SSE of a short ramp (t near
        # d) can have a second minimum a few steps away
        span = max(6.0 * u0, 1e-12)
        vals = np.unique(np.concatenate([np.clip(v0 + span * np.linspace(-1.0, 1.0, 121), 0.0,
                                                 top), np.linspace(0.0, top, 121)]))
        k = 161
        if which == 0:
            other = np.linspace(0.0, 1.0, k)[None, :] * (top - vals[:, None]) + vals[:, None]
            D, T = np.repeat(vals, k), other.ravel()
        else:
            other = np.linspace(0.0, 1.0, k)[None, :] * vals[:, None]
            D, T = other.ravel(), np.repeat(vals, k)
        prof = self.sse_many(D, T).reshape(vals.size, k).min(axis=1)
        best = min(float(prof.min()), self.lin(d, t)[1])
        inside = (prof - best) / scale <= 4.0
        if not inside.any():
            return 0.0
        idx = np.flatnonzero(inside)
        return float(vals[idx[-1]] - vals[idx[0]]) / 4.0

    def covariance(self, d: float, t: float, absolute: bool
                   ) -> tuple[np.ndarray, int, np.ndarray]:
        """Gauss-Newton covariance of (a0, a1, d, t), residual dof, and the linearised map
        G (4 x n) of the readings to the parameters (for Welch-Satterthwaite)."""
        c, sse = self.lin(d, t)
        p0 = np.array([c[0], c[1], d, t])

        def model(p):
            return p[0] + p[1] * phi(self.x, p[2], p[3])

        J = np.zeros((self.x.size, 4))
        for k in range(4):
            hk = 1e-6 * max(abs(p0[k]), 1e-6 * (abs(t) + 1e-9))
            pp, pm = p0.copy(), p0.copy()
            pp[k] += hk
            pm[k] -= hk
            J[:, k] = (model(pp) - model(pm)) / (2 * hk)
        Jw = J * self.sw[:, None]
        dof = self.x.size - 4
        s2 = 1.0 if absolute else (sse / dof if dof > 0 else np.nan)
        H = np.linalg.pinv(Jw.T @ Jw)
        return H * s2, dof, H @ (Jw * self.sw[:, None]).T


def _rules(w, y, a0, a1, sigma, step):
    """Rule-based quick look and ratio metrics on one sign's scan steps (|w| ascending)."""
    o = np.argsort(np.abs(w))
    w, y = w[o], y[o]
    a = np.abs(w)
    dev0 = np.abs(y - a0) <= 3 * sigma
    d_rule = 0.0
    for k in range(a.size):
        if np.all(dev0[: k + 1]):
            d_rule = a[k]
    ok = np.abs(y - a0 - a1 * w) <= 3 * sigma + 0.1 * np.abs(a1 * w)
    t_rule = a[-1]
    for k in range(a.size - 1, -1, -1):
        if np.all(ok[k:]):
            t_rule = a[k]
    r = (y - a0) / (a1 * w)
    band = a[r < 0.1]
    thr = a[r >= 0.5]
    return d_rule, t_rule, (float(band.max()) if band.size else 0.0), \
        (float(thr.min()) if thr.size else float(a[-1]))


@register_estimator(
    PROC,
    outputs={**{f"{n}_{s}": "rad/s" for n in ("dead_zone", "threshold", "dead_zone_rule",
                                              "threshold_rule", "dead_band_ratio",
                                              "threshold_ratio") for s in ("plus", "minus")},
             "dead_zone": "rad/s", "threshold": "rad/s", "bias": "V",
             "scale_factor": "V/(rad/s)"},
    columns={"u": Column("dwell mean of the gyro output", "channel", True),
             "u_u": Column("its standard uncertainty", "channel"),
             "rate": Column("commanded table rate, signed", "angular_rate", True),
             "omega_x": Column("mean inertial rate on the IA (Earth rate included)",
                               "angular_rate"),
             "scan": Column("+1 / -1: the outward scan of that sign; 0: a zero-rate dwell",
                            "dimensionless")},
    design=_design,
    params={"latitude": Param("site latitude [rad] (for rows without omega_x)", "angle"),
            "h_play": Param("play half-width of the gyro [rad/s], default 0", "angular_rate"),
            "weights": "'auto' (the steps' batch-means u pooled, absolute, with a lack-of-fit "
                       "test; without sample counts n: sigma from the residuals), 'absolute' "
                       "(each step's own u) or 'relative' (sigma from the residuals)",
            "unit": "output unit of the channel, default 'V'"})
def rate_threshold(rows: Sequence[Mapping[str, Any]], *, latitude: float | None = None,
                   h_play: float = 0.0, weights: str = "auto", unit: str = "V") -> Estimate:
    """Dead zone and threshold per sign by breakpoint least squares (plus quick-look rules)."""
    R = rate_rows(rows, PROC, latitude, min_rows=7)
    if weights not in ("auto", "absolute", "relative"):
        raise ProcedureError(f"{PROC}: weights must be 'auto', 'absolute' or 'relative'")
    scan = _scan(R.rows, R)
    zero = scan == 0
    U = reading_u(R.rows, R.u) if weights in ("auto", "absolute") else None
    if U is not None and weights == "absolute":
        U.pooled, U.dof, U.u = False, None, np.asarray(R.u, float)
    u = (U.u if U is not None else R.u) if R.u is not None else np.full(R.y.size, np.nan)
    tests: dict[str, dict] = {}
    params: dict[str, Any] = {}
    flags: list[str] = []
    warnings: list[str] = []
    fits = {}
    for s, side in _SIDES.items():
        sel = (scan == s) | zero
        n_side = int(np.sum(scan == s))
        if n_side < 6:
            raise ProcedureError(f"{PROC}: the {side} scan has {n_side} steps; the breakpoint "
                                 "fit needs at least 6 (3 inside the threshold, 3 beyond)")
        mags = np.sort(np.abs(R.w_table[scan == s]))
        step = float(np.median(np.diff(mags))) if mags.size > 1 else float(mags[0])
        if U is None:
            wt = np.ones(int(sel.sum())) if R.u is None else 1 / u[sel] ** 2
            absolute = weights == "absolute" and R.u is not None
        else:
            wt, absolute = 1 / u[sel] ** 2, True
        f = _SideFit(R.w_in[sel], R.y[sel], wt, s, h_play)
        d, t = f.fit(step)
        cov, dof, G = f.covariance(d, t, absolute)
        cov0 = f.covariance(d, t, True)[0]
        out_dof: list[float | None] = [None if absolute else float(dof)] * 4
        if U is not None:
            sse = f.lin(d, t)[1]
            p_lof = lack_of_fit(sse, dof, U.dof)
            lof = p_lof is not None and p_lof < 0.01
            tests[side] = {"chi2": sse, "dof": dof, "p": p_lof, "lack_of_fit": lof}
            if lof:
                cov = cov * sse / dof
                out_dof = [float(dof)] * 4
                if "lack_of_fit" not in flags:
                    flags.append("lack_of_fit")
                warnings.append(f"{side} side: chi2 = {sse:.4g} on {dof} dof (p = {p_lof:.2g}):"
                                " the breakpoint model does not fit within the noise; u scaled "
                                "by the reduced chi-square")
            elif U.pooled:
                out_dof = [U.dof] * 4
            else:  # each step's own u: Welch-Satterthwaite over the steps
                c = G**2 * u[sel][None, :] ** 2
                nu = U.step_dof[sel]
                out_dof = [float(np.sum(ck) ** 2 / np.sum(ck**2 / nu)) for ck in c]
        floor = step / np.sqrt(12)
        ud_gn, ut_gn = (float(np.sqrt(max(cov[k, k], 0))) for k in (2, 3))
        scale = float(cov[3, 3] / cov0[3, 3]) if cov0[3, 3] > 0 else 1.0
        ud = max(ud_gn, f.profile_u(0, d, t, max(ud_gn, floor), scale), floor)
        ut = max(ut_gn, f.profile_u(1, d, t, max(ut_gn, floor), scale), floor)
        c, sse = f.lin(d, t)
        sig = float(np.sqrt(sse / max(dof, 1) / np.mean(wt))) if R.u is None \
            else float(np.median(u[sel]))
        fits[side] = (d, t, ud, ut, c, out_dof, cov)
        fl = []
        if sig > 0.3 * abs(c[1]) * max(t, 1e-300):
            fl.append("not_resolvable")
            warnings.append(f"{side} side: sigma_u > 0.3 a1 t_th: the breakpoints are not "
                            "resolvable")
        if t >= np.max(np.abs(f.x)) - step:
            warnings.append(f"{side} side: the threshold lies at the scan edge; extend the scan")
            fl.append("at_scan_edge")
        params[f"dead_zone_{side}"] = param(f"dead_zone_{side}", d, ud, "rad/s", out_dof[2], fl)
        params[f"threshold_{side}"] = param(f"threshold_{side}", t, ut, "rad/s", out_dof[3],
                                            fl + (["not_significant"] if d < 2 * ud else []))
        ss = scan == s
        rules = _rules(R.w_in[ss] - s * h_play, R.y[ss], c[0], c[1], sig, step)
        for name, v in zip(("dead_zone_rule", "threshold_rule", "dead_band_ratio",
                            "threshold_ratio"), rules):
            params[f"{name}_{side}"] = param(f"{name}_{side}", v, floor, "rad/s", None,
                                             ("rule_based",))
    (dp, tp, udp, utp, cp, dofp, Cp), (dm, tm, udm, utm, cm, dofm, Cm) = fits["plus"], fits["minus"]

    def both(k: int, up: float, um: float) -> float | None:
        """Welch-Satterthwaite dof of the mean of the two sides' k-th parameter."""
        a, b2 = dofp[k], dofm[k]
        if a is None or b2 is None:
            return None if a is None and b2 is None else (a if b2 is None else b2)
        if a == b2:
            return a
        return float((up**2 + um**2) ** 2 / (up**4 / a + um**4 / b2))

    params["dead_zone"] = param("dead_zone", (dp + dm) / 2, 0.5 * np.hypot(udp, udm), "rad/s",
                                both(2, udp, udm))
    params["threshold"] = param("threshold", (tp + tm) / 2, 0.5 * np.hypot(utp, utm), "rad/s",
                                both(3, utp, utm))
    # both sides share the zero dwells: the mean's u is taken as the larger side's (conservative)
    params["bias"] = param("bias", (cp[0] + cm[0]) / 2,
                           float(np.sqrt(max(Cp[0, 0], Cm[0, 0]))), unit,
                           dofp[0] if Cp[0, 0] >= Cm[0, 0] else dofm[0])
    params["scale_factor"] = param("scale_factor", (cp[1] + cm[1]) / 2,
                                   0.5 * float(np.sqrt(Cp[1, 1] + Cm[1, 1])), f"{unit}/(rad/s)",
                                   both(1, float(np.sqrt(Cp[1, 1])), float(np.sqrt(Cm[1, 1]))))
    if any("not_resolvable" in p.flags for p in params.values()):
        flags.append("not_resolvable")
    extra: dict[str, Any] = {"T_dut": R.T, "h_play": h_play}
    if U is not None:
        extra.update(reading_u=U.summary(), lack_of_fit=tests)
        if not U.pooled and weights == "auto":
            warnings.append(f"the steps' noise differs (Bartlett p = {U.bartlett_p:.2g}): each "
                            "step keeps its own u (Welch-Satterthwaite dof)")
    return Estimate(procedure=PROC, parameters=params, flags=tuple(flags),
                    warnings=tuple(warnings), extra=extra)

"""Rate-table calibration of a single-axis rate gyro: ``gyro.rate_table``.

Readings are dwell means ``u`` at table rates (tag ``rate``, signed), the input rate on the IA
(body x) being the measured mean ``omega_x`` with the Earth rate in it (see :mod:`._gyro_rows`).
Fits, each by weighted LS. By default (``weights: 'auto'``) the weights are the dwells' batch-means
u pooled over the steps (one per-sample variance on the dof of all steps, :mod:`._pooled`; each
step's own u when Bartlett's test says the steps differ), absolute, so every output rests on
many dof; each fit keeps a lack-of-fit test (chi^2 against F(n - p, dof), flag ``lack_of_fit``
and u scaled by the reduced chi-square when it fails at 1 %). Every output carries its dof
(Welch-Satterthwaite where combined), so k95 = t_0.975(dof). Rows without a sample count ``n``
fall back to the reduced chi-square of each fit (relative weights when n - p >= 3):

* line ``u = a0 + a1 w_in``: ``bias`` (Earth-rate corrected zero signal), ``scale_factor``, and
  the raw intercept ``a0`` against the table rate relative to Earth, a0 = bias + a1 (e_I . Omega_E);
* asymmetry ``u = a0 + S+ max(w, 0) + S- min(w, 0)``: ``scale_factor_plus/minus`` and
  ``scale_factor_asymmetry`` = (S+ - S-)/S_mean;
* polynomial up to 4th order in w/w_fs (normalised, then unscaled): ``poly_c0`` ... ``poly_c4``;
* pair scale factors (u(+w) - u(-w)) / (w_in(+) - w_in(-)) per rate magnitude, from the readings
  with their own uncertainties;
* ``nonlinearity_fs`` = max |r_j| / (|a1| w_fs) of the line residuals, ``input_rate_range`` the
  largest |w_in| not saturated and within ``nl_tolerance`` of full scale.

Saturated steps (the output stops following the rate: slope to the next lower rate of the same
sign below half the slope near zero) are dropped from every fit and listed in the warnings.
With IA-down readings (tag ``mounting: "down"``) the stacked line still gives one bias; the
raw intercepts ``a0`` (up) and ``a0_down`` give ``earth_rate_ia`` = (a0 - a0_down)/(2 a1), the
vertical Earth rate U sin(latitude), a sign check.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._gyro_rows import RateRows, nominal_rates, rate_rows
from ._linfit import LinearFit
from ._pooled import FitU, ReadingU, fit_u, reading_u, ws_dofs
from ._result import Builder, param, stat_param
from ._rows import weighting

PROC = "gyro.rate_table"
N_PAIRS = 12

_PARAMS = {
    "latitude": Param("site latitude [rad] (for rows without omega_x)", "angle"),
    "weights": "'auto' (the steps' batch-means u pooled, absolute, with a lack-of-fit test; "
               "without sample counts n: relative when n - p >= 3), 'absolute' (each step's "
               "own u) or 'relative' (sigma-hat from the residuals)",
    "poly_order": "highest order of the polynomial fit (1..4), default 4",
    "full_scale": Param("full-scale input rate for nonlinearity_fs [rad/s] (default: the "
                        "largest rate tested)", "angular_rate"),
    "nl_tolerance": "nonlinearity tolerance as a fraction of full scale for the range, "
                    "default 0.01",
    "unit": "output unit of the channel, default 'V'",
}
_COLS = {"u": Column("dwell mean of the gyro output", "channel", True),
         "u_u": Column("its standard uncertainty", "channel"),
         "rate": Column("commanded table rate, signed", "angular_rate", True),
         "omega_x": Column("mean inertial rate on the IA (Earth rate included)", "angular_rate"),
         "mounting": Column("'up' (IA along the table axis, default) or 'down'"),
         "T_dut": Column("mean DUT temperature", "temperature")}


def outputs(unit: str = "V") -> dict[str, str]:
    su = f"{unit}/(rad/s)"
    out = {"a0": unit, "a0_down": unit, "bias": unit, "bias_in": "rad/s", "scale_factor": su,
           "scale_factor_plus": su, "scale_factor_minus": su, "scale_factor_asymmetry": "1",
           **{f"pair_scale_factor_{j}": su for j in range(1, N_PAIRS + 1)},
           "poly_c0": unit, "poly_c1": su,
           **{f"poly_c{k}": f"{unit}/(rad/s)^{k}" for k in range(2, 5)},
           "nonlinearity_fs": "1", "input_rate_range": "rad/s", "earth_rate_ia": "rad/s",
           "bias_drift": unit, "sigma_hat": unit}
    return out


def _design(rows, latitude: float | None = None, **_: Any):
    w = nominal_rates(rows, PROC, latitude)
    return np.column_stack([np.ones_like(w), w]), ["bias", "scale_factor"]


def saturated_steps(w: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Mask of the steps where the output no longer follows the rate (per sign, outward)."""
    sat = np.zeros(w.size, bool)
    order = np.argsort(np.abs(w))
    inner = order[: max(2, min(4, w.size))]
    A = np.column_stack([np.ones(inner.size), w[inner]])
    if np.linalg.matrix_rank(A) < 2:
        return sat
    s_ref = abs(np.linalg.lstsq(A, y[inner], rcond=None)[0][1])
    for sgn in (1.0, -1.0):
        idx = [i for i in order if np.sign(w[i]) == sgn]
        for a, b in zip(idx, idx[1:]):
            dw = abs(w[b] - w[a])
            if sat[a] or (dw > 1e-3 * abs(w[b]) and abs(y[b] - y[a]) < 0.5 * s_ref * dw):
                sat[b] = True
    return sat


class _Fits:
    """The fits of one call, all weighted alike: pooled / per-step u, or the old rule."""

    def __init__(self, R: RateRows, keep: np.ndarray, weights: str, b: Builder) -> None:
        self.R, self.keep, self.weights, self.b = R, keep, weights, b
        rows = R.rows
        self.U: ReadingU | None = None
        if weights in ("auto", "absolute"):
            self.U = reading_u(rows, R.u)
            if self.U is not None and weights == "absolute" and self.U.pooled:
                self.U = ReadingU(R.u, False, None, self.U.step_dof, self.U.bartlett_p)
        self.parts: list[tuple[slice, np.ndarray]] = []   # per-step u: WS over these blocks
        self.tests: dict[str, dict] = {}

    def fit(self, key: str, A: np.ndarray, names) -> tuple[LinearFit, slice, float | None]:
        """Fit, put its readings in the base, return (fit, base slice, dof of its outputs)."""
        R, keep, b = self.R, self.keep, self.b
        y = R.y[keep]
        if self.U is None:
            u = None if R.u is None else R.u[keep]
            w, absolute = weighting(u, int(keep.sum()), A.shape[1], PROC, self.weights)
            f = LinearFit(PROC, A, y, names, w, absolute)
            return f, b.add_base(y, f.cov_y, dof=f.dof), f.dof
        f = LinearFit(PROC, A, y, names, 1.0 / self.U.u[keep] ** 2, True)
        fu: FitU = fit_u(f, self.U)
        self.tests[key] = fu.summary()
        if fu.lack_of_fit:
            b.flag("lack_of_fit")
            b.warnings.append(f"{key} fit: chi2 = {fu.chi2:.4g} on {fu.nu} dof (p = {fu.p:.2g}): "
                              "the model does not fit within the noise; u scaled by the "
                              "reduced chi-square")
        sl = b.add_base(y, fu.var_y, dof=fu.dof)
        if fu.dof is None:
            self.parts.append((sl, self.U.step_dof[keep]))
        return f, sl, fu.dof

    def readings(self) -> tuple[slice, float | None]:
        """All readings with the u the pair scale factors and the drift use."""
        R, b = self.R, self.b
        if self.U is None:
            uu = R.u if R.u is not None else np.full(R.y.size, np.nan)
            return b.add_base(R.y, uu**2), None
        sl = b.add_base(R.y, self.U.u**2, dof=self.U.dof)
        if not self.U.pooled:
            self.parts.append((sl, self.U.step_dof))
        return sl, self.U.dof


def _pairs(R: RateRows, keep: np.ndarray) -> list[tuple[int, int]]:
    """(plus, minus) row indices of each ± pair of the same magnitude and mounting."""
    out = []
    mags = sorted({round(abs(t), 12) for t in R.w_table[keep] if t != 0})
    idx = np.flatnonzero(keep)
    for m in mags:
        for s in (1.0, -1.0):
            p = [i for i in idx if R.sense[i] == s and np.isclose(R.w_table[i] * s, m)]
            n = [i for i in idx if R.sense[i] == s and np.isclose(R.w_table[i] * s, -m)]
            if p and n:
                out.append((p[0], n[0]))
    return sorted(out, key=lambda pn: abs(R.w_in[pn[0]] - R.w_in[pn[1]]))[:N_PAIRS]


@register_estimator("gyro.rate_table", outputs=outputs(), columns=_COLS, design=_design,
                    params=_PARAMS)
def rate_table(rows: Sequence[Mapping[str, Any]], *, latitude: float | None = None,
               weights: str = "auto", poly_order: int = 4, full_scale: float | None = None,
               nl_tolerance: float = 0.01, unit: str = "V") -> Estimate:
    """Bias (Earth-rate corrected), scale factor, pair scale factors, asymmetry, polynomial
    nonlinearity and range from dwell means at table rates."""
    R = rate_rows(rows, PROC, latitude)
    sat = saturated_steps(R.w_in, R.y)
    keep = ~sat
    w = R.w_in[keep]
    if np.unique(np.round(w, 12)).size < 2:
        raise ProcedureError(f"{PROC} needs at least 2 distinct unsaturated input rates; got "
                             f"{np.unique(np.round(w, 12)).size}")
    if weights not in ("auto", "absolute", "relative"):
        raise ProcedureError(f"{PROC}: weights must be 'auto', 'absolute' or 'relative'; got "
                             f"{weights!r}")
    b = Builder(PROC)
    F = _Fits(R, keep, weights, b)
    su = f"{unit}/(rad/s)"
    # line
    A1 = np.column_stack([np.ones_like(w), w])
    lin, sl, lin_dof = F.fit("line", A1, ["bias", "scale_factor"])
    c = lambda z: lin.coef(z[sl])  # noqa: E731
    earth = R.earth[keep]
    up = R.sense[keep] > 0
    dofs: dict[str, float | None] = {n: lin_dof for n in ("bias", "scale_factor", "bias_in", "a0",
                                                          "a0_down", "nonlinearity_fs")}
    b.out("bias", unit, lambda z: c(z)[0])
    b.out("scale_factor", su, lambda z: c(z)[1])
    b.out("bias_in", "rad/s", lambda z: c(z)[0] / c(z)[1])
    if up.any():
        e_up = float(earth[up].mean())
        b.out("a0", unit, lambda z: c(z)[0] + c(z)[1] * e_up)
    if (~up).any():
        e_dn = float(earth[~up].mean())
        b.out("a0_down", unit, lambda z: c(z)[0] + c(z)[1] * e_dn)
        if up.any():
            b.extra["earth_rate_ia_expected"] = (e_up - e_dn) / 2
    fs = float(full_scale) if full_scale else float(np.max(np.abs(w)))
    b.out("nonlinearity_fs", "1",
          lambda z: float(np.max(np.abs(z[sl] - A1 @ c(z)))) / (abs(c(z)[1]) * fs))
    b.residuals = lin.res.residuals
    if lin.sigma_out is not None and lin.res.dof:
        b.stat_params.append(stat_param("sigma_hat", lin.sigma_out, lin.res.dof, unit))
    r = lin.res.residuals
    ok = np.abs(r) <= nl_tolerance * abs(lin.coef(R.y[keep])[1]) * fs
    rng = float(np.max(np.abs(w[ok]))) if ok.any() else 0.0
    b.stat_params.append(stat_param("input_rate_range", rng, 0, "rad/s"))
    # asymmetry
    pos, neg = w > 0, w < 0
    n_pos, n_neg = np.unique(w[pos]).size, np.unique(w[neg]).size
    if n_pos >= 1 and n_neg >= 1 and w.size >= 3:
        A3 = np.column_stack([np.ones_like(w), np.maximum(w, 0), np.minimum(w, 0)])
        if np.linalg.matrix_rank(A3) == 3:
            asy, sa, asy_dof = F.fit("asymmetry", A3,
                                     ["a0", "scale_factor_plus", "scale_factor_minus"])
            ca = lambda z: asy.coef(z[sa])  # noqa: E731
            b.out("scale_factor_plus", su, lambda z: ca(z)[1])
            b.out("scale_factor_minus", su, lambda z: ca(z)[2])
            dofs.update(dict.fromkeys(("scale_factor_plus", "scale_factor_minus",
                                       "scale_factor_asymmetry"), asy_dof))
            b.out("scale_factor_asymmetry", "1",
                  lambda z: 2 * (ca(z)[1] - ca(z)[2]) / (ca(z)[1] + ca(z)[2]))
            if min(n_pos, n_neg) < 3:
                b.warnings.append(f"asymmetry fit with {n_pos} positive and {n_neg} negative "
                                  "rates (3 per sign recommended)")
    # polynomial in x = w / fs
    distinct = np.unique(np.round(w, 12)).size
    order = int(min(max(1, poly_order), 4, distinct - 2 if distinct > 2 else 1))
    if order < min(poly_order, 4):
        b.warnings.append(f"polynomial fit reduced to order {order}: {distinct} distinct rates "
                          f"(order k needs k + 2)")
    if order >= 2:
        x = w / fs
        Ap = np.column_stack([x**k for k in range(order + 1)])
        poly, sp, poly_dof = F.fit("polynomial", Ap, [f"poly_c{k}" for k in range(order + 1)])
        for k in range(order + 1):
            dofs[f"poly_c{k}"] = poly_dof
            b.out(f"poly_c{k}", unit if k == 0 else (su if k == 1 else f"{unit}/(rad/s)^{k}"),
                  lambda z, k=k: poly.coef(z[sp])[k] / fs**k)
    # pair scale factors and the zero-rate drift from the readings with their u
    if R.u is None and F.U is None:
        sr = b.add_base(R.y, np.full(R.y.size, (lin.sigma_out or 0.0) ** 2))
        rd_dof = None
    else:
        sr, rd_dof = F.readings()
    for j, (p, n) in enumerate(_pairs(R, keep), start=1):
        dw = R.w_in[p] - R.w_in[n]
        dofs[f"pair_scale_factor_{j}"] = rd_dof
        b.out(f"pair_scale_factor_{j}", su, lambda z, p=p, n=n, dw=dw: (z[sr][p] - z[sr][n]) / dw)
        b.extra.setdefault("pair_rates", []).append(float(abs(R.w_table[p])))
    zero = [i for i in range(R.y.size) if R.w_table[i] == 0]
    if len(zero) >= 2:
        t = [float(R.rows[i].get("t", i)) for i in zero]
        i0, i1 = zero[int(np.argmin(t))], zero[int(np.argmax(t))]
        dofs["bias_drift"] = rd_dof
        b.out("bias_drift", unit, lambda z: z[sr][i1] - z[sr][i0])
    if sat.any():
        b.flag("saturated_steps")
        b.warnings.append("saturated (dropped): " + ", ".join(
            f"{np.degrees(x):g} deg/s" for x in R.w_table[sat]))
    b.extra.update(full_scale=fs, poly_order=order, T_dut=R.T,
                   saturated=[float(x) for x in R.w_table[sat]])
    if F.U is None:
        b.warnings.extend(lin.res.warnings)
    else:
        b.extra["reading_u"] = F.U.summary()
        b.extra["lack_of_fit"] = F.tests
        if not F.U.pooled:
            b.warnings.append(f"the steps' noise differs (Bartlett p = {F.U.bartlett_p:.2g}): "
                              "each step keeps its own u (Welch-Satterthwaite dof)")
            ws = ws_dofs(b, F.parts)
            dofs = {k: (ws.get(k) if v is None else v) for k, v in dofs.items()}
    est = b.estimate(dof_override=dofs)
    if "a0_down" in est.parameters and "a0" in est.parameters:
        return _with_earth_check(est)
    return est


def _with_earth_check(est: Estimate) -> Estimate:
    """earth_rate_ia = (a0 - a0_down) / (2 a1), by the covariance of the three outputs."""
    names = list(est.cov_names)
    i, j, k = names.index("a0"), names.index("a0_down"), names.index("scale_factor")
    a0, ad, a1 = (est.parameters[n].value for n in ("a0", "a0_down", "scale_factor"))
    g = np.zeros(len(names))
    g[i], g[j], g[k] = 1 / (2 * a1), -1 / (2 * a1), -(a0 - ad) / (2 * a1**2)
    u = float(np.sqrt(max(g @ est.covariance @ g, 0.0)))
    p = dict(est.parameters)
    p["earth_rate_ia"] = param("earth_rate_ia", (a0 - ad) / (2 * a1), u, "rad/s",
                               est.parameters["bias"].dof)
    return replace(est, parameters=p)

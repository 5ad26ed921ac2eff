"""Optical gyros on a rate table: ``gyro.optical_scale_factor`` and ``gyro.optical_bias``.

Scale factor: per rate step the mean rate word against the mean input rate about the IA (table
rate plus the Earth-rate projection), a weighted line (scale factor, scale-factor error, bias),
an asymmetric line (S+ and S-, asymmetry), the nonlinearity of the line's residuals and the
input-rate range from the steps beyond the rated range. Bias: per run the mean of its segment
means, corrected for the Earth-rate projection, then the mean over runs with the run-to-run
scatter, the in-run stability (SD of the segment means) and the two-position latitude check.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._linfit import LinearFit
from ._optical import earth_term, input_rate, output, reading_dofs, reading_ws_dof, tag
from ._result import Builder, param, stat_param
from ._rows import OMEGA_E, check_rows, weighting

SF = "gyro.optical_scale_factor"
BIAS = "gyro.optical_bias"

_SF_OUT = {"scale_factor": "1", "scale_factor_error": "1", "bias": "rad/s",
           "scale_factor_pos": "1", "scale_factor_neg": "1", "scale_factor_asymmetry": "1",
           "nonlinearity_rel": "1", "nonlinearity_fs": "1", "input_rate_range": "rad/s"}

_COLS = {"omega_out": Column("mean rate word over the step", "angular_rate", True),
         "omega_out_u": Column("its standard uncertainty", "angular_rate"),
         "rate": Column("table rate (without omega_*: IA vertical, Earth rate added)",
                        "angular_rate"),
         "ia": Column("IA sense, 'up' (default) or 'down'"),
         "omega_x": Column("mean inertial rate, body x (with omega_y, omega_z)", "angular_rate"),
         "omega_y": Column("... y", "angular_rate"), "omega_z": Column("... z", "angular_rate")}


def _rated_mask(w: np.ndarray, rates: np.ndarray | None, rated: float | None) -> np.ndarray:
    if rated is None or rated <= 0:
        return np.ones(len(w), bool)
    mag = np.abs(rates) if rates is not None else np.abs(w)
    return mag <= rated * (1 + 1e-9)


def _sf_design(rows, latitude: float | None = None, rated: float | None = None,
               ia: str = "z", **_: Any):
    w, _e = input_rate(rows, SF, latitude if latitude is not None else 0.0, ia)
    m = _rated_mask(w, tag(rows, "rate"), rated)
    w = w[m]
    return np.column_stack([np.ones_like(w), np.where(w > 0, w, 0.0), np.where(w < 0, w, 0.0)]), \
        ["bias", "scale_factor_pos", "scale_factor_neg"]


@register_estimator(
    SF, outputs=_SF_OUT, design=_sf_design, columns=_COLS,
    params={"latitude": Param("site latitude [rad] (for rows without omega_*)", "angle"),
            "rated": Param("rated input-rate range [rad/s]: steps beyond it are the range "
                           "extension, not fitted; default none", "angular_rate"),
            "ia": "body axis of the IA, default 'z'",
            "nl_tol": "nonlinearity tolerance of the range extension (fraction), default 1e-3",
            "rate_scale_u": "relative standard uncertainty of the table rate, default 0",
            "earth_rate": "include the Earth-rate projection in the input rate, default true",
            "weights": "'auto' or 'absolute' (the default when omega_out_u is given: "
                       "each step's batch-means u, its dof carried to the outputs), or "
                       "'relative' (sigma-hat from the residuals)"})
def optical_scale_factor(rows, *, latitude: float | None = None, rated: float | None = None,
                         ia: str = "z", nl_tol: float = 1e-3, rate_scale_u: float = 0.0,
                         earth_rate: bool = True, weights: str = "auto") -> Estimate:
    """Scale factor, its error, asymmetry, nonlinearity and input-rate range of an optical gyro
    from mean rate words over whole table revolutions."""
    rows = check_rows(rows, SF, 3)
    w, e = input_rate(rows, SF, latitude, ia)
    if not earth_rate:  # the self-check of the Earth-rate term: what leaving it out does
        w = w - (e if e is not None else earth_term(rows, SF, latitude))
    y, u = output(rows, SF)
    m = _rated_mask(w, tag(rows, "rate"), rated)
    wf, yf, uf = w[m], y[m], (u[m] if u is not None else None)
    if len(wf) < 3 or not (np.any(wf > 0) and np.any(wf < 0)):
        raise ProcedureError(f"{SF} needs at least 3 rated steps with both signs of the input "
                             f"rate; got {len(wf)}")
    b = Builder(SF)
    A1 = np.column_stack([np.ones_like(wf), wf])
    wt, absolute = weighting(uf, len(wf), 3, SF, weights, policy="absolute")
    fit = LinearFit(SF, A1, yf, ["bias_out", "scale_factor"], wt, absolute)
    A2 = np.column_stack([np.ones_like(wf), np.where(wf > 0, wf, 0.0), np.where(wf < 0, wf, 0.0)])
    fit2 = LinearFit(SF, A2, yf, ["bias_out", "scale_factor_pos", "scale_factor_neg"], wt, absolute)
    # The symmetric outputs come from the asymmetric fit too (S = (S+ + S-)/2, bias = a0 / S):
    # the line's residuals hold the asymmetry misfit, so a sigma-hat taken from them overstates
    # u whenever S+ != S- (98.5 % k=2 coverage over 200 trials), while with the +- pairs of the
    # plan its slope estimates the same S. The line stays for the nonlinearity residuals.
    s2 = b.add_base(yf, fit2.cov_y, dof=fit2.dof)
    sd = b.add_base([0.0], np.zeros((1, 1)), np.array([[rate_scale_u**2]]))

    def c2(z):  # a table rate reading (1 + d) times too high: slopes scale by 1/(1 + d)
        c = fit2.coef(z[s2])
        return c[0], c[1] / (1 + z[sd][0]), c[2] / (1 + z[sd][0])

    def mean_sf(z):
        c = c2(z)
        return 0.5 * (c[1] + c[2])

    b.out("scale_factor", "1", mean_sf)
    b.out("scale_factor_error", "1", lambda z: mean_sf(z) - 1.0)
    b.out("bias", "rad/s", lambda z: c2(z)[0] / mean_sf(z))
    b.out("scale_factor_pos", "1", lambda z: c2(z)[1])
    b.out("scale_factor_neg", "1", lambda z: c2(z)[2])
    b.out("scale_factor_asymmetry", "1",
          lambda z: 2 * (c2(z)[1] - c2(z)[2]) / (c2(z)[1] + c2(z)[2]))
    b.residuals = fit.res.residuals
    a0, a1 = fit.coef(yf)
    r = yf - (a0 + a1 * wf)
    ur = np.sqrt(np.diag(fit.cov_y))
    rel = np.abs(r) / np.abs(a1 * wf)
    j = int(np.argmax(rel))
    wmax = float(np.max(np.abs(wf)))
    k = int(np.argmax(np.abs(r)))
    b.stat_params += [
        param("nonlinearity_rel", float(rel[j]), float(ur[j] / abs(a1 * wf[j])), "1",
              flags=("statistic",)),
        param("nonlinearity_fs", float(abs(r[k]) / (a1 * wmax)), float(ur[k] / (a1 * wmax)), "1",
              flags=("statistic",))]
    b.stat_params.append(_range(w, y, u, m, a0, a1, nl_tol, rated, b))
    b.extra["steps"] = [
        {"omega_in": float(wi), "omega_out": float(yi), "S_j": float(yi / wi) if wi else None,
         "residual": float(yi - (a0 + a1 * wi)), "fitted": bool(mi)}
        for wi, yi, mi in zip(w, y, m)]
    b.extra["weighting"] = fit.res.weighting
    b.extra["birge"] = fit2.res.birge
    b.warnings.extend(fit2.res.warnings)
    dof_over = None
    nu = reading_dofs([r for r, keep in zip(rows, m) if keep]) if absolute else None
    if nu is not None:  # absolute weights: the readings' own batch-means dof (9 for short steps)
        dof_over = {k: v for k, v in reading_ws_dof(b, s2, nu).items() if v is not None}
    if not earth_rate:
        b.flag("earth_rate_omitted")
        b.warnings.append("the Earth-rate projection was left out of the input rate: the "
                          "low-rate scale factors are biased by U sin(lat) / rate")
    return b.estimate(dof_override=dof_over)


def _range(w, y, u, m, a0, a1, nl_tol, rated, b: Builder):
    """The largest |rate| up to which every step of each sign stays on the line: within
    ``nl_tol`` of the output or 4 u, with the rate word not saturated."""
    ext = ~m
    mags = np.abs(w)
    dev = np.abs(y - (a0 + a1 * w))
    tol = np.maximum(nl_tol * np.abs(a1 * w), 4 * (u if u is not None else 0.0))
    ok = dev <= tol
    limits = []
    for sgn in (1.0, -1.0):
        sel = np.sign(w) == sgn
        order = np.argsort(mags[sel])
        mg, good = mags[sel][order], ok[sel][order]
        bad = np.flatnonzero(~good)
        limits.append(mg[-1] if bad.size == 0 else (mg[bad[0] - 1] if bad[0] > 0 else 0.0))
    value = float(min(limits))
    if not np.any(ext):
        b.flag("range_not_extended")
    elif value >= float(mags.max()) * (1 - 1e-12):
        b.flag("range_not_reached")
    return param("input_rate_range", value, 0.0, "rad/s", flags=("verified_up_to",))


# ---------------------------------------------------------------------- bias
_BIAS_OUT = {"bias": "rad/s", "bias_sd": "rad/s", "bias_sd_population": "rad/s",
             "bias_range": "rad/s", "in_run_stability": "rad/s", "earth_rate_term": "rad/s",
             "raw_mean": "rad/s", "bias_two_position": "rad/s", "earth_rate_vertical_est": "rad/s",
             "latitude_est": "rad"}


def _bias_design(rows, **_: Any):
    return np.ones((len(list(rows)), 1)), ["bias"]


@register_estimator(
    BIAS, outputs=_BIAS_OUT, design=_bias_design,
    columns={"omega_out": Column("mean rate word of the record (segment)", "angular_rate", True),
             "omega_out_u": Column("its standard uncertainty", "angular_rate"),
             "run": Column("run number (switch-on)", "dimensionless", True),
             "ia": Column("IA sense, 'up' (default) or 'down'"),
             "n": Column("samples in the record", "dimensionless"),
             "T_dut": Column("mean DUT temperature", "temperature")},
    params={"latitude": Param("site latitude [rad] (required unless IA-down runs are given)",
                              "angle"),
            "latitude_u": Param("standard uncertainty of the latitude [rad], default 0", "angle"),
            "scale_factor": "scale factor of the rate word (from gyro.optical_scale_factor), "
                            "default 1",
            "scale_factor_u": "its standard uncertainty, default 0",
            "temperature_band": Param("allowed temperature excursion of a run [K], default 0.4",
                                      "temperature_difference")})
def optical_bias(rows, *, latitude: float | None = None, latitude_u: float = 0.0,
                 scale_factor: float = 1.0, scale_factor_u: float = 0.0,
                 temperature_band: float = 0.4) -> Estimate:
    """Bias with the Earth-rate projection removed, run-to-run repeatability, in-run stability
    (SD of the segment means) and, with IA-down runs, the two-position latitude check."""
    rows = check_rows(rows, BIAS, 1)
    y, u = output(rows, BIAS)
    run = tag(rows, "run")
    if run is None:
        raise ProcedureError(f"{BIAS}: every reading needs the tag 'run'")
    n = tag(rows, "n", 1.0)
    sense = np.array([1.0 if str(r.get("ia", "up")).strip().lower() == "up" else -1.0
                      for r in rows])
    down = bool(np.any(sense < 0))
    if latitude is None and not (down and np.any(sense > 0)):
        raise ProcedureError(f"{BIAS}: refusing to report a bias without the site latitude "
                             "(the raw mean is mostly Earth rate); give 'latitude' or run the "
                             "two-position variant (IA-down runs)")
    runs = sorted(set(run.tolist()))
    means, sds, senses, temps = [], [], [], []
    for r_ in runs:
        sel = run == r_
        if len(set(sense[sel])) != 1:
            raise ProcedureError(f"{BIAS}: run {r_:g} mixes IA up and IA down")
        means.append(float(np.sum(n[sel] * y[sel]) / np.sum(n[sel])))
        sds.append(float(np.std(y[sel], ddof=1)) if sel.sum() >= 2 else np.nan)
        senses.append(sense[sel][0])
        T = tag([rows[i] for i in np.flatnonzero(sel)], "T_dut")
        temps.append(float(np.ptp(T)) if T is not None else 0.0)
    means, senses = np.array(means), np.array(senses)
    b = Builder(BIAS)
    k = len(runs)
    # base: run means (Type A from their scatter when there are >= 2 runs, else within-run u)
    if k >= 2:
        covm = np.eye(k) * float(np.var(means, ddof=1)) if k >= 2 else None
        sm = b.add_base(means, covm, dof=k - 1)
    else:
        uu = float(np.sqrt(np.sum((n * u) ** 2)) / np.sum(n)) if u is not None else 0.0
        sm = b.add_base(means, np.array([[uu**2]]))
    lat0 = latitude if latitude is not None else 0.0
    sl = b.add_base([lat0], np.zeros((1, 1)), np.array([[latitude_u**2]]))
    ss = b.add_base([scale_factor], np.zeros((1, 1)), np.array([[scale_factor_u**2]]))

    def corrected(z):
        e = OMEGA_E * np.sin(z[sl][0]) * senses
        return z[sm] / z[ss][0] - e

    if latitude is not None:
        b.out("bias", "rad/s", lambda z: float(np.mean(corrected(z))))
        b.out("earth_rate_term", "rad/s", lambda z: OMEGA_E * np.sin(z[sl][0]))
    b.out("raw_mean", "rad/s", lambda z: float(np.mean(z[sm])))
    if down and np.any(senses > 0):
        up_, dn_ = senses > 0, senses < 0
        b.out("bias_two_position", "rad/s",
              lambda z: 0.5 * (np.mean(z[sm][up_]) + np.mean(z[sm][dn_])) / z[ss][0])
        b.out("earth_rate_vertical_est", "rad/s",
              lambda z: 0.5 * (np.mean(z[sm][up_]) - np.mean(z[sm][dn_])) / z[ss][0])
    est = b.estimate()
    ps = dict(est.parameters)
    flags, warnings = list(est.flags), list(est.warnings)
    bcorr = corrected(np.asarray(b.z))
    if k >= 2:
        sd = float(np.std(bcorr, ddof=1))
        ps["bias_sd"] = stat_param("bias_sd", sd, k - 1, "rad/s")
        ps["bias_sd_population"] = stat_param("bias_sd_population", float(np.std(bcorr)), k - 1,
                                              "rad/s")
        ps["bias_range"] = param("bias_range", float(np.ptp(bcorr)), 0.0, "rad/s",
                                 flags=("statistic",))
    sds_ok = np.array([s for s in sds if np.isfinite(s)])
    if sds_ok.size:
        seg = [int(np.sum(run == r_)) - 1 for r_, s in zip(runs, sds) if np.isfinite(s)]
        pooled = float(np.sqrt(np.sum(np.array(seg) * sds_ok**2) / np.sum(seg)))
        ps["in_run_stability"] = stat_param("in_run_stability", pooled, int(np.sum(seg)), "rad/s")
    else:
        warnings.append("in-run stability needs at least 2 segments per run")
    if "earth_rate_vertical_est" in ps and latitude is not None:
        est_e = ps["earth_rate_vertical_est"]
        decl = OMEGA_E * np.sin(latitude)
        ud = float(np.hypot(est_e.u, OMEGA_E * np.cos(latitude) * latitude_u))
        if abs(est_e.value - decl) > 2 * ud:
            flags.append("latitude_check_failed")
            warnings.append("two-position Earth-rate estimate differs from U sin(lat) of the "
                            "declared latitude by more than U = 2u (wrong latitude or IA sense)")
    if "earth_rate_vertical_est" in ps:
        e_ = ps["earth_rate_vertical_est"]
        if abs(e_.value) < OMEGA_E:
            lat_e = float(np.arcsin(e_.value / OMEGA_E))
            ul = e_.u / (OMEGA_E * max(np.cos(lat_e), 1e-12))
            ps["latitude_est"] = param("latitude_est", lat_e, ul, "rad")
    if "bias" in ps and abs(ps["raw_mean"].value - ps["bias"].value) > 10 * abs(ps["bias"].value):
        warnings.append("the raw mean rate is mostly Earth rate: report the corrected bias, "
                        "not the raw mean")
    hot = [f"{r_:g}" for r_, t in zip(runs, temps) if t > 2 * temperature_band]
    if hot:
        flags.append("temperature_excursion")
        warnings.append(f"runs {', '.join(hot)}: temperature excursion beyond "
                        f"+-{temperature_band:g} K")
    extra = {**est.extra, "runs": [
        {"run": r_, "ia": "up" if s > 0 else "down", "mean": m_, "sd_segments": sd_,
         "bias": float(bc)} for r_, s, m_, sd_, bc in zip(runs, senses, means, sds, bcorr)],
        "sd_kind": "SD of the segment means (tau = segment length)"}
    return Estimate(BIAS, ps, est.covariance, est.cov_names, np.zeros(0), tuple(flags),
                    tuple(warnings), extra)

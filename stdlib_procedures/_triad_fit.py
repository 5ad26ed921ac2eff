"""``fit_triad``: the three channels of a triad by one stacked solve, into a Builder.

The core of ``imu.general_lsq`` and of the triad schemes (8 and 11 positions, gyro rates, g-drift):
the designs of :mod:`._triad_design`, the solve and matrix propagation of :mod:`._triad_solve`,
the per-output functions for callers that add outputs, and the residual diagnostics (outliers,
repeated attitudes).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from . import stats
from ._linfit import LinearFit
from ._result import Builder
from ._rows import AXES, G_N, readings, triad_readings, weighting
from ._triad_design import _MIS, _kname, channel_designs, prepared
from ._triad_solve import TriadBuilder, stacked_fits


def fit_triad(rows, proc: str, *, triad: str, blocks: Sequence[str], squares: str = "none",
              gravity: float = G_N, gravity_u: float = 0.0, latitude: float | None = None,
              weights: str = "auto", drift_term: bool = False,
              fixed: Mapping[str, tuple[float, float]] | None = None, unit: str = "V",
              rate_scale_u: float = 0.0,
              fixed_cov: tuple[Sequence[str], np.ndarray] | None = None,
              lazy_outputs: bool = False):
    """Solve the three channels; returns (Builder with base and coefficient outputs, info).
    ``fixed_cov`` = (names, covariance) of fixed values from an earlier estimate: their
    correlations are propagated (else u of ``fixed`` only). ``lazy_outputs``: the per-output
    functions (and ``info['coef_fn']``, ``info['coef_jac']``) are made only when the Builder's
    generic path needs them (a caller that only calls ``estimate`` never does)."""
    blocks, rows, R = prepared(rows, proc, triad, blocks, squares, drift_term, gravity, latitude)
    fixed = dict(fixed or {})
    b = TriadBuilder(proc)
    info: dict[str, Any] = {"fits": {}, "names": {}, "R": R, "rows": rows}
    pre = "accel_" if triad == "accel" else "gyro_"
    parts = channel_designs(triad, blocks, squares, R)
    frees = [[k for k, nm in enumerate(names) if nm not in fixed] for _, names, _ in parts]
    fxs = [[k for k, nm in enumerate(names) if nm in fixed] for _, names, _ in parts]
    fits, ys, us, defs = _stacked(rows, proc, pre, parts, frees, fxs, fixed, weights, gravity)
    if fits is None:
        fits, ys, us, defs = [], [], [], []
        for j, (A, names, pw), free, fx in zip(AXES, parts, frees, fxs):
            rep = stats.observability(A[:, free], [names[k] for k in free])
            if rep["unobservable"]:
                raise ProcedureError(f"{proc}: the plan does not determine {', '.join(rep['unobservable'])} "
                                     f"(rank {rep['rank']} of {len(free)}; not excited: "
                                     f"{', '.join(rep['not_excited']) or 'none'})")
            y, u = readings(rows, pre + j, proc)
            w, absolute = weighting(u, len(y), len(free), proc, weights, policy="absolute")
            fit = LinearFit(proc, A[:, free], _yfit(y, A, names, fx, fixed),
                            [names[k] for k in free], w, absolute, powers=[pw[k] for k in free],
                            g0=gravity)
            fits.append(fit), ys.append(y), us.append(u), defs.append((A, names, pw, free, fx, rep))
    for j, fit in zip(AXES, fits):
        info["fits"][j] = fit
        b.warnings.extend(f"channel {j}: {m}" for m in fit.res.warnings)
    sl = [b.add_base(y, f.var_y, dof=f.dof) for f, y in zip(fits, ys)]
    gi = b.add_base([gravity], np.zeros((1, 1)), np.array([[gravity_u**2]])).start
    ei = b.add_base([0.0], np.zeros((1, 1)), np.array([[rate_scale_u**2]])).start
    fnames = sorted({nm for (_, names, _, _, fx, _) in defs for nm in (names[k] for k in fx)})
    fcov = np.diag([fixed[nm][1] ** 2 for nm in fnames])
    if fixed_cov is not None and fnames:
        at = {nm: k for k, nm in enumerate(fixed_cov[0])}
        C = np.asarray(fixed_cov[1], float)
        for a, na in enumerate(fnames):
            for c, nc in enumerate(fnames):
                if na in at and nc in at:
                    fcov[a, c] = C[at[na], at[nc]]
    fi = b.add_base([fixed[nm][0] for nm in fnames], np.zeros((len(fnames),) * 2),
                    fcov) if fnames else None
    coef_fn: dict[str, Any] = {}
    coef_jac: dict[str, Any] = {}
    out_names, out_units, ratefs = [], [], []
    for ch, (A, names, pw, free, fx, rep) in enumerate(defs):
        u_all, r_all = _out_meta(triad, blocks, tuple(names), tuple(pw), unit)
        ratefs.append(np.array([r_all[k] for k in free], bool))
        out_names += [names[k] for k in free]
        out_units += [u_all[k] for k in free]
        info["names"][AXES[ch]] = [names[k] for k in free]
    lin = "linear" if triad == "accel" else "rate"
    mis_at = []
    if lin in blocks and all(_kname(j, m) in info["names"][j] for j in AXES for m in AXES):
        for mis, ((r, c), sg) in _MIS.items():
            nm = info["names"][r]
            mis_at.append((AXES.index(r), nm.index(_kname(r, c)), nm.index(_kname(r, r)), sg))
        out_names += list(_MIS)
        out_units += ["rad"] * len(_MIS)
        if any((fit.P[info["names"][j].index(_kname(j, j))] @ y) < 0      # fit.coef(y) entry
               for fit, y, j in zip(fits, ys, AXES)):
            b.flag("polarity_reversed")

    def declare() -> None:
        """The outputs as functions of the base with exact gradients (Builder's generic path)."""
        for ch, (fit, s, (A, names, pw, free, fx, rep)) in enumerate(zip(fits, sl, defs)):
            _declare_channel(b, fit, s, A, names, pw, free, fx, ratefs[ch], fi, fnames, gi, ei,
                             gravity, coef_fn, coef_jac, out_units)
        for mis, ((r, c), sg) in (_MIS.items() if mis_at else ()):
            b.out(mis, "rad", lambda z, r=r, c=c, sg=sg: sg * coef_fn[_kname(r, c)](z)
                  / coef_fn[_kname(r, r)](z), jac=lambda z, r=r, c=c, sg=sg: _ratio_jac(
                      z, sg, coef_fn[_kname(r, c)], coef_jac[_kname(r, c)],
                      coef_fn[_kname(r, r)], coef_jac[_kname(r, r)]))

    if fi is None:
        b.set_triad(fits, ys, gi, ei, gravity, ratefs, mis_at, out_names, out_units,
                    declare if lazy_outputs else None)
    if not (lazy_outputs and fi is None):
        declare()
    b.residuals = np.column_stack([f.res.residuals for f in fits])
    b.extra["sigma_hat"] = {j: f.sigma_out for j, f in zip(AXES, fits)}
    b.extra["birge"] = {j: f.res.birge for j, f in zip(AXES, fits)}
    b.extra["dof"] = {j: f.res.dof for j, f in zip(AXES, fits)}
    b.extra["observability"] = {j: d[5] for j, d in zip(AXES, defs)}
    _outliers(b, fits, us)
    _repeats(b, rows, np.column_stack([R["f"], R["w"] * gravity]) if "w" in R else R["f"], ys, us)
    info.update(fits_list=fits, ys=ys, sl=sl, gi=gi, defs=defs, coef_fn=coef_fn, fi=fi,
                fnames=fnames, coef_jac=coef_jac)
    return b, info


@lru_cache(maxsize=512)
def _out_meta(triad: str, blocks: tuple[str, ...], names: tuple[str, ...], pw: tuple[int, ...],
              unit: str) -> tuple[tuple[str, ...], tuple[bool, ...]]:
    """Output unit of each coefficient and whether it is a rate column (scaled by 1/(1+e))."""
    units = {0: unit, 1: f"{unit}/(m/s^2)", 2: f"{unit}/(m/s^2)^2"}
    out, rate = [], []
    for nm, p in zip(names, pw):
        k = nm.startswith(("scale_factor", "cross_coupling"))
        u = f"{unit}/(rad/s)" if (triad == "gyro" and p == 0 and k) else units[p]
        out.append(f"{unit}/s" if nm.startswith("bias_drift") else u)
        rate.append("rate" in blocks and k and triad == "gyro")
    return tuple(out), tuple(rate)


def _declare_channel(b, fit, s, A, names, pw, free, fx, ratef, fi, fnames, gi, ei, gravity,
                     coef_fn, coef_jac, out_units) -> None:
    """Declare channel ``fit``'s coefficients on ``b`` as functions of the base ``z``."""
    pwf = np.array([pw[k] for k in fx], float)
    fpos = [fi.start + fnames.index(names[k]) for k in fx] if fx else []
    PAfx = fit.P @ A[:, fx] if fx else None
    memo: dict = {}

    def coefs(z):
        # cached by z's bytes on small bases only: copying a long base costs more than P @ y
        key = z.tobytes() if z.size <= 4096 else None
        if key is not None and key in memo:
            return memo[key]
        memo.clear()
        yz = z[s]
        if fx:
            th = np.array([z[fi][fnames.index(names[k])] for k in fx])
            yz = yz - (A[:, fx] * (z[gi] / gravity) ** pwf) @ th
        c = (fit.P @ yz) * (fit.g0 / z[gi]) ** fit.powers
        out = np.where(ratef, c / (1.0 + z[ei]), c)
        if key is not None:
            memo[key] = out
        return out

    def jac(z, i):
        # coefficient i = r (g0/g)^p_i [P (y - A_fx (g/g0)^pwf theta)]_i, r = 1/(1+e) on the
        # rate columns: linear in the readings, the fixed values and e-free; exact gradient
        g, r = z[gi], (1.0 / (1.0 + z[ei]) if ratef[i] else 1.0)
        gp = (gravity / g) ** fit.powers[i]
        out_i = coefs(z)[i]
        segs = [(s.start, fit.P[i] * (gp * r))]
        dg = -fit.powers[i] / g * out_i
        if fx:
            gf = (g / gravity) ** pwf
            th = z[fpos]
            dg += -r * gp * float(PAfx[i] @ (pwf / g * gf * th))
            segs += [(p, np.array([-r * gp * PAfx[i, a] * gf[a]])) for a, p in enumerate(fpos)]
        segs.append((gi, np.array([dg])))
        if ratef[i]:
            segs.append((ei, np.array([-out_i / (1.0 + z[ei])])))
        return segs

    at = len(b.names())
    for k_free, k in enumerate(free):
        coef_fn[names[k]] = (lambda z, i=k_free: coefs(z)[i])
        coef_jac[names[k]] = (lambda z, i=k_free: jac(z, i))
        b.out(names[k], out_units[at + k_free], coef_fn[names[k]], jac=coef_jac[names[k]])


def _yfit(y, A, names, fx, fixed):
    return y - (A[:, fx] @ np.array([fixed[names[k]][0] for k in fx]) if fx else 0.0)


def _stacked(rows, proc, pre, parts, frees, fxs, fixed, weights, gravity):
    """The three channels by one stacked solve (``_triad_solve.stacked_fits``); Nones when some
    channel needs the per-channel path (its diagnostics)."""
    try:
        ys, us = triad_readings(rows, pre, proc)
        ws, ab = zip(*[weighting(u, len(y), len(free), proc, weights, policy="absolute")
                       for y, u, free in zip(ys, us, frees)])
    except ProcedureError:
        return None, None, None, None
    names = [[nm[k] for k in free] for (_, nm, _), free in zip(parts, frees)]
    # A[:, free] also when free is every column: the fancy-indexed copy has the memory layout
    # the per-channel path reduces over, so both give the same bits
    got = stacked_fits(proc, [A[:, free] for (A, _, _), free in zip(parts, frees)],
                       [_yfit(y, A, nm, fx, fixed) for y, (A, nm, _), fx in zip(ys, parts, fxs)],
                       ws, ab, names, [[pw[k] for k in free] for (_, _, pw), free in zip(parts, frees)],
                       gravity)
    if got is None:
        return None, None, None, None
    defs = [(A, nm, pw, free, fx, rep) for (A, nm, pw), free, fx, (_, rep) in zip(parts, frees, fxs, got)]
    return [f for f, _ in got], ys, us, defs


def _ratio_jac(z, sg: float, fa, ja, fb, jb):
    """Gradient segments of sg * a(z) / b(z) from those of a and b."""
    a, bb = fa(z), fb(z)
    return ([(st, v * (sg / bb)) for st, v in ja(z)]
            + [(st, v * (-sg * a / bb**2)) for st, v in jb(z)])


def _outliers(b: Builder, fits, us) -> None:
    """Residuals above 4 sigma: u with absolute weights, else the channel's sigma-hat."""
    n = len(fits[0].res.residuals)
    S = np.full((len(fits), n), np.nan)
    for k, (fit, u) in enumerate(zip(fits, us)):
        if u is not None and fit.res.weighting == "absolute":
            S[k] = u
        elif fit.sigma_out:
            S[k] = fit.sigma_out
    bad = np.abs(np.stack([f.res.residuals for f in fits])) > 4 * S
    if not bad.any():
        return
    for j, row in zip(AXES, bad):
        if row.any():
            b.flag("outlier_candidate")
            b.warnings.append(f"channel {j}: residual above 4 sigma at reading(s) "
                              + ", ".join(str(i + 1) for i in np.flatnonzero(row)))


REPEAT_GROUP_MAX = 100    # readings of one attitude compared pairwise up to this many


def _attitude_groups(f: np.ndarray) -> list[np.ndarray]:
    """Row indices (ascending) of each attitude read more than once (f to 1e-6 of |f|max)."""
    g = float(np.sqrt(np.max(np.add.reduce(f * f, axis=1)))) or 1.0   # max |f| (norm's sum)
    keys = np.round(f / g, 6) + 0.0          # + 0.0: -0.0 and 0.0 are one attitude
    if len(f) <= 2000:                       # few rows: a dict is quicker than the sorts
        at: dict[tuple, list[int]] = {}
        for i, key in enumerate(map(tuple, keys.tolist())):
            at.setdefault(key, []).append(i)
        return [np.array(v) for v in at.values() if len(v) > 1]
    code = np.zeros(len(f), np.int64)
    for c in range(keys.shape[1]):           # one integer per attitude, column by column
        u, iv = np.unique(keys[:, c], return_inverse=True)
        if code.max(initial=0) >= (2**62) // max(u.size, 1):
            code = np.unique(code, return_inverse=True)[1].ravel()
        code = code * u.size + iv.ravel()
    _, inv, cnt = np.unique(code, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    order = np.argsort(inv, kind="stable")
    bounds = np.cumsum(cnt)[:-1]
    return [grp for grp in np.split(order, bounds) if grp.size > 1]


def _repeats(b: Builder, rows, f: np.ndarray, ys, us) -> None:
    """Same attitude read twice: same mounting = closure (drift), other mounting = repeatability.

    Grouped by attitude: each pair of readings of one attitude (listed in reading order); an
    attitude read more than ``REPEAT_GROUP_MAX`` times gets one scatter record per channel
    instead (reduced chi-square of its readings about their mean), which is linear in n.
    """
    pi, pk, big = [], [], []
    for grp in _attitude_groups(f):
        if grp.size > REPEAT_GROUP_MAX:
            big.append(grp)
            continue
        i, k = np.triu_indices(grp.size, 1)
        pi.append(grp[i]), pk.append(grp[k])
    out = []
    if pi:
        I, K = np.concatenate(pi), np.concatenate(pk)
        o = np.lexsort((K, I))
        I, K = I[o], K[o]
        mount = {i: str(rows[i].get("mounting", "")) for i in np.union1d(I, K).tolist()}
        same = np.array([mount[i] == mount[k] for i, k in zip(I.tolist(), K.tolist())])
        D = [y[K] - y[I] for y in ys]
        L = [2 * np.hypot(u[I], u[K]) if u is not None else None for u in us]
        for t in range(I.size):
            i, k = int(I[t]), int(K[t])
            kind = "closure" if same[t] else "repeatability"
            for c, j in enumerate(AXES):
                d, lim = float(D[c][t]), (float(L[c][t]) if L[c] is not None else None)
                out.append({"readings": (i + 1, k + 1), "channel": j, "kind": kind,
                            "difference": d, "U": lim})
                if lim is not None and abs(d) > lim:
                    if kind == "closure":
                        b.flag("drift")
                    b.warnings.append(f"channel {j}: {kind} difference of readings {i + 1} and "
                                      f"{k + 1} exceeds 2*sqrt(2)*u")
    for grp in big:
        for j, y, u in zip(AXES, ys, us):
            yg = y[grp]
            rec = {"readings": (int(grp[0]) + 1, int(grp[-1]) + 1), "count": int(grp.size),
                   "channel": j, "kind": "scatter", "difference": float(np.ptp(yg)), "U": None}
            if u is not None:
                w = 1.0 / u[grp] ** 2
                mean = float(np.sum(w * yg) / np.sum(w))
                rec["chi2_reduced"] = chi2r = float(np.sum(w * (yg - mean) ** 2) / (grp.size - 1))
                from scipy import stats as sps  # ~1 s to import: not when a method is checked

                lim = float(sps.chi2.ppf(0.99, grp.size - 1) / (grp.size - 1))
                rec["U"] = lim
                if chi2r > lim:
                    b.warnings.append(f"channel {j}: the {grp.size} readings of one attitude "
                                      f"(first {grp[0] + 1}) scatter beyond their u (reduced "
                                      f"chi-square {chi2r:.3g} > {lim:.3g})")
            out.append(rec)
    b.extra["repeats"] = out

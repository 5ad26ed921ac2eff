"""IMU triads: the ``imu.general_lsq`` core and the accelerometer-triad schemes.

Vector mode of ``imu.general_lsq``: each channel ``j`` of one triad is linear in its parameters,
``U_jp = phi_j(p)^T theta_j``, with the regressor blocks (in this order) bias ``1``, linear
``f_x, f_y, f_z``, products ``f_x f_y, f_y f_z, f_z f_x``, squares ``f_x^2, f_y^2, f_z^2``, rate
``omega_x, omega_y, omega_z`` (gyro) and drift ``t``. Readings are the columns ``accel_x`` ... /
``gyro_x`` ... with ``<ch>_u``; kinematics from ``f_*`` / ``omega_*`` or the tags ``mounting``
(A/B/C) + ``angle`` (rad). Covariance with absolute weights ``(Phi^T W Phi)^-1``
when the ``_u`` columns exist, else sigma-hat from the residuals.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from . import stats
from ._linfit import LinearFit
from ._result import Builder
from ._triad_solve import TriadBuilder, stacked_fits
from ._rows import (AXES, G_N, angular_rate, check_rows, col, has, readings, specific_force,
                    triad_readings, weighting)

BLOCKS = ("bias", "linear", "products", "squares", "rate", "drift")
_PROD = ("xy", "yz", "zx")
_STRUCT_ZERO = {"x": "zz", "y": "xx", "z": "yy"}   # n13 = n21 = n32 = 0 (10-accel §1.5)
_MIS = {  # misalignment name -> (numerator coefficient (row, col), sign, diagonal row)
    "misalignment_xz": (("x", "y"), 1), "misalignment_xy": (("x", "z"), -1),
    "misalignment_yz": (("y", "x"), -1), "misalignment_yx": (("y", "z"), 1),
    "misalignment_zy": (("z", "x"), 1), "misalignment_zx": (("z", "y"), -1),
}


def _kname(j: str, m: str) -> str:
    return f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"


@lru_cache(maxsize=512)
def _layout(j: str, triad: str, blocks: tuple[str, ...], squares: str):
    """Regressor sources ``(R key, column)``, parameter names and g-powers of channel ``j``."""
    src, names, pw = [], [], []
    for blk in BLOCKS:
        if blk not in blocks:
            continue
        if blk == "bias":
            src.append(("1", None)), names.append(f"bias_{j}"), pw.append(0)
        elif blk == "linear":
            for k, m in enumerate(AXES):
                src.append(("f", k)), pw.append(1)
                names.append(_kname(j, m) if triad == "accel" else f"g_sens_matrix_{j}{m}")
        elif blk == "products":
            for k, pr in enumerate(_PROD):
                src.append(("q", k)), pw.append(2)
                names.append(f"cross_product_{j}_{pr}" if triad == "accel" else f"g2_matrix_{j}_{pr}")
        elif blk == "squares" and squares != "none":
            for k, m in enumerate(AXES):
                if squares == "structural" and triad == "accel" and _STRUCT_ZERO[j] == m + m:
                    continue
                src.append(("s", k)), pw.append(2)
                names.append(f"square_{j}_{m}{m}" if triad == "accel" else f"g2sq_matrix_{j}_{m}{m}")
        elif blk == "rate":
            for k, m in enumerate(AXES):
                src.append(("w", k)), names.append(_kname(j, m)), pw.append(0)
        elif blk == "drift":
            src.append(("t", None)), names.append(f"bias_drift_{j}"), pw.append(0)
    return tuple(src), tuple(names), tuple(pw)


def _source(R: Mapping[str, np.ndarray], key: str, k: int | None) -> np.ndarray:
    if key == "1":
        return np.ones(len(R["f"]))
    return R[key] if k is None else R[key][:, k]


def channel_columns(j: str, triad: str, blocks: Sequence[str], squares: str, R: Mapping[str, np.ndarray]):
    """Design columns, parameter names and g-powers of channel ``j``."""
    src, names, pw = _layout(j, triad, tuple(blocks), squares)
    return np.column_stack([_source(R, key, k) for key, k in src]), list(names), list(pw)


def channel_designs(triad: str, blocks: Sequence[str], squares: str, R: Mapping[str, np.ndarray]):
    """:func:`channel_columns` of the three channels, from one matrix of the regressors."""
    lays = [_layout(j, triad, tuple(blocks), squares) for j in AXES]
    keys = list(dict.fromkeys(sk for lay in lays for sk in lay[0]))
    M = np.column_stack([_source(R, key, k) for key, k in keys])
    if all(lay[0] == tuple(keys) for lay in lays):
        return [(M, list(names), list(pw)) for _, names, pw in lays]
    at = {sk: i for i, sk in enumerate(keys)}
    return [(M[:, [at[sk] for sk in src]], list(names), list(pw)) for src, names, pw in lays]


def regressors(rows, proc: str, blocks: Sequence[str], gravity: float, latitude: float | None):
    if {"linear", "products", "squares"} & set(blocks):
        f = specific_force(rows, proc, gravity)
    elif all(r.get("axis") is not None for r in rows):
        # rate-table series: body +m up (or down for '-m'); f is not a regressor here
        f = np.zeros((len(rows), 3))
        for i, r in enumerate(rows):
            s = str(r.get("axis")).strip().lower()
            if s.lstrip("+-") in AXES:
                f[i, AXES.index(s.lstrip("+-"))] = -gravity if s.startswith("-") else gravity
    elif has(rows, "f_x", "f_y", "f_z") or (has(rows, "angle")
                                            and all(r.get("mounting") is not None for r in rows)):
        f = specific_force(rows, proc, gravity)
    else:  # attitude not given and not needed (rate and bias blocks only): no f regressor
        f = np.zeros((len(rows), 3))
    R = {"f": f, "q": np.column_stack([f[:, 0] * f[:, 1], f[:, 1] * f[:, 2], f[:, 2] * f[:, 0]]),
         "s": f**2}
    if "rate" in blocks:
        R["w"] = angular_rate(rows, proc, latitude)
    if "drift" in blocks:
        R["t"] = col(rows, "t", proc)
    return R


def _check_blocks(proc: str, triad: str, blocks: Sequence[str], squares: str) -> None:
    if triad not in ("accel", "gyro"):
        raise ProcedureError(f"{proc}: triad must be 'accel' or 'gyro'; got {triad!r}")
    bad = [b for b in blocks if b not in BLOCKS]
    if bad:
        raise ProcedureError(f"{proc}: unknown block {bad[0]!r} (blocks: {', '.join(BLOCKS)})")
    if triad == "accel" and "rate" in blocks:
        raise ProcedureError(f"{proc}: the rate block belongs to the gyro triad")
    if squares not in ("none", "structural", "full"):
        raise ProcedureError(f"{proc}: squares must be 'none', 'structural' or 'full'; got {squares!r}")


def triad_design(rows, *, triad: str = "accel", blocks: Sequence[str] = ("bias", "linear"),
                 squares: str = "none", gravity: float = G_N, latitude: float | None = None,
                 drift_term: bool = False, proc: str = "imu.general_lsq", mode: str = "vector",
                 **_: Any):
    """Block-diagonal design of the three channels from the nominal rows, and the names
    (``mode='scalar'``: the 9-column scalar design, one row per observation)."""
    if mode == "scalar":
        from .imu_scalar import scalar_design

        return scalar_design(rows, triad=triad, gravity=gravity, latitude=latitude, proc=proc)
    blocks = tuple(blocks) + (("drift",) if drift_term and "drift" not in blocks else ())
    if squares != "none" and "squares" not in blocks:
        blocks = blocks + ("squares",)
    _check_blocks(proc, triad, blocks, squares)
    rows = check_rows(rows, proc)
    R = regressors(rows, proc, blocks, gravity, latitude)
    parts = channel_designs(triad, blocks, squares, R)
    n, m = len(rows), sum(p[0].shape[1] for p in parts)
    A = np.zeros((3 * n, m))
    c = 0
    for k, (Aj, _, _) in enumerate(parts):
        A[k * n:(k + 1) * n, c:c + Aj.shape[1]] = Aj
        c += Aj.shape[1]
    return A, [nm for p in parts for nm in p[1]]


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
    blocks = tuple(blocks) + (("drift",) if drift_term and "drift" not in blocks else ())
    if squares != "none" and "squares" not in blocks:
        blocks = blocks + ("squares",)
    _check_blocks(proc, triad, blocks, squares)
    rows = check_rows(rows, proc)
    R = regressors(rows, proc, blocks, gravity, latitude)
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

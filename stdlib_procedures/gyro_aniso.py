"""Anisoelastic drift of a floated SDF gyro under harmonic vibration (textbook §3.7.1, §3.7.2).

Torque-feedback dwells at table angle a (rotation about the table axis t = -p) and vibration
peak level w_m, each averaged over whole vibration periods. Per position, one weighted least
squares fits the test-rotation harmonics of every level at once::

    drift(a, w_m) = sum_j (a_j + b_j w_m^2) h_j(a),   h = [1, sin a, cos a, sin 2a, cos 2a]

(the test-rotation fit per level followed by the slope against w_m^2, in one step). The slopes b
are linear in the anisoelastic coefficients, with a pattern per scheme and position (the
period average <w_v^2> = w_m^2/2 of the quadratic drift); the coefficients are their generalised
least squares over the positions. Every scheme's pattern is derived from the geometry, so it is
checked against the quadratic drift itself (:func:`slope_pattern`). The dwells may repeat the
levels at several vibration frequencies (tag ``freq``): the slopes' frequency independence and,
with a gyro.tf_polar result as input ``static``, the static intercepts are checked
(:mod:`._aniso_checks`).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, EstimateInput, Param, register_estimator

from . import _aniso_checks as X
from . import _floated as F
from ._result import Builder

Q9 = ("g2_OS", "g2_SS", "g2_IO", "g2_II", "g2_IS")
#: scheme -> position -> (O, I, S at angle 0, table axis, vibration direction)  (level frame)
SCHEMES = {
    "vib.gyro_aniso_horizontal_I": {"I-N": ("p", "E", "q", "-p", "E"),
                                    "I-S": ("-p", "W", "q", "-p", "E")},
    "vib.gyro_aniso_horizontal_II": {"II": ("E", "q", "p", "-p", "E")},
    "vib.gyro_aniso_vertical": {"I": ("-p", "W", "q", "-p", "Up"),
                                "II": ("Up", "E", "N", "Up", "Up"),
                                "III": ("E", "N", "Up", "Up", "Up")},
}
#: scheme -> the positions that give anisoelastic coefficients
POSITIONS_OF = {"vib.gyro_aniso_horizontal_I": ("I-N", "I-S"),
                "vib.gyro_aniso_horizontal_II": ("II",),
                "vib.gyro_aniso_vertical": ("I", "III")}
#: scheme -> the coefficients it estimates (symmetric bearing off / on)
ESTIMATES = {
    "vib.gyro_aniso_horizontal_I": (("g2_IS", "g2_II", "g2_SS"), ("g2_IS", "g2_II")),
    "vib.gyro_aniso_horizontal_II": (("g2_IO", "g2_II"), ("g2_IO", "g2_II")),
    "vib.gyro_aniso_vertical": (("g2_IO", "g2_OS", "g2_IS", "g2_SS", "g2_II"),
                                ("g2_IO", "g2_OS", "g2_IS", "g2_SS")),
}
UNIT2 = "rad/s/(m/s^2)^2"
COLUMNS = {
    "position": Column("position of the scheme (I-N, I-S, II, III)"),
    "angle": Column("table angle about the table axis", "angle", True),
    "level": Column("vibration peak acceleration w_m (0: static)", "acceleration", True),
    "i_tm": Column("mean torquer current over whole vibration periods", "current", True),
    "i_tm_u": Column("its standard uncertainty", "current"),
    "freq": Column("vibration frequency of the dwell", "frequency")}
PARAMS = {"latitude": Param("site latitude [rad]", "angle"),
          "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
          "torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]",
                                 "torquer_scale"),
          "torquer_scale_u": Param("its standard uncertainty [rad/s/A], default 0",
                                   "torquer_scale"),
          "symmetric_bearing": "kII = -kSS (symmetric rotor bearing), default false",
          "alpha": "significance level of the frequency-independence and static checks, "
                   "default 0.05"}
STATIC = EstimateInput("the nine drift coefficients of gyro.tf_polar: the static intercepts "
                       "must agree with them", needs=F.NAMES, required=False)


def frames(proc: str, position: str, lat: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C_b^l at angle 0, table axis, vibration direction) of a position, level frame."""
    table = SCHEMES[proc]
    key = str(position).strip()
    if key not in table:
        raise ProcedureError(f"{proc}: unknown position {position!r} (positions: "
                             f"{', '.join(table)})")
    d = F._dirs(lat)
    o, i, s, t, v = table[key]
    return np.column_stack([d[o], d[i], d[s]]), d[t], d[v]


def _quad_rows(C: np.ndarray, v: np.ndarray) -> np.ndarray:
    """<regressor> per unit w_m^2: (1/2) times the quadratic columns of the body direction."""
    dv = np.einsum("nji,j->ni", C, v)
    X = F.regressors(dv)
    X[:, :4] = 0.0
    return 0.5 * X


def slope_pattern(proc: str, position: str, lat: float) -> np.ndarray:
    """5 x 9 map from the nine coefficients to the slopes b_0..b_4 of the harmonics against
    w_m^2 (from the geometry: the Fourier projection of the period-averaged regressors)."""
    C0, t, v = frames(proc, position, lat)
    a = np.arange(64) * 2 * math.pi / 64
    C = F.rot(t, a) @ C0
    R = _quad_rows(C, v)  # (64, 9)
    H = np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a), np.cos(2 * a)])
    return np.linalg.lstsq(H, R, rcond=None)[0]


def _design(rows, proc: str):
    """Harmonics x (1, w_m^2) per dwell: 10 columns (a_0..a_4, b_0..b_4)."""
    a = np.array([float(r["angle"]) for r in rows])
    w2 = np.array([float(r["level"]) ** 2 for r in rows])
    H = np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a), np.cos(2 * a)])
    return np.column_stack([H, H * w2[:, None]])


def _check_design(proc: str, pos: str, rows) -> None:
    levels = {round(float(r["level"]), 12) for r in rows}
    if len(levels) < 3 or 0.0 not in levels:
        raise ProcedureError(f"{proc}: position {pos}: the slope against w_m^2 needs at least "
                             f"3 levels including 0 (got {len(levels)})")
    for lvl in levels:
        k = [r for r in rows if round(float(r["level"]), 12) == lvl]
        a = np.array([float(r["angle"]) for r in k])
        H = np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a),
                             np.cos(2 * a)])
        if np.linalg.matrix_rank(H) < 5:
            raise ProcedureError(f"{proc}: position {pos}, level {lvl:g} m/s^2: the angles do "
                                 "not determine the five harmonics (at least 5 distinct angles;"
                                 " 0, 90, 180, 270 deg alone cannot)")


def names_for(proc: str, positions: Sequence[str], symmetric: bool) -> tuple[str, ...]:
    """The coefficients the positions determine (scheme III of the vertical test: kSS only)."""
    allowed = POSITIONS_OF[proc]
    bad = [p for p in positions if p not in allowed]
    if bad:
        why = (" (OA vertical: no rectified anisoelastic drift without an f_O^2 term; it serves "
               "frequency-response and strength tests)" if bad[0] == "II"
               and proc == "vib.gyro_aniso_vertical" else "")
        raise ProcedureError(f"{proc}: position {bad[0]!r} gives no anisoelastic coefficient"
                             f"{why}; positions: {', '.join(allowed)}")
    if proc == "vib.gyro_aniso_vertical" and set(positions) == {"III"}:
        return ("g2_SS",)
    return ESTIMATES[proc][1 if symmetric else 0]


def _positions(rows) -> list[str]:
    return sorted({str(r.get("position")).strip() for r in rows})


def design(proc: str):
    def build(rows, latitude: float | None = None, symmetric_bearing: bool = False, **_: Any):
        """Intercept harmonics per position and the coefficients through the slopes (the
        checker's rank test of the planned dwells)."""
        rows = list(rows)
        positions = _positions(rows)
        names = names_for(proc, positions, symmetric_bearing)
        lat = latitude or 0.0
        A = np.zeros((len(rows), 5 * len(positions) + len(names)))
        for k, pos in enumerate(positions):
            idx = [j for j, r in enumerate(rows) if str(r.get("position")).strip() == pos]
            sub = [rows[j] for j in idx]
            _check_design(proc, pos, sub)
            X = _design(sub, proc)
            A[np.ix_(idx, range(5 * k, 5 * k + 5))] = X[:, :5]
            S = slope_pattern(proc, pos, lat)[:, 4:] @ _basis5(names, symmetric_bearing)
            A[np.ix_(idx, range(5 * len(positions), A.shape[1]))] = X[:, 5:] @ S
        cols = [f"{p}_C{j}" for p in positions for j in range(5)] + list(names)
        return A, cols
    return build


def _fit_position(proc, rows, y, var, absolute):
    X = _design(rows, proc)
    sig = np.sqrt(var) if absolute else np.ones(len(y))
    Xw, yw = X / sig[:, None], y / sig
    P = np.linalg.inv(Xw.T @ Xw)
    x = np.linalg.lstsq(Xw, yw, rcond=None)[0]
    res = y - X @ x
    dof = len(y) - 10
    if not absolute:
        if dof <= 0:
            raise ProcedureError(f"{proc}: without per-dwell uncertainties the fit leaves no "
                                 "degrees of freedom")
        P = P * float(res @ res) / dof
    return x, P, res, dof


def estimate(proc: str, rows, *, latitude, torquer_scale, torquer_scale_u,
             symmetric_bearing, gravity: float = F.G_N, static: Estimate | None = None,
             alpha: float = 0.05) -> Estimate:
    rows = list(rows)
    if latitude is None:
        raise ProcedureError(f"{proc} needs the site latitude (rig file [site] latitude)")
    if torquer_scale is None or torquer_scale == 0:
        raise ProcedureError(f"{proc} needs the torquer conversion torquer_scale (rad/s/A)")
    positions = _positions(rows)
    names = names_for(proc, positions, symmetric_bearing)
    i = np.array([float(r["i_tm"]) for r in rows])
    ui = np.array([float(r.get("i_tm_u", 0.0) or 0.0) for r in rows])
    n = np.array([float(r.get("n") or 0) for r in rows])
    y = torquer_scale * i
    absolute = bool(np.all(ui > 0))
    var = (torquer_scale * ui) ** 2
    if absolute and np.all(n > 0):
        var = float(np.mean(var * n)) / n  # one gyro, one noise: pooled over the dwells
    slopes, covs, M, extra = [], [], [], {}
    dofs, icepts, icovs = [], [], []
    for pos in positions:
        k = [j for j, r in enumerate(rows) if str(r.get("position")).strip() == pos]
        sub = [rows[j] for j in k]
        _check_design(proc, pos, sub)
        x, P, res, dof = _fit_position(proc, sub, y[k], var[k], absolute)
        dofs.append(dof)
        slopes.append(x[5:])
        covs.append(P[5:, 5:])
        icepts.append(x[:5])
        icovs.append(P[:5, :5])
        S = slope_pattern(proc, pos, latitude)  # 5 x 9
        Mk = S[:, 4:] @ _basis5(names, symmetric_bearing)  # on the estimated coefficients
        M.append(Mk)
        extra[pos] = {"intercepts": [float(v) for v in x[:5]],
                      "intercepts_u": [float(math.sqrt(P[j, j])) for j in range(5)],
                      "slopes": [float(v) for v in x[5:]],
                      "slopes_u": [float(math.sqrt(P[5 + j, 5 + j])) for j in range(5)]}
    b = np.concatenate(slopes)
    Cb = _block_diag(covs)
    Mall = np.vstack(M)
    used = np.any(np.abs(Mall) > 1e-12 * np.max(np.abs(Mall)), axis=1)  # slopes that carry data
    W = np.linalg.inv(Cb[np.ix_(used, used)])
    A = Mall[used]
    if np.linalg.matrix_rank(A) < A.shape[1]:
        raise ProcedureError(f"{proc}: the positions do not separate "
                             f"{', '.join(F.SYMBOL[n] for n in names)}")
    G = np.linalg.inv(A.T @ W @ A) @ A.T @ W
    out = Builder(proc)
    out.add_base(b, Cb, dof=None if absolute else min(dofs))
    J = b / torquer_scale
    if static is not None:
        d, Cd, chi, dof, p = X.static_check(proc, frames, positions, icepts, icovs, static,
                                            latitude, gravity)
        sd = out.add_base(d[:5], Cd[:5, :5])
        J = np.r_[J, d[:5] / torquer_scale]  # one torquer: tf_polar scales with it too
        for j in range(5):
            out.out(f"static_diff_{j}", "rad/s", sd.start + j)
        out.extra["static_check"] = {"differences": d.tolist(),
                                     "u": np.sqrt(np.diag(Cd)).tolist(), "chi2": chi,
                                     "dof": dof, "p_value": p, "against": static.procedure}
        if p < alpha:
            out.flag("static_inconsistent")
            out.warnings.append(f"the static intercepts differ from {static.procedure}'s "
                                f"coefficients: chi2 = {chi:.3g} on {dof} dof, p = {p:.2g}")
    if torquer_scale_u:
        out.add_covB(J, torquer_scale_u ** 2)
    sel = np.flatnonzero(used)
    for j, nm in enumerate(names):
        out.out(nm, UNIT2, lambda z, j=j: float(G[j] @ z[sel]))
    if symmetric_bearing and "g2_SS" not in names:
        out.out("g2_SS", UNIT2, lambda z: -float(G[names.index("g2_II")] @ z[sel]))
    if symmetric_bearing and "g2_II" not in names and "g2_SS" in names:
        out.out("g2_II", UNIT2, lambda z: -float(G[names.index("g2_SS")] @ z[sel]))
    for j in range(5):  # the first position's slopes as outputs
        out.out(f"vib_slope_{j}", "rad/s/(m/s^2)^2", lambda z, j=j: float(z[j]))
    _flags(out, proc, positions, b, Cb, used, Mall, G)
    ft = X.frequency_test(positions, rows, y, var, absolute)
    if ft is not None:
        out.extra["frequency_test"] = ft
        if ft["p_value"] < alpha:
            out.flag("frequency_dependent")
            out.warnings.append(f"the slopes change with the vibration frequency ({ft['kind']} "
                                f"= {ft['statistic']:.3g} on {ft['dof']} dof, p = "
                                f"{ft['p_value']:.2g}): suspect a structural resonance or "
                                "rectification in the fixture")
    out.extra["positions"] = extra
    out.extra["slope_pattern"] = {p: slope_pattern(proc, p, latitude)[:, 4:].tolist()
                                  for p in positions}
    return out.estimate()


def _basis5(names: Sequence[str], symmetric: bool) -> np.ndarray:
    """5 x p map from the estimated coefficients to (kOS, kSS, kIO, kII, kIS)."""
    M = np.zeros((5, len(names)))
    for j, n in enumerate(names):
        M[Q9.index(n), j] = 1.0
        if symmetric and n == "g2_II" and "g2_SS" not in names:
            M[Q9.index("g2_SS"), j] = -1.0
        if symmetric and n == "g2_SS" and "g2_II" not in names:
            M[Q9.index("g2_II"), j] = -1.0
    return M


def _block_diag(mats: Sequence[np.ndarray]) -> np.ndarray:
    n = sum(m.shape[0] for m in mats)
    out = np.zeros((n, n))
    k = 0
    for m in mats:
        out[k:k + m.shape[0], k:k + m.shape[0]] = m
        k += m.shape[0]
    return out


def _flags(out: Builder, proc: str, positions, b, Cb, used, Mall, G) -> None:
    """Slopes the model says are zero but are not (fixture resonance, rectification), and the
    consistency of the fitted slopes with the coefficients."""
    for k in np.flatnonzero(~used):
        u = math.sqrt(Cb[k, k])
        if u > 0 and abs(b[k]) > 2 * u:
            pos, j = positions[k // 5], k % 5
            out.warnings.append(f"position {pos}: slope b{j} = {b[k]:.3g} differs from 0 by "
                                f"more than U = {2 * u:.3g}: suspect a structural resonance or "
                                "rectification in the fixture")
    r = b[used] - Mall[used] @ (G @ b[used])
    Cu = Cb[np.ix_(used, used)]
    if len(r) > G.shape[0]:
        chi = float(r @ np.linalg.solve(Cu, r))
        out.extra["slope_chi2"] = chi
        out.extra["slope_dof"] = int(len(r) - G.shape[0])


def _register(proc: str, doc: str, extra_out: Sequence[str] = ()):
    outs = {n: UNIT2 for n in ("g2_IS", "g2_II", "g2_SS", "g2_IO", "g2_OS")
            if n in ESTIMATES[proc][0] + ESTIMATES[proc][1] + tuple(extra_out)}
    outs.update({f"vib_slope_{j}": "rad/s/(m/s^2)^2" for j in range(5)})
    outs.update({f"static_diff_{j}": "rad/s" for j in range(5)})

    def _est(rows, *, latitude: float | None = None, gravity: float = F.G_N,
             torquer_scale: float | None = None, torquer_scale_u: float = 0.0,
             symmetric_bearing: bool = False, static: Estimate | None = None,
             alpha: float = 0.05) -> Estimate:
        return estimate(proc, rows, latitude=latitude, torquer_scale=torquer_scale,
                        torquer_scale_u=torquer_scale_u, symmetric_bearing=symmetric_bearing,
                        gravity=gravity, static=static, alpha=alpha)

    _est.__doc__ = doc
    return register_estimator(proc, outputs=outs, columns=COLUMNS, params=PARAMS,
                              design=design(proc), inputs={"static": STATIC})(_est)


horizontal_I = _register(
    "vib.gyro_aniso_horizontal_I",
    "kIS, kII and kSS from the rectified drift under horizontal vibration along East, OA along "
    "Earth's axis (positions I-N, I-S): harmonics per level, slopes against w_m^2.",
    ("g2_SS",))
horizontal_II = _register(
    "vib.gyro_aniso_horizontal_II",
    "kIO and kII under horizontal vibration along East, SA along Earth's axis (position II).")
vertical = _register(
    "vib.gyro_aniso_vertical",
    "kIO, kOS, kIS and kSS (kII) under vertical vibration, OA along Earth's axis south "
    "(position I-S); scheme III (SA vertical) gives kSS alone, scheme II (OA vertical) none.",
    ("g2_II",))

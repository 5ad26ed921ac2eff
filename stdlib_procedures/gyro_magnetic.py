"""``emc.gyro_magnetic``: sensitivity of a gyro's drift to an external magnetic field.

Dwells in record order, each ``phase`` "off" (coils off) or "on" (field ``sign * field`` along
body ``axis`` x, y or z = O, I, S of a floated gyro). The shift of a field state is
``on - (off before + off after) / 2`` (a linear drift trend cancels); the shifts share their
baselines, so they are correlated and their covariance is carried exactly. The sensitivity
vector s (and the even term q of |B|^2 when both polarities were run) is the generalised least
squares of the shifts on the field in case axes: ``shift = s . B + q |B|^2``.

Full test rotation: consecutive dwells with the same field state form one series; a series over
five or more distinct table angles (tag ``angle``) is reduced to its harmonics C0..C4 of
[1, sin a, cos a, sin 2a, cos 2a] (weighted LS), a fixed position to its mean (C0). The shifts
are taken on C0; with every series a rotation each field state also gets dC1..dC4
(``mag_dC<j>_<state>``, the field changing g-dependent-looking harmonics), all with their
covariance. Field uniformity: a Helmholtz pair of coil radius a is non-uniform by
(144/125)(r/a)^4 over a sphere of radius r about its centre (the fourth-order term of the
axial field); that relative error of the field enters s and q as a rectangular Type B term, and
``field_not_uniform`` is flagged when it exceeds the uniformity the test needs.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder, stat_param

PROC = "emc.gyro_magnetic"
AXES = {"x": 0, "y": 1, "z": 2}
STATES = [f"{a}{s}" for a in "xyz" for s in "pn"]
OUTPUTS = {"mag_sens_bias_x": "rad/s/T", "mag_sens_bias_y": "rad/s/T",
           "mag_sens_bias_z": "rad/s/T", "mag_sens_bias_quad": "rad/s/T^2",
           "mag_sens_bias_max": "rad/s/T",
           **{f"mag_shift_bias_{s}": "rad/s" for s in STATES},
           **{f"mag_dC{j}_{s}": "rad/s" for j in range(1, 5) for s in STATES}}
HELMHOLTZ_C4 = 144 / 125  # |B(z)/B(0) - 1| = (144/125)(z/a)^4 on the axis of an ideal pair
MIN_ANGLES = 5
COLUMNS = {
    "phase": Column("'off' (coils off) or 'on' (field applied)", None, True),
    "axis": Column("body axis of the field: x, y or z (O, I, S)"),
    "sign": Column("polarity of the field: 1 or -1", "dimensionless"),
    "field": Column("field magnitude", "magnetic_field"),
    "i_tm": Column("mean torquer current", "current", True),
    "i_tm_u": Column("its standard uncertainty", "current"),
    "n": Column("samples in the dwell (pools the dwell uncertainties)", "dimensionless"),
    "angle": Column("table angle of the test rotation (a series over >= 5 angles)", "angle")}
PARAMS = {"torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]",
                                 "torquer_scale"),
          "torquer_scale_u": Param("its standard uncertainty [rad/s/A], default 0",
                                   "torquer_scale"),
          "coil_radius": Param("coil radius a of the Helmholtz pairs [m] (0: not checked)",
                               "length"),
          "dut_radius": Param("radius of the sphere about the coil centre holding the gyro "
                              "[m]", "length"),
          "uniformity": Param("relative field uniformity the test needs over the gyro "
                              "(0: no requirement)", "dimensionless")}


def nonuniformity(coil_radius: float | None, dut_radius: float | None) -> float:
    """Largest relative field deviation of a Helmholtz pair over a sphere of ``dut_radius``."""
    if not coil_radius or not dut_radius:
        return 0.0
    return HELMHOLTZ_C4 * (dut_radius / coil_radius) ** 4


def series(rows: Sequence[Mapping[str, Any]]) -> list[list[int]]:
    """Consecutive dwells with the same field state (phase, axis, sign, field): one series."""
    out: list[list[int]] = []
    key = None
    for k, r in enumerate(rows):
        kk = tuple(str(r.get(c, "")).strip() for c in ("phase", "axis", "sign", "field"))
        if kk != key or "angle" not in r:
            out.append([])
            key = kk
        out[-1].append(k)
    return out


def harmonic_maps(rows, groups: list[list[int]], var: np.ndarray) -> tuple[list[np.ndarray], bool]:
    """G_j (series x dwells), j = 0..4: the weighted-LS harmonics of each series (its mean when
    it has fewer than 5 distinct angles); and whether every series is a test rotation."""
    n = len(rows)
    G = [np.zeros((len(groups), n)) for _ in range(5)]
    rotation = True
    for s_, g in enumerate(groups):
        w = 1.0 / var[g]
        a = np.array([float(rows[k].get("angle", 0.0) or 0.0) for k in g])
        if len({round(x, 9) for x in a}) >= MIN_ANGLES:
            A = np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a),
                                 np.cos(2 * a)])
            if np.linalg.matrix_rank(A) == 5:
                H = np.linalg.solve(A.T @ (A * w[:, None]), A.T * w[None, :])
                for j in range(5):
                    G[j][s_, g] = H[j]
                continue
        rotation = False
        G[0][s_, g] = w / w.sum()
    return G, rotation


def shifts(rows: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, list[int], list[str]]:
    """The map L (shifts = L y) from the dwell means to the shifts of the "on" dwells, their
    row indices, and warnings (a state without a baseline after it)."""
    phase = [str(r.get("phase", "")).strip() for r in rows]
    bad = sorted({p for p in phase if p not in ("on", "off")})
    if bad:
        raise ProcedureError(f"{PROC}: unknown phase {bad[0]!r} (phases: on, off)")
    off = [k for k, p in enumerate(phase) if p == "off"]
    on = [k for k, p in enumerate(phase) if p == "on"]
    if not off or not on:
        raise ProcedureError(f"{PROC}: needs coils-off baselines and field-on dwells")
    L = np.zeros((len(on), len(rows)))
    warn = []
    for j, k in enumerate(on):
        before = [o for o in off if o < k]
        after = [o for o in off if o > k]
        L[j, k] = 1.0
        refs = ([before[-1]] if before else []) + ([after[0]] if after else [])
        if len(refs) < 2:
            warn.append(f"field state at dwell {k + 1} has a baseline on one side only: a "
                        "drift trend does not cancel")
        for o in refs:
            L[j, o] -= 1.0 / len(refs)
    return L, on, warn


def field_vectors(rows, on: list[int]) -> np.ndarray:
    B = np.zeros((len(on), 3))
    for j, k in enumerate(on):
        r = rows[k]
        ax = str(r.get("axis", "")).strip()
        if ax not in AXES:
            raise ProcedureError(f"{PROC}: dwell {k + 1}: field axis {ax!r} (axes: x, y, z)")
        B[j, AXES[ax]] = float(r.get("sign", 1.0)) * float(r.get("field", 0.0))
    return B


def _trend(y: np.ndarray, var: np.ndarray, off: list[int]) -> list[str]:
    out = []
    for a, b in zip(off, off[1:]):
        d, u = y[b] - y[a], math.sqrt(var[a] + var[b])
        if u > 0 and abs(d) > 2 * u:
            out.append(f"drift trend: baselines {a + 1} and {b + 1} differ by {d:.3g} rad/s "
                       f"(U = {2 * u:.3g}); the bracketing removes a linear trend only")
            break
    return out


@register_estimator(PROC, outputs=OUTPUTS, columns=COLUMNS, params=PARAMS)
def gyro_magnetic(rows, *, torquer_scale: float | None = None,
                  torquer_scale_u: float = 0.0, coil_radius: float | None = None,
                  dut_radius: float | None = None, uniformity: float | None = None) -> Estimate:
    """Field sensitivity vector s = d(drift)/dB in case axes, the even term, the shift of each
    field state (the largest magnitude), from bracketed torque-feedback dwells or test
    rotations (then also the harmonic shifts dC1..dC4 per state)."""
    rows = list(rows)
    if torquer_scale is None or torquer_scale == 0:
        raise ProcedureError(f"{PROC} needs the torquer conversion torquer_scale (rad/s/A)")
    i = np.array([float(r["i_tm"]) for r in rows])
    ui = np.array([float(r.get("i_tm_u", 0.0) or 0.0) for r in rows])
    y = torquer_scale * i
    absolute = bool(np.all(ui > 0))
    var = (torquer_scale * ui) ** 2 if absolute else np.ones(len(rows))
    n = np.array([float(r.get("n") or 0) for r in rows])
    if absolute and np.all(n > 0):
        # one gyro, one noise: the per-sample variance pooled over every dwell (each dwell's
        # own batch-means u has few degrees of freedom; k = 2 would under-cover)
        var = float(np.mean(var * n)) / n
    groups = series(rows)
    H, rotation = harmonic_maps(rows, groups, var)
    heads = [rows[g[0]] for g in groups]
    Ls, on, warn = shifts(heads)
    B = field_vectors(heads, on)
    G0 = H[0]
    L = Ls @ G0  # dwell means -> shifts of C0
    X = np.column_stack([B, np.sum(B * B, axis=1)])
    names = ["mag_sens_bias_x", "mag_sens_bias_y", "mag_sens_bias_z", "mag_sens_bias_quad"]
    if np.linalg.matrix_rank(X / np.linalg.norm(X, axis=0).clip(1e-300)) < 4:
        X = X[:, :3]  # one polarity only: the even term is not separable
        warn.append("one polarity per axis: the even |B|^2 term is not determined (set 0)")
    if np.linalg.matrix_rank(X[:, :3]) < 3:
        raise ProcedureError(f"{PROC}: the field states span fewer than 3 non-coplanar "
                             "directions: the sensitivity vector is not determined")
    d = L @ y
    Cd = L @ np.diag(var) @ L.T
    W = np.linalg.inv(Cd)
    P = np.linalg.inv(X.T @ W @ X)
    G = P @ X.T @ W  # s = G d
    res = d - X @ (G @ d)
    dof = len(d) - X.shape[1]
    scale = 1.0
    if not absolute:
        if dof <= 0:
            raise ProcedureError(f"{PROC}: without per-dwell uncertainties (i_tm_u) the "
                                 "states leave no degrees of freedom")
        scale = float(res @ W @ res) / dof
    b = Builder(PROC)
    m = len(d)
    Ms = [L] + ([Ls @ H[j] for j in range(1, 5)] if rotation else [])
    M = np.vstack(Ms)
    zv = M @ y
    b.add_base(zv, M @ np.diag(var) @ M.T * scale, dof=None if absolute else dof)
    if torquer_scale_u:
        b.add_covB(zv / torquer_scale, torquer_scale_u ** 2)
    # the field's relative error over the gyro (rectangular): s scales with 1/kappa
    delta = nonuniformity(coil_radius, dut_radius)
    kz = b.add_base([1.0], [0.0], [delta ** 2 / 3]).start
    for k, n in enumerate(names[:X.shape[1]]):
        pw = 2 if k == 3 else 1
        b.out(n, OUTPUTS[n], lambda z, k=k, pw=pw: float((G @ z[:m])[k]) / z[kz] ** pw)
    if X.shape[1] == 3:
        b.out("mag_sens_bias_quad", OUTPUTS["mag_sens_bias_quad"], lambda z: 0.0)
    b.out("mag_sens_bias_max", "rad/s/T",
          lambda z: float(np.linalg.norm((G @ z[:m])[:3])) / z[kz])
    Bmax = float(np.max(np.abs(B)))
    for s in STATES:
        ax, pol = AXES[s[0]], 1.0 if s[1] == "p" else -1.0
        js = [j for j in range(len(on)) if abs(B[j, ax] - pol * Bmax) <= 1e-9 * Bmax]
        if js:
            b.out(f"mag_shift_bias_{s}", "rad/s", lambda z, j=js[-1]: float(z[j]))
            for h in range(1, 5 if rotation else 1):
                b.out(f"mag_dC{h}_{s}", "rad/s", lambda z, j=js[-1] + h * m: float(z[j]))
    s_hat = G @ d
    nrm = float(np.linalg.norm(s_hat[:3]))
    b.extra["max_direction"] = [float(v / nrm) for v in s_hat[:3]] if nrm > 0 else None
    b.extra["states"] = [{"B": [float(v) for v in B[j]], "shift": float(d[j]),
                          **({"dC": [float(zv[j + h * m]) for h in range(1, 5)]}
                             if rotation else {})} for j in range(len(on))]
    b.extra["test_rotation"] = rotation
    b.extra["field_uniformity"] = {"nonuniformity": delta, "needed": uniformity,
                                   "coil_radius": coil_radius, "dut_radius": dut_radius}
    if uniformity and delta > uniformity:
        b.flag("field_not_uniform")
        warn.append(f"the coils' field varies by {delta:.3g} (relative) over the gyro "
                    f"({dut_radius:g} m in coils of radius {coil_radius:g} m), more than the "
                    f"{uniformity:.3g} the test needs: use larger coils or centre the gyro")
    b.residuals = res
    if dof > 0:
        b.stat_params.append(stat_param("rms_residual", float(np.sqrt(res @ res / dof)), dof,
                                        "rad/s"))
    off = [k for k, r in enumerate(heads) if str(r.get("phase")).strip() == "off"]
    ys = G0 @ y
    vs = np.einsum("ij,j,ij->i", G0, var, G0)
    b.warnings.extend(warn + _trend(ys, vs if absolute else np.zeros(len(heads)), off))
    return b.estimate()

"""``gyro.centrifuge``: the nine drift coefficients of a floated SDF gyro on a centrifuge.

Torque feedback on the fixture stage of the arm (textbook §3.5). Each dwell is the
mean torquer current at one (orientation, level w, stage angle); its specific force on the case
axes comes from the arm kinematics (f = g up + w inward, turned by the stage), so any stage sense
or mount works (direct least squares). With two or more nonzero levels kII and kSS separate; with one,
``symmetric_bearing`` (kII = -kSS) is needed. The Earth rate through the turning input axis
averages out only over whole revolutions: its residue for an unknown arm phase is carried as a
per-dwell Type B variance. Extra: Fourier C0..C4 per orientation and level and the closed forms.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl import kinematics as K
from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from . import _drift_fit as D
from . import _floated as F

PROC = "gyro.centrifuge"
ALL9 = list(F.NAMES)
SYM8 = [n for n in F.NAMES if n != "g2_II"]
#: orientation tag -> (body x direction, body y direction) on the arm (mount words)
MOUNTS = {"up": ("spin", "inward"), "down": ("anti_spin", "inward")}

COLUMNS = {
    "orientation": Column("'up' (OA along the spin axis) or 'down' (turned 180 deg about IA)"),
    "level": Column("centripetal acceleration w = omega^2 R of the dwell", "acceleration", True),
    "angle": Column("fixture-stage angle about the spin axis", "angle", True),
    "i_tm": Column("mean torquer current", "current", True),
    "n": Column("samples in the dwell (else dwell / sample)", "dimensionless"),
    "spin_rate_sq": Column("mean squared measured arm rate (else the tagged level)",
                           "dimensionless")}
PARAMS = {
    "latitude": Param("site latitude [rad]", "angle"),
    "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
    "radius": Param("radius from the spin axis to the gyro's centre of mass [m]", "length"),
    "torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]", "torquer_scale"),
    "torquer_scale_u": Param("its standard uncertainty [rad/s/A], default 0", "torquer_scale"),
    "dwell": Param("record length per dwell [s] (the Earth-rate residue)", "time"),
    "sample": Param("sample interval [s], default 0.1", "time"),
    "symmetric_bearing": "kII = -kSS (needed with a single level), default false"}


def _mount(tag: str) -> np.ndarray:
    key = str(tag).strip()
    if key not in MOUNTS:
        raise ProcedureError(f"{PROC}: unknown orientation {tag!r} (orientations: up, down)")
    x, y = MOUNTS[key]
    return K.triad(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
                   np.array(K.ARM_DIRECTIONS[x]), np.array(K.ARM_DIRECTIONS[y]))


def achieved(r: Mapping[str, Any], radius: float | None) -> float:
    """The level a dwell achieved: w = omega_meas^2 R (the row's mean squared measured spin
    rate), else its tagged level."""
    if radius and r.get("spin_rate_sq") is not None and float(r.get("level", 0.0)) > 0:
        return float(r["spin_rate_sq"]) * radius
    return float(r.get("level", 0.0))


def geometry(rows: Sequence[Mapping[str, Any]], g: float, radius: float | None):
    """Mean f on case axes and the known arm rate about the IA per dwell, from the tagged
    orientation, the achieved level and the stage angle (the arm kinematics of the rig: stage
    about the spin axis, f = g up + w inward)."""
    f, w = [], []
    R = radius or 1.0
    for r in rows:
        lvl = achieved(r, radius)
        rate = math.sqrt(lvl / R) if lvl > 0 else 0.0
        C = _mount(r.get("orientation"))
        fb, _wb, _ = K.centrifuge_pose(rate, 0.0, R, 0.0, C, g, 0.0,
                                       stage_angle=float(r.get("angle", 0.0)))
        f.append(fb)
        w.append(rate * float(C[2, 1]))  # the arm rate along the IA (0 when IA is radial)
    return np.array(f), np.array(w)


def earth_residue_var(rows, latitude: float, radius: float | None, dwell: float | None,
                      sample: float | None) -> np.ndarray:
    """Variance of the Earth-rate mean over a dwell for a uniform unknown arm phase: the input
    axis is horizontal and turns at omega, so e_I . Omega_E = U cos(lat) cos(psi)."""
    out = np.zeros(len(rows))
    if not dwell or not radius:
        return out
    A2 = (F.OMEGA_E * math.cos(latitude)) ** 2
    for k, r in enumerate(rows):
        lvl = float(r.get("level", 0.0))
        if lvl <= 0:
            continue
        om = math.sqrt(lvl / radius)
        if sample and sample > 0:
            n = int(r.get("n") or max(int(round(dwell / sample)), 1))
            s = math.sin(om * sample / 2)
            out[k] = A2 * (math.sin(n * om * sample / 2) ** 2 / (2 * n * n * s * s)
                           if abs(s) > 1e-12 else 0.5)
        else:
            x = om * dwell
            out[k] = A2 * (1 - math.cos(x)) / (x * x)
    return out


def _params(rows, symmetric: bool) -> list[str]:
    levels = {round(float(r.get("level", 0.0)), 9) for r in rows} - {0.0}
    if not symmetric and len(levels) < 2:
        raise ProcedureError(f"{PROC}: kII and kSS separate only with two or more nonzero "
                             f"levels (got {len(levels)}); add a level or set "
                             "symmetric_bearing: true")
    return SYM8 if symmetric else ALL9


def design(rows, gravity: float = F.G_N, radius: float | None = None,
           symmetric_bearing: bool = False, **_: Any):
    """Regressors of the planned dwells (for the checker's rank test)."""
    rows = list(rows)
    params = _params(rows, symmetric_bearing)
    f, _w = geometry(rows, gravity or F.G_N, radius)
    return F.regressors(f) @ F.basis(params, symmetric_bearing), list(params)


def closed_forms(rows, drift: np.ndarray, f: np.ndarray, g: float) -> dict[str, Any]:
    """E1 per orientation and level, and the closed forms of the spec per level (symmetric
    bearing); the stage sense is read from the geometry (f_S = sigma w sin a)."""
    out: dict[str, Any] = {"fourier": {}, "closed_form": {}}
    levels = sorted({float(r["level"]) for r in rows if float(r["level"]) > 0})
    for w in levels:
        C, sig = {}, {}
        for o in ("up", "down"):
            k = [j for j, r in enumerate(rows) if str(r.get("orientation")) == o
                 and abs(float(r["level"]) - w) < 1e-9 * w]
            if len(k) < 5:
                break
            a = np.array([float(rows[j]["angle"]) for j in k])
            try:
                C[o] = F.fourier(a, drift[k])[0]
            except ProcedureError:
                break
            # f_S = sigma w sin a: the sign from the geometry
            s = np.sin(a)
            sig[o] = float(np.sign(np.sum(f[k, 2] * s))) or 1.0
            out["fourier"][f"{o}@{w:.6g}"] = [float(c) for c in C[o]]
        if len(C) < 2:
            continue
        U, Dn = C["up"], C["down"]
        su, sd = sig["up"], sig["down"]
        cf = {"bias_plus_g2_mean": 0.5 * (U[0] + Dn[0]), "g_sens_O": (U[0] - Dn[0]) / (2 * g),
              "g_sens_S": (su * U[1] + sd * Dn[1]) / (2 * w),
              "g2_OS": (su * U[1] - sd * Dn[1]) / (2 * g * w),
              "g_sens_I": (U[2] + Dn[2]) / (2 * w), "g2_IO": (U[2] - Dn[2]) / (2 * g * w),
              "g2_IS": (su * U[3] + sd * Dn[3]) / (w * w),
              "g2_II_minus_SS": (U[4] + Dn[4]) / (w * w)}
        cf["g2_II"] = cf["g2_II_minus_SS"] / 2  # symmetric bearing
        cf["g2_SS"] = -cf["g2_II"]
        out["closed_form"][f"{w:.6g}"] = cf
    return out


@register_estimator(PROC, outputs={n: F.UNITS[n] for n in ALL9}, columns=COLUMNS,
                    params=PARAMS, design=design)
def centrifuge(rows, *, latitude: float | None = None, gravity: float = F.G_N,
               radius: float | None = None, torquer_scale: float | None = None,
               torquer_scale_u: float = 0.0, dwell: float | None = None,
               sample: float | None = 0.1, symmetric_bearing: bool = False) -> Estimate:
    """All nine drift coefficients from centrifuge dwells (weighted LS on the mean specific
    force; kII and kSS separately with two or more levels)."""
    rows = list(rows)
    if latitude is None:
        raise ProcedureError(f"{PROC} needs the site latitude (rig file [site] latitude)")
    if not rows:
        raise ProcedureError(f"{PROC}: no dwells")
    g = gravity or F.G_N
    params = _params(rows, symmetric_bearing)
    f, known = geometry(rows, g, radius)
    X9 = F.regressors(f)
    X = X9 @ F.basis(params, symmetric_bearing)
    i = np.array([float(r["i_tm"]) for r in rows])
    # the batch-means u of a dwell sees the Earth rate turning with the arm as scatter: the
    # dwell variance is estimated from the residuals instead, beside the Earth-rate residue
    ui = np.zeros(len(rows))
    extra = earth_residue_var(rows, latitude, radius, dwell, sample)
    b, drift = D.fit(PROC, i, ui, known, X, params, torquer_scale=torquer_scale,
                     torquer_scale_u=torquer_scale_u, extra_var=extra, g=g,
                     component=True)
    idx = {p: j for j, p in enumerate(params)}
    for n in ALL9:
        if n == "g2_II" and symmetric_bearing:
            b.out(n, F.UNITS[n], lambda z, k=idx["g2_SS"]: -z[k])
        else:
            b.out(n, F.UNITS[n], idx[n])
    b.extra.update(closed_forms(rows, drift, f, g))
    b.extra["levels"] = sorted({float(r["level"]) for r in rows})
    b.extra["earth_residue_u"] = [float(math.sqrt(v)) for v in extra]
    return b.estimate()

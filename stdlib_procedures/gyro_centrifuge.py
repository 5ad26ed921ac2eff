"""``gyro.centrifuge``: the nine drift coefficients of a floated SDF gyro on a centrifuge.

Torque feedback on the fixture stage of the arm (textbook §3.5). Each dwell is the
mean torquer current at one (orientation, level w, stage angle); its specific force on the case
axes comes from the arm kinematics (f = g up + w inward, turned by the stage), so any stage sense
or mount works (direct least squares). With two or more nonzero levels kII and kSS separate; with one,
``symmetric_bearing`` (kII = -kSS) is needed. The Earth rate through the turning input axis
averages out over whole revolutions sampled evenly (the checker makes each dwell that: a whole
number of revolutions at the commanded rate, a whole number of samples); what the achieved arm rate
leaves of it for an unknown arm phase is carried as a per-dwell Type B variance. Extra: Fourier C0..C4 per orientation and level and the closed forms.

Direction reversal (``sense`` -1 dwells: the arm turning the other way): the specific force is
the same, the arm rate leaking through an IA tilt out of the plane perpendicular to the spin
axis changes sign, so one more parameter per orientation run both ways, ``leak_tilt_<o>``
(sin of that tilt), separates it from the g-dependent drift; the leaked rate per level is
omega_c * leak_tilt. A measured tilt ``ia_tilt`` enters the geometry (the arm and the vertical
Earth rate it leaks are subtracted); the guard flags ``tilt_exceeds_budget`` when the arm rate
it leaks exceeds 10 x ``resolution`` and the direction was not reversed.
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
                           "dimensionless"),
    "sense": Column("arm rotation sense: 1, or -1 reversed (default 1)", "dimensionless")}
PARAMS = {
    "latitude": Param("site latitude [rad]", "angle"),
    "gravity": Param("site gravity [m/s^2], default 9.80665", "acceleration"),
    "radius": Param("radius from the spin axis to the gyro's centre of mass [m]", "length"),
    "torquer_scale": Param("torquer conversion S_TM = -k_TM/H [rad/s/A]", "torquer_scale"),
    "torquer_scale_u": Param("its standard uncertainty [rad/s/A], default 0", "torquer_scale"),
    "dwell": Param("record length per dwell [s] (the Earth-rate residue)", "time"),
    "sample": Param("sample interval [s], default 0.1", "time"),
    "symmetric_bearing": "kII = -kSS (needed with a single level), default false",
    "ia_tilt": Param("measured tilt of the IA toward the spin axis [rad] (the mount turned "
                     "about the stage's tangential axis), default 0", "angle"),
    "resolution": Param("target drift resolution [rad/s]: the arm rate the measured tilt leaks "
                        "must stay below 10 x it unless the direction is reversed", "angular_rate")}
LEAKS = {"up": "leak_tilt_up", "down": "leak_tilt_down"}
GUARD_FACTOR = 10.0


def _mount(tag: str, tilt: float = 0.0) -> np.ndarray:
    """C_b^stage of an orientation, turned by ``tilt`` about the stage's tangential axis."""
    key = str(tag).strip()
    if key not in MOUNTS:
        raise ProcedureError(f"{PROC}: unknown orientation {tag!r} (orientations: up, down)")
    x, y = MOUNTS[key]
    C = K.triad(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
                np.array(K.ARM_DIRECTIONS[x]), np.array(K.ARM_DIRECTIONS[y]))
    return K.rot((0.0, 1.0, 0.0), tilt) @ C if tilt else C


def sense(r: Mapping[str, Any]) -> float:
    s = r.get("sense")
    if s is None or s == "":
        return 1.0
    v = float(s)
    if v not in (1.0, -1.0):
        raise ProcedureError(f"{PROC}: sense {s!r} (1, or -1 for the reversed direction)")
    return v


def achieved(r: Mapping[str, Any], radius: float | None) -> float:
    """The level a dwell achieved: w = omega_meas^2 R (the row's mean squared measured spin
    rate), else its tagged level."""
    if radius and r.get("spin_rate_sq") is not None and float(r.get("level", 0.0)) > 0:
        return float(r["spin_rate_sq"]) * radius
    return float(r.get("level", 0.0))


def arm_rates(rows, radius: float | None) -> np.ndarray:
    """Signed arm rate omega_c = sense sqrt(w / R) per dwell (0 at rest)."""
    R = radius or 1.0
    return np.array([sense(r) * math.sqrt(achieved(r, radius) / R)
                     if achieved(r, radius) > 0 else 0.0 for r in rows])


def geometry(rows: Sequence[Mapping[str, Any]], g: float, radius: float | None,
             tilt: float = 0.0, latitude: float | None = None):
    """Mean f on case axes and the known rate about the IA per dwell, from the tagged
    orientation, the achieved level, the sense and the stage angle (the arm kinematics of the
    rig: stage about the spin axis, f = g up + w inward), with the measured IA tilt: the arm
    rate and the vertical Earth rate along the tilted IA."""
    f, w = [], []
    R = radius or 1.0
    up = F.OMEGA_E * math.sin(latitude) if latitude is not None else 0.0
    for r, rate in zip(rows, arm_rates(rows, radius)):
        C = _mount(r.get("orientation"), tilt)
        fb, _wb, _ = K.centrifuge_pose(rate, 0.0, R, 0.0, C, g, 0.0,
                                       stage_angle=float(r.get("angle", 0.0)))
        f.append(fb)
        w.append((rate + up) * float(C[2, 1]))  # spin-axis rates along the IA (0 if radial)
    return np.array(f), np.array(w)


def reversed_orientations(rows) -> list[str]:
    """Orientations with dwells in both senses at one nonzero level (the leak separates)."""
    seen: dict[tuple[str, float], set[float]] = {}
    for r in rows:
        lvl = round(float(r.get("level", 0.0)), 9)
        if lvl > 0:
            seen.setdefault((str(r.get("orientation")).strip(), lvl), set()).add(sense(r))
    return [o for o in MOUNTS if any(k[0] == o and len(v) == 2 for k, v in seen.items())]


def leak_columns(rows, radius: float | None, orients: list[str]) -> np.ndarray:
    """Regressors of the leak parameters: the signed arm rate in the dwells of each orientation."""
    om = arm_rates(rows, radius)
    tags = [str(r.get("orientation")).strip() for r in rows]
    return np.column_stack([[om[k] if tags[k] == o else 0.0 for k in range(len(rows))]
                            for o in orients]) if orients else np.zeros((len(rows), 0))


def earth_residue_var(rows, latitude: float, radius: float | None, dwell: float | None,
                      sample: float | None) -> np.ndarray:
    """Variance of the Earth-rate mean over a dwell for a uniform unknown arm phase: the input
    axis is horizontal and turns at omega, so e_I . Omega_E = U cos(lat) cos(psi).

    The checker makes a dwell on the spinning arm a whole number of revolutions of the
    commanded rate, sampled at ``window / n`` (a whole number of samples): the point samples
    then sum the turning Earth rate to zero, and what is left comes from the achieved rate
    differing from the commanded one (``spin_rate_sq``)."""
    out = np.zeros(len(rows))
    if not dwell or not radius:
        return out
    A2 = (F.OMEGA_E * math.cos(latitude)) ** 2
    for k, r in enumerate(rows):
        lvl = float(r.get("level", 0.0))
        if lvl <= 0:
            continue
        om_cmd = math.sqrt(lvl / radius)
        om = math.sqrt(achieved(r, radius) / radius)
        rev = 2 * math.pi / om_cmd
        window = max(1, math.ceil(dwell / rev - 1e-9)) * rev
        if sample and sample > 0:
            n = int(r.get("n") or max(math.floor(window / sample + 1e-9), 1))
            h = window / n
            s = math.sin(om * h / 2)
            out[k] = A2 * (math.sin(n * om * h / 2) ** 2 / (2 * n * n * s * s)
                           if abs(s) > 1e-12 else 0.5)
        else:
            x = om * window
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
           symmetric_bearing: bool = False, ia_tilt: float = 0.0, **_: Any):
    """Regressors of the planned dwells (for the checker's rank test)."""
    rows = list(rows)
    params = _params(rows, symmetric_bearing)
    f, _w = geometry(rows, gravity or F.G_N, radius, ia_tilt or 0.0)
    orients = reversed_orientations(rows)
    X = np.column_stack([F.regressors(f) @ F.basis(params, symmetric_bearing),
                         leak_columns(rows, radius, orients)])
    return X, list(params) + [LEAKS[o] for o in orients]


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


def tilt_guard(b, rows, radius: float | None, tilt: float, latitude: float,
               resolution: float | None, reversed_: list[str]) -> None:
    """The IA-tilt guard: the arm and Earth rates the measured tilt leaks into the reading,
    ``tilt_exceeds_budget`` and a warning when the arm rate leaked exceeds 10 x the target
    resolution in an orientation run one way only."""
    om = float(np.max(np.abs(arm_rates(rows, radius)), initial=0.0))
    arm = om * abs(math.sin(tilt))
    earth = F.OMEGA_E * abs(math.sin(latitude) * math.sin(tilt))
    one_way = [o for o in MOUNTS if o not in reversed_
               and any(str(r.get("orientation")).strip() == o for r in rows)]
    b.extra["tilt_leakage"] = {"ia_tilt": float(tilt), "arm_rate": arm, "earth_rate": earth,
                               "resolution": resolution, "reversed": list(reversed_)}
    if resolution and arm > GUARD_FACTOR * resolution and one_way:
        b.flag("tilt_exceeds_budget")
        b.warnings.append(
            f"the measured IA tilt {tilt:.3g} rad leaks {arm:.3g} rad/s of arm rate (and "
            f"{earth:.3g} rad/s of Earth rate) into the reading, above {GUARD_FACTOR:g} x the "
            f"resolution {resolution:.3g} rad/s, in orientation(s) {', '.join(one_way)} run one "
            "way only: re-align the IA, reverse the direction or counter-rotate the stage")


@register_estimator(PROC, outputs={**{n: F.UNITS[n] for n in ALL9},
                                   **{v: "rad" for v in LEAKS.values()}},
                    columns=COLUMNS, params=PARAMS, design=design)
def centrifuge(rows, *, latitude: float | None = None, gravity: float = F.G_N,
               radius: float | None = None, torquer_scale: float | None = None,
               torquer_scale_u: float = 0.0, dwell: float | None = None,
               sample: float | None = 0.1, symmetric_bearing: bool = False,
               ia_tilt: float = 0.0, resolution: float | None = None) -> Estimate:
    """All nine drift coefficients from centrifuge dwells (weighted LS on the mean specific
    force; kII and kSS separately with two or more levels; the arm-rate leak per orientation
    when the direction was reversed)."""
    rows = list(rows)
    if latitude is None:
        raise ProcedureError(f"{PROC} needs the site latitude (rig file [site] latitude)")
    if not rows:
        raise ProcedureError(f"{PROC}: no dwells")
    g = gravity or F.G_N
    tilt = float(ia_tilt or 0.0)
    params = _params(rows, symmetric_bearing)
    f, known = geometry(rows, g, radius, tilt, latitude)
    X9 = F.regressors(f)
    orients = reversed_orientations(rows)
    X = np.column_stack([X9 @ F.basis(params, symmetric_bearing),
                         leak_columns(rows, radius, orients)])
    params = list(params) + [LEAKS[o] for o in orients]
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
    om = arm_rates(rows, radius)
    leak_rate = {}
    for o in orients:
        b.out(LEAKS[o], "rad", idx[LEAKS[o]])
        z = b.z[idx[LEAKS[o]]]
        for w in sorted({float(r["level"]) for r, s in zip(rows, om) if s and
                         str(r.get("orientation")).strip() == o}):
            rate = math.sqrt(w / (radius or 1.0))
            leak_rate[f"{o}@{w:.6g}"] = float(rate * z)
    b.extra["leak_rate"] = leak_rate
    # the g-dependent drift with the leak removed: what the closed forms see
    drift = drift - X[:, len(params) - len(orients):] @ b.z[len(params) - len(orients):]
    tilt_guard(b, rows, radius, tilt, latitude, resolution, orients)
    b.extra.update(closed_forms(rows, drift, f, g))
    b.extra["levels"] = sorted({float(r["level"]) for r in rows})
    b.extra["earth_residue_u"] = [float(math.sqrt(v)) for v in extra]
    return b.estimate()

"""Influence-quantity estimators of a single accelerometer on the dividing head (mount S_z).

``accel.supply_sensitivity``: the two-position test at each supply voltage, then
u_0(V) = u_0,nom + s_u0 (V - V_nom) and k_x(V) = k_x,nom + s_k (V - V_nom).
``emc.accel_helmholtz``: the two-position test before, with and after a field held fixed in body
axes along ±x, ±y, ±z: Δu_0 = u_0^on - (u_0^before + u_0^after)/2, likewise Δk; the odd part
per axis gives the bias sensitivity s_B (m/s² per T) and the scale-factor sensitivity r_B (1/T).
Readings: ``u`` (+ ``u_u``) with the specific force ``f_x`` (or the head ``angle`` tag); tags
``supply`` (V) and ``repeat`` ('drift' for the closing nominal repeat), or ``phase``
('before' / 'on' / 'after'), ``axis`` ('x', 'y', 'z'), ``sign`` (+1 / -1) and ``field`` (T).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder
from ._rows import G_N, check_rows, readings, specific_force

_COMMON = {
    "gravity": Param("site gravity g [m/s^2], default 9.80665", "acceleration"),
    "unit": "output unit of the channel, default 'V'",
}
_COLS = {
    "u": Column("channel mean", "channel", True),
    "u_u": Column("standard uncertainty of the mean", "channel", True),
    "angle": Column("head angle of the mount S_z (or the f_* columns)", "angle"),
    "f_x": Column("nominal specific force along the IA", "acceleration"),
}


def _pairs(rows, gravity: float, proc: str, keys: Sequence[str]):
    """Readings, their u, f_x and the group key of every row; each group is one tumble."""
    f = specific_force(rows, proc, gravity, "S_z")[:, 0]
    y, u = readings(rows, "u", proc)
    if u is None:
        raise ProcedureError(f"{proc} needs the reading uncertainties (column 'u_u')")
    groups: dict[tuple, list[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(tuple(r.get(k) for k in keys), []).append(i)
    return y, u, f, groups


def _tumble_maps(groups: Mapping[tuple, list[int]], f: np.ndarray, u: np.ndarray, n: int,
                 proc: str) -> dict[tuple, np.ndarray]:
    """Per group, the 2 x n weighted-LS map y -> (u_0, k_x) of u = u_0 + k_x f_x."""
    maps = {}
    for key, idx in groups.items():
        A = np.column_stack([np.ones(len(idx)), f[idx]])
        if len(idx) < 2 or np.linalg.matrix_rank(A) < 2:
            raise ProcedureError(f"{proc}: the readings of {key} do not have the IA up and "
                                 "down (two positions 180 deg apart)")
        w = 1.0 / u[idx] ** 2
        M = np.linalg.solve(A.T @ (A * w[:, None]), (A * w[:, None]).T)
        full = np.zeros((2, n))
        full[:, idx] = M
        maps[key] = full
    return maps


def _base(b: Builder, y: np.ndarray, u: np.ndarray) -> slice:
    return b.add_base(y, np.diag(u ** 2))


# --------------------------------------------------------------------------- supply

@register_estimator(
    "accel.supply_sensitivity",
    outputs={"bias_x": "V", "scale_factor_x": "V/(m/s^2)", "supply_sens_bias": "V/V",
             "supply_sens_sf": "V/(m/s^2)/V", "supply_sens_sf_rel": "1/V",
             "ratiometric_error_bias": "1", "ratiometric_error_sf": "1", "drift_bias_x": "V"},
    columns={**_COLS, "supply": Column("supply voltage of the reading", "voltage", True),
             "repeat": Column("'drift' for the closing repeat at the nominal supply")},
    params={**_COMMON, "nominal": Param("nominal supply V_nom [V], default the first level",
                                        "voltage")})
def supply_sensitivity(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N,
                       nominal: float = 0.0, unit: str = "V") -> Estimate:
    """u_0 and k_x per supply level (two-position test), then the LS lines in V - V_nom:
    s_u0, s_k and s_k,rel = s_k / k_x,nom; the ratiometric errors are the spreads of u_0/V and
    k_x/V (0 for a ratiometric part); the closing nominal repeat gives the drift."""
    proc = "accel.supply_sensitivity"
    rows = check_rows(rows, proc, 4)
    y, u, f, groups = _pairs(rows, gravity, proc, ("supply", "repeat"))
    maps = _tumble_maps(groups, f, u, len(y), proc)
    main = [k for k in groups if k[1] != "drift"]
    V = np.array([float(k[0]) for k in main])
    if len(set(V)) < 2:
        raise ProcedureError(f"{proc} needs at least 2 supply levels; got {sorted(set(V))}")
    V_nom = float(nominal) if nominal else float(V[0])
    b = Builder(proc)
    sy = _base(b, y, u)
    P = np.stack([maps[k] for k in main])  # (levels, 2, n)
    X = np.column_stack([np.ones(len(V)), V - V_nom])
    # weights of the per-level fits from the readings' u (fixed, so the maps stay linear)
    var = np.einsum("lkn,n->lk", P ** 2, u ** 2)
    L = [np.linalg.solve(X.T @ (X / var[:, j, None]), (X / var[:, j, None]).T) for j in (0, 1)]

    def level(z, j):
        return P[:, j, :] @ z[sy]

    def line(z, j):
        return L[j] @ level(z, j)

    b.out("bias_x", unit, lambda z: line(z, 0)[0])
    b.out("scale_factor_x", f"{unit}/(m/s^2)", lambda z: line(z, 1)[0])
    b.out("supply_sens_bias", f"{unit}/V", lambda z: line(z, 0)[1])
    b.out("supply_sens_sf", f"{unit}/(m/s^2)/V", lambda z: line(z, 1)[1])
    b.out("supply_sens_sf_rel", "1/V", lambda z: line(z, 1)[1] / line(z, 1)[0])

    def spread(z, j):
        r = level(z, j) / V
        return float((r.max() - r.min()) / abs(r.mean()))

    b.out("ratiometric_error_bias", "1", lambda z: spread(z, 0))
    b.out("ratiometric_error_sf", "1", lambda z: spread(z, 1))
    drift = [k for k in groups if k[1] == "drift"]
    if drift:
        first = next(k for k in main if float(k[0]) == float(drift[0][0]))
        D = maps[drift[-1]][0] - maps[first][0]
        b.out("drift_bias_x", unit, lambda z: float(D @ z[sy]))
        d, ud = float(D @ y), float(np.sqrt((D ** 2) @ u ** 2))
        if abs(d) > 2 * ud:
            b.flag("drift")
    b.extra["levels"] = [{"supply": float(v), "bias_x": float(maps[k][0] @ y),
                          "scale_factor_x": float(maps[k][1] @ y)} for v, k in zip(V, main)]
    if len(set(V)) == 2:
        b.warnings.append("two supply levels: a finite difference, no residual check")
    return b.estimate()


# --------------------------------------------------------------------------- Helmholtz

_AX = "xyz"


@register_estimator(
    "emc.accel_helmholtz",
    outputs={**{f"mag_sens_bias_{a}": "m/s^2/T" for a in _AX},
             **{f"mag_sens_sf_{a}": "1/T" for a in _AX},
             **{f"mag_shift_bias_{a}{s}": "V" for a in _AX for s in ("p", "n")},
             **{f"mag_shift_sf_{a}{s}": "V/(m/s^2)" for a in _AX for s in ("p", "n")},
             "mag_sens_bias_quad": "m/s^2/T^2"},
    columns={**_COLS, "phase": Column("'before', 'on' or 'after'", None, True),
             "axis": Column("field axis 'x', 'y' or 'z' (body)", None, True),
             "sign": Column("+1 or -1: the field along +axis or -axis", "dimensionless", True),
             "field": Column("field magnitude", "magnetic_field", True)},
    params=_COMMON)
def accel_helmholtz(rows: Sequence[Mapping[str, Any]], *, gravity: float = G_N,
                    unit: str = "V") -> Estimate:
    """Per direction and level: Δu_0 and Δk (on minus the mean of before and after) and the
    drift; per axis the odd part of ±d gives s_B = Δu_0/(k B) (m/s² per T) and r_B = Δk/(k B)
    (1/T), with k the mean of the before/after scale factors; the even part gives s_BB."""
    proc = "emc.accel_helmholtz"
    rows = check_rows(rows, proc, 6)
    y, u, f, groups = _pairs(rows, gravity, proc, ("axis", "sign", "field", "phase"))
    maps = _tumble_maps(groups, f, u, len(y), proc)
    b = Builder(proc)
    sy = _base(b, y, u)
    sets: dict[tuple, dict[str, np.ndarray]] = {}
    for (ax, sg, B, ph), M in maps.items():
        sets.setdefault((str(ax), float(sg), float(B)), {})[str(ph)] = M
    for key, s in sets.items():
        if set(s) != {"before", "on", "after"}:
            raise ProcedureError(f"{proc}: field {key[1]:+g} {key[0]} at {key[2]:g} T needs "
                                 "'before', 'on' and 'after' readings")

    def delta(z, key, j):
        s = sets[key]
        return float((s["on"][j] - 0.5 * (s["before"][j] + s["after"][j])) @ z[sy])

    def kref(z, key):
        s = sets[key]
        return float(0.5 * (s["before"][1] + s["after"][1]) @ z[sy])

    drifts = []
    top: dict[tuple, float] = {}
    for ax, sg, B in sets:
        top[(ax, sg)] = max(B, top.get((ax, sg), 0.0))
        d = sets[(ax, sg, B)]["after"][0] - sets[(ax, sg, B)]["before"][0]
        drifts.append((float(d @ y), float(np.sqrt((d ** 2) @ u ** 2))))
    for (ax, sg), B in top.items():
        name = f"{ax}{'p' if sg > 0 else 'n'}"
        b.out(f"mag_shift_bias_{name}", unit, lambda z, k=(ax, sg, B): delta(z, k, 0))
        b.out(f"mag_shift_sf_{name}", f"{unit}/(m/s^2)", lambda z, k=(ax, sg, B): delta(z, k, 1))
    quads = []
    for ax in _AX:
        pairs = [(B, (ax, 1.0, B), (ax, -1.0, B)) for (a, sg, B) in sets
                 if a == ax and sg > 0 and (ax, -1.0, B) in sets]
        if not pairs:
            continue
        B, kp, kn = max(pairs)

        def odd(z, j, kp=kp, kn=kn, B=B):
            k = 0.5 * (kref(z, kp) + kref(z, kn))
            return (delta(z, kp, j) - delta(z, kn, j)) / (2 * B * k)

        b.out(f"mag_sens_bias_{ax}", "m/s^2/T", lambda z, o=odd: o(z, 0))
        b.out(f"mag_sens_sf_{ax}", "1/T", lambda z, o=odd: o(z, 1))
        quads.append((kp, kn, B))
    if quads:
        def even(z):
            vals = [(delta(z, kp, 0) + delta(z, kn, 0)) / (2 * B * B * 0.5 * (kref(z, kp)
                                                                         + kref(z, kn)))
                    for kp, kn, B in quads]
            return float(np.mean(vals))

        b.out("mag_sens_bias_quad", "m/s^2/T^2", even)
    if any(abs(d) > 2 * ud for d, ud in drifts):
        b.flag("remanence_or_drift")
    worst = max(drifts, key=lambda x: abs(x[0]))
    b.extra["drift_bias_max"] = worst[0]
    if not quads:
        b.warnings.append("no direction measured both ways: sensitivities need ±d")
    return b.estimate()


__all__ = ["accel_helmholtz", "supply_sensitivity"]

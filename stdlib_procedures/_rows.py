"""Reading rows: columns, tags, nominal kinematics and the weighting rule shared by estimators.

Row conventions are those of ``inertest_dsl.estimates``. Kinematics: the columns ``f_x, f_y,
f_z`` / ``omega_x, omega_y, omega_z`` are used when every row has them; otherwise they are derived
from the tags the stdlib plans write.
"""

from __future__ import annotations

from operator import itemgetter
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

OMEGA_E = 7.2921150e-5   # rad/s, conventions §7.2
G_N = 9.80665
AXES = "xyz"

# 6-position names (10-accelerometers §2.2) -> f^b / g, and position index -> (mount, head angle)
POSITION_NAMES = {"+x_up": (1, 0, 0), "-x_up": (-1, 0, 0), "+y_up": (0, 1, 0),
                  "-y_up": (0, -1, 0), "+z_up": (0, 0, 1), "-z_up": (0, 0, -1)}
POSITIONS_6 = {1: ("S_z", 270.0), 2: ("S_z", 90.0), 3: ("S_z", 180.0), 4: ("S_z", 0.0),
               5: ("S_y", 180.0), 6: ("S_y", 0.0)}


def deg(a: float) -> str:
    return f"{np.degrees(a):g} deg"


def check_rows(rows: Sequence[Mapping[str, Any]], proc: str, min_rows: int = 1) -> list:
    rows = list(rows)
    if len(rows) < min_rows:
        raise ProcedureError(f"{proc} needs at least {min_rows} readings; got {len(rows)}")
    return rows


def _num(v: Any) -> float | None:
    if v is None or (isinstance(v, str) and v.strip() == ""):
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x


def _floats(rows: Sequence[Mapping[str, Any]], key: str) -> np.ndarray | None:
    """The column as floats in one numpy conversion, or None when some value is not a number
    (then the per-value path gives the exact answer or message)."""
    try:
        return np.fromiter(map(itemgetter(key), rows), dtype=float, count=len(rows))
    except (KeyError, TypeError, ValueError, OverflowError):
        pass
    try:
        return np.array([r.get(key) for r in rows], dtype=float)
    except (TypeError, ValueError, OverflowError):
        return None


def columns(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> np.ndarray | None:
    """The columns ``keys`` of every row as one (n, k) float array in one conversion, or None
    when some row lacks one or holds something that is not a finite number (the per-column
    functions then give the exact answer or message)."""
    if not rows:
        return None
    get = itemgetter(*keys)
    try:
        X = np.array([get(r) for r in rows], dtype=float)
    except (KeyError, TypeError, ValueError, OverflowError):
        return None
    if X.shape != (len(rows), len(keys)) or not np.isfinite(X).all():
        return None
    return X


def triad_readings(rows: Sequence[Mapping[str, Any]], pre: str, proc: str):
    """:func:`readings` of the channels ``pre + x``, ``pre + y``, ``pre + z``: (ys, us)."""
    ch = [pre + j for j in AXES]
    X = columns(rows, ch + [c + "_u" for c in ch])
    if X is not None and not (X[:, 3:] <= 0).any():
        Xt = np.ascontiguousarray(X.T)
        return list(Xt[:3]), list(Xt[3:])
    if X is None and not any(c + "_u" in r for r in rows for c in ch):
        X = columns(rows, ch)
        if X is not None:
            return list(np.ascontiguousarray(X.T)), [None, None, None]
    got = [readings(rows, c, proc) for c in ch]
    return [y for y, _ in got], [u for _, u in got]


def has(rows: Sequence[Mapping[str, Any]], *keys: str) -> bool:
    """True when every row has a number in every ``key``."""
    if not rows:
        return False
    for k in keys:
        if _num(rows[0].get(k)) is None:
            return False
        fast = _floats(rows, k)
        if fast is not None and fast.ndim == 1 and not np.any(np.isnan(fast)):
            continue      # None converts to NaN: a NaN goes the per-value way
        if not all(_num(r.get(k)) is not None for r in rows):
            return False
    return True


def col(rows: Sequence[Mapping[str, Any]], key: str, proc: str) -> np.ndarray:
    fast = _floats(rows, key)
    if fast is not None and fast.ndim == 1 and np.all(np.isfinite(fast)):
        return fast
    out = []
    for i, r in enumerate(rows):
        x = _num(r.get(key))
        if x is None or not np.isfinite(x):
            raise ProcedureError(f"{proc} needs a finite number in column '{key}' of every reading; "
                                 f"reading {i + 1} has {r.get(key)!r}")
        out.append(x)
    return np.array(out)


def readings(rows: Sequence[Mapping[str, Any]], ch: str, proc: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Channel means and their standard uncertainties (None when ``<ch>_u`` is absent)."""
    y = col(rows, ch, proc)
    u = _floats(rows, ch + "_u")
    if u is None or u.ndim != 1 or not np.all(np.isfinite(u)):
        if not has(rows, ch + "_u"):
            return y, None
        u = col(rows, ch + "_u", proc)
    if np.any(u <= 0):
        raise ProcedureError(f"{proc}: column '{ch}_u' must be positive")
    return y, u


def weighting(u: np.ndarray | None, n: int, p: int, proc: str, mode: str = "auto",
              policy: str = "accel") -> tuple[np.ndarray | None, bool]:
    """Weights and absolute flag. ``policy='accel'``: relative weights
    when n - p >= 3, else absolute; ``policy='absolute'``: absolute whenever u is
    given. Without u the fit is unweighted with sigma from the residuals."""
    if mode not in ("auto", "absolute", "relative"):
        raise ProcedureError(f"{proc}: weights must be 'auto', 'absolute' or 'relative'; got {mode!r}")
    if u is None:
        if mode == "absolute":
            raise ProcedureError(f"{proc}: absolute weights need the reading uncertainty columns '<ch>_u'")
        if n - p <= 0:
            raise ProcedureError(f"{proc} needs the reading uncertainty columns '<ch>_u' when there "
                                 f"are no residual degrees of freedom ({n} readings, {p} parameters)")
        return None, False
    with np.errstate(over="ignore", divide="ignore"):
        w = 1.0 / u**2
    if not np.all(np.isfinite(w)):  # u**2 underflows: 1e-170 V is no uncertainty a meter gives
        raise ProcedureError(f"{proc}: a reading uncertainty of {np.min(u):g} is too small to "
                             f"weight the fit (its inverse square overflows)")
    if mode == "absolute":
        return w, True
    if mode == "relative":
        if n - p <= 0:
            raise ProcedureError(f"{proc}: relative weights need n > p; got {n} readings, {p} parameters")
        return w, False
    if policy == "absolute":
        return w, True
    return w, n - p < 3


# --------------------------------------------------------------------------- geometry

def _rx(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


# mounting -> (C_b^l at theta = 0, elementary rotation about the spindle body axis)
# A: x north, z up; B: y north, z up; C: z north, y up (30-imu §2.1). Single-accelerometer mounts
# (10-accelerometers §2.2): S_z = body z along the head axis, y up; S_y = body y along it, z up.
_MOUNTS = {
    "A": (np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float), _rx),
    "B": (np.eye(3), _ry),
    "C": (np.array([[-1, 0, 0], [0, 0, 1], [0, 1, 0]], float), _rz),
}
_MOUNTS["S_z"] = _MOUNTS["C"]
_MOUNTS["S_y"] = _MOUNTS["B"]


def mount_orientation(mounting: str, angle: float, proc: str) -> np.ndarray:
    """C_b^l for a dividing-head mounting at head angle ``angle`` (body-fixed rotation)."""
    key = str(mounting).strip()
    if key not in _MOUNTS:
        raise ProcedureError(f"{proc}: unknown mounting {mounting!r} (expected one of "
                             f"{', '.join(sorted(_MOUNTS))})")
    C0, rot = _MOUNTS[key]
    return C0 @ rot(angle)


def up_north(mounting: str, angle: float, proc: str) -> tuple[np.ndarray, np.ndarray]:
    C = mount_orientation(mounting, angle, proc)
    return C[2].copy(), C[1].copy()


def _mounted_force(rows: Sequence[Mapping[str, Any]], proc: str, gravity: float,
                   default_mount: str | None) -> np.ndarray | None:
    """f^b from the tags mounting + angle, one rotation per distinct attitude; None when some
    row lacks them (the per-row path then names it)."""
    mounts = [r.get("mounting", default_mount) for r in rows]
    ang = _floats(rows, "angle")
    if ang is None or ang.ndim != 1 or not np.all(np.isfinite(ang)) or any(m is None for m in mounts):
        return None
    mu, mi = np.unique(np.array(mounts, dtype=object).astype(str), return_inverse=True)
    au, ai = np.unique(ang, return_inverse=True)
    code = mi.ravel().astype(np.int64) * au.size + ai.ravel()
    cu, ci = np.unique(code, return_inverse=True)
    F = np.array([gravity * up_north(str(mu[c // au.size]), float(au[c % au.size]), proc)[0]
                  for c in cu])
    return F[ci.ravel()]


def specific_force(rows: Sequence[Mapping[str, Any]], proc: str, gravity: float,
                   default_mount: str | None = None, positions: bool = False) -> np.ndarray:
    """f^b (n x 3, m/s^2) per reading: columns f_x..f_z, else tags (``position`` when
    ``positions``; else ``mounting`` + ``angle``, ``default_mount`` when no mounting tag)."""
    X = columns(rows, ("f_x", "f_y", "f_z"))
    if X is not None:
        return X
    if has(rows, "f_x", "f_y", "f_z"):
        return np.column_stack([col(rows, "f_" + a, proc) for a in AXES])
    if not positions:
        fast = _mounted_force(rows, proc, gravity, default_mount)
        if fast is not None:
            return fast
    out = []
    seen: dict[tuple[str, float], np.ndarray] = {}   # a plan visits few attitudes, many times
    for i, r in enumerate(rows):
        pos = r.get("position")
        if positions and pos is not None and str(pos).strip() in POSITION_NAMES:
            out.append(gravity * np.array(POSITION_NAMES[str(pos).strip()], float))
            continue
        if positions and pos is not None and _num(pos) is not None and int(_num(pos)) in POSITIONS_6:
            m, a = POSITIONS_6[int(_num(pos))]
            out.append(gravity * up_north(m, np.radians(a), proc)[0])
            continue
        mount = r.get("mounting", default_mount)
        ang = _num(r.get("angle"))
        if mount is None or ang is None:
            need = "'position' or " if positions else ""
            raise ProcedureError(f"{proc}: reading {i + 1} has neither the columns f_x, f_y, f_z nor "
                                 f"the tags {need}'mounting' and 'angle' (rad)")
        key = (str(mount), ang)
        if key not in seen:
            seen[key] = gravity * up_north(str(mount), ang, proc)[0]
        out.append(seen[key])
    return np.array(out)


def earth_rate_body(up: np.ndarray, north: np.ndarray, latitude: float) -> np.ndarray:
    return OMEGA_E * (np.cos(latitude) * north + np.sin(latitude) * up)


def angular_rate(rows: Sequence[Mapping[str, Any]], proc: str, latitude: float | None) -> np.ndarray:
    """Mean inertial rate in body axes (n x 3, rad/s): columns omega_x..z, else tags ``axis`` +
    ``rate`` (vertical table, +axis up, whole revolutions: (rate + Omega_E sin lat) e_axis; a
    leading '-' means the axis points down), else static ``mounting`` + ``angle`` (Earth rate)."""
    X = columns(rows, ("omega_x", "omega_y", "omega_z"))
    if X is not None:
        return X
    if has(rows, "omega_x", "omega_y", "omega_z"):
        return np.column_stack([col(rows, "omega_" + a, proc) for a in AXES])
    if latitude is None:
        raise ProcedureError(f"{proc} needs the parameter 'latitude' (rad) for the Earth-rate "
                             "regressor when the rows have no omega_x, omega_y, omega_z columns")
    out = []
    for i, r in enumerate(rows):
        ax = r.get("axis")
        if ax is not None:
            s = str(ax).strip().lower()
            sign = -1.0 if s.startswith("-") else 1.0
            s = s.lstrip("+-")
            rate = _num(r.get("rate"))
            if s not in ("x", "y", "z") or rate is None:
                raise ProcedureError(f"{proc}: reading {i + 1} needs tag 'axis' in x/y/z (optionally "
                                     f"'-x' for axis down) and a numeric tag 'rate' (rad/s); got "
                                     f"axis={ax!r}, rate={r.get('rate')!r}")
            e = np.zeros(3)
            e["xyz".index(s)] = sign
            out.append((rate + OMEGA_E * np.sin(latitude)) * e)
            continue
        mount, ang = r.get("mounting"), _num(r.get("angle"))
        if mount is None or ang is None:
            raise ProcedureError(f"{proc}: reading {i + 1} has neither omega_x..z nor the tags "
                                 "'axis' + 'rate' or 'mounting' + 'angle'")
        up, north = up_north(str(mount), ang, proc)
        out.append(earth_rate_body(up, north, latitude))
    return np.array(out)


def series_labels(rows: Sequence[Mapping[str, Any]], key: str) -> list[str]:
    return [str(r.get(key, "")).strip() for r in rows]

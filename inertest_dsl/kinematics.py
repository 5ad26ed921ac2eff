"""Frames and kinematics: rotations, TRIAD, positioner chains, f^b, ω^b.

ENU level frame, active right-handed rotations, C_b^l maps body to level.
"""

from __future__ import annotations

import math

import numpy as np

EARTH_RATE = 7.2921150e-5  # rad/s

DIRECTIONS = {
    "up": (0.0, 0.0, 1.0), "down": (0.0, 0.0, -1.0),
    "north": (0.0, 1.0, 0.0), "south": (0.0, -1.0, 0.0),
    "east": (1.0, 0.0, 0.0), "west": (-1.0, 0.0, 0.0),
}
BODY_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def rot(axis: np.ndarray | tuple[float, float, float], angle: float) -> np.ndarray:
    """Rodrigues: active rotation by ``angle`` about unit vector ``axis``."""
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) * c + (1.0 - c) * np.outer(n, n) + s * k


def direction(name: str, latitude: float | None = None) -> np.ndarray | None:
    """ENU unit vector of a direction token (``north``, ``up``, ``polar_north`` ...; the
    directions of grammar/README.md), or None if unknown."""
    if name in DIRECTIONS:
        return np.array(DIRECTIONS[name])
    if latitude is None:
        latitude = 0.0
    c, s = math.cos(latitude), math.sin(latitude)
    return {"polar_north": np.array([0.0, c, s]), "polar_south": np.array([0.0, -c, -s]),
            "equatorial_up": np.array([0.0, -s, c])}.get(name)


def body_axis(name: str, negative: bool = False) -> np.ndarray | None:
    v = BODY_AXES.get(name)
    if v is None:
        return None
    return -np.array(v) if negative else np.array(v)


def triad(b1: np.ndarray, b2: np.ndarray, l1: np.ndarray, l2: np.ndarray) -> np.ndarray:
    """C mapping body vectors b1, b2 onto l1, l2 (both pairs orthogonal)."""
    B = np.column_stack([b1, b2, np.cross(b1, b2)])
    L = np.column_stack([l1, l2, np.cross(l1, l2)])
    return L @ B.T


def orthogonal(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    return abs(float(np.dot(a, b))) <= tol * np.linalg.norm(a) * np.linalg.norm(b)


def chain(axes: list[np.ndarray], angles: list[float], C_b_p: np.ndarray,
          C_t_l: np.ndarray | None = None) -> np.ndarray:
    """C_b^l = C_t^l R(e1, φ1) ... R(en, φn) C_b^p."""
    C = np.eye(3) if C_t_l is None else np.array(C_t_l)
    for e, phi in zip(axes, angles):
        C = C @ rot(e, phi)
    return C @ C_b_p


def specific_force_body(C_b_l: np.ndarray, gravity: float) -> np.ndarray:
    """Static specific force in body axes: f^b = g u^b, u^b = third row of C_b^l."""
    return gravity * np.asarray(C_b_l)[2, :]


def earth_rate_level(latitude: float) -> np.ndarray:
    return EARTH_RATE * np.array([0.0, math.cos(latitude), math.sin(latitude)])


def body_rate(C_b_l: np.ndarray, C_b_p: np.ndarray, axes: list[np.ndarray], angles: list[float],
              rates: list[float], latitude: float) -> np.ndarray:
    """ω_ib^b = C_l^b ω_ie^l + table-induced rate."""
    w = C_b_l.T @ earth_rate_level(latitude)
    n = len(axes)
    table = np.zeros(3)
    for k in range(n):
        R_after = np.eye(3)
        for j in range(k + 1, n):
            R_after = R_after @ rot(axes[j], angles[j])
        table += rates[k] * (R_after.T @ np.asarray(axes[k], dtype=float))
    return w + C_b_p.T @ table


def solve_single_axis_up(e: np.ndarray, C_b_p: np.ndarray, up_body: np.ndarray,
                         C_t_l: np.ndarray | None = None, eps: float = 1e-6) -> float | None:
    """Head angle that puts body vector ``up_body`` up, or None."""
    Ct = np.eye(3) if C_t_l is None else C_t_l
    w = Ct.T @ np.array([0.0, 0.0, 1.0])
    v = C_b_p @ (up_body / np.linalg.norm(up_body))
    e = e / np.linalg.norm(e)
    if abs(float(e @ v) - float(e @ w)) > eps:
        return None
    vp = v - (e @ v) * e
    wp = w - (e @ w) * e
    if np.linalg.norm(vp) < eps:  # along the axis: any angle works
        return 0.0
    return math.atan2(float(e @ np.cross(vp, wp)), float(vp @ wp))


def rot_batch(axis, angles: np.ndarray) -> np.ndarray:
    """Rodrigues for many angles about one axis: shape (n, 3, 3)."""
    e = np.asarray(axis, dtype=float)
    e = e / np.linalg.norm(e)
    c, s = np.cos(angles), np.sin(angles)
    k = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
    return (c[:, None, None] * np.eye(3) + (1.0 - c)[:, None, None] * np.outer(e, e)
            + s[:, None, None] * k)


def default_chain(n_axes: int, axis: tuple[float, float, float]) -> list[np.ndarray]:
    """Axes of a positioner's default chain at zero, outermost first."""
    if n_axes == 2:
        return [np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])]
    if n_axes == 3:
        return [np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])]
    return [np.asarray(axis, dtype=float)]


def pose_batch(axes: list[np.ndarray], angles: np.ndarray, rates: np.ndarray, C_b_p: np.ndarray,
               gravity: float, latitude: float,
               C_t_l: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """f^b and ω_ib^b for n samples of the axis angles and rates, shapes (n, n_axes) -> (n, 3).

    The formulas of :func:`chain`, :func:`specific_force_body` and :func:`body_rate`, vectorised.
    """
    angles = np.atleast_2d(np.asarray(angles, dtype=float))
    n = angles.shape[0]
    rates = np.broadcast_to(np.asarray(rates, dtype=float), angles.shape)
    Rs = [rot_batch(e, angles[:, k]) for k, e in enumerate(axes)]
    C = np.broadcast_to(np.eye(3) if C_t_l is None else C_t_l, (n, 3, 3))
    for R in Rs:
        C = C @ R
    C = C @ C_b_p
    f = gravity * C[:, 2, :]
    w = np.einsum("nji,j->ni", C, earth_rate_level(latitude))  # C_l^b ω_ie^l
    table = np.zeros((n, 3))
    R_after = np.broadcast_to(np.eye(3), (n, 3, 3))
    for k in range(len(axes) - 1, -1, -1):  # R_after_k = R_{k+1} ... R_n
        if np.any(rates[:, k]):
            table += rates[:, k:k + 1] * np.einsum("nji,j->ni", R_after,
                                                   np.asarray(axes[k], dtype=float))
        R_after = Rs[k] @ R_after
    return f, w + table @ C_b_p  # + (C_b^p)^T table, row-vector form


def mean_kinematics(axes: list[np.ndarray], angles: np.ndarray, rates: np.ndarray,
                    C_b_p: np.ndarray, gravity: float, latitude: float,
                    C_t_l: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Time means of f^b and ω_ib^b over samples of the axis angles and rates (n, n_axes)."""
    f, w = pose_batch(axes, angles, rates, C_b_p, gravity, latitude, C_t_l)
    return f.mean(axis=0), w.mean(axis=0)


def solve_orientation(axes: list[np.ndarray], C_b_p: np.ndarray, targets: list[tuple[np.ndarray, np.ndarray]],
                      start: list[float], tol: float = 1e-9) -> list[float] | None:
    """Axis angles that bring body vectors onto level directions.

    ``targets`` are (body vector, level direction) pairs: one pair is a gravity-only target,
    two pairs a full orientation. Damped Gauss-Newton from the current pose and a few other
    starts; among the solutions the one with the smallest total travel. None if unreachable.
    """
    from scipy.optimize import least_squares

    n = len(axes)
    if n == 0 or not targets:
        return None
    # 'lm' needs at least as many residuals as variables: a gravity-only target (3 residuals)
    # on a 4- or 5-axis chain is under-determined; zero rows leave the solution unchanged
    pad = np.zeros(max(0, n - 3 * len(targets)))

    def residual(phi: np.ndarray) -> np.ndarray:
        C = chain(axes, list(phi), C_b_p)
        return np.concatenate([C @ b - l for b, l in targets] + [pad])

    if len(start) != n:
        raise ValueError(f"{len(start)} start angles for a chain of {n} axes")
    starts = [np.asarray(start, dtype=float)]
    for k in range(4):
        starts.append(np.asarray(start, dtype=float) + np.full(n, k * np.pi / 2))
        starts.append(np.full(n, (k - 1.5) * np.pi / 2))
    best = None
    for x0 in starts:
        sol = least_squares(residual, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm")
        if np.max(np.abs(residual(sol.x))) > tol ** 0.5 * 1e-2:
            continue
        phi = np.asarray(start) + np.angle(np.exp(1j * (sol.x - np.asarray(start))))  # nearest turn
        travel = float(np.sum(np.abs(phi - np.asarray(start))))
        if best is None or travel < best[0] - 1e-12:
            best = (travel, phi)
    return None if best is None else [float(x) for x in best[1]]


# ---------------------------------------------------------------- centrifuge (conventions §8)

#: arm-frame directions of a mount on a centrifuge arm: (r, t, s) = (outward, along motion, spin)
ARM_DIRECTIONS = {
    "inward": (-1.0, 0.0, 0.0), "outward": (1.0, 0.0, 0.0),
    "along_motion": (0.0, 1.0, 0.0), "against_motion": (0.0, -1.0, 0.0),
    "spin": (0.0, 0.0, 1.0), "anti_spin": (0.0, 0.0, -1.0),
}


def arm_to_level(theta: float, tilt: float = 0.0) -> np.ndarray:
    """C_c^l of the arm frame at arm angle ``theta``; spin axis up, tilted by ``tilt`` about east."""
    C = rot((0.0, 0.0, 1.0), theta)
    return rot((1.0, 0.0, 0.0), tilt) @ C if tilt else C


def centrifuge_pose(rate: float, rate_dot: float, radius: float, theta: float,
                    C_b_c: np.ndarray, gravity: float, latitude: float, tilt: float = 0.0,
                    stage_angle: float = 0.0,
                    stage_rate: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f^b, ω_ib^b and C_b^l of a DUT on a centrifuge arm at ``radius`` (to its reference point).

    f^c = (-ω²R, ω̇R, 0) + g (C_c^l)ᵀ u_up (with the spin axis up: (-ω²R, ω̇R, g)), and
    ω^c = ω s + (C_c^l)ᵀ ω_ie^l; a stage on the arm turned by ``stage_angle`` about s at
    ``stage_rate`` (relative to the arm) carries the mount ``C_b_c``.
    """
    C_c_l = arm_to_level(theta, tilt)
    f_c = np.array([-rate * rate * radius, rate_dot * radius, 0.0])
    f_c += gravity * C_c_l[2, :]
    w_c = np.array([0.0, 0.0, rate]) + C_c_l.T @ earth_rate_level(latitude)
    S = rot((0.0, 0.0, 1.0), stage_angle) if stage_angle else np.eye(3)
    f_p = S.T @ f_c
    w_p = S.T @ w_c + np.array([0.0, 0.0, stage_rate])
    C_b_c = np.asarray(C_b_c, dtype=float)
    return C_b_c.T @ f_p, C_b_c.T @ w_p, C_c_l @ S @ C_b_c


def spin_rate_for(acceleration: float, radius: float) -> float:
    """ω = √(a/R), rad/s (never from a printed rpm)."""
    return math.sqrt(acceleration / radius)


def rpm(rate: float) -> float:
    """n = 60 ω / 2π."""
    return 60.0 * rate / (2.0 * math.pi)


def spin_table(levels: list[float], radius: float) -> list[tuple[float, float, float]]:
    """(a m/s², ω rad/s, n rpm) per centripetal level at ``radius``."""
    out = []
    for a in levels:
        w = spin_rate_for(a, radius)
        out.append((float(a), w, rpm(w)))
    return out

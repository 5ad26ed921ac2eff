"""Floated SDF gyro: drift regressors, test geometry and the two fits of ``gyro_floated``.

Case axes O = x, I = y, S = z. The drift model (no f_O^2 term)::

    w* = w0 + kO fO + kI fI + kS fS + kOS fO fS + kSS fS^2 + kIO fI fO + kII fI^2 + kIS fI fS

with f the specific force on the case axes (an axis pointing up reads +g).

*Servo mode* (crossing records): the table turns at ``a' = -(e_I . Omega_E + w*(f(a))) / G``
with ``G = e_I . t``; the time between two marks is ``dt_k = integral da / a'``. The fit is
the exact nonlinear least squares of the interval times (Gauss-Newton, Gauss-Legendre
quadrature per interval), so interval averaging and the harmonic-mean effect cost no bias.
*Torque feedback* (dwell records): ``w* = S_TM i - e_I . omega`` per dwell, weighted linear
least squares on the regressors of the mean specific force.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

OMEGA_E = 7.2921150e-5  # rad/s
G_N = 9.80665
NAMES = ("bias", "g_sens_O", "g_sens_I", "g_sens_S", "g2_OS", "g2_SS", "g2_IO", "g2_II",
         "g2_IS")
SYMBOL = dict(zip(NAMES, ("w0", "kO", "kI", "kS", "kOS", "kSS", "kIO", "kII", "kIS")))
UNITS = {"bias": "rad/s", **{n: "rad/s/(m/s^2)" for n in NAMES[1:4]},
         **{n: "rad/s/(m/s^2)^2" for n in NAMES[4:]}}
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(8)


def regressors(f: np.ndarray) -> np.ndarray:
    """[1, fO, fI, fS, fO fS, fS^2, fI fO, fI^2, fI fS] for rows of f (n, 3)."""
    f = np.atleast_2d(f)
    fO, fI, fS = f[:, 0], f[:, 1], f[:, 2]
    return np.column_stack([np.ones_like(fO), fO, fI, fS, fO * fS, fS * fS, fI * fO, fI * fI,
                            fI * fS])


def basis(params: Sequence[str], symmetric: bool) -> np.ndarray:
    """9 x p map from the fitted parameters to the nine coefficients (kII = -kSS if symmetric)."""
    M = np.zeros((9, len(params)))
    for j, p in enumerate(params):
        M[NAMES.index(p), j] = 1.0
        if symmetric and p == "g2_SS":
            M[NAMES.index("g2_II"), j] = -1.0
    return M


# ---------------------------------------------------------------- geometry
def _dirs(lat: float) -> dict[str, np.ndarray]:
    c, s = math.cos(lat), math.sin(lat)
    E, N, U = np.eye(3)
    p, q = np.array([0.0, c, s]), np.array([0.0, s, -c])
    return {"E": E, "W": -E, "N": N, "S": -N, "Up": U, "Dn": -U, "p": p, "-p": -p, "q": q,
            "-q": -q}


#: procedure -> position tag -> (O, I, S at table angle 0, table axis t), spec geometry
POSITIONS = {
    "gyro.servo_polar": {"S": ("E", "-p", "q", "-p"), "N": ("E", "p", "-q", "-p")},
    "gyro.servo_vertical": {"down": ("E", "Dn", "N", "Dn"), "up": ("E", "Up", "S", "Dn")},
    "gyro.servo_horizontal": {"S": ("E", "S", "Dn", "S")},
    "gyro.tf_polar": {"N": ("p", "E", "q", "-p"), "S": ("-p", "W", "q", "-p")},
    "gyro.tf_oa_vertical": {"down": ("Dn", "W", "N", "Up"), "up": ("Up", "E", "N", "Up")},
    "gyro.tf_oa_horizontal": {"W": ("N", "W", "Up", "Up"), "E": ("N", "E", "Dn", "Up")},
}


def position_geometry(proc: str, tag: Any, lat: float) -> tuple[np.ndarray, np.ndarray]:
    """(C_b^l at angle 0, table axis in ENU) of a named position of ``proc``."""
    table = POSITIONS[proc]
    key = str(tag).strip()
    if key not in table:
        raise ProcedureError(f"{proc}: unknown position {tag!r} (positions: "
                             f"{', '.join(table)})")
    d = _dirs(lat)
    o, i, s, t = table[key]
    return np.column_stack([d[o], d[i], d[s]]), d[t]


def row_geometry(row: Mapping[str, Any], proc: str, lat: float):
    """C0, t and the sensing axis of a crossing row: its own geometry, else the named position."""
    if all(f"C0_{i}{j}" in row for i in (1, 2, 3) for j in (1, 2, 3)):
        C0 = np.array([[float(row[f"C0_{i}{j}"]) for j in (1, 2, 3)] for i in (1, 2, 3)])
        t = np.array([float(row["t_e"]), float(row["t_n"]), float(row["t_u"])])
    else:
        C0, t = position_geometry(proc, row.get("position"), lat)
    return C0, t / np.linalg.norm(t), int(float(row.get("sense", 1)))


def rot(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """R(t, a) for many angles: (n, 3, 3)."""
    k = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    c, s = np.cos(a)[:, None, None], np.sin(a)[:, None, None]
    return c * np.eye(3) + (1 - c) * np.outer(t, t) + s * k


# ---------------------------------------------------------------- servo: crossing intervals
class Intervals:
    """The crossing intervals of one record with quadrature nodes and their kinematics."""

    def __init__(self, row: Mapping[str, Any], proc: str, lat: float, g: float) -> None:
        a = np.asarray(row.get("crossing_angle", []), dtype=float)
        t = np.asarray(row.get("crossing_t", []), dtype=float)
        if a.size != t.size or a.size < 2:
            raise ProcedureError(f"{proc}: a crossing record needs matching lists of at least "
                                 f"two mark angles and times; got {a.size} and {t.size}")
        o = np.argsort(t)
        a, t = a[o], t[o]
        if np.any(np.diff(t) <= 0):
            raise ProcedureError(f"{proc}: crossing times must increase")
        d = np.diff(a)
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ProcedureError(f"{proc}: the table reversed between crossings (marks "
                                 "not monotonic)")
        self.position = row.get("position")
        self.a, self.t = a, t
        self.dt = np.diff(t)
        C0, axis, sense = row_geometry(row, proc, lat)
        # quadrature nodes per interval
        lo, hi = a[:-1], a[1:]
        half = 0.5 * (hi - lo)
        nodes = (0.5 * (hi + lo))[:, None] + half[:, None] * _NODES[None, :]
        self.w = half[:, None] * _WEIGHTS[None, :]  # signed: da follows the motion
        R = rot(axis, nodes.ravel())
        C = R @ C0  # (m, 3, 3)
        self.f = g * C[:, 2, :]  # body specific force at each node
        e_I = C[:, :, sense]
        self.E = (e_I @ (OMEGA_E * np.array([0.0, math.cos(lat), math.sin(lat)]))).reshape(
            nodes.shape)
        self.G = float((C0[:, sense]) @ axis)
        self.X = regressors(self.f).reshape(nodes.shape + (9,))
        self.mid = 0.5 * (lo + hi)
        self.step = float(np.mean(np.abs(d)))
        if abs(self.G) < 1e-6:
            raise ProcedureError(f"{proc}: the input axis is perpendicular to the table axis in "
                                 f"position {self.position!r}: no servo measurement")

    def model(self, theta9: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Predicted interval times and their Jacobian on the nine coefficients."""
        den = self.E + self.X @ theta9  # e_I . Omega_E + w*
        inv = -self.G / den  # 1 / a'
        dt = np.sum(self.w * inv, axis=1)
        J = np.sum((self.w * self.G / den ** 2)[:, :, None] * self.X, axis=1)
        return dt, J

    def interval_drift(self) -> np.ndarray:
        """Per interval: w* = -(e_I . Omega_E) - G a', with a' = da / dt (midpoint rule)."""
        rate = np.diff(self.a) / self.dt
        E_mid = np.sum(self.w * self.E, axis=1) / np.sum(self.w, axis=1)
        return -E_mid - self.G * rate


def servo_fit(records: list[Intervals], M: np.ndarray, known: np.ndarray | None = None,
              jitter: float = 0.0, proc: str = "") -> dict[str, Any]:
    """Exact least squares of the interval times for theta9 = M p + known.

    Weights: interval i of duration dt at rate a' has variance s^2 dt / a'^2 (drift noise, an
    angle random walk; s^2 from the residuals) plus jitter^2 (2 on the diagonal, -1 between
    neighbours) for timestamp jitter.
    """
    known = np.zeros(9) if known is None else np.asarray(known, dtype=float)
    dt_obs = np.concatenate([r.dt for r in records])
    n, p = dt_obs.size, M.shape[1]
    if n <= p:
        raise ProcedureError(f"{proc}: {n} crossing intervals cannot determine {p} parameters")
    x = np.zeros(p)
    for _ in range(30):
        th = M @ x + known
        parts = [r.model(th) for r in records]
        dt = np.concatenate([q[0] for q in parts])
        J = np.vstack([q[1] for q in parts]) @ M
        if np.any(dt <= 0):
            raise ProcedureError(f"{proc}: the fitted drift would stop the table (no "
                                 "convergence); check the positions and crossing records")
        rate2 = (np.concatenate([np.abs(np.diff(r.a)) for r in records]) / dt) ** 2
        D = dt / rate2
        D = D / np.mean(D)
        sol, *_ = np.linalg.lstsq(J / np.sqrt(D)[:, None], (dt_obs - dt) / np.sqrt(D),
                                  rcond=None)
        x = x + sol
        if np.max(np.abs(sol) / (np.abs(x) + 1e-300)) < 1e-13 or np.allclose(sol, 0, atol=0):
            break
    th = M @ x + known
    parts = [r.model(th) for r in records]
    dt = np.concatenate([q[0] for q in parts])
    J = np.vstack([q[1] for q in parts]) @ M
    res = dt_obs - dt
    V_j = _jitter_cov(records) * jitter ** 2
    Dm = np.diag(D)

    def chi2(s2: float) -> tuple[float, np.ndarray]:
        V = s2 * Dm + V_j
        Vi = np.linalg.inv(V)
        cov = np.linalg.inv(J.T @ Vi @ J)
        # GLS residuals for the goodness of fit
        return float(res @ Vi @ res), cov

    dof = n - p
    s2_ols = float(res @ (res / D)) / dof
    if jitter <= 0:
        s2 = max(s2_ols, 1e-300)
        _, cov = chi2(s2)
    else:
        lo, hi = 0.0, max(s2_ols, 1e-30) * 4
        if chi2(1e-300 + 0.0)[0] <= dof:
            s2 = 0.0
        else:
            while chi2(hi)[0] > dof:
                hi *= 4
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if chi2(mid)[0] > dof:
                    lo = mid
                else:
                    hi = mid
            s2 = hi
        _, cov = chi2(max(s2, 1e-300))
    return {"x": x, "cov": cov, "residuals": res, "dof": dof, "theta9": th, "rms": float(
        np.sqrt(np.mean(res ** 2)))}


def _jitter_cov(records: list[Intervals]) -> np.ndarray:
    blocks = []
    for r in records:
        m = r.dt.size
        B = 2 * np.eye(m) - np.eye(m, k=1) - np.eye(m, k=-1)
        blocks.append(B)
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    k = 0
    for b in blocks:
        m = b.shape[0]
        out[k:k + m, k:k + m] = b
        k += m
    return out


# ---------------------------------------------------------------- E1: Fourier per position
def fourier(alpha: np.ndarray, y: np.ndarray, step: float | None = None) -> tuple:
    """C0..C4 of [1, sin a, cos a, sin 2a, cos 2a], sinc-corrected for interval means."""
    A = np.column_stack([np.ones_like(alpha), np.sin(alpha), np.cos(alpha), np.sin(2 * alpha),
                         np.cos(2 * alpha)])
    if A.shape[0] < 5 or np.linalg.matrix_rank(A) < 5:
        raise ProcedureError("the test-rotation fit needs at least 5 angles that determine all "
                             "five harmonics (0, 90, 180, 270 deg alone cannot: sin 2a = 0)")
    C, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ C
    dof = len(y) - 5
    s2 = float(r @ r) / dof if dof > 0 else 0.0
    cov = s2 * np.linalg.inv(A.T @ A)
    if step:
        s1 = math.sin(step / 2) / (step / 2)
        s2c = math.sin(step) / step
        k = np.array([1.0, s1, s1, s2c, s2c])
        C, cov = C / k, cov / np.outer(k, k)
    return C, cov


def confounded(X: np.ndarray, names: Sequence[str], g: float) -> list[str]:
    """Groups of proportional design columns as the combination the data determine
    (``w0 + g²·kII``), and the columns that are zero (``kIO: no data``)."""
    X = np.asarray(X, dtype=float)
    norms = np.linalg.norm(X, axis=0)
    out, used = [], set()
    for j in range(X.shape[1]):
        if norms[j] == 0:
            out.append(f"{SYMBOL.get(names[j], names[j])} (not excited)")
            used.add(j)
    for j in range(X.shape[1]):
        if j in used:
            continue
        group = [(j, 1.0)]
        for k in range(j + 1, X.shape[1]):
            if k in used or norms[k] == 0:
                continue
            c = float(X[:, k] @ X[:, j]) / float(X[:, j] @ X[:, j])
            if np.linalg.norm(X[:, k] - c * X[:, j]) <= 1e-9 * norms[k]:
                group.append((k, c))
                used.add(k)
        if len(group) > 1:
            out.append(" + ".join(_term(names[k], c, g) for k, c in group).replace("+ -", "- "))
    return out


def _term(name: str, c: float, g: float) -> str:
    sym = SYMBOL.get(name, name)
    if abs(c - 1) < 1e-9:
        return sym
    for label, val in (("g²", g * g), ("g", g)):
        r = c / val
        if abs(abs(r) - 1) < 1e-9:
            return ("-" if r < 0 else "") + f"{label}·{sym}"
        if abs(r) > 1e-3 and abs(r - round(r, 4)) < 1e-9:
            return f"{r:.4g}·{label}·{sym}"
    return f"{c:.6g}·{sym}"

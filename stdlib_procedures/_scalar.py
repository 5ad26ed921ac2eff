"""The scalar mode of ``imu.general_lsq``: one equation per observation from a vector magnitude.

Normalised outputs ``a_p = U_p / (S_j ref_p)`` (``ref`` = g, or |w| of the run), directions ``v_p``
(the up vector, or w/|w|), the bias regressor scaled by ``r_p = ref0 / ref_p`` (mixed magnitudes).
Linear form: ``y_p = (|a_p|^2 - 1)/2 = gamma(v_p) . theta`` with ``gamma = (v, v^2, v_x v_y,
v_x v_z, v_y v_z)`` and ``theta = (b, e, delta_1..3)``. Exact (Gauss-Newton) form: unknowns b and a
symmetric C with ``|a_p - b r_p|^2 = v_p^T C v_p``; reported through ``P = C^(1/2)``. Attitude-free
form: ``|T (a_p - b r_p)| = 1`` with T symmetric, ``P = T^-1``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from inertest_dsl.errors import ProcedureError

from . import stats
from ._rows import AXES

NAMES = ([f"bias_norm_{j}" for j in AXES] + [f"scale_factor_error_{j}" for j in AXES]
         + [f"misalignment_diff_{k}" for k in (1, 2, 3)])
_PAIRS = ((0, 1), (0, 2), (1, 2))
MAX_ITER = 20
STEP_TOL = 1e-13


def gamma(v: np.ndarray, r: np.ndarray | None = None) -> np.ndarray:
    """Rows gamma(v_p) (n x 9); the bias columns times ``r`` when given."""
    v = np.atleast_2d(np.asarray(v, float))
    # unit directions: components at rounding level (a 1e-17 "zero" of the nominal kinematics)
    # are zero, else their products would look like excitation of the cross terms
    v = np.where(np.abs(v) < 1e-12, 0.0, v)
    rb = np.ones(len(v)) if r is None else np.asarray(r, float)
    return np.column_stack([v * rb[:, None], v**2] + [v[:, a] * v[:, c] for a, c in _PAIRS])


def observability(v: np.ndarray) -> dict:
    return stats.observability(gamma(v), NAMES)


def null_space_text(rep: dict) -> str:
    rel = ["; ".join(" ".join(f"{c:+.3g} {n}" for n, c in row) for row in rep["null_space"])]
    return f"null space (adding t times these changes no |vector|): {rel[0]}" if rel[0] else ""


def _sym(c6: np.ndarray) -> np.ndarray:
    xx, yy, zz, xy, xz, yz = c6
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def _sqrtm(C: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(C)
    if np.any(w <= 0):
        raise ProcedureError("scalar calibration: the fitted matrix is not positive definite")
    return (V * np.sqrt(w)) @ V.T


def _params_from_P(P: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.concatenate([b, np.diag(P) - 1.0, [2 * P[0, 1], 2 * P[0, 2], 2 * P[1, 2]]])


@dataclass
class ScalarFit:
    linear: np.ndarray                     # (b, e, delta) of the linear form
    exact: np.ndarray | None               # the same from the exact form (None: not run)
    converged: bool = True
    iterations: int = 0
    residuals: np.ndarray = field(default_factory=lambda: np.zeros(0))
    notes: list[str] = field(default_factory=list)
    x: np.ndarray | None = None            # the Gauss-Newton unknowns at convergence


def _gauss_newton(resid, jac, x0: np.ndarray, w: np.ndarray):
    """Weighted GN with Levenberg-Marquardt damping when the cost rises."""
    sw = np.sqrt(w)
    x = x0.copy()
    cost = float(np.sum(w * resid(x) ** 2))
    lam = 0.0
    for it in range(1, MAX_ITER + 1):
        J = jac(x) * sw[:, None]
        r = resid(x) * sw
        H = J.T @ J
        g = J.T @ r
        while True:
            try:
                step = -np.linalg.solve(H + lam * np.diag(np.diag(H)), g)
            except np.linalg.LinAlgError:
                return x, False, it
            xn = x + step
            cn = float(np.sum(w * resid(xn) ** 2))
            if cn <= cost * (1 + 1e-12) or lam > 1e6:
                break
            lam = max(lam * 10, 1e-3)
        x, cost = xn, cn
        lam = lam / 10 if lam > 1e-3 else 0.0
        if np.max(np.abs(step)) < STEP_TOL:
            return x, True, it
    return x, False, MAX_ITER


def solve(a: np.ndarray, v: np.ndarray | None, r: np.ndarray, w: np.ndarray,
          variant: str = "exact", start: np.ndarray | None = None) -> ScalarFit:
    """Fit the normalised outputs ``a`` (n x 3); ``v`` None = attitude-free; ``start``: the
    Gauss-Newton unknowns of a nearby solve (the delta method's perturbed readings)."""
    a = np.asarray(a, float)
    n = len(a)
    if variant == "attitude_free":
        def resid(x):
            T = _sym(x[3:])
            d = (a - np.outer(r, x[:3])) @ T
            return 0.5 * (np.sum(d**2, axis=1) - 1.0)

        def jac(x):
            T = _sym(x[3:])
            e = a - np.outer(r, x[:3])
            d = e @ T
            Jb = -(d @ T) * r[:, None]
            cols = [d[:, k] * e[:, k] for k in range(3)]
            cols += [d[:, p] * e[:, q] + d[:, q] * e[:, p] for p, q in _PAIRS]
            return np.column_stack([Jb] + cols)

        x0 = np.array([0, 0, 0, 1, 1, 1, 0, 0, 0.0]) if start is None else start
        x, ok, it = _gauss_newton(resid, jac, x0, w)
        P = np.linalg.inv(_sym(x[3:]))
        p = _params_from_P(P, x[:3])
        return ScalarFit(p, p, ok, it, resid(x), x=x)
    G = gamma(v, r)
    y = 0.5 * (np.sum(a**2, axis=1) - 1.0)
    sw = np.sqrt(w)
    lin, *_ = np.linalg.lstsq(G * sw[:, None], y * sw, rcond=None)
    if variant == "linear":
        return ScalarFit(lin, None, True, 0, y - G @ lin)
    vv = np.column_stack([v**2, *[2 * v[:, p] * v[:, q] for p, q in _PAIRS]])

    def resid(x):
        d = a - np.outer(r, x[:3])
        return 0.5 * (np.sum(d**2, axis=1) - vv @ x[3:])

    def jac(x):
        d = a - np.outer(r, x[:3])
        return np.column_stack([-d * r[:, None], -0.5 * vv])

    e, dl = lin[3:6], lin[6:]
    x0 = np.concatenate([lin[:3], [1 + 2 * e[0], 1 + 2 * e[1], 1 + 2 * e[2]], dl]) \
        if start is None else start
    x, ok, it = _gauss_newton(resid, jac, x0, w)
    notes = [] if ok else [f"the exact scalar fit did not converge in {MAX_ITER} iterations"]
    try:
        ex = _params_from_P(_sqrtm(_sym(x[3:])), x[:3])
    except ProcedureError as err:
        ex, ok = lin.copy(), False
        notes.append(str(err))
    if n < 9:
        raise ProcedureError(f"scalar calibration needs at least 9 observations; got {n}")
    return ScalarFit(lin, ex, ok, it, resid(x), notes, x)

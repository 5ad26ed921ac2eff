"""A weighted linear fit kept as a linear map of the readings, for the delta method.

``LinearFit`` solves ``y = A0 c`` once (``stats.lsq_matrix``: rank check, weights, sigma-hat) and
keeps ``P`` with ``c = P y`` so that every output can be written as a function of the readings
and of the site gravity: a column that is a product of ``p`` specific-force components scales as
``g^p``, hence ``c_k(g) = (g0/g)^p_k (P y)_k``. Estimators put ``(y, g)`` in a
:class:`~stdlib_procedures._result.Builder` base and declare outputs as functions of it; the
Jacobian then carries Type A (readings) and Type B (``u(g)``) with all correlations.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from . import stats
from ._result import Builder


def _pinv_from_svd(U: np.ndarray, s: np.ndarray, Vt: np.ndarray) -> np.ndarray:
    """``np.linalg.pinv`` of the matrix whose thin SVD this is (same cut-off, same arithmetic):
    the fit's SVD is reused instead of a second one of the n x p design."""
    s = s.copy()
    large = s > 1e-15 * np.max(s, initial=0.0)      # pinv's default rcond
    s = np.divide(1, s, where=large, out=s)
    s[~large] = 0
    return Vt.T @ (s[:, None] * U.T)


class LinearFit:
    def __init__(self, proc: str, A0: np.ndarray, y: np.ndarray, names: Sequence[str],
                 weights: np.ndarray | None, absolute: bool,
                 powers: Sequence[int] | None = None, g0: float = 1.0) -> None:
        self.proc = proc
        self.names = list(names)
        try:
            self.res = stats.lsq_matrix(A0, y, weights=weights, absolute=absolute, names=names)
        except stats.RankDeficientError as e:
            raise ProcedureError(f"{proc}: the plan does not determine "
                                 f"{', '.join(e.report['unobservable'])} (rank {e.report['rank']} "
                                 f"of {len(self.names)})") from None
        n = A0.shape[0]
        w = np.ones(n) if weights is None else np.asarray(weights, float)
        sw = np.sqrt(w)
        d = np.linalg.norm(A0 * sw[:, None], axis=0)
        self.P = (_pinv_from_svd(*self.res.svd) / d[:, None]) * sw[None, :]
        self.res.svd = None           # its U is n x p: not kept
        scale = 1.0 if absolute else self.res.sigma_hat**2
        self.var_y = scale / w          # the readings' covariance is diagonal: kept as a vector
        self.dof = None if absolute else self.res.dof
        self.powers = np.zeros(len(self.names)) if powers is None else np.asarray(powers, float)
        self.g0 = g0

    @classmethod
    def from_solution(cls, proc: str, res: "stats.LsqResult", P: np.ndarray, w: np.ndarray,
                      absolute: bool, names: Sequence[str], powers: Sequence[int] | None,
                      g0: float) -> "LinearFit":
        """The fit whose ``stats.lsq_matrix`` result ``res`` and map ``P`` (``c = P y``) were
        computed elsewhere (the stacked triad solve): the attributes ``__init__`` gives."""
        self = cls.__new__(cls)
        self.proc, self.names, self.res, self.P = proc, list(names), res, P
        scale = 1.0 if absolute else res.sigma_hat**2
        self.var_y = scale / w
        self.dof = None if absolute else res.dof
        self.powers = np.zeros(len(self.names)) if powers is None else np.asarray(powers, float)
        self.g0 = g0
        return self

    @property
    def cov_y(self) -> np.ndarray:
        """The readings' covariance as a dense matrix (small fits; :attr:`var_y` is its diagonal)."""
        return np.diag(self.var_y)

    def coef(self, zy: np.ndarray, g: float | None = None) -> np.ndarray:
        key = (np.asarray(zy, float).tobytes(), g)
        if getattr(self, "_key", None) == key:
            return self._val
        c = self.P @ zy
        if g is not None:
            c = c * (self.g0 / g) ** self.powers
        self._key, self._val = key, c
        return c

    @property
    def sigma_hat(self) -> float | None:
        return self.res.sigma_hat

    @property
    def sigma_out(self) -> float | None:
        """Unweighted residual standard deviation sqrt(RSS/dof), in output units."""
        if getattr(self, "_sigma_out_of", None) is not self.res.residuals:
            r, d = self.res.residuals, self.res.dof
            self._sigma_out = float(np.sqrt(np.sum(r**2) / d)) if d > 0 else None
            self._sigma_out_of = r
        return self._sigma_out


def base_with_gravity(b: Builder, fits: Sequence[LinearFit], ys: Sequence[np.ndarray],
                      gravity: float, gravity_u: float) -> tuple[list[slice], int]:
    """Put the readings of each fit and the gravity into the builder base."""
    sl = [b.add_base(y, f.var_y, dof=f.dof) for f, y in zip(fits, ys)]
    gi = b.add_base([gravity], np.zeros((1, 1)), np.array([[gravity_u**2]])).start
    return sl, gi

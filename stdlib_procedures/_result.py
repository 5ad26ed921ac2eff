"""Helpers that turn numbers into :class:`Estimate` records.

* :func:`param` builds a ParameterEstimate and adds ``not_significant`` when |value| < 2u.
* :func:`jacobian` / :func:`propagate` do the delta method by central differences.
* :class:`Builder` collects outputs with Type A and Type B covariances, computes the
  Welch-Satterthwaite dof per output and assembles the Estimate.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import numpy as np

from inertest_dsl.estimates import Estimate, ParameterEstimate


def param(name: str, value: float, u: float, unit: str = "", dof: float | None = None,
          flags: Sequence[str] = ()) -> ParameterEstimate:
    """A parameter record; ``not_significant`` is added when |value| < 2u."""
    fl = list(dict.fromkeys(flags))
    if np.isfinite(u) and abs(value) < 2.0 * u and "not_significant" not in fl:
        fl.append("not_significant")
    return ParameterEstimate(name=name, value=float(value), u=float(u), unit=unit,
                             dof=None if dof is None else float(dof), flags=tuple(fl))


def jacobian(func: Callable[[np.ndarray], np.ndarray], z: np.ndarray,
             scale: np.ndarray | None = None) -> np.ndarray:
    """Central-difference Jacobian of ``func`` at ``z``; ``scale`` gives a typical size per input
    (e.g. its standard uncertainty) used to choose the step. Inputs with zero scale are skipped."""
    z = np.asarray(z, dtype=float)
    f0 = np.asarray(func(z), dtype=float)
    J = np.zeros((f0.size, z.size))
    sc = np.ones_like(z) if scale is None else np.asarray(scale, dtype=float)
    for k in range(z.size):
        if sc[k] == 0:
            continue
        h = max(1e-6 * abs(z[k]), 1e-4 * sc[k]) or 1e-8
        zp, zm = z.copy(), z.copy()
        zp[k] += h
        zm[k] -= h
        J[:, k] = (np.asarray(func(zp), dtype=float) - np.asarray(func(zm), dtype=float)) / (2 * h)
    return J


def ws_dof(uA2: float, dofA: float | None, uc2: float) -> float | None:
    """Welch-Satterthwaite effective dof with Type B terms of infinite dof."""
    if dofA is None or not np.isfinite(dofA) or uA2 <= 0:
        return None
    if dofA <= 0:
        return 0.0
    return float(uc2**2 / (uA2**2 / dofA))


class Builder:
    """Collects the base vector ``z`` (values, Type A and Type B covariance), then outputs that are
    functions of ``z``; ``estimate`` propagates by one Jacobian and assembles the record."""

    def __init__(self, procedure: str) -> None:
        self.procedure = procedure
        self.z: list[float] = []
        self.covA = np.zeros((0, 0))
        self.covB = np.zeros((0, 0))
        self.dofA: list[float | None] = []
        self.flags: list[str] = []
        self.warnings: list[str] = []
        self.extra: dict[str, Any] = {}
        self.residuals: np.ndarray = np.zeros(0)
        self._outs: list[tuple[str, str, Callable[[np.ndarray], float], tuple[str, ...]]] = []
        self.stat_params: list[ParameterEstimate] = []

    def add_base(self, values: Sequence[float], covA: np.ndarray, covB: np.ndarray | None = None,
                 dof: float | None = None) -> slice:
        """Append base quantities; returns their slice in ``z``."""
        v = np.asarray(values, dtype=float).ravel()
        k0, k = len(self.z), v.size
        self.z.extend(v.tolist())
        A = np.zeros((k0 + k, k0 + k))
        A[:k0, :k0] = self.covA
        A[k0:, k0:] = np.asarray(covA, dtype=float).reshape(k, k)
        B = np.zeros((k0 + k, k0 + k))
        B[:k0, :k0] = self.covB
        if covB is not None:
            B[k0:, k0:] = np.asarray(covB, dtype=float).reshape(k, k)
        self.covA, self.covB = A, B
        self.dofA.extend([dof] * k)
        return slice(k0, k0 + k)

    def add_covB(self, J: np.ndarray, u2: float) -> None:
        """Add a fully correlated Type B term ``J J^T u2`` (J: sensitivity of every base value)."""
        J = np.asarray(J, dtype=float).ravel()
        self.covB = self.covB + np.outer(J, J) * u2

    def out(self, name: str, unit: str, func: Callable[[np.ndarray], float] | int,
            flags: Sequence[str] = ()) -> None:
        """Declare output ``name`` = func(z) (or z[index] when ``func`` is an int)."""
        f = (lambda z, i=func: z[i]) if isinstance(func, (int, np.integer)) else func
        self._outs.append((name, unit, f, tuple(flags)))

    def flag(self, *flags: str) -> None:
        for f in flags:
            if f not in self.flags:
                self.flags.append(f)

    def names(self) -> list[str]:
        return [o[0] for o in self._outs]

    def values(self, z: np.ndarray | None = None) -> np.ndarray:
        zz = np.asarray(self.z if z is None else z, dtype=float)
        return np.array([float(f(zz)) for _, _, f, _ in self._outs])

    def estimate(self, per_flags: Mapping[str, Sequence[str]] | None = None,
                 dof_override: Mapping[str, float] | None = None) -> Estimate:
        z = np.asarray(self.z, dtype=float)
        cov = self.covA + self.covB
        scale = np.sqrt(np.clip(np.diag(cov), 0, None))
        J = jacobian(self.values, z, scale)
        vals = self.values(z)
        CA = J @ self.covA @ J.T
        CB = J @ self.covB @ J.T
        C = CA + CB
        # Type A dof: that of the base values (one LS per estimator; None = absolute weights)
        dofs = [d for d in self.dofA if d is not None]
        dofA = min(dofs) if dofs else None
        params: dict[str, ParameterEstimate] = {}
        for k, (name, unit, _, fl) in enumerate(self._outs):
            extra = tuple(per_flags.get(name, ())) if per_flags else ()
            dof = ws_dof(CA[k, k], dofA, C[k, k])
            if dof_override and name in dof_override:
                dof = dof_override[name]
            params[name] = param(name, vals[k], float(np.sqrt(max(C[k, k], 0.0))), unit, dof,
                                 fl + extra)
        for p in self.stat_params:
            params[p.name] = p
        return Estimate(procedure=self.procedure, parameters=params, covariance=C,
                        cov_names=tuple(self.names()), residuals=np.asarray(self.residuals),
                        flags=tuple(self.flags), warnings=tuple(self.warnings),
                        extra=dict(self.extra))


def stat_param(name: str, value: float, dof: int, unit: str) -> ParameterEstimate:
    """A residual statistic (sigma_hat, rms_residual) with u = value/sqrt(2 dof); no significance
    flag (it is not a model parameter and not in the covariance)."""
    u = value / np.sqrt(2.0 * dof) if dof > 0 else 0.0
    return ParameterEstimate(name=name, value=float(value), u=float(u), unit=unit,
                             dof=float(dof) if dof > 0 else None, flags=("statistic",))

"""Helpers that turn numbers into :class:`Estimate` records.

* :func:`param` builds a ParameterEstimate and adds ``not_significant`` when |value| < 2u.
* :func:`jacobian` / :func:`propagate` do the delta method by central differences.
* :class:`Builder` collects outputs with Type A and Type B covariances (block by block, exact
  gradients where an output declares one), computes the Welch-Satterthwaite dof per output and
  assembles the Estimate.
"""

from __future__ import annotations

from bisect import bisect_right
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


Segments = Sequence[tuple[int, np.ndarray]]


class Builder:
    """Collects the base vector ``z`` (values, Type A and Type B covariance), then outputs that are
    functions of ``z``; ``estimate`` propagates by one Jacobian and assembles the record.

    The base covariance is kept per :meth:`add_base` block (a 1-D block is a diagonal) plus the
    rank-one Type B terms of :meth:`add_covB`: never one dense (len z)^2 matrix. An output declared
    with ``jac`` (its exact gradient as segments ``(start, values)`` of ``z``) is propagated
    exactly; the others by central differences of that output alone.

    The dof of an output is by default Welch-Satterthwaite with the smallest Type A dof of the
    base (one least-squares fit per estimator). With ``block_dof`` each :meth:`add_base` block
    keeps its own dof (independent fits: a sweep up and a sweep down, two resonances), and an
    output's dof is u_c^4 / sum_b (u_b^4 / nu_b) over the blocks it depends on.
    """

    def __init__(self, procedure: str, block_dof: bool = False) -> None:
        self.procedure = procedure
        self.block_dof = block_dof
        self._ws_den: np.ndarray | None = None
        self._zparts: list[np.ndarray] = []
        self._nz = 0
        self._zcat: np.ndarray | None = None
        self._blocks: list[tuple[int, int, np.ndarray, np.ndarray | None]] = []
        self._rank1: list[tuple[np.ndarray, float]] = []
        self.dofA: list[float | None] = []
        self.flags: list[str] = []
        self.warnings: list[str] = []
        self.extra: dict[str, Any] = {}
        self.residuals: np.ndarray = np.zeros(0)
        self._outs: list[tuple[str, str, Callable[[np.ndarray], float], tuple[str, ...]]] = []
        self._jacs: list[Callable[[np.ndarray], Segments] | None] = []
        self.stat_params: list[ParameterEstimate] = []

    @property
    def z(self) -> np.ndarray:
        """The base values (read-only view; :meth:`add_base` appends)."""
        if self._zcat is None or self._zcat.size != self._nz:
            self._zcat = np.concatenate(self._zparts) if self._zparts else np.zeros(0)
            self._zcat.flags.writeable = False
        return self._zcat

    @staticmethod
    def _block(c: Any, k: int) -> np.ndarray:
        c = np.asarray(c, dtype=float)
        return c.ravel() if (c.ndim == 1 and k > 1) else c.reshape(k, k)

    def add_base(self, values: Sequence[float], covA: np.ndarray, covB: np.ndarray | None = None,
                 dof: float | None = None) -> slice:
        """Append base quantities; returns their slice in ``z``. ``covA`` / ``covB``: k x k, or
        a length-k vector for a diagonal covariance."""
        v = np.array(values, dtype=float).ravel()
        k0, k = self._nz, v.size
        self._zparts.append(v)
        self._nz += k
        self._blocks.append((k0, k, self._block(covA, k),
                             None if covB is None else self._block(covB, k)))
        self.dofA.extend([dof] * k)
        return slice(k0, k0 + k)

    def set_cov(self, sl: slice, covA: np.ndarray) -> None:
        """Replace the Type A covariance of the block ``sl`` that :meth:`add_base` returned
        (an estimator that solves with other weights than the readings' own variances)."""
        for n, (st, k, _, cB) in enumerate(self._blocks):
            if st == sl.start and k == sl.stop - sl.start:
                self._blocks[n] = (st, k, self._block(covA, k), cB)
                return
        raise ValueError(f"set_cov: no base block {sl}")

    def add_covB(self, J: np.ndarray, u2: float) -> None:
        """Add a fully correlated Type B term ``J J^T u2`` (J: sensitivity of every base value)."""
        J = np.asarray(J, dtype=float).ravel()
        if J.size != self._nz:
            raise ValueError(f"add_covB: {J.size} sensitivities for {self._nz} base values")
        self._rank1.append((J, float(u2)))

    def _dense(self, which: int) -> np.ndarray:
        n = self._nz
        M = np.zeros((n, n))
        for st, k, *cv in self._blocks:
            c = cv[which]
            if c is not None:
                M[st:st + k, st:st + k] = np.diag(c) if c.ndim == 1 else c
        if which == 1:
            for J, u2 in self._rank1:
                M += np.outer(J, J) * u2
        return M

    @property
    def covA(self) -> np.ndarray:
        """Type A covariance of the base as a dense matrix (for inspection; small bases only)."""
        return self._dense(0)

    @property
    def covB(self) -> np.ndarray:
        return self._dense(1)

    def _var(self) -> np.ndarray:
        d = np.zeros(self._nz)
        for st, k, *cv in self._blocks:
            for c in cv:
                if c is not None:
                    d[st:st + k] += c if c.ndim == 1 else np.diag(c)
        for J, u2 in self._rank1:
            d += J**2 * u2
        return d

    def out(self, name: str, unit: str, func: Callable[[np.ndarray], float] | int,
            flags: Sequence[str] = (), jac: Callable[[np.ndarray], Segments] | None = None) -> None:
        """Declare output ``name`` = func(z) (or z[index] when ``func`` is an int); ``jac(z)``
        gives its exact gradient as ``[(start, values), ...]`` segments of ``z``."""
        if isinstance(func, (int, np.integer)):
            i = int(func)
            f = (lambda z, i=i: z[i])
            jac = jac or (lambda z, i=i: [(i, np.ones(1))])
        else:
            f = func
        self._outs.append((name, unit, f, tuple(flags)))
        self._jacs.append(jac)

    def replace_out(self, name: str, func: Callable[[np.ndarray], float],
                    jac: Callable[[np.ndarray], Segments] | None = None) -> None:
        """Give the declared output ``name`` another function of ``z`` (and gradient)."""
        for k, (n, unit, _, fl) in enumerate(self._outs):
            if n == name:
                self._outs[k] = (n, unit, func, fl)
                self._jacs[k] = jac
                return
        raise KeyError(name)

    def flag(self, *flags: str) -> None:
        for f in flags:
            if f not in self.flags:
                self.flags.append(f)

    def names(self) -> list[str]:
        return [o[0] for o in self._outs]

    def values(self, z: np.ndarray | None = None) -> np.ndarray:
        zz = self.z if z is None else np.asarray(z, dtype=float)
        return np.array([float(f(zz)) for _, _, f, _ in self._outs])

    def _gradients(self, z: np.ndarray) -> list[Segments]:
        """Per output, its gradient segments: exact where declared, else central differences."""
        grads: list[Segments] = [() for _ in self._outs]
        num = [k for k, j in enumerate(self._jacs) if j is None]
        for k, j in enumerate(self._jacs):
            if j is not None:
                grads[k] = [(int(st), np.atleast_1d(np.asarray(v, dtype=float))) for st, v in j(z)]
        if num:
            fs = [self._outs[k][2] for k in num]
            J = jacobian(lambda zz: np.array([float(f(zz)) for f in fs]), z,
                         np.sqrt(np.clip(self._var(), 0, None)))
            for r, k in enumerate(num):
                grads[k] = [(0, J[r])]
        return grads

    def _propagate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Output covariances (Type A, Type B), block by block of the base."""
        m = len(self._outs)
        starts = [b[0] for b in self._blocks]
        per: list[dict[int, np.ndarray]] = [{} for _ in self._blocks]
        borrowed: set[tuple[int, int]] = set()
        for k, segs in enumerate(self._gradients(z)):
            for st, v in segs:
                end = st + v.size
                bi = max(bisect_right(starts, st) - 1, 0)
                while bi < len(self._blocks) and self._blocks[bi][0] < end:
                    b0, bk = self._blocks[bi][:2]
                    lo, hi = max(st, b0), min(end, b0 + bk)
                    part = v[lo - st:hi - st]
                    if hi > lo and np.any(part):
                        acc = per[bi].get(k)
                        if acc is None and lo == b0 and hi == b0 + bk:
                            per[bi][k] = part          # whole block: no copy until a second term
                            borrowed.add((bi, k))
                        else:
                            if acc is None:
                                acc = np.zeros(bk)
                            elif (bi, k) in borrowed:
                                acc = acc.copy()
                                borrowed.discard((bi, k))
                            acc[lo - b0:hi - b0] += part
                            per[bi][k] = acc
                    bi += 1
        CA, CB = np.zeros((m, m)), np.zeros((m, m))
        T = np.zeros((len(self._rank1), m))
        den = np.zeros(m) if self.block_dof else None
        for bi, (b0, bk, cA, cB) in enumerate(self._blocks):
            if not per[bi]:
                continue
            ks = sorted(per[bi])
            G = np.vstack([per[bi][k] for k in ks])
            ix = np.ix_(ks, ks)
            for C, c in ((CA, cA), (CB, cB)):
                if c is not None:
                    part = (G * c) @ G.T if c.ndim == 1 else G @ c @ G.T
                    C[ix] += part
                    nu = self.dofA[b0]
                    if den is not None and C is CA and nu is not None and nu > 0:
                        den[ks] += np.diag(part) ** 2 / nu
            for r, (J, _) in enumerate(self._rank1):
                T[r, ks] += G @ J[b0:b0 + bk]
        self._ws_den = den
        for r, (_, u2) in enumerate(self._rank1):
            CB += np.outer(T[r], T[r]) * u2
        return CA, CB

    def estimate(self, per_flags: Mapping[str, Sequence[str]] | None = None,
                 dof_override: Mapping[str, float] | None = None) -> Estimate:
        z = self.z
        vals = self.values(z)
        CA, CB = self._propagate(z)
        C = CA + CB
        # Type A dof: that of the base values (one LS per estimator; None = absolute weights)
        dofs = [d for d in self.dofA if d is not None]
        dofA = min(dofs) if dofs else None
        params: dict[str, ParameterEstimate] = {}
        den = self._ws_den if self.block_dof else None
        for k, (name, unit, _, fl) in enumerate(self._outs):
            extra = tuple(per_flags.get(name, ())) if per_flags else ()
            if den is not None:
                dof = float(C[k, k] ** 2 / den[k]) if den[k] > 0 else None
            else:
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

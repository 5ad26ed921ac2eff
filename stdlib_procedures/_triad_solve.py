"""The stacked solve of a triad's three channels and its propagation in matrix form.

``fit_triad`` (``imu.general_lsq`` and the triad schemes) fits three channels that share one
regressor layout. :func:`stacked_fits` does what ``stats.observability`` + ``stats.lsq_matrix`` +
``LinearFit`` do per channel with one batched SVD of the three (n x p) scaled designs, the same
arithmetic per channel otherwise; it returns None whenever a channel is not a plain full-rank fit
(then the per-channel path runs and gives its exact diagnostics). :class:`TriadBuilder` knows the
triad's outputs as matrices (coefficients ``c_j = P_j y_j``, misalignments ``sg c_rc / c_rr``) and
propagates them in a few matrix products; outputs added by a caller, fixed values or rank-one
Type B terms send it back to the generic :class:`~stdlib_procedures._result.Builder`.
"""

from __future__ import annotations

from dataclasses import replace
from math import isfinite
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, ParameterEstimate

from . import stats
from ._linfit import LinearFit
from ._result import Builder

RANK_MARGIN = 10.0     # below RANK_MARGIN * RANK_RTOL the per-channel rank test decides
STACK_MAX_ROWS = 20000  # above: channels solved one after the other, generic propagation
#                        (the per-output overhead is nothing there; the stacked copies are)


def _cond_warnings(cond: float) -> list[str]:
    if cond > stats.COND_WARN:
        return [f"condition number {cond:.3g} > 1e8"]
    if cond > stats.COND_ADVISORY:
        return [f"weakly observable (condition {cond:.3g}): check the predicted uncertainties"]
    return []


def _report(s: np.ndarray, n: int, names: Sequence[str]) -> dict[str, Any]:
    """``stats.observability`` of a full-rank design from its singular values."""
    p = len(names)
    cond = float(s[0] / s[p - 1])
    return {"rank": p, "condition": cond, "n_obs": n, "n_params": p, "unobservable": [],
            "not_excited": [], "null_space": [], "alias_groups": [], "warnings": _cond_warnings(cond)}


def _full_rank(s: np.ndarray) -> bool:
    return bool(np.all(s[:, -1] > RANK_MARGIN * stats.RANK_RTOL * s[:, 0]))


def stacked_fits(proc: str, designs: Sequence[np.ndarray], ys: Sequence[np.ndarray],
                 weights: Sequence[np.ndarray | None], absolute: Sequence[bool],
                 names: Sequence[Sequence[str]], powers: Sequence[Sequence[int]], g0: float):
    """(LinearFit, unweighted observability report) per channel, or None when some channel is
    not plain (different shapes, n < p, non-finite values, rank deficiency or near it).

    Per channel the arithmetic of ``stats.lsq_matrix`` at full rank and of ``LinearFit``, on the
    stacked (channel, reading, parameter) arrays: one SVD call for the three channels.
    """
    shape = designs[0].shape
    n, p = shape
    if n < p or p == 0 or any(a.shape != shape for a in designs):
        return None
    if n > STACK_MAX_ROWS and len(designs) > 1:    # one channel at a time: memory as per channel
        got = [stacked_fits(proc, [designs[k]], [ys[k]], [weights[k]], [absolute[k]],
                            [names[k]], [powers[k]], g0) for k in range(len(designs))]
        return None if any(g is None for g in got) else [g[0] for g in got]
    A = np.stack(designs)
    Y = np.stack(ys)
    if not (np.isfinite(A).all() and np.isfinite(Y).all()):
        return None
    plain = [w is None for w in weights]
    W = np.stack([np.ones(n) if w is None else w for w in weights])
    if not np.isfinite(W).all() or (W <= 0).any():
        return None
    SW = np.sqrt(W)
    Aw = A * SW[:, :, None]
    D = np.sqrt(np.add.reduce(Aw * Aw, axis=1))          # column norms (np.linalg.norm's sum)
    if (D == 0).any():
        return None
    U, s, Vt = np.linalg.svd(Aw / D[:, None, :], full_matrices=False)
    if not _full_rank(s):
        return None
    if all(plain):
        s0 = s
    else:                  # the report of the unweighted design (the lsq's is of the weighted)
        D0 = np.sqrt(np.add.reduce(A * A, axis=1))
        s0 = np.linalg.svd(A / D0[:, None, :], compute_uv=False)
        if not _full_rank(s0):
            return None
    V, Ut = Vt.transpose(0, 2, 1), U.transpose(0, 2, 1)
    a = (V @ ((Ut @ (SW * Y)[:, :, None])[:, :, 0] / s)[:, :, None])[:, :, 0] / D
    cov = ((V / s[:, None, :] ** 2) @ Vt) / (D[:, :, None] * D[:, None, :])
    res = Y - (A @ a[:, :, None])[:, :, 0]
    chi2 = np.add.reduce(W * res**2, axis=1).tolist()
    P = (V @ ((1.0 / s)[:, :, None] * Ut)) / D[:, :, None] * SW[:, None, :]   # _pinv_from_svd
    dof = n - p
    out = []
    for k in range(len(designs)):
        rep = _report(s[k], n, names[k])
        warnings = list(rep["warnings"])
        sigma_hat, birge, weighting, ck = stats.weighted_scale(chi2[k], dof, cov[k], absolute[k],
                                                              warnings)
        lsq = stats.LsqResult(a=a[k], cov=ck, residuals=res[k], sigma_hat=sigma_hat, dof=dof,
                              rank=p, condition=rep["condition"], names=list(names[k]),
                              weighting=weighting, chi2=chi2[k], birge=birge, report=rep,
                              warnings=warnings)
        lsq.svd = None
        fit = LinearFit.from_solution(proc, lsq, P[k], W[k], absolute[k], names[k], powers[k], g0)
        out.append((fit, rep if plain[k] else _report(s0[k], n, names[k])))
    return out


class TriadBuilder(Builder):
    """A :class:`Builder` whose first outputs are a triad's coefficients and misalignments.

    :meth:`set_triad` records them as matrices; :meth:`values`, :meth:`_propagate` and
    :meth:`estimate` then work in a few array operations while no other output, fixed value or
    rank-one term was added (else the generic Builder path runs, with the same results).
    """

    _triad: dict[str, Any] | None = None

    def set_triad(self, fits: Sequence[LinearFit], ys: Sequence[np.ndarray], gi: int, ei: int,
                  gravity: float, ratef: Sequence[np.ndarray],
                  mis: Sequence[tuple[int, int, int, float]], names: Sequence[str],
                  units: Sequence[str], declare: Callable[[], None] | None = None) -> None:
        """The triad's outputs: the coefficients of each channel (in ``fits`` order), then
        ``mis`` = (channel, index of c_rc, index of c_rr, sign) per misalignment, two per
        channel in channel order; ``names``, ``units`` of them all. ``declare``: declares them
        on this builder for the generic path, called when that path is needed (None: they are
        declared already or will be by the caller, before any other output)."""
        if (len({f.P.shape for f in fits}) != 1 or fits[0].P.shape[1] > STACK_MAX_ROWS
                or (mis and [m[0] for m in mis] != [0, 0, 1, 1, 2, 2])):
            if declare is not None:
                declare()
            return
        P = np.stack([f.P for f in fits])
        Y = np.stack(ys)
        mi = np.array([m[:3] for m in mis], int).reshape(-1, 3)
        self._triad = {"P": P, "c": (P @ Y[:, :, None])[:, :, 0], "fits": list(fits), "gi": gi,
                       "ei": ei, "g": gravity, "ratef": np.array(ratef, bool),
                       "powers": np.stack([f.powers for f in fits]),
                       "var": np.stack([f.var_y for f in fits]), "mis": mi,
                       "sg": np.array([m[3] for m in mis], float), "names": list(names),
                       "units": list(units), "n_base": self._nz}
        nch, p = P.shape[:2]
        idx = np.arange(nch * p).reshape(nch, p)
        if mi.size:
            idx = np.concatenate([idx, nch * p + np.arange(mi.shape[0]).reshape(nch, -1)], axis=1)
        self._triad["idx"] = idx
        self._pending = declare

    _pending: Callable[[], None] | None = None

    def _materialize(self) -> None:
        if self._pending is not None:
            declare, self._pending = self._pending, None
            declare()

    def out(self, *args: Any, **kw: Any) -> None:
        self._materialize()        # the triad's outputs first, as when declared eagerly
        super().out(*args, **kw)

    def set_cov(self, sl: slice, covA: np.ndarray) -> None:
        """Replace a base block's Type A covariance: the triad's outputs then go the generic
        way (the matrix path uses the fits' own reading variances)."""
        self._materialize()
        self._triad = None
        super().set_cov(sl, covA)

    def names(self) -> list[str]:
        if self._pending is not None:
            return list(self._triad["names"])
        return super().names()

    def _fast(self, z: np.ndarray | None) -> bool:
        t = self._triad
        return (t is not None and self._nz == t["n_base"] and not self._rank1
                and len(self._outs) == (0 if self._pending is not None else len(t["names"]))
                and (z is None or z is self.z))

    def _mis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Misalignment values and the factors of their two coefficients' gradients."""
        t = self._triad
        c, (ch, ia, ib), sg = t["c"], t["mis"].T, t["sg"]
        ca, cb = c[ch, ia], c[ch, ib]
        return sg * ca / cb, sg / cb, -sg * ca / cb**2

    def values(self, z: np.ndarray | None = None) -> np.ndarray:
        if not self._fast(z):
            self._materialize()
            return super().values(z)
        # the generic path's c = (P y) (g0/g)^p / (1+e) at the base (g = g0, e = 0)
        return np.concatenate([self._triad["c"].ravel(), self._mis()[0]])

    def _propagate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not self._fast(z):
            self._materialize()
            return super()._propagate(z)
        t = self._triad
        P, c, mi = t["P"], t["c"], t["mis"]
        nch, p, n = P.shape
        n_out = len(t["names"])
        G, fa, fb = P, None, None
        if mi.size:
            _, fa, fb = self._mis()
            ch, ia, ib = mi.T
            rows = P[ch, ia] * fa[:, None] + P[ch, ib] * fb[:, None]
            G = np.concatenate([P, rows.reshape(nch, -1, n)], axis=1)
        idx = t["idx"]
        CA, CB = np.zeros((n_out, n_out)), np.zeros((n_out, n_out))
        CA[idx[:, :, None], idx[:, None, :]] = (G * t["var"][:, None, :]) @ G.transpose(0, 2, 1)
        for i, grad in ((t["gi"], lambda: -t["powers"] / t["g"] * c),
                        (t["ei"], lambda: np.where(t["ratef"], -c / 1.0, 0.0))):
            cB = self._blocks[self._block_at(i)][3]
            if cB is None or not cB.any():      # u(g) = 0 or u(e) = 0: adds exact zeros
                continue
            d = grad()
            if mi.size:
                d = np.concatenate([d.ravel(), d[ch, ia] * fa + d[ch, ib] * fb])
            nz = np.flatnonzero(d)
            if nz.size:
                Gd = d.ravel()[nz][:, None]
                CB[np.ix_(nz, nz)] += Gd @ cB.reshape(1, 1) @ Gd.T
        return CA, CB

    def _block_at(self, i: int) -> int:
        return next(k for k, bl in enumerate(self._blocks) if bl[0] == i)

    def estimate(self, per_flags: Mapping[str, Sequence[str]] | None = None,
                 dof_override: Mapping[str, float] | None = None) -> Estimate:
        """The Estimate; an output whose value or u is not finite (a zero scale factor divides
        the misalignments: a dead or constant channel) gets the flag ``non_finite`` and one
        warning line naming it, never a silent NaN (nor numpy's RuntimeWarning)."""
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if self._fast(None):
                est = self._estimate_fast(per_flags, dof_override)
            else:
                self._materialize()
                est = super().estimate(per_flags, dof_override)
        return flag_non_finite(est)

    def _estimate_fast(self, per_flags: Mapping[str, Sequence[str]] | None,
                       dof_override: Mapping[str, float] | None) -> Estimate:
        t = self._triad
        z = self.z
        vals = self.values(z)
        CA, CB = self._propagate(z)
        C = CA + CB
        dofs = [d for d in self.dofA if d is not None]
        dofA = min(dofs) if dofs else None
        uA2, uc2 = np.diag(CA), np.diag(C)
        u = np.sqrt(np.maximum(uc2, 0.0))
        if dofA is None or not np.isfinite(dofA):
            dof = [None] * len(vals)
        elif dofA <= 0:
            dof = [None if a <= 0 else 0.0 for a in uA2.tolist()]
        else:           # ws_dof of each output (Type B terms of infinite dof)
            with np.errstate(divide="ignore", invalid="ignore"):
                ws = (uc2**2 / (uA2**2 / dofA)).tolist()
            dof = [None if a <= 0 else d for a, d in zip(uA2.tolist(), ws)]
        small = (np.isfinite(u) & (np.abs(vals) < 2.0 * u)).tolist()
        params: dict[str, ParameterEstimate] = {}
        NS = ("not_significant",)
        outs = self._outs if self._pending is None else [
            (nm, un, None, ()) for nm, un in zip(t["names"], t["units"])]
        for (name, unit, _, fl), v, uk, d, sm in zip(outs, vals.tolist(), u.tolist(), dof, small):
            if fl or (per_flags and name in per_flags):       # as _result.param: no duplicates
                flags = list(dict.fromkeys(fl + tuple(per_flags.get(name, ()) if per_flags else ())))
                if sm and "not_significant" not in flags:
                    flags.append("not_significant")
                flags = tuple(flags)
            else:
                flags = NS if sm else ()
            if dof_override and name in dof_override:
                d = dof_override[name]
            params[name] = ParameterEstimate(name, v, uk, unit, None if d is None else float(d),
                                             flags)
        for p in self.stat_params:
            params[p.name] = p
        return Estimate(procedure=self.procedure, parameters=params, covariance=C,
                        cov_names=tuple(self.names()), residuals=np.asarray(self.residuals),
                        flags=tuple(self.flags), warnings=tuple(self.warnings),
                        extra=dict(self.extra))



def flag_non_finite(est: Estimate) -> Estimate:
    """``est`` with the flag ``non_finite`` on each output whose value or u is inf or NaN, the
    same result-level flag and one warning naming them (and the zero scale factors, their
    usual cause)."""
    bad = [k for k, p in est.parameters.items() if not (isfinite(p.value) and isfinite(p.u))]
    if not bad:
        return est
    params = {k: (replace(p, flags=p.flags + ("non_finite",)) if k in bad else p)
              for k, p in est.parameters.items()}
    zero = [k for k, p in est.parameters.items() if k.startswith("scale_factor_") and p.value == 0]
    why = f" ({', '.join(zero)} = 0: the channel does not respond)" if zero else ""
    return replace(est, parameters=params, flags=tuple(dict.fromkeys(est.flags + ("non_finite",))),
                   warnings=est.warnings + (f"not finite: {', '.join(bad)}{why}",))

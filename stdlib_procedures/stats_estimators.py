"""The row-wise ``stats.*`` library functions as estimators (``inertest estimate`` and the API):
``stats.outliers_tg``, ``stats.outliers_3sigma``, ``stats.lsq_line``, ``stats.lsq_poly`` and
``stats.lsq_matrix``. The computations are those of :mod:`.stats`; this module only reads the
columns and turns the results into uncertainty records.

Values are SI floats in the unit of their column (columns accept any unit, converted to SI).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, register_estimator

from . import stats
from ._result import param

MAX_DESIGN = 12   # columns x_1 .. x_12 of stats.lsq_matrix
MAX_DEGREE = 8


def _col(rows: Sequence[Any], name: str, proc: str, optional: bool = False) -> np.ndarray | None:
    vals = [r.get(name) for r in rows]
    if all(v is None for v in vals) and optional:
        return None
    bad = [i for i, v in enumerate(vals) if not isinstance(v, (int, float))]
    if bad:
        raise ProcedureError(f"{proc}: row {bad[0] + 1} has no number in column '{name}'")
    return np.asarray(vals, dtype=float)


def _weights(rows, proc: str) -> tuple[np.ndarray | None, bool]:
    """Absolute weights 1/y_u² when y_u is given (all positive), else relative w, else none."""
    yu = _col(rows, "y_u", proc, optional=True)
    if yu is not None:
        if np.any(~(yu > 0)):
            raise ProcedureError(f"{proc}: y_u must be positive in every row")
        return 1.0 / yu**2, True
    w = _col(rows, "w", proc, optional=True)
    if w is not None and np.any(~(w > 0)):
        raise ProcedureError(f"{proc}: weights w must be positive in every row")
    return w, False


def _outliers(proc: str, res: dict) -> Estimate:
    rej = res["rejected"]
    ps = {
        "mean": param("mean", res["mean"], res["s"] / np.sqrt(max(res["n_kept"], 1)), ""),
        "s": param("s", res["s"], 0.0, ""),
        "n_kept": param("n_kept", float(res["n_kept"]), 0.0, ""),
        "n_rejected": param("n_rejected", float(len(rej)), 0.0, ""),
        "t_limit": param("t_limit", float(res["t_limit"]), 0.0, ""),
    }
    if "t_1" in res:
        ps["t_1"] = param("t_1", float(res["t_1"]), 0.0, "")
        ps["t_n"] = param("t_n", float(res["t_n"]), 0.0, "")
    flags = ("rejected",) if rej else ()
    return Estimate(procedure=proc, parameters=ps, flags=flags, warnings=tuple(res["warnings"]),
                    extra={"rejected": [{"row": i + 1, "value": v, "t": t} for i, v, t in rej],
                           "kept_index": res["kept_index"], "criterion": res["criterion"],
                           "passes": res["passes"]})


_OUTLIER_OUT = {"mean": "", "s": "", "n_kept": "", "n_rejected": "", "t_limit": "", "t_1": "",
                "t_n": ""}
_X = {"x": Column("the repeated results (any unit, converted to SI)", "any", True)}


@register_estimator("stats.outliers_tg", outputs=_OUTLIER_OUT, columns=_X,
                    params={"q": "significance level: 0.100, 0.075, 0.050 (default) or 0.025",
                            "iterate": "repeat on the reduced sample (default false)",
                            "max_removed": "at most this many values in all, default 2",
                            "extend": "Grubbs formula beyond Table P1 (other q, n > 20)"})
def outliers_tg(rows, *, q: float = 0.05, iterate: bool = False, max_removed: int = 2,
                extend: bool = False) -> Estimate:
    """Gross-error test for 3 <= n <= 20 results by the t_g table; each extreme decided alone.

    n > 20 goes to stats.outliers_3sigma (with a note) unless extend. The mean and s are
    recomputed from the kept values; the rejected rows are in ``rejected``.
    """
    x = _col(rows, "x", "stats.outliers_tg")
    return _outliers("stats.outliers_tg", stats.outliers_tg(x, q, iterate=iterate,
                                                            max_removed=max_removed, extend=extend))


@register_estimator("stats.outliers_3sigma", outputs=_OUTLIER_OUT, columns=_X)
def outliers_3sigma(rows) -> Estimate:
    """Three-sigma gross-error test for n > 20 about the mean and s without the two extremes.

    n <= 20 goes to stats.outliers_tg (with a note). Warns when more than 10 % are flagged.
    """
    x = _col(rows, "x", "stats.outliers_3sigma")
    return _outliers("stats.outliers_3sigma", stats.outliers_3sigma(x))


_XY = {"x": Column("abscissa (any unit, converted to SI)", "any", True),
       "y": Column("ordinate (any unit, converted to SI)", "any", True),
       "y_u": Column("standard uncertainty of y (absolute weights 1/y_u^2)", "any"),
       "w": Column("relative weight (instead of y_u)", "dimensionless")}


@register_estimator("stats.lsq_line", outputs={"a0": "", "a1": "", "sigma_hat": ""},
                    columns=_XY)
def lsq_line(rows) -> Estimate:
    """Straight line y = a0 + a1 x by least squares, with u and covariance of a0, a1.

    Centred form (equal to Cramer's rule on the normal equations); with y_u the weights are
    absolute (Birge ratio in the warnings), with w relative.
    """
    proc = "stats.lsq_line"
    x, y = _col(rows, "x", proc), _col(rows, "y", proc)
    w, absolute = _weights(rows, proc)
    r = stats.lsq_line(x, y, weights=w, absolute=absolute)
    dof = r["dof"] or None
    ps = {"a0": param("a0", r["a0"], r["u_a0"], "", dof),
          "a1": param("a1", r["a1"], r["u_a1"], "", dof),
          "sigma_hat": param("sigma_hat", r["sigma_hat"] if r["sigma_hat"] is not None
                             else float("nan"), 0.0, "")}
    return Estimate(procedure=proc, parameters=ps, covariance=np.asarray(r["cov"]),
                    cov_names=("a0", "a1"), residuals=np.asarray(r["residuals"]))


@register_estimator("stats.lsq_poly",
                    outputs={**{f"a{k}": "" for k in range(MAX_DEGREE + 1)}, "sigma_hat": ""},
                    columns=_XY,
                    params={"degree": "polynomial degree m, default 2",
                            "center_scale": "fit in x' = (x - c)/h, converted back (default true)"})
def lsq_poly(rows, *, degree: int = 2, center_scale: bool = True) -> Estimate:
    """Polynomial y = a0 + a1 x + ... + am x^m by least squares (centred and scaled).

    The coefficients are in powers of the original x, with their covariance.
    """
    proc = "stats.lsq_poly"
    if not 0 <= degree <= MAX_DEGREE:
        raise ProcedureError(f"{proc}: degree must be 0..{MAX_DEGREE}; got {degree}")
    x, y = _col(rows, "x", proc), _col(rows, "y", proc)
    w, absolute = _weights(rows, proc)
    r = stats.lsq_poly(x, y, degree, weights=w, absolute=absolute, center_scale=center_scale)
    cov = np.asarray(r["cov"])
    dof = r["dof"] or None
    names = tuple(f"a{k}" for k in range(degree + 1))
    ps = {n: param(n, float(r["coeffs"][k]), float(np.sqrt(cov[k, k])), "", dof)
          for k, n in enumerate(names)}
    ps["sigma_hat"] = param("sigma_hat", r["sigma_hat"] if r["sigma_hat"] is not None
                            else float("nan"), 0.0, "")
    return Estimate(procedure=proc, parameters=ps, covariance=cov, cov_names=names,
                    residuals=np.asarray(r["residuals"]), warnings=tuple(r["warnings"]))


@register_estimator(
    "stats.lsq_matrix",
    outputs={**{f"a_{k}": "" for k in range(1, MAX_DESIGN + 1)}, "sigma_hat": "",
             "condition": ""},
    columns={"y": Column("observation (any unit, converted to SI)", "any", True),
             "y_u": Column("its standard uncertainty (absolute weights)", "any"),
             "w": Column("relative weight (instead of y_u)", "dimensionless"),
             **{f"x_{k}": Column(f"design column {k} (a_{k} multiplies it)", "any",
                                 k == 1) for k in range(1, MAX_DESIGN + 1)}})
def lsq_matrix(rows) -> Estimate:
    """Linear least squares y = X a in matrix form, X from the columns x_1, x_2, ...

    SVD of the column-normalised (weighted) design; a rank deficiency is an error naming the
    unobservable parameters; the condition number is an output.
    """
    proc = "stats.lsq_matrix"
    ks = [k for k in range(1, MAX_DESIGN + 1) if any(f"x_{k}" in r for r in rows)]
    if ks != list(range(1, len(ks) + 1)):
        raise ProcedureError(f"{proc}: design columns must be x_1 .. x_m without gaps; got "
                             f"{', '.join(f'x_{k}' for k in ks)}")
    X = np.column_stack([_col(rows, f"x_{k}", proc) for k in ks])
    y = _col(rows, "y", proc)
    w, absolute = _weights(rows, proc)
    names = [f"a_{k}" for k in ks]
    r = stats.lsq_matrix(X, y, weights=w, absolute=absolute, names=names)
    dof = r.dof or None
    ps = {n: param(n, float(r.a[i]), float(np.sqrt(r.cov[i, i])), "", dof)
          for i, n in enumerate(names)}
    ps["sigma_hat"] = param("sigma_hat", r.sigma_hat if r.sigma_hat is not None
                            else float("nan"), 0.0, "")
    ps["condition"] = param("condition", float(r.condition), 0.0, "")
    return Estimate(procedure=proc, parameters=ps, covariance=r.cov, cov_names=tuple(names),
                    residuals=r.residuals, warnings=tuple(r.warnings))

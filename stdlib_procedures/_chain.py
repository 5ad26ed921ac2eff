"""Earlier estimates as fixed blocks: values and covariance picked by output name.

An estimator input (``rates: gyr`` in a method, or a previous run's results file) arrives as an
:class:`~inertest_dsl.estimates.Estimate`; ``inertest estimate`` gives the same numbers through
``--fix NAME=VALUE±U`` (no correlations). :func:`fixed_block` merges both into the ``fixed`` /
``fixed_cov`` arguments of ``fit_triad``.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate

from ._rows import AXES


def s_names() -> list[str]:
    return [f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}" for j in AXES for m in AXES]


def g_names() -> list[str]:
    return [f"bias_{j}" for j in AXES] + [f"g_sens_matrix_{j}{m}" for j in AXES for m in AXES]


def from_estimate(est: Estimate, names: Sequence[str], proc: str,
                  what: str) -> tuple[dict[str, tuple[float, float]], tuple[list[str], np.ndarray]]:
    """{name: (value, u)} and (names, covariance) of ``names`` in ``est``."""
    miss = [n for n in names if n not in est.parameters]
    if miss:
        raise ProcedureError(f"{proc}: {what} ({est.procedure}) has no {', '.join(miss)}")
    vals = {n: (float(est.parameters[n].value), float(est.parameters[n].u)) for n in names}
    bad = [n for n, (v, u) in vals.items() if not (np.isfinite(v) and np.isfinite(u))]
    if bad:
        raise ProcedureError(f"{proc}: {what}: {', '.join(bad)} not finite")
    C = np.diag([vals[n][1] ** 2 for n in names])
    cn = list(est.cov_names)
    if est.covariance is not None and all(n in cn for n in names):
        ix = [cn.index(n) for n in names]
        C = np.asarray(est.covariance, float)[np.ix_(ix, ix)]
    return vals, (list(names), C)


def fixed_block(inputs: Sequence[tuple[Estimate | None, Sequence[str], str]],
                fixed: Mapping[str, tuple[float, float]] | None, proc: str):
    """Merge estimate inputs (estimate, names, description) with ``--fix`` values.

    Returns (fixed, (names, covariance)); an input's block keeps its covariance, blocks of
    different inputs and ``--fix`` values are uncorrelated.
    """
    out: dict[str, tuple[float, float]] = dict(fixed or {})
    blocks: list[tuple[list[str], np.ndarray]] = []
    for est, names, what in inputs:
        if est is None:
            continue
        v, blk = from_estimate(est, names, proc, what)
        out.update(v)
        blocks.append(blk)
    names = list(out)
    C = np.diag([out[n][1] ** 2 for n in names])
    at = {n: k for k, n in enumerate(names)}
    for bn, bc in blocks:
        ix = [at[n] for n in bn]
        C[np.ix_(ix, ix)] = bc
    return out, (names, C)


def provenance(est: Estimate | None) -> str | None:
    return None if est is None else est.procedure

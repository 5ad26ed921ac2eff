"""The stacked three-channel solve of ``fit_triad`` gives the results frozen before it.

Reference: ``tests/fixtures/general_lsq_speed_ref.json``, written by ``tests/unit/_lsq_speed_cases.py``
on f5077d8 (before the change). Every number (values, u, dof, covariance, residuals, sigma-hat,
Birge ratios, observability reports, repeats) to 1e-12 relative; names, units, flags, warnings and
error messages exactly.
"""

import json

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import estimator

from tests.unit._lsq_speed_cases import REF, _json, cases, error_cases, summary

REFS = json.loads(REF.read_text())
CASES = cases()
RTOL = 1e-12


def _numeric(b) -> bool:
    try:
        arr = np.array(b, dtype=float)
    except (TypeError, ValueError):
        return False
    return arr.size > 0 and not any(isinstance(v, bool) for v in np.ravel(np.array(b, dtype=object)))


def _close(a, b, path, scale=None):
    """Recursive comparison: numbers to RTOL (of ``scale`` for arrays), the rest exactly."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and sorted(a) == sorted(b), path
        for k in b:
            _close(a[k], b[k], f"{path}.{k}", scale)
    elif isinstance(b, list) and _numeric(b):
        A, B = np.array(a, float), np.array(b, float)
        assert A.shape == B.shape, path
        tol = RTOL * (np.max(np.abs(B)) if scale is None else scale) if B.size else 0
        assert np.allclose(A, B, rtol=RTOL, atol=tol or 1e-300, equal_nan=True), path
    elif isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{k}]", scale)
    elif isinstance(b, float) and not isinstance(a, bool):
        assert a == pytest.approx(b, rel=RTOL, abs=1e-300, nan_ok=True), path
    else:
        assert a == b, path


@pytest.mark.parametrize("name", sorted(CASES))
def test_results_equal_those_frozen_before_the_stacked_solve(name):
    est, rows, kw = CASES[name]
    new, ref = _json(summary(estimator(est).func(rows, **kw))), REFS[name]
    assert new["cov_names"] == ref["cov_names"]
    for k, p in ref["parameters"].items():
        q = new["parameters"][k]
        assert (q["unit"], q["flags"]) == (p["unit"], p["flags"]), k
        for f in ("value", "u", "dof"):
            if p[f] is None:
                assert q[f] is None, (k, f)
            else:
                assert q[f] == pytest.approx(p[f], rel=RTOL, abs=1e-300), (k, f)
    C0 = np.array(ref["covariance"])
    C1 = np.array(new["covariance"])
    # entries relative to the geometric mean of their diagonal pair (exact zeros stay zero)
    sc = np.sqrt(np.outer(np.abs(np.diag(C0)), np.abs(np.diag(C0))))
    assert np.all(np.abs(C1 - C0) <= RTOL * sc + 1e-300)
    assert np.allclose(new["residuals"], ref["residuals"], rtol=RTOL,
                       atol=RTOL * np.max(np.abs(ref["residuals"])))
    assert (new["flags"], new["warnings"], new["procedure"]) == \
        (ref["flags"], ref["warnings"], ref["procedure"])
    _close(new["extra"], ref["extra"], "extra")


@pytest.mark.parametrize("name", sorted(error_cases()))
def test_error_messages_equal_those_frozen(name):
    est, rows, kw = error_cases()[name]
    with pytest.raises(ProcedureError) as e:
        estimator(est).func(rows, **kw)
    assert str(e.value) == REFS["error:" + name]

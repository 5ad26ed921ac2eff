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


@pytest.mark.parametrize("name", sorted(CASES))
def test_matrix_propagation_equals_the_generic_builder(name, monkeypatch):
    """TriadBuilder's matrix path and Builder's per-output gradients give the same numbers."""
    from stdlib_procedures._triad_solve import TriadBuilder

    est, rows, kw = CASES[name]
    fast = estimator(est).func(rows, **kw)
    monkeypatch.setattr(TriadBuilder, "_fast", lambda self, z: False)
    slow = estimator(est).func(rows, **kw)
    assert fast.cov_names == slow.cov_names
    for k, p in slow.parameters.items():
        q = fast.parameters[k]
        assert (q.value, q.unit, q.flags, q.dof is None) == (p.value, p.unit, p.flags, p.dof is None)
        assert q.u == pytest.approx(p.u, rel=1e-13)
    C0, C1 = np.asarray(slow.covariance), np.asarray(fast.covariance)
    sc = np.sqrt(np.outer(np.diag(C0), np.diag(C0)))
    assert np.all(np.abs(C1 - C0) <= 1e-13 * sc + 1e-300)


def _dead_x(rows, ch="accel_x"):
    for r in rows:
        r[ch] = 0.0
    return rows


@pytest.mark.parametrize("name,ch", [("ferraris_accel", "accel_x"), ("ferraris_gyro_u", "gyro_y"),
                                     ("gyro_rates", "gyro_z")])
def test_a_dead_channel_is_flagged_not_a_silent_nan(name, ch):
    """A channel that reads 0 throughout: its scale factor is 0, the misalignments dividing by
    it are NaN; they carry non_finite and one warning names them; numpy says nothing."""
    import copy
    import warnings

    est, rows, kw = CASES[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = estimator(est).func(_dead_x(copy.deepcopy(rows), ch), **kw)
    j = ch[-1]
    bad = sorted(k for k, p in e.parameters.items() if not (np.isfinite(p.value) and np.isfinite(p.u)))
    assert bad and all(k.startswith(f"misalignment_{j}") for k in bad)
    assert all(e[k].flags[-1] == "non_finite" for k in bad)
    assert not any("non_finite" in p.flags for k, p in e.parameters.items() if k not in bad)
    assert "non_finite" in e.flags
    (line,) = [w for w in e.warnings if w.startswith("not finite:")]
    assert all(k in line for k in bad) and f"scale_factor_{j} = 0" in line


def test_dead_channel_csv_through_the_cli(tmp_path, capsys):
    from inertest_dsl.cli import main

    acc, _ = CASES["ferraris_accel"][1], None
    keys = ["f_x", "f_y", "f_z", "accel_x", "accel_y", "accel_z"]
    lines = [",".join(k + (" [m/s^2]" if k.startswith("f_") else " [V]") for k in keys)]
    lines += [",".join(repr(0.0 if k == "accel_x" else float(r[k])) for k in keys) for r in acc]
    p = tmp_path / "dead.csv"
    p.write_text("\n".join(lines) + "\n")
    rc = main(["estimate", "imu.general_lsq", "--data", str(p), "--json"])
    out = capsys.readouterr()
    assert rc == 1 and "RuntimeWarning" not in out.err
    assert "warning: not finite: misalignment_xz, misalignment_xy (scale_factor_x = 0" in out.err
    doc = json.loads(out.out)
    assert doc["flags"].count("non_finite") == 1
    assert doc["parameters"]["misalignment_xz"]["flags"] == ["non_finite"]
    assert doc["parameters"]["misalignment_xz"]["value"] is None


@pytest.mark.parametrize("name", ["8pos", "ferraris_gyro_u", "11pos_structural_general", "accel_outlier"])
def test_long_records_solve_channel_by_channel_with_the_same_results(name, monkeypatch):
    """Above STACK_MAX_ROWS readings the channels are solved one after the other and propagated
    by the generic path (memory as per channel): the same numbers."""
    from stdlib_procedures import _triad_solve

    est, rows, kw = CASES[name]
    stacked = estimator(est).func(rows, **kw)
    monkeypatch.setattr(_triad_solve, "STACK_MAX_ROWS", 2)
    one_by_one = estimator(est).func(rows, **kw)
    for k, p in stacked.parameters.items():
        q = one_by_one.parameters[k]
        assert (q.value, q.flags) == (p.value, p.flags) and q.u == pytest.approx(p.u, rel=1e-13)
    assert np.array_equal(stacked.residuals, one_by_one.residuals)


def test_a_replaced_reading_covariance_leaves_the_matrix_path(monkeypatch):
    """Builder.set_cov on the readings' block (the g-drift closed form) is honoured: the result
    equals the generic Builder's with the same replacement."""
    from stdlib_procedures._triad_solve import TriadBuilder
    from stdlib_procedures.imu_accel import fit_triad

    est, rows, kw = CASES["ferraris_gyro_u"]

    def run():
        b, info = fit_triad(rows, est, triad="gyro", blocks=("bias", "linear", "rate"),
                            gravity=kw["gravity"], lazy_outputs=True)
        b.set_cov(info["sl"][1], np.full(len(rows), 4e-12))
        return b.estimate()

    ours = run()
    monkeypatch.setattr(TriadBuilder, "_fast", lambda self, z: False)
    generic = run()
    for k, p in generic.parameters.items():
        assert ours[k].u == pytest.approx(p.u, rel=1e-13), k
    plain = estimator(est).func(rows, **kw)
    assert ours["scale_factor_y"].u != pytest.approx(plain["scale_factor_y"].u, rel=1e-3)

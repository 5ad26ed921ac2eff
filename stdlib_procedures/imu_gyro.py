"""Gyro triad on a rate table: ``imu.gyro_triad_rates``.

Stacked fit of ``imu.general_lsq`` (gyro triad, blocks {bias, rate}) over all runs, with the
Earth rate in the regressors. Rows: ``gyro_x, gyro_y, gyro_z`` (+ ``_u``) and either
``omega_x, omega_y, omega_z`` or the tags ``axis`` (``x``/``y``/``z``, ``-x`` = axis down) and
``rate`` (rad/s) with the parameter ``latitude``: vertical table, whole revolutions, so the mean
rate is ``(rate + Omega_E sin(lat)) e_axis``. Per-series fits give ``bias_series_<m>_<j>`` and the
chi-square consistency test of the three bias estimates.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

import numpy as np
from scipy import stats as sps

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._rows import AXES, check_rows, readings
from .imu_accel import _MIS, _kname, fit_triad, triad_design


def _series(rows, w: np.ndarray, f: np.ndarray | None = None) -> list[str]:
    """Series label per run: the body axis up (``x``) or down (``xdown``) during the run, from
    the ``axis`` tag or else the specific force; from the rate vector alone only the spin axis
    is known (a negative rate is the same series, not an axis-down one)."""
    labels = []
    for i, (r, wi) in enumerate(zip(rows, w)):
        ax = r.get("axis")
        fi = None if f is None else f[i]
        if ax is not None:
            s = str(ax).strip().lower()
            labels.append(s.lstrip("+-") + ("down" if s.startswith("-") else ""))
        elif fi is not None and np.any(fi != 0):
            k = int(np.argmax(np.abs(fi)))
            labels.append(AXES[k] + ("down" if fi[k] < 0 else ""))
        else:
            labels.append(AXES[int(np.argmax(np.abs(wi)))])
    return labels


def _design(rows, latitude: float | None = None, **_: Any):
    return triad_design(rows, triad="gyro", blocks=("bias", "rate"), latitude=latitude,
                        proc="imu.gyro_triad_rates")


_OUT = {**{f"bias_{j}": "V" for j in AXES},
        **{_kname(j, m): "V/(rad/s)" for j in AXES for m in AXES},
        **{nm: "rad" for nm in _MIS},
        **{f"bias_series_{m}{d}_{j}": "V" for m in AXES for d in ("", "down") for j in AXES}}


@register_estimator(
    "imu.gyro_triad_rates", outputs=_OUT, design=_design,
    columns={**{f"gyro_{j}": Column(f"gyro channel {j} mean", "channel", True) for j in AXES},
             **{f"gyro_{j}_u": Column("its standard uncertainty", "channel") for j in AXES},
             "axis": Column("body axis along the spin axis, up ('x', 'y', 'z'; '-x' = down); "
                            "with rate, or the omega_* columns"),
             "rate": Column("table rate (with axis)", "angular_rate"),
             "omega_x": Column("mean inertial rate, body x (with omega_y, omega_z: instead of "
                               "axis + rate)", "angular_rate"),
             "omega_y": Column("... y", "angular_rate"), "omega_z": Column("... z", "angular_rate"),
             **{f"f_{j}": Column(f"specific force, body {j} (optional: names the series by the "
                                 "up axis)", "acceleration") for j in AXES}},
    params={"latitude": Param("site latitude [rad] (required without omega_* columns)", "angle"),
            "weights": "'auto' (absolute when <ch>_u given), 'absolute' or 'relative'",
            "rate_scale_u": "relative standard uncertainty of the table rate scale, default 0",
            "unit": "output unit of the channels, default 'V'"})
def gyro_triad_rates(rows, *, latitude: float | None = None, weights: str = "auto",
                     rate_scale_u: float = 0.0, unit: str = "V") -> Estimate:
    """B_w (3) and S (9) by the stacked LS; per-series biases; bias consistency chi-square."""
    proc = "imu.gyro_triad_rates"
    rows = check_rows(rows, proc)
    b, info = fit_triad(rows, proc, triad="gyro", blocks=("bias", "rate"), latitude=latitude,
                        weights=weights, unit=unit, rate_scale_u=rate_scale_u)
    W = info["R"]["w"]
    labels = _series(rows, W, info["R"]["f"])
    order = list(dict.fromkeys(labels))
    chi2: dict[str, float] = {}
    bias_series: dict[str, dict[str, float]] = {}
    for ch, (fit, s, y) in enumerate(zip(info["fits_list"], info["sl"], info["ys"])):
        j = AXES[ch]
        _, u = readings(rows, f"gyro_{j}", proc)
        var_y = np.diag(fit.cov_y)
        names = info["names"][j]
        col = {k: names.index(f"scale_factor_{j}" if AXES[k] == j else f"cross_coupling_{j}{AXES[k]}")
               for k in range(3)}
        Bs, Vs = [], []
        for lab in order:
            idx = np.flatnonzero(np.array(labels) == lab)
            m = AXES.index(lab[0])
            Am = np.column_stack([np.ones(idx.size), W[idx, m]])
            if np.linalg.matrix_rank(Am) < 2:
                raise ProcedureError(f"{proc}: series '{lab}' needs at least 2 distinct rates; got "
                                     + ", ".join(f"{x:g} rad/s" for x in np.unique(W[idx, m])))
            wm = 1.0 / var_y[idx]
            Pm = np.linalg.pinv(Am * np.sqrt(wm)[:, None]) * np.sqrt(wm)[None, :]
            off = [k for k in range(3) if k != m]

            def series_bias(z, Pm=Pm, idx=idx, off=off, fit=fit, col=col):
                # the off-axis rates (horizontal Earth rate when a window is not a whole number
                # of revolutions) enter through the stacked S columns, not the series bias
                c = fit.coef(z)
                return (Pm @ (z[idx] - sum(c[col[k]] * W[idx, k] for k in off)))[0]

            # central differences (not its exact gradient): the frozen results of
            # tests/unit/test_general_lsq_speed.py pin these u to 1e-12
            b.out(f"bias_series_{lab}_{j}", unit, lambda z, s=s, f=series_bias: f(z[s]))
            Bs.append(series_bias(y))
            Vs.append(np.linalg.inv((Am * wm[:, None]).T @ Am)[0, 0])
        B = fit.coef(y)[info["names"][j].index(f"bias_{j}")]
        # numerical floor: with noise-free readings the variances and the differences are both
        # rounding, and their ratio is noise; differences below ~1e3 eps of the readings count 0
        floor = (1e3 * np.finfo(float).eps * max(float(np.max(np.abs(y))), 1e-300)) ** 2
        chi2[j] = float(np.sum((np.array(Bs) - B) ** 2 / np.maximum(np.array(Vs), floor)))
        bias_series[j] = dict(zip(order, map(float, Bs)))
    dof = len(order) - 1
    b.extra.update(chi2=chi2, chi2_dof=dof, series=order, bias_series=bias_series)
    bad = [j for j in AXES if dof > 0 and chi2[j] > sps.chi2.ppf(0.99, dof)]
    if bad:
        _series_columns(b, info, labels, order, bad)
        b.flag("bias_depends_on_mounting")
        b.warnings.append("bias depends on mounting (chi2 test, p = 0.01) on channel(s) "
                          + ", ".join(bad) + ": no common bias reported; see bias_series_* and "
                          "imu.gyro_g_drift_8pos")
    est = b.estimate()
    if not bad:
        return est
    keep = [k for k, nm in enumerate(est.cov_names) if nm not in {f"bias_{j}" for j in bad}]
    return dataclasses.replace(
        est, parameters={k: v for k, v in est.parameters.items() if k not in {f"bias_{j}" for j in bad}},
        covariance=est.covariance[np.ix_(keep, keep)], cov_names=tuple(est.cov_names[k] for k in keep))


def _series_columns(b, info: dict, labels: list[str], order: list[str], bad: list[str]) -> None:
    """S columns of the channels in ``bad`` from per-series fits with a bias per series: immune
    to a constant offset within a series (a g-dependent drift, body m up throughout series m),
    which the stacked fit's one bias would spread into S by the readings' weights."""
    W, lab = info["R"]["w"], np.array(labels)
    gi = info["gi"]
    ei = gi + 1  # fit_triad's base: readings, g, then the relative rate-scale error e
    for ch, j in enumerate(AXES):
        if j not in bad:
            continue
        fit, s = info["fits_list"][ch], info["sl"][ch]
        names = info["names"][j]
        col = [names.index(_kname(j, AXES[k])) for k in range(3)]
        var_y = np.asarray(fit.var_y, float)
        for m in range(3):
            labs = [x for x in order if AXES.index(x[0]) == m]
            idx = np.flatnonzero(np.isin(lab, labs))
            A = np.column_stack([(lab[idx] == x).astype(float) for x in labs] + [W[idx, m]])
            sw = np.sqrt(1.0 / var_y[idx])
            Pm = np.linalg.pinv(A * sw[:, None]) * sw[None, :]
            off = [k for k in range(3) if k != m]
            grad = np.zeros(s.stop - s.start)
            grad[idx] = Pm[-1]
            for k in off:
                grad -= float(Pm[-1] @ W[idx, k]) * fit.P[col[k]]

            def raw(z, s=s, idx=idx, Pm=Pm, off=off, fit=fit, col=col):
                c = fit.coef(z[s])
                return float(Pm[-1] @ (z[s][idx] - sum(c[col[k]] * W[idx, k] for k in off)))

            def fn(z, raw=raw):
                return raw(z) / (1.0 + z[ei])

            def jac(z, raw=raw, s=s, grad=grad):
                r = 1.0 / (1.0 + z[ei])
                return [(s.start, grad * r), (ei, np.array([-raw(z) * r * r]))]

            name = _kname(j, AXES[m])
            b.replace_out(name, fn, jac=jac)
            info["coef_fn"][name], info["coef_jac"][name] = fn, jac
    b.extra["s_from_series"] = list(bad)


def series_names(rows: Sequence[Any]) -> list[str]:  # pragma: no cover - convenience
    return list(dict.fromkeys(_series(rows, np.zeros((len(rows), 3)))))

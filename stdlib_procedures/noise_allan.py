"""Allan-variance estimators: ``stats.allan_variance``, ``stats.allan_fit`` and the procedures
``noise.allan`` (accelerometers, m/s^2) and ``noise.gyro_allan`` (gyros, rad/s).

All take series records (``record ... as series`` in a plan; ``inertest estimate ID --data
FILE.csv`` or ``--data runs/ID/raw.h5 --record N --channel NAME``). The computations are in
:mod:`.allan_variance` (estimators, τ grids, confidence) and :mod:`.allan_fit` (Method A NNLS,
Method B read-offs, statuses); the Monte Carlo uncertainty in :mod:`.noise_sim`.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, Param, ParameterEstimate, register_estimator

from ._result import param
from ._series import Channel, channels
from .allan_fit import TERMS, AllanFit, allan_fit
from .allan_variance import ESTIMATORS, GRIDS, AllanTable, allan_variance
from .noise_sim import demote_undetected, monte_carlo

AXES = ("_x", "_y", "_z")
SERIES_PARAMS = {
    "channel": "channel to analyse (default: every channel of the record)",
    "record": "which series record of the call, 0-based, default 0",
    "sample_rate": Param("sample rate [Hz] when the record has no time stamps (a CSV without "
                         "a t column)", "frequency"),
}
AV_PARAMS = {
    "estimator": "'overlapping' (default) or 'nonoverlapping' (the textbook's cluster formula)",
    "grid": "tau grid: 'log10' (10 per decade, default), 'octave', 'decade' or 'all'",
    "m_max": "largest cluster size in samples (default N/9 on log10, N/2 otherwise)",
}
FIT_PARAMS = {
    "terms": "terms to fit, default Q,N,B,K,R",
    "tau_min": Param("shortest tau of the fit range [s] (default: all)", "time"),
    "tau_max": Param("longest tau of the fit range [s] (default: all with >= 9 clusters)", "time"),
    "monte_carlo": "simulated records for the uncertainty (0: fit-only covariance)",
    "seed": "seed of the Monte Carlo generator, default 0",
}

# units of the coefficients per unit y of the record, with y -> "<unit>"
_COEF_UNITS = {"Q": "{y}*s", "N": "{y}*s^0.5", "B": "{y}", "K": "{y}/s^0.5", "R": "{y}/s"}
_ACCEL_UNITS = {"Q": "m/s", "N": "m/s^1.5", "B": "m/s^2", "K": "m/s^2.5", "R": "m/s^3"}
_GYRO_UNITS = {"Q": "rad", "N": "rad/s^0.5", "B": "rad/s", "K": "rad/s^1.5", "R": "rad/s^2"}


def _fit_outputs(units: dict[str, str], y_unit: str, suffixes: Sequence[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for sfx in suffixes:
        out.update({f"allan_{t}{sfx}": units[t] for t in TERMS})
        out[f"allan_sigma_min{sfx}"] = y_unit
        out[f"allan_tau_Bmin{sfx}"] = "s"
    return out


def _table(ch: Channel, estimator: str, grid: str, m_max: int | None) -> AllanTable:
    return allan_variance(ch.y, ch.tau0, estimator=estimator, grid=grid, m_max=m_max)


def _fit(table: AllanTable, terms: Sequence[str], tau_min: float | None,
         tau_max: float | None) -> AllanFit:
    rng = None if tau_min is None and tau_max is None else \
        (tau_min if tau_min is not None else 0.0, tau_max if tau_max is not None else math.inf)
    return allan_fit(table, terms=terms, tau_range=rng)


def _terms(terms: Any) -> list[str]:
    if terms is None:
        return list(TERMS)
    items = [terms] if isinstance(terms, str) else list(terms)
    out = [str(t).strip().upper().removeprefix("ALLAN_") for t in items]
    bad = [t for t in out if t not in TERMS]
    if bad:
        raise ProcedureError(f"unknown noise term(s) {', '.join(bad)} (terms are "
                             f"{', '.join(TERMS)})")
    return out


def fit_channel(ch: Channel, *, estimator: str = "overlapping", grid: str = "log10",
                m_max: int | None = None, terms: Any = None, tau_min: float | None = None,
                tau_max: float | None = None, monte_carlo_trials: int = 0,
                seed: int = 0) -> tuple[AllanTable, AllanFit]:
    """Allan table and five-term fit of one channel; u from the Monte Carlo when asked."""
    tl = _terms(terms)
    table = _table(ch, estimator, grid, m_max)
    fit = _fit(table, tl, tau_min, tau_max)
    if monte_carlo_trials > 0:
        def refit(y: np.ndarray) -> dict[str, float]:
            t = allan_variance(y, ch.tau0, estimator=estimator, grid=grid, m_max=m_max)
            return _fit(t, tl, tau_min, tau_max).value

        coeffs = {t: fit.value[t] for t in tl}
        mc = monte_carlo(refit, ch.y.size, ch.tau0, coeffs, int(monte_carlo_trials), seed)
        if mc["trials"] >= 2:
            found = [t for t in tl if fit.value[t] > 0 and fit.u[t] > 0]
            # the fit-only covariance ignores the correlation of neighbouring tau points; the
            # same factor widens the detection limits of the terms fitted at zero
            ratio = float(np.median([mc["u"][t] / fit.u[t] for t in found])) if found else 1.0
            for t in tl:
                fit.u[t] = mc["u"][t] if fit.value[t] > 0 else fit.u[t] * math.sqrt(max(ratio, 1.0))
            fit.uncertainty = f"monte_carlo ({mc['trials']} records)"
            demote_undetected(fit.status, fit.value, fit.u)
    return table, fit


def _params(fit: AllanFit, units: dict[str, str], y_unit: str, sfx: str) -> list[ParameterEstimate]:
    out = []
    flag_u = "fit_only" if fit.uncertainty == "fit-only" else "monte_carlo"
    for t in TERMS:
        st = fit.status[t]
        flags = [st, flag_u] + (["methods_disagree"] if t in fit.disagree else [])
        out.append(param(f"allan_{t}{sfx}", fit.value[t], fit.u[t], units[t], flags=flags))
    out.append(param(f"allan_sigma_min{sfx}", fit.sigma_min, 0.0, y_unit))
    out.append(param(f"allan_tau_Bmin{sfx}", fit.tau_min, 0.0, "s"))
    return out


def _guards(ch: Channel, table: AllanTable, fit: AllanFit) -> list[str]:
    flags = []
    if table.n_samples * table.tau0 < 9 * table.tau[-1] or np.any(table.low_confidence):
        flags.append("short_record" if table.n_samples * table.tau0 < 9 * fit.tau_fit[-1]
                     else "")
    if ch.T is not None and ch.T.size and np.ptp(ch.T) > 1.0:
        flags.append("unstable_temperature")
    return [f for f in flags if f]


def allan_estimate(proc: str, data: Any, units: dict[str, str], y_unit: str, *,
                   channel: str | None, record: int, sample_rate: float | None,
                   scale_factor: float | None, scale_factors: Sequence[float] | None,
                   estimator: str, grid: str, m_max: int | None, terms: Any,
                   tau_min: float | None, tau_max: float | None, monte_carlo: int,
                   seed: int, prefer: str | None = None) -> Estimate:
    """The Allan procedure on every chosen channel: one set of outputs per channel suffix."""
    chans = channels(data, proc, channel=channel, record=record, sample_rate=sample_rate,
                     scale_factor=scale_factor, scale_factors=scale_factors, prefer=prefer)
    params: dict[str, ParameterEstimate] = {}
    flags: list[str] = []
    warnings: list[str] = []
    tables: dict[str, Any] = {}
    for ch in chans:
        table, fit = fit_channel(ch, estimator=estimator, grid=grid, m_max=m_max, terms=terms,
                                 tau_min=tau_min, tau_max=tau_max, monte_carlo_trials=monte_carlo,
                                 seed=seed)
        sfx = ch.suffix if len(chans) > 1 or ch.suffix else ""
        for p in _params(fit, units, y_unit, sfx):
            params[p.name] = p
        flags += [f for f in _guards(ch, table, fit) if f not in flags]
        warnings += [f"{ch.name}: {w}" for w in fit.warnings]
        absent = [t for t in TERMS if fit.status[t] == "absent"]
        tables[ch.name] = {"allan_dev": table.rows(), "estimator": table.estimator,
                           "tau0": ch.tau0, "absent_terms": absent,
                           "not_identifiable": [t for t in TERMS
                                                if fit.status[t] == "not_identifiable"],
                           "read_off": fit.read_off, "uncertainty": fit.uncertainty,
                           "fit_curve": {"tau_s": fit.tau_fit.tolist(),
                                         "avar": fit.avar_fit.tolist()}}
        ni = tables[ch.name]["not_identifiable"]
        if ni:
            warnings.append(f"{ch.name}: {', '.join(ni)} not identifiable from this record "
                            f"(T = {ch.y.size * ch.tau0:.6g} s, tau {fit.tau_fit[0]:.3g}..."
                            f"{fit.tau_fit[-1]:.3g} s): upper bounds only")
    return Estimate(procedure=proc, parameters=params, flags=tuple(flags),
                    warnings=tuple(warnings), extra={"channels": tables})


def _check(estimator: str, grid: str) -> None:
    if estimator not in ESTIMATORS:
        raise ProcedureError(f"estimator must be one of {', '.join(ESTIMATORS)}; got {estimator!r}")
    if grid not in GRIDS:
        raise ProcedureError(f"grid must be one of {', '.join(GRIDS)}; got {grid!r}")


@register_estimator(
    "stats.allan_variance", kind="series",
    outputs={"adev_min": "V", "tau_at_min": "s", "tau0": "s", "n_samples": ""},
    params={**SERIES_PARAMS, **AV_PARAMS, "unit": "output unit of the channel, default 'V'"})
def stats_allan_variance(series, *, channel: str | None = None, record: int = 0,
                         sample_rate: float | None = None, estimator: str = "overlapping",
                         grid: str = "log10", m_max: int | None = None, unit: str = "V") -> Estimate:
    """Allan variance of one channel (overlapping or non-overlapping, log10/octave/decade/all τ).

    The table (tau_s, avar, adev, n_clusters, u_rel_adev = 1/sqrt(2(n_c - 1)),
    low_confidence below 9 clusters) is in the result's ``allan_dev``; the parameters are the
    minimum of the Allan deviation and the record's τ0 and length.
    """
    _check(estimator, grid)
    chans = channels(series, "stats.allan_variance", channel=channel, record=record,
                     sample_rate=sample_rate)
    if len(chans) > 1:
        raise ProcedureError(f"stats.allan_variance: the record has channels "
                             f"{', '.join(c.name for c in chans)}; choose one with channel=")
    ch = chans[0]
    table = _table(ch, estimator, grid, m_max)
    i = int(np.argmin(table.avar))
    u_rel = float(table.u_rel_adev[i])
    ps = {"adev_min": param("adev_min", float(table.adev[i]), u_rel * float(table.adev[i]), unit),
          "tau_at_min": param("tau_at_min", float(table.tau[i]), 0.0, "s"),
          "tau0": param("tau0", ch.tau0, 0.0, "s"),
          "n_samples": param("n_samples", float(ch.y.size), 0.0, "")}
    return Estimate(procedure="stats.allan_variance", parameters=ps,
                    extra={"table": table.rows(), "allan_dev": table.rows(),
                           "estimator": estimator, "channel": ch.name})


@register_estimator(
    "stats.allan_fit", kind="series", outputs=_fit_outputs(
        {t: u.format(y="V") for t, u in _COEF_UNITS.items()}, "V", [""]),
    params={**SERIES_PARAMS, **AV_PARAMS, **FIT_PARAMS,
            "unit": "output unit of the channel, default 'V'"})
def stats_allan_fit(series, *, channel: str | None = None, record: int = 0,
                    sample_rate: float | None = None, estimator: str = "overlapping",
                    grid: str = "log10", m_max: int | None = None, terms: list | None = None,
                    tau_min: float | None = None, tau_max: float | None = None,
                    monte_carlo: int = 0, seed: int = 0, unit: str = "V") -> Estimate:
    """Five-term noise model (Q, N, B, K, R) fitted to the Allan variance of one channel.

    Weighted NNLS on sigma^2 (Method A) with status per term (dominant, present, absent,
    not_identifiable) and fit-only or Monte Carlo u; slope read-offs (Method B) as the
    cross-check in ``read_off``. Coefficients in the channel's unit (unit, unit*s, ...).
    """
    _check(estimator, grid)
    units = {t: u.format(y=unit) for t, u in _COEF_UNITS.items()}
    chans = channels(series, "stats.allan_fit", channel=channel, record=record,
                     sample_rate=sample_rate)
    if len(chans) > 1:
        raise ProcedureError(f"stats.allan_fit: the record has channels "
                             f"{', '.join(c.name for c in chans)}; choose one with channel=")
    ch = Channel(chans[0].name, chans[0].y, chans[0].tau0, chans[0].source, "", chans[0].T)
    est = allan_estimate("stats.allan_fit", [_as_series(ch)], units, unit, channel=None,
                         record=0, sample_rate=None, scale_factor=None, scale_factors=None,
                         estimator=estimator, grid=grid, m_max=m_max, terms=terms,
                         tau_min=tau_min, tau_max=tau_max, monte_carlo=monte_carlo, seed=seed)
    info = est.extra["channels"][ch.name]
    return Estimate(procedure=est.procedure, parameters=est.parameters, flags=est.flags,
                    warnings=est.warnings, extra={**info, "table": info["allan_dev"]})


def _as_series(ch: Channel):
    from inertest_dsl.estimates import Series

    return Series(t=np.arange(ch.y.size) * ch.tau0, channels={ch.name: ch.y}, source=ch.source)


PROC_PARAMS = {
    **SERIES_PARAMS, **AV_PARAMS, **FIT_PARAMS,
    "scale_factor": "static scale factor, output unit per SI unit of the input (V/(m/s^2), "
                    "V/(rad/s)); the record is divided by it (default 1: already SI)",
    "scale_factors": "one scale factor per channel, in channel order (triads)",
}


def _procedure(proc: str, units: dict[str, str], y_unit: str, prefer: str):
    def run(series, *, channel: str | None = None, record: int = 0,
            sample_rate: float | None = None, scale_factor: float = 1.0,
            scale_factors: list | None = None, estimator: str = "overlapping",
            grid: str = "log10", m_max: int | None = None, terms: list | None = None,
            tau_min: float | None = None, tau_max: float | None = None,
            monte_carlo: int = 100, seed: int = 0) -> Estimate:
        _check(estimator, grid)
        return allan_estimate(proc, series, units, y_unit, channel=channel, record=record,
                              sample_rate=sample_rate, scale_factor=scale_factor,
                              scale_factors=scale_factors, estimator=estimator, grid=grid,
                              m_max=m_max, terms=terms, tau_min=tau_min, tau_max=tau_max,
                              monte_carlo=monte_carlo, seed=seed, prefer=prefer)
    return run


_accel = _procedure("noise.allan", _ACCEL_UNITS, "m/s^2", "accel")
_accel.__doc__ = """Allan variance of a static accelerometer record and its Q, N, B, K, R terms.

    The record (output units) is divided by the static scale factor (V per m/s^2); no detrend
    (that would remove R). Overlapping estimator on 10 points per decade; weighted NNLS fit
    with a Monte Carlo u (monte_carlo records, default 100; 0: fit-only); each term's status
    says whether the record could identify it. Triad channels give suffixed outputs
    (allan_N_x ...); of an IMU record only the accel_* channels are used.
    """
register_estimator("noise.allan", kind="series",
                   outputs=_fit_outputs(_ACCEL_UNITS, "m/s^2", ["", *AXES]),
                   params=PROC_PARAMS)(_accel)

_gyro = _procedure("noise.gyro_allan", _GYRO_UNITS, "rad/s", "gyro")
_gyro.__doc__ = """Allan variance of a static gyro record and its Q, N, B, K, R terms (rad/s).

    The gyro binding of noise.allan: the record divided by the scale factor (V per rad/s), a
    constant (Earth rate, bias) is irrelevant, no detrend. The five-term fit separates the
    quantisation Q (slope -1) from the angle random walk N (slope -1/2) of an RLG. Of an IMU
    record only the gyro_* channels are used (suffixed outputs allan_N_x ...). Customary
    units: N [deg/sqrt(h)] = N / 2.908882e-4, B [deg/h] = B / 4.848137e-6, Q [arcsec] =
    Q / 4.848137e-6.
    """
register_estimator("noise.gyro_allan", kind="series",
                   outputs=_fit_outputs(_GYRO_UNITS, "rad/s", ["", *AXES]),
                   params=PROC_PARAMS)(_gyro)

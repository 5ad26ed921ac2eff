"""Input records of the series estimators (Allan variance, PSD): channel samples and τ0.

A series estimator receives a list of :class:`inertest_dsl.estimates.Series` (one per
``record ... as series`` step of the call, or the one record ``inertest estimate`` read from a
CSV column or a run's ``raw.h5``). The helpers pick the record and channels, derive the sample
interval from the time stamps, refuse gaps and non-finite samples, and convert output units to
the physical quantity with the static scale factor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Series

JITTER = 0.01  # time-stamp jitter above 1 % of tau0 invalidates the cluster estimators


@dataclass(frozen=True)
class Channel:
    """One channel of the record, ready for the Allan/PSD functions."""

    name: str
    y: np.ndarray       # samples, physical unit (or the channel unit without scale factor)
    tau0: float         # s
    source: str
    suffix: str         # "_x", "_y", "_z" for triad channels (accel_x ...), else ""
    T: np.ndarray | None = None  # DUT temperature samples, K, when the record has them


def as_series(data: Any, sample_rate: float | None = None) -> list[Series]:
    """A list of Series from what a caller gives: Series, a list of them, an array or a
    mapping of channel -> array (the Python API), sampled at ``sample_rate`` Hz."""
    if isinstance(data, Series):
        return [data]
    if isinstance(data, (list, tuple)) and data and all(isinstance(s, Series) for s in data):
        return list(data)
    if isinstance(data, dict):
        chans = {k: np.asarray(v, dtype=float).ravel() for k, v in data.items()}
    else:
        chans = {"y": np.asarray(data, dtype=float).ravel()}
    n = max((v.size for v in chans.values()), default=0)
    if not sample_rate:
        raise ProcedureError("a bare array of samples needs sample_rate (Hz)")
    return [Series(t=np.arange(n) / float(sample_rate), channels=chans, source="array")]


def sample_interval(s: Series, sample_rate: float | None, proc: str) -> float:
    """τ0 from the time stamps (refusing jitter or gaps above 1 %), or 1 / ``sample_rate``."""
    t = np.asarray(s.t, dtype=float)
    if sample_rate:
        return 1.0 / float(sample_rate)
    if t.size < 2:
        raise ProcedureError(f"{proc}: {s.source or 'the record'} has {t.size} sample(s); "
                             "a time series needs at least 2 (or give sample_rate)")
    if not np.all(np.isfinite(t)):
        raise ProcedureError(f"{proc}: {s.source or 'the record'} has no time stamps (no t "
                             "column); give sample_rate")
    d = np.diff(t)
    tau0 = float(np.median(d))
    if not (np.isfinite(tau0) and tau0 > 0):
        raise ProcedureError(f"{proc}: {s.source or 'the record'}: time stamps do not increase")
    bad = np.abs(d - tau0) > JITTER * tau0
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ProcedureError(f"{proc}: sampling_gap: {s.source or 'the record'} is not uniformly "
                             f"sampled (interval {d[i]:.6g} s after t = {t[i]:.6g} s, median "
                             f"{tau0:.6g} s); split it into uniform segments")
    return tau0


def channels(data: Any, proc: str, *, channel: str | None = None, record: int = 0,
             sample_rate: float | None = None, scale_factor: float | None = None,
             scale_factors: Sequence[float] | None = None,
             prefer: str | None = None) -> list[Channel]:
    """The channels to analyse: all of the chosen record, or ``channel`` only; ``prefer``
    (``gyro``) keeps only the ``gyro_*`` channels of a record that has them (an IMU record),
    or the rate word ``omega_out`` of an optical gyro's record."""
    series = as_series(data, sample_rate)
    if not series:
        raise ProcedureError(f"{proc}: no series record (the plan needs 'record ... as series')")
    if not 0 <= record < len(series):
        raise ProcedureError(f"{proc}: record index {record} out of range (the call has "
                             f"{len(series)} series record(s))")
    s = series[record]
    names = list(s.channels)
    if channel is not None:
        if channel not in s.channels:
            raise ProcedureError(f"{proc}: no channel '{channel}' in {s.source or 'the record'} "
                                 f"(channels: {', '.join(names)})")
        names = [channel]
    elif prefer is not None and any(n.startswith(prefer + "_") for n in names):
        names = [n for n in names if n.startswith(prefer + "_")]
    elif prefer == "gyro" and "omega_out" in names:
        names = ["omega_out"]  # an optical gyro's rate word (its raw counts carry the dither)
    if not names:
        raise ProcedureError(f"{proc}: {s.source or 'the record'} has no channels")
    tau0 = sample_interval(s, sample_rate, proc)
    if scale_factors is not None and len(scale_factors) == 0:
        scale_factors = None
    if scale_factors is not None and len(scale_factors) != len(names):
        raise ProcedureError(f"{proc}: scale_factors has {len(scale_factors)} values for "
                             f"{len(names)} channel(s) ({', '.join(names)})")
    out = []
    T = s.context.get("T_dut") if s.context else None
    for i, name in enumerate(names):
        y = np.asarray(s.channels[name], dtype=float).ravel()
        if not np.all(np.isfinite(y)):
            raise ProcedureError(f"{proc}: channel '{name}' of {s.source or 'the record'} holds "
                                 "NaN or infinite samples")
        k = scale_factors[i] if scale_factors is not None else scale_factor
        if k is not None:
            if not (np.isfinite(k) and k != 0):
                raise ProcedureError(f"{proc}: scale factor must be finite and non-zero; got {k}")
            y = y / float(k)
        axis = name.rsplit("_", 1)[-1] if "_" in name else ""
        suffix = f"_{axis}" if axis in ("x", "y", "z") else ""
        out.append(Channel(name, y, tau0, s.source, suffix,
                           None if T is None else np.asarray(T, dtype=float)))
    if len(out) > 1 and len({c.suffix for c in out}) != len(out):
        raise ProcedureError(f"{proc}: channels {', '.join(names)} cannot be told apart by an "
                             "axis suffix; choose one with channel=")
    return out

"""``vib.gyro_resonance_sweep``: the gyro's structural resonances from a continuous log sweep.

Textbook §3.7, goal 1. The shaker sweeps f(t) = f_a e^{k t} (k = ln 2 x the sweep rate in
octaves per second) at a constant control level A while the gyro's tracking filter (lock-in at
the drive frequency) gives the phasor of the rate oscillation, vib_re + i vib_im, and its
reference frequency vib_f. Each record window of n samples every ``sample`` s holds the window
means; the model of a window mean is exact for the log sweep,

    <H>_w = (A / n) sum_j H(f_w e^{k (j - c) dt}),   H(f) = c0 + sum_m c_m / (1 - r^2 + i r / Q_m),

r = f / f_m, with f_w e^{-k c dt} fixed by the window's mean frequency. Resonances are the runs of
windows where |H| exceeds ``peak_ratio`` x its median; the modal model (one mode per run and the
constant c0) is fitted by complex least squares per orientation and its covariance scaled by the
residual variance (the u comes from the scatter of the data about the fit: the tracking-filter
noise). f_n, Q and the peak gain |c| Q per mode; the resonance-free bands are the complement of
f_n (1 +- 2/Q).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, ParameterEstimate, \
    register_estimator

from ._result import param

SWEEP = "vib.gyro_resonance_sweep"
MAX_MODES = 2
SWEEP_OUT = {"resonance_count": "1",
             **{f"resonance_{q}_{j}": u for j in range(1, MAX_MODES + 1)
                for q, u in (("f", "Hz"), ("q", "1"), ("gain", "rad/s/(m/s^2)"))},
             "resonance_free_low": "Hz", "resonance_free_high": "Hz"}


def modal(f: np.ndarray, x: np.ndarray, m: int) -> np.ndarray:
    """c0 + sum_k c_k / (1 - r^2 + i r / Q_k), x = [c0, (c, fn, Q) per mode]."""
    H = np.full(np.shape(f), x[0], dtype=complex)
    for k in range(m):
        c, fn, Q = x[1 + 3 * k: 4 + 3 * k]
        r = f / fn
        H = H + c / (1 - r * r + 1j * r / Q)
    return H


def window_grid(f_mean: np.ndarray, n: np.ndarray, k: float, dt: float,
                f_end: float = 0.0) -> list[np.ndarray]:
    """The sample frequencies of each window: f_j = f_a e^{k j dt}, j = 1..n, held at ``f_end``
    (> 0) as the sweep holds there, with f_a such that their mean is the window's mean frequency
    (k = 0 or dt = 0: every sample at the mean)."""
    out = []
    for fm, nn in zip(f_mean, n):
        nn = max(int(nn), 1)
        if k == 0.0 or dt <= 0.0 or nn == 1:
            out.append(np.array([fm]))
            continue
        e = np.exp(k * dt * np.arange(1, nn + 1))
        g = fm * e / e.mean()
        if f_end > 0.0 and (g.max() > f_end if k > 0 else g.min() < f_end):
            out.append(_held(fm, e, k, f_end))
        else:
            out.append(g)
    return out


def _held(fm: float, e: np.ndarray, k: float, f_end: float) -> np.ndarray:
    """The grid of a window that reaches the sweep's end: bisect f_a (the mean is monotonic)."""
    clip = np.minimum if k > 0 else np.maximum
    if abs(fm - f_end) <= 1e-12 * f_end:
        return np.full(e.size, f_end)
    lo, hi = sorted((fm / e.max(), fm / e.min()))
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        up = float(np.mean(clip(mid * e, f_end))) > fm
        lo, hi = (lo, mid) if up else (mid, hi)
        if hi - lo <= 1e-16 * hi:
            break
    return clip(0.5 * (lo + hi) * e, f_end)


def window_model(grid: Sequence[np.ndarray], x: np.ndarray, m: int) -> np.ndarray:
    flat = np.concatenate(grid)
    H = modal(flat, x, m)
    ends = np.cumsum([len(g) for g in grid])
    return np.add.reduceat(H, np.r_[0, ends[:-1]]) / np.array([len(g) for g in grid])


def _start(f: np.ndarray, H: np.ndarray, runs: Sequence[tuple[int, int]]) -> list[float]:
    """Start values: f_n at each run's peak, Q from its half-power width, c from Im H there."""
    mag = np.abs(H - np.median(H.real))
    x0 = [float(np.median(H.real))]
    for lo, hi in runs:
        p = lo + int(np.argmax(mag[lo:hi]))
        half = mag[p] / math.sqrt(2)
        a = p
        while a > 0 and mag[a] > half:
            a -= 1
        b = p
        while b < len(f) - 1 and mag[b] > half:
            b += 1
        width = max(f[b] - f[a], 1e-6 * f[p])
        Q = max(f[p] / width, 0.6)
        x0 += [-float((H[p] - x0[0]).imag) / Q, float(f[p]), Q]
    return x0


def fit_modes(grid: Sequence[np.ndarray], f: np.ndarray, H: np.ndarray,
              runs: Sequence[tuple[int, int]]):
    """Complex least squares of the window-mean modal model; (x, cov, residual rms)."""
    from scipy.optimize import least_squares

    m = len(runs)
    x0 = np.array(_start(f, H, runs))
    scale = np.abs(x0) + np.r_[np.max(np.abs(H)) * 1e-6, np.zeros(3 * m)] + 1e-300
    norm = float(np.max(np.abs(H))) or 1.0

    def res(z):
        d = (window_model(grid, z * scale, m) - H) / norm
        return np.concatenate([d.real, d.imag])

    sol = least_squares(res, np.ones(len(x0)), xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        method="lm", max_nfev=20000)
    x = sol.x * scale
    dof = max(len(sol.fun) - len(x), 1)
    s2 = float(sol.fun @ sol.fun) / dof
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2 * np.outer(scale, scale)
    except np.linalg.LinAlgError:
        cov = np.full((len(x), len(x)), np.nan)
    return x, cov, math.sqrt(s2) * norm


def peak_runs(mag: np.ndarray, ratio: float, min_len: int = 2) -> list[tuple[int, int]]:
    """Contiguous runs [lo, hi) of at least ``min_len`` windows above ``ratio`` x the median
    magnitude (a resonance spans its half-power width, several windows of a slow sweep; a
    lone window above is noise)."""
    above = mag > ratio * float(np.median(mag))
    runs, j = [], 0
    while j < len(mag):
        if above[j]:
            k = j
            while k < len(mag) and above[k]:
                k += 1
            if k - j >= min_len:
                runs.append((j, k))
            j = k
        else:
            j += 1
    return runs


def _freq(r: Mapping[str, Any]) -> float:
    v = r.get("vib_f", r.get("freq"))
    if v is None:
        raise ProcedureError(f"{SWEEP}: a window without its frequency: record the channel "
                             "vib_f (the tracking filter's reference) or tag freq")
    return float(v)


def _orientation(o: str, rows: list, k: float, dt: float, ratio: float, f_end: float):
    f = np.array([_freq(r) for r in rows])
    A = np.array([float(r["level"]) for r in rows])
    n = np.array([int(r.get("n", 1) or 1) for r in rows])
    order = np.argsort(f)
    f, A, n = f[order], A[order], n[order]
    rows = [rows[i] for i in order]
    if np.any(A <= 0) or np.any(f <= 0):
        raise ProcedureError(f"{SWEEP}: a window without vibration (level or frequency 0): "
                             "record only while the sweep runs")
    H = np.array([complex(float(r["vib_re"]), float(r["vib_im"])) for r in rows]) / A
    runs = peak_runs(np.abs(H), ratio)
    table = {"f": f.tolist(), "re": H.real.tolist(), "im": H.imag.tolist()}
    if not runs:
        return [], table
    runs = sorted(runs, key=lambda r: -float(np.max(np.abs(H[r[0]:r[1]]))))[:MAX_MODES + 1]
    runs.sort()
    x, cov, rms = fit_modes(window_grid(f, n, k, dt, f_end), f, H, runs)
    table["residual_rms"] = rms
    out = []
    for m in range(len(runs)):
        c, fn, Q = x[1 + 3 * m: 4 + 3 * m]
        C = cov[1 + 3 * m: 4 + 3 * m, 1 + 3 * m: 4 + 3 * m]
        ok = bool(np.all(np.isfinite(C)))
        g = abs(c) * abs(Q)
        J = np.array([math.copysign(abs(Q), c), 0.0, math.copysign(abs(c), Q)])
        out.append({"orientation": o, "f_n": float(fn), "Q": float(abs(Q)), "gain": float(g),
                    "c": float(c),
                    "u_f": math.sqrt(max(C[1, 1], 0.0)) if ok else float("nan"),
                    "u_Q": math.sqrt(max(C[2, 2], 0.0)) if ok else float("nan"),
                    "u_gain": math.sqrt(max(float(J @ C @ J), 0.0)) if ok else float("nan")})
    return out, table


def distinct(found: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One entry per structural mode: resonances of different orientations within 3 combined
    u of f_n (or within each other's half-power width when u is 0) are one mode, reported from
    the orientation where its gain is largest."""
    modes: list[list[dict[str, Any]]] = []
    for d in sorted(found, key=lambda d: d["f_n"]):
        for grp in modes:
            e = grp[0]
            tol = max(3 * math.hypot(e["u_f"], d["u_f"]), 0.5 * e["f_n"] / e["Q"])
            if abs(d["f_n"] - e["f_n"]) <= tol:
                grp.append(d)
                break
        else:
            modes.append([d])
    return [max(g, key=lambda d: d["gain"]) for g in modes]


def response_watch(rows: Sequence[Mapping[str, Any]], *, output_limit: float = 0.0,
                   **_: Any) -> str | None:
    """Runtime guard (the textbook: the resonances must not destroy the gyro): the reason to stop
    the sweep when a window's tracking-filter amplitude exceeds ``output_limit`` (0: off)."""
    if not output_limit or not rows:
        return None
    r = rows[-1]
    mag = math.hypot(float(r.get("vib_re") or 0.0), float(r.get("vib_im") or 0.0))
    if mag <= output_limit:
        return None
    f = r.get("vib_f", r.get("freq"))
    at = f" at {float(f):.4g} Hz" if f is not None else ""
    return (f"the gyro response {mag:.3g} rad/s{at} exceeds the destruction-risk limit "
            f"output_limit = {output_limit:.3g} rad/s")


@register_estimator(
    SWEEP, outputs=SWEEP_OUT, watch=response_watch,
    columns={"orientation": Column("vibration axis of the case (I, O, S)", None, True),
             "level": Column("control level (peak)", "acceleration", True),
             "vib_f": Column("tracking-filter reference (drive) frequency, window mean",
                             "frequency"),
             "freq": Column("drive frequency tag (when vib_f is not recorded)", "frequency"),
             "vib_re": Column("tracking-filter in-phase rate, window mean", "angular_rate",
                              True),
             "vib_im": Column("tracking-filter quadrature rate, window mean", "angular_rate",
                              True),
             "n": Column("samples in the window", "dimensionless")},
    params={"rate": Param("log sweep rate [oct/s] (0: each window at its mean frequency)",
                          "sweep_rate"),
            "sample": Param("sample interval of the windows [s]", "time"),
            "f_stop": Param("end frequency of the sweep, where it holds [Hz] (0: none)",
                            "frequency"),
            "peak_ratio": "a resonance's |H| over its median, default 3",
            "output_limit": Param("destruction-risk limit of the tracking-filter amplitude "
                                  "[rad/s]: the sweep stops above it (0: off)", "angular_rate"),
            "stopped": "why the watch stopped the sweep (set by the executor)",
            "service_band": "the service vibration band [Hz, Hz] (flag a resonance in it)"})
def resonance_sweep(rows, *, rate: float = 0.0, sample: float = 0.0, f_stop: float = 0.0,
                    peak_ratio: float = 3.0, service_band: Sequence[float] = (),
                    output_limit: float = 0.0, stopped: str = "") -> Estimate:
    """Resonances per orientation (f_n, gain, Q from a modal fit of the window means of
    H_gyro(f) along the log sweep), one per structural mode in the numbered outputs, and the
    resonance-free band around the lowest one."""
    rows = list(rows)
    if len(rows) < 8 and not stopped:
        raise ProcedureError(f"{SWEEP}: needs at least 8 windows along the sweep; got "
                             f"{len(rows)}")
    if not (math.isfinite(rate) and math.isfinite(sample)) or rate < 0 or sample < 0:
        raise ProcedureError(f"{SWEEP}: rate and sample must be finite and >= 0")
    k = math.log(2.0) * rate
    found: list[dict[str, Any]] = []
    frf: dict[str, Any] = {}
    warn: list[str] = []
    windows: dict[str, int] = {}
    for o in sorted({str(r.get("orientation")) for r in rows}):
        sel = [r for r in rows if str(r.get("orientation")) == o]
        windows[o] = len(sel)
        if len(sel) < 8 and stopped:
            warn.append(f"orientation {o}: {len(sel)} windows before the stop, not fitted")
            continue
        if len(sel) < 8:
            raise ProcedureError(f"{SWEEP}: orientation {o} has {len(sel)} windows (>= 8)")
        res, frf[o] = _orientation(o, sel, k, sample, peak_ratio, f_stop)
        found += res
    modes = distinct(found)
    params: dict[str, ParameterEstimate] = {
        "resonance_count": param("resonance_count", float(len(modes)), 0.0, "1",
                                 flags=("statistic",))}
    for j, d in enumerate(modes[:MAX_MODES], 1):
        params[f"resonance_f_{j}"] = param(f"resonance_f_{j}", d["f_n"], d["u_f"], "Hz")
        params[f"resonance_q_{j}"] = param(f"resonance_q_{j}", d["Q"], d["u_Q"], "1")
        params[f"resonance_gain_{j}"] = param(f"resonance_gain_{j}", d["gain"], d["u_gain"],
                                              "rad/s/(m/s^2)")
    bands = [(d["f_n"] * (1 - 2 / d["Q"]), d["f_n"] * (1 + 2 / d["Q"])) for d in modes]
    flags = []
    if stopped:
        flags.append("stopped")
        warn.append(f"the sweep was stopped: {stopped}")
    if output_limit and any(math.hypot(float(r["vib_re"]), float(r["vib_im"])) > output_limit
                            for r in rows):
        flags.append("response_limit")
    top = max((max(t["f"]) for t in frf.values()), default=0.0)
    if f_stop > 0.0 and top < f_stop * (1.0 - 1e-9) and not stopped:
        warn.append(f"the windows end at {top:.4g} Hz, before the sweep reaches f_stop = "
                    f"{f_stop:.4g} Hz: windows x window is shorter than log2(f_stop / f_start) "
                    "/ rate; resonances above it are not searched")
    if modes:
        params["resonance_free_low"] = param("resonance_free_low", max(bands[0][0], 0.0), 0.0,
                                             "Hz", flags=("statistic",))
        params["resonance_free_high"] = param("resonance_free_high", bands[0][1], 0.0, "Hz",
                                              flags=("statistic",))
    if len(modes) > MAX_MODES:
        warn.append(f"{len(modes)} resonances found; the outputs number the lowest "
                    f"{MAX_MODES} (all are in extra['resonances'])")
    if len(service_band) == 2:
        lo, hi = sorted(float(v) for v in service_band)
        for d in found:
            if lo <= d["f_n"] <= hi:
                warn.append(f"resonance at {d['f_n']:.4g} Hz ({d['orientation']}) lies in the "
                            "service band: vibration isolation needed")
    return Estimate(procedure=SWEEP, parameters=params, warnings=tuple(warn),
                    flags=tuple(flags), extra={"windows": windows, "resonances": found, "modes": modes, "excluded_bands": bands,
                           "frf": frf})


__all__ = ["distinct", "fit_modes", "modal", "peak_runs", "resonance_sweep", "response_watch",
           "window_grid", "window_model"]

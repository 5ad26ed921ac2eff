"""Power spectral density of a static record: ``stats.psd_welch``, ``stats.psd_fit`` and the
procedure ``noise.psd``.

Convention: S(f) is the **two-sided** PSD (quoted for f > 0), half the one-sided Welch density;
the noise forms are N² (white), B²/(2π f) (flicker), (K/2π)²/f² (random walk) and
(2π f)² τ0 Q² (quantisation). Welch: Hann window, 50 % overlap, constant detrend, segment
length 2^floor(log2(N/8)) (at least 8 segments). Fit: log bins (10 per decade), weighted NNLS
of c₋₂ f⁻² + c₋₁ f⁻¹ + c₀ + c₂ f² with weights n_eff / S_model², band without the two lowest
bins and above 0.4 fs, spectral lines (a bin 10 dB above the median of its neighbours) left
out and reported as tones.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import signal

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, Param, ParameterEstimate, register_estimator

from ._result import param
from ._series import Channel, channels
from .allan_fit import _nnls_weighted
from .noise_allan import SERIES_PARAMS, fit_channel
from .noise_sim import demote_undetected, monte_carlo

ENBW_HANN = 1.5          # equivalent noise bandwidth of the Hann window, bins
TONE_DB = 10.0
PSD_TERMS = ("N", "B", "K", "Q")
POWER = {"K": -2, "B": -1, "N": 0, "Q": 2}


def psd_welch(y: np.ndarray, tau0: float, segment: int | None = None) -> dict[str, Any]:
    """Welch two-sided PSD: ``{f, psd, asd, n_segments, segment, notes}`` (f > 0 only)."""
    n = y.size
    notes = []
    L = segment or 2 ** int(math.floor(math.log2(max(n / 8.0, 2.0))))
    if n < 8 * L:
        L2 = 2 ** int(math.floor(math.log2(max(n / 8.0, 2.0))))
        notes.append(f"segment length reduced from {L} to {L2} samples (N < 8 L)")
        L = L2
    if L < 4:
        raise ProcedureError(f"stats.psd_welch: {n} samples are too few for a Welch estimate")
    f, S1 = signal.welch(y, fs=1.0 / tau0, window="hann", nperseg=L, noverlap=L // 2,
                         detrend="constant", scaling="density", return_onesided=True)
    keep = f > 0
    S = S1[keep] / 2.0
    nseg = 1 + (n - L) // (L - L // 2)
    return {"f": f[keep], "psd": S, "asd": np.sqrt(S), "n_segments": int(nseg), "segment": L,
            "notes": notes}


def _log_bins(f: np.ndarray, S: np.ndarray, per_decade: int = 10):
    edges = 10 ** (np.arange(math.floor(math.log10(f[0]) * per_decade),
                             math.ceil(math.log10(f[-1]) * per_decade) + 2) / per_decade)
    idx = np.digitize(f, edges)
    fb, Sb, kb = [], [], []
    for i in np.unique(idx):
        m = idx == i
        fb.append(float(np.exp(np.mean(np.log(f[m])))))
        Sb.append(float(np.mean(S[m])))
        kb.append(int(m.sum()))
    return np.array(fb), np.array(Sb), np.array(kb)


def tones(f: np.ndarray, S: np.ndarray, width: int = 8) -> np.ndarray:
    """Indices of spectral lines: more than 10 dB above the median of their neighbours."""
    n = S.size
    if n < 2:
        return np.zeros(0, dtype=int)
    # the neighbours of every bin at once: a NaN-padded sliding window without its centre
    pad = np.concatenate([np.full(width, np.nan), np.asarray(S, float), np.full(width, np.nan)])
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * width + 1)
    nb = np.delete(win, width, axis=1)
    med = np.nanmedian(nb, axis=1)
    return np.flatnonzero(S > 10 ** (TONE_DB / 10.0) * med).astype(int)


def psd_fit(w: dict[str, Any], tau0: float, band: tuple[float, float] | None = None,
            max_iter: int = 10) -> dict[str, Any]:
    """N, B, K, Q from the Welch PSD by weighted NNLS on log bins; status per term."""
    f, S = w["f"], w["psd"]
    line = tones(f, S)
    ok = np.ones(f.size, dtype=bool)
    ok[line] = False
    fs = 1.0 / tau0
    fb, Sb, kb = _log_bins(f[ok], S[ok])
    use = np.arange(fb.size) >= 2
    hi = 0.4 * fs if band is None else band[1]
    lo = 0.0 if band is None else band[0]
    use &= (fb <= hi) & (fb >= lo)
    if use.sum() < 4 or fb[use][-1] / fb[use][0] < 10.0:
        raise ProcedureError("stats.psd_fit: the fit band must span at least one decade with 4 "
                             "or more bins (a longer record)")
    fb, Sb, kb = fb[use], Sb[use], kb[use]
    # Q: the exact PSD of a white error on the integrated output, (4/τ0) sin²(π f τ0) Q², whose
    # low-frequency form is (2π f)² τ0 Q²; fitting f² itself biases N near the Nyquist band
    A = np.column_stack([fb ** POWER[t] if t != "Q" else
                         (np.sin(np.pi * fb * tau0) * 2.0 / np.pi / tau0) ** 2 for t in PSD_TERMS])
    neff = np.maximum(kb * w["n_segments"] / ENBW_HANN, 1.0)
    c = _nnls_weighted(A, Sb, neff / Sb**2)
    for _ in range(max_iter):
        m = A @ c
        c_new = _nnls_weighted(A, Sb, neff / np.where(m > 0, m, Sb) ** 2)
        done = np.max(np.abs(c_new - c) / np.maximum(np.abs(c_new), 1e-300 + np.abs(c))) < 1e-6
        c = c_new
        if done:
            break
    m = A @ c
    W = neff / np.where(m > 0, m, Sb) ** 2
    Aw = A * np.sqrt(W)[:, None]
    scale = np.linalg.norm(Aw, axis=0)
    cov = np.linalg.pinv((Aw / scale).T @ (Aw / scale)) / np.outer(scale, scale)
    conv = {"N": lambda x: math.sqrt(x), "K": lambda x: 2 * math.pi * math.sqrt(x),
            "B": lambda x: math.sqrt(2 * math.pi * x),
            # the Q column tends to (2 f)^2 at low f, so c = pi^2 tau0 Q^2 (not (2 pi)^2 tau0 Q^2,
            # which read Q at half its value)
            "Q": lambda x: math.sqrt(x / (math.pi**2 * tau0))}
    value, u, status = {}, {}, {}
    f_low = fs / w["segment"]
    for k, t in enumerate(PSD_TERMS):
        uC = math.sqrt(max(cov[k, k], 0.0))
        share = c[k] * A[:, k] / np.where(m > 0, m, 1.0)
        if c[k] > 0:
            value[t] = conv[t](c[k])
            u[t] = value[t] * uC / (2 * c[k])
            status[t] = "dominant" if np.any(share > 0.5) else "present"
        else:
            value[t], u[t] = 0.0, conv[t](uC)
            probe = 2 * uC * A[:, k]
            status[t] = "absent" if np.any(probe > 0.5 * (m + probe)) else "not_identifiable"
        if t in ("B", "K") and status[t] != "dominant" and fb[0] <= 2 * f_low:
            status[t] = "not_resolved" if status[t] == "not_identifiable" else status[t]
    return {"value": value, "u": u, "status": status, "c": dict(zip(PSD_TERMS, c)),
            "f_bins": fb, "psd_bins": Sb, "psd_fit": m,
            "tones": [{"f_Hz": float(f[i]), "rms": float(math.sqrt(2 * S[i] * (f[1] - f[0])
                                                                     * ENBW_HANN))}
                      for i in line]}


def psd_monte_carlo(fit: dict[str, Any], y_size: int, tau0: float, trials: int, seed: int,
                    band: tuple[float, float] | None = None) -> dict[str, Any]:
    """Replace the fit-only u (which takes the Welch bins as independent; neighbouring bins of
    a Hann window with 50 % overlap are not) by the scatter of ``trials`` refits of records
    simulated with the fitted terms; the detection limits of the terms fitted at zero widen by
    the median ratio. Returns ``fit`` updated (``uncertainty`` says which u it holds)."""
    coeffs = {t: fit["value"][t] for t in PSD_TERMS}

    def refit(y: np.ndarray) -> dict[str, float]:
        return psd_fit(psd_welch(y, tau0), tau0, band)["value"]

    mc = monte_carlo(refit, y_size, tau0, coeffs, int(trials), seed)
    fit["uncertainty"] = "fit-only"
    if mc["trials"] >= 2:
        found = [t for t in PSD_TERMS if fit["value"][t] > 0 and fit["u"][t] > 0]
        ratio = float(np.median([mc["u"][t] / fit["u"][t] for t in found])) if found else 1.0
        for t in PSD_TERMS:
            fit["u"][t] = mc["u"][t] if fit["value"][t] > 0 else \
                fit["u"][t] * math.sqrt(max(ratio, 1.0))
        fit["uncertainty"] = f"monte_carlo ({mc['trials']} records)"
        demote_undetected(fit["status"], fit["value"], fit["u"])
    return fit


def _one(series: Any, proc: str, **kw: Any) -> Channel:
    chans = channels(series, proc, **kw)
    if len(chans) > 1:
        raise ProcedureError(f"{proc}: the record has channels {', '.join(c.name for c in chans)}"
                             "; choose one with channel=")
    return chans[0]


def _table(w: dict[str, Any]) -> list[dict[str, float]]:
    return [{"f_Hz": float(a), "psd_two_sided": float(b), "asd": float(c),
             "u_rel": float(1.0 / math.sqrt(w["n_segments"]))}
            for a, b, c in zip(w["f"], w["psd"], w["asd"])]


@register_estimator("stats.psd_welch", kind="series",
                    outputs={"n_segments": "", "segment_length": "", "resolution": "Hz",
                             "variance": "V^2"},
                    params={**SERIES_PARAMS, "segment": "segment length in samples (default "
                                                        "2^floor(log2(N/8)))",
                            "unit": "output unit of the channel, default 'V'"})
def stats_psd_welch(series, *, channel: str | None = None, record: int = 0,
                    sample_rate: float | None = None, segment: int | None = None,
                    unit: str = "V") -> Estimate:
    """Two-sided PSD S(f) (Welch, Hann, 50 % overlap, constant detrend) and the ASD sqrt(S).

    The table (f_Hz, psd_two_sided, asd) is in the result; a one-sided PSD is 2 S(f).
    """
    ch = _one(series, "stats.psd_welch", channel=channel, record=record, sample_rate=sample_rate)
    w = psd_welch(ch.y, ch.tau0, segment)
    df = float(w["f"][1] - w["f"][0]) if w["f"].size > 1 else float("nan")
    ps = {"n_segments": param("n_segments", float(w["n_segments"]), 0.0, ""),
          "segment_length": param("segment_length", float(w["segment"]), 0.0, ""),
          "resolution": param("resolution", df, 0.0, "Hz"),
          "variance": param("variance", float(2 * np.sum(w["psd"]) * df), 0.0, f"{unit}^2")}
    return Estimate(procedure="stats.psd_welch", parameters=ps, warnings=tuple(w["notes"]),
                    extra={"table": _table(w)})


def _fit_params(fit: dict[str, Any], units: dict[str, str]) -> list[ParameterEstimate]:
    how = "fit_only" if fit.get("uncertainty", "fit-only") == "fit-only" else "monte_carlo"
    return [param(f"psd_allan_{t}", fit["value"][t], fit["u"][t], units[t],
                  flags=[fit["status"][t], how]) for t in PSD_TERMS]


_V_UNITS = {"N": "V*s^0.5", "B": "V", "K": "V/s^0.5", "Q": "V*s"}
_A_UNITS = {"N": "m/s^1.5", "B": "m/s^2", "K": "m/s^2.5", "Q": "m/s"}
FIT_PARAMS = {"f_min": Param("lowest frequency of the fit band [Hz]", "frequency"),
              "f_max": Param("highest frequency of the fit band [Hz] (default 0.4 fs)",
                             "frequency"),
              "monte_carlo": "simulated records for the uncertainty (0: fit-only u, which "
                             "takes the Welch bins as independent)",
              "seed": "seed of the Monte Carlo generator, default 0"}


@register_estimator("stats.psd_fit", kind="series",
                    outputs={f"psd_allan_{t}": u for t, u in _V_UNITS.items()},
                    params={**SERIES_PARAMS, **FIT_PARAMS,
                            "unit": "output unit of the channel, default 'V'"})
def stats_psd_fit(series, *, channel: str | None = None, record: int = 0,
                  sample_rate: float | None = None, f_min: float | None = None,
                  f_max: float | None = None, monte_carlo: int = 0, seed: int = 0,
                  unit: str = "V") -> Estimate:
    """N, B, K, Q from the two-sided Welch PSD (R is not identifiable from a PSD).

    Weighted NNLS on log-binned S(f); spectral lines excluded and listed in ``tones``.
    """
    ch = _one(series, "stats.psd_fit", channel=channel, record=record, sample_rate=sample_rate)
    w = psd_welch(ch.y, ch.tau0)
    band = None if f_min is None and f_max is None else \
        (f_min or 0.0, f_max or 0.4 / ch.tau0)
    fit = psd_fit(w, ch.tau0, band)
    if monte_carlo > 0:
        psd_monte_carlo(fit, ch.y.size, ch.tau0, monte_carlo, seed, band)
    units = {t: u.replace("V", unit) for t, u in _V_UNITS.items()}
    ps = {p.name: p for p in _fit_params(fit, units)}
    return Estimate(procedure="stats.psd_fit", parameters=ps, warnings=tuple(w["notes"]),
                    extra={"tones": fit["tones"], "table": _table(w)})


@register_estimator("noise.psd", kind="series",
                    outputs={**{f"psd_allan_{t}": u for t, u in _A_UNITS.items()},
                             "psd_white_level": "(m/s^2)^2/Hz", "band_rms": "m/s^2",
                             "allan_psd_ratio_N": ""},
                    params={**SERIES_PARAMS, **FIT_PARAMS,
                            "scale_factor": "static scale factor, output unit per m/s^2 "
                                            "(default 1: already SI)",
                            "band": "band of the RMS value, f1,f2 in Hz (default: all)"})
def noise_psd(series, *, channel: str | None = None, record: int = 0,
              sample_rate: float | None = None, f_min: float | None = None,
              f_max: float | None = None, scale_factor: float = 1.0,
              band: list | None = None, monte_carlo: int = 50, seed: int = 0) -> Estimate:
    """PSD of a static accelerometer record: N, B, K, Q, white level, tones, band RMS.

    Two-sided Welch PSD of the record divided by the scale factor; psd_fit terms; the ratio
    of N from the PSD to N from the Allan fit of the same record (should be 1 within u).
    """
    proc = "noise.psd"
    ch = _one(series, proc, channel=channel, record=record, sample_rate=sample_rate,
              scale_factor=scale_factor)
    w = psd_welch(ch.y, ch.tau0)
    fb = None if f_min is None and f_max is None else (f_min or 0.0, f_max or 0.4 / ch.tau0)
    fit = psd_fit(w, ch.tau0, fb)
    if monte_carlo > 0:
        psd_monte_carlo(fit, ch.y.size, ch.tau0, monte_carlo, seed, fb)
    ps = {p.name: p for p in _fit_params(fit, _A_UNITS)}
    c0 = fit["c"]["N"]
    ps["psd_white_level"] = param("psd_white_level", c0, 2 * fit["value"]["N"] * fit["u"]["N"],
                                  "(m/s^2)^2/Hz")
    f, S = w["f"], w["psd"]
    lo, hi = (float(band[0]), float(band[1])) if band else (0.0, math.inf)
    sel = (f >= lo) & (f <= hi)
    df = float(f[1] - f[0])
    ps["band_rms"] = param("band_rms", float(math.sqrt(2 * np.sum(S[sel]) * df)), 0.0, "m/s^2")
    _, afit = fit_channel(ch, monte_carlo_trials=0)
    nA, nP = afit.value["N"], fit["value"]["N"]
    ratio = nP / nA if nA > 0 else float("nan")
    u_ratio = ratio * math.hypot(fit["u"]["N"] / nP if nP else 0.0,
                                 afit.u["N"] / nA if nA else 0.0) if nA > 0 else float("nan")
    ps["allan_psd_ratio_N"] = param("allan_psd_ratio_N", ratio, u_ratio, "")
    return Estimate(procedure=proc, parameters=ps, warnings=tuple(w["notes"]),
                    extra={"tones": fit["tones"], "table": _table(w),
                           "status": fit["status"]})

"""Frequency-response and resonance-search estimators of a single accelerometer on a shaker.

``dyn.accel_frequency_response`` and ``vib.accel_resonance_search``. Readings are tracking-filter
phasors at the drive frequency, recorded with the DUT: ``u_dre``, ``u_dim`` (DUT, output units)
and ``u_ctrl_re``, ``u_ctrl_im`` (control accelerometer, m/s^2), each with its ``_u``; the
frequency is the tag ``freq`` or the channel ``u_freq``. H = Y_DUT / Y_ctrl in output units per
m/s^2 (convention y = Re{Y e^{j w t}}).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np
from scipy.optimize import least_squares

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder
from ._resonance_fit import (DEGREE, MIN_POINTS, SPAN, fit_peak, half_power_q, peak_freq,
                             peak_freq_grad)
from ._rows import check_rows

_PHASOR_COLS = {
    "u_dre": Column("DUT phasor at the drive frequency, real part", "channel", True),
    "u_dim": Column("DUT phasor, imaginary part", "channel", True),
    "u_ctrl_re": Column("control accelerometer phasor, real part", "acceleration", True),
    "u_ctrl_im": Column("control accelerometer phasor, imaginary part", "acceleration", True),
    "freq": Column("drive frequency (or the channel u_freq)", "frequency"),
}
_DB3 = 10 ** 0.3


def transfer(rows: Sequence[Mapping[str, Any]], proc: str):
    """(f, H, sigma_H) per row: H = Y/Yc and the standard uncertainty of each of Re H, Im H."""
    f, H, s = [], [], []
    for r in rows:
        fr = r.get("freq", r.get("u_freq"))
        try:
            Y = complex(float(r["u_dre"]), float(r["u_dim"]))
            Yc = complex(float(r["u_ctrl_re"]), float(r["u_ctrl_im"]))
        except (KeyError, TypeError, ValueError):
            raise ProcedureError(f"{proc}: every reading needs u_dre, u_dim, u_ctrl_re and "
                                 f"u_ctrl_im (record the vibration channels of the DUT)") from None
        if fr is None or not float(fr) > 0 or abs(Yc) == 0:
            raise ProcedureError(f"{proc}: a reading without drive frequency or control level "
                                 f"(tag 'freq'; was the shaker on?)")
        h = Y / Yc
        uY2 = (float(r.get("u_dre_u", 0.0)) ** 2 + float(r.get("u_dim_u", 0.0)) ** 2) / 2
        uC2 = (float(r.get("u_ctrl_re_u", 0.0)) ** 2 + float(r.get("u_ctrl_im_u", 0.0)) ** 2) / 2
        sig = math.sqrt((uY2 + abs(h) ** 2 * uC2) / abs(Yc) ** 2)
        f.append(float(fr))
        H.append(h)
        s.append(max(sig, 1e-15 * abs(h)))
    return np.array(f), np.array(H), np.array(s)


def noise_floor_sigma(rows: Sequence[Mapping[str, Any]], H: np.ndarray) -> np.ndarray:
    """sigma of each window's H from the sweep's noise floor: the median over its windows of
    the DUT's and the control channel's batch-means u (a window's own u on a sweep also holds
    the response's change across it, largest at a peak)."""
    def med(a: str, b: str) -> float:
        return float(np.median([(float(r.get(a, 0.0)) ** 2 + float(r.get(b, 0.0)) ** 2) / 2
                                for r in rows]))

    uY2, uC2 = med("u_dre_u", "u_dim_u"), med("u_ctrl_re_u", "u_ctrl_im_u")
    Yc = np.abs([complex(float(r["u_ctrl_re"]), float(r["u_ctrl_im"])) for r in rows])
    sig = np.sqrt(uY2 + np.abs(H) ** 2 * uC2) / Yc
    return np.maximum(sig, 1e-15 * np.abs(H))


def model(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """H(f) = K e^{-j w tau} / (1 - z^2 + 2 j xi z), z = f/f0."""
    K, f0, xi, tau = p
    z = f / f0
    return K * np.exp(-2j * np.pi * f * tau) / (1 - z * z + 2j * xi * z)


def levy(f: np.ndarray, H: np.ndarray) -> tuple[float, float, float]:
    """Levy's linear LS on 1/H = x1 - x2 W^2 + j x3 W (delay ignored): K, f0, xi."""
    W = 2 * np.pi * f
    inv = 1 / H
    A = np.concatenate([np.column_stack([np.ones_like(W), -W ** 2, 0 * W]),
                        np.column_stack([0 * W, 0 * W, W])])
    b = np.concatenate([inv.real, inv.imag])
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    x1, x2, x3 = x
    if not (x1 != 0 and x2 / x1 > 0):
        raise ProcedureError("dyn.accel_frequency_response: no second-order resonance in the "
                             "data (Levy fit: x2/x1 <= 0); widen the band toward f0")
    w0 = math.sqrt(x1 / x2)
    return 1 / x1, w0 / (2 * np.pi), x3 * w0 / (2 * x1)


def _residuals(p, f, H, s):
    r = (H - model(p, f)) / s
    return np.concatenate([r.real, r.imag])


def _figures(K: float, f0: float, xi: float) -> dict[str, float]:
    """Peak, bandwidths and the -3 dB frequency of the fitted second-order model."""
    a = 1 - 2 * xi * xi
    if xi < 1 / math.sqrt(2):
        zp = math.sqrt(a)
        peak_db = 20 * math.log10(1 / (2 * xi * math.sqrt(1 - xi * xi)))
        fpk = f0 * zp
    else:
        peak_db, fpk = 0.0, 0.0
    z3 = math.sqrt(a + math.sqrt(a * a + _DB3 - 1))
    disc = a * a - 1 + 1 / _DB3
    if peak_db > 10 * 0.3 and disc >= 0:  # the +3 dB crossing below the peak
        fbw = f0 * math.sqrt(a - math.sqrt(disc))
    else:
        fbw = f0 * z3
    return {"peak_gain_db": peak_db, "peak_freq": fpk, "bandwidth": fbw, "freq_m3db": f0 * z3}


@register_estimator(
    "dyn.accel_frequency_response",
    outputs={"dyn_scale_factor_x": "V/(m/s^2)", "natural_freq_x": "Hz", "damping_ratio_x": "1",
             "delay_x": "s", "peak_gain_db_x": "1", "peak_freq_x": "Hz", "bandwidth_x": "Hz",
             "freq_m3db_x": "Hz", "freq_phase90_x": "Hz"},
    columns=_PHASOR_COLS,
    params={"fit_delay": "fit the measurement delay tau_d (default True)",
            "weights": "'auto' (relative when n - p >= 3, else absolute), 'absolute' or 'relative'",
            "unit": "output unit of the channel, default 'V'"})
def frequency_response(rows: Sequence[Mapping[str, Any]], *, fit_delay: bool = True,
                       weights: str = "auto", unit: str = "V") -> Estimate:
    """K, f0, xi and tau_d by a weighted complex nonlinear LS of H_j = Y_DUT/Y_ctrl on
    K e^{-j w tau}/(1 - z^2 + 2 j xi z), started from Levy's linear fit; peak, bandwidth,
    -3 dB and 90-degree frequencies from the fitted model, with uncertainties by the delta
    method. ``resonance_not_reached`` when the band ends below 0.5 f0, ``peak_exceeds_3dB``
    when the peak is above +3 dB (then ``bandwidth`` is the +3 dB crossing below the peak)."""
    proc = "dyn.accel_frequency_response"
    rows = check_rows(rows, proc, 4)
    f, H, s = transfer(rows, proc)
    K0, f00, xi0 = levy(f, H)
    p0 = np.array([K0, f00, max(xi0, 1e-3), 0.0])
    free = [0, 1, 2] + ([3] if fit_delay else [])

    def res(q):
        p = p0.copy()
        p[free] = q
        return _residuals(p, f, H, s)

    sol = least_squares(res, p0[free], method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=2000, x_scale=np.maximum(np.abs(p0[free]), [1e-9, 1, 1e-3, 1e-6][:len(free)]))
    p = p0.copy()
    p[free] = sol.x
    n, k = 2 * len(f), len(free)
    J = sol.jac
    try:
        cov = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise ProcedureError(f"{proc}: the fit is singular (too few frequencies?)") from None
    chi2 = float(np.sum(sol.fun ** 2))
    dof = n - k
    rel = weights == "relative" or (weights == "auto" and dof >= 3)
    if rel and dof > 0:
        cov = cov * chi2 / dof
    b = Builder(proc)
    sl = b.add_base(p[free], cov, dof=dof if rel else None)
    idx = {j: sl.start + i for i, j in enumerate(free)}

    def P(z):
        q = p.copy()
        for j, i in idx.items():
            q[j] = z[i]
        return q

    b.out("dyn_scale_factor_x", f"{unit}/(m/s^2)", lambda z: P(z)[0])
    b.out("natural_freq_x", "Hz", lambda z: P(z)[1])
    b.out("damping_ratio_x", "1", lambda z: P(z)[2])
    b.out("delay_x", "s", lambda z: P(z)[3])
    for name in ("peak_gain_db", "peak_freq", "bandwidth", "freq_m3db"):
        b.out(f"{name}_x", "1" if name == "peak_gain_db" else "Hz",
              lambda z, nm=name: _figures(*P(z)[:3])[nm])
    b.out("freq_phase90_x", "Hz", lambda z: P(z)[1])
    K, f0, xi, tau = p
    if f.max() < 0.5 * f0:
        b.flag("resonance_not_reached")
        c = cov[1, 2] / math.sqrt(cov[1, 1] * cov[2, 2]) if cov[1, 1] > 0 and cov[2, 2] > 0 else 0.0
        b.extra["corr_f0_xi"] = float(c)
    if _figures(K, f0, xi)["peak_gain_db"] > 3.0:
        b.flag("peak_exceeds_3dB")
    if int(np.sum(np.abs(np.log2(f / f0)) <= 1)) < 3:
        b.warnings.append("fewer than 3 frequencies within a factor 2 of f0: the peak is not "
                          "measured directly")
    Hm = model(p, f)
    sign = -1.0 if K < 0 else 1.0
    b.extra["freq_response"] = [
        {"f": float(fj), "mag": float(abs(hj)), "mag_db": float(20 * np.log10(abs(hj) / abs(K))),
         "phase_lag_deg": float(-np.degrees(np.angle(sign * hj))), "u_mag": float(sj)}
        for fj, hj, sj in zip(f, H, s)]
    b.extra["levy"] = {"K": float(K0), "f0": float(f00), "xi": float(xi0)}
    b.extra["chi2"] = chi2
    b.residuals = np.abs(H - Hm)
    return b.estimate()


# --------------------------------------------------------------------------- resonance search

REF_WINDOWS = 8


def reference_level(f: np.ndarray, H: np.ndarray, f_ref: float) -> tuple[float, float, int]:
    """20 log10 |H| at ``f_ref`` [dB] from a quadratic in ln f through the REF_WINDOWS distinct
    windows nearest it; its u from the quadratic's residuals and their dof (a window's own u on
    a sweep also holds the response's change across it; one window alone carries its noise)."""
    lf, first = np.unique(np.log(f), return_index=True)
    db = 20 * np.log10(np.abs(H[first]))
    x0 = math.log(f_ref)
    if len(lf) < REF_WINDOWS:
        return float(np.interp(x0, lf, db)), 0.0, 0
    near = np.sort(np.argsort(np.abs(lf - x0))[:REF_WINDOWS])
    A = np.vander(lf[near] - x0, 3)
    coef, *_ = np.linalg.lstsq(A, db[near], rcond=None)
    r = db[near] - A @ coef
    dof = REF_WINDOWS - 3
    u2 = float(r @ r) / dof * float(np.linalg.inv(A.T @ A)[2, 2])
    return float(coef[2]), math.sqrt(max(u2, 0.0)), dof


def find_peaks_db(f: np.ndarray, db: np.ndarray, prominence: float) -> list[dict[str, float]]:
    """Local maxima of a dB curve over log f with the given prominence; parabolic vertex,
    gain and Q = f_r / (f2 - f1) from the interpolated -3 dB points."""
    out = []
    lf = np.log(f)
    for i in range(1, len(f) - 1):
        if not (db[i] >= db[i - 1] and db[i] > db[i + 1]):
            continue
        # prominence: drop to the higher of the two side minima before a higher peak
        j = i
        while j > 0 and db[j - 1] <= db[i]:
            j -= 1
        left = db[j:i + 1].min()
        j = i
        while j < len(db) - 1 and db[j + 1] <= db[i]:
            j += 1
        right = db[i:j + 1].min()
        if db[i] - max(left, right) < prominence:
            continue
        x = lf[i - 1:i + 2]
        y = db[i - 1:i + 2]
        c2, c1, c0 = np.polyfit(x - x[1], y, 2)
        dx = -c1 / (2 * c2) if c2 < 0 else 0.0
        fr = float(np.exp(x[1] + dx))
        gain = float(c0 + c1 * dx + c2 * dx * dx)
        half = gain - 3.0103
        f1 = _cross(lf, db, i, half, -1)
        f2 = _cross(lf, db, i, half, +1)
        Q = fr / (f2 - f1) if f1 and f2 and f2 > f1 else float("nan")
        out.append({"f_r": fr, "gain_db": gain, "Q": float(Q)})
    return out


def _cross(lf, db, i, level, step) -> float | None:
    j = i
    while 0 <= j + step < len(db) and db[j + step] > level:
        j += step
    k = j + step
    if not 0 <= k < len(db):
        return None
    t = (db[j] - level) / (db[j] - db[k])
    return float(np.exp(lf[j] + t * (lf[k] - lf[j])))


def _mismatch(pk: Mapping[str, float], o: Mapping[str, float], pf, mismatch: float) -> bool:
    """Up and down f_r differ by more than ``mismatch`` relative and, when both sweeps were
    fitted, by more than 3 u of the difference (a broad peak's f_r scatters by percents)."""
    if pf is None:
        return abs(o["f_r"] / pk["f_r"] - 1) > mismatch
    fr, u2 = [], 0.0
    for x in pf:
        g = peak_freq_grad(x.f0, x.xi)
        fr.append(peak_freq(x.f0, x.xi))
        u2 += float(g @ x.cov @ g)
    d = abs(fr[0] - fr[1])
    return d > mismatch * fr[0] and d > 3 * math.sqrt(u2)


SWEEP_CYCLES = 20  # cycles within the half-power bandwidth of the sharpest expected peak
WINDOW_CYCLES = 10  # cycles of the lowest frequency in one tracking-filter window


def advise_sweep(params: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Check-time advice on a resonance search's sweep (call parameters in SI: f_start, f_stop
    [Hz], rate [oct/s], window [s], windows, expected_q): the sweep rate against the sharpest
    expected peak (>= SWEEP_CYCLES cycles in its half-power bandwidth; MIN_POINTS windows across
    the local fit), the window against the lowest frequency, the windows against the sweep."""
    try:
        f1, f2 = float(params["f_start"]), float(params["f_stop"])
        rate, window = float(params["rate"]), float(params["window"])
        windows, q = float(params.get("windows", 0)), float(params.get("expected_q", 0))
    except (KeyError, TypeError, ValueError):
        return []
    if not (f1 > 0 and f2 > 0 and rate > 0 and window > 0):
        return []
    lo, k, out = min(f1, f2), math.log(2) * rate, []
    if q > 0:
        cycles = lo / (q * k)
        if cycles < SWEEP_CYCLES:
            out.append(f"at {rate * 60:.3g} oct/min a peak of Q {q:g} at {lo:.4g} Hz passes its "
                       f"half-power bandwidth in {cycles:.3g} cycles ({SWEEP_CYCLES} needed): "
                       f"sweep slower, or give the expected_q you expect")
        per = 2 * SPAN / (q * k * window)
        if per < MIN_POINTS:
            out.append(f"a peak of Q {q:g} spans {per:.3g} windows of {window:g} s over the "
                       f"local fit's +-{SPAN:g} half-power bandwidths ({MIN_POINTS} needed): "
                       f"shorter windows or a slower sweep")
    if window * lo < WINDOW_CYCLES:
        out.append(f"a {window:g} s window holds {window * lo:.3g} cycles at {lo:.4g} Hz "
                   f"({WINDOW_CYCLES} needed for a tracking-filter phasor)")
    sweep = abs(math.log2(f2 / f1)) / rate
    if windows > 0 and windows * window < sweep * (1 - 1e-9):
        out.append(f"{windows:g} windows of {window:g} s record {windows * window:.4g} s of the "
                   f"{sweep:.4g} s sweep: its last part is not recorded")
    return out


@register_estimator(
    "vib.accel_resonance_search",
    outputs={"resonance_freq_1": "Hz", "resonance_q_1": "1", "resonance_gain_db_1": "1",
             "resonance_freq_2": "Hz", "resonance_q_2": "1", "resonance_gain_db_2": "1"},
    columns={**_PHASOR_COLS, "direction": Column("'up' or 'down' sweep"),
             "t": Column("window time (orders the windows of a sweep)", "time")},
    params={"prominence": Param("peak prominence [dB], default 3"),
            "mismatch": Param("relative up/down difference of f_r that flags up_down_mismatch, "
                              "default 0.01"),
            "background_degree": Param("degree of the local fit's background polynomial, "
                                       "default 3"),
            "span": Param("half-power bandwidths fitted on each side of a peak, default 1.5"),
            "weights": Param("'noise': each window weighted by the sweep's noise floor (the "
                             "median window u, default); 'window': by its own batch-means u")},
    advise=advise_sweep)
def resonance_search(rows: Sequence[Mapping[str, Any]], *, prominence: float = 3.0,
                     mismatch: float = 0.01, background_degree: int = DEGREE,
                     span: float = SPAN, weights: str = "noise") -> Estimate:
    """Transmissibility T(f) = |Y/Y_ctrl| from tracking-filter windows of a log sweep (up and
    down); peaks with >= ``prominence`` dB placed on the dB curve, then f_r and the half-power
    Q from a local second-order fit of each sweep's complex windows (``_resonance_fit``: a
    polynomial background, the window's averaging and the sweep's lag modelled; the mean of up
    and down, u from the fits' residuals, dof Welch-Satterthwaite over the two fits). The gain
    is the peak of the fitted stationary model in dB over the transmissibility at the lowest
    frequency every sweep covers (the peak finder's parabolic gain, in ``resonances``, reads a
    Q = 10 peak 0.04 dB low). The two most prominent peaks
    are reported by frequency; an up/down f_r difference above ``mismatch`` (and 3 u of it)
    flags ``up_down_mismatch``, more than one peak ``fixture_resonance_in_band``, a local fit that
    does not converge ``peak_fit_failed`` (the peak finder's values then)."""
    proc = "vib.accel_resonance_search"
    rows = check_rows(rows, proc, 8)
    if weights not in ("noise", "window"):
        raise ProcedureError(f"{proc}: weights must be 'noise' or 'window', not {weights!r}")
    if int(background_degree) != background_degree or not 0 <= background_degree <= 5:
        raise ProcedureError(f"{proc}: background_degree must be an integer 0-5, not "
                             f"{background_degree!r}")
    if not span > 0:
        raise ProcedureError(f"{proc}: span must be > 0, not {span!r}")
    dirs = sorted({str(r.get("direction", "up")) for r in rows})
    found: dict[str, list[dict[str, float]]] = {}
    tables, data = {}, {}
    for d in dirs:
        sel = [r for r in rows if str(r.get("direction", "up")) == d]
        f, H, sig = transfer(sel, proc)
        if weights == "noise":
            sig = noise_floor_sigma(sel, H)
        # the log span of one window (the log step between back-to-back windows) and the
        # sweep's log rate d ln f / dt, in time order
        tt = np.array([float(r.get("t", 0.0)) for r in sel])
        o = np.argsort(tt, kind="stable")
        dl, dt = np.diff(np.log(f[o])), np.diff(tt[o])
        kappa = float(np.median(dl)) if len(dl) else 0.0
        ok = dt > 0
        krate = float(np.median(dl[ok] / dt[ok])) if ok.any() else 0.0
        o = np.argsort(f)
        f, H, sig = f[o], H[o], sig[o]
        T = np.abs(H)
        db = 20 * np.log10(T / T[0])
        pk = sorted(find_peaks_db(f, db, prominence), key=lambda x: -x["gain_db"])[:2]
        found[d] = sorted(pk, key=lambda x: x["f_r"])
        tables[d] = [{"f": float(a), "T": float(t)} for a, t in zip(f, T)]
        data[d] = (f, H, sig, kappa, krate)
    # gains against one reference frequency: the lowest that every sweep covers (a sweep's
    # first window lies a window's travel above its start, the other's end holds at it)
    f_ref = max(float(data[d][0][0]) for d in dirs)
    ref_db = {d: reference_level(data[d][0], data[d][1], f_ref) for d in dirs}
    for d in dirs:
        f, H = data[d][:2]
        shift = 20 * math.log10(abs(H[0])) - ref_db[d][0]
        for p in found[d]:
            p["gain_db"] += shift
    ref = found.get("up", found[dirs[0]])
    if not ref:
        raise ProcedureError(f"{proc}: no resonance with {prominence:g} dB prominence in the "
                             f"band")
    b = Builder(proc, block_dof=True)
    other = found.get("down") if "up" in found and "down" in found else None
    ref_dir = "up" if "up" in found else dirs[0]
    fits = []
    for i in range(2):
        if i >= len(ref):
            sl = b.add_base([0.0, 0.0, 0.0], np.zeros((3, 3)))
            for j, name in enumerate(("freq", "q", "gain_db")):
                b.out(f"resonance_{name}_{i + 1}", "Hz" if name == "freq" else "1", sl.start + j)
            continue
        pk = ref[i]
        o = min(other, key=lambda x: abs(x["f_r"] - pk["f_r"]), default=None) if other else None
        # f_r and Q from local fits of each sweep (their mean: the sweep lag is odd in the
        # direction); the peak finder's values where a fit fails
        per = [(ref_dir, pk)] + ([("down", o)] if o is not None else [])
        pf = [fit_peak(*data[d][:3], p["f_r"], p["Q"], data[d][3], data[d][4],
                       int(background_degree), float(span)) for d, p in per]
        fitted = all(x is not None and math.isfinite(x.gain_db) for x in pf)
        if o is not None and _mismatch(pk, o, pf if fitted else None, mismatch):
            b.flag("up_down_mismatch")
        if fitted:
            # per sweep (f0, xi, gain over the level at f_ref), the gain's covariance from the
            # fit; the level at f_ref its own base (another fit, other windows)
            sts, refs = [], []
            for (d, _), x in zip(per, pf):
                C = np.zeros((3, 3))
                C[:2, :2] = x.cov
                C[:2, 2] = C[2, :2] = x.cov_gain
                C[2, 2] = x.u_gain_db ** 2
                sts.append(b.add_base([x.f0, x.xi, x.gain_db], C, dof=x.dof).start)
                r, ur, nur = ref_db[d]
                refs.append(b.add_base([r], [ur ** 2], dof=nur or None).start)
            sts_, refs_ = tuple(sts), tuple(refs)
            b.out(f"resonance_freq_{i + 1}", "Hz", lambda z, ss=sts_: float(np.mean(
                [peak_freq(z[k], z[k + 1]) for k in ss])))
            b.out(f"resonance_q_{i + 1}", "1", lambda z, ss=sts_: float(np.mean(
                [half_power_q(z[k], z[k + 1]) for k in ss])))
            b.out(f"resonance_gain_db_{i + 1}", "1", lambda z, ss=sts_, rr=refs_: float(np.mean(
                [z[k + 2] - z[r] for k, r in zip(ss, rr)])))
            fits.append([{"f0": x.f0, "xi": x.xi, "gain_db": x.gain_db, "chi2": x.chi2,
                          "dof": x.dof} for x in pf])
        else:
            b.flag("peak_fit_failed")
            vals = [pk["f_r"], pk["Q"], pk["gain_db"]]
            us = [abs(pk[k] - o[k]) / 2 if o is not None else 0.0 for k in ("f_r", "Q", "gain_db")]
            sl = b.add_base(vals, np.diag(np.square(us)))
            for j, name in enumerate(("freq", "q", "gain_db")):
                b.out(f"resonance_{name}_{i + 1}", "Hz" if name == "freq" else "1", sl.start + j)
    b.extra["peak_fits"] = fits
    if len(ref) > 1:
        b.flag("fixture_resonance_in_band")
    b.extra["resonances"] = found
    b.extra["gain_reference_hz"] = f_ref
    b.extra["transmissibility"] = tables
    return b.estimate()


__all__ = ["advise_sweep", "find_peaks_db", "frequency_response", "levy", "model",
           "noise_floor_sigma", "reference_level", "resonance_search", "transfer"]

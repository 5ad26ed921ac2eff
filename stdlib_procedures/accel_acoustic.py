"""``vib.accel_acoustic``: a single accelerometer under an acoustic load.

Readings carry the step mean of the output ``u_mean`` and, from an AC rms meter on the output,
its mean square ``u_ms`` (the acoustic part plus the DUT's own white noise); tags say the state
(``baseline``, ``on``, ``reversed``, ``recovery``) and the commanded level ``spl``. The rms
increase is sqrt(ms_on - ms_floor), the floor being the mean square of the readings with the
source off (``baseline`` and ``recovery``): the DUT's noise, which a meter reads at any level.
"""

from __future__ import annotations

import difflib
import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator
from inertest_dsl.reduction import batch_dof

from ._result import Builder
from ._rows import check_rows

P_MIN = 2e-5  # Pa, threshold of hearing
SPL_TOLERANCE = 3.0  # dB: readings with the microphone further off the target are rejected
OFF_STATES = ("baseline", "recovery")  # the source off: the noise floor of u_ms


def _f(r: Mapping[str, Any], key: str, default: float | None = None) -> float:
    v = r.get(key, default)
    if v is None:
        raise ProcedureError(f"a reading lacks '{key}'")
    return float(v)


def equiv_accel(level_db: float, area: float, mass: float, peak_factor: bool = False) -> float:
    """n0 = S P_min 10^(L/20) / m (the textbook's rule; sqrt(2) as an explicit option)."""
    return area * P_MIN * 10 ** (level_db / 20) / mass * (math.sqrt(2) if peak_factor else 1.0)


def _mu2(f: np.ndarray, f0: float, xi: float) -> np.ndarray:
    z = f / f0 if f0 > 0 else 0 * f
    return 1 / ((1 - z * z) ** 2 + 4 * xi * xi * z * z)


def band_leak(f_lo: float, f_hi: float, slope: float, f0: float, xi: float) -> float:
    """Band average of 1/(2 pi f)^2 [s^2] weighted by the output PSD f^slope mu^2."""
    f = np.geomspace(f_lo, f_hi, 4000)
    S = f ** slope * _mu2(f, f0, xi)
    return float(np.trapezoid(S / (2 * np.pi * f) ** 2, f) / np.trapezoid(S, f))


def band_mu_rms(f_lo: float, f_hi: float, slope: float, f0: float, xi: float) -> float:
    """sqrt of the band average of mu^2 weighted by the PSD f^slope."""
    f = np.geomspace(f_lo, f_hi, 4000)
    S = f ** slope
    return float(math.sqrt(np.trapezoid(S * _mu2(f, f0, xi), f) / np.trapezoid(S, f)))


SHAPES = {"pink": -1.0, "white": 0.0}  # named spectra: their PSD exponent across the band


def band_spectrum(levels: Sequence[float], f0: float, xi: float) -> tuple[float, float]:
    """(band rms of mu, band leak [s^2]) of a band spectrum: the 8 octave or 24 third-octave
    band levels [dB SPL] at the exact base-2 centres, each band [fc/sqrt(r), fc sqrt(r)] of
    constant PSD carrying the power 10^(L/10): sqrt(sum P_b <mu^2>_b / sum P_b) and
    sum P_b <mu^2/(2 pi f)^2>_b / sum P_b <mu^2>_b (what :func:`band_mu_rms` and
    :func:`band_leak` give for a power law)."""
    from inertest_dsl.check.acoustic_spectrum import bands_of

    fc = bands_of(len(levels))
    if fc is None:
        raise ProcedureError(f"vib.accel_acoustic: band_levels must be 8 octave or 24 "
                             f"third-octave levels, got {len(levels)}")
    q = math.sqrt(fc[1] / fc[0])
    top = max(levels)
    P = np.array([10 ** ((x - top) / 10) for x in levels])
    m2, lk = np.zeros(len(fc)), np.zeros(len(fc))
    for b, c in enumerate(fc):
        f = np.linspace(c / q, c * q, 400)
        mu2 = _mu2(f, f0, xi)
        m2[b] = np.trapezoid(mu2, f) / (f[-1] - f[0])
        lk[b] = np.trapezoid(mu2 / (2 * np.pi * f) ** 2, f) / (f[-1] - f[0])
    return float(math.sqrt(np.sum(P * m2) / np.sum(P))), float(np.sum(P * lk) / np.sum(P * m2))


SPECTRA = ("rig", "pink", "white", "bands")  # the words of the parameter spectrum
_PLAYS = {"rig": "its own band", "pink": "a pink spectrum across its band",
          "white": "a white spectrum across its band"}


def advise_spectrum(call: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> list:
    """Check-time refusals of the call's spectrum arguments (``advise`` hook: errors at the
    argument): a word that is no spectrum (E374), band levels with another spectrum, which the
    plan would not play (E372), and "bands" without band levels (E373)."""
    spectrum = call.get("spectrum", "rig")
    levels = list(call.get("band_levels") or [])
    if not isinstance(spectrum, str) or spectrum not in SPECTRA:
        close = difflib.get_close_matches(str(spectrum), SPECTRA, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return [("E374", f"spectrum {str(spectrum)!r} is not one of 'rig' (the source's own "
                         f"band), 'pink', 'white' or 'bands' (the levels of band_levels){hint}",
                 "spectrum")]
    if levels and spectrum != "bands":
        return [("E372", f"band_levels gives {len(levels)} band level(s), but spectrum is "
                         f"{spectrum!r}: the source would play {_PLAYS[spectrum]} and the "
                         f"band levels would be ignored; write spectrum: \"bands\" to play "
                         f"them, or leave band_levels out", "band_levels")]
    if spectrum == "bands" and not levels:
        return [("E373", "spectrum \"bands\" needs band_levels: the 8 octave-band levels "
                         "63 Hz - 8 kHz or the 24 third-octave levels 50 Hz - 10 kHz in dB_SPL, "
                         "lowest band first (their energetic sum is the level: levels and "
                         "reversed_level must be that sum)", "spectrum")]
    return []


def _prediction(spectrum: str, band_levels: Sequence[float] | None, f_lo: float, f_hi: float,
                slope: float, f0: float, xi: float) -> tuple[float, float]:
    """(band rms of mu, band leak) of the method's spectrum."""
    if band_levels and spectrum != "bands":
        raise ProcedureError(f"vib.accel_acoustic: band_levels are given, but spectrum is "
                             f"'{spectrum}' (the levels would be ignored): set spectrum to "
                             f"'bands' or leave band_levels out")
    if spectrum == "bands":
        if not band_levels:
            raise ProcedureError("vib.accel_acoustic: spectrum 'bands' needs band_levels")
        return band_spectrum([float(x) for x in band_levels], f0, xi)
    if spectrum != "rig":
        if spectrum not in SHAPES:
            raise ProcedureError(f"vib.accel_acoustic: unknown spectrum '{spectrum}' (known: "
                                 f"'rig', 'pink', 'white', 'bands')")
        slope = SHAPES[spectrum]
    return band_mu_rms(f_lo, f_hi, slope, f0, xi), band_leak(f_lo, f_hi, slope, f0, xi)


def _mean_u(rows: Sequence[Mapping[str, Any]], key: str) -> tuple[float, float, float | None]:
    """Mean of ``key`` over readings, its u from their batch-means ``<key>_u`` and the
    Welch-Satterthwaite dof of that u (None when a reading has no batches)."""
    m = float(np.mean([_f(r, key) for r in rows]))
    us = [_f(r, f"{key}_u", 0.0) / len(rows) for r in rows]
    ds = [batch_dof(int(r.get("n", 1) or 1)) for r in rows]
    u2 = sum(u * u for u in us)
    dof = None
    if u2 > 0 and all(d for d in ds):
        dof = u2 ** 2 / sum(u ** 4 / d for u, d in zip(us, ds))
    return m, math.sqrt(u2), dof


def _sqrt_out(b: Builder, name: str, unit: str, i_on: int, i_off: int, u_x: float,
              scale: float, significant: bool) -> None:
    """Output scale * sqrt(max(z_on - z_off, 0)): linearised through the sqrt while the
    difference is significant (> 2 u_x); else clipped, with u the k = 2 detection limit
    scale * sqrt(2 u_x) (the difference's u carried by a gradient of that size)."""
    def f(z):
        return scale * math.sqrt(max(z[i_on] - z[i_off], 0.0))

    def jac(z):
        x = z[i_on] - z[i_off]
        g = scale / (2 * math.sqrt(x)) if significant else scale * math.sqrt(2 * u_x) / max(u_x, 1e-300)
        return [(i_on, np.array([g])), (i_off, np.array([-g]))]

    b.out(name, unit, f, jac=jac)


@register_estimator(
    "vib.accel_acoustic",
    outputs={"acoustic_mean_shift_x": "V", "acoustic_rms_increase_x": "V",
             "acoustic_equiv_accel": "m/s^2", "acoustic_ratio_x": "1"},
    columns={"u_mean": Column("step mean of the channel", "channel", True),
             "u_mean_u": Column("its standard uncertainty", "channel", True),
             "state": Column("'baseline', 'on', 'reversed' or 'recovery'", None, True),
             "spl": Column("commanded level [dB SPL]", None, True),
             "spl_meas": Column("control microphone level [dB SPL] (the record's channel)"),
             "u_ms": Column("mean square of the output from an AC rms meter (the acoustic part "
                            "plus the DUT's noise; without it, no rms increase: a DMM reads the "
                            "mean only)", None),
             "u_ms_u": Column("its standard uncertainty", None)},
    params={"scale_factor": Param("k1 [V/(m/s^2)]"),
            "area": Param("exposed surface S [m^2]"), "mass": Param("instrument mass m [kg]"),
            "natural_freq": Param("f0 [Hz]"), "damping_ratio": Param("xi"),
            "f_lo": Param("band lower edge [Hz]"), "f_hi": Param("band upper edge [Hz]"),
            "slope": Param("PSD exponent of the band (-1: pink)"),
            "spectrum": "the source's spectrum: 'rig' (f_lo, f_hi, slope; default), 'pink' or "
                        "'white' (that exponent across f_lo, f_hi) or 'bands' (band_levels)",
            "band_levels": "with the spectrum bands: the 8 octave or 24 third-octave band levels "
                           "[dB SPL] the source played",
            "peak_factor": "use sqrt(2) S P / m",
            "dwell": Param("record length [s] of a reading (the band's residue in its mean)",
                           "time")},
    advise=advise_spectrum)
def acoustic(rows: Sequence[Mapping[str, Any]], *, scale_factor: float, area: float,
             mass: float, natural_freq: float = 0.0, damping_ratio: float = 0.7,
             f_lo: float = 45.0, f_hi: float = 10000.0, slope: float = -1.0,
             spectrum: str = "rig", band_levels: Sequence[float] | None = None,
             peak_factor: bool = False, dwell: float = 0.0) -> Estimate:
    """Acoustic test at the highest level recorded.

    Delta mean = on - baseline; the rms increase sqrt(ms_on - ms_floor) of the output's mean
    square (``u_ms``) over its noise floor, the mean square with the source off (``baseline``
    and ``recovery`` readings), clipped at 0 and flagged ``rms_increase_not_significant`` when
    the difference is within 2 u (u is then the detection limit); the predicted equivalent
    acceleration n0 = S P_min 10^(L/20)/m and the measured-over-predicted rms ratio (prediction
    k1 n0 times the band rms of mu(f/f0)). L is the control microphone's level (``spl_meas``)
    where recorded, readings more than 3 dB off the target rejected; else the commanded level.

    The band rms of mu weights mu^2 by the source's pressure spectrum: a power law f^slope
    across [f_lo, f_hi] (``spectrum`` 'rig', or the exponent of 'pink' / 'white'), or, with
    ``spectrum`` 'bands', the band levels themselves (``band_levels``: constant PSD across each
    octave / third-octave band, its power 10^(L/10)).
    """
    proc = "vib.accel_acoustic"
    mu_rms, leak_s2 = _prediction(spectrum, band_levels, f_lo, f_hi, slope, natural_freq,
                                  damping_ratio)
    rows = check_rows(rows, proc, 2)
    base = [r for r in rows if r.get("state") == "baseline"]
    off = [r for r in rows if r.get("state") in OFF_STATES]
    on = [r for r in rows if r.get("state") == "on"]
    if not base or not on:
        raise ProcedureError(f"{proc}: readings with state 'baseline' and 'on' needed")
    L = max(_f(r, "spl") for r in on)
    on = [r for r in on if _f(r, "spl") == L]
    # the control microphone (channel spl_meas), when recorded: readings more than 3 dB off
    # the target are rejected, the prediction uses the measured level
    b = Builder(proc)
    if all(r.get("spl_meas") is not None for r in on):
        kept = [r for r in on if abs(_f(r, "spl_meas") - L) <= SPL_TOLERANCE]
        if len(kept) < len(on):
            b.flag("spl_out_of_tolerance")
            b.warnings.append(f"{len(on) - len(kept)} reading(s) with the microphone more than "
                              f"{SPL_TOLERANCE:g} dB off {L:g} dB SPL rejected")
        if not kept:
            raise ProcedureError(f"{proc}: every reading at {L:g} dB SPL has the microphone "
                                 f"more than {SPL_TOLERANCE:g} dB off the target")
        on = kept
        L_used = float(np.mean([_f(r, "spl_meas") for r in on]))
        b.extra["spl_used"] = "measured"
    else:
        L_used = L
        b.extra["spl_used"] = "commanded"
    mb = np.mean([_f(r, "u_mean") for r in base])
    ub = math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in base)) / len(base)
    has_ms = all(r.get("u_ms") is not None for r in on)
    mo = np.mean([_f(r, "u_mean") for r in on])
    if has_ms:
        ms_on, u_on, dof_on = _mean_u(on, "u_ms")
        if all(r.get("u_ms") is not None for r in off):
            ms_off, u_off, dof_off = _mean_u(off, "u_ms")
        else:  # records of a meter read with the source on only: the floor is unknown
            ms_off, u_off, dof_off = 0.0, 0.0, None
            b.flag("noise_floor_not_recorded")
            b.warnings.append("no u_ms with the source off: the rms increase includes the "
                              "DUT's own noise")
        ms_ac = max(ms_on - ms_off, 0.0)
    # the band (f_lo >> 1/dwell) has no power near DC: the record mean of an 'on' reading
    # scatters with the DUT's own noise only, whose level per sample the baseline gives; the
    # batch means of the 'on' record count the acoustic signal itself as noise; what the band
    # leaves in a mean over the dwell T is a line's incomplete cycles: var = 2 ms <1/(2 pi f
    # T)^2> over the band seen at the output (PSD f^slope times mu^2), with ms the acoustic
    # part of the readings' mean square
    s2 = float(np.mean([_f(r, "u_mean_u", 0.0) ** 2 * max(float(r.get("n", 1)), 1.0) for r in base]))
    leak = leak_s2 / dwell ** 2 if dwell > 0 else 0.0
    if has_ms:
        uo = math.sqrt(sum(min(_f(r, "u_mean_u", 0.0) ** 2, s2 / max(float(r.get("n", 1)), 1.0))
                           for r in on) + len(on) * 2 * ms_ac * leak) / len(on)
    else:  # without u_ms the residue is not bounded: the batch means of the record, as they are
        uo = math.sqrt(sum(_f(r, "u_mean_u", 0.0) ** 2 for r in on)) / len(on)
    n0 = equiv_accel(L_used, area, mass, peak_factor)
    pred = abs(scale_factor) * n0 * mu_rms
    sl = b.add_base([mb, mo], np.array([ub ** 2, uo ** 2]))
    i = sl.start
    b.out("acoustic_mean_shift_x", "V", lambda z: z[i + 1] - z[i])
    b.out("acoustic_equiv_accel", "m/s^2", lambda z: n0)
    if has_ms:
        i_on = b.add_base([ms_on], np.array([u_on ** 2]), dof=dof_on).start
        i_off = b.add_base([ms_off], np.array([u_off ** 2]), dof=dof_off).start
        u_x = math.hypot(u_on, u_off)
        sig = ms_on - ms_off > 2 * u_x
        if not sig:
            b.flag("rms_increase_not_significant")
            b.warnings.append("the output's mean square with the source on is within 2 u of its "
                              "noise floor: the rms increase is clipped at 0 (u: the detection "
                              "limit)")
        _sqrt_out(b, "acoustic_rms_increase_x", "V", i_on, i_off, u_x, 1.0, sig)
        _sqrt_out(b, "acoustic_ratio_x", "1", i_on, i_off, u_x, 1.0 / pred, sig)
        b.extra["noise_floor_ms"] = ms_off
    else:
        b.flag("rms_not_recorded")
        b.warnings.append("no u_ms in the records (a DMM reads the mean): no rms increase")
    b.extra["spl_log"] = [{"state": r.get("state"), "spl": r.get("spl"), "t": r.get("t"),
                           "spl_meas": r.get("spl_meas")} for r in rows]
    b.extra["spl_level"] = L_used
    b.extra["predicted_rms"] = pred
    b.extra["spectrum"] = spectrum
    return b.estimate()


__all__ = ["SHAPES", "SPECTRA", "acoustic", "advise_spectrum", "band_leak", "band_mu_rms",
           "band_spectrum", "equiv_accel"]

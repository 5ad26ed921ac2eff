"""``dyn.acoustic_gyro_rate_table``: a gyro's output under an acoustic load on a rate table.

The output is the floated gyro's indicated rate ``omega_ind`` (rad/s) in torque feedback.

Records tagged with their ``step`` (S1 stopped, S2 +rate, S3 +rate with sound, S4 -rate with
sound, S4b -rate, S5 the grid, S6 closing baseline), the table ``rate`` (relative to the base)
and the sound level ``spl`` (dB SPL, 0: sound off). Model of the output (native unit)::

    y = B + S w_in + p^2 (c0 + c1 w_in),   w_in = rate + Omega_E . e   (IA along the table axis)

with p = 20 uPa 10^(L/20) the rms pressure: L is the control microphone's level (the record's
``spl_meas``) where recorded, else the commanded ``spl``. Scale factor from the +-rate pair, the
even and odd acoustic shifts and the relative scale-factor change, the noise increase, and the
grid coefficients c0, c1 by weighted least squares of the shifts against the off record at the
same rate.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._result import Builder, param

PROC = "dyn.acoustic_gyro_rate_table"
P_MIN = 2e-5  # Pa
OMEGA_E = 7.2921150e-5
OUTPUTS = {"scale_factor": "1", "acoustic_bias_shift": "rad/s", "acoustic_sf_change": "1",
           "acoustic_noise_increase": "rad/s", "acoustic_c0": "rad/s/Pa^2",
           "acoustic_c1": "1/Pa^2", "drift_S6_S1": "rad/s"}
COLUMNS = {"step": Column("S1, S2, S3, S4, S4b, S5 or S6", None, True),
           "rate": Column("table rate relative to the base", "angular_rate", True),
           "spl": Column("sound pressure level (0: off)", "sound_level", True),
           "spl_meas": Column("control microphone level (the record's channel)", "sound_level"),
           "omega_ind": Column("mean indicated rate", "angular_rate", True),
           "omega_ind_u": Column("its standard uncertainty", "angular_rate"),
           "omega_ind_sd": Column("sample standard deviation of the record", "angular_rate"),
           "n": Column("samples in the record", "dimensionless")}
PARAMS = {"latitude": Param("site latitude [rad]", "angle"),
          "axis_up": "the input axis points up along the table axis (else down), default true",
          "mic_u_rel": "relative standard uncertainty of the pressure (microphone), default 0"}


def pressure(spl_db: float) -> float:
    return P_MIN * 10 ** (spl_db / 20.0) if spl_db > 0 else 0.0


def _rows(rows: Sequence[Mapping[str, Any]], channel: str):
    out = []
    for r in rows:
        y = r.get(channel, r.get("y"))
        if y is None:
            raise ProcedureError(f"{PROC}: record without the channel {channel!r}")
        spl = float(r.get("spl", 0.0) or 0.0)
        meas = r.get("spl_meas")
        out.append(dict(step=str(r.get("step", "")).strip(), rate=float(r.get("rate", 0.0)),
                        spl=spl, y=float(y),
                        # the pressure of the grid: the control microphone's, when recorded
                        p_spl=float(meas) if spl > 0 and meas is not None and meas > 0 else spl,
                        u=float(r.get(f"{channel}_u", r.get("y_u", 0.0)) or 0.0),
                        n=float(r.get("n") or 0.0),
                        sd=float(r.get(f"{channel}_sd", r.get("y_sd", 0.0)) or 0.0)))
    return out


def _one(rs, step: str) -> int:
    k = [j for j, r in enumerate(rs) if r["step"] == step]
    if not k:
        raise ProcedureError(f"{PROC}: no record of step {step}")
    return k[0]


@register_estimator(PROC, outputs=OUTPUTS, columns=COLUMNS, params=PARAMS)
def acoustic_gyro_rate_table(rows, *, latitude: float | None = None, axis_up: bool = True,
                             mic_u_rel: float = 0.0) -> Estimate:
    """Scale factor, acoustic bias shift, scale-factor change and noise increase at the S3/S4
    level, and the grid coefficients c0, c1 (output units as recorded)."""
    if latitude is None:
        raise ProcedureError(f"{PROC} needs the site latitude (rig file [site] latitude)")
    rs = _rows(list(rows), "omega_ind")
    earth = OMEGA_E * math.sin(latitude) * (1.0 if axis_up else -1.0)
    y = np.array([r["y"] for r in rs])
    u = np.array([r["u"] for r in rs])
    if not np.all(u > 0):
        raise ProcedureError(f"{PROC}: every record needs the standard uncertainty of its mean")
    n = np.array([r["n"] for r in rs])
    sd = np.array([r["sd"] or r["u"] * math.sqrt(max(r["n"], 1.0)) for r in rs])
    if np.all(n > 0):
        # one gyro, one noise: the per-sample variance pooled over the records (each record's
        # own batch-means u has few degrees of freedom; k = 2 would under-cover)
        u = np.sqrt(float(np.mean(u * u * n)) / n)
    i2, i3, i4, i4b = (_one(rs, s) for s in ("S2", "S3", "S4", "S4b"))
    i1, i6 = _one(rs, "S1"), _one(rs, "S6")
    rate = rs[i2]["rate"]
    if rate == 0 or abs(rs[i4b]["rate"] + rate) > 1e-9 * abs(rate):
        raise ProcedureError(f"{PROC}: S2 and S4b must run at +rate and -rate")
    # the grid: every on record against the off record at the same rate (S5, and S3/S4)
    on = [j for j, r in enumerate(rs) if r["spl"] > 0]
    if not on:
        raise ProcedureError(f"{PROC}: no record with the sound on")
    L = np.zeros((len(on), len(rs)))
    X = np.zeros((len(on), 2))
    for k, j in enumerate(on):
        r = rs[j]
        offs = [m for m, q in enumerate(rs) if q["spl"] == 0 and q["step"] in ("S2", "S4b", "S5")
                and abs(q["rate"] - r["rate"]) <= 1e-9 * max(abs(r["rate"]), 1e-12)]
        if not offs:
            raise ProcedureError(f"{PROC}: the sound-on record {j + 1} has no sound-off record "
                                 "at the same rate")
        L[k, j] = 1.0
        L[k, offs[-1] if r["step"] == "S5" else offs[0]] = -1.0
        p2 = pressure(r["p_spl"]) ** 2
        X[k] = [p2, p2 * (r["rate"] + earth)]
    levels = {round(rs[j]["spl"], 9) for j in on}
    rates = {round(rs[j]["rate"] + earth, 12) for j in on}
    b = Builder(PROC)
    b.add_base(y, np.diag(u * u))
    if mic_u_rel:  # p^2 enters every grid row: twice the relative pressure uncertainty
        b.extra["mic_u_rel"] = mic_u_rel
    S = lambda z: (z[i2] - z[i4b]) / (2 * rate)  # noqa: E731 - the Earth rate cancels
    b.out("scale_factor", "1", S)
    ep = lambda z: z[i3] - z[i2]  # noqa: E731
    em = lambda z: z[i4] - z[i4b]  # noqa: E731
    b.out("acoustic_bias_shift", "rad/s", lambda z: 0.5 * (ep(z) + em(z)))
    b.out("acoustic_sf_change", "1", lambda z: 0.5 * (ep(z) - em(z)) / (S(z) * rate))
    b.out("drift_S6_S1", "rad/s", lambda z: z[i6] - z[i1])
    if len(rates) >= 2 and len(on) >= 2:
        Cd = L @ np.diag(u * u) @ L.T
        W = np.linalg.inv(Cd)
        if np.linalg.matrix_rank(X) == 2:
            G = np.linalg.inv(X.T @ W @ X) @ X.T @ W @ L
            b.out("acoustic_c0", "rad/s/Pa^2", lambda z: float(G[0] @ z))
            b.out("acoustic_c1", "1/Pa^2", lambda z: float(G[1] @ z))
            if mic_u_rel:
                d = L @ y
                c = G @ y
                # d(c)/d(ln p^2) = -c: a fully correlated relative term of 2 mic_u_rel
                b.extra["c_mic_u"] = [float(abs(v) * 2 * mic_u_rel) for v in c]
    else:
        b.warnings.append("c0 and c1 need at least two distinct rates with the sound on")
    if len(levels) < 2:
        b.warnings.append("one sound level: the p^2 law is not separated from an offset; the "
                          "shifts hold at that level only")
    b.extra["spl_used"] = "measured" if any(rs[j]["p_spl"] != rs[j]["spl"] for j in on) \
        else "commanded"
    b.extra["delta_even"] = float(0.5 * (ep(y) + em(y)))
    b.extra["delta_odd"] = float(0.5 * (ep(y) - em(y)))
    est = b.estimate()
    params = dict(est.parameters)
    if mic_u_rel and "c_mic_u" in b.extra:
        for k, nm in enumerate(("acoustic_c0", "acoustic_c1")):
            p = params[nm]
            params[nm] = param(nm, p.value, math.hypot(p.u, b.extra["c_mic_u"][k]), p.unit,
                               p.dof, p.flags)
    # noise increase at equal rate (S3 against S2): negative means none measurable
    s_on, s_off = sd[i3], sd[i2]
    inc = s_on ** 2 - s_off ** 2
    noise = param("acoustic_noise_increase", math.sqrt(inc) if inc > 0 else 0.0, 0.0, "rad/s",
                  flags=("statistic",))
    params["acoustic_noise_increase"] = noise
    warn = list(est.warnings)
    if inc <= 0:
        warn.append("noise increase: s_on^2 <= s_off^2, reported as 0")
    d6 = params["drift_S6_S1"]
    if d6.u > 0 and abs(d6.value) > 2 * d6.u:
        warn.append(f"drift: the closing baseline S6 differs from S1 by {d6.value:.3g} "
                    f"(U = {2 * d6.u:.3g})")
    return Estimate(procedure=est.procedure, parameters=params, covariance=est.covariance,
                    cov_names=est.cov_names, residuals=est.residuals, flags=est.flags,
                    warnings=tuple(warn), extra=est.extra)

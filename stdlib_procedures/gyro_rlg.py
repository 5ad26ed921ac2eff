"""Ring laser gyro: ``gyro.rlg_lockin`` (lock-in band) and ``gyro.rlg_test_list`` (checklist).

Lock-in: the unlocked steps fit omega_out^2 = beta2 W^2 + beta1 W + beta0 (W: input rate about
the IA, omega_out: the rate word = beat frequency / h_nom), so that h/h_nom = sqrt(beta2), the
band centre -beta1 / (2 beta2) and the lock-in rate sqrt(centre^2 - beta0 / beta2); a step is
locked when it counted at most one beat. The bracketing edges (midpoints between neighbouring
locked and unlocked steps of one sweep) are reported per sign and approach direction.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, Param, register_estimator

from ._linfit import LinearFit
from ._optical import input_rate, output, tag
from ._result import Builder, param
from ._rows import check_rows

LOCKIN = "gyro.rlg_lockin"
TEST_LIST = "gyro.rlg_test_list"

_LOCK_OUT = {"Omega_L": "rad/s", "band_centre": "rad/s", "h_ratio": "1", "h": "Hz/(rad/s)",
             "lock_edge_pos": "rad/s", "unlock_edge_pos": "rad/s", "lock_edge_neg": "rad/s",
             "unlock_edge_neg": "rad/s", "Omega_L_bracket": "rad/s",
             "band_centre_bracket": "rad/s"}


def _locked(rows, proc: str) -> np.ndarray:
    """|beats counted during the dwell| <= 1 (``counts`` mean x samples ``n``)."""
    c, n = tag(rows, "counts"), tag(rows, "n")
    if c is None or n is None:
        raise ProcedureError(f"{proc}: every reading needs the beat 'counts' (mean per sample) "
                             "and the sample count 'n'")
    return np.abs(np.rint(c * n)) <= 1


def _design(rows, latitude: float | None = None, lockin_expected: float | None = None, **_: Any):
    w, _e = input_rate(rows, LOCKIN, latitude if latitude is not None else 0.0)
    ol = lockin_expected or 0.0
    w = w[np.abs(w) > ol * 1.05] if ol else w
    return np.column_stack([w**2, w, np.ones_like(w)]), ["beta2", "beta1", "beta0"]


def _edges(w: np.ndarray, locked: np.ndarray, sweep: list[str], sign: float, kind: str):
    """(edge, u) of the sweeps ``kind`` ('in': outside inward, 'out': zero outward) on one
    sign, or None: the midpoint between the last step of one state and the first of the other."""
    sel = [i for i, s in enumerate(sweep) if s == kind and (np.sign(w[i]) == sign or
                                                            (w[i] == 0))]
    if len(sel) < 2:
        return None
    for a, b in zip(sel[:-1], sel[1:]):
        want = (not locked[a] and locked[b]) if kind == "in" else (locked[a] and not locked[b])
        if want and np.sign(w[a] + w[b]) in (sign, 0):
            return 0.5 * (w[a] + w[b]), abs(w[b] - w[a]) / np.sqrt(12.0)
    return None


def _fit(w, y, u, sel) -> tuple[LinearFit, np.ndarray]:
    """Weighted LS of omega_out^2 on [W^2, W, 1] over the steps ``sel``: u(y^2) = 2 |y| u(y) with
    u(y) the batch-means u and the median u in quadrature (the dwell's count quantisation and
    end-of-dwell beat phase give about the same error in every step), |y| floored at u(y);
    relative weights, dof n - 3."""
    wf, yf = w[sel], y[sel]
    uf = np.hypot(u[sel], float(np.median(u[sel])))
    wt = 1.0 / (2 * np.maximum(np.abs(yf), uf) * uf) ** 2
    A = np.column_stack([wf**2, wf, np.ones_like(wf)])
    return LinearFit(LOCKIN, A, yf**2, ["beta2", "beta1", "beta0"], wt, absolute=False), sel


@register_estimator(
    LOCKIN, outputs=_LOCK_OUT, design=_design,
    columns={"omega_out": Column("mean rate word (beat frequency / h_nom)", "angular_rate", True),
             "omega_out_u": Column("its standard uncertainty", "angular_rate"),
             "counts": Column("mean beat counts per sample", "dimensionless", True),
             "n": Column("samples in the dwell", "dimensionless", True),
             "rate": Column("table rate (without omega_*)", "angular_rate"),
             "sweep": Column("'coarse', 'in' (outside inward) or 'out' (zero outward)"),
             "omega_z": Column("mean inertial rate about the IA (body z)", "angular_rate")},
    params={"latitude": Param("site latitude [rad] (for rows without omega_*)", "angle"),
            "h_nom": "nominal scale factor 4 S / (L lambda) [Hz per rad/s]: also report h",
            "dither": "the dither was on during the test, default false",
            "edge_margin": "steps with |omega_out| below this fraction of the lock-in rate are "
                           "left out of the fit, default 0.3",
            "lockin_expected": Param("expected lock-in rate [rad/s] (plan design)",
                                     "angular_rate")})
def rlg_lockin(rows, *, latitude: float | None = None, h_nom: float | None = None,
               dither: bool = False, lockin_expected: float | None = None,
               edge_margin: float = 0.3) -> Estimate:
    """Lock-in rate, band centre (= -bias), h / h_nom and the lock / unlock edges of an RLG."""
    rows = check_rows(rows, LOCKIN, 3)
    w, _e = input_rate(rows, LOCKIN, latitude)
    y, u = output(rows, LOCKIN)
    locked = _locked(rows, LOCKIN)
    sweep = [str(r.get("sweep", "coarse")) for r in rows]
    b = Builder(LOCKIN)
    if dither:
        b.flag("with_dither")
    free = ~locked
    if not np.any(locked):
        b.flag("no_lockin_observable")
        b.warnings.append("no locked step: no lock-in observable (dithered, or below the "
                          "table's rate resolution)")
    pos, neg = free & (w > 0), free & (w < 0)
    if pos.sum() + neg.sum() < 4:
        raise ProcedureError(f"{LOCKIN} needs at least 4 unlocked steps; got "
                             f"{int(pos.sum() + neg.sum())}")
    uall = u if u is not None else np.full(w.size, 1.0)
    fit, use = _fit(w, y, uall, free)
    c0 = fit.coef(y[use] ** 2)
    rad0 = c0[1] ** 2 / (4 * c0[0] ** 2) - c0[2] / c0[0]
    if rad0 > 0:  # refit without the steps next to the band edge, where the noise bends the
        # mean beat away from the static characteristic (|omega_out| < edge_margin Omega_L)
        keep = free & (np.abs(y) >= edge_margin * np.sqrt(rad0) * np.sqrt(c0[0]))
        if keep.sum() >= 4 and keep.sum() < use.sum():
            fit, use = _fit(w, y, uall, keep)
            b.extra["edge_steps_dropped"] = int(free.sum() - keep.sum())
    yf = y[use]
    s = b.add_base(yf**2, fit.cov_y, dof=fit.dof)

    def beta(z):
        return fit.coef(z[s])

    def centre(z):
        c = beta(z)
        return -c[1] / (2 * c[0])

    c0 = beta(np.asarray(b.z))
    rad = centre(np.asarray(b.z)) ** 2 - c0[2] / c0[0]
    b.out("h_ratio", "1", lambda z: float(np.sqrt(beta(z)[0])))
    if h_nom:
        b.out("h", "Hz/(rad/s)", lambda z: float(h_nom * np.sqrt(beta(z)[0])))
    b.out("band_centre", "rad/s", centre)
    if rad > 0:
        b.out("Omega_L", "rad/s", lambda z: float(np.sqrt(max(centre(z) ** 2
                                                              - beta(z)[2] / beta(z)[0], 0.0))))
    else:
        b.flag("no_lockin_observable")
    b.residuals = fit.res.residuals
    b.extra["fitted_steps"] = int(use.sum())
    est = b.estimate()
    ps = dict(est.parameters)
    flags, warnings = list(est.flags), list(est.warnings)
    if rad <= 0:
        ps["Omega_L"] = param("Omega_L", 0.0, 0.0, "rad/s", flags=("no_lockin_observable",))
    OL = ps["Omega_L"].value
    c = ps["band_centre"].value
    for sgn, nm in ((1.0, "pos"), (-1.0, "neg")):
        near = free & (np.sign(w - c) == sgn) & (np.abs(w - c) <= 3 * max(OL, 1e-300))
        if OL > 0 and near.sum() < 3:
            flags.append("few_unlocked_steps_near_band")
            warnings.append(f"fewer than 3 unlocked steps within 3 lock-in rates on the "
                            f"{'positive' if sgn > 0 else 'negative'} side")
        for kind, out in (("in", "lock_edge"), ("out", "unlock_edge")):
            e = _edges(w, locked, sweep, sgn, kind)
            if e is not None:
                ps[f"{out}_{nm}"] = param(f"{out}_{nm}", e[0], e[1], "rad/s",
                                          flags=("bracketed",))
    ep = [ps[k] for k in ("unlock_edge_pos", "lock_edge_pos") if k in ps]
    en = [ps[k] for k in ("unlock_edge_neg", "lock_edge_neg") if k in ps]
    if ep and en:
        vp = float(np.mean([p.value for p in ep]))
        vn = float(np.mean([p.value for p in en]))
        up = float(max(p.u for p in ep))
        un = float(max(p.u for p in en))
        ps["Omega_L_bracket"] = param("Omega_L_bracket", 0.5 * (vp - vn), 0.5 * np.hypot(up, un),
                                      "rad/s", flags=("bracketed",))
        ps["band_centre_bracket"] = param("band_centre_bracket", 0.5 * (vp + vn),
                                          0.5 * np.hypot(up, un), "rad/s", flags=("bracketed",))
    extra = {**est.extra, "dither": bool(dither), "steps": [
        {"omega_in": float(wi), "omega_out": float(yi), "locked": bool(li), "sweep": sw}
        for wi, yi, li, sw in zip(w, y, locked, sweep)]}
    return Estimate(LOCKIN, ps, est.covariance, est.cov_names, est.residuals, tuple(flags),
                    tuple(warnings), extra)


# ------------------------------------------------------------------ the 15-item checklist
# (item, name, how, procedure ids whose record the item needs)
ITEMS: tuple[tuple[int, str, str, tuple[str, ...]], ...] = (
    (1, "mechanical inspection", "operator checklist", ()),
    (2, "electrical checks", "measured values against tolerance", ()),
    (3, "leak check", "leak-test record", ()),
    (4, "input power", "supply current and power at nominal voltage", ()),
    (5, "turn-on time", "power-on to valid output", ()),
    (6, "warm-up", "bias against time after switch-on", ()),
    (7, "polarity", "sign of the scale factor (gyro.optical_scale_factor)",
     ("gyro.optical_scale_factor",)),
    (8, "temperature (sensor and ambient)", "internal sensor against chamber reference", ()),
    (9, "scale factor", "gyro.optical_scale_factor", ("gyro.optical_scale_factor",)),
    (10, "input-rate range", "gyro.optical_scale_factor (range extension)",
     ("gyro.optical_scale_factor",)),
    (11, "anti-lock-in deduction and quantisation noise", "gyro.rlg_lockin, noise.gyro_allan (Q)",
     ("gyro.rlg_lockin", "noise.gyro_allan")),
    (12, "constant drift and random-walk drift", "gyro.optical_bias, noise.gyro_allan (N, B)",
     ("gyro.optical_bias", "noise.gyro_allan")),
    (13, "tilt of the IA relative to the resonator plane", "rate table, IA horizontal", ()),
    (14, "generated fields (EMI, magnetic leakage)", "external EMC measurement", ()),
    (15, "external environment", "vib.*, thermal.*", ()),
)

_RESULT_KEYS = {"gyro.optical_scale_factor": ("scale_factor", "scale_factor_error",
                                              "input_rate_range"),
                "gyro.rlg_lockin": ("Omega_L", "band_centre", "h_ratio"),
                "gyro.optical_bias": ("bias", "bias_sd", "in_run_stability"),
                "noise.gyro_allan": ("allan_Q", "allan_N", "allan_B")}


def _item_status(item: int, procs: Sequence[str], found: dict[str, tuple[Any, Estimate]]
                 ) -> tuple[str, list[str]]:
    notes: list[str] = []
    if not procs:
        return "no_procedure", ["no stdlib procedure: record it outside this checklist"]
    have = [p for p in procs if p in found]
    if not have:
        return "not_done", [f"no record of {', '.join(procs)} in this run"]
    status = "done" if len(have) == len(procs) else "partial"
    for p in procs:
        if p not in found:
            notes.append(f"{p}: no record in this run")
    sf = found.get("gyro.optical_scale_factor")
    if item == 7 and sf is not None:
        s = sf[1].parameters.get("scale_factor")
        if s is None or s.value <= 0:
            return "failed", ["a positive rotation about the IA did not give a positive output"]
    if item == 10 and sf is not None and "range_not_extended" in sf[1].flags:
        return "partial", notes + ["the plan did not extend the rates beyond the rated range"]
    return status, notes


@register_estimator(
    TEST_LIST, kind="derived",
    outputs={"items_done": "1", "required_done": "1", "overall_pass": "1"},
    columns={"index": Column("test-list item number of the inner result", "dimensionless")},
    params={"required": "item numbers that must be done for an overall pass, default "
                        "[9, 10, 11, 12]"})
def rlg_test_list(estimates, *, required: list | None = None) -> Estimate:
    """The 15-item RLG test list: each item's status, links to the inner procedure records
    (target index and procedure id) and an overall verdict. Items 9-14 are 'done' only when
    the referenced procedure produced a record in this run."""
    req = [int(x) for x in (required if required is not None else (9, 10, 11, 12))]
    found: dict[str, tuple[Any, Estimate]] = {}
    for idx, est in estimates:
        found.setdefault(est.procedure, (idx, est))
    rows, done, failed = [], 0, []
    for item, name, how, procs in ITEMS:
        status, notes = _item_status(item, procs, found)
        links = [{"index": found[p][0], "procedure": p} for p in procs if p in found]
        results = {k: found[p][1].parameters[k].value for p in procs if p in found
                    for k in _RESULT_KEYS.get(p, ()) if k in found[p][1].parameters}
        rows.append({"item": item, "name": name, "how": how, "status": status,
                     "links": links, "results": results, "notes": notes})
        done += status == "done"
        if status == "failed":
            failed.append(item)
    req_done = sum(1 for r in rows if r["item"] in req and r["status"] == "done")
    verdict = "fail" if failed else ("pass" if req_done == len(req) else "incomplete")
    flags = () if verdict == "pass" else (f"verdict_{verdict}",)
    ps = {"items_done": param("items_done", done, 0.0, "1", flags=("count",)),
          "required_done": param("required_done", req_done, 0.0, "1", flags=("count",)),
          "overall_pass": param("overall_pass", 1.0 if verdict == "pass" else 0.0, 0.0, "1",
                                flags=("count",))}
    warn = tuple(f"item {r['item']} ({r['name']}): {r['status']}" for r in rows
                 if r["item"] in req and r["status"] != "done")
    return Estimate(TEST_LIST, ps, flags=flags, warnings=warn,
                    extra={"checklist": rows, "verdict": verdict, "required": req,
                           "operator_and_time": "those of the run record"})

"""The built-in figure makers of a report (matplotlib, Agg backend, inline SVG).

Each maker reads a :class:`~inertest_dsl.report.data.ReportData` and yields
:class:`~inertest_dsl.figures.Figure` objects; they are registered in
:mod:`inertest_dsl.figures` when this module is imported (by the report, never by a run).
"""

from __future__ import annotations

import io
import math
from typing import Any, Iterator

import numpy as np

from .. import plan as P
from ..figures import Figure, curves_of, register_figure
from .data import EstimateData, ReportData, finite

MAX_ESTIMATE_FIGURES = 24  # a thermal grid of many calls: the first ones are drawn, the rest named


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.fonttype": "none", "svg.hashsalt": "inertest", "font.size": 8,
                         "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": 96})
    return plt


def svg(fig) -> str:
    """The figure as an ``<svg>`` element (no XML prolog, no external references)."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    _plt().close(fig)
    text = buf.getvalue()
    return text[text.index("<svg"):]


def channel_columns(rows: list[dict[str, Any]]) -> list[str]:
    """Columns that are channel means: those with a ``<name>_u`` companion, in row order."""
    if not rows:
        return []
    first = rows[0]
    return [k for k in first if f"{k}_u" in first and finite(first[k])]


def _tag_text(row: dict[str, Any]) -> str:
    tags = [f"{k}={v}" for k, v in row.items() if isinstance(v, str) and k != "label"]
    return ", ".join(tags)


@register_figure("readings", order=10)
def readings_and_residuals(run: ReportData) -> Iterator[Figure]:
    """Per estimate: the channel means (with k=2 bars) and the fit residuals per reading."""
    drawn = 0
    for e in run.estimates:
        if not e.rows:
            continue
        if drawn >= MAX_ESTIMATE_FIGURES:
            return
        drawn += 1
        yield _readings_figure(e, run.channel_unit)


def _readings_figure(e: EstimateData, unit: str) -> Figure:
    plt = _plt()
    cols = channel_columns(e.rows)
    n = len(e.rows)
    res = np.asarray(e.doc.residuals, float)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.0, 4.2), sharex=True)
    x = np.arange(1, n + 1)
    for c in cols:
        y = np.array([r.get(c, np.nan) for r in e.rows], float)
        u = np.array([r.get(f"{c}_u", 0.0) for r in e.rows], float)
        ax1.errorbar(x, y, yerr=2 * np.nan_to_num(u), fmt="o", ms=3, capsize=2, label=c)
    ax1.set_ylabel(f"channel mean [{unit}]")
    if cols:
        ax1.legend(fontsize=7, ncols=min(len(cols), 6), loc="best")
    if res.size and res.size % n == 0:
        m = res.size // n
        names = cols if len(cols) == m else [f"residual {j + 1}" for j in range(m)]
        R = res.reshape(n, m) if m > 1 else res.reshape(n, 1)
        for j in range(m):
            ax2.plot(x, R[:, j], "o-", ms=3, lw=0.8, label=names[j])
        if m > 1:
            ax2.legend(fontsize=7, ncols=min(m, 6), loc="best")
        ax2.axhline(0.0, color="k", lw=0.6)
        ax2.set_ylabel(f"residual [{unit}]")
    elif res.size:
        ax2.plot(np.arange(1, res.size + 1), res, "o-", ms=3, lw=0.8)
        ax2.set_ylabel("residual")
    else:
        ax2.text(0.5, 0.5, "this estimator reports no residuals", ha="center",
                 transform=ax2.transAxes)
    ax2.set_xlabel("reading (record step in run order)")
    caption = (f"{len(e.rows)} readings of {e.doc.procedure}; residual RMS "
               f"{e.doc.residual_rms:.3g}. Error bars: k=2 standard uncertainty of each mean.")
    return Figure(title=f"Readings and residuals: {e.key}", svg=svg(fig), caption=caption,
                  section=e.key)


def _profiles(run: ReportData) -> dict[str, dict[str, list[tuple[float, float]]]]:
    """role -> {"angle"|"rate"|"setpoint": [(t, value SI)]}, from the steps that ran."""
    out: dict[str, dict[str, list[tuple[float, float]]]] = {}
    for cmd, done in run.commands():
        if done is None:
            continue
        if isinstance(cmd, P.MoveAxis):
            out.setdefault(cmd.role, {}).setdefault("angle", []).append((done.t_stop, cmd.angle))
        elif isinstance(cmd, (P.SetRate, P.Spin)):
            out.setdefault(cmd.role, {}).setdefault("rate", []).append((done.t_stop, cmd.rate))
        elif isinstance(cmd, P.StopAxis):
            out.setdefault(cmd.role, {}).setdefault("rate", []).append((done.t_stop, 0.0))
        elif isinstance(cmd, P.SetTemperature):
            out.setdefault(cmd.role, {}).setdefault("setpoint", []).append(
                (done.t_start, cmd.setpoint))
    return out


def _t_end(run: ReportData) -> float:
    return max((s.t_stop for s in run.steps.values()), default=0.0)


def _stairs(ax, pts: list[tuple[float, float]], t_end: float, scale: float, label: str) -> None:
    t = [p[0] for p in pts] + [max(t_end, pts[-1][0])]
    v = [p[1] * scale for p in pts]
    ax.step(t, v + [v[-1]], where="post", label=label, lw=1.0)


@register_figure("profiles", order=20)
def rate_angle_profiles(run: ReportData) -> Iterator[Figure]:
    """Commanded angle and rate of every positioner role against run time."""
    prof = {r: p for r, p in _profiles(run).items() if "angle" in p or "rate" in p}
    if not prof:
        return
    plt = _plt()
    has_rate = any("rate" in p for p in prof.values())
    has_angle = any("angle" in p for p in prof.values())
    rows = int(has_angle) + int(has_rate)
    fig, axes = plt.subplots(rows, 1, figsize=(7.0, 1.9 * rows + 0.6), sharex=True, squeeze=False)
    t_end = _t_end(run)
    i = 0
    if has_angle:
        ax = axes[i][0]
        i += 1
        for role, p in prof.items():
            if "angle" in p:
                _stairs(ax, p["angle"], t_end, 180 / math.pi, role)
        ax.set_ylabel("angle [deg]")
        ax.legend(fontsize=7, loc="best")
    if has_rate:
        ax = axes[i][0]
        for role, p in prof.items():
            if "rate" in p:
                _stairs(ax, p["rate"], t_end, 180 / math.pi, role)
        ax.set_ylabel("rate [deg/s]")
        ax.legend(fontsize=7, loc="best")
    axes[-1][0].set_xlabel("run time [s]")
    yield Figure(title="Angle and rate profiles", svg=svg(fig),
                 caption="Commanded positions and rates as reached at the end of each step "
                         "(run clock).")


@register_figure("temperature", order=30)
def temperature(run: ReportData) -> Iterator[Figure]:
    """Chamber setpoints, soaks and the DUT temperature sensor against run time."""
    prof = {r: p["setpoint"] for r, p in _profiles(run).items() if "setpoint" in p}
    pts = [(r.row.get("t"), r.row.get("T_dut"), s.t_start) for n, r in sorted(run.readings.items())
           if (s := run.steps.get(n)) is not None and finite(r.row.get("T_dut"))]
    if not prof and len({round(p[1], 3) for p in pts}) <= 1:
        return  # no chamber and a constant DUT temperature: nothing to show
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 2.6))
    t_end = _t_end(run)
    for role, p in prof.items():
        t = [q[0] for q in p] + [t_end]
        v = [q[1] - 273.15 for q in p]
        ax.step(t, v + [v[-1]], where="post", lw=1.0, label=f"{role} setpoint")
    soaks = [(done.t_start, done.t_stop) for cmd, done in run.commands()
             if done is not None and isinstance(cmd, P.SoakUntilStable)]
    for k, (a, b) in enumerate(soaks):
        ax.axvspan(a, b, color="tab:orange", alpha=0.15, label="soak" if k == 0 else None)
    for cmd, done in run.commands():
        if done is None or not isinstance(cmd, P.Record):
            continue
        raw = run.raw(done.n)
        if raw is None:
            continue
        for name, series in raw["context"].items():
            if name.split(".", 1)[0].startswith("T") and np.size(series) == np.size(raw["t"]):
                ax.plot(done.t_start + raw["t"] - raw["t"][0], np.asarray(series) - 273.15,
                        lw=0.6, color="tab:red", alpha=0.6)
    if pts:
        ax.plot([p[2] for p in pts], [p[1] - 273.15 for p in pts], "o", ms=3, color="tab:red",
                label="DUT sensor (record means)")
    ax.set_xlabel("run time [s]")
    ax.set_ylabel("temperature [degC]")
    ax.legend(fontsize=7, loc="best")
    yield Figure(title="Temperature", svg=svg(fig),
                 caption="Chamber setpoints, soak intervals (shaded) and the DUT temperature "
                         "sensor during the record steps.")


def _plot_curve(name: str, c: dict[str, Any], section: str) -> Figure:
    plt = _plt()
    kind = c.get("kind", "")
    x, y = np.asarray(c["x"], float), np.asarray(c["y"], float)
    two = kind == "frf" and len(c.get("y2", [])) == len(x)
    fig, axes = plt.subplots(2 if two else 1, 1, figsize=(7.0, 4.0 if two else 2.8),
                             sharex=True, squeeze=False)
    ax = axes[0][0]
    u = np.asarray(c["u"], float) if len(c.get("u", [])) == len(x) else None
    if u is not None:
        ax.errorbar(x, y, yerr=2 * u, fmt="o-", ms=3, lw=0.8, capsize=2)
    else:
        ax.plot(x, y, "o-" if x.size < 60 else "-", ms=3, lw=0.9)
    if kind in ("allan", "psd") or two:
        ax.set_xscale("log")
    if kind in ("allan", "psd") and np.all(y[np.isfinite(y)] > 0):
        ax.set_yscale("log")
    ax.set_ylabel(c.get("y_label", ""))
    if two:
        axes[1][0].plot(x, np.asarray(c["y2"], float), "o-" if x.size < 60 else "-", ms=3, lw=0.9)
        axes[1][0].set_ylabel(c.get("y2_label", ""))
    axes[-1][0].set_xlabel(c.get("x_label", ""))
    title = {"allan": "Allan deviation", "psd": "Power spectral density",
             "frf": "Frequency response"}.get(kind, "Curve")
    return Figure(title=f"{title}: {section} {name}", svg=svg(fig),
                  caption=f"Curve '{name}' reported by the estimator.", section=section)


@register_figure("curves", order=40)
def attached_curves(run: ReportData) -> Iterator[Figure]:
    """Every curve an estimator attached to its result (Allan, PSD, FRF ...)."""
    for e in run.estimates:
        for name, c in curves_of(dict(e.doc.extra)):
            yield _plot_curve(name, c, e.key)


def allan_deviation(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping Allan deviation at octave-spaced cluster sizes (tau, sigma)."""
    theta = np.cumsum(x) * dt
    n = theta.size
    taus, sig = [], []
    m = 1
    while 2 * m < n // 3 + 1:
        d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
        tau = m * dt
        taus.append(tau)
        sig.append(math.sqrt(np.mean(d**2) / (2 * tau**2)))
        m *= 2
    return np.asarray(taus), np.asarray(sig)


@register_figure("noise", order=45)
def noise_from_raw(run: ReportData) -> Iterator[Figure]:
    """Allan deviation and PSD of the raw records of noise procedures that attached no curve."""
    for e in run.estimates_of("noise."):
        if curves_of(dict(e.doc.extra)):
            continue
        for n in e.steps[:1]:
            raw = run.raw(n)
            if raw is None or np.size(raw["t"]) < 64:
                continue
            t = np.asarray(raw["t"], float)
            dt = float(np.median(np.diff(t)))
            for ch, x in raw["channels"].items():
                x = np.asarray(x, float)
                tau, sig = allan_deviation(x - x.mean(), dt)
                if tau.size:
                    yield _plot_curve(f"{ch} (from the raw record)",
                                      {"kind": "allan", "x": tau, "y": sig, "x_label": "tau [s]",
                                       "y_label": f"Allan deviation [{run.channel_unit}]"},
                                      e.key)
                from scipy.signal import welch

                f, p = welch(x, fs=1.0 / dt, nperseg=min(1024, x.size))
                keep = f > 0
                yield _plot_curve(f"{ch} (from the raw record)",
                                  {"kind": "psd", "x": f[keep], "y": p[keep],
                                   "x_label": "frequency [Hz]",
                                   "y_label": f"PSD [{run.channel_unit}^2/Hz]"}, e.key)


@register_figure("derived", order=15)
def derived_inputs(run: ReportData) -> Iterator[Figure]:
    """Per derived estimate (a thermal model ...): the inner results it fits against their index."""
    for cmd, _ in run.commands():
        if not isinstance(cmd, P.Derive):
            continue
        inner = [e for e in run.estimates
                 if e.doc.target == cmd.source and isinstance(e.doc.index, float)]
        if len(inner) < 2:
            continue
        names = [p.name for p in inner[0].doc.parameters
                 if all(any(q.name == p.name for q in e.doc.parameters) for e in inner)][:4]
        if not names:
            continue
        kelvin = inner[0].doc.index_unit == "K"
        plt = _plt()
        fig, axes = plt.subplots(len(names), 1, figsize=(7.0, 1.8 * len(names) + 0.6),
                                 sharex=True, squeeze=False)
        x = np.array([e.doc.index - (273.15 if kelvin else 0.0) for e in inner])
        for ax, name in zip(axes[:, 0], names):
            ps = [next(q for q in e.doc.parameters if q.name == name) for e in inner]
            y = np.array([np.nan if q.value is None else q.value for q in ps])
            u = np.array([0.0 if q.u is None else q.u for q in ps])
            ax.errorbar(x, y, yerr=2 * u, fmt="o", ms=4, capsize=3)
            ax.set_ylabel(f"{name} [{ps[0].unit}]", fontsize=7)
        axes[-1][0].set_xlabel(f"{cmd.source} index [{'degC' if kelvin else 'SI'}]")
        target = cmd.target if cmd.index is None else f"{cmd.target}[{cmd.index}]"
        yield Figure(title=f"Inner results of {target} ({cmd.estimator})", svg=svg(fig),
                     caption=f"The {len(inner)} results of {cmd.source} that {cmd.estimator} "
                             "fits, with k=2 bars.", section=target)

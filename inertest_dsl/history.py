"""The history of one DUT: every run's results, a drift trend per parameter, drift flags.

Per parameter (``target.parameter``): the values against the run dates with their U (k=2), a
weighted straight line (weights 1/u^2; the slope's u is scaled by the Birge ratio when the
points scatter more than their u says), and two decisions by the significance rule (a
difference or a slope is significant when it exceeds twice its standard uncertainty):

* ``trend significant``: |slope| > 2 u(slope);
* ``moved since last calibration``: the latest value differs from the one before it by more
  than U(Δ) = 2 sqrt(u_last^2 + u_previous^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .catalog import ResultRow, iter_keys

DAY = 86400.0


@dataclass
class Trend:
    """The drift analysis of one parameter of one DUT (SI values, time in days)."""

    key: str
    unit: str
    points: list[ResultRow] = field(default_factory=list)
    slope: float | None = None  # unit per day
    slope_u: float | None = None
    intercept: float | None = None  # value at the first run
    birge: float | None = None
    delta: float | None = None  # last - previous
    delta_U: float | None = None  # 2 u(delta)

    @property
    def significant_trend(self) -> bool:
        return self.slope is not None and self.slope_u is not None and self.slope_u > 0 \
            and abs(self.slope) > 2 * self.slope_u

    @property
    def moved(self) -> bool:
        return self.delta is not None and self.delta_U is not None and abs(self.delta) > self.delta_U

    def to_json(self) -> dict[str, Any]:
        return {"parameter": self.key, "unit": self.unit,
                "runs": [{"run_id": p.run_id, "date_utc": p.start_utc, "value": p.value,
                          "u": p.u, "U": None if p.u is None else 2 * p.u,
                          "outcome": p.outcome} for p in self.points],
                "trend": {"slope_per_day": self.slope, "u_slope_per_day": self.slope_u,
                          "U_slope_per_day": None if self.slope_u is None else 2 * self.slope_u,
                          "birge_ratio": self.birge, "significant": self.significant_trend},
                "since_last_calibration": {"delta": self.delta, "U_delta": self.delta_U,
                                           "moved": self.moved}}


def line_fit(t: np.ndarray, y: np.ndarray, u: np.ndarray) -> tuple[float, float, float, float]:
    """Weighted straight line y = a + b t: (a, b, u(b), Birge ratio); u(b) scaled by the Birge
    ratio when it exceeds 1 (the points scatter more than their u)."""
    w = 1.0 / np.where(u > 0, u, np.min(u[u > 0]) if np.any(u > 0) else 1.0) ** 2
    A = np.column_stack([np.ones_like(t), t]) * np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(A, y * np.sqrt(w), rcond=None)
    cov = np.linalg.inv(A.T @ A)
    r = (y - (coef[0] + coef[1] * t)) * np.sqrt(w)
    dof = len(t) - 2
    birge = math.sqrt(float(r @ r) / dof) if dof > 0 else 1.0
    scale = max(1.0, birge)
    return float(coef[0]), float(coef[1]), float(math.sqrt(cov[1, 1]) * scale), birge


def trends(rows: list[ResultRow]) -> list[Trend]:
    """One :class:`Trend` per ``target.parameter`` among ``rows`` (oldest run first)."""
    out = []
    for key in iter_keys(rows):
        pts = [r for r in rows if r.key == key and r.value is not None]
        tr = Trend(key, pts[0].unit if pts else "", pts)
        good = [p for p in pts if p.u is not None and math.isfinite(p.u)]
        if len(good) >= 2:
            t0 = good[0].start_utc
            t = np.array([(p.start_utc - t0) / DAY for p in good])
            y = np.array([p.value for p in good])
            u = np.array([p.u for p in good])
            if np.ptp(t) > 0:
                tr.intercept, tr.slope, tr.slope_u, tr.birge = line_fit(t, y, u)
            last, prev = good[-1], good[-2]
            tr.delta = last.value - prev.value
            tr.delta_U = 2 * math.sqrt(last.u**2 + prev.u**2)
        out.append(tr)
    return out


def format_text(serial: str, runs: list[dict[str, Any]], found: list[Trend]) -> str:
    """The history as plain text: the runs, then per parameter its points, trend and flags."""
    from .console import report

    lines = [f"DUT {serial}: {len(runs)} run(s)"]
    for r in runs:
        from datetime import datetime, timezone

        d = datetime.fromtimestamp(r["start_utc"] or 0, timezone.utc).strftime("%Y-%m-%d %H:%M")
        lines.append(f"  {r['run_id']}  {d} UTC  {r['method_id']} {r['method_version']}  "
                     f"{r['status']}  {r['outcome']}" + ("  (simulated)" if r["simulated"] else ""))
    for tr in found:
        lines.append("")
        flags = []
        if tr.significant_trend:
            flags.append("SIGNIFICANT TREND")
        if tr.moved:
            flags.append("MOVED SINCE LAST CALIBRATION")
        lines.append(f"{tr.key} [{report(0.0, 0.0, tr.unit)[2]}]"
                     + (f"  <- {', '.join(flags)}" if flags else ""))
        for p in tr.points:
            if p.u is None:
                lines.append(f"  {p.run_id}  {p.value!r}")
                continue
            v, _, unit = report(p.value, p.u, p.unit)
            _, U, _ = report(p.value, 2 * p.u, p.unit)
            lines.append(f"  {p.run_id}  {v:>14} ± {U:<8} (U, k=2)")
        if tr.slope is not None:
            s, su, unit = report(tr.slope, 2 * tr.slope_u, tr.unit)
            lines.append(f"  trend {s} ± {su} {unit}/day (U, k=2; Birge ratio {tr.birge:.2g}): "
                         + ("significant" if tr.significant_trend else "not significant"))
        if tr.delta is not None:
            d, dU, unit = report(tr.delta, tr.delta_U, tr.unit)
            lines.append(f"  since the last calibration: {d} {unit}, U(Δ) {dU} {unit}: "
                         + ("moved" if tr.moved else "within U(Δ)"))
    return "\n".join(lines)

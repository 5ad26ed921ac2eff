"""``inertest history SERIAL --html``: one self-contained page with a drift plot per parameter."""

from __future__ import annotations

import html as _html
from datetime import datetime, timezone
from typing import Any

import numpy as np

from ..console import report
from ..history import DAY, Trend
from ..units import UnitError, unit_info


def _figure(tr: Trend) -> str:
    from .plots import _plt, svg

    plt = _plt()
    unit = report(0.0, 0.0, tr.unit)[2]
    try:
        scale = unit_info(unit).factor if unit != tr.unit else 1.0
    except UnitError:
        scale = 1.0
    pts = [p for p in tr.points if p.u is not None]
    fig, ax = plt.subplots(figsize=(7.0, 2.6))
    if pts:
        t0 = pts[0].start_utc
        t = np.array([(p.start_utc - t0) / DAY for p in pts])
        y = np.array([p.value for p in pts]) / scale
        U = np.array([2 * p.u for p in pts]) / scale
        ax.errorbar(t, y, yerr=U, fmt="o", ms=4, capsize=3, label="value ± U (k=2)")
        if tr.slope is not None:
            tt = np.linspace(t.min(), t.max(), 50)
            yy = (tr.intercept + tr.slope * tt) / scale
            band = 2 * tr.slope_u * np.abs(tt - tt.mean()) / scale
            ax.plot(tt, yy, "-", lw=1, label="weighted linear trend")
            ax.fill_between(tt, yy - band, yy + band, alpha=0.15, label="slope ± U")
        ax.set_xlabel(f"days since {datetime.fromtimestamp(t0, timezone.utc):%Y-%m-%d %H:%M} UTC")
    ax.set_ylabel(f"{tr.key} [{unit}]")
    ax.legend(fontsize=7, loc="best")
    return svg(fig)


def render_history(serial: str, runs: list[dict[str, Any]], found: list[Trend], text: str) -> str:
    """The history page (inline CSS and SVG, no network)."""
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>History of "
             f"{_html.escape(serial)}</title><style>body{{font:10.5pt/1.35 'DejaVu Sans',Arial,"
             f"sans-serif;max-width:60em;margin:1.5em auto;padding:0 1em}} h2{{font-size:12pt;"
             f"border-bottom:1px solid #999}} .flag{{color:#a00;font-weight:bold}} pre{{font-size:"
             f"8.5pt;background:#f6f6f6;padding:.5em;overflow-x:auto}} svg{{max-width:100%;"
             f"height:auto}}</style></head><body><h1>History of DUT {_html.escape(serial)}</h1>",
             f"<p>{len(runs)} run(s). A trend is significant when |slope| &gt; 2 u(slope); a "
             f"parameter has moved since the last calibration when its change exceeds "
             f"U(Δ) = 2 u(Δ).</p>"]
    for tr in found:
        flags = [f for f, on in (("significant trend", tr.significant_trend),
                                 ("moved since last calibration", tr.moved)) if on]
        parts.append(f"<h2>{_html.escape(tr.key)}"
                     + (f" <span class='flag'>{_html.escape(', '.join(flags))}</span>"
                        if flags else "") + "</h2>")
        parts.append(f"<figure class='plot'>{_figure(tr)}</figure>")
    parts.append(f"<h2>Listing</h2><pre>{_html.escape(text)}</pre></body></html>")
    return "\n".join(parts)

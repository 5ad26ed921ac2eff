"""The figure registry of run reports, and the curve convention estimators use to add plots.

A figure maker is a function ``maker(run) -> iterable of Figure``; ``run`` is a
:class:`inertest_dsl.report.data.ReportData` (record, results, plan, readings per estimate, raw
series on demand). Makers are registered by name with :func:`register_figure`, from the core or
from a procedure plugin's module (importing this module costs nothing: matplotlib is imported
only by the makers, when a report is drawn)::

    from inertest_dsl.figures import Figure, register_figure

    @register_figure("acme.spectrum", order=60)
    def spectrum(run):
        for est in run.estimates_of("acme."):
            ...
            yield Figure(title="Spectrum", svg=run.svg(fig), caption="...")

An estimator that computes a curve (an Allan deviation, a PSD, a frequency response) can instead
attach it to its result with :func:`curve_extra`; the report draws every attached curve, with
axes chosen by its ``kind`` (``allan`` and ``psd``: log-log; ``frf``: amplitude and phase
against frequency; anything else: linear).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Sequence

CURVE_PREFIX = "curve:"


@dataclass(frozen=True)
class Figure:
    """One figure of a report: an inline SVG document (or a PNG data URI) with its caption."""

    title: str
    svg: str = ""  # an <svg> element, embedded as is
    png: str = ""  # or a data:image/png;base64 URI
    caption: str = ""
    section: str = ""  # the estimate (target) it belongs to; "" for run-level figures


@dataclass(frozen=True)
class FigureMaker:
    name: str
    func: Callable[[Any], Iterable[Figure]]
    order: int
    module: str


_MAKERS: dict[str, FigureMaker] = {}


def register_figure(name: str, *, order: int = 50) -> Callable:
    """Decorator: register ``func(run) -> iterable of Figure`` as the figure maker ``name``.

    Makers run in ``order`` (then name); registering a name again replaces the maker (a
    reloaded module). A maker that raises is reported in the report as a missing figure with
    its reason; it never stops a report.
    """

    def deco(func: Callable[[Any], Iterable[Figure]]) -> Callable[[Any], Iterable[Figure]]:
        _MAKERS[name] = FigureMaker(name, func, order, getattr(func, "__module__", ""))
        return func

    return deco


def figure_makers() -> list[FigureMaker]:
    """Every registered maker, in drawing order."""
    return sorted(_MAKERS.values(), key=lambda m: (m.order, m.name))


def curve_extra(name: str, x: Sequence[float], y: Sequence[float], *, kind: str = "",
                x_label: str = "", y_label: str = "", y2: Sequence[float] | None = None,
                y2_label: str = "", u: Sequence[float] | None = None) -> tuple[str, str]:
    """``(key, value)`` to put in an :class:`~inertest_dsl.estimates.Estimate`'s ``extra``.

    Parameters
    ----------
    name : str
        Short name of the curve (``allan_x``).
    x, y : sequence of float
        The curve (SI units; say which in the labels).
    kind : str
        ``allan``, ``psd``, ``frf`` (then ``y2`` is the phase) or empty.
    x_label, y_label, y2_label : str
        Axis labels with their units (``tau [s]``).
    y2 : sequence of float, optional
        A second series on its own axes (the phase of a frequency response).
    u : sequence of float, optional
        Standard uncertainty of each ``y`` (drawn as k=2 bars).
    """
    data = {"kind": kind, "x": [float(v) for v in x], "y": [float(v) for v in y],
            "x_label": x_label, "y_label": y_label}
    if y2 is not None:
        data.update(y2=[float(v) for v in y2], y2_label=y2_label)
    if u is not None:
        data["u"] = [float(v) for v in u]
    return CURVE_PREFIX + name, json.dumps(data, separators=(",", ":"))


def curves_of(extra: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """The curves attached to an estimate's ``extra`` (malformed entries are skipped)."""
    out = []
    for key, value in extra.items():
        if not key.startswith(CURVE_PREFIX) or not isinstance(value, str):
            continue
        try:
            data = json.loads(value)
        except ValueError:
            continue
        if isinstance(data, dict) and len(data.get("x", [])) == len(data.get("y", [])) > 0:
            out.append((key[len(CURVE_PREFIX):], data))
    return out


__all__ = ["Figure", "FigureMaker", "register_figure", "figure_makers", "curve_extra",
           "curves_of", "CURVE_PREFIX"]

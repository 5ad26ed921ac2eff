"""Console output of a run: a progress bar while it runs, estimates and verdicts when it stops.

Estimates are shown in customary report units, rounded to the resolution of U;
criteria in the unit the method wrote them in. Everything here is a subscriber or a callback of
the run; nothing here knows a rig's model names (a simulated rig says which injected value a
parameter estimates).
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

from . import documents as D
from .units import UnitError, unit_info

# SI unit -> report unit (conventions §12 report units)
REPORT_UNITS = {"V/(m/s^2)": "V/g", "m/s^2": "mg", "V/(m/s^2)^2": "V/g^2", "rad": "arcsec",
                "V/(rad/s)": "mV/(deg/s)", "1/K": "ppm/K", "V/K": "mV/K",
                "V/(m/s^2)/K": "V/g/K", "rad/s": "deg/h", "V": "V"}

Expected = Callable[[Any, str], "float | None"]  # (Estimate, parameter) -> injected value


def _rounded(v: float, uu: float) -> tuple[str, str]:
    if uu > 0 and math.isfinite(uu):
        digits = max(0, 1 - int(math.floor(math.log10(uu))))
        return f"{v:.{digits}f}", f"{uu:.2g}"
    return f"{v:.6g}", f"{uu:.2g}"


def report(value: float, u: float, si_unit: str) -> tuple[str, str, str]:
    """(value, u, unit) strings in the customary report unit, rounded to the resolution of U."""
    unit = REPORT_UNITS.get(si_unit.replace(" ", ""), si_unit)
    try:
        f = unit_info(unit).factor if unit else 1.0
    except UnitError:
        unit, f = si_unit, 1.0
    v, uu = _rounded(value / f, u / f)
    return v, uu, unit


def in_unit(value: float, U: float | None, unit: str) -> tuple[str, str]:
    """``value`` and ``U`` (SI) as strings in ``unit`` (the criterion's), rounded by ``U``."""
    try:
        info = unit_info(unit) if unit else None
    except UnitError:
        info = None
    f, off = (info.factor, info.offset) if info is not None else (1.0, 0.0)
    shown_U = None if U is None else U / f
    v, us = _rounded((value - off) / f, shown_U if shown_U is not None else 0.0)
    suffix = f" {unit}" if info is not None and unit else ""
    return v + suffix, ("-" if shown_U is None or shown_U == 0 else f"{shown_U:.2g}{suffix}")


def escape(text: str) -> str:
    """``text`` safe for rich markup (``[y/n]`` and ``[r]esume`` are shown, not eaten)."""
    from rich.markup import escape as _escape

    return _escape(text)


def console_ask(console: Any) -> Callable[[str], str]:
    """An ``ask`` for the operator that prompts through a rich console, markup escaped."""

    def ask(question: str) -> str:
        return console.input(escape(question))

    return ask


# ------------------------------------------------------------------ summary
class ConsoleSummary:
    """Subscriber: prints the estimates (beside the injected truth) and the criteria at RunStop.

    Parameters
    ----------
    quiet : bool
        Only the criteria table.
    expected : callable, optional
        ``expected(estimate, parameter) -> value or None``: the injected truth of a simulated
        rig, shown beside each estimate.
    console : rich Console, optional
    """

    def __init__(self, quiet: bool = False, expected: Expected | None = None,
                 console: Any = None) -> None:
        self.quiet, self.expected, self._console = quiet, expected, console
        self.estimates: list[tuple[str, Any, Any]] = []
        self.criteria: list[D.CriterionDoc] = []

    def bind_rig(self, rig: Any) -> None:
        """Show the injected truth of a simulated rig beside the estimates.

        Only a rig that labels its truth (``TruthLabels``) can say which injected value an
        estimate estimates; the console never guesses from model parameter names.
        """
        from .rig import TruthLabels

        if self.expected is None and isinstance(rig, TruthLabels):
            self.expected = lambda est, name: rig.expected_value(
                est.procedure, name, est.extra.get("T_dut"))

    def __call__(self, doc: Any) -> None:
        if doc.kind == "estimate" and doc.error is None and doc.target is not None:
            est = doc.live if doc.live is not None else D.estimate_from_doc(doc.estimate)
            self.estimates.append((doc.target, doc.index, est))
        elif doc.kind == "verdict":
            self.criteria.append(doc.criterion)
        elif doc.kind == "run_stop":
            self.print(doc.outcome)

    def print(self, outcome: str) -> None:
        from rich.console import Console
        from rich.table import Table

        console = self._console or Console(width=150)
        if not self.quiet:
            t = Table(title="estimates (k = 2 uncertainties are 2u)")
            for col in ("result", "parameter", "value", "u", "unit", "injected truth", "|Δ|/u"):
                t.add_column(col, justify="left" if col in ("result", "parameter") else "right")
            for target, index, est in self.estimates:
                label = target if index is None else f"{target}[{_index(index)}]"
                for p in est.parameters.values():
                    v, u, unit = report(p.value, p.u, p.unit)
                    tv = self.expected(est, p.name) if self.expected is not None else None
                    if tv is not None:
                        tvs = report(tv, p.u, p.unit)[0]
                        dz = f"{abs(p.value - tv) / p.u:.2f}" if p.u > 0 else "-"
                    else:
                        tvs, dz = "", ""
                    t.add_row(escape(label), p.name, v, u, escape(unit), tvs, dz)
            console.print(t)
        if self.criteria:
            vt = Table(title=f"criteria — overall {outcome}")
            for col in ("criterion", "value", "U", "outcome"):
                vt.add_column(col)
            for c in self.criteria:
                if c.value is None:
                    vt.add_row(escape(c.text), "-", "-", c.outcome)
                    continue
                U = None if c.u is None else c.k * c.u
                val, us = in_unit(c.value, U, c.unit)
                vt.add_row(escape(c.text), escape(val), escape(us), c.outcome)
            console.print(vt)


def _index(i) -> str:
    return f"{i - 273.15:g} degC" if isinstance(i, float) and 150 < i < 500 else str(i)


# ------------------------------------------------------------------ progress
class PlanProgress:
    """Where a run stands against its plan, inside a step too.

    The plan gives each step its estimated start and duration; the position in the plan is the
    current step's planned start plus the time spent in it (capped at its planned duration).
    """

    def __init__(self, plan: Any, clock_now: Callable[[], float] | None = None) -> None:
        self.total = max(float(plan.duration), 1e-9)
        self.now = clock_now
        self.step: Any = None
        self.n = self.n_steps = 0
        self._t_step = 0.0
        self._t0 = None
        self._wall0 = time.perf_counter()

    def start_step(self, n: int, n_steps: int, step: Any, t_now: float) -> None:
        self.n, self.n_steps, self.step, self._t_step = n, n_steps, step, t_now
        if self._t0 is None:
            self._t0 = t_now

    def position(self, t_now: float) -> float:
        """Planned seconds done at rig time ``t_now``."""
        if self.step is None:
            return 0.0
        inside = min(max(t_now - self._t_step, 0.0), float(self.step.duration))
        return min(float(self.step.t_start) + inside, self.total)

    def text(self, t_now: float) -> str:
        """``plan 1.23/2.07 h, ~50 min left (wall ~12 s)``: rig time left, and wall time left
        at the rate the run has gone so far."""
        pos = self.position(t_now)
        left = max(self.total - pos, 0.0)
        wall = time.perf_counter() - self._wall0
        done_rig = t_now - (self._t0 or 0.0)
        wall_left = left * wall / done_rig if done_rig > 0 else None
        s = f"plan {pos / 3600:.2f}/{self.total / 3600:.2f} h, ~{_dur(left)} left"
        if wall_left is not None:
            s += f" (wall ~{_dur(wall_left)})"
        return s


def _dur(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


class ProgressDisplay:
    """A rich progress bar refreshed from the rig clock, so a 2-h record moves the bar too.

    Use as a context manager around the run; ``callback`` is the executor's ``progress``.
    """

    def __init__(self, plan: Any, console: Any = None) -> None:
        from rich.progress import BarColumn, Progress, TextColumn

        self.plan = plan
        self.tracker = PlanProgress(plan)
        self.clock: Callable[[], float] | None = None
        display = self

        class _Live(Progress):
            def get_renderables(self):  # called on every refresh, also inside a long step
                display._refresh()
                yield from super().get_renderables()

        self.progress = _Live(TextColumn("[bold]{task.description}"), BarColumn(),
                              TextColumn("{task.fields[steps]}"), TextColumn("{task.fields[info]}"),
                              console=console, transient=False, refresh_per_second=4)
        self.task = self.progress.add_task("run", total=self.tracker.total, steps="", info="")

    @property
    def console(self) -> Any:
        return self.progress.console

    def _refresh(self) -> None:
        if self.clock is None:
            return
        t = self.clock()
        self.progress.update(self.task, completed=self.tracker.position(t),
                             info=self.tracker.text(t))

    def callback(self, n: int, total: int, step: Any, ex: Any) -> None:
        if self.clock is None:
            self.clock = ex.now
        self.tracker.start_step(n, total, step, ex.now())
        self.progress.update(self.task, description=f"{step.section} {step.op:<10}",
                             steps=f"{n}/{total}")
        self._refresh()

    def __enter__(self) -> "ProgressDisplay":
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.progress.__exit__(*exc)

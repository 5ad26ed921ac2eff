"""Predicted soak durations from the thermal model a rig file declares.

A chamber role whose device has a ``[devices.X.thermal]`` table with ``tau_fixture`` is modelled
as a chain of first-order lags driven by the ramped setpoint::

    setpoint (ramp at the commanded rate) -> air (tau_air) -> fixture (tau_fixture)
                                          -> DUT sensor (the bound DUT's thermal.tau, if any)

The last node is the temperature the executor's soak predicate watches (the DUT's own sensor,
else the fixture). The soak time is found by running that predicate — every sample of a trailing
window within the tolerance, the least-squares slope within 0.05 K/min, the air within
max(tolerance, 1 K) — on the modelled trajectory at the executor's own polling interval. The
state carries over between steps, so records and moves between soaks let the DUT settle too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..rigfile import RigFile

MAX_SLOPE = 0.05 / 60.0  # K/s: soak slope limit of the executor (docs/execution.md; 01-equipment §11.4)
MAX_POLLS = 50_000  # per soak; beyond it the modelled polls are spaced further apart
MAX_SUBSTEPS = 2_000  # per advance between two steps of the plan
DUT_KINDS = frozenset({"accelerometer", "imu", "gyro", "fog", "rlg"})


@dataclass(frozen=True)
class ThermalChain:
    """Declared thermal model of one chamber role (SI: K, s)."""

    start: float  # air, fixture and DUT temperature when the run begins
    tau_air: float  # air behind the ramped setpoint
    taus: tuple[float, ...]  # fixture, then the DUT sensor (if the DUT declares a lag)


def device_of(rig: RigFile, binding):
    """The rig device of a checker ``Binding`` or a plan ``RoleBinding`` (``None`` if unbound)."""
    if binding is None:
        return None
    dev = getattr(binding, "device", None)
    if dev is not None and not isinstance(dev, str):
        return dev
    return rig.devices.get(getattr(binding, "device_id", None) or dev)


def thermal_chain(rig: RigFile, bindings: dict, role: str) -> ThermalChain | None:
    """The chain of ``role``'s chamber, or ``None`` when its rig file declares no thermal model."""
    dev = device_of(rig, bindings.get(role))
    th = getattr(dev, "thermal", None) or {}
    if "tau_fixture" not in th:
        return None
    duts = [d for d in (device_of(rig, x) for x in bindings.values())
            if d is not None and d.kind in DUT_KINDS]
    dut_taus = [(getattr(d, "thermal", None) or {}).get("tau", 0.0) for d in duts]
    taus = (th["tau_fixture"],) + ((max(dut_taus),) if dut_taus and max(dut_taus) > 0 else ())
    return ThermalChain(th.get("start", 298.15), th.get("tau_air", 0.0), taus)


def missing_models(rig: RigFile, bindings: dict, roles: set[str]) -> list[str]:
    """Chamber roles among ``roles`` whose soaks fall back to 'ramp time + window'."""
    return sorted(r for r in roles if thermal_chain(rig, bindings, r) is None)


class ChamberState:
    """Ramp generator plus lag chain of one chamber, advanced along the plan's time line."""

    def __init__(self, chain: ThermalChain) -> None:
        self.chain = chain
        self.t = 0.0
        self.setpoint = chain.start  # the active (ramping) setpoint
        self.target = chain.start
        self.rate = 0.0  # K/s
        self.nodes = [chain.start] * (1 + len(chain.taus))  # air, fixture[, DUT]
        # the lag updates are exact for a linear input, so steps longer than a tiny time
        # constant stay stable; a quarter of the fastest one keeps the chain accurate
        self._taus = (chain.tau_air, *chain.taus)
        fastest = min((x for x in self._taus if x > 0), default=60.0)
        self.h_max = max(min(fastest / 4.0, 30.0), 1.0)

    def command(self, t: float, target: float, rate: float) -> None:
        """A new setpoint: the ramp restarts from the active setpoint (as a chamber does)."""
        self.advance(t)
        if math.isfinite(target):
            self.target, self.rate = target, rate if 0.0 < rate < math.inf else 0.0

    def _setpoint_after(self, h: float) -> float:
        gap = self.target - self.setpoint
        run = self.rate * h if self.rate > 0 else math.inf
        return self.target if run >= abs(gap) else self.setpoint + math.copysign(run, gap)

    def _step(self, h: float) -> None:
        # split at the end of the ramp, so each piece has a linear input
        gap = abs(self.target - self.setpoint)
        if self.rate > 0 and 0 < gap < self.rate * h:
            first = gap / self.rate
            self._step(first)
            self._step(h - first)
            return
        s0 = self.setpoint
        gap = self.target - s0  # _setpoint_after(h), inlined
        run = self.rate * h if self.rate > 0 else math.inf
        s1 = self.target if run >= abs(gap) else s0 + math.copysign(run, gap)
        ua, ub = s0, s1
        nodes = self.nodes
        exp = math.exp
        for i, tau in enumerate(self._taus):
            x0 = nodes[i]
            # the exact first-order lag over h for an input linear from ua to ub
            if tau <= 0.0:
                x1 = ub
            else:
                sl = (ub - ua) / h
                x1 = ub - sl * tau + (x0 - ua + sl * tau) * exp(-h / tau)
            nodes[i] = x1
            ua, ub = x0, x1
        self.setpoint = s1
        self.t += h

    def advance(self, t: float) -> None:
        h = max(self.h_max, (t - self.t) / MAX_SUBSTEPS)  # long gaps: coarser, still exact-ish
        step = self._step
        while self.t < t - 1e-9:
            step(min(h, t - self.t))

    @property
    def air(self) -> float:
        return self.nodes[0]

    @property
    def watched(self) -> float:
        return self.nodes[-1]

    def soak(self, t: float, target: float, tolerance: float, window: float,
             timeout: float) -> float:
        """Seconds until the executor's soak predicate holds (at most just past ``timeout``).

        The executor's loop: a reading per poll, the predicate, then the chain advanced to the
        next poll. It is written out for speed with the same float operations in the same order
        (tests/unit/test_soak_model.py holds the plain formulation): the window is the readings
        taken at or after ``elapsed - window`` and holds none outside the tolerance iff the
        latest one outside is older than that; once the ramp is done, :meth:`_step` is inlined
        for a chain of two or three nodes kept in locals, with ``exp(-h / tau)`` reused for
        the few step lengths that recur.
        """
        self.advance(t)
        dt_run = max(min(window / 20.0, 30.0), 1.0)  # the executor's polling interval
        dt = max(dt_run, timeout / MAX_POLLS)
        need = 3 if dt == dt_run else min(3, 1 + int(window / dt))  # readings in the window
        tol_air = max(tolerance, 1.0)
        readings: list[tuple[float, float]] = []
        first = 0  # index of the window's oldest reading
        last_out = -math.inf  # elapsed time of the latest reading outside the tolerance
        nodes = self.nodes
        n = len(nodes)
        inline = n in (2, 3)
        ta, tb, tc = (*self._taus, 0.0, 0.0)[:3]
        a, b, c = nodes[0], nodes[1 if n > 1 else 0], nodes[-1]  # air, fixture, the watched one
        factors: dict[float, tuple[float, float, float]] = {}
        step, h_max, exp = self._step, self.h_max, math.exp
        now = self.t
        ramping = True
        elapsed = 0.0
        while True:
            T = c
            readings.append((elapsed, T))
            if not abs(T - target) <= tolerance:
                last_out = elapsed
            start = elapsed - window
            if elapsed >= window and last_out < start and abs(a - target) <= tol_air:
                while readings[first][0] < start:
                    first += 1
                if (len(readings) - first >= need
                        and abs(_slope(readings[first:])) <= MAX_SLOPE):
                    break
            if elapsed > timeout:
                break
            until = now + dt  # advance(self.t + dt)
            h = (until - now) / MAX_SUBSTEPS
            if not h > h_max:
                h = h_max
            while now < until - 1e-9:
                hh = until - now
                if not hh < h:
                    hh = h
                if ramping:
                    ramping = self.setpoint != self.target or not inline
                    if ramping:  # the general step (it splits at the end of the ramp)
                        self.t = now
                        step(hh)
                        now = self.t
                        a, b, c = nodes[0], nodes[1 if n > 1 else 0], nodes[-1]
                        continue
                    sp = self.setpoint = self.target
                f = factors.get(hh)
                if f is None:
                    f = factors[hh] = (0.0 if ta <= 0.0 else exp(-hh / ta),
                                       0.0 if tb <= 0.0 else exp(-hh / tb),
                                       0.0 if tc <= 0.0 else exp(-hh / tc))
                # _step with a constant setpoint sp: node after node, each lagging the one
                # before over hh with an input linear from its old to its new value
                if ta <= 0.0:
                    a1 = sp
                else:
                    st = (sp - sp) / hh * ta
                    a1 = sp - st + (a - sp + st) * f[0]
                if tb <= 0.0:
                    b1 = a1
                else:
                    st = (a1 - a) / hh * tb
                    b1 = a1 - st + (b - a + st) * f[1]
                if n == 2:
                    c = b1
                elif tc <= 0.0:
                    c = b1
                else:
                    st = (b1 - b) / hh * tc
                    c = b1 - st + (c - b + st) * f[2]
                a, b = a1, b1
                now += hh
            elapsed += dt
        if inline:
            nodes[:] = (a, b) if n == 2 else (a, b, c)
        self.t = now
        return elapsed


def _slope(hist) -> float:
    n = len(hist)
    if n < 2:
        return 0.0
    mt = sum(t for t, _ in hist) / n
    mx = sum(x for _, x in hist) / n
    stt = sum((t - mt) ** 2 for t, _ in hist)
    return sum((t - mt) * (x - mx) for t, x in hist) / stt if stt > 0 else 0.0


class SoakModel:
    """Thermal state of every modelled chamber role along one plan."""

    def __init__(self, rig: RigFile, bindings: dict) -> None:
        self.rig, self.bindings = rig, bindings
        self.states: dict[str, ChamberState | None] = {}

    def _state(self, role: str) -> ChamberState | None:
        if role not in self.states:
            chain = thermal_chain(self.rig, self.bindings, role)
            self.states[role] = ChamberState(chain) if chain is not None else None
        return self.states[role]

    def command(self, role: str, t: float, setpoint: float, rate: float) -> None:
        st = self._state(role)
        if st is not None:
            st.command(t, setpoint, rate)

    def soak(self, role: str, t: float, step) -> float | None:
        """Predicted duration of a ``SoakUntilStable`` starting at ``t``; ``None``: no model."""
        st = self._state(role)
        if st is None or not all(0.0 < v < math.inf for v in (step.tolerance, step.window,
                                                                step.timeout)):
            return None  # no model, or a soak E259 rejects
        target = step.target if step.target is not None else st.target
        return st.soak(t, target, step.tolerance, step.window, step.timeout)


def plan_notes(plan, rig: RigFile) -> list[str]:
    """One line per soaked chamber role whose soak times are only 'ramp time + window'."""
    soaked = {s.role for s in plan.commands() if s.op == "soak"}
    bindings = {r.role: r for r in plan.roles}
    return [f"note: soaks of role '{r}' are estimated as ramp time + window: the rig file "
            f"declares no thermal model for device '{bindings[r].device}' "
            "([devices.<id>.thermal], docs/rig-files.md)"
            for r in missing_models(rig, bindings, soaked) if r in bindings]

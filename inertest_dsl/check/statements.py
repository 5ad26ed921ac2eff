"""Device commands, mount and orient statements of the elaborator (mixed into Elaborator)."""

from __future__ import annotations

import math

import numpy as np

from .. import ast as A
from .. import kinematics as K
from .. import plan as P
from .roles import COMMAND_KINDS, POSITIONERS
from .values import Q, RoleRef, dims_of_dimension

_OPERANDS = {  # command -> operand name -> (expected type, what)
    "move": {"angle": ("angle", "the angle"), "rate": ("angular_rate", "the rate")},
    "rate": {"rate": ("angular_rate", "the rate"), "duration": ("time", "the duration")},
    "spin": {"duration": ("time", "the duration")},
    "sine": {"frequency": ("frequency", "the frequency"), "duration": ("time", "the duration")},
    "sweep": {"f_start": ("frequency", "the start frequency"),
              "f_stop": ("frequency", "the stop frequency"),
              "sweep_rate": ("sweep_rate", "the sweep rate")},
    "random": {"duration": ("time", "the duration")},
    "shock": {"peak": ("acceleration", "the peak"), "duration": ("time", "the pulse duration")},
    "field": {"field": ("magnetic_field", "the field")},
    "level": {"level": ("sound_level", "the level"), "duration": ("time", "the duration")},
    "temperature": {"setpoint": ("temperature", "the setpoint"),
                    "ramp": ("temperature_rate", "the ramp")},
    "soak": {"within": ("temperature", "the tolerance"), "over": ("time", "the window"),
             "timeout": ("time", "the timeout")},
}


def _kelvin_difference(v: Q) -> float:
    """A tolerance written in degC is a difference: 0.3 degC -> 0.3 K."""
    return v.si - 273.15 if v.unit.strip() == "degC" else v.si


def _devicecmd(self, s: A.DeviceCmd, scope) -> None:
    role = self.role_of(scope, s.role, s.role_span)
    if role is None:
        return
    allowed = COMMAND_KINDS.get(s.op, set())
    if role.kind not in allowed:
        scope.sink.error("E221", f"role '{role.role}' ({role.kind}) has no command '{s.op}'",
                         s.span)
        return
    ev = self.ev(scope)
    vals: dict = {}
    spans = {k: n.span for k, n in s.args.items() if hasattr(n, "span")}
    ok = True
    for name, node in s.args.items():
        if node is None or isinstance(node, (str, A.SignedAxis)):
            vals[name] = node
            continue
        if isinstance(node, A.Amplitude):
            v = ev.eval(node.value, scope.env)
            if v is not None and not isinstance(v, Q):
                scope.sink.error("E201", "the amplitude must be a quantity", node.span)
                ok = False
            if node.qualifier is None:
                scope.sink.error("E272", "amplitude without qualifier: write pk, pkpk or rms "
                                         "(conventions §3.5)", node.span)
                ok = False
            vals[name] = v
            vals["qualifier"] = node.qualifier
            continue
        if s.op == "spin" and name == "level":
            v = ev.eval(node, scope.env)
            vals[name] = v
            continue
        if s.op == "level" and name == "level":
            # on an acoustic source a plain dB level is a sound pressure level (language.md §3)
            v = ev.eval(node, scope.env)
            if isinstance(v, Q) and v.dim == "level":
                v = Q(v.si, dims_of_dimension("sound_level"), "sound_level", v.unit)
            v = ev.conform(v, "sound_level", node.span, "the level") if v is not None else None
            ok = ok and v is not None
            vals[name] = v
            continue
        exp = _OPERANDS.get(s.op, {}).get(name)
        v = ev.expect(node, scope.env, exp[0], exp[1]) if exp else ev.eval(node, scope.env)
        if v is None:
            ok = False
        vals[name] = v
    if not ok:
        return
    axis = 0
    if s.axis is not None:
        axis = self._axis_index(role.role, s.axis, s, scope)
        if axis is None:
            return
    emit = self.emit
    if s.op == "move":
        rate = vals["rate"]
        emit(scope, s.span, P.MoveAxis, spans=spans, role=role.role, axis=axis, angle=vals["angle"].si,
             rate=abs(rate.si) if rate is not None else None)
    elif s.op == "rate":
        d = vals["duration"]
        emit(scope, s.span, P.SetRate, spans=spans, role=role.role, axis=axis, rate=vals["rate"].si,
             hold=d.si if d is not None else None)
    elif s.op == "stop":
        emit(scope, s.span, P.StopAxis, role=role.role, axis=axis if s.axis else None)
    elif s.op == "spin":
        self._spin(s, role, vals, scope)
    elif s.op == "temperature":
        ramp = vals["ramp"]
        emit(scope, s.span, P.SetTemperature, spans=spans, role=role.role, setpoint=vals["setpoint"].si,
             ramp=ramp.si if ramp is not None else None)
    elif s.op == "soak":
        timeout = vals["timeout"]
        emit(scope, s.span, P.SoakUntilStable, role=role.role,
             tolerance=_kelvin_difference(vals["within"]), window=vals["over"].si,
             timeout=timeout.si if timeout is not None else 4 * 3600.0,
             target=self.timing.setpoint.get(role.role))
    else:
        params: dict = {}
        hold = None
        for k, v in vals.items():
            if k == "duration":
                hold = v.si if v is not None else None
            elif isinstance(v, Q):
                params[k] = v.si
            elif isinstance(v, A.SignedAxis):
                vec = K.body_axis(v.name, v.negative)
                if vec is None:
                    scope.sink.error("E271", f"unknown body axis '{v.text()}'", v.span)
                    return
                params[k] = [float(x) for x in vec]
            elif isinstance(v, str):
                params[k] = v
        emit(scope, s.span, P.Excite, role=role.role, kind=s.op, params=params, hold=hold)


def _axis_index(self, role: str, name: str, s, scope) -> int | None:
    n = self.timing.axes(role)
    names = {1: ["main"], 2: ["outer", "inner"], 3: ["outer", "middle", "inner"]}.get(n, [])
    if name in names:
        return names.index(name)
    scope.sink.error("E222", f"role '{role}' has no axis '{name}' (axes: {', '.join(names)})",
                     s.span)
    return None


def _spin(self, s, role: RoleRef, vals: dict, scope) -> None:
    level = vals["level"]
    b = self.bindings.get(role.role)
    env = self.rig.devices[b[1]].envelope if b else {}
    if not isinstance(level, Q):
        scope.sink.error("E201", "'spin' needs a rate (rpm, deg/s) or an acceleration (g)",
                         s.span)
        return
    from .values import dims_of_dimension

    if level.dims == dims_of_dimension("angular_rate"):
        rate = level.si
    elif level.dims == dims_of_dimension("acceleration"):
        radius = env.get("radius")
        if not radius:
            scope.sink.error("E234", f"'spin {level.show()}' needs the radius of role "
                                     f"'{role.role}' in the rig file envelope", s.span)
            return
        rate = math.sqrt(level.si / radius)
    else:
        scope.sink.error("E201", f"'spin' needs a rate or an acceleration, got a {level.dim}",
                         s.span)
        return
    d = vals["duration"]
    self.emit(scope, s.span, P.Spin, role=role.role, rate=rate, hold=d.si if d else None)


def _platform_dir(self, role: str, name: str) -> np.ndarray | None:
    if name == "spindle":
        b = self.bindings.get(role)
        return np.array(self.rig.devices[b[1]].axis_vector()) if b else None
    if name == "zero_mark":
        return np.array([0.0, 0.0, 1.0])
    return K.direction(name, self.rig.site.latitude)


def _mount(self, s: A.Mount, scope) -> None:
    role = self.role_of(scope, s.fixture, s.span)
    if role is None:
        return
    if role.kind not in POSITIONERS:
        scope.sink.error("E221", f"cannot mount on role '{role.role}' ({role.kind}): mount on a "
                                 "positioner", s.span)
        return
    if len(s.pairs) != 2:
        scope.sink.error("E271", "a mount names two body axes and where they point, e.g. "
                                 "'x along spindle, z along up'", s.span)
        return
    vecs = []
    for pair in s.pairs:
        b = K.body_axis(pair.axis.name, pair.axis.negative)
        if b is None:
            scope.sink.error("E271", f"unknown body axis '{pair.axis.text()}'", pair.axis.span)
            return
        d = self._platform_dir(role.role, pair.direction)
        if d is None:
            scope.sink.error("E271", f"unknown direction '{pair.direction}' (spindle, zero_mark, "
                                     "up, down, north, south, east, west)", pair.span)
            return
        vecs.append((b, d))
    (b1, p1), (b2, p2) = vecs
    if not K.orthogonal(b1, b2) or not K.orthogonal(p1, p2):
        scope.sink.error("E271", "mount axes and directions must be two orthogonal pairs",
                         s.span)
        return
    C = K.triad(b1, b2, p1, p2)
    self.mounts[s.dut] = (role.role, C)
    text = ", ".join(f"{p.axis.text()} along {p.direction}" for p in s.pairs)
    self.emit(scope, s.span, P.Mount, dut=s.dut, fixture=role.role,
              C_b_p=[float(x) for x in C.ravel()], text=f"mount {s.dut} on {role.role}: {text}")


def _orient(self, s: A.Orient, scope) -> None:
    m = self.mounts.get(s.dut)
    if m is None:
        scope.sink.error("E270", f"'{s.dut}' is not mounted: a 'mount {s.dut} on <positioner>' "
                                 "must come first", s.span)
        return
    role, C_b_p = m
    b = self.bindings.get(role)
    dev = self.rig.devices[b[1]]
    targets: list[tuple[np.ndarray, np.ndarray]] = []
    lat = self.rig.site.latitude
    if s.tilt is not None:
        angle = self.ev(scope).expect(s.tilt, scope.env, "angle", "the tilt")
        ref = s.pairs[0]
        ax = K.body_axis(s.tilt_axis.name, s.tilt_axis.negative) if s.tilt_axis else None
        rb = K.body_axis(ref.axis.name, ref.axis.negative)
        if angle is None or ax is None or rb is None or ref.direction != "up":
            scope.sink.error("E271", "write 'orient dut tilt <angle> about <axis> from <axis> up'",
                             s.span)
            return
        # body vector that must point up: the reference axis turned back by the tilt
        targets.append((K.rot(ax, -angle.si) @ rb, np.array([0.0, 0.0, 1.0])))
    else:
        for pair in s.pairs:
            v = K.body_axis(pair.axis.name, pair.axis.negative)
            d = K.direction(pair.direction, lat)
            if v is None or d is None:
                scope.sink.error("E271", f"unknown axis or direction in '{pair.axis.text()} "
                                         f"{pair.direction}'", pair.span)
                return
            targets.append((v, d))
        if len(targets) == 2 and not (K.orthogonal(targets[0][0], targets[1][0])
                                      and K.orthogonal(targets[0][1], targets[1][1])):
            scope.sink.error("E271", "the two axes and the two directions must be orthogonal "
                                     "pairs (conventions §5.4)", s.span)
            return
        if len(targets) > 2:
            scope.sink.error("E271", "name one axis (gravity-only) or two axes (full "
                                     "orientation)", s.span)
            return
    if len(targets) == 1 and targets[0][1][2] not in (1.0, -1.0):
        scope.sink.error("E270", "a single-axis target must say which body axis points up or "
                                 "down (a gravity-only orientation)", s.span)
        return
    angles, _ = self.timing._state(role)
    axes = _chain_axes(dev)
    if len(axes) == 1 and len(targets) == 1:
        b, d = targets[0]
        phi = K.solve_single_axis_up(axes[0], C_b_p, b if d[2] > 0 else -b)
        solution = None if phi is None else [phi]
    else:
        solution = K.solve_orientation(axes, C_b_p, targets, list(angles))
    if solution is None:
        scope.sink.error("E270", f"orientation unreachable on role '{role}' ({dev.axes} axes) "
                                 "with the current mount: remount so that it can be reached",
                         s.span)
        return
    for k, phi in enumerate(solution):
        if abs(phi - angles[k]) > 1e-12 or dev.axes == 1:
            self.emit(scope, s.span, P.MoveAxis, role=role, axis=k, angle=phi, rate=None)


def nominal_kinematics(self, seconds: float) -> dict[str, float]:
    """f^b and mean ω^b of the DUT from the commanded state (used for observability).

    Memoised per elaborator on the commanded state: a method records at few distinct states.
    """
    if not self.mounts:
        return {}
    role, C_b_p = next(iter(self.mounts.values()))
    b = self.bindings.get(role)
    if b is None:
        return {}
    angles, rates = self.timing._state(role)
    moving = any(rates)
    key = (role, id(C_b_p), tuple(angles), tuple(rates), seconds if moving else None)
    cache = self.__dict__.setdefault("_kinematics_cache", {})
    hit = cache.get(key)
    if hit is not None:
        return dict(hit[0])
    dev = self.rig.devices[b[1]]
    site = self.rig.site
    out = _mean_kinematics(_chain_axes(dev), angles, rates, C_b_p, seconds, site.gravity,
                           site.latitude or 0.0)
    cache[key] = (out, C_b_p)  # keep C_b_p alive so that its id stays unique
    return dict(out)


def _mean_kinematics(axes: list[np.ndarray], angles: list[float], rates: list[float],
                     C_b_p: np.ndarray, seconds: float, gravity: float,
                     lat: float) -> dict[str, float]:
    """Mean f^b and ω^b over the window (64 samples when an axis turns)."""
    n = 1 if not any(rates) else 64
    t = seconds * (np.arange(n) + 0.5) / n if n > 1 else np.zeros(1)
    A = np.asarray(angles, dtype=float)[None, :] + np.outer(t, rates)
    f, w = K.mean_kinematics(axes, A, np.asarray(rates, dtype=float), C_b_p, gravity, lat)
    return {"f_x": float(f[0]), "f_y": float(f[1]), "f_z": float(f[2]),
            "omega_x": float(w[0]), "omega_y": float(w[1]), "omega_z": float(w[2])}


def _chain_axes(dev) -> list[np.ndarray]:
    return K.default_chain(dev.axes, dev.axis_vector())

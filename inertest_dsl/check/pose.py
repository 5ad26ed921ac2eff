"""The DUT's pose: mount and orient statements, axis names, nominal kinematics of a record.

The elaborator keeps which positioner carries each DUT (``mounts``) and, through the timing
state, the commanded angles and rates; from these the orient statement solves axis angles and
each record gets the mean specific force and rate the DUT sees (for observability).
"""

from __future__ import annotations

import numpy as np

from .. import ast as A
from .. import catalogue
from .. import kinematics as K
from .. import plan as P


def axis_index(elab, role: str, name: str, s, scope) -> int | None:
    """Index of the named axis (``outer``, ``inner``...) of ``role``; E222 if it has none."""
    n = elab.timing.axes(role)
    names = {1: ["main"], 2: ["outer", "inner"], 3: ["outer", "middle", "inner"]}.get(n, [])
    if name in names:
        return names.index(name)
    scope.sink.error("E222", f"role '{role}' has no axis '{name}' (axes: {', '.join(names)})",
                     s.span)
    return None


def platform_dir(elab, role: str, name: str) -> np.ndarray | None:
    if name == "spindle":
        b = elab.bindings.get(role)
        return np.array(b.device.axis_vector()) if b else None
    if name == "zero_mark":
        return np.array([0.0, 0.0, 1.0])
    return K.direction(name, elab.rig.site.latitude)


def mount(elab, s: A.Mount, scope) -> None:
    role = elab.role_of(scope, s.fixture, s.span)
    if role is None:
        return
    if catalogue.kind(role.kind) is None:  # an unknown role kind: E233 said so
        return
    on_arm = catalogue.family(role.kind) == "centrifuge"
    if catalogue.family(role.kind) != "positioner" and not on_arm:
        scope.sink.error("E221", f"cannot mount on role '{role.role}' ({role.kind}): mount on a "
                                 "positioner or a centrifuge", s.span)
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
        d = np.array(K.ARM_DIRECTIONS[pair.direction]) if on_arm and \
            pair.direction in K.ARM_DIRECTIONS else None if on_arm else \
            platform_dir(elab, role.role, pair.direction)
        if d is None:
            words = (", ".join(K.ARM_DIRECTIONS) if on_arm else
                     "spindle, zero_mark, up, down, north, south, east, west")
            scope.sink.error("E271", f"unknown direction '{pair.direction}' ({words})",
                             pair.span)
            return
        vecs.append((b, d))
    (b1, p1), (b2, p2) = vecs
    if not K.orthogonal(b1, b2) or not K.orthogonal(p1, p2):
        scope.sink.error("E271", "mount axes and directions must be two orthogonal pairs",
                         s.span)
        return
    C = K.triad(b1, b2, p1, p2)
    elab.mounts[s.dut] = (role.role, C)
    text = ", ".join(f"{p.axis.text()} along {p.direction}" for p in s.pairs)
    elab.emit(scope, s.span, P.Mount, dut=s.dut, fixture=role.role,
              C_b_p=[float(x) for x in C.ravel()], text=f"mount {s.dut} on {role.role}: {text}")


def orient(elab, s: A.Orient, scope) -> None:
    m = elab.mounts.get(s.dut)
    if m is None:
        scope.sink.error("E270", f"'{s.dut}' is not mounted: a 'mount {s.dut} on <positioner>' "
                                 "must come first", s.span)
        return
    role, C_b_p = m
    b = elab.bindings.get(role)
    if b is None:  # an unbound role: E230 said so
        return
    dev = b.device
    targets: list[tuple[np.ndarray, np.ndarray]] = []
    lat = elab.rig.site.latitude
    if s.tilt is not None:
        angle = elab.ev(scope).expect(s.tilt, scope.env, "angle", "the tilt")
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
                                     "pairs", s.span)
            return
        if len(targets) > 2:
            scope.sink.error("E271", "name one axis (gravity-only) or two axes (full "
                                     "orientation)", s.span)
            return
    if len(targets) == 1 and targets[0][1][2] not in (1.0, -1.0):
        scope.sink.error("E270", "a single-axis target must say which body axis points up or "
                                 "down (a gravity-only orientation)", s.span)
        return
    angles, _ = elab.timing.state(role)
    axes = chain_axes(dev)
    if len(axes) != len(angles):
        scope.sink.error("E270", f"'orient' cannot solve the pose on role '{role}': its "
                                 f"positioner has {dev.axes} axes and only 1-, 2- and 3-axis "
                                 "positioners have a kinematic chain; set its axes with 'move' "
                                 "steps instead", s.span)
        return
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
            elab.emit(scope, s.span, P.MoveAxis, role=role, axis=k, angle=phi, rate=None)


def nominal_kinematics(elab, seconds: float) -> dict[str, float]:
    """f^b and mean ω^b of the DUT from the commanded state (used for observability).

    Memoised per elaborator on the commanded state: a method records at few distinct states.
    """
    if not elab.mounts:
        return {}
    role, C_b_p = next(iter(elab.mounts.values()))
    b = elab.bindings.get(role)
    if b is None:
        return {}
    if catalogue.family(b.device.kind) == "centrifuge":
        return _arm_kinematics(elab, role, b, C_b_p)
    angles, rates = elab.timing.state(role)
    moving = any(rates)
    key = (role, id(C_b_p), tuple(angles), tuple(rates), seconds if moving else None)
    cache = elab.kinematics_cache
    hit = cache.get(key)
    if hit is not None:
        return dict(hit[0])
    site = elab.rig.site
    out = _mean_kinematics(chain_axes(b.device), angles, rates, C_b_p, seconds, site.gravity,
                           site.latitude or 0.0)
    cache[key] = (out, C_b_p)  # keep C_b_p alive so that its id stays unique
    return dict(out)


def _mean_kinematics(axes: list[np.ndarray], angles: list[float], rates: list[float],
                     C_b_p: np.ndarray, seconds: float, gravity: float,
                     lat: float) -> dict[str, float]:
    """Mean f^b and ω^b over the window (64 samples when an axis turns)."""
    n = 1 if not any(rates) else 64
    # a window or a rate past the float range gives non-finite means, no numpy warnings: the
    # step limits (E259) and the envelope (E204) report the value, observability E280
    with np.errstate(over="ignore", invalid="ignore"):
        t = seconds * (np.arange(n) + 0.5) / n if n > 1 else np.zeros(1)
        A = np.asarray(angles, dtype=float)[None, :] + np.outer(t, rates)
        f, w = K.mean_kinematics(axes, A, np.asarray(rates, dtype=float), C_b_p, gravity, lat)
    return {"f_x": float(f[0]), "f_y": float(f[1]), "f_z": float(f[2]),
            "omega_x": float(w[0]), "omega_y": float(w[1]), "omega_z": float(w[2])}


def _arm_kinematics(elab, role: str, b, C_b_c: np.ndarray) -> dict[str, float]:
    """A DUT on a centrifuge arm at the commanded spin rate: f^c = (-ω²R, 0, g), mean over a
    turn (the Earth rate, rotating with the arm, averages out); the fixture stage at its
    commanded index angle."""
    angles, rates = elab.timing.state(role)
    radius = b.device.envelope.get("radius") or 0.0
    site = elab.rig.site
    f, w, _ = K.centrifuge_pose(rates[0], 0.0, radius, 0.0, C_b_c, site.gravity, 0.0,
                                stage_angle=angles[0])
    return {"f_x": float(f[0]), "f_y": float(f[1]), "f_z": float(f[2]),
            "omega_x": float(w[0]), "omega_y": float(w[1]), "omega_z": float(w[2])}


def chain_axes(dev) -> list[np.ndarray]:
    """Positioner axes at zero, outer first, in the base frame."""
    return K.default_chain(dev.axes, dev.axis_vector())

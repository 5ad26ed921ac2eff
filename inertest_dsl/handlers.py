"""The built-in step handlers: device commands, conditions, records, operator steps.

Each handler is registered for its plan step class through :func:`register_handler`; the
executor dispatches by step class. Capabilities are checked against the device protocols of
:mod:`inertest_dsl.rig` (``isinstance``), with a one-line error naming the role when the bound
device lacks one. The replay functions are what a resumed run does for a finished step: they
track state and never touch the rig. Procedure calls and estimators are in
:mod:`inertest_dsl.calls`.
"""

from __future__ import annotations

import contextlib
from typing import Any

import numpy as np

from . import plan as P
from .calls import watch_reading
from .dispatch import register_handler
from .errors import RigError, RunAborted
from .estimates import Series
from .reduction import STREAM_SAMPLES, StreamReducer, crossing_row, reduce_record
from .rig import (Acquirer, BlockAcquirer, CrossingReader, Exciter, RateAxis, RotaryAxis,
                  SampleBlock, ServoAxis, ThermalChamber, predicate, require)

CROSSING_POLL = 3600.0  # s of rig time between reads of the crossing log


# ------------------------------------------------------------------ positioners
def _track_axis(ex: Any, s: Any) -> None:
    ex.state.axis(s.role, s.axis, s)


@register_handler(P.MoveAxis, replay=_track_axis)
def move(ex: Any, s: P.MoveAxis) -> None:
    require(ex.rig.device(s.role), RotaryAxis, s.role, "move").move_to(s.angle, s.rate,
                                                                        axis=s.axis)
    _track_axis(ex, s)


@register_handler(P.SetRate, replay=_track_axis)
def rate(ex: Any, s: P.SetRate) -> None:
    require(ex.rig.device(s.role), RateAxis, s.role, "rate").set_rate(s.rate, axis=s.axis)
    _track_axis(ex, s)
    if s.hold:
        ex.rig.clock.wait(s.hold)


def _track_stop(ex: Any, s: P.StopAxis) -> None:
    ex.state.stop(s.role, s.axis)


@register_handler(P.StopAxis, replay=_track_stop)
def stop(ex: Any, s: P.StopAxis) -> None:
    dev = require(ex.rig.device(s.role), RateAxis, s.role, "stop")
    dev.stop(s.axis) if s.axis is not None else dev.stop()
    _track_stop(ex, s)


def _track_spin(ex: Any, s: P.Spin) -> None:
    ex.state.set(("spin", s.role), s)


@register_handler(P.Spin, replay=_track_spin)
def spin(ex: Any, s: P.Spin) -> None:
    require(ex.rig.device(s.role), RateAxis, s.role, "spin").set_rate(s.rate)
    _track_spin(ex, s)
    if s.hold:
        ex.rig.clock.wait(s.hold)


def _track_excite(ex: Any, s: P.Excite) -> None:
    if s.kind == "off":
        ex.state.drop(("excite", s.role))
    else:
        ex.state.set(("excite", s.role), s)


@register_handler(P.Excite, replay=_track_excite)
def excite(ex: Any, s: P.Excite) -> None:
    require(ex.rig.device(s.role), Exciter, s.role, "excite").excite(s.kind, dict(s.params))
    _track_excite(ex, s)
    if s.hold:
        ex.rig.clock.wait(s.hold)


# ------------------------------------------------------------------ chamber
def _track_temperature(ex: Any, s: P.SetTemperature) -> None:
    ex.last_setpoint[s.role] = s.setpoint
    ex.state.set(("temperature", s.role), s)
    ex.state.drop(("soak", s.role))  # a soak belongs to the setpoint it reached


@register_handler(P.SetTemperature, replay=_track_temperature)
def temperature(ex: Any, s: P.SetTemperature) -> None:
    require(ex.rig.device(s.role), ThermalChamber, s.role,
            "temperature").set_temperature(s.setpoint, s.ramp)
    _track_temperature(ex, s)


def _track_soak(ex: Any, s: P.SoakUntilStable) -> None:
    ex.state.set(("soak", s.role), s)


@register_handler(P.SoakUntilStable, replay=_track_soak)
def soak(ex: Any, s: P.SoakUntilStable) -> None:
    """Soak predicate on the DUT sensor over a trailing window (docs/execution.md)."""
    dev = require(ex.rig.device(s.role), ThermalChamber, s.role, "soak")
    target = s.target if s.target is not None else ex.last_setpoint.get(s.role)
    clock = ex.rig.clock
    t_start = clock.now()
    dt = max(min(s.window / 20.0, 30.0), 1.0)
    hist_t: list[float] = []
    hist_T: list[float] = []
    tol_air = max(s.tolerance, 1.0)
    while True:
        T_out = dev.out_temperature()
        T_air = dev.air_temperature()
        now = clock.now()
        T = T_out if T_out is not None else T_air
        hist_t.append(now)
        hist_T.append(T)
        while hist_t and hist_t[0] < now - s.window:
            hist_t.pop(0)
            hist_T.pop(0)
        if now - t_start >= s.window and target is not None and len(hist_t) >= 3:
            tt, TT = np.array(hist_t), np.array(hist_T)
            slope = np.polyfit(tt - tt[0], TT, 1)[0] if np.ptp(tt) > 0 else 0.0
            if (abs(T_air - target) <= tol_air and np.all(np.abs(TT - target) <= s.tolerance)
                    and abs(slope) <= 0.05 / 60.0):
                ex.conditions.setdefault("soaks", {})[f"{s.where.line}@{ex.now():.0f}"] = {
                    "target_K": target, "T_dut_K": T, "T_air_K": T_air, "soak_s": now - t_start}
                ex.guard_temperature(s.role, target, max(tol_air, 2 * s.tolerance))
                _track_soak(ex, s)
                return
        if now - t_start > s.timeout:
            raise RunAborted(f"soak timeout: role '{s.role}' not stable within "
                             f"{s.tolerance:g} K of "
                             f"{target - 273.15 if target else float('nan'):.2f} degC "
                             f"after {s.timeout / 3600:.2f} h (DUT at {T - 273.15:.2f} degC)")
        clock.wait(dt)


# ------------------------------------------------------------------ waiting
@register_handler(P.Wait)
def wait(ex: Any, s: P.Wait) -> None:
    ex.rig.clock.wait(s.seconds)


@register_handler(P.WaitUntil)
def wait_until(ex: Any, s: P.WaitUntil) -> None:
    pred = predicate(ex.rig.device(s.role), s.condition, s.role)
    t0 = ex.rig.clock.now()
    while not pred():
        if ex.rig.clock.now() - t0 > s.timeout:
            raise RunAborted(f"wait until {s.role}.{s.condition}: timeout after {s.timeout:g} s")
        ex.rig.clock.wait(min(0.1, s.timeout))


# ------------------------------------------------------------------ operator
@register_handler(P.Prompt)
def prompt(ex: Any, s: P.Prompt) -> None:
    ex.prompted(s.text, s.confirm, ex.operator.answer(s.text, s.confirm))


def _track_mount(ex: Any, s: P.Mount) -> None:
    ex.mount = (s.fixture, np.array(s.C_b_p, dtype=float).reshape(3, 3))
    ex.state.set(("mount",), s)


@register_handler(P.Mount, replay=_track_mount)
def mount(ex: Any, s: P.Mount) -> None:
    ex.prompted(s.text, True, ex.operator.answer(s.text, True))
    C = np.array(s.C_b_p, dtype=float).reshape(3, 3)
    ex.rig.mount(s.fixture, C)
    _track_mount(ex, s)


# ------------------------------------------------------------------ records
def _add_row(ex: Any, s: P.Record, row: dict[str, Any], block: Any = None) -> None:
    if ex.frames and not s.series:
        ex.frames[-1].rows.append(row)
        if "T_dut" in row:
            ex.frames[-1].t_dut.append(row["T_dut"])
    elif ex.frames and block is not None:  # a series record: the samples for a series estimator
        ex.frames[-1].series.append(Series(
            t=np.asarray(block.t, float), channels=dict(block.channels),
            source=f"record step {ex._n} ({s.label})", tags=dict(s.tags),
            context=dict(block.context)))
        if "T_dut" in row:
            ex.frames[-1].t_dut.append(row["T_dut"])


def _replay_record(ex: Any, s: P.Record) -> None:
    _add_row(ex, s, ex.replayed_row(s))


def _branch_share(ex: Any) -> Any:
    """The shared virtual time of the parallel block whose branch is running, or None (on a
    wall-time rig a record keeps the turn for its acquisition: nothing to interleave)."""
    share = getattr(ex, "share", None)
    return share if share is not None and share.kind == "virtual" and share.in_branch() \
        else None


def _blocks(ex: Any, dev: Any, s: P.Record, chans: list[str]):
    """The record's sample blocks; in a branch of a parallel block one equipment block at a
    time, the other branches acting between blocks (the samples are the same, bitwise)."""
    share = _branch_share(ex)
    if share is None:
        yield from dev.acquire_blocks(s.seconds, s.interval, chans)
        return
    share.checkpoint()  # the branches due now act before the window starts
    for block in dev.acquire_blocks(s.seconds, s.interval, chans, 1):
        yield block
        share.checkpoint()


def _acquire(ex: Any, dev: Any, s: P.Record, chans: list[str]) -> SampleBlock:
    if _branch_share(ex) is None or not isinstance(dev, BlockAcquirer):
        return dev.acquire(s.seconds, s.interval, chans)
    parts = list(_blocks(ex, dev, s, chans))
    if len(parts) == 1:
        return parts[0]
    return SampleBlock(np.concatenate([p.t for p in parts]),
                       {k: np.concatenate([p.channels[k] for p in parts]) for k in parts[0].channels},
                       {k: np.concatenate([p.context[k] for p in parts]) for k in parts[0].context})


def _record_streamed(ex: Any, s: P.Record, dev: Any, chans: list[str]) -> None:
    """A long record: averaged block by block and its raw samples written as they come (the
    run folder's raw file of this step), so that memory does not grow with its length."""
    red = StreamReducer(ex.plan, s, ex.mount, dev.samples(s.seconds, s.interval))
    sinks = ex.raw_streams(s.call)
    try:
        for block in _blocks(ex, dev, s, chans):
            if ex.t_offset:
                block = SampleBlock(np.asarray(block.t) + ex.t_offset, block.channels,
                                    block.context)
            red.add(block)
            for sink in sinks:
                sink.append(block)
        row = red.row(ex.now())
    except BaseException:
        for sink in sinks:
            sink.discard()
        raise
    for sink in sinks:
        sink.finish(row)
    _add_row(ex, s, row)
    ex.reading(s, row, None)


@register_handler(P.Record, replay=_replay_record)
def record(ex: Any, s: P.Record) -> None:
    dev = require(ex.rig.device(s.role), Acquirer, s.role, "record")
    chans = list(dev.channels())
    if s.channel:
        chans = [c for c in chans if c == s.channel or c.startswith(s.channel + "_")]
        if not chans:
            raise RigError(f"role '{s.role}' has no channel '{s.channel}'", command="record")
    share = _branch_share(ex)
    with share.recording() if share is not None else contextlib.nullcontext():
        # a series record hands its samples to a series estimator: it is never streamed
        if not s.series and isinstance(dev, BlockAcquirer) \
                and dev.samples(s.seconds, s.interval) > STREAM_SAMPLES:
            _record_streamed(ex, s, dev, chans)
            watch_reading(ex)
            return
        block = _acquire(ex, dev, s, chans)
    if ex.t_offset:  # a resumed run: samples on the run's time line
        block = SampleBlock(np.asarray(block.t) + ex.t_offset, block.channels, block.context)
    row = reduce_record(ex.plan, s, block, ex.mount, ex.now())
    _add_row(ex, s, row, block)
    ex.reading(s, row, block)
    if not s.series:
        watch_reading(ex)


# ------------------------------------------------------------------ servo mode, crossings
def _track_servo(ex: Any, s: P.ServoAxis) -> None:
    ex.state.set(("servo", s.role, s.axis), s)


@register_handler(P.ServoAxis, replay=_track_servo)
def servo(ex: Any, s: P.ServoAxis) -> None:
    dev = require(ex.rig.device(s.role), ServoAxis, s.role, "servo")
    dev.servo_from(ex.rig.device(s.source), axis=s.axis, lock_window=s.lock_window)
    _track_servo(ex, s)


def _replay_crossings(ex: Any, s: P.RecordCrossings) -> None:
    row = ex.replayed_row(s)
    if ex.frames:
        ex.frames[-1].rows.append(row)


@register_handler(P.RecordCrossings, replay=_replay_crossings)
def crossings(ex: Any, s: P.RecordCrossings) -> None:
    """Arm the angle reader, wait for the crossings of ``s.angle``, one row of their times."""
    dev = require(ex.rig.device(s.role), CrossingReader, s.role, "record crossings")
    clock = ex.rig.clock
    need = int(round(s.angle / s.step)) + 1
    dev.crossing_events(s.step, 0.0, axis=s.axis)
    t0 = clock.now()
    events: list = []
    try:
        while len(events) < need:
            if clock.now() - t0 > s.timeout:
                raise RunAborted(f"record crossings of {s.role}: {len(events)} of {need} "
                                 f"crossings after {s.timeout:g} s (timeout)")
            rate = abs(float(s.nominal.get("rate", 0.0)))
            left = (need - len(events)) * s.step / rate if rate > 0 else CROSSING_POLL
            clock.wait(min(CROSSING_POLL, max(left, 60.0),
                           max(s.timeout - (clock.now() - t0), 1.0)))
            events.extend(dev.read_crossings(s.axis))
    finally:
        dev.crossing_events(s.step, 0.0, axis=s.axis, enable=False)
    events = events[:need]
    row = crossing_row(ex, s, events, dev)
    if ex.frames:
        ex.frames[-1].rows.append(row)
    ex.reading(s, row, None)

"""A record window on the FMU rig: the DUT stepped at its sample period, the equipment per block.

Inside a window the instrument FMU runs at its own sample period with the true kinematics of
each sample (vectorised over the block when the positioner turns); the positioner and chamber
FMUs are stepped once per block (zero-order hold). The DUT's samples of a block are one C call
(:mod:`rigs.fmu.blockstep`); while the DUT stands still, whole runs of blocks with their
equipment steps are one C call (:mod:`rigs.fmu.window_native`), bitwise this loop.
The context carries the *measured* angles and rates and the DUT temperature, never the truth.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterator, Sequence

import numpy as np

from inertest_dsl.rig import SampleBlock

from .devices import FmuInstrument

if TYPE_CHECKING:
    from .rig import FmuRig

from .arm import arm_pose_series
from .window_native import native_blocks

BLOCK = 1.0  # s of samples between equipment steps inside a record window


def acquire_window(rig: "FmuRig", inst: FmuInstrument, duration: float,
                   interval: float | None, channels: Sequence[str] | None) -> SampleBlock:
    """Step the DUT at its sample period; equipment once per block (zero-order hold)."""
    return next(iter_window(rig, inst, duration, interval, channels, None))


def window_samples(inst: FmuInstrument, duration: float, interval: float | None) -> int:
    """Samples a record window of ``duration`` s takes."""
    h = interval or 1.0 / inst.fs
    return max(int(round(duration / h)), 1)


def iter_window(rig: "FmuRig", inst: FmuInstrument, duration: float, interval: float | None,
                channels: Sequence[str] | None, chunk: int | None) -> Iterator[SampleBlock]:
    """The window as consecutive sample blocks of about ``chunk`` samples (whole equipment
    blocks; None: one block). The samples are those of one whole window, bitwise: a long
    record then costs memory for one chunk only."""
    h = interval or 1.0 / inst.fs
    n = window_samples(inst, duration, interval)
    names = inst.channels()
    idx = [names.index(c) for c in (channels or names)]
    per_block = max(int(round(BLOCK / h)), 1)
    size = n if chunk is None else max(per_block, (chunk // per_block) * per_block)
    pos = rig.positioners.get(rig.mount_role or "")
    others = [x for x in rig.instruments.values() if x is not inst]
    # a sounding acoustic source: its control microphone, a channel of the record (zero-order
    # hold); none while no source is on, so the rows do not depend on the devices opened
    mics = {f"spl:{k}": e for k, e in rig.exciters.items()
            if hasattr(e, "microphone") and getattr(e, "on", False)}
    done = 0
    while done < n:
        c = min(size, n - done)
        out = np.empty((c, len(names)))
        t = np.empty(c)
        meas_angle: dict[str, np.ndarray] = {}
        meas_rate: dict[str, np.ndarray] = {}
        for pid in rig.positioners:
            for k in range(rig.positioners[pid].n):
                meas_angle[f"angle:{pid}:{k}"] = np.empty(c)
                meas_rate[f"rate:{pid}:{k}"] = np.empty(c)
        for cid in rig.centrifuges:
            meas_angle[f"angle:{cid}:0"] = np.empty(c)
            meas_rate[f"rate:{cid}:0"] = np.empty(c)
        T_meas = np.empty(c)
        spl = {k: np.empty(c) for k in mics}
        i = 0
        while i < c:
            m = min(per_block, c - i)
            k = native_blocks(rig, inst, pos, h, m, (c - i) // m, i, out, t, meas_angle,
                              meas_rate, T_meas)
            if k:
                i += k * m
                continue
            _block(rig, inst, pos, others, h, m, i, out, t, meas_angle, meas_rate, T_meas)
            for k, e in mics.items():
                spl[k][i:i + m] = e.microphone()
            i += m
        done += c
        chans = {names[j]: out[:, j] for j in idx}
        context = {**meas_angle, **meas_rate, "T_dut": T_meas, **spl}
        yield SampleBlock(t=t, channels=chans, context=context)


def _native(inst: FmuInstrument):
    """The instrument's native block stepper (built once per instrument), or None."""
    st = inst.__dict__.get("_native_block", False)
    if st is False:
        from .blockstep import block_stepper

        st = None
        ins, outs = getattr(inst.set_inputs, "names", None), getattr(inst.read, "names", None)
        if ins is not None and outs is not None and tuple(outs) == tuple(inst.channels()):
            st = block_stepper(inst.fmu, tuple(ins), tuple(outs))
        inst.__dict__["_native_block"] = st
    return st


def _block(rig, inst, pos, others, h, m, i, out, t, meas_angle, meas_rate, T_meas) -> None:
    """One equipment block of ``m`` samples into the arrays at ``i``."""
    tt = np.arange(m) * h
    rig._update_dut_inputs()  # exciter inputs (field, supply) of this block
    T = rig._dut_temperature()
    inst.set_temp(T)
    arm = rig.centrifuges.get(rig.mount_role or "") if pos is None else None
    rotating = (pos is not None and pos.moving()) or (arm is not None and arm.true[0] != 0.0)
    if rotating and pos is None:  # on a spinning arm: the Earth rate turns with the arm
        f, w = arm_pose_series(rig, arm, tt + 0.5 * h)
    elif rotating:
        offs = np.outer(tt + h, pos.state[:, 1])
        f, w = rig._pose(offs)
    else:
        f, w = rig._pose()
    fmu_step, read, set_in = inst.fmu.do_step, inst.read, inst.set_inputs
    t0 = rig.t
    native = _native(inst)
    if native is not None:      # the same FMI calls in one C call: bitwise the loop below
        ins = np.hstack([f[:m], w[:m]]) if rotating else np.concatenate([f[0], w[0]])
        native.run(t0, h, m, ins, out[i:i + m])
    elif rotating:
        vals = []
        for j in range(m):
            set_in(*f[j], *w[j])
            fmu_step(t0 + j * h, h)
            vals.append(read())
    else:
        set_in(*f[0], *w[0])
        vals = []
        for j in range(m):
            fmu_step(t0 + j * h, h)
            vals.append(read())
    if native is None:
        out[i:i + m] = vals
    rig.steps += m
    t[i:i + m] = t0 + tt + h
    for pid, p in rig.positioners.items():
        for k in range(p.n):
            meas_angle[f"angle:{pid}:{k}"][i:i + m] = p.state[k, 2] + p.state[k, 3] * (tt + h)
            meas_rate[f"rate:{pid}:{k}"][i:i + m] = p.state[k, 3]
    for cid, a in rig.centrifuges.items():
        meas_angle[f"angle:{cid}:0"][i:i + m] = a.state[2]  # the arm angle is not read back
        meas_rate[f"rate:{cid}:0"][i:i + m] = a.state[4]
    Ts = inst.read_T()[0] if inst.read_T is not None else None
    T_meas[i:i + m] = Ts if Ts is not None else next(
        (c.out_temperature() for c in rig.chambers.values()), T)
    for o in others:
        o.fmu.do_step(t0, m * h)
    rig._step_equipment(m * h)
    rig.t = t0 + m * h

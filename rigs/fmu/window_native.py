"""Record-window blocks natively: the per-block loop of :mod:`rigs.fmu.window` as one C call.

While the DUT stands still (its positioner not turning, no servo axis, crossing reader,
centrifuge or exciter on the rig), one block of :func:`rigs.fmu.window._block` is a fixed
sequence of FMI calls whose only data flow is the zero-order hold: the chamber's true
temperature feeds the instruments, the positioners' and chamber's outputs are read back.
:func:`native_blocks` writes that sequence once as a :class:`~rigs.fmu.blockstep.BlockProgram`
(same calls, same order, same arguments) and runs many blocks per call; the samples' context
(measured angles and rates, DUT temperature, times) is then built from the logged block starts
with the same array arithmetic as the loop, so every array is bitwise the loop's. A block in
which the mount positioner's true state changes ends the call: the caller's loop takes over.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .blockstep import BlockProgram, block_program

if TYPE_CHECKING:
    from .devices import FmuInstrument, FmuPositioner
    from .rig import FmuRig


class _Window:
    """The program of one DUT on one rig (per mount), and where its values sit."""

    def __init__(self, prog: BlockProgram, fw: list[int], pos: dict[str, list[int]],
                 chambers: dict[str, list[int]], T: int, T_free: bool, cols: dict[str, int],
                 ref: np.ndarray | None, ref_regs: list[int]) -> None:
        self.prog, self.fw, self.pos, self.chambers, self.T, self.T_free = \
            prog, fw, pos, chambers, T, T_free
        self.cols, self.ref, self.ref_regs = cols, ref, ref_regs


def _names(fn: Any) -> tuple[str, ...] | None:
    return getattr(fn, "names", None)


def _eligible(rig: "FmuRig", pos: "FmuPositioner | None") -> bool:
    if rig.centrifuges or rig.exciters:
        return False
    if any(p.servos or p.readers for p in rig.positioners.values()):
        return False
    return pos is None or not pos.moving()


def _build(rig: "FmuRig", inst: "FmuInstrument", pos: "FmuPositioner | None") -> _Window | None:
    """The program of one block of ``_block`` (static DUT), or None where it cannot be one."""
    prog = block_program()
    if prog is None:
        return None
    names = [_names(i.set_inputs) for i in rig.instruments.values()] + \
        [_names(i.set_temp) for i in rig.instruments.values()] + [_names(inst.read)]
    if any(n is None for n in names) or tuple(_names(inst.read)) != tuple(inst.channels()):
        return None
    fw = prog.regs([0.0] * 6)
    pregs = {pid: prog.regs([0.0] * 4 * p.n) for pid, p in rig.positioners.items()}
    cregs = {cid: prog.regs([0.0] * 3) for cid in rig.chambers}
    T_free = not cregs
    T = next(iter(cregs.values()))[0] if cregs else prog.regs([0.0])[0]
    cols = {pid: prog.log(r) for pid, r in pregs.items()}    # the state the samples see
    cols["T"] = prog.log([T])
    ok = True
    for o in rig.instruments.values():                        # _update_dut_inputs
        ok &= prog.set(o.fmu, _names(o.set_inputs), fw)
        ok &= prog.set(o.fmu, _names(o.set_temp), [T])
    ok &= prog.set(inst.fmu, _names(inst.set_temp), [T])
    ok &= prog.set(inst.fmu, _names(inst.set_inputs), fw)
    ok &= prog.samples(inst.fmu, _names(inst.read))
    sensor = inst if inst.read_T is not None else \
        next((i for i in rig.instruments.values() if i.read_T is not None), None) \
        if rig.chambers else None
    if sensor is not None:                                    # the DUT temperature read back
        r = prog.regs([0.0])
        ok &= prog.get(sensor.fmu, _names(sensor.read_T), r)
        cols["T_meas"] = prog.log(r)
    else:
        cols["T_meas"] = prog.log([next(iter(cregs.values()))[2] if cregs else T])
    for o in rig.instruments.values():
        if o is not inst:
            ok &= prog.step(o.fmu)
    for pid, p in rig.positioners.items():                    # _step_equipment
        ok &= prog.step(p.fmu) and prog.get(p.fmu, _names(p._read), pregs[pid])
    for cid, c in rig.chambers.items():
        ok &= prog.step(c.fmu) and prog.get(c.fmu, _names(c._read)[:3], cregs[cid])
    ref, ref_regs = None, []
    if pos is not None:     # the pose is the loop's while the true angles and rates stay put
        ref_regs = [pregs[pos.id][4 * k + j] for k in range(pos.n) for j in (0, 1)]
        ref = np.zeros(len(ref_regs))
        ok &= prog.same(ref_regs, ref)
    return _Window(prog, fw, pregs, cregs, T, T_free, cols, ref, ref_regs) if ok else None


def _window(rig: "FmuRig", inst: "FmuInstrument", pos: "FmuPositioner | None") -> _Window | None:
    cache = inst.__dict__.setdefault("_native_windows", {})
    key = (id(rig), rig.mount_role)
    if key not in cache:
        cache[key] = _build(rig, inst, pos)
    return cache[key]


def native_blocks(rig: "FmuRig", inst: "FmuInstrument", pos: "FmuPositioner | None", h: float,
                  m: int, n_blocks: int, i: int, out: np.ndarray, t: np.ndarray,
                  meas_angle: dict[str, np.ndarray], meas_rate: dict[str, np.ndarray],
                  T_meas: np.ndarray) -> int:
    """Up to ``n_blocks`` blocks of ``m`` samples into the arrays at ``i``, natively; the
    blocks done (0: the caller's loop must do the next one)."""
    if n_blocks < 1 or not _eligible(rig, pos):
        return 0
    w = _window(rig, inst, pos)
    if w is None:
        return 0
    f, om = rig._pose()
    regs = w.prog.registers
    regs[w.fw] = np.concatenate([f[0], om[0]])
    for pid, p in rig.positioners.items():
        regs[w.pos[pid]] = p.state.ravel()
    for cid, c in rig.chambers.items():
        regs[w.chambers[cid]] = c.values[:3]
    if w.T_free:
        regs[w.T] = rig._dut_temperature()
    if w.ref is not None:
        w.ref[:] = regs[w.ref_regs]
    rows = out[i:i + n_blocks * m]
    done, t_end, log = w.prog.run(rig.t, h, m, n_blocks, rows)
    if done:
        _context(rig, w, log, h, m, i, t, meas_angle, meas_rate, T_meas)
        rig.steps += done * (m + len(rig.positioners) + len(rig.chambers))
        rig._inputs_key = (id(f), float(log[-1, w.cols["T"]]),
                           tuple(e.version for e in rig.exciters.values()))
    rig.t = t_end
    for p in rig.positioners.values():
        p.refresh()
    for c in rig.chambers.values():
        c.refresh()
    if w.prog.failure is not None:
        fmu, what, function, status = w.prog.failure
        fmu._fail(what, function, status)
    return done


def _context(rig: "FmuRig", w: _Window, log: np.ndarray, h: float, m: int, i: int,
             t: np.ndarray, meas_angle: dict[str, np.ndarray], meas_rate: dict[str, np.ndarray],
             T_meas: np.ndarray) -> None:
    """The samples' times and context from the logged block starts: the loop's arithmetic."""
    k = log.shape[0]
    j = slice(i, i + k * m)
    tt = np.arange(m) * h
    t[j] = ((log[:, :1] + tt) + h).ravel()
    x = tt + h
    for pid, p in rig.positioners.items():
        c = w.cols[pid]
        for a in range(p.n):
            ang, rate = log[:, c + 4 * a + 2], log[:, c + 4 * a + 3]
            if h > 0.0 and not rate.any() and np.isfinite(ang).all():
                # an axis at rest: rate * x is that signed zero for every x > 0, so each
                # block's angles are the one value ang + rate (the loop's sum, bitwise)
                meas_angle[f"angle:{pid}:{a}"][j] = np.repeat(ang + rate, m)
            else:
                meas_angle[f"angle:{pid}:{a}"][j] = (ang[:, None] + rate[:, None] * x).ravel()
            meas_rate[f"rate:{pid}:{a}"][j] = np.repeat(rate, m)
    T_meas[j] = np.repeat(log[:, w.cols["T_meas"]], m)

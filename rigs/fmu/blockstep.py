"""Native block stepping: one C call steps an FMU instance through a whole acquisition block.

:class:`BlockStepper` drives ``rigs/fmu/common/blockstep.c`` with the instance's own
``fmi2SetReal`` / ``fmi2DoStep`` / ``fmi2GetReal``: the same calls, arguments and order as the
per-sample Python loop (set inputs, ``doStep(t0 + j h, h)``, get outputs), so the readings are
bitwise those of the loop. :func:`block_stepper` returns None where it does not apply (a
non-Real variable, no C compiler, ``INERTEST_NATIVE_BLOCK=0``): the caller keeps its loop.
:class:`BlockProgram` goes further: a per-block program of FMI calls on several instances
(``inertest_run_blocks``), many blocks per call (:mod:`rigs.fmu.window_native` writes it).
"""

from __future__ import annotations

import ctypes
import os
from typing import TYPE_CHECKING

import numpy as np

from . import build as _build

if TYPE_CHECKING:
    from .slave import FmuInstance

_LIB: ctypes.CDLL | None | bool = False     # False: not tried yet
_FAILED = {1: ("set", "fmi2SetReal"), 2: ("doStep", "fmi2DoStep"), 3: ("get", "fmi2GetReal")}
_P = ctypes.c_void_p
_D = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")


def _library() -> ctypes.CDLL | None:
    global _LIB
    if _LIB is False:
        try:
            lib = ctypes.CDLL(str(_build.build_stepper()))
            fn = lib.inertest_step_block
            fn.restype = ctypes.c_int
            fn.argtypes = [_P, _P, _P, _P, _P, ctypes.c_size_t, _P, ctypes.c_size_t, _P,
                           ctypes.c_size_t, _P, ctypes.c_double, ctypes.c_double, ctypes.c_size_t,
                           ctypes.POINTER(ctypes.c_size_t), ctypes.POINTER(ctypes.c_int)]
            _LIB = lib
        except (_build.FmuBuildError, OSError):
            _LIB = None
    return _LIB


def enabled() -> bool:
    return os.environ.get("INERTEST_NATIVE_BLOCK", "1") != "0"


class BlockStepper:
    """Set ``inputs``, step and read ``outputs`` of one instance for ``m`` steps natively."""

    def __init__(self, lib: ctypes.CDLL, inst: "FmuInstance", inputs: list[int],
                 outputs: list[int]) -> None:
        self._fn = lib.inertest_step_block
        self.inst = inst
        dll = inst._fmu.dll
        self._c = inst._c
        self._ptrs = [ctypes.cast(getattr(dll, n), _P).value
                      for n in ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal")]
        self._in_vr = (ctypes.c_uint * len(inputs))(*inputs)
        self._out_vr = (ctypes.c_uint * len(outputs))(*outputs)
        self.n_in, self.n_out = len(inputs), len(outputs)
        self._at, self._st = ctypes.c_size_t(0), ctypes.c_int(0)

    def run(self, t0: float, h: float, m: int, inputs: np.ndarray | None,
            out: np.ndarray) -> None:
        """Steps ``t0 + j h`` (j < m) into ``out`` (m x n_out, C-contiguous float64). ``inputs``:
        None, one row (set before the first step) or m rows (row j before step j)."""
        if out.shape != (m, self.n_out) or out.dtype != np.float64 or not out.flags.c_contiguous:
            raise ValueError("BlockStepper.run: out must be a C-contiguous (m, n_out) float64 array")
        if inputs is None:
            rows, ip = 0, None
        else:
            inputs = np.ascontiguousarray(inputs, dtype=np.float64).reshape(-1, self.n_in)
            rows, ip = inputs.shape[0], inputs.ctypes.data
            if rows not in (1, m):
                raise ValueError("BlockStepper.run: inputs must have 1 or m rows")
        if m == 0:
            return
        set_p, step_p, get_p = self._ptrs
        rc = self._fn(self._c, set_p, step_p, get_p, self._in_vr, self.n_in, ip, rows,
                      self._out_vr, self.n_out, out.ctypes.data, t0, h, m,
                      ctypes.byref(self._at), ctypes.byref(self._st))
        done = m
        if rc:
            done = self._at.value + (1 if rc == 3 else 0)     # steps taken before the failure
        if done:
            self.inst.time = t0 + (done - 1) * h + h            # as FmuInstance.do_step sets it
        if rc:
            self.inst._fail(*_FAILED[rc], self._st.value)


def block_stepper(inst: "FmuInstance", inputs: tuple[str, ...],
                  outputs: tuple[str, ...]) -> BlockStepper | None:
    """A native stepper of ``inst`` for these Real inputs and outputs, or None."""
    if not enabled():
        return None
    vars_ = inst._vars
    try:
        ins = [vars_[n] for n in inputs]
        outs = [vars_[n] for n in outputs]
    except KeyError:
        return None
    if any(v[2] != "Real" for v in ins + outs) or any(v[1] not in ("input", "parameter") for v in ins):
        return None
    lib = _library()
    if lib is None:
        return None
    return BlockStepper(lib, inst, [v[0] for v in ins], [v[0] for v in outs])


# ------------------------------------------------------------------ several blocks per call
class _Op(ctypes.Structure):
    _fields_ = [("kind", ctypes.c_int), ("comp", _P), ("fn", _P), ("fn2", _P),
                ("vr", ctypes.POINTER(ctypes.c_uint)), ("n", ctypes.c_size_t),
                ("reg", ctypes.POINTER(ctypes.c_size_t)),
                ("ref", ctypes.POINTER(ctypes.c_double)), ("col", ctypes.c_size_t),
                ("time", ctypes.POINTER(ctypes.c_double))]


_SET, _GET, _STEP, _SAMPLES, _LOG, _SAME = range(6)
_MAX_VARS = 64          # blockstep.c's per-op buffer


def _program_fn(lib: ctypes.CDLL):
    fn = lib.inertest_run_blocks
    if fn.argtypes is None:
        fn.restype = ctypes.c_int
        sz, dbl = ctypes.c_size_t, ctypes.c_double
        psz = ctypes.POINTER(sz)
        fn.argtypes = [_P, sz, _P, dbl, dbl, sz, dbl, sz, _P, sz, _P, sz,
                       ctypes.POINTER(dbl), psz, psz, psz, ctypes.POINTER(ctypes.c_int)]
    return fn


class BlockProgram:
    """Equipment blocks of a record window natively: per block, a program of FMI calls on
    several instances (set inputs from registers, step, get outputs into registers, the DUT's
    samples, log registers) in the order the Python loop makes them, for many blocks per call.

    Build it with :meth:`regs`, :meth:`set`, :meth:`get`, :meth:`step`, :meth:`samples`,
    :meth:`log` and :meth:`same`; then :meth:`run` as often as needed (registers keep their
    values between runs; the caller refreshes what Python changed in between).
    """

    def __init__(self, lib: ctypes.CDLL) -> None:
        self._fn = _program_fn(lib)
        self._ops: list[tuple] = []
        self._init: list[float] = []
        self.n_log = 1                  # column 0: the block's start time
        self.n_out = 0
        self.instances: list["FmuInstance"] = []     # per op that steps, in op order
        self._built = False

    # -- building
    def regs(self, values) -> list[int]:
        """New registers holding ``values``; their indices."""
        k = len(self._init)
        self._init.extend(float(v) for v in values)
        return list(range(k, len(self._init)))

    def _vrs(self, inst: "FmuInstance", names) -> list[int] | None:
        vrs = []
        for n in names:
            v = inst._vars.get(n)
            if v is None or v[2] != "Real":
                return None
            vrs.append(v[0])
        return vrs

    def _add(self, kind: int, inst: "FmuInstance | None", fn: str | None, names=(),
             reg=(), **kw) -> bool:
        vrs = [] if inst is None else self._vrs(inst, names)
        if vrs is None or len(vrs) > _MAX_VARS or len(reg) > _MAX_VARS:
            return False
        self._ops.append((kind, inst, fn, vrs, list(reg), kw))
        return True

    def set(self, inst: "FmuInstance", names, reg) -> bool:
        """fmi2SetReal of ``names`` from registers ``reg`` (False: not all Real inputs)."""
        if any(inst._vars.get(n, (0, ""))[1] not in ("input", "parameter") for n in names):
            return False
        return self._add(_SET, inst, "fmi2SetReal", names, reg)

    def get(self, inst: "FmuInstance", names, reg) -> bool:
        """fmi2GetReal of ``names`` into registers ``reg``."""
        return self._add(_GET, inst, "fmi2GetReal", names, reg)

    def step(self, inst: "FmuInstance") -> bool:
        """fmi2DoStep(t, H): one step over the block."""
        return self._add(_STEP, inst, "fmi2DoStep")

    def samples(self, inst: "FmuInstance", names) -> bool:
        """The block's samples: m x (doStep(t + j h, h), get ``names`` into the output row)."""
        if self.n_out:
            return False
        self.n_out = len(names)
        return self._add(_SAMPLES, inst, "fmi2DoStep", names)

    def log(self, reg) -> int:
        """Log registers ``reg`` per block (at this point of the block); their first column."""
        col = self.n_log
        self._add(_LOG, None, None, (), reg, col=col)
        self.n_log += len(reg)
        return col

    def same(self, reg, ref: np.ndarray) -> bool:
        """Stop after the block in which registers ``reg`` stop equalling ``ref`` (bitwise;
        a float64 array the caller may refill between runs)."""
        if ref.dtype != np.float64 or not ref.flags.c_contiguous or ref.size != len(reg):
            raise ValueError("BlockProgram.same: ref must be a C-contiguous float64 array")
        return self._add(_SAME, None, None, (), reg, ref=ref)

    @property
    def registers(self) -> np.ndarray:
        """The registers (built on first use; refill them before a run as needed)."""
        if not self._built:
            self._build()
        return self._registers

    def _build(self) -> None:
        ops = (_Op * len(self._ops))()
        keep: list = []
        self._times: list[tuple["FmuInstance", int]] = []
        self._op_inst: list["FmuInstance | None"] = []
        self._time = np.zeros(len(self._ops))
        for k, (kind, inst, fn, vrs, reg, kw) in enumerate(self._ops):
            op = ops[k]
            op.kind = kind
            op.n = len(vrs) if inst is not None else len(reg)
            if inst is not None:
                op.comp = inst._c
                op.fn = ctypes.cast(getattr(inst._fmu.dll, fn), _P).value
                if kind == _SAMPLES:
                    op.fn2 = ctypes.cast(inst._fmu.dll.fmi2GetReal, _P).value
                vr = (ctypes.c_uint * max(len(vrs), 1))(*vrs)
                op.vr = vr
                keep.append(vr)
            if reg:
                ra = (ctypes.c_size_t * len(reg))(*reg)
                op.reg = ra
                keep.append(ra)
            if "ref" in kw:
                keep.append(kw["ref"])
                op.ref = kw["ref"].ctypes.data_as(ctypes.POINTER(ctypes.c_double))
            op.col = kw.get("col", 0)
            op.time = ctypes.cast(self._time.ctypes.data + 8 * k, ctypes.POINTER(ctypes.c_double))
            self._op_inst.append(inst)
            if kind in (_STEP, _SAMPLES):
                self._times.append((inst, k))
        self._c_ops, self._keep = ops, keep
        self._registers = np.array(self._init, dtype=np.float64)
        self._built = True

    def stepped(self, starts: np.ndarray, h: float, m: int):
        """(instance, t, step, steps) of every doStep the blocks starting at ``starts`` made
        (what a replay of the same steps needs, bench/dry_run.py)."""
        H = m * h
        for t in starts.tolist():
            for kind, inst, *_ in self._ops:
                if kind == _STEP:
                    yield inst, t, H, 1
                elif kind == _SAMPLES:
                    yield inst, t, h, m

    # -- running
    def run(self, t0: float, h: float, m: int, n_blocks: int,
            out: np.ndarray) -> tuple[int, float, np.ndarray]:
        """Up to ``n_blocks`` blocks of ``m`` samples of period ``h`` from ``t0``; the samples
        into ``out`` (n_blocks * m x n_out, C-contiguous float64). Returns the blocks done (fewer
        when a ``same`` test stopped the call), the time after them and their log rows."""
        if not self._built:
            self._build()
        if out.shape != (n_blocks * m, self.n_out) or out.dtype != np.float64 \
                or not out.flags.c_contiguous:
            raise ValueError("BlockProgram.run: out must be a C-contiguous "
                             "(n_blocks * m, n_out) float64 array")
        log = np.empty((n_blocks, self.n_log))
        t_end, done, at_op, at_step = (ctypes.c_double(), ctypes.c_size_t(), ctypes.c_size_t(),
                                       ctypes.c_size_t())
        status = ctypes.c_int(0)
        self._time[:] = np.nan
        rc = self._fn(ctypes.addressof(self._c_ops), len(self._ops), self._registers.ctypes.data,
                      t0, h, m, m * h, n_blocks, out.ctypes.data, self.n_out, log.ctypes.data,
                      self.n_log, ctypes.byref(t_end), ctypes.byref(done), ctypes.byref(at_op),
                      ctypes.byref(at_step), ctypes.byref(status))
        for inst, k in self._times:     # as FmuInstance.do_step keeps it
            if not np.isnan(self._time[k]):
                inst.time = float(self._time[k])
        self.failure = None
        if rc:
            inst = self._op_inst[at_op.value]
            self.failure = (inst, *_FAILED.get(rc, ("run", "inertest_run_blocks")),
                            status.value)
        return done.value, t_end.value, log[:done.value]


def block_program() -> BlockProgram | None:
    """An empty :class:`BlockProgram`, or None (no C compiler, ``INERTEST_NATIVE_BLOCK=0``)."""
    if not enabled():
        return None
    lib = _library()
    return None if lib is None else BlockProgram(lib)

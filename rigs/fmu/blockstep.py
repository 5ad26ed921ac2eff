"""Native block stepping: one C call steps an FMU instance through a whole acquisition block.

:class:`BlockStepper` drives ``rigs/fmu/common/blockstep.c`` with the instance's own
``fmi2SetReal`` / ``fmi2DoStep`` / ``fmi2GetReal``: the same calls, arguments and order as the
per-sample Python loop (set inputs, ``doStep(t0 + j h, h)``, get outputs), so the readings are
bitwise those of the loop. :func:`block_stepper` returns None where it does not apply (a
non-Real variable, no C compiler, ``INERTEST_NATIVE_BLOCK=0``): the caller keeps its loop.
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

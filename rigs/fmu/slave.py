"""Thin, low-overhead wrapper around fmpy's ``FMU2Slave`` for the inertest FMUs.

``FmuInstance`` instantiates and initializes one co-simulation instance, caches value references
by name, and calls the FMI functions through pre-built ctypes arrays, so the per-step cost is one
C call per operation. FMI failures become :class:`inertest_dsl.errors.RigError` with
``rig="fmu"``, the inertest-level ``command``, the FMI ``function`` and its ``status``; the
message carries the FMU's last logged error.

``model_variables(model)`` lists a model's variables without building it, for validating the keys
of a truth TOML (:func:`check_names` raises a one-line :class:`ConfigError`).
"""

from __future__ import annotations

import ctypes
import difflib
import tempfile
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from inertest_dsl.errors import ConfigError, RigError

from . import build as _build
from .description import read_description

_STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")
_CTYPE = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
_FN_SET = {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean"}
_FN_GET = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean"}

Value = float | int | bool
_FMI_FUNCTIONS = ("fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2GetReal",
                  "fmi2GetInteger", "fmi2GetBoolean", "fmi2DoStep", "fmi2SetupExperiment",
                  "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                  "fmi2Reset", "fmi2FreeInstance")
VarInfo = tuple[str, str, Value | None]  # (causality, type, start)


# ---- model descriptions ------------------------------------------------------------------------

def _description_path(model: str | Path) -> Path:
    p = Path(model)
    if p.suffix == ".fmu" and p.is_file():
        return p
    if p.is_dir() and (p / "modelDescription.xml").is_file():
        return p / "modelDescription.xml"
    if p.name == "modelDescription.xml" and p.is_file():
        return p
    src = _build.SRC_ROOT / p.name / "modelDescription.xml"
    if src.is_file():
        return src
    known = ", ".join(_build.available_models())
    raise ConfigError(f"unknown FMU model {str(model)!r} (known: {known})")


def _variables(model: str | Path) -> dict[str, tuple[int, str, str, Value | None]]:
    d = read_description(_description_path(model))
    return {n: (v.vr, v.causality, v.type, v.start) for n, v in d.variables.items()}


def model_variables(model: str | Path) -> dict[str, VarInfo]:
    """``{name: (causality, type, start)}`` of a model (name, source dir, unpacked dir or .fmu)."""
    return {n: (c, t, s) for n, (_, c, t, s) in _variables(model).items()}


def _label(model: str | Path) -> str:
    """The modelName of a model description."""
    p = _description_path(model)
    return p.stem if p.suffix == ".fmu" else read_description(p).model_name or p.parent.name


def check_names(model: str | Path, names: Iterable[str], source: str = "start values",
                settable_only: bool = True) -> None:
    """Raise a one-line ``ConfigError`` for the first name that is not a (settable) variable."""
    variables = _variables(model)
    label = _label(model)
    for name in names:
        info = variables.get(name)
        if info is None:
            close = difflib.get_close_matches(name, variables, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(f"{source}: {name!r} is not a variable of FMU model "
                              f"{label!r}{hint}")
        if settable_only and info[1] not in ("parameter", "input"):
            raise ConfigError(f"{source}: {name!r} of FMU model {label!r} is an "
                              f"{info[1]} and cannot be set")


def _coerce(name: str, typ: str, value: Any) -> Value:
    if typ == "Real":
        return float(value)
    if typ == "Boolean":
        if isinstance(value, (bool, int)) and value in (0, 1):
            return bool(value)
        raise ConfigError(f"{name!r} is Boolean; got {value!r}")
    if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
        raise ConfigError(f"{name!r} is Integer; got {value!r}")
    try:
        return int(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name!r} is Integer; got {value!r}") from None


def _resolve_unpacked(model: str | Path, build_dir: Path | None) -> Path:
    p = Path(model)
    if p.suffix == ".fmu" and p.is_file():
        from fmpy import extract

        return Path(extract(str(p), tempfile.mkdtemp(prefix=f"inertest-{p.stem}-")))
    if p.is_dir() and (p / "modelDescription.xml").is_file() and (p / "binaries").is_dir():
        return p
    name = p.name
    if name not in _build.available_models():
        known = ", ".join(_build.available_models())
        raise ConfigError(f"unknown FMU model {str(model)!r} (known: {known})")
    try:
        return _build.unpacked_dir(name, build_dir)
    except _build.FmuBuildError as e:
        raise RigError(f"building FMU {name!r} failed: {e}", rig="fmu", command="build",
                       function="gcc", status="error") from e


# ---- the instance ------------------------------------------------------------------------------

class _Batch:
    """Pre-built ctypes arrays for a fixed list of variables of one type."""

    __slots__ = ("fn", "fname", "vrs", "vals", "n", "typ", "names")

    def __init__(self, fn: Any, fname: str, typ: str, names: list[str], vrs: list[int]) -> None:
        self.fn, self.fname, self.typ, self.names = fn, fname, typ, names
        self.n = len(vrs)
        self.vrs = (ctypes.c_uint * self.n)(*vrs)
        self.vals = (_CTYPE[typ] * self.n)()


class FmuInstance:
    """One initialized co-simulation instance of an inertest FMU.

    Parameters
    ----------
    model : model name (``"positioner"``), its source dir, an unpacked FMU dir, or a ``.fmu`` path.
    start_values : parameter and input values applied in initialization mode.
    instance_name : FMI instance name (default: the model identifier).
    start_time : value passed to ``fmi2SetupExperiment``.
    build_dir : FMU cache directory (default ``$INERTEST_FMU_DIR`` or ``rigs/fmu/_build``).
    """

    def __init__(self, model: str | Path, start_values: Mapping[str, Value] | None = None,
                 instance_name: str | None = None, *, start_time: float = 0.0,
                 build_dir: Path | None = None) -> None:
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                               fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE)
        from fmpy.fmi1 import calloc, free

        self._dir = _resolve_unpacked(model, build_dir)
        # an extracted .fmu lives in a private temporary directory, removed at terminate()
        self._tmp = self._dir if Path(model).suffix == ".fmu" else None
        self._vars = _variables(self._dir)
        desc = read_description(self._dir / "modelDescription.xml")
        self.model = desc.model_identifier
        self.name = instance_name or self.model
        self._start_time = float(start_time)
        self._start_values = dict(start_values or {})
        check_names(self._dir, self._start_values, source=f"{self.name} start values")
        self.time = self._start_time
        self._messages: deque[str] = deque(maxlen=20)

        def _log(env, inst, status, category, message):  # noqa: ANN001 - ctypes callback
            text = (message.decode("utf-8", "replace") if isinstance(message, bytes)
                    else str(message))
            self._messages.append(text)

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))
        except Exception:  # pragma: no cover - proxy is optional
            pass
        self._callbacks = cb  # keep alive

        try:
            self._fmu = FMU2Slave(guid=desc.guid, unzipDirectory=str(self._dir),
                                  modelIdentifier=self.model, instanceName=self.name)
            self._fmu.instantiate(callbacks=cb)
        except Exception as e:
            raise RigError(f"{self.name}: cannot instantiate FMU {self.model!r}: {e}", rig="fmu",
                           command="instantiate", function="fmi2Instantiate",
                           status="error") from e
        # the shared library's FMI functions, as fmpy typed them at load (one C call per use)
        f = {name: getattr(self._fmu.dll, name) for name in _FMI_FUNCTIONS}
        self._c = self._fmu.component
        self._fn = f
        self._do_step = f["fmi2DoStep"]
        self._get_cache: dict[tuple[str, ...], Callable[[], list[Value]]] = {}
        self._set_cache: dict[tuple[str, ...], Callable[..., None]] = {}
        self._alive = True
        self._initialize(self._start_values)

    # -- errors

    def _fail(self, command: str, function: str, status: int) -> None:
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        last = self._messages[-1] if self._messages else "no message"
        raise RigError(f"{self.name} ({self.model}): {function} returned {label}: {last}",
                       rig="fmu", command=command, function=function, status=label)

    def _check(self, status: int, command: str, function: str) -> None:
        if status > 1:
            self._fail(command, function, status)

    # -- lifecycle

    def _initialize(self, values: Mapping[str, Value]) -> None:
        fn = self._fn
        self._check(fn["fmi2SetupExperiment"](self._c, 0, 0.0, self._start_time, 0, 0.0),
                    "initialize", "fmi2SetupExperiment")
        self._check(fn["fmi2EnterInitializationMode"](self._c), "initialize",
                    "fmi2EnterInitializationMode")
        if values:
            self._set_values(values, "initialize")
        self._check(fn["fmi2ExitInitializationMode"](self._c), "initialize",
                    "fmi2ExitInitializationMode")
        self.time = self._start_time

    def reset(self, start_values: Mapping[str, Value] | None = None) -> None:
        """Back to the initial state (fmi2Reset) and re-initialize with the start values
        (those given here update the constructor's)."""
        if start_values:
            check_names(self._dir, start_values, source=f"{self.name} start values")
            self._start_values.update(start_values)
        self._check(self._fn["fmi2Reset"](self._c), "reset", "fmi2Reset")
        self._initialize(self._start_values)

    def terminate(self) -> None:
        """fmi2Terminate and free the instance (idempotent)."""
        if not self._alive:
            return
        self._alive = False
        try:
            self._check(self._fn["fmi2Terminate"](self._c), "terminate", "fmi2Terminate")
        finally:
            self._fn["fmi2FreeInstance"](self._c)
            self._fmu.freeLibrary()
            if self._tmp is not None:
                import shutil

                shutil.rmtree(self._tmp, ignore_errors=True)

    close = terminate

    def __enter__(self) -> FmuInstance:
        return self

    def __exit__(self, *exc: object) -> None:
        self.terminate()

    # -- stepping

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep from t to t + h."""
        st = self._do_step(self._c, t, h, 1)
        if st > 1:
            self._fail("doStep", "fmi2DoStep", st)
        self.time = t + h

    def step(self, h: float) -> None:
        """Advance by h from the current time."""
        self.do_step(self.time, h)

    # -- variables

    def variables(self) -> dict[str, VarInfo]:
        return {n: (c, t, s) for n, (_, c, t, s) in self._vars.items()}

    def _lookup(self, names: Iterable[str], settable: bool) -> list[tuple[str, int, str]]:
        out = []
        for n in names:
            info = self._vars.get(n)
            if info is None:
                check_names(self._dir, [n], source=self.name)  # raises with a hint
            if settable and info[1] not in ("parameter", "input"):
                raise ConfigError(f"{self.name}: {n!r} is an {info[1]} and cannot be set")
            out.append((n, info[0], info[2]))
        return out

    def _batches(self, names: tuple[str, ...],
                 settable: bool) -> tuple[list[_Batch], list[tuple[int, int]]]:
        """Per-type batches plus, for each name, (batch index, position)."""
        by_type: dict[str, tuple[list[str], list[int]]] = {}
        where: list[tuple[str, int]] = []
        for n, vr, typ in self._lookup(names, settable):
            ns, vrs = by_type.setdefault(typ, ([], []))
            where.append((typ, len(ns)))
            ns.append(n)
            vrs.append(vr)
        fns = _FN_SET if settable else _FN_GET
        types = list(by_type)
        batches = [_Batch(self._fn[fns[t]], fns[t], t, *by_type[t]) for t in types]
        return batches, [(types.index(t), i) for t, i in where]

    def getter(self, *names: str) -> Callable[[], list[Value]]:
        """A fast callable returning the current values of ``names`` (one C call per type)."""
        key = tuple(names)
        g = self._get_cache.get(key)
        if g is not None:
            return g
        batches, where = self._batches(key, settable=False)
        c = self._c
        if len(batches) == 1 and batches[0].typ == "Real":
            b = batches[0]
            fn, vrs, vals, n = b.fn, b.vrs, b.vals, b.n

            def g() -> list[Value]:
                st = fn(c, vrs, n, vals)
                if st > 1:
                    self._fail("get", "fmi2GetReal", st)
                return vals[:]
        else:
            def g() -> list[Value]:
                for b in batches:
                    st = b.fn(c, b.vrs, b.n, b.vals)
                    if st > 1:
                        self._fail("get", b.fname, st)
                return [bool(batches[i].vals[j]) if batches[i].typ == "Boolean"
                        else batches[i].vals[j] for i, j in where]
        g.names = key  # type: ignore[attr-defined]  # what it reads (the native block stepper)
        self._get_cache[key] = g
        return g

    def get(self, *names: str) -> list[Value]:
        """Current values of ``names`` (Reals as float, Integers as int, Booleans as bool)."""
        g = self._get_cache.get(names)
        return (g or self.getter(*names))()

    def setter(self, *names: str) -> Callable[..., None]:
        """A fast callable ``f(*values)`` setting ``names`` (inputs, or parameters before init)."""
        key = tuple(names)
        s = self._set_cache.get(key)
        if s is not None:
            return s
        batches, where = self._batches(key, settable=True)
        c = self._c
        if len(batches) == 1 and batches[0].typ == "Real":
            b = batches[0]
            fn, vrs, vals, n = b.fn, b.vrs, b.vals, b.n

            def s(*values: Value) -> None:
                vals[:] = values
                st = fn(c, vrs, n, vals)
                if st > 1:
                    self._fail("set", "fmi2SetReal", st)
        else:
            def s(*values: Value) -> None:
                for (i, j), v, name in zip(where, values, key):
                    b = batches[i]
                    b.vals[j] = _coerce(name, b.typ, v)
                for b in batches:
                    st = b.fn(c, b.vrs, b.n, b.vals)
                    if st > 1:
                        self._fail("set", b.fname, st)
        s.names = key  # type: ignore[attr-defined]
        self._set_cache[key] = s
        return s

    def set(self, **values: Value) -> None:
        """Set inputs (any time) or parameters (before initialization ends)."""
        self._set_values(values, "set")

    def _set_values(self, values: Mapping[str, Value], command: str) -> None:
        key = tuple(values)
        s = self._set_cache.get(key) or self.setter(*key)
        try:
            s(*values.values())
        except TypeError as e:  # a non-number for a Real
            raise ConfigError(f"{self.name}: bad value in {dict(values)!r}: {e}") from None
        except RigError as e:
            e.command = command
            raise


__all__ = ["FmuInstance", "model_variables", "check_names"]

"""Static values of the checker and expression evaluation with dimension checks (E20x)."""

from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import Any

from .. import ast as A
from ..catalogue import PARAM_TYPES
from ..source import DiagnosticSink, Span
from ..units import UnitError, dims_of_dimension, regroup_hint, temperature_difference, \
    unit_info

DIMENSION_TYPES = ("time", "angle", "angular_rate", "angular_acceleration", "acceleration",
                   "velocity", "length", "temperature", "temperature_rate", "frequency",
                   "voltage", "current", "magnetic_field", "pressure", "force", "mass", "power",
                   "sweep_rate", "level", "sound_level", "humidity", "torquer_scale")
ROLE_TYPES = set(PARAM_TYPES)  # procedure parameter types that take a rig role
SCALAR_TYPES = {"int", "number", "ratio", "string", "bool", "quantity", "results", "estimate",
                "dimensionless", "temperature_difference"}
ALL_TYPES = set(DIMENSION_TYPES) | ROLE_TYPES | SCALAR_TYPES | {"list"}


@dataclass(frozen=True)
class Q:
    """A quantity: SI value, comparable dimensionality, dimension name, unit as written."""

    si: float
    dims: tuple
    dim: str
    unit: str = ""
    is_int: bool = False

    def show(self) -> str:
        if self.unit:
            info = unit_info(self.unit)
            v = (self.si - info.offset) / info.factor
            return f"{v:g} {self.unit}"
        return f"{self.si:g}"


@dataclass(frozen=True)
class RoleRef:
    """A rig role of the method, as seen inside a procedure (``head``)."""

    role: str
    kind: str


@dataclass(frozen=True)
class ResultRef:
    """A name bound to estimator results: ``cal`` (indexed) or ``tc``."""

    name: str
    outputs: dict = field(default_factory=dict, hash=False, compare=False)
    indexed: bool = False


@dataclass(frozen=True)
class Runtime:
    """A value only known when the method runs (an estimate field)."""

    what: str


Value = Any  # Q | str | bool | list | RoleRef | ResultRef | Runtime | None (after an error)


def dimensionless(v: float, is_int: bool = False) -> Q:
    return Q(float(v), (), "dimensionless", "", is_int)


def type_name(v: Value) -> str:
    if isinstance(v, Q):
        return "integer" if v.is_int and not v.dims else (v.dim if v.dims else "number")
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "list"
    if isinstance(v, RoleRef):
        return f"role '{v.role}' ({v.kind})"
    if isinstance(v, ResultRef):
        return "results"
    return "run-time value"


_DIM_WORD = {"dimensionless": "plain number"}


def dim_word(d: str) -> str:
    return _DIM_WORD.get(d, d.replace("_", " ") if "[" not in d else d)


def a_dim(d: str) -> str:
    """``a time``, ``an angular rate``."""
    w = dim_word(d)
    return ("an " if w[:1] in "aeiou" else "a ") + w


def _mul_dims(a: tuple, b: tuple, sign: int) -> tuple:
    out = dict(a)
    for k, v in b:
        out[k] = out.get(k, 0.0) + sign * v
    return tuple(sorted((k, v) for k, v in out.items() if abs(v) > 1e-12))


def _name_of(dims: tuple) -> str:
    for name in DIMENSION_TYPES:
        if dims_of_dimension(name) == dims:
            return name
    return "dimensionless" if not dims else str(dict(dims))


class Evaluator:
    """Evaluates static expressions in an environment; errors go to the sink, result ``None``."""

    def __init__(self, sink: DiagnosticSink) -> None:
        self.sink = sink

    def quantity(self, node: A.Quantity) -> Q | None:
        try:
            info = unit_info(node.unit)
        except UnitError:
            self.sink.error("E203", f"unknown unit '{node.unit}'", node.span)
            return None
        return Q(node.value * info.factor + info.offset, info.dims, info.dimension, node.unit)

    def eval(self, node: A.Expr, env: dict[str, Value]) -> Value:
        if isinstance(node, A.Quantity):
            return self.quantity(node)
        if isinstance(node, A.Number):
            return dimensionless(node.value, node.is_int)
        if isinstance(node, A.String):
            return node.value
        if isinstance(node, A.Bool):
            return node.value
        if isinstance(node, A.Var):
            if node.name not in env:
                close = _similar(node.name, env)
                hint = f"; did you mean '{close}'?" if close else ""
                self.sink.error("E200", f"unknown name '{node.name}'{hint}", node.span)
                return None
            return env[node.name]
        if isinstance(node, A.ListExpr):
            items = [self.eval(x, env) for x in node.items]
            return items if all(i is not None for i in items) else None
        if isinstance(node, A.Unary):
            v = self.eval(node.operand, env)
            if v is None:
                return None
            if node.op == "not":
                return (not v) if isinstance(v, bool) else self._bad(node, "not", v)
            if isinstance(v, Q):
                info_off = unit_info(v.unit).offset if v.unit else 0.0
                if info_off:  # -40 degC: negate the Celsius value, not the kelvin value
                    return Q(2 * info_off - v.si, v.dims, v.dim, v.unit)
                return Q(-v.si, v.dims, v.dim, v.unit, v.is_int)
            return self._bad(node, "-", v)
        if isinstance(node, A.BinOp):
            return self._finite(node, self._binop(node, env))
        if isinstance(node, A.Index):
            base = self.eval(node.base, env)
            idx = self.eval(node.index, env)
            if base is None or idx is None:
                return None
            if isinstance(base, list):
                if not (isinstance(idx, Q) and idx.is_int and not idx.dims):
                    self.sink.error("E201", f"a list index must be an integer, got {type_name(idx)}",
                                    node.index.span)
                    return None
                i = int(idx.si)
                if not -len(base) <= i < len(base):
                    self.sink.error("E252", f"index {i} is out of range for a list of {len(base)}",
                                    node.index.span)
                    return None
                return base[i]
            if isinstance(base, ResultRef):
                return Runtime(f"{base.name}[...]")
            self.sink.error("E201", f"cannot index a {type_name(base)}", node.span)
            return None
        if isinstance(node, A.Attr):
            base = self.eval(node.base, env)
            if base is None:
                return None
            if isinstance(base, (ResultRef, Runtime)):
                return Runtime(node.name)
            self.sink.error("E200", f"{type_name(base)} has no field '{node.name}'", node.span)
            return None
        if isinstance(node, A.Call):
            self.sink.error("E210", f"'{node.callee}(...)' can only stand on its own or on the "
                                    "right of an assignment", node.span)
            return None
        raise AssertionError(node)

    def _finite(self, node: A.Node, v: Value) -> Value:
        """E259: arithmetic that overflows (or loses its value) is an error, not inf/nan."""
        if isinstance(v, Q) and not math.isfinite(v.si):
            self.sink.error("E259", "the value overflows (it is too large for a number)", node.span)
            return None
        return v

    def _bad(self, node: A.Node, op: str, *vals: Value) -> None:
        kinds = " and ".join(type_name(v) for v in vals)
        self.sink.error("E201", f"operator '{op}' does not apply to {kinds}", node.span)
        return None

    def _binop(self, node: A.BinOp, env: dict[str, Value]) -> Value:
        a = self.eval(node.left, env)
        b = self.eval(node.right, env)
        if a is None or b is None:
            return None
        op = node.op
        if op in ("and", "or"):
            if isinstance(a, bool) and isinstance(b, bool):
                return (a and b) if op == "and" else (a or b)
            return self._bad(node, op, a, b)
        if not (isinstance(a, Q) and isinstance(b, Q)):
            if op in ("==", "!=") and type(a) is type(b):
                return (a == b) if op == "==" else (a != b)
            return self._bad(node, op, a, b)
        if op in ("+", "-", "<", ">", "<=", ">=", "==", "!="):
            if a.dims != b.dims:
                self.sink.error("E201", f"cannot combine {a_dim(a.dim)} ({a.show()}) with "
                                        f"{a_dim(b.dim)} ({b.show()}) by '{op}'", node.span)
                return None
            if op == "+":
                return Q(a.si + b.si, a.dims, a.dim, a.unit or b.unit, a.is_int and b.is_int)
            if op == "-":
                return Q(a.si - b.si, a.dims, a.dim, a.unit or b.unit, a.is_int and b.is_int)
            return {"<": a.si < b.si, ">": a.si > b.si, "<=": a.si <= b.si, ">=": a.si >= b.si,
                    "==": a.si == b.si, "!=": a.si != b.si}[op]
        if op == "*":
            dims = _mul_dims(a.dims, b.dims, 1)
            return Q(a.si * b.si, dims, _name_of(dims), "", a.is_int and b.is_int)
        if op == "/":
            if b.si == 0:
                self.sink.error("E253", "division by zero", node.right.span)
                return None
            dims = _mul_dims(a.dims, b.dims, -1)
            return Q(a.si / b.si, dims, _name_of(dims), "")
        raise AssertionError(op)

    def expect(self, node: A.Expr, env: dict[str, Value], type_: str, what: str) -> Value:
        """Evaluate and require a type (dimension name, ``int``, ``string``...)."""
        v = self.eval(node, env)
        if v is None:
            return None
        return self.conform(v, type_, node.span, what)

    def conform(self, v: Value, type_: str, span: Span, what: str, elem: str | None = None) -> Value:
        if type_ == "list":
            if not isinstance(v, list):
                self.sink.error("E201", f"{what} must be a list, got {type_name(v)}", span)
                return None
            if elem:
                out = [self.conform(x, elem, span, f"each element of {what}") for x in v]
                return out if all(x is not None for x in out) else None
            return v
        if type_ == "temperature_difference":  # 0.5 K or 0.5 degC: a difference either way
            if isinstance(v, Q) and v.dims == dims_of_dimension("temperature"):
                return Q(temperature_difference(v.si, v.unit), v.dims, "temperature", "K") \
                    if v.unit.strip() == "degC" else v
            what_got = type_name(v) if not isinstance(v, Q) else a_dim(v.dim)
            self.sink.error("E201", f"{what} must be a temperature difference, got {what_got}",
                            span)
            return None
        if type_ in DIMENSION_TYPES:
            if isinstance(v, Q):
                if v.dims == dims_of_dimension(type_):
                    return v
                if not v.dims:
                    self.sink.error("E202", f"missing unit: {what} is {a_dim(type_)}, but "
                                            f"{v.show()} has no unit", span)
                    return None
                hint = regroup_hint(v.unit, dims_of_dimension(type_)) if v.unit else None
                self.sink.error("E201", f"{what} must be {a_dim(type_)}, got "
                                        f"{a_dim(v.dim)} ({v.show()})"
                                + (f"; {hint}" if hint else ""), span)
                return None
            self.sink.error("E201", f"{what} must be {a_dim(type_)}, got {type_name(v)}", span)
            return None
        if type_ == "int":
            if isinstance(v, Q) and not v.dims and float(v.si).is_integer():
                return v
            self.sink.error("E201", f"{what} must be an integer, got {type_name(v)}", span)
            return None
        if type_ in ("number", "ratio", "dimensionless"):
            if isinstance(v, Q) and not v.dims:
                return v
            self.sink.error("E201", f"{what} must be a plain number, got {type_name(v)}", span)
            return None
        if type_ == "quantity":
            if isinstance(v, Q):
                return v
            self.sink.error("E201", f"{what} must be a quantity, got {type_name(v)}", span)
            return None
        if type_ == "string":
            if isinstance(v, str):
                return v
            self.sink.error("E201", f"{what} must be a string, got {type_name(v)}", span)
            return None
        if type_ == "bool":
            if isinstance(v, bool):
                return v
            self.sink.error("E201", f"{what} must be true or false, got {type_name(v)}", span)
            return None
        if type_ == "estimate":
            if isinstance(v, (ResultRef, str)):
                return v
            self.sink.error("E310", f"{what} must be an estimate (a result name or a results "
                                    f"file 'path/results.json#name'), got {type_name(v)}", span)
            return None
        if type_ == "results":
            if isinstance(v, ResultRef):
                return v
            self.sink.error("E201", f"{what} must be estimator results, got {type_name(v)}", span)
            return None
        return v  # role types are checked by the caller


def _similar(name: str, env: dict) -> str | None:
    import difflib

    m = difflib.get_close_matches(name, [k for k in env if not k.startswith("_")], n=1, cutoff=0.75)
    return m[0] if m else None

"""Abstract syntax tree of a method file: frozen dataclasses, each with its source span.

Quantities keep the value and the unit text as written; ``check`` converts them to SI.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .source import Span


@dataclass(frozen=True)
class Node:
    span: Span


# ---------------------------------------------------------------- expressions
@dataclass(frozen=True)
class Quantity(Node):
    """``60 s``: value and unit text as written."""

    value: float
    unit: str


@dataclass(frozen=True)
class Number(Node):
    value: float
    is_int: bool


@dataclass(frozen=True)
class String(Node):
    value: str


@dataclass(frozen=True)
class Bool(Node):
    value: bool


@dataclass(frozen=True)
class Var(Node):
    name: str


@dataclass(frozen=True)
class ListExpr(Node):
    items: tuple["Expr", ...]


@dataclass(frozen=True)
class Index(Node):
    base: "Expr"
    index: "Expr"


@dataclass(frozen=True)
class Attr(Node):
    base: "Expr"
    name: str


@dataclass(frozen=True)
class Arg(Node):
    name: str | None
    value: "Expr"


@dataclass(frozen=True)
class Call(Node):
    """``accel.tumble_2pos(head: head, dwell: 30 s)``; ``callee`` is the dotted id."""

    callee: str
    args: tuple[Arg, ...]
    callee_span: Span


@dataclass(frozen=True)
class BinOp(Node):
    op: str  # + - * / and or == != < > <= >=
    left: "Expr"
    right: "Expr"


@dataclass(frozen=True)
class Unary(Node):
    op: str  # - not
    operand: "Expr"


Expr = Union[Quantity, Number, String, Bool, Var, ListExpr, Index, Attr, Call, BinOp, Unary]


# ---------------------------------------------------------------- statements
@dataclass(frozen=True)
class Block(Node):
    stmts: tuple["Stmt", ...]


@dataclass(frozen=True)
class Assign(Node):
    name: str
    index: Expr | None
    value: Expr


@dataclass(frozen=True)
class CallStmt(Node):
    call: Call


@dataclass(frozen=True)
class Range(Node):
    """``0 deg to 345 deg step 15 deg`` (inclusive of the end when it falls on a step)."""

    start: Expr
    stop: Expr
    step: Expr | None


@dataclass(frozen=True)
class For(Node):
    var: str
    iterable: Union[Expr, Range]
    body: Block


@dataclass(frozen=True)
class If(Node):
    cond: Expr
    then: Block
    otherwise: Union[Block, "If", None]


@dataclass(frozen=True)
class Wait(Node):
    duration: Expr


@dataclass(frozen=True)
class WaitUntil(Node):
    cond: Expr
    timeout: Expr


@dataclass(frozen=True)
class Record(Node):
    """``record meter for 60 s as position(angle: a)`` or ``... every 2.5 ms as series``."""

    role: str
    channel: str | None
    duration: Expr
    every: Expr | None
    series: bool
    label: str
    args: tuple[Arg, ...]


@dataclass(frozen=True)
class RecordCrossings(Node):
    """``record crossings of table.axis(inner) every 10 deg over 360 deg as servo(pos: "S")``."""

    role: str
    axis: str | None
    step: Expr
    over: Expr
    timeout: Expr | None
    label: str
    args: tuple[Arg, ...]
    role_span: Span


@dataclass(frozen=True)
class Prompt(Node):
    text: str


@dataclass(frozen=True)
class Confirm(Node):
    text: str


@dataclass(frozen=True)
class SignedAxis(Node):
    negative: bool
    name: str

    def text(self) -> str:
        return ("-" if self.negative else "") + self.name


@dataclass(frozen=True)
class AxisDirection(Node):
    axis: SignedAxis
    direction: str


@dataclass(frozen=True)
class Mount(Node):
    """``mount dut on head: x along zero_mark, z along spindle``."""

    dut: str
    fixture: str
    pairs: tuple[AxisDirection, ...]


@dataclass(frozen=True)
class Orient(Node):
    """``orient dut x up, y north`` or ``orient dut tilt 45 deg about x from z up``."""

    dut: str
    pairs: tuple[AxisDirection, ...]
    tilt: Expr | None = None
    tilt_axis: SignedAxis | None = None


@dataclass(frozen=True)
class Amplitude(Node):
    value: Expr
    qualifier: str | None  # pk | pkpk | rms


@dataclass(frozen=True)
class DeviceCmd(Node):
    """``head.move 90 deg at 10 deg/s``: role, optional axis, command verb and operands."""

    role: str
    axis: str | None
    op: str
    args: dict  # operand name -> Expr | Amplitude | SignedAxis | str
    role_span: Span


@dataclass(frozen=True)
class During(Node):
    cmd: DeviceCmd
    body: Block


@dataclass(frozen=True)
class Parallel(Node):
    body: Block


Stmt = Union[Assign, CallStmt, For, If, Wait, WaitUntil, Record, RecordCrossings, Prompt, Confirm, Mount, Orient,
             DeviceCmd, During, Parallel]


# ---------------------------------------------------------------- declarations
@dataclass(frozen=True)
class TypeRef(Node):
    name: str
    arg: "TypeRef | None" = None

    def text(self) -> str:
        return f"{self.name}[{self.arg.text()}]" if self.arg else self.name


@dataclass(frozen=True)
class ParamDecl(Node):
    name: str
    type: TypeRef
    default: Expr | None


@dataclass(frozen=True)
class OutputDecl(Node):
    """``bias_x: "V"`` or ``bias_x: voltage``: an estimator output and its SI unit."""

    name: str
    unit: str


@dataclass(frozen=True)
class Procedure(Node):
    id: str
    id_span: Span
    params: tuple[ParamDecl, ...]
    estimator: str | None
    outputs: tuple[OutputDecl, ...]
    body: Block
    source_name: str = ""


@dataclass(frozen=True)
class DutField(Node):
    name: str
    value: object  # str | "required" | tuple[str, ...] | Quantity | Number


@dataclass(frozen=True)
class Dut(Node):
    kind: str
    fields: tuple[DutField, ...]


@dataclass(frozen=True)
class Role(Node):
    name: str
    kind: str
    args: tuple[Arg, ...]


@dataclass(frozen=True)
class Condition(Node):
    name: str
    nominal: Expr
    tolerance: Expr


@dataclass(frozen=True)
class Conditions(Node):
    profile: str | None
    items: tuple[Condition, ...]


@dataclass(frozen=True)
class Criterion(Node):
    """``cal[25 degC].bias_x within 2.5 V ± 50 mV marginal 40 mV``."""

    ref: Expr
    check: str  # within | abs_le | between | le | ge
    operands: tuple[Expr, ...]
    marginal: Expr | None


@dataclass(frozen=True)
class Decision(Node):
    rule: str  # simple | guard_band
    k: float = 0.0


@dataclass(frozen=True)
class Use(Node):
    target: str
    is_path: bool


@dataclass(frozen=True)
class Method(Node):
    """A whole file: a method or a library of procedures."""

    title: str | None = None
    version: str | None = None
    references: tuple[str, ...] = ()
    purpose: str | None = None
    kind: str | None = None
    unattended: str | None = None  # "allowed": `inertest run --yes` may answer every prompt
    uses: tuple[Use, ...] = ()
    dut: Dut | None = None
    rig: tuple[Role, ...] = ()
    conditions: Conditions | None = None
    parameters: tuple[ParamDecl, ...] = ()
    procedures: tuple[Procedure, ...] = ()
    setup: Block | None = None
    sequence: Block | None = None
    teardown: Block | None = None
    criteria: tuple[Criterion, ...] = ()
    decision: Decision | None = None
    sections: tuple[tuple[str, Span], ...] = ()  # (section name, span) in file order

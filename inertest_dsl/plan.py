"""The immutable, serialisable Plan: SI floats, content hashes, a flat command stream.

Static loops are expanded; runtime conditions (soak until stable, wait until) stay as
condition steps that the executor evaluates on the rig. ``Plan.commands()`` is what both the
dry-run walk and the executor consume.
"""

from __future__ import annotations

from typing import Annotated, Any, Iterator, Literal, Union

from pydantic import BaseModel, ConfigDict, Field


class Where(BaseModel):
    """Source location of the statement a step came from."""

    model_config = ConfigDict(frozen=True)
    file: str
    line: int
    column: int


class _Step(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    where: Where
    section: Literal["setup", "sequence", "teardown"] = "sequence"
    call: int | None = None  # id of the innermost procedure call the step belongs to
    duration: float = 0.0  # estimated seconds
    t_start: float = 0.0  # estimated start, s from the beginning of the run


class MoveAxis(_Step):
    op: Literal["move"] = "move"
    role: str
    axis: int = 0
    angle: float  # rad
    rate: float | None = None  # rad/s


class SetRate(_Step):
    op: Literal["rate"] = "rate"
    role: str
    axis: int = 0
    rate: float  # rad/s
    hold: float | None = None  # s


class StopAxis(_Step):
    op: Literal["stop"] = "stop"
    role: str
    axis: int | None = None


class ServoAxis(_Step):
    """``table.axis(inner).servo from gyro.u_po``: the axis slaved to a gyro pickoff.

    ``rate`` is the predicted servo rate (zero drift) the checker placed the steps with.
    """

    op: Literal["servo"] = "servo"
    role: str
    axis: int = 0
    source: str  # the channel role whose pickoff drives the axis
    rate: float = 0.0  # rad/s, predicted
    lock_window: float = 60.0  # s


class RecordCrossings(_Step):
    """``record crossings of table every 10 deg over 360 deg as servo(...)``.

    ``nominal`` holds the planned geometry (``C0_11`` ... ``C0_33``: C_b^l with the axis at 0,
    ``t_e, t_n, t_u``: the axis in ENU, ``rate``: the predicted rate, ``start``: the first mark).
    """

    op: Literal["crossings"] = "crossings"
    role: str
    axis: int = 0
    step: float  # rad between marks
    angle: float  # rad, total angle recorded
    timeout: float  # s
    label: str
    tags: dict[str, float | str] = Field(default_factory=dict)
    nominal: dict[str, float] = Field(default_factory=dict)


class Spin(_Step):
    op: Literal["spin"] = "spin"
    role: str
    rate: float  # rad/s (from g via the rig's radius)
    hold: float | None = None


class Excite(_Step):
    """Shaker, field and acoustic commands: ``kind`` says which, SI parameters."""

    op: Literal["excite"] = "excite"
    role: str
    kind: Literal["sine", "sweep", "random", "shock", "field", "level", "voltage", "off"]
    params: dict[str, float | str | list[float] | None] = Field(default_factory=dict)
    hold: float | None = None


class SetTemperature(_Step):
    op: Literal["temperature"] = "temperature"
    role: str
    setpoint: float  # K
    ramp: float | None = None  # K/s


class SoakUntilStable(_Step):
    op: Literal["soak"] = "soak"
    role: str
    tolerance: float  # K
    window: float  # s
    timeout: float  # s
    target: float | None = None  # K, the last commanded setpoint


class Wait(_Step):
    op: Literal["wait"] = "wait"
    seconds: float


class WaitUntil(_Step):
    op: Literal["wait_until"] = "wait_until"
    role: str
    condition: str  # e.g. "settled", "in_position"
    timeout: float


class Record(_Step):
    op: Literal["record"] = "record"
    role: str
    channel: str | None = None
    seconds: float
    interval: float | None = None
    series: bool = False
    label: str
    tags: dict[str, float | str] = Field(default_factory=dict)
    nominal: dict[str, float] = Field(default_factory=dict)  # f_x.., omega_x.. from the plan


class Prompt(_Step):
    op: Literal["prompt"] = "prompt"
    text: str
    confirm: bool = False


class Mount(_Step):
    op: Literal["mount"] = "mount"
    dut: str
    fixture: str
    C_b_p: list[float]  # 9 floats, row-major
    text: str


class BeginCall(_Step):
    op: Literal["begin_call"] = "begin_call"
    id: int
    procedure: str
    estimator: str | None = None
    target: str | None = None
    index: float | str | None = None
    params: dict[str, float | str | bool | list[float]] = Field(default_factory=dict)
    # estimate inputs (chaining): parameter -> {"result": name} (an earlier result of this run)
    # or {"file", "target", "index", "estimate"} (a previous run's results.json, read at check)
    inputs: dict[str, dict[str, Any]] = Field(default_factory=dict)


class EndCall(_Step):
    op: Literal["end_call"] = "end_call"
    id: int


class ParallelBegin(_Step):
    """``parallel { ... }``: the next ``sum(branches)`` steps are its branches, one after
    another (``branches[k]`` steps of branch k); they run together up to ``ParallelEnd``."""

    op: Literal["parallel"] = "parallel"
    id: int
    branches: list[int] = Field(default_factory=list)


class ParallelEnd(_Step):
    """The join of the branches of ``ParallelBegin`` ``id``."""

    op: Literal["join"] = "join"
    id: int


class Derive(_Step):
    """``tc = thermal.accel_linear(cal, nominal: 25 degC)``: an estimator over earlier results."""

    op: Literal["derive"] = "derive"
    estimator: str
    source: str
    target: str
    index: float | str | None = None
    params: dict[str, float | str | bool | list[float]] = Field(default_factory=dict)


Step = Annotated[Union[MoveAxis, SetRate, StopAxis, ServoAxis, RecordCrossings, Spin, Excite, SetTemperature,
                       SoakUntilStable, Wait, WaitUntil, Record, Prompt, Mount, BeginCall, EndCall,
                       Derive, ParallelBegin, ParallelEnd], Field(discriminator="op")]


class CriterionSpec(BaseModel):
    """A compiled criterion: a result reference, a validator from the registry, SI limits."""

    model_config = ConfigDict(frozen=True)
    where: Where
    text: str
    target: str
    index: float | str | None = None
    parameter: str
    validator: str  # a name in the open registry of inertest_dsl.verdicts (register_validator)
    args: dict[str, float]
    marginal: float | None = None  # width of the marginal band, SI (or fraction for %)
    marginal_percent: bool = False
    unit: str = ""  # display unit as written


class RoleBinding(BaseModel):
    model_config = ConfigDict(frozen=True)
    role: str
    kind: str
    device: str
    device_kind: str
    channel: str | None = None
    chain: list[list[float]] = Field(default_factory=list)  # positioner axes at zero, outer first
    radius: float | None = None  # m, a centrifuge's nominal mount radius


class ConditionSpec(BaseModel):
    model_config = ConfigDict(frozen=True)
    name: str
    nominal: float
    tolerance: float
    unit: str


class Plan(BaseModel):
    """A checked method bound to a rig: everything the executor needs, SI throughout."""

    model_config = ConfigDict(frozen=True)
    schema_version: Literal[1] = 1
    title: str
    version: str
    method_file: str
    method_sha256: str
    method_text: str
    rig_file: str
    rig_sha256: str
    site: dict[str, float | None]
    dut_kind: str
    dut_fields: dict[str, str | list[str] | float]
    dut_required: list[str] = Field(default_factory=list)
    unattended_allowed: bool = False
    roles: list[RoleBinding]
    conditions: list[ConditionSpec] = Field(default_factory=list)
    parameters: dict[str, float | str | bool | list[float | str]] = Field(default_factory=dict)
    setup: list[Step] = Field(default_factory=list)
    sequence: list[Step] = Field(default_factory=list)
    teardown: list[Step] = Field(default_factory=list)
    criteria: list[CriterionSpec] = Field(default_factory=list)
    decision: Literal["simple", "guard_band"] = "simple"
    guard_k: float = 2.0
    duration: float = 0.0  # s, estimated total
    outputs: dict[str, dict[str, str]] = Field(default_factory=dict)  # target -> {name: SI unit}

    def commands(self) -> Iterator[Step]:
        """The command stream in execution order (setup, sequence, teardown)."""
        yield from self.setup
        yield from self.sequence
        yield from self.teardown

    def role(self, name: str) -> RoleBinding | None:
        return next((r for r in self.roles if r.role == name), None)


_IMMUTABLE = (type(None), bool, int, float, str)
_BUILDERS: dict[type, Any] = {}
_UNSET = object()


def _builder(cls: type[BaseModel]) -> Any:
    """A generated keyword-only function building ``cls`` exactly as ``model_construct``."""
    fields = cls.__pydantic_fields__
    if cls.__pydantic_post_init__ or cls.model_config.get("extra") == "allow" or any(
            f.alias is not None or f.validation_alias is not None for f in fields.values()):
        raise TypeError(f"trusted() does not handle {cls.__name__}'s aliases, extras or hooks")
    ns: dict[str, Any] = {"_U": _UNSET, "_cls": cls, "_new": object.__new__,
                          "_set": object.__setattr__}
    # locals start with "_": no field name can (pydantic keeps those private)
    body = ["    _d = {}", "    _fs = set()"]
    for i, (name, f) in enumerate(fields.items()):
        body += [f"    if {name} is not _U:", f"        _d[{name!r}] = {name}",
                 f"        _fs.add({name!r})"]
        if f.is_required():
            continue  # model_construct leaves a missing required field out
        if f.default_factory is not None:  # (pydantic inspects its signature at every call)
            ns[f"_f{i}"] = f.default_factory
            arg = "_d" if f.default_factory_takes_validated_data else ""
            body += ["    else:", f"        _d[{name!r}] = _f{i}({arg})"]
        elif type(f.default) in _IMMUTABLE:
            ns[f"_c{i}"] = f.default
            body += ["    else:", f"        _d[{name!r}] = _c{i}"]
        else:  # a default pydantic copies for each instance
            ns[f"_f{i}"] = f
            body += ["    else:",
                     f"        _d[{name!r}] = _f{i}.get_default(call_default_factory=False)"]
    body += ["    _m = _new(_cls)", "    _set(_m, '__dict__', _d)",
             "    _set(_m, '__pydantic_fields_set__', _fs)",
             "    _set(_m, '__pydantic_extra__', None)",
             "    _set(_m, '__pydantic_private__', None)", "    return _m"]
    args = ", ".join(f"{n}=_U" for n in fields)
    exec(f"def build(*, {args}, **_ignored):\n" + "\n".join(body), ns)
    _BUILDERS[cls] = build = ns["build"]
    return build


def trusted(cls: type[BaseModel], **values: Any) -> Any:
    """``cls.model_construct(**values)``, the same instance (fields in order, defaults, fields
    set) without its per-field alias bookkeeping: the checker's hot path, for data it built."""
    return (_BUILDERS.get(cls) or _builder(cls))(**values)


def plan_schema() -> dict:
    s = Plan.model_json_schema()
    s["title"] = "inertest plan"
    return s

"""lark tree -> AST dataclasses (one callback per grammar rule)."""

from __future__ import annotations

import functools

from lark import Token, v_args
from lark.visitors import Transformer_NonRecursive

from . import ast as A
from .source import SourceText, Span
from .string_escapes import unescape
from .syntax_limits import split_literal


def _span(meta) -> Span:
    if getattr(meta, "empty", True):
        return Span.none()
    return Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _tspan(tok: Token) -> Span:
    return Span(tok.line, tok.column, tok.end_line or tok.line,
                tok.end_column or tok.column + len(tok))


@functools.lru_cache(maxsize=4096)
def _literal(text: str) -> tuple[float, str]:
    """A QUANTITY token's value and unit (methods repeat their literals: ``2 s``, ``10 deg/s``)."""
    num, unit = split_literal(text)
    return float(num), unit


def _unquote(tok: Token) -> str:
    """A STRING token's value (its escapes were checked by the parse: E322, E323)."""
    return unescape(str(tok)[1:-1])


@v_args(meta=True)
class ToAst(Transformer_NonRecursive):
    """Builds :class:`inertest_dsl.ast.Method` from the parse tree (iteratively: no recursion
    limit on deep input; the nesting limits are checked in parse.py)."""

    def __init__(self, src: SourceText) -> None:
        super().__init__()
        self.src = src

    # ------------------------------------------------------------ file
    def start(self, meta, items):
        fields: dict = {"references": [], "uses": [], "procedures": [], "rig": [],
                        "parameters": [], "criteria": [], "sections": []}
        for kind, span, value in items:
            fields["sections"].append((kind, span))
            if kind == "reference":
                fields["references"].append(value)
            elif kind == "use":
                fields["uses"].append(value)
            elif kind == "procedure":
                fields["procedures"].append(value)
            elif kind == "rig":
                fields["rig"].extend(value)
            elif kind == "parameters":
                fields["parameters"].extend(value)
            elif kind == "criteria":
                crits, decision = value
                fields["criteria"].extend(crits)
                if decision is not None:
                    fields["decision"] = decision
            else:
                key = {"method": "title"}.get(kind, kind)
                fields[key] = value
        for k in ("references", "uses", "procedures", "rig", "parameters", "criteria", "sections"):
            fields[k] = tuple(fields[k])
        return A.Method(span=_span(meta), **fields)

    def h_method(self, meta, c):
        return ("method", _span(meta), _unquote(c[0]))

    def h_version(self, meta, c):
        return ("version", _span(meta), str(c[0]))

    def h_reference(self, meta, c):
        return ("reference", _span(meta), _unquote(c[0]))

    def h_purpose(self, meta, c):
        return ("purpose", _span(meta), _unquote(c[0]))

    def h_kind(self, meta, c):
        return ("kind", _span(meta), str(c[0]))

    def h_unattended(self, meta, c):
        return ("unattended", _span(meta), str(c[0]))

    def use(self, meta, c):
        target = c[0]
        is_path = isinstance(target, Token) and target.type == "STRING"
        return ("use", _span(meta), A.Use(_span(meta), _unquote(target) if is_path else target[0],
                                          is_path))

    def dotted(self, meta, c):
        return (".".join(str(t) for t in c), _span(meta))

    # ------------------------------------------------------------ declarations
    def dut(self, meta, c):
        return ("dut", _span(meta), A.Dut(_span(meta), str(c[0]), tuple(c[1:])))

    def dut_field(self, meta, c):
        return A.DutField(_span(meta), str(c[0]), c[1])

    def dv_string(self, meta, c):
        return _unquote(c[0])

    def dv_required(self, meta, c):
        return "required"

    def dv_names(self, meta, c):
        return c[0]

    def name_list(self, meta, c):
        return tuple(str(t) for t in c)

    def dv_quantity(self, meta, c):
        return self.quantity(meta, c)

    def dv_number(self, meta, c):
        return self.number(meta, c)

    def rig(self, meta, c):
        return ("rig", _span(meta), list(c))

    def role(self, meta, c):
        return A.Role(_span(meta), str(c[0]), str(c[1]), tuple(c[2] or ()))

    def conditions_profile(self, meta, c):
        return ("conditions", _span(meta), A.Conditions(_span(meta), str(c[0]), tuple(c[1:])))

    def conditions_explicit(self, meta, c):
        return ("conditions", _span(meta), A.Conditions(_span(meta), None, tuple(c)))

    def condition(self, meta, c):
        return A.Condition(_span(meta), str(c[0]), c[1], c[3])

    def parameters(self, meta, c):
        return ("parameters", _span(meta), list(c))

    def param_decl(self, meta, c):
        return A.ParamDecl(_span(meta), str(c[0]), c[1], c[2])

    def type(self, meta, c):
        return A.TypeRef(_span(meta), str(c[0]), c[1])

    def procedure(self, meta, c):
        (pid, id_span), *rest = c
        body = rest[-1]
        middle = rest[:-1]
        params = [x for x in middle if isinstance(x, A.ParamDecl)]
        estimator, outputs = None, ()
        for x in middle:
            if isinstance(x, tuple) and x and x[0] == "estimator":
                estimator = x[1]
            elif isinstance(x, tuple) and x and x[0] == "outputs":
                outputs = x[1]
        return ("procedure", _span(meta), A.Procedure(_span(meta), pid, id_span, tuple(params),
                                                      estimator, outputs, body, self.src.name))

    def p_estimator(self, meta, c):
        return ("estimator", c[0][0])

    def p_outputs(self, meta, c):
        return ("outputs", tuple(x for x in c if x is not None))

    def output_decl(self, meta, c):
        from .units import si_unit_of_dimension

        v = c[1]
        unit = _unquote(v) if isinstance(v, Token) else si_unit_of_dimension(v.name) or v.name
        return A.OutputDecl(_span(meta), str(c[0]), unit)

    def setup(self, meta, c):
        return ("setup", _span(meta), c[0])

    def sequence(self, meta, c):
        return ("sequence", _span(meta), c[0])

    def teardown(self, meta, c):
        return ("teardown", _span(meta), c[0])

    # ------------------------------------------------------------ statements
    def block(self, meta, c):
        return A.Block(_span(meta), tuple(c))

    def assign(self, meta, c):
        return A.Assign(_span(meta), str(c[0]), c[1], c[2])

    def call_stmt(self, meta, c):
        names = [t for t in c[:-1]]
        args = c[-1] or ()
        callee = ".".join(str(t) for t in names)
        cs = Span(names[0].line, names[0].column, names[-1].end_line, names[-1].end_column)
        return A.CallStmt(_span(meta), A.Call(_span(meta), callee, tuple(args), cs))

    def iter_expr(self, meta, c):
        return c[0]

    def iter_range(self, meta, c):
        return A.Range(_span(meta), c[0], c[1], c[2])

    def for_stmt(self, meta, c):
        return A.For(_span(meta), str(c[0]), c[1], c[2])

    def if_stmt(self, meta, c):
        return A.If(_span(meta), c[0], c[1], c[2])

    def wait_stmt(self, meta, c):
        return A.Wait(_span(meta), c[0])

    def wait_until(self, meta, c):
        return A.WaitUntil(_span(meta), c[0], c[1])

    def channel_ref(self, meta, c):
        return (str(c[0]), str(c[1]) if len(c) > 1 and c[1] is not None else None)

    def record_stmt(self, meta, c):
        (role, channel), duration, every, kind = c
        series, label, args = kind
        return A.Record(_span(meta), role, channel, duration, every, series, label, args)

    def crossings_stmt(self, meta, c):
        role, axis, step, over, timeout, kind = c
        series, label, args = kind
        if series:
            label = "crossings"
        return A.RecordCrossings(_span(meta), str(role), str(axis) if axis is not None else None,
                                 step, over, timeout, label, args, _tspan(role))

    def rec_series(self, meta, c):
        return (True, str(c[0]) if c[0] is not None else "series", ())

    def rec_point(self, meta, c):
        return (False, str(c[0]), tuple(c[1] or ()))

    def prompt_stmt(self, meta, c):
        return A.Prompt(_span(meta), _unquote(c[0]))

    def confirm_stmt(self, meta, c):
        return A.Confirm(_span(meta), _unquote(c[0]))

    def signed_axis(self, meta, c):
        neg = len(c) == 2 and c[0] is not None
        return A.SignedAxis(_span(meta), neg, str(c[-1]))

    def mount_axis(self, meta, c):
        return A.AxisDirection(_span(meta), c[0], str(c[1]))

    axis_dir = mount_axis
    axis_dir_c = mount_axis

    def mount_stmt(self, meta, c):
        return A.Mount(_span(meta), str(c[0]), str(c[1]), tuple(c[2:]))

    def orient_pairs(self, meta, c):
        return ("pairs", tuple(c))

    def orient_tilt(self, meta, c):
        return ("tilt", c[0], c[1], c[2])

    def orient_stmt(self, meta, c):
        dut, spec = str(c[0]), c[1]
        if spec[0] == "pairs":
            return A.Orient(_span(meta), dut, spec[1])
        _, angle, axis, ref = spec
        return A.Orient(_span(meta), dut, (ref,), tilt=angle, tilt_axis=axis)

    def during_stmt(self, meta, c):
        return A.During(_span(meta), c[0], c[1])

    def parallel_stmt(self, meta, c):
        return A.Parallel(_span(meta), c[0])

    def device_stmt(self, meta, c):
        role, axis, (op, args) = c
        return A.DeviceCmd(_span(meta), str(role), str(axis) if axis is not None else None, op,
                           args, _tspan(role))

    def c_move(self, meta, c):
        return ("move", {"angle": c[0], "rate": c[1]})

    def c_rate(self, meta, c):
        return ("rate", {"rate": c[0], "duration": c[1]})

    def c_stop(self, meta, c):
        return ("stop", {})

    def c_servo(self, meta, c):
        role, channel = c[0]
        return ("servo", {"source": f"{role}.{channel}" if channel else str(role)})

    def c_off(self, meta, c):
        return ("off", {})

    def c_spin(self, meta, c):
        return ("spin", {"level": c[0], "duration": c[1]})

    def c_sine(self, meta, c):
        return ("sine", {"frequency": c[0], "amplitude": c[1], "duration": c[2]})

    def c_sweep(self, meta, c):
        return ("sweep", {"f_start": c[0], "f_stop": c[1], "amplitude": c[2], "sweep_rate": c[3]})

    def c_random(self, meta, c):
        # a literal profile name, or a string parameter naming it
        prof = _unquote(c[0]) if c[0].type == "STRING" else A.Var(_tspan(c[0]), str(c[0]))
        return ("random", {"profile": prof, "amplitude": c[1], "duration": c[2]})

    def c_shock(self, meta, c):
        return ("shock", {"shape": str(c[0]), "peak": c[1], "duration": c[2]})

    def c_field(self, meta, c):
        return ("field", {"field": c[0], "axis": c[1]})

    def c_level(self, meta, c):
        return ("level", {"level": c[0], "spectrum": c[1], "duration": c[2]})

    def c_voltage(self, meta, c):
        return ("voltage", {"voltage": c[0], "duration": c[1]})

    def c_temperature(self, meta, c):
        return ("temperature", {"setpoint": c[0], "ramp": c[1]})

    def c_soak(self, meta, c):
        return ("soak", {"within": c[0], "over": c[1], "timeout": c[2]})

    def amplitude(self, meta, c):
        return A.Amplitude(_span(meta), c[0], c[1])

    def amp_qual(self, meta, c):
        return str(c[0])

    # ------------------------------------------------------------ criteria
    def criteria(self, meta, c):
        crits = [x for x in c if isinstance(x, A.Criterion)]
        decision = next((x for x in c if isinstance(x, A.Decision)), None)
        return ("criteria", _span(meta), (crits, decision))

    def criterion(self, meta, c):
        ref, (check, operands), marginal = c
        return A.Criterion(_span(meta), ref, check, operands, marginal)

    def k_within(self, meta, c):
        return ("within", (c[0], c[2]))

    def k_abs_le(self, meta, c):
        return ("abs_le", (c[0],))

    def k_between(self, meta, c):
        return ("between", (c[0], c[1]))

    def k_le(self, meta, c):
        return ("le", (c[0],))

    def k_ge(self, meta, c):
        return ("ge", (c[0],))

    def d_simple(self, meta, c):
        return A.Decision(_span(meta), "simple")

    def d_guard(self, meta, c):
        return A.Decision(_span(meta), "guard_band", float(c[0]))

    # ------------------------------------------------------------ expressions
    def quantity(self, meta, c):
        value, unit = _literal(str(c[0]))
        return A.Quantity(_tspan(c[0]), value, unit)

    def number(self, meta, c):
        t = str(c[0])
        is_int = t.isdigit()
        return A.Number(_tspan(c[0]), float(t), is_int)

    def string(self, meta, c):
        return A.String(_tspan(c[0]), _unquote(c[0]))

    def var(self, meta, c):
        return A.Var(_tspan(c[0]), str(c[0]))

    def true(self, meta, c):
        return A.Bool(_span(meta), True)

    def false(self, meta, c):
        return A.Bool(_span(meta), False)

    def list(self, meta, c):
        return A.ListExpr(_span(meta), tuple(x for x in c if x is not None))

    def index(self, meta, c):
        return A.Index(_span(meta), c[0], c[1])

    def attr(self, meta, c):
        return A.Attr(_span(meta), c[0], str(c[1]))

    def call(self, meta, c):
        callee = c[0]
        parts = []
        node = callee
        while isinstance(node, A.Attr):
            parts.append(node.name)
            node = node.base
        if isinstance(node, A.Var):
            parts.append(node.name)
            name = ".".join(reversed(parts))
        else:
            name = "<expression>"
        return A.Call(_span(meta), name, tuple(c[1] or ()), callee.span)

    def args(self, meta, c):
        return list(c)

    def named_arg(self, meta, c):
        return A.Arg(_span(meta), str(c[0]), c[1])

    def pos_arg(self, meta, c):
        return A.Arg(_span(meta), None, c[0])

    def binop(self, meta, c):
        return A.BinOp(_span(meta), str(c[1]), c[0], c[2])

    def compare(self, meta, c):
        return A.BinOp(_span(meta), str(c[1]), c[0], c[2])

    def or_(self, meta, c):
        return A.BinOp(_span(meta), "or", c[0], c[1])

    def and_(self, meta, c):
        return A.BinOp(_span(meta), "and", c[0], c[1])

    def not_(self, meta, c):
        return A.Unary(_span(meta), "not", c[0])

    def neg(self, meta, c):
        return A.Unary(_span(meta), "-", c[1])

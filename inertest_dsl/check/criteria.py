"""Criteria: references to results that exist, limits with the output's dimension (E24x)."""

from __future__ import annotations

from .. import ast as A
from .. import plan as P
from ..units import UnitError, regroup_hint, temperature_difference, unit_info
from .values import Evaluator, Q


def _ref(node: A.Expr) -> tuple[str, A.Expr | None, str] | None:
    if not isinstance(node, A.Attr):
        return None
    base = node.base
    if isinstance(base, A.Var):
        return base.name, None, node.name
    if isinstance(base, A.Index) and isinstance(base.base, A.Var):
        return base.base.name, base.index, node.name
    return None


def compile_criteria(method: A.Method, elab, scope) -> list[P.CriterionSpec]:
    sink = scope.sink
    ev = Evaluator(sink)  # type: ignore[arg-type]
    out: list[P.CriterionSpec] = []
    for c in method.criteria:
        ref = _ref(c.ref)
        if ref is None:
            sink.error("E240", "a criterion names a result field: 'cal[25 degC].bias_x' or "
                               "'tc.bias_tempco_x'", c.ref.span)
            continue
        name, idx_node, param = ref
        info = elab.results.get(name)
        if info is None and name in elab.failed:  # its call failed: that error is enough
            continue
        if info is None:
            sink.error("E240", f"criterion on '{name}', which no statement assigns (results: "
                               f"{', '.join(elab.results) or 'none'})", c.ref.span)
            continue
        index = None
        if idx_node is not None:
            iv = ev.eval(idx_node, scope.env)
            index = iv.si if isinstance(iv, Q) else iv
            if not info.indexed:
                sink.error("E241", f"'{name}' is not indexed", idx_node.span)
                continue
            if index is not None and not any(
                    isinstance(k, float) and isinstance(index, float) and abs(k - index) < 1e-9
                    or k == index for k in info.keys):
                shown = iv.show() if isinstance(iv, Q) else repr(iv)
                sink.error("E241", f"'{name}[{shown}]' is never computed; the method computes "
                                   f"{name} at {_keys(info.keys, iv)}", idx_node.span)
                continue
        elif info.indexed:
            sink.error("E241", f"'{name}' holds one result per index: write {name}[...]."
                               f"{param}", c.ref.span)
            continue
        if param not in info.outputs:
            import difflib

            close = difflib.get_close_matches(param, list(info.outputs), n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            sink.error("E240", f"'{info.procedure}' has no output '{param}'{hint}", c.ref.span)
            continue
        try:
            out_dims = unit_info(info.outputs[param]).dims
        except UnitError:
            out_dims = None
        vals = [ev.eval(x, scope.env) for x in c.operands]
        marg = ev.eval(c.marginal, scope.env) if c.marginal is not None else None
        if any(v is None for v in vals) or (c.marginal is not None and marg is None):
            continue
        if not all(isinstance(v, Q) for v in vals + ([marg] if marg is not None else [])):
            sink.error("E242", "criterion limits must be quantities", c.span)
            continue
        spec = _validator(c, vals, marg, out_dims, info.outputs[param], sink)
        if spec is None:
            continue
        validator, args, marginal, mpct = spec
        text = scope.source.line_text(c.span.line).strip()
        out.append(P.CriterionSpec(where=elab.where(scope, c.span), text=text, target=name,
                                   index=index, parameter=param, validator=validator, args=args,
                                   marginal=marginal, marginal_percent=mpct,
                                   unit=vals[0].unit))
    return out


def _keys(keys, iv) -> str:
    shown = []
    for k in keys:
        if isinstance(k, float) and isinstance(iv, Q) and iv.unit:
            info = unit_info(iv.unit)
            shown.append(f"{(k - info.offset) / info.factor:g} {iv.unit}")
        else:
            shown.append(repr(k))
    return ", ".join(dict.fromkeys(shown))


def _is_pct(q: Q) -> bool:
    return not q.dims and q.unit.strip() in ("%", "ppm")


def _validator(c: A.Criterion, vals: list[Q], marg: Q | None, out_dims, out_unit: str, sink):
    def dim_ok(q: Q, node) -> bool:
        if out_dims is not None and q.dims != out_dims:
            hint = regroup_hint(q.unit, out_dims)
            sink.error("E242", f"limit {q.show()} has the wrong dimension for an output in "
                               f"{out_unit}" + (f"; {hint}" if hint else ""), node.span)
            return False
        return True

    if c.check == "within":
        nominal, tol = vals
        if not dim_ok(nominal, c.operands[0]):
            return None
        if _is_pct(tol):
            if marg is not None and not _is_pct(marg):
                sink.error("E242", "the marginal band must be in % like the tolerance",
                           c.marginal.span)
                return None
            return ("within_percent", {"nominal": nominal.si, "fraction": tol.si},
                    marg.si if marg else None, True)
        delta = temperature_difference(tol.si, tol.unit)
        if not dim_ok(tol, c.operands[1]) or (marg is not None and not dim_ok(marg, c.marginal)):
            return None
        return ("within", {"nominal": nominal.si, "tolerance": delta},
                marg.si if marg else None, False)
    if c.check == "between":
        lo, hi = vals
        if not (dim_ok(lo, c.operands[0]) and dim_ok(hi, c.operands[1])):
            return None
        if lo.si > hi.si:
            sink.error("E243", f"between {lo.show()} and {hi.show()}: the lower limit is above "
                               "the upper one", c.span)
            return None
        return ("between", {"low": lo.si, "high": hi.si}, marg.si if marg else None, False)
    (lim,) = vals
    if not dim_ok(lim, c.operands[0]) or (marg is not None and not dim_ok(marg, c.marginal)):
        return None
    key = {"abs_le": "limit", "le": "limit", "ge": "limit"}[c.check]
    return (c.check, {key: lim.si}, marg.si if marg else None, False)

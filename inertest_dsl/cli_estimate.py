"""``inertest estimate``: a procedure's estimator on a CSV of readings, without a method.

Never a wrong number with exit 0: the CSV's units are checked against each column's dimension
(:mod:`inertest_dsl.tables`), ``--set`` values against each parameter's type and dimension
(:mod:`inertest_dsl.estimate_params`), an estimator failure is a one-line error, and a result
that is not finite is reported as ``null`` with the flag ``non_finite`` and exit 1.
"""

from __future__ import annotations

import inspect
import json
import math
import sys
from typing import Any

import numpy as np

from .errors import ConfigError, InertestError, ProcedureError
from .discover import plain
from .estimate_params import parse_settings, spec_param_types
from .estimates import Estimate, EstimatorSpec, ParameterEstimate, estimator, estimator_ids
from .tables import read_raw, resolve_dimension, table_rows

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def _overview() -> str:
    lines = ["inertest estimate PROCEDURE --data FILE.csv [--set name=value ...] [--json]", "",
             "estimators (inertest estimate PROCEDURE --help for columns and parameters):"]
    for pid in estimator_ids():
        spec = estimator(pid)
        what = {"derived": "[from inner results per temperature] ",
                "series": "[time series] "}.get(spec.kind, "")
        lines.append(f"  {pid:<30} {what}{plain(spec.summary)}")
    return "\n".join(lines)


def _help(spec: EstimatorSpec) -> str:
    types = spec_param_types(spec)
    data = "--data FILE.csv|raw.h5 [--record N] [--channel NAME]" if spec.kind == "series" \
        else "--data FILE.csv"
    out = [f"inertest estimate {spec.id} {data} [--set name=value ...] [--json]", "",
           plain(inspect.cleandoc(spec.doc)), ""]
    if spec.kind == "derived":
        out += ["CSV of inner results, one row per temperature (header 'name [unit]'; values "
                "converted to SI):",
                f"  {'T':<20} (required) temperature of the inner results, e.g. 'T [degC]'",
                f"  {'<param>':<20} (required) each inner parameter to fit, in its unit "
                "(bias_x [V], scale_factor_x [V/(m/s^2)] ...)",
                f"  {'<param>_u':<20} (optional) its standard uncertainty, same unit "
                "(all absent or all zero: exact values)"]
    elif spec.kind == "series":
        out += ["a time series: --data FILE.csv (one row per sample: the channel column(s), "
                "'name [unit]', and optionally 't [s]'; without t give --set sample_rate=...) or "
                "--data runs/ID/raw.h5 --record N (the record step; optional when the run has "
                "one) --channel NAME (optional when the record has one channel)"]
    else:
        out.append("CSV columns (header 'name [unit]'; values converted to SI; 'channel' = the "
                   "unit set by --set unit=..., default V):")
        for k, c in spec.columns.items():
            need = "required" if c.required else "optional"
            dim = f" [{c.dimension}]" if c.dimension not in (None, "dimensionless") else \
                (" (text)" if c.dimension is None else "")
            out.append(f"  {k:<20} ({need}){dim} {c.description}")
    out += ["", "parameters (--set name=value, with a unit where it has a dimension; lists as "
            "a,b,c; mappings as name=value±u;name2=...):"]
    for k, p in spec.params.items():
        t = types[k]
        kind = t.kind + (f" [{t.dimension.name}]" if t.dimension is not None else "")
        out.append(f"  {k:<20} ({kind}) {p.description}")
    out += ["", "outputs:"]
    out += [f"  {k:<32} {v}" for k, v in spec.outputs.items()]
    return "\n".join(out)


def cmd_estimate(args) -> int:
    if args.procedure is None:
        print(_overview())
        return EXIT_OK if args.help else EXIT_USAGE
    try:
        spec = estimator(args.procedure)
    except KeyError:
        print(f"error: unknown estimator '{args.procedure}' (known: {', '.join(estimator_ids())};"
              " inertest estimate --help lists them)", file=sys.stderr)
        return EXIT_USAGE
    if args.help:
        print(_help(spec))
        return EXIT_OK
    if not args.data:
        print(f"error: --data FILE.csv is required (inertest estimate {spec.id} --help lists the "
              "columns{'; or a run raw.h5 with --record N --channel NAME' if spec.kind == 'series' else ''})",
              file=sys.stderr)
        return EXIT_USAGE
    kwargs = parse_settings(spec, list(args.set or []), list(args.fix or []))
    channel = kwargs.get("unit", "V") if "unit" in spec.params else "V"
    if spec.kind != "series" and (args.record is not None or args.channel is not None):
        raise ConfigError(f"{spec.id} reads a table of readings; --record and --channel "
                          "select a time series (stats.allan_variance, noise.allan ...)")
    rows: list = []
    if spec.kind == "series":
        from .series_input import read_series

        series = read_series(args.data, record=args.record, channel=args.channel)
        if "unit" in spec.params and "unit" not in kwargs and series.unit:
            kwargs["unit"] = series.unit
        data: Any = [series]
        est = run_estimator(spec, data, kwargs)
        return _print_result(spec, est, rows, kwargs, args)
    raw = read_raw(args.data)
    if spec.kind == "derived":
        data: Any = inner_results(raw, spec)
        rows: list = []
    else:
        dims = {k: (None if c.dimension is None else
                    "any" if c.dimension == "any" else resolve_dimension(c.dimension, channel))
                for k, c in spec.columns.items()}
        rows, dropped = table_rows(raw, dims, unknown="drop")
        if dropped:
            print(f"note: {args.data}: column(s) {', '.join(dropped)} are not inputs of {spec.id};"
                  " ignored", file=sys.stderr)
        missing = [k for k, c in spec.columns.items() if c.required
                   and any(k not in r for r in rows)]
        if missing:
            raise ConfigError(f"{args.data}: {spec.id} needs the column(s) {', '.join(missing)} "
                              "in every row")
        if not rows:
            raise ConfigError(f"{args.data}: no readings below the header")
        data = rows
    est = run_estimator(spec, data, kwargs)
    return _print_result(spec, est, rows, kwargs, args)


def _print_result(spec: EstimatorSpec, est: Estimate, rows: list, kwargs: dict, args) -> int:
    bad = sorted(p.name for p in est.parameters.values()
                 if not (math.isfinite(p.value) and math.isfinite(p.u)))
    table = est.extra.get("table") if isinstance(est.extra, dict) else None
    if args.json:
        doc = result_document(spec, est, rows, kwargs, bad)
        if table:
            doc["table"] = _finite(table)
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        from .console import report

        for p in est.parameters.values():
            if p.name in bad:
                print(f"{p.name:<28} {'(not finite)':>14}   {p.unit}  non_finite")
                continue
            v, u, unit = report(p.value, p.u, p.unit)
            print(f"{p.name:<28} {v:>14} ± {u:<8} {unit}  {' '.join(p.flags)}")
        if est.flags:
            print("flags:", ", ".join(est.flags))
        if table:
            keys = list(table[0])
            print("table:", "  ".join(f"{k:>12}" for k in keys))
            for r in table:
                print("      ", "  ".join(f"{_cell(r[k]):>12}" for k in keys))
    for w in est.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if bad:
        print(f"error: {spec.id}: no finite result for {', '.join(bad)}", file=sys.stderr)
        return EXIT_ERRORS
    return EXIT_OK


def run_estimator(spec: EstimatorSpec, data: Any, kwargs: dict) -> Estimate:
    """Call the estimator; any failure becomes a one-line ProcedureError."""
    try:
        est = spec.func(data, **kwargs)
    except InertestError:
        raise
    except Exception as e:  # numerical failures on hostile data are errors, not tracebacks
        msg = f"{type(e).__name__}: {e}".replace("\n", " ")
        raise ProcedureError(f"{spec.id} cannot estimate from these data ({msg}; estimator in "
                             f"{spec.module})") from None
    if not isinstance(est, Estimate):
        raise ProcedureError(f"{spec.id} ({spec.module}) returned {type(est).__name__}, not an "
                             "Estimate")
    return est


def inner_results(raw, spec: EstimatorSpec) -> list[tuple[tuple[float, int], Estimate]]:
    """A derived estimator's input from a CSV: one row per temperature, ``T`` and each inner
    parameter with its ``_u``; units of parameters the estimator knows are checked."""
    from .tables import parse_header

    cols = parse_header(raw)
    names = [n for n, _ in cols]
    if "T" not in names:
        raise ConfigError(f"{raw.path}:{raw.header_line}: {spec.id} needs a column 'T' (the "
                          "temperature of each inner result, e.g. 'T [degC]')")
    dims: dict[str, Any] = {"T": resolve_dimension("temperature")}
    units = dict(cols)
    for n in names:
        if n == "T":
            continue
        base = n[:-2] if n.endswith("_u") else n
        if base in spec.outputs:
            dims[n] = resolve_dimension(spec.outputs[base])
        else:
            if not units[n]:
                raise ConfigError(f"{raw.path}:{raw.header_line}: column '{n}' has no unit; give "
                                  f"the inner parameter's unit, e.g. '{n} [V]'")
            dims[n] = "any"
    rows, _ = table_rows(raw, dims)  # checks every unit first
    for n in names:
        if n.endswith("_u") and n[:-2] not in names:
            raise ConfigError(f"{raw.path}:{raw.header_line}: column '{n}' has no column "
                              f"'{n[:-2]}' to belong to")
        if n.endswith("_u") and resolve_unit_dims(units[n]) != resolve_unit_dims(units[n[:-2]]):
            raise ConfigError(f"{raw.path}:{raw.header_line}: column '{n}' [{units[n]}] is "
                              f"not in a unit of '{n[:-2]}' [{units[n[:-2]]}]")
    params = [n for n in names if n != "T" and not n.endswith("_u")]
    if not params:
        raise ConfigError(f"{raw.path}: no inner parameter columns besides T")
    out = []
    for i, ((line, _), r) in enumerate(zip(raw.records, rows)):
        if "T" not in r:
            raise ConfigError(f"{raw.path}:{line}: no temperature in column 'T'")
        ps = {}
        for n in params:
            if n not in r:
                raise ConfigError(f"{raw.path}:{line}: no value in column '{n}'")
            u = r.get(n + "_u", 0.0)
            if u < 0:
                raise ConfigError(f"{raw.path}:{line}: column '{n}_u' is negative")
            unit = spec.outputs.get(n) or _si_label(units[n])
            ps[n] = ParameterEstimate(n, float(r[n]), float(u), unit)
        out.append(((float(r["T"]), i),
                    Estimate("csv", ps, extra={"T_dut": float(r["T"])})))
    if not out:
        raise ConfigError(f"{raw.path}: no inner results below the header")
    return out


def resolve_unit_dims(unit: str) -> tuple:
    from .units import unit_info

    return unit_info(unit).dims if unit else ()


def _si_label(unit: str) -> str:
    from .units import si_unit_of_dimension, unit_info

    info = unit_info(unit)
    return si_unit_of_dimension(info.dimension) or (unit if info.factor == 1.0 else info.si_unit)


def _cell(x: Any) -> str:
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _finite(x: Any) -> Any:
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.ndarray):
        return [_finite(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    return x


def fit_statistics(spec: EstimatorSpec, est: Estimate, rows: list, kwargs: dict) -> dict:
    """dof, chi2 and condition number of the fit, as far as they can be told from the data."""
    stats: dict[str, Any] = {"dof": None, "chi2": None, "condition": None}
    if spec.kind == "derived":
        fits = est.extra.get("fits") or {}
        if fits:
            stats["dof"] = int(sum(f.get("dof", 0) for f in fits.values()))
            stats["chi2"] = float(sum(f.get("chi2", 0.0) for f in fits.values()))
        return stats
    if spec.design is not None and rows:
        from .check.observability import analyse

        try:
            dkw = {k: v for k, v in kwargs.items() if k in spec.params}
            A, names = spec.design(rows, **dkw)
            rank, cond, _ = analyse(np.asarray(A, float), list(names))
            stats["condition"] = cond
            stats["dof"] = int(np.asarray(A).shape[0] - rank)
        except Exception:  # the estimate stands; the statistics are optional
            pass
    res = np.asarray(est.residuals, dtype=float)
    chans = [k for k, c in spec.columns.items() if c.dimension == "channel"
             and not k.endswith("_u") and rows and all(k in r for r in rows)]
    if res.size and chans and all(all(k + "_u" in r for r in rows) for k in chans):
        U = np.array([[r[k + "_u"] for k in chans] for r in rows], float)
        R = res.reshape(len(rows), -1) if res.size == U.size else None
        if R is not None and R.shape == U.shape and np.all(U > 0):
            stats["chi2"] = float(np.sum((R / U) ** 2))
    return stats


def result_document(spec: EstimatorSpec, est: Estimate, rows: list, kwargs: dict,
                    bad: list[str]) -> dict:
    """The ``--json`` document: strictly valid JSON (non-finite numbers are null + flagged)."""
    params = {}
    for p in est.parameters.values():
        flags = list(dict.fromkeys(list(p.flags) + (["non_finite"] if p.name in bad else [])))
        params[p.name] = {"value": _finite(p.value), "u": _finite(p.u),
                          "U": _finite(p.U), "unit": p.unit,
                          "dof": _finite(p.dof) if p.dof is not None else None,
                          "k95": _finite(p.k95), "flags": flags}
    doc = {"procedure": est.procedure, "parameters": params,
           "flags": list(dict.fromkeys(list(est.flags) + (["non_finite"] if bad else []))),
           "warnings": list(est.warnings), **{k: _finite(v) for k, v in
                                              fit_statistics(spec, est, rows, kwargs).items()},
           "residuals": _finite(np.asarray(est.residuals, float)),
           "residual_rms": _finite(est.residual_rms)}
    if est.cov_names and est.covariance is not None:
        doc["covariance"] = {"names": list(est.cov_names),
                             "matrix": _finite(np.asarray(est.covariance, float))}
    return doc


def add_estimate_command(sub) -> None:
    """Register the ``estimate`` subcommand on the CLI's subparsers."""
    e = sub.add_parser("estimate", add_help=False,
                       help="estimate a procedure's parameters from a CSV of readings")
    e.add_argument("procedure", nargs="?")
    e.add_argument("--data")
    e.add_argument("--set", action="append", metavar="NAME=VALUE")
    e.add_argument("--fix", action="append", metavar="PARAM=VALUE±U",
                   help="hold an output parameter fixed (same as --set fixed=...)")
    e.add_argument("--record", type=int, metavar="N",
                   help="record step N of a run's raw.h5 (series estimators)")
    e.add_argument("--channel", metavar="NAME", help="the channel of a time series to analyse")
    e.add_argument("--json", action="store_true")
    e.add_argument("-h", "--help", action="store_true")
    e.set_defaults(func=cmd_estimate)


__all__ = ["add_estimate_command", "cmd_estimate", "inner_results", "result_document"]

"""Static observability: each estimator's design matrix on the nominal plan (E280, W281)."""

from __future__ import annotations

import math

import numpy as np

from .. import plan as P
from ..estimates import estimator


def rows_by_call(steps: list) -> dict[int, list[dict]]:
    """Nominal rows (tags + nominal kinematics) of the record steps inside each call."""
    return {cid: [r for r, _ in recs] for cid, recs in records_by_call(steps).items()}


def records_by_call(steps: list) -> dict[int, list[tuple[dict, P.Record]]]:
    """(nominal row, record step) pairs of the averaged records inside each call."""
    stack: list[int] = []
    rows: dict[int, list[tuple[dict, P.Record]]] = {}
    for s in steps:
        if isinstance(s, P.BeginCall):
            stack.append(s.id)
            rows.setdefault(s.id, [])
        elif isinstance(s, P.EndCall):
            if stack:
                stack.pop()
        elif isinstance(s, P.RecordCrossings) and stack:
            rows[stack[-1]].append(({**s.tags, **s.nominal, "step": s.step, "span": s.angle},
                                    s))
        elif isinstance(s, P.Record) and stack and not s.series:
            rows[stack[-1]].append(({**s.tags, **s.nominal}, s))
    return rows


def predicted_u(A: np.ndarray, names, records: list[P.Record], rig, elab) -> dict[str, float]:
    """Predicted standard uncertainty of each parameter from the DUT's noise prior.

    σ of a reading = σ_sample / √(T · f_s) with the rig file's ``noise`` and ``sample_rate``
    of the recorded device; the design's rows are channel blocks of the readings, in order.
    Empty when the rig file gives no noise prior.
    """
    sig = []
    if any(isinstance(r, P.RecordCrossings) for r in records):
        return {}  # crossing intervals: no per-sample noise prior applies
    for r in records:
        b = elab.bindings.get(r.role)
        dev = b.device if b else None
        if dev is None or not dev.noise:
            return {}
        group = r.channel or b.channel or next(iter(dev.noise))
        sigma = dev.noise.get(group) or dev.noise.get(group.split("_")[0])
        fs = r.interval and 1.0 / r.interval or dev.envelope.get("sample_rate")
        if sigma is None or not fs:
            return {}
        sig.append(sigma / np.sqrt(max(r.seconds * fs, 1.0)))
    A = np.asarray(A, dtype=float)
    n = len(sig)
    if n == 0 or A.shape[0] % n:
        return {}
    s = np.tile(np.asarray(sig), A.shape[0] // n)
    if not np.all((s > 0) & np.isfinite(s)):
        return {}  # a record too long for a float's sample count: E259 rejects it
    Aw = A / s[:, None]
    try:
        cov = np.linalg.pinv(Aw.T @ Aw)
    except np.linalg.LinAlgError:
        return {}
    return {name: float(np.sqrt(max(cov[j, j], 0.0))) for j, name in enumerate(names)}


def _column_norms(A: np.ndarray) -> np.ndarray:
    """Euclidean norms of the columns; past 1e154 an entry's square overflows, so such columns
    are scaled by their largest entry first.

    Raises
    ------
    numpy.linalg.LinAlgError
        When a norm exceeds the float range even so (the caller reports E280).
    """
    with np.errstate(over="ignore"):
        norms = np.linalg.norm(A, axis=0)
    big = ~np.isfinite(norms)
    if np.any(big):
        scale = np.max(np.abs(A[:, big]), axis=0)
        with np.errstate(over="ignore"):
            norms[big] = scale * np.linalg.norm(A[:, big] / scale, axis=0)
        if not np.all(np.isfinite(norms)):
            raise np.linalg.LinAlgError("a column norm is not finite")
    return norms


def analyse(A: np.ndarray, names) -> tuple[int, float, list[str]]:
    """Rank, condition number of the column-normalised matrix and unobservable names."""
    A = np.asarray(A, dtype=float)
    norms = _column_norms(A)
    zero = norms == 0
    An = A / np.where(zero, 1.0, norms)
    _, s, vt = np.linalg.svd(An, full_matrices=True)
    tol = max(An.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0) * 1e3
    rank = int(np.sum(s > tol))
    cond = float(s[0] / s[rank - 1]) if rank else float("inf")
    null = vt[rank:]
    bad = [n for j, n in enumerate(names) if zero[j] or (null.size and np.max(np.abs(null[:, j])) > 1e-6)]
    return rank, cond, bad


def null_space(A: np.ndarray, names) -> list[str]:
    """The unobservable directions as relations "t*(1 a - 0.5 b)" in reduced row-echelon form
    (pivots in catalogue order), parameter space: adding any multiple changes no prediction."""
    A = np.asarray(A, dtype=float)
    norms = _column_norms(A)
    d = np.where(norms == 0, 1.0, norms)
    _, s, vt = np.linalg.svd(A / d, full_matrices=True)
    tol = max(A.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0) * 1e3
    N = vt[int(np.sum(s > tol)):] / d  # rows: null vectors in parameter space
    if not N.size:
        return []
    top = np.max(np.abs(N), axis=1, keepdims=True)
    N = N / np.where(top > 0, top, 1.0)  # a null vector that underflowed stays zero
    R, row = N.copy(), 0
    for c in range(R.shape[1]):
        if row >= R.shape[0]:
            break
        p = row + int(np.argmax(np.abs(R[row:, c])))
        if abs(R[p, c]) < 1e-9:
            continue
        R[[row, p]] = R[[p, row]]
        R[row] /= R[row, c]
        for r in range(R.shape[0]):
            if r != row:
                R[r] -= R[r, c] * R[row]
        row += 1
    out = []
    for r in R[:row]:
        terms = [(n, x) for n, x in zip(names, r) if abs(x) > 1e-9]
        out.append(" ".join(f"{'+' if x > 0 else '-'} {abs(x):.3g} {n}" if abs(abs(x) - 1) > 1e-9
                            else f"{'+' if x > 0 else '-'} {n}" for n, x in terms).lstrip("+ "))
    return out


def check_observability(steps: list, plan_params: dict, site: dict, elab, sink_for) -> dict:
    """Run every call's estimator design on its nominal rows; report rank deficiencies.

    Returns call id -> {"rank", "columns", "condition", "unobservable"} for ``inertest check``.
    """
    report: dict = {}
    recs = records_by_call(steps)
    rows = {cid: [r for r, _ in v] for cid, v in recs.items()}
    # calls with the same estimator, parameters and planned records (a procedure called in a
    # loop) have the same design: analysed once
    analysed: dict = {}
    for s in steps:
        if not isinstance(s, P.BeginCall) or not s.estimator:
            continue
        try:
            spec = estimator(s.estimator)
        except KeyError:  # E217 at the call
            continue
        if spec.advise is not None:
            _advise(spec, s, rows.get(s.id, []), sink_for,
                    getattr(elab, "call_args", {}).get(s.id, {}))
        if spec.design is None or not rows.get(s.id):
            continue
        kwargs = {k: v for k, v in {**s.params, "gravity": site.get("gravity"),
                                    "latitude": site.get("latitude")}.items()
                  if k in spec.params and v is not None}
        key = _design_key(s.estimator, kwargs, recs[s.id])
        found = analysed.get(key) if key is not None else None
        if found is None:
            try:
                with np.errstate(all="ignore"):  # an overflow is reported below, as E280
                    A, names = spec.design(rows[s.id], **kwargs)
            except Exception as e:  # a design that cannot be built is a plan error, not a crash
                sink_for(s).error("E280", f"{s.procedure}: cannot build the design matrix from "
                                          f"the planned positions: {e}", _span(s))
                continue
            A = np.asarray(A, dtype=float)
            try:
                if not np.all(np.isfinite(A)):
                    raise np.linalg.LinAlgError("not finite")
                rank, cond, bad = analyse(A, list(names))
            except np.linalg.LinAlgError:
                sink_for(s).error("E280", f"{s.procedure}: the design matrix of the planned "
                                          f"positions is not finite (a planned value is too "
                                          f"large for the estimator's model)", _span(s))
                continue
            pu = predicted_u(A, list(names), [r for _, r in recs[s.id]], elab.rig, elab) \
                if rank == len(names) else {}
            rel = null_space(A, list(names)) if rank < len(names) else None
            found = (len(names), rank, cond, bad, pu, rel)
            if key is not None:
                analysed[key] = found
        n_names, rank, cond, bad, pu, rel = found
        report[s.id] = {"procedure": s.procedure, "rank": rank, "columns": n_names,
                        "condition": cond, "unobservable": list(bad), "predicted_u": dict(pu),
                        "units": dict(spec.outputs)}
        if rank < n_names:
            rel = list(rel)
            report[s.id]["null_space"] = rel
            sink_for(s).error("E280", f"{s.procedure}: the planned positions do not determine "
                                      f"every parameter: rank {rank} of {n_names}; "
                                      f"unobservable: {', '.join(bad)}"
                              + (f"; null space (t times these changes no prediction): "
                                 f"{'; '.join(rel)}" if rel and len(rel) <= 6 else ""), _span(s))
        elif cond > 1e8:
            sink_for(s).warning("W281", f"{s.procedure}: design condition number {cond:.3g} "
                                        "exceeds 1e8", _span(s))
    return report


def _advise(spec, s, rows: list[dict], sink_for, arg_spans: dict) -> None:
    """The estimator's advice on the call's plan choices: a string is a warning W282 at the
    call; a ``(code, message[, argument])`` tuple is that diagnostic (an ``E`` code an error:
    the check fails), at the argument's value when the call writes it."""
    try:
        notes = list(spec.advise(dict(s.params), rows))
    except Exception as e:  # a plugin's advice that fails is said, never a crash of check
        notes = [f"the estimator's plan advice failed: {type(e).__name__}: {e}"]
    for n in notes:
        if isinstance(n, str):
            sink_for(s).warning("W282", f"{s.procedure}: {n}", _span(s))
            continue
        try:
            code, text, *arg = n
        except (TypeError, ValueError):
            code, text, arg = "W282", f"the estimator's plan advice is not a string or a " \
                                      f"(code, message) pair: {n!r}", []
        if not (isinstance(code, str) and len(code) == 4 and code[0] in "EW"
                and code[1:].isdigit()):
            code, text = "W282", f"{text} (the advice's code {code!r} is not E/W and 3 digits)"
        span = arg_spans.get(arg[0]) if arg else None
        emit = sink_for(s).error if str(code).startswith("E") else sink_for(s).warning
        emit(str(code), f"{s.procedure}: {text}", span or _span(s))


def _design_key(estimator_id: str, kwargs: dict, recs: list) -> tuple | None:
    """Everything a call's design, analysis and predicted u read; ``None``: not hashable."""
    key = (estimator_id, tuple((k, _exact(v)) for k, v in kwargs.items()),
           tuple((tuple((k, _exact(v)) for k, v in row.items()), type(r), r.role,
                  getattr(r, "channel", None), getattr(r, "interval", None),
                  getattr(r, "seconds", None)) for row, r in recs))
    try:
        hash(key)
    except TypeError:  # a list parameter or tag
        return None
    return key


def _exact(v):
    """``v`` as a key part: -0.0 and 0.0 (equal floats) apart."""
    return (v, math.copysign(1.0, v)) if v.__class__ is float and v == 0.0 else v


def _span(s):
    from ..source import Span

    return Span(s.where.line, s.where.column, s.where.line, s.where.column + 1)

"""What the installed tool can do, read from the plugins: procedures, estimators, stats functions.

Everything here is derived from the procedure plugins (their ``.itm`` plans and registered
estimators) and their ``stats`` modules, never from a list of ids, so a procedure a plugin adds
shows up in ``inertest list`` and ``inertest describe`` as soon as it is installed.

Title and textbook section of a procedure: the comment lines written just above its
``procedure`` line in the plan (a line ``textbook §2.4.1, eqs. 2.55-2.59`` gives the section),
else the estimator's docstring (first sentence; a ``textbook §...`` in it).
"""

from __future__ import annotations

import importlib
import inspect
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

_TEXTBOOK = re.compile(r"textbook\s+(§\s?[0-9A-Za-z][^;)\n]*)")
_RST = [(re.compile(r":[a-z]+:`~?([^`]+)`"), r"\1"), (re.compile(r"``([^`]+)``"), r"\1"),
        (re.compile(r"(?<![\w`])`([^`]+)`(?![\w`])"), r"\1"), (re.compile(r"::\s*$", re.M), ":")]


def plain(text: str) -> str:
    """``text`` without reStructuredText markup (literals, roles, ``::``), for help output."""
    for pat, rep in _RST:
        text = pat.sub(rep, text)
    return text


@dataclass
class ProcedureInfo:
    """One procedure of an installed plugin, as ``inertest list`` / ``describe`` show it."""

    id: str
    title: str
    textbook: str
    plugin: str
    plan_file: str
    line: int
    estimator: str | None
    params: list[dict[str, Any]] = field(default_factory=list)  # name, type, default, kind
    outputs: dict[str, str] = field(default_factory=dict)  # name -> SI unit
    doc: str = ""

    @property
    def equipment(self) -> list[dict[str, Any]]:
        return [p for p in self.params if p["kind"] == "equipment"]

    def signature(self) -> str:
        parts = [f"{p['name']}: {p['type']}" + (f" = {p['default']}" if p["default"] else "")
                 for p in self.params]
        return f"{self.id}({', '.join(parts)})"

    def _args(self, inputs: Mapping[str, str]) -> str:
        return ", ".join([f"{p['name']}: {p['name']}" for p in self.equipment]
                         + [f"{p['name']}: {inputs.get(p['name']) or example_value(p['type'])}"
                            for p in self.params if p["kind"] == "value" and not p["default"]])

    def providers(self, known: Sequence["ProcedureInfo"]) -> dict[str, "ProcedureInfo"]:
        """For each required ``estimate`` parameter, a procedure whose outputs it needs."""
        from .estimates import estimator

        try:
            spec = estimator(self.estimator) if self.estimator else None
        except KeyError:
            spec = None
        out = {}
        for p in self.params:
            if p["type"] != "estimate" or p["default"] or spec is None:
                continue
            inp = spec.inputs.get(p["name"])
            need = set(getattr(inp, "needs", ()) or ())
            units = dict(getattr(inp, "units", {}) or {})
            prov = next((q for q in known if q.id != self.id and need
                         and need <= set(q.outputs)
                         and all(_same_unit(q.outputs[n], u) for n, u in units.items()
                                 if n in q.outputs)), None)
            if prov is not None:
                out[p["name"]] = prov
        return out

    def example(self, known: Sequence["ProcedureInfo"] | None = None) -> str:
        """A minimal method body calling the procedure (roles of the assumed default kinds);
        an earlier estimate it needs comes from a call of a procedure that gives it."""
        from .catalogue import PARAM_TYPES

        provs = self.providers(procedures() if known is None else known)
        roles: dict[str, str] = {}
        for q in (*provs.values(), self):
            for p in q.equipment:
                roles.setdefault(p["name"], f"  {p['name']} : {PARAM_TYPES[p['type']].default_kind}"
                                 + (f"(axes: {p['axes']})" if p.get("axes", 1) > 1 else ""))
        calls = [f"  {name}_in = {q.id}({q._args({})})" for name, q in provs.items()]
        args = self._args({name: f"{name}_in" for name in provs})
        return "\n".join(["rig {", *roles.values(), "}", "", "sequence {", *calls,
                          f"  result = {self.id}({args})", "}"])

    def to_json(self, known: Sequence["ProcedureInfo"] | None = None) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "textbook": self.textbook,
                "plugin": self.plugin, "plan": f"{self.plan_file}:{self.line}",
                "estimator": self.estimator, "signature": self.signature(),
                "parameters": self.params, "equipment": self.equipment,
                "outputs": self.outputs, "example": self.example(known), "doc": self.doc}


def _same_unit(a: str, b: str) -> bool:
    from .units import UnitError, unit_info

    try:
        ia, ib = unit_info(a), unit_info(b)
    except UnitError:
        return a == b
    return ia.dimension == ib.dimension and abs(ia.factor - ib.factor) <= 1e-12 * abs(ib.factor)


_EXAMPLES = {"temperature": "70 degC", "temperature_difference": "5 K", "bool": "true",
             "int": "3", "number": "1", "ratio": "0.5", "string": '"A"', "list": "[1, 2]",
             "length": "1 m", "voltage": "15 V", "magnetic_field": "1 mT"}


def example_value(type_name: str) -> str:
    """A value of ``type_name`` for an example call (a quantity in its display unit)."""
    from .units import DISPLAY_UNIT

    if type_name in _EXAMPLES:
        return _EXAMPLES[type_name]
    unit = DISPLAY_UNIT.get(type_name)
    return f"1 {unit}" if unit else "1"


def _comment_above(text: str, line: int) -> list[str]:
    lines = text.splitlines()
    out: list[str] = []
    k = line - 2
    while k >= 0 and lines[k].lstrip().startswith("#"):
        out.insert(0, lines[k].lstrip()[1:].strip())
        k -= 1
    return out


def _span_text(src: Any, node: Any) -> str:
    lines = src.text.splitlines()
    sp = node.span
    if sp.line == sp.end_line:
        return lines[sp.line - 1][sp.column - 1:sp.end_column - 1].strip()
    first = lines[sp.line - 1][sp.column - 1:]
    mid = lines[sp.line:sp.end_line - 1]
    last = lines[sp.end_line - 1][:sp.end_column - 1]
    return " ".join(x.strip() for x in [first, *mid, last])


def procedures() -> list[ProcedureInfo]:
    """Every procedure of every installed plugin, sorted by id.

    Raises
    ------
    ConfigError
        A plugin is broken (one line naming it).
    """
    from .catalogue import PARAM_TYPES
    from .check.library import stdlib
    from .estimates import estimator
    from .plugins import procedure_plugins

    owner = {}
    for plugin in procedure_plugins():
        for name, _ in plugin.plan_files():
            owner[name] = plugin.name
    procs, _problems = stdlib()
    out = []
    for pid, d in procs.items():
        p, src = d.proc, d.source
        comments = _comment_above(src.text, p.span.line)
        spec = None
        if p.estimator:
            try:
                spec = estimator(p.estimator)
            except KeyError:
                spec = None
        doc = plain(inspect.cleandoc(spec.doc)) if spec is not None else ""
        found = _TEXTBOOK.search(" ".join(comments)) or _TEXTBOOK.search(doc)
        title = next((c for c in comments if not _TEXTBOOK.match(c)), "") if comments else ""
        if not title and spec is not None:
            title = plain(spec.summary)
        params = []
        from .check.library_file import _axes_used

        used = _axes_used(p.body)
        for prm in p.params:
            kind = "equipment" if prm.type.name in PARAM_TYPES else "value"
            params.append({"name": prm.name, "type": prm.type.name, "kind": kind,
                           "axes": used.get(prm.name, 1),
                           "default": _span_text(src, prm.default) if prm.default else None,
                           "what": PARAM_TYPES[prm.type.name].what if kind == "equipment"
                           else ""})
        outputs = {o.name: o.unit for o in p.outputs}
        if spec is not None:  # the estimator may give more than the plan declares
            outputs.update({k: v for k, v in spec.outputs.items() if k not in outputs})
        out.append(ProcedureInfo(pid, title, found.group(1).strip() if found else "",
                                 owner.get(src.name, ""), src.name, p.span.line, p.estimator,
                                 params, outputs, doc))
    return sorted(out, key=lambda x: x.id)


def estimators_without_plan(procs: list[ProcedureInfo]) -> list[dict[str, Any]]:
    """Registered estimators no plan names (usable with ``inertest estimate`` and in methods)."""
    from .estimates import estimator, estimator_ids

    used = {p.estimator for p in procs}
    out = []
    for eid in estimator_ids():
        if eid in used:
            continue
        spec = estimator(eid)
        found = _TEXTBOOK.search(spec.doc)
        out.append({"id": eid, "title": plain(spec.summary), "kind": spec.kind,
                    "textbook": found.group(1).strip() if found else "",
                    "outputs": dict(spec.outputs), "module": spec.module})
    return out


def stats_functions() -> list[dict[str, Any]]:
    """The public functions of every plugin's ``stats`` module (``stats.<name>``)."""
    from .plugins import procedure_plugins

    out = []
    for plugin in procedure_plugins():
        try:
            mod = importlib.import_module(f"{plugin.module}.stats")
        except ImportError:
            continue
        names = getattr(mod, "__all__", None) or [n for n, f in vars(mod).items()
                                                  if inspect.isfunction(f)
                                                  and f.__module__ == mod.__name__]
        for n in sorted(names):
            f = getattr(mod, n, None)
            if not inspect.isfunction(f) or n.startswith("_"):
                continue
            doc = plain(inspect.getdoc(f) or "")
            para = " ".join(doc.split("\n\n")[0].split())
            m = re.search(r"[.](\s+(?=[A-Z(])|$)", para)
            first = para[:m.start() + 1] if m else para
            try:
                sig = str(inspect.signature(f)).replace("'", "")
            except (TypeError, ValueError):
                sig = "(...)"
            out.append({"id": f"stats.{n}", "plugin": plugin.name, "signature": f"stats.{n}{sig}",
                        "summary": first, "doc": doc})
    return out


def find(id_: str) -> tuple[str, Any] | None:
    """``("procedure", ProcedureInfo)``, ``("estimator", dict)`` or ``("stats", dict)``."""
    procs = procedures()
    for p in procs:
        if p.id == id_:
            return "procedure", p
    for e in estimators_without_plan(procs):
        if e["id"] == id_:
            return "estimator", e
    for s in stats_functions():
        if s["id"] == id_ or s["id"] == f"stats.{id_}":
            return "stats", s
    return None

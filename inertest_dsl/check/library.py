"""Procedure library: the plans of the procedure plugins (the stdlib is one), the method's own,
and ``use`` files."""

from __future__ import annotations

import functools
import pickle
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from .. import ast as A
from ..errors import ConfigError
from ..estimates import estimator
from ..parse import parse_method
from .. import plugins as _plugins
from ..plugins import ProcedurePlugin
from ..source import DiagnosticSink, SourceText
from ..units import UnitError, unit_info


_FORMAT = 2  # of the stored library (in its cache key): one pickle per procedure


@dataclass(frozen=True)
class ProcedureDef:
    proc: A.Procedure
    source: SourceText


def procedure_plugins() -> tuple[ProcedurePlugin, ...]:
    """The plugins whose plans make the library (located, not imported: see plugins.py)."""
    return _plugins.located_plugins()


def _plugin_plans() -> list[tuple[ProcedurePlugin, str, str]]:
    """(plugin, display name, text) of every plan file of every installed procedure plugin."""
    return _plugin_plans_of(procedure_plugins())


def _plugin_plans_of(plugins) -> list[tuple[ProcedurePlugin, str, str]]:
    out = []
    for plugin in plugins:
        for name, path in plugin.plan_files():
            try:
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as e:
                raise ConfigError(f"procedure plugin '{plugin.name}' ({plugin.package}): cannot "
                                  f"read plan {path}: {getattr(e, 'strerror', None) or e}") from None
            out.append((plugin, name, text))
    return out


def _same_unit(declared: str, registered: str) -> bool:
    if declared.replace(" ", "") == registered.replace(" ", ""):
        return True
    try:
        a, b = unit_info(declared), unit_info(registered)
    except UnitError:
        return False
    return a.dims == b.dims and abs(a.factor - b.factor) <= 1e-12 * abs(b.factor) \
        and a.offset == b.offset


def cross_check(proc: A.Procedure, src: SourceText, plugin: ProcedurePlugin) -> None:
    """A plugin plan's ``estimator`` and ``outputs`` against the registered estimator.

    Raises
    ------
    ConfigError
        The estimator is not registered, or an output is missing from it or has another unit;
        the message names the plan (file:line), the procedure and the estimator's module.
    """
    if not proc.estimator:
        return
    where = f"{src.name}:{proc.span.line}: procedure {proc.id} (plugin '{plugin.name}', " \
            f"{plugin.package})"
    try:
        spec = estimator(proc.estimator)
    except KeyError:
        raise ConfigError(f"{where} names estimator '{proc.estimator}', which no installed "
                          "plugin registers") from None
    for out in proc.outputs:
        if out.name not in spec.outputs:
            raise ConfigError(f"{src.name}:{out.span.line}: procedure {proc.id} declares output "
                              f"'{out.name}', but estimator '{spec.id}' ({spec.module}) has no "
                              f"such output (it has: {', '.join(spec.outputs)})")
        if not _same_unit(out.unit, spec.outputs[out.name]):
            raise ConfigError(f"{src.name}:{out.span.line}: procedure {proc.id} declares output "
                              f"'{out.name}' in '{out.unit}', but estimator '{spec.id}' "
                              f"({spec.module}) gives it in '{spec.outputs[out.name]}'")


class StoredLibrary(Mapping):
    """Procedure id -> :class:`ProcedureDef`, each unpickled from the user cache when first
    looked up: a check calls a few of the library's procedures, and unpickling all of them was
    a twentieth of a warm ``inertest check``."""

    def __init__(self, blobs: dict[str, bytes]) -> None:
        self._blobs = blobs
        self._defs: dict[str, ProcedureDef] = {}

    def __getitem__(self, pid: str) -> ProcedureDef:
        got = self._defs.get(pid)
        if got is None:
            got = self._defs[pid] = pickle.loads(self._blobs[pid])
        return got

    def __iter__(self) -> Iterator[str]:
        return iter(self._blobs)

    def __len__(self) -> int:
        return len(self._blobs)

    def __contains__(self, pid: object) -> bool:
        return pid in self._blobs


@functools.lru_cache(maxsize=1)
def stdlib() -> tuple[Mapping[str, ProcedureDef], tuple]:
    """Parsed procedures of every installed procedure plugin (the stdlib is one) by id, and any
    diagnostics of the plan files themselves.

    Raises
    ------
    ConfigError
        A plugin is broken: it cannot be imported, its plans declare outputs its estimators do
        not produce, or two plugins define the same procedure id.
    """
    plugins = procedure_plugins()
    key = _library_key(plugins)
    if key is not None:
        from .. import user_cache

        found = user_cache.load("library", key)
        if isinstance(found, tuple) and len(found) == 2 and isinstance(found[0], dict):
            return StoredLibrary(found[0]), found[1]
    procs: dict[str, ProcedureDef] = {}
    owner: dict[str, str] = {}
    problems = []
    for plugin, name, text in _plugin_plans_of(plugins):
        src = SourceText(name, text)
        sink = DiagnosticSink(src)
        m = parse_method(src, sink)
        problems.extend(sink.items)
        if m is None:
            continue
        for p in m.procedures:
            if p.id in procs:
                raise ConfigError(f"procedure {p.id} is defined twice: {owner[p.id]} and "
                                  f"{name}:{p.span.line} (plugin '{plugin.name}')")
            cross_check(p, src, plugin)
            procs[p.id] = ProcedureDef(p, src)
            owner[p.id] = f"{name}:{p.span.line}"
    if key is not None:
        from .. import user_cache

        blobs = {pid: pickle.dumps(d, protocol=pickle.HIGHEST_PROTOCOL) for pid, d in procs.items()}
        user_cache.store("library", key, (blobs, tuple(problems)))
    return procs, tuple(problems)


def _library_key(plugins: tuple[ProcedurePlugin, ...]) -> str | None:
    """Cache key of the parsed, cross-checked library: the plugins' files (plans and
    estimator modules), the front end's own files and the grammar; None: do not cache."""
    from importlib.util import find_spec

    from .. import user_cache
    from ..parse import grammar_text

    key = _plugins.plugins_fingerprint(plugins)
    if key is None:
        return None
    try:
        spec = find_spec("lark")
        lark_files = user_cache.files_fingerprint([spec.origin]) if spec and spec.origin else []
    except (ImportError, ValueError):
        lark_files = []
    return user_cache.key_of("library", _FORMAT, key, grammar_text(), lark_files)


def load_uses(method: A.Method, src: SourceText, sink: DiagnosticSink) -> dict[str, ProcedureDef]:
    """Procedures from ``use "file.itm"`` imports, confined to the method's directory tree."""
    out: dict[str, ProcedureDef] = {}
    root = Path(src.name).resolve().parent
    for use in method.uses:
        if not use.is_path:
            if use.target not in ("stdlib",):
                sink.error("E290", f"unknown library '{use.target}': only 'stdlib' or a file path "
                                   "can be used", use.span)
            continue
        path = (root / use.target).resolve()
        if root not in path.parents and path != root:
            sink.error("E290", f"'{use.target}' is outside the method's root {root}; imports must "
                               "stay inside the method's folder", use.span)
            continue
        if not path.is_file():
            sink.error("E290", f"imported file '{use.target}' not found (looked for {path})",
                       use.span)
            continue
        try:
            isrc = SourceText.from_path(path)
        except OSError as e:  # not UTF-8, too large ...
            sink.error("E290", f"cannot read imported file '{use.target}': {e.strerror}", use.span)
            continue
        m = parse_method(isrc, sink)
        if m is None:
            continue
        for p in m.procedures:
            out[p.id] = ProcedureDef(p, isrc)
    return out

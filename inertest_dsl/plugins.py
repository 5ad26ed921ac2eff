"""Procedure plugins: packages that add procedures (plans + estimators) to inertest.

A plugin is a distribution that declares an entry point in the group ``inertest.procedures``
naming a module::

    [project.entry-points."inertest.procedures"]
    acme = "acme_procs"

Importing the module registers its estimators (:func:`inertest_dsl.estimates.register_estimator`),
or, when it defines a function ``register()``, calling that does (the loader calls it after the
import; the stdlib does this so that importing one of its modules stays cheap); its attribute ``PLANS`` names the folder of ``.itm`` plans (relative to the module's directory,
or absolute). The standard library registers the same way (``stdlib = "stdlib_procedures"``).

Discovery is lazy (the first estimator or procedure look-up), happens once and is cached. An
entry point that cannot be imported, or a module without ``PLANS``, is a broken install: a
one-line :class:`~inertest_dsl.errors.ConfigError` naming the entry point and its package.

Checking a method needs the plan files but not the estimators, and importing every estimator
module (scipy among them) costs most of a second: :func:`located_plugins` finds the plan folder
without importing the module when ``PLANS`` is a string literal in the module's source, and
:func:`estimator_modules` remembers (in the user cache, keyed by the plugins' files) which
module registers which estimator, so that a look-up imports only that module.
"""

from __future__ import annotations

import ast
import functools
import importlib
import importlib.util
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from types import ModuleType

from .errors import ConfigError

GROUP = "inertest.procedures"


@dataclass(frozen=True)
class ProcedurePlugin:
    """One loaded procedure plugin.

    Attributes
    ----------
    name : str
        Entry-point name (``stdlib``).
    module : str
        Module named by the entry point (``stdlib_procedures``).
    package : str
        Distribution that declares the entry point, with its version (``inertest 0.1.0``).
    plans : Path or None
        Folder of the plugin's ``.itm`` plans (None: estimators only).
    """

    name: str
    module: str
    package: str
    plans: Path | None

    def plan_files(self) -> list[tuple[str, Path]]:
        """(display name, path) of each ``.itm`` plan, sorted; display names are
        ``<module path>/<folder>/<file>`` (``stdlib_procedures/plans/thermal.itm``)."""
        if self.plans is None:
            return []
        base = self.module.replace(".", "/")
        return [(f"{base}/{self.plans.name}/{p.name}", p)
                for p in sorted(self.plans.glob("*.itm"), key=lambda p: p.name)]


def _package_of(ep: metadata.EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    return f"{dist.metadata['Name']} {dist.version}" if dist is not None else "an unknown package"


def _plan_folder(ep: metadata.EntryPoint, mod: ModuleType, package: str) -> Path | None:
    where = f"procedure plugin '{ep.name}' ({ep.value}, package {package})"
    if not hasattr(mod, "PLANS"):
        raise ConfigError(f"{where}: the module defines no PLANS (its .itm plan folder; "
                          "PLANS = None for estimators only)")
    if mod.PLANS is None:
        return None
    folder = Path(mod.PLANS)
    if not folder.is_absolute():
        origin = getattr(mod, "__file__", None)
        if origin is None:
            raise ConfigError(f"{where}: PLANS = {str(mod.PLANS)!r} is relative but the module "
                              "has no file to resolve it against")
        folder = Path(origin).resolve().parent / folder
    if not folder.is_dir():
        raise ConfigError(f"{where}: plan folder {folder} does not exist")
    return folder


def _load(ep: metadata.EntryPoint) -> ProcedurePlugin:
    package = _package_of(ep)
    modname = ep.value.split(":", 1)[0].strip()
    try:
        mod = importlib.import_module(modname)
        register = getattr(mod, "register", None)
        if callable(register):  # a plugin that defers its estimator imports
            register()
    except Exception as e:  # a broken install, not a user mistake: say which package
        reason = f"{type(e).__name__}: {e}".replace("\n", " ")
        raise ConfigError(f"procedure plugin '{ep.name}' (module {modname}, package {package}) "
                          f"cannot be imported: {reason}") from None
    return ProcedurePlugin(ep.name, modname, package, _plan_folder(ep, mod, package))


@functools.lru_cache(maxsize=1)
def procedure_plugins() -> tuple[ProcedurePlugin, ...]:
    """Every installed procedure plugin, imported (estimators registered), once.

    Raises
    ------
    ConfigError
        An entry point cannot be imported or names no plan folder; two plugins share a name.
    """
    return tuple(_load(ep) for ep in _entry_points())


def _entry_points() -> list[metadata.EntryPoint]:
    """The group's entry points by name; the same plugin visible twice on sys.path once."""
    chosen: dict[str, metadata.EntryPoint] = {}
    for ep in sorted(metadata.entry_points(group=GROUP), key=lambda e: e.name):
        first = chosen.get(ep.name)
        if first is None:
            chosen[ep.name] = ep
        elif first.value != ep.value:
            raise ConfigError(f"two procedure plugins are named '{ep.name}': {first.value} "
                              f"({_package_of(first)}) and {ep.value} ({_package_of(ep)})")
    return list(chosen.values())


def _module_file(modname: str) -> Path | None:
    """The source file of ``modname`` (a package's ``__init__.py``) without importing it."""
    if "." in modname:  # find_spec would import the parent packages
        return None
    try:
        spec = importlib.util.find_spec(modname)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin or not spec.has_location or \
            not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin)


def _literal_plans(origin: Path) -> tuple[bool, str | None]:
    """(found, value) of a top-level ``PLANS = "..."`` (or ``None``) in the module's source."""
    try:
        tree = ast.parse(origin.read_text("utf-8"))
    except (OSError, SyntaxError, UnicodeDecodeError, ValueError):
        return False, None
    found: tuple[bool, str | None] = (False, None)
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) and node.value is not None else []
        if any(isinstance(t, ast.Name) and t.id == "PLANS" for t in targets):
            v = node.value
            if isinstance(v, ast.Constant) and (v.value is None or isinstance(v.value, str)):
                found = (True, v.value)
            else:
                found = (False, None)  # computed: only importing the module tells
    return found


def _locate(ep: metadata.EntryPoint) -> ProcedurePlugin | None:
    """The plugin of ``ep`` without importing its module, or ``None`` when that is not possible
    (the module then has to be imported, with the diagnostics of :func:`_load`)."""
    modname = ep.value.split(":", 1)[0].strip()
    origin = _module_file(modname)
    if origin is None:
        return None
    found, plans = _literal_plans(origin)
    if not found:
        return None
    if plans is None:
        return ProcedurePlugin(ep.name, modname, _package_of(ep), None)
    folder = Path(plans)
    if not folder.is_absolute():
        folder = origin.resolve().parent / folder
    if not folder.is_dir():
        return None
    return ProcedurePlugin(ep.name, modname, _package_of(ep), folder)


@functools.lru_cache(maxsize=1)
def located_plugins() -> tuple[ProcedurePlugin, ...]:
    """Every installed procedure plugin, with its plan folder, importing only the plugins whose
    ``PLANS`` is not a literal in their source (the estimators are not registered by this).

    Raises
    ------
    ConfigError
        As :func:`procedure_plugins`, for the plugins that have to be imported.
    """
    if procedure_plugins.cache_info().currsize:  # already imported: the same answer
        return procedure_plugins()
    return tuple(_locate(ep) or _load(ep) for ep in _entry_points())


def _plugin_files(plugin: ProcedurePlugin) -> list[Path] | None:
    """The source and plan files a plugin's estimators and plans come from (None: unknown)."""
    origin = _module_file(plugin.module.split(".")[0])
    if origin is None:
        return None
    from .user_cache import tree_files

    root = origin.parent if origin.name == "__init__.py" else origin
    files = tree_files(root, (".py", ".itm")) if root.is_dir() else [root]
    if plugin.plans is not None and not str(plugin.plans).startswith(str(root)):
        files += tree_files(plugin.plans, (".itm",))
    return files


def plugins_fingerprint(plugins: tuple[ProcedurePlugin, ...]) -> str | None:
    """A key that changes when a plugin, or a file of it, changes; None when a plugin's files
    cannot be found (then nothing derived from them is cached)."""
    from . import user_cache

    parts = []
    for p in plugins:
        files = _plugin_files(p)
        if files is None:
            return None
        parts.append((p.name, p.module, p.package, str(p.plans),
                      user_cache.files_fingerprint(files)))
    core = Path(__file__).resolve().parent
    parts.append(user_cache.files_fingerprint(user_cache.tree_files(core, (".py", ".lark"))))
    return user_cache.key_of("plugins", parts)


def estimator_modules() -> dict[str, str] | None:
    """Estimator id -> the module that registers it, as remembered for the installed plugins;
    None when not known (the first run after a plugin changed imports them all)."""
    try:
        key = plugins_fingerprint(located_plugins())
    except ConfigError:
        return None
    if key is None:
        return None
    from . import user_cache

    found = user_cache.load("estimators", key)
    return found if isinstance(found, dict) else None


def remember_estimator_modules(modules: dict[str, str]) -> None:
    """Store :func:`estimator_modules` after every plugin was imported."""
    try:
        key = plugins_fingerprint(procedure_plugins())
    except ConfigError:
        return
    if key is not None:
        from . import user_cache

        user_cache.store("estimators", key, dict(modules))


def plugin_of_module(module: str) -> ProcedurePlugin | None:
    """The loaded plugin whose module is ``module`` or one of its parents."""
    for p in procedure_plugins():
        if module == p.module or module.startswith(p.module + "."):
            return p
    return None


__all__ = ["GROUP", "ProcedurePlugin", "procedure_plugins", "located_plugins", "plugin_of_module",
           "estimator_modules"]

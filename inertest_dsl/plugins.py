"""Procedure plugins: packages that add procedures (plans + estimators) to inertest.

A plugin is a distribution that declares an entry point in the group ``inertest.procedures``
naming a module::

    [project.entry-points."inertest.procedures"]
    acme = "acme_procs"

Importing the module registers its estimators (:func:`inertest_dsl.estimates.register_estimator`);
its attribute ``PLANS`` names the folder of ``.itm`` plans (relative to the module's directory,
or absolute). The standard library registers the same way (``stdlib = "stdlib_procedures"``).

Discovery is lazy (the first estimator or procedure look-up), happens once and is cached. An
entry point that cannot be imported, or a module without ``PLANS``, is a broken install: a
one-line :class:`~inertest_dsl.errors.ConfigError` naming the entry point and its package.
"""

from __future__ import annotations

import functools
import importlib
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
    chosen: dict[str, metadata.EntryPoint] = {}
    for ep in sorted(metadata.entry_points(group=GROUP), key=lambda e: e.name):
        first = chosen.get(ep.name)
        if first is None:
            chosen[ep.name] = ep
        elif first.value != ep.value:  # the same plugin visible twice on sys.path is fine
            raise ConfigError(f"two procedure plugins are named '{ep.name}': {first.value} "
                              f"({_package_of(first)}) and {ep.value} ({_package_of(ep)})")
    out = [_load(ep) for ep in chosen.values()]
    return tuple(out)


def plugin_of_module(module: str) -> ProcedurePlugin | None:
    """The loaded plugin whose module is ``module`` or one of its parents."""
    for p in procedure_plugins():
        if module == p.module or module.startswith(p.module + "."):
            return p
    return None


__all__ = ["GROUP", "ProcedurePlugin", "procedure_plugins", "plugin_of_module"]

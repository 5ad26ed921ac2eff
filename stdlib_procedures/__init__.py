"""inertest standard library: a procedure plugin like any other (entry point ``stdlib`` in the
group ``inertest.procedures``). ``PLANS`` is the folder of its ``.itm`` plans; :func:`register`
(which the plugin loader calls) imports every public module of the package, each registering
its estimators, so that importing the package alone (to check a method) stays cheap."""

from __future__ import annotations

PLANS = "plans"


def register() -> None:
    """Import every public module of the package (their import registers the estimators)."""
    import importlib
    import pkgutil

    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{__name__}.{info.name}")

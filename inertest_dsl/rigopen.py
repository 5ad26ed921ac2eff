"""Opening a rig: factories found through the entry-point group ``inertest.rigs``.

A rig package (the shipped ``rigs`` or a third party's) declares, in its ``pyproject.toml``::

    [project.entry-points."inertest.rigs"]
    myrig = "my_package.rig:open_rig"

where ``open_rig`` is a :class:`RigFactory`. :func:`open_rig` picks the factory by ``path``
(``auto`` follows the rig file: drivers when every device has a driver binding, else the FMU
models) and returns a :class:`~inertest_dsl.rig.Rig`. The core never imports a rig package
itself: entry points are loaded only here, when a rig is opened.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path
import inspect
from typing import Any, Callable, Collection, Mapping, Protocol

import numpy as np

from .errors import ConfigError, InertestError
from .rig import Rig
from .rigfile import RigFile, load_rig

GROUP = "inertest.rigs"

OnMount = Callable[[str, np.ndarray], None]


class RigFactory(Protocol):
    """Builds a bound rig from a rig file (what an ``inertest.rigs`` entry point names).

    Parameters
    ----------
    rigfile : RigFile
        The loaded, validated rig file.
    seed : int, optional
        Noise seed of a simulated rig (ignored by real equipment).
    truth_file : str, optional
        Truth TOML overriding the rig file's (simulated rigs only).
    time_scale : float
        Clock scale of a driver rig against an accelerated simulator lab.
    build : bool
        Build missing models first (FMU rig).
    on_mount : callable, optional
        ``on_mount(fixture_role, C_b_p)`` called on every remount (a virtual operator).
    devices : collection of str, optional
        The devices the run's plan binds. A factory that declares this keyword may leave other
        devices closed (the FMU rig does not instantiate an unbound DUT); it must open at least
        these. Factories without it are called without it.
    """

    def __call__(self, rigfile: RigFile, *, seed: int | None = None,
                 truth_file: str | None = None, time_scale: float = 1.0, build: bool = True,
                 on_mount: OnMount | None = None,
                 devices: Collection[str] | None = None) -> Rig: ...


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=GROUP)}


def _load(ep: metadata.EntryPoint) -> RigFactory:
    package = ep.dist.name if ep.dist is not None else ep.value.split(":")[0]
    try:
        factory = ep.load()
    except Exception as e:  # a broken plugin is a configuration problem, not a traceback
        raise ConfigError(f"rig '{ep.name}' of package '{package}' cannot be loaded "
                          f"({ep.value}): {type(e).__name__}: {e}") from None
    if not callable(factory):
        raise ConfigError(f"rig '{ep.name}' of package '{package}': {ep.value} is not callable")
    return factory


def _accepts(factory: Callable[..., Any], name: str) -> bool:
    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False
    return name in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def rig_factories() -> dict[str, RigFactory]:
    """Every installed rig factory by name (group ``inertest.rigs``), loaded."""
    return {name: _load(ep) for name, ep in sorted(_entry_points().items())}


def resolve_path(rigfile: RigFile, path: str = "auto") -> str:
    """The factory name ``path`` stands for: ``auto`` -> ``drivers`` when every device has a
    driver binding, else ``fmu``; any other name is returned as given."""
    if path != "auto":
        return path
    has_driver = [d.driver is not None for d in rigfile.devices.values()]
    return "drivers" if has_driver and all(has_driver) else "fmu"


def open_rig(rigfile: RigFile | str | Path, path: str = "auto", *, seed: int | None = None,
             truth_file: str | None = None, time_scale: float = 1.0, build: bool = True,
             on_mount: OnMount | None = None,
             devices: Collection[str] | None = None,
             truth: Mapping[str, Mapping[str, float]] | None = None) -> Rig:
    """Open the rig a rig file describes, through the factory registered for ``path``.

    Parameters
    ----------
    rigfile : RigFile, str or Path
        A loaded rig file or its path.
    path : str
        ``auto``, ``fmu``, ``drivers``, ``fake`` or any installed ``inertest.rigs`` name.
    seed, truth_file, time_scale, build, on_mount, devices :
        Passed to the factory (see :class:`RigFactory`); ``devices`` only to a factory that
        declares it.
    truth : mapping, optional
        Model parameters per device over the truth files (a simulated rig that declares
        ``truth``; any other rig is a ConfigError).

    Returns
    -------
    Rig
        The bound rig; the caller closes it (``rig.close()``).

    Raises
    ------
    ConfigError
        No factory of that name, a factory that cannot be imported, or one that does not
        return a :class:`~inertest_dsl.rig.Rig` (one line, naming the package).
    """
    rf = rigfile if isinstance(rigfile, RigFile) else load_rig(rigfile)
    name = resolve_path(rf, path)
    eps = _entry_points()
    if name not in eps:
        known = ", ".join(sorted(eps)) or "none: is inertest installed (pip install -e .)?"
        raise ConfigError(f"no rig '{name}' in entry-point group '{GROUP}' (installed: {known})")
    ep = eps[name]
    factory = _load(ep)
    kw: dict[str, Any] = {}
    if devices is not None and _accepts(factory, "devices"):
        kw["devices"] = frozenset(devices)
    if truth is not None:
        if not _accepts(factory, "truth"):
            raise ConfigError(f"rig '{name}' takes no injected truth (only a simulated rig "
                              f"whose factory declares 'truth' does)")
        kw["truth"] = truth
    rig: Any = factory(rf, seed=seed, truth_file=truth_file, time_scale=time_scale, build=build,
                       on_mount=on_mount, **kw)
    if not isinstance(rig, Rig):
        missing = [m for m in ("clock", "device", "safe_state", "close", "mount", "ambient",
                               "guard_temperature", "simulated", "truth", "equipment",
                               "transactions") if not hasattr(rig, m)]
        try:
            rig.close()
        except (InertestError, AttributeError):
            pass
        package = ep.dist.name if ep.dist is not None else ep.value
        raise ConfigError(f"rig '{name}' of package '{package}' returned a "
                          f"{type(rig).__name__} that is not a Rig (missing: "
                          f"{', '.join(missing)})")
    return rig

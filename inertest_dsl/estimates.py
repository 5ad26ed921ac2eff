"""Estimates with uncertainties and the estimator registry.

An estimator is a pure function from a table of readings (one row per averaged record step,
SI floats) to an :class:`Estimate`. Procedure plugins (the standard library among them, see
:mod:`inertest_dsl.plugins`) register them by procedure id.

Rows are plain mappings. Column conventions (shared by the executor and ``inertest estimate``):

* tags of the record step as written in the method (``angle`` rad, ``mounting`` "A", ``rate``
  rad/s, ``T`` K ...);
* the channel means in native output units (``u`` for a single accelerometer, ``accel_x``,
  ``accel_y``, ``accel_z`` and ``gyro_x`` ... for triads) and ``<channel>_u``, the standard
  uncertainty of each mean;
* the nominal kinematics of the window when the rig knows them: ``f_x, f_y, f_z`` (specific
  force in body axes, m/s^2, site gravity) and ``omega_x, omega_y, omega_z`` (mean inertial rate
  in body axes, rad/s, Earth rate included), ``T_dut`` (K), ``t`` (s, window start).
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .errors import ConfigError

Row = Mapping[str, Any]


@dataclass(frozen=True)
class ParameterEstimate:
    """One estimated parameter as an uncertainty record.

    Attributes
    ----------
    name : str
        Canonical name (``scale_factor_x``).
    value, u : float
        Value and standard uncertainty (k = 1), SI units.
    unit : str
        SI unit of ``value`` as a pint-parsable string (``V/(m/s^2)``).
    dof : float or None
        Degrees of freedom of ``u`` (None = infinite or unknown).
    flags : tuple of str
        ``not_significant`` (|value| < 2u) and procedure-specific flags.
    """

    name: str
    value: float
    u: float
    unit: str = ""
    dof: float | None = None
    flags: tuple[str, ...] = ()

    @property
    def U(self) -> float:  # noqa: N802 - the metrological symbol
        """Expanded uncertainty, k = 2."""
        return 2.0 * self.u

    @property
    def k95(self) -> float:
        """Coverage factor of a 95 % interval for ``dof``: Student's t_0.975(dof), 1.96 for
        infinite or unknown dof (the GUM interval is value +- k95 u)."""
        if self.dof is None or not math.isfinite(self.dof) or self.dof <= 0:
            return 1.959963984540054
        from scipy import stats

        return float(stats.t.ppf(0.975, self.dof))


@dataclass(frozen=True)
class Estimate:
    """The result of one estimator call.

    Attributes
    ----------
    procedure : str
        Procedure id (``accel.tumble_2pos``).
    parameters : mapping of str to ParameterEstimate
        Every output, by canonical name.
    covariance : ndarray or None
        Covariance of ``cov_names`` (SI units).
    residuals : ndarray
        Residual per reading (native units), empty for derived estimators.
    flags, warnings : tuple of str
        Result-level flags (``polarity_reversed``) and human-readable warnings.
    """

    procedure: str
    parameters: Mapping[str, ParameterEstimate]
    covariance: np.ndarray | None = None
    cov_names: tuple[str, ...] = ()
    residuals: np.ndarray = field(default_factory=lambda: np.zeros(0))
    flags: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    extra: Mapping[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> ParameterEstimate:
        return self.parameters[name]

    @property
    def residual_rms(self) -> float:
        r = np.asarray(self.residuals, dtype=float).ravel()
        return float(np.sqrt(np.mean(r**2))) if r.size else 0.0


@dataclass(frozen=True)
class Column:
    """One input column of an estimator (a tag, a channel mean, its uncertainty ...).

    Attributes
    ----------
    description : str
        What the column holds, for ``inertest estimate ID --help``.
    dimension : str or None
        Physical dimension of a numeric column (``angle``, ``acceleration``, ``voltage``,
        ``dimensionless``; ``channel`` = the DUT's output unit, see the ``unit`` parameter;
        ``any`` = a number in any unit, converted to SI); None for a text column
        (``mounting``, ``axis``).
    required : bool
        The estimator cannot run without it (alternatives are named in the description).
    """

    description: str
    dimension: str | None = None
    required: bool = False


@dataclass(frozen=True)
class Param:
    """One keyword parameter of an estimator.

    Attributes
    ----------
    description : str
        What it sets, with its default, for ``inertest estimate ID --help``.
    dimension : str or None
        Dimension of a numeric parameter (``acceleration``, ``angle``, ``temperature``,
        ``temperature_difference``, ``dimensionless``); None: taken from the function's
        signature and a ``[unit]`` in the description.
    """

    description: str
    dimension: str | None = None


@dataclass(frozen=True)
class EstimateInput:
    """An earlier estimate an estimator takes as input (chaining: ``rates: gyr``).

    Attributes
    ----------
    description : str
        What the input supplies, for ``--help`` and diagnostics.
    needs : tuple of str
        Outputs the referenced estimate must have (checked when the method is checked).
    required : bool
        The estimator refuses to run without it.
    units : mapping of str to str
        SI unit of needed outputs whose dimension must match (``V/(rad/s)``: a gyro S, not
        an accelerometer K of the same name).
    """

    description: str
    needs: tuple[str, ...] = ()
    required: bool = True
    units: Mapping[str, str] = field(default_factory=dict)


def _column(value: str | Column) -> Column:
    return value if isinstance(value, Column) else Column(str(value))


def _param(value: str | Param) -> Param:
    return value if isinstance(value, Param) else Param(str(value))


@dataclass(frozen=True)
class EstimatorSpec:
    """A registered estimator.

    Attributes
    ----------
    id : str
        The procedure id (``accel.tumble_2pos``).
    func : callable
        ``func(rows, **params) -> Estimate``; for derived estimators (``thermal.*``) the first
        argument is a sequence of ``(index, Estimate)`` pairs (index: e.g. temperature K), for
        series estimators (``stats.allan_variance``) a list of :class:`Series`.
    outputs : mapping of str to str
        Output name -> SI unit string; cross-checked against each plan's ``outputs`` block.
    columns : mapping of str to Column
        CSV input columns (a plain description string registers a text column of unknown
        dimension), for ``inertest estimate ID --help`` and the CSV reader's unit check.
    params : mapping of str to Param
        Keyword parameters (a plain description string is accepted: its dimension is then read
        from a ``[unit]`` in it).
    design : callable or None
        ``design(rows, **params) -> (A, names)`` for the nominal plan (observability check).
    kind : str
        ``readings`` (rows of readings), ``derived`` (earlier estimates) or ``series`` (the raw
        samples of the call's ``record ... as series`` steps, a list of :class:`Series`).
    advise : callable or None
        ``advise(call_params, rows) -> list``, called by ``inertest check`` with the call's
        plan parameters (SI) and its nominal rows: each string is a warning (W282) at the call,
        for plan choices the estimator can use but not well (a sweep too fast for a sharp peak);
        a ``(code, message, argument)`` tuple is that diagnostic at the argument (an ``E`` code:
        an error, for arguments the plan cannot run as given).
    watch : callable or None
        ``watch(rows, **params) -> str | None``, called after every reading of a running call:
        a reason stops the call's excitation (its remaining ``spin``, ``record``, ``wait`` ...
        steps are skipped; ``stop``, mounts, prompts and inner calls still run).
    inputs : mapping of str to EstimateInput
        Keyword parameters that take an earlier :class:`Estimate` (a result of the same method
        or of a previous run's ``results.json``); a plan declares them as ``name: estimate``.
    module : str
        The module that registered it (named in plugin diagnostics).
    """

    id: str
    func: Callable[..., Estimate]
    outputs: Mapping[str, str]
    columns: Mapping[str, Column] = field(default_factory=dict)
    params: Mapping[str, Param] = field(default_factory=dict)
    design: Callable[..., tuple[np.ndarray, Sequence[str]]] | None = None
    kind: str = "readings"
    inputs: Mapping[str, EstimateInput] = field(default_factory=dict)
    doc: str = ""
    module: str = ""
    watch: Callable[..., str | None] | None = None
    advise: Callable[..., list] | None = None

    @property
    def summary(self) -> str:
        """The docstring's first sentence on one line (at most about 100 characters)."""
        import re

        text = " ".join(self.doc.split())
        m = re.search(r"[.](\s+(?=[A-Z(])|$)", text)
        first = text[:m.start() + 1] if m else text
        return first if len(first) <= 100 else first[:first.rfind(" ", 0, 97)] + " …"


KINDS = ("readings", "derived", "series")


@dataclass(frozen=True)
class Series:
    """One uniformly sampled record handed to a ``series`` estimator (Allan variance, PSD).

    Attributes
    ----------
    t : ndarray
        Sample times, s.
    channels : mapping of str to ndarray
        Samples per channel, in the channel's native unit (``unit``).
    unit : str
        The channels' unit (``V``, or ``m/s^2`` for a CSV column given in SI).
    source : str
        Where the samples came from (``raw.h5 record 3``, ``noise.csv``), for diagnostics.
    tags, context : mapping
        The record step's tags (SI) and its context arrays (``T_dut`` K ...), when known.
    """

    t: np.ndarray
    channels: Mapping[str, np.ndarray]
    unit: str = "V"
    source: str = ""
    tags: Mapping[str, Any] = field(default_factory=dict)
    context: Mapping[str, np.ndarray] = field(default_factory=dict)


_REGISTRY: dict[str, EstimatorSpec] = {}


def register_estimator(id: str, *, outputs: Mapping[str, str],
                       columns: Mapping[str, str | Column] | None = None,
                       params: Mapping[str, str | Param] | None = None,
                       design: Callable[..., tuple[np.ndarray, Sequence[str]]] | None = None,
                       kind: str = "readings",
                       watch: Callable[..., str | None] | None = None,
                       inputs: Mapping[str, EstimateInput] | None = None,
                       advise: Callable[..., list] | None = None,
                       ) -> Callable[[Callable[..., Estimate]], Callable[..., Estimate]]:
    """Decorator: register ``func`` as the estimator ``id``.

    Plugins call it when their module is imported (see :mod:`inertest_dsl.plugins`). Registering
    an id that another module registered raises :class:`ConfigError`.
    """
    if kind not in KINDS:
        raise ValueError(f"estimator {id}: kind must be 'readings', 'derived' or 'series', not "
                         f"{kind!r}")

    def deco(func: Callable[..., Estimate]) -> Callable[..., Estimate]:
        module = getattr(func, "__module__", "") or ""
        old = _REGISTRY.get(id)
        if old is not None and old.module != module:
            raise ConfigError(f"estimator '{id}' is registered twice: by {old.module} and by "
                              f"{module}")
        _REGISTRY[id] = EstimatorSpec(id=id, func=func, outputs=dict(outputs),
                                      columns={k: _column(v) for k, v in (columns or {}).items()},
                                      params={k: _param(v) for k, v in (params or {}).items()},
                                      design=design, kind=kind, inputs=dict(inputs or {}),
                                      doc=(func.__doc__ or "").strip(), module=module,
                                      watch=watch, advise=advise)
        return func

    return deco


def estimator(id: str) -> EstimatorSpec:
    """The registered estimator ``id``.

    Imports only the module that registers it when the plugins' estimator modules are known
    (:func:`inertest_dsl.plugins.estimator_modules`), else every plugin.

    Raises
    ------
    KeyError
        No installed plugin registers ``id``.
    ConfigError
        A procedure plugin is broken (cannot be imported).
    """
    spec = _REGISTRY.get(id) or _import_for(id)
    if spec is not None:
        return spec
    _discover()
    return _REGISTRY[id]


def estimator_ids() -> list[str]:
    """Ids of every registered estimator, sorted."""
    from .plugins import estimator_modules, procedure_plugins

    if not procedure_plugins.cache_info().currsize:
        known = estimator_modules()
        if known is not None:
            return sorted(set(known) | set(_REGISTRY))
    _discover()
    return sorted(_REGISTRY)


def _import_for(id: str) -> EstimatorSpec | None:
    """Import the one module known to register ``id``; None when that is not known."""
    import importlib

    from .plugins import estimator_modules, procedure_plugins

    if procedure_plugins.cache_info().currsize:
        return None  # everything is imported already
    module = (estimator_modules() or {}).get(id)
    if module is None:
        return None
    try:
        importlib.import_module(module)
    except Exception:  # let the full discovery say what is broken
        return None
    return _REGISTRY.get(id)


def _discover() -> None:
    from .plugins import plugin_of_module, procedure_plugins, remember_estimator_modules

    first = not procedure_plugins.cache_info().currsize
    procedure_plugins()  # plugins import this module to register
    if first:
        remember_estimator_modules({k: v.module for k, v in _REGISTRY.items()
                                    if plugin_of_module(v.module) is not None})

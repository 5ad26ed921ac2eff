"""Estimates with uncertainties and the estimator registry.

An estimator is a pure function from a table of readings (one row per averaged record step,
SI floats) to an :class:`Estimate`. ``stdlib_procedures`` registers them by spec id.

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

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Row = Mapping[str, Any]


@dataclass(frozen=True)
class ParameterEstimate:
    """One estimated parameter as the uncertainty record of conventions §11.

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
class EstimatorSpec:
    """A registered estimator.

    Attributes
    ----------
    id : str
        The stdlib id.
    func : callable
        ``func(rows, **params) -> Estimate``; for derived estimators (``thermal.*``) the first
        argument is a mapping from the index value (e.g. temperature K) to an ``Estimate``.
    outputs : mapping of str to str
        Output name -> SI unit string; the checker cross-checks the ``.itm`` declaration.
    columns : mapping of str to str
        CSV input columns -> description with unit, for ``inertest estimate ID --help``.
    params : mapping of str to str
        Keyword parameters -> description with unit.
    design : callable or None
        ``design(rows, **params) -> (A, names)`` for the nominal plan (observability check).
    kind : str
        ``readings`` (rows of readings) or ``derived`` (mapping of earlier estimates).
    """

    id: str
    func: Callable[..., Estimate]
    outputs: Mapping[str, str]
    columns: Mapping[str, str] = field(default_factory=dict)
    params: Mapping[str, str] = field(default_factory=dict)
    design: Callable[..., tuple[np.ndarray, Sequence[str]]] | None = None
    kind: str = "readings"
    doc: str = ""


_REGISTRY: dict[str, EstimatorSpec] = {}


def register_estimator(id: str, *, outputs: Mapping[str, str], columns: Mapping[str, str] | None = None,
                       params: Mapping[str, str] | None = None,
                       design: Callable[..., tuple[np.ndarray, Sequence[str]]] | None = None,
                       kind: str = "readings") -> Callable[[Callable[..., Estimate]], Callable[..., Estimate]]:
    """Decorator: register ``func`` as the estimator ``id``."""

    def deco(func: Callable[..., Estimate]) -> Callable[..., Estimate]:
        _REGISTRY[id] = EstimatorSpec(id=id, func=func, outputs=dict(outputs),
                                      columns=dict(columns or {}), params=dict(params or {}),
                                      design=design, kind=kind, doc=(func.__doc__ or "").strip())
        return func

    return deco


def estimator(id: str) -> EstimatorSpec:
    """The registered estimator ``id`` (KeyError if unknown)."""
    _load_stdlib()
    return _REGISTRY[id]


def estimator_ids() -> list[str]:
    _load_stdlib()
    return sorted(_REGISTRY)


def _load_stdlib() -> None:
    import importlib

    try:
        importlib.import_module("stdlib_procedures")
    except ModuleNotFoundError:  # the core works without the stdlib (tests of the core alone)
        pass

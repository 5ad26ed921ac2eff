"""Exception hierarchy. User mistakes become diagnostics or one-line reasons, never tracebacks."""

from __future__ import annotations


class InertestError(Exception):
    """Base of every error inertest raises on purpose."""


class ConfigError(InertestError):
    """A rig file, truth file or data file is wrong. The message is one line naming file and key."""


class MethodCheckError(InertestError):
    """A method did not pass its checks; the diagnostics sink holds the located messages."""

    def __init__(self, message: str, diagnostics: object | None = None) -> None:
        super().__init__(message)
        self.diagnostics = diagnostics


class RigError(InertestError):
    """A rig (FMU or driver) failed a command.

    Attributes
    ----------
    rig, command, function, status : str
        Which rig, which inertest command, and (FMU/driver) the low-level function and status.
    """

    def __init__(self, message: str, *, rig: str = "", command: str = "", function: str = "",
                 status: str = "") -> None:
        super().__init__(message)
        self.rig, self.command, self.function, self.status = rig, command, function, status


class CapabilityError(RigError):
    """A commanded value lies outside a device's envelope (refused before anything is sent)."""


class InterlockError(RigError):
    """An interlock is open or tripped."""


class DeviceFault(RigError):
    """The device reported an error (e.g. from ``SYST:ERR?``)."""


class CommunicationError(RigError):
    """Transport failure: timeout, closed connection, garbage reply."""


class ProcedureError(InertestError):
    """An estimator cannot compute its result from the readings it was given."""


class RunAborted(InertestError):
    """A run stopped before its sequence finished (fault, operator abort, timeout)."""

"""inertest: a declarative test-method language and interpreter for inertial instruments.

The public Python API (imported lazily, so ``import inertest_dsl`` stays cheap)::

    import inertest_dsl as it

    res = it.check_file("method.itm", "rig.toml")          # diagnostics + plan
    run = it.run_method("method.itm", "rig.toml", dut={"serial": "SN1"}, out="runs")
    est = it.estimate("imu.accel_triad_8pos", rows, gravity=9.81)
    rec = it.read_run(run.folder)

See docs/api.md.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_API = {
    "check_file": "api", "run_method": "api", "estimate": "api", "open_rig": "api",
    "plan_devices": "api",
    "read_run": "api", "RunRecord": "records", "UsageError": "api",
    "Executor": "executor", "Operator": "operator", "RunResult": "runresult",
    "register_handler": "dispatch",
    "RunStart": "documents", "StepDone": "documents", "Reading": "documents",
    "PromptAnswered": "documents", "EstimateDone": "documents", "VerdictDone": "documents",
    "RunStop": "documents", "ResumeLog": "documents",
}

__all__ = sorted(_API) + ["__version__"]


def __getattr__(name: str) -> Any:
    mod = _API.get(name)
    if mod is None:
        raise AttributeError(f"module 'inertest_dsl' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__

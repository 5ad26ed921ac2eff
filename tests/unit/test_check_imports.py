"""``inertest check`` from a cold process imports no heavy module it does not call.

A cold start is mostly imports (bench/cold_start.py times it against ``import numpy``); this
test pins what makes that cheap without timing anything: a warm-cache check, as the console
script runs it, leaves none of the heavy libraries in ``sys.modules`` (scipy, matplotlib, h5py,
pint, the FMU and driver stacks, dask, the report renderer) and, of the standard procedure
library, only the estimator module of the procedure the method calls (for its observability)
and the private helpers that module needs.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

# what the console script does, then the loaded modules as the last line
CHILD = ("import json, sys\n"
         "from inertest_dsl.cli import main\n"
         "rc = main(sys.argv[1:])\n"
         "print(json.dumps({'rc': rc, 'modules': sorted(sys.modules)}))\n")

HEAVY = ("scipy", "matplotlib", "h5py", "pint", "fmpy", "pyvisa", "pymodbus", "dask",
         "distributed", "rich", "jinja2", "pandas", "rigs")
# the 8-position method calls imu.accel_triad_8pos, registered by stdlib_procedures.imu_accel
CALLED = {"stdlib_procedures", "stdlib_procedures.imu_accel", "stdlib_procedures.stats"}


def _check(repo_root, env, *rig) -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, "check",
                        "examples/methods/imu_accel_8pos.itm", *rig],
                       cwd=repo_root, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["rc"] == 0, p.stdout + p.stderr
    return out


@pytest.fixture(scope="module")
def warm_checks(repo_root, tmp_path_factory):
    env = dict(os.environ, INERTEST_CACHE_DIR=str(tmp_path_factory.mktemp("cache")))
    rig = ("--rig", "examples/rigs/virtual.toml")
    _check(repo_root, env, *rig)  # fills the user cache (parser, library, units, estimators)
    return {"with rig": _check(repo_root, env, *rig), "without rig": _check(repo_root, env)}


@pytest.mark.parametrize("case", ["with rig", "without rig"])
def test_warm_check_imports_no_heavy_module(warm_checks, case):
    mods = warm_checks[case]["modules"]
    heavy = sorted(m for m in mods if m.split(".")[0] in HEAVY)
    assert heavy == [], f"inertest check ({case}) imported {heavy}"


@pytest.mark.parametrize("case", ["with rig", "without rig"])
def test_warm_check_imports_only_the_called_estimator_module(warm_checks, case):
    std = {m for m in warm_checks[case]["modules"] if m.split(".")[0] == "stdlib_procedures"}
    public = {m for m in std if not m.rsplit(".", 1)[-1].startswith("_")}
    assert public == CALLED, f"stdlib modules imported beyond the called one: {public - CALLED}"

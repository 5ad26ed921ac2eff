"""A third-party procedure plugin, built and pip-installed in the test, used like a stdlib one.

The package (pyproject + module + ``plans/acme.itm``) declares one entry point in the group
``inertest.procedures``; it is built by pip with the project's setuptools (offline, no build
isolation) into a throwaway ``--target`` folder put on PYTHONPATH. ``inertest check``, ``run``
(dry run on the bundled virtual rig) and ``estimate`` then run in subprocesses and use it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

PYPROJECT = """\
[build-system]
requires = ["setuptools>=70.1"]
build-backend = "setuptools.build_meta"

[project]
name = "acme-inertest"
version = "1.2.3"

[project.entry-points."inertest.procedures"]
acme = "acme_inertest"

[tool.setuptools]
packages = ["acme_inertest"]

[tool.setuptools.package-data]
acme_inertest = ["plans/*.itm"]
"""

MODULE = '''\
"""ACME's two-position bias and scale factor of a single accelerometer (numpy only)."""

import numpy as np

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Column, Estimate, ParameterEstimate, register_estimator

PLANS = "plans"


def _design(rows, gravity=9.80665):
    f = np.array([gravity * np.sin(float(r["angle"])) for r in rows])
    return np.column_stack([np.ones_like(f), f]), ["bias_x", "scale_factor_x"]


@register_estimator(
    "acme.two_point", outputs={"bias_x": "V", "scale_factor_x": "V/(m/s^2)"},
    columns={"angle": Column("head angle, S_z mount (f_x = g sin angle)", "angle", True),
             "u": Column("channel mean", "channel", True)},
    params={"gravity": "site gravity [m/s^2], default 9.80665"}, design=_design)
def two_point(rows, *, gravity=9.80665):
    """Bias and scale factor by least squares on u = b + k g sin(angle). ACME method 7."""
    rows = list(rows)
    if len(rows) < 2:
        raise ProcedureError(f"acme.two_point needs two readings; got {len(rows)}")
    A, names = _design(rows, gravity)
    u = np.array([float(r["u"]) for r in rows])
    x, *_ = np.linalg.lstsq(A, u, rcond=None)
    r = u - A @ x
    dof = max(len(u) - 2, 1)
    cov = np.linalg.pinv(A.T @ A) * max(float(r @ r) / dof, 1e-30)
    ps = {n: ParameterEstimate(n, float(x[j]), float(np.sqrt(cov[j, j])), unit)
          for j, (n, unit) in enumerate(zip(names, ("V", "V/(m/s^2)")))}
    return Estimate("acme.two_point", ps, cov, tuple(names), r)
'''

PLAN = """\
# ACME procedures (a third-party plugin)

procedure acme.two_point(head: rotary_axis, meter: channel, dwell: time = 2 s,
                         settle: time = 1 s)
  estimator acme.two_point
  outputs {
    bias_x: "V", scale_factor_x: "V/(m/s^2)"
  }
{
  for angle in [270 deg, 0 deg, 90 deg] {
    head.move angle at 10 deg/s
    wait settle
    record meter for dwell as position(angle: angle)
  }
}
"""

METHOD = """\
method "ACME two-point calibration"
version 1.0.0
purpose "a procedure from a third-party plugin"

dut accelerometer {
  model  "AK-10"
  serial "P-1"
  output voltage
}

rig {
  head  : dividing_head(axes: 1, spindle: horizontal)
  meter : voltmeter
}

setup {
  mount dut on head: z along spindle, y along zero_mark
}

sequence {
  cal = acme.two_point(head: head, meter: meter)
}
"""


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory):
    """Build and install the package; the environment that sees it."""
    root = tmp_path_factory.mktemp("plugin")
    pkg = root / "acme-inertest"
    (pkg / "acme_inertest" / "plans").mkdir(parents=True)
    (pkg / "pyproject.toml").write_text(PYPROJECT)
    (pkg / "acme_inertest" / "__init__.py").write_text(MODULE)
    (pkg / "acme_inertest" / "plans" / "acme.itm").write_text(PLAN)
    site = root / "site"
    p = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                        "--no-build-isolation", "--no-index", "--disable-pip-version-check",
                        "--target", str(site), str(pkg)], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert (site / "acme_inertest" / "plans" / "acme.itm").is_file()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(site)] + [x for x in os.environ.get("PYTHONPATH", "").split(os.pathsep) if x]))
    (root / "m.itm").write_text(METHOD)
    return root, env


def _inertest(args, root: Path, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "inertest_dsl.cli", *args], cwd=root, env=env,
                          capture_output=True, text=True, timeout=180)


def test_plugin_check_run_estimate(plugin_env, virtual_rig_path):
    root, env = plugin_env
    c = _inertest(["check", "m.itm", "--rig", str(virtual_rig_path)], root, env)
    assert c.returncode == 0, c.stderr
    assert "m.itm: ok (method" in c.stdout
    assert "acme.two_point: design rank 2/2" in c.stdout  # the plugin's design was used

    r = _inertest(["run", "m.itm", "--rig", str(virtual_rig_path), "--quiet", "--out",
                   str(root / "runs"), "--seed", "3"], root, env)
    assert r.returncode == 0, r.stdout + r.stderr
    results = json.loads(next((root / "runs").glob("*/results.json")).read_text())
    cal = json.dumps(results)
    assert "acme.two_point" in cal
    params = _find_params(results, "cal")
    # ak10_nominal truth: k1 = 0.10197162 V/(m/s^2), bias k1 K0 = 2.5 V
    assert params["scale_factor_x"]["value"] == pytest.approx(0.10197162, rel=2e-3)
    assert params["bias_x"]["value"] == pytest.approx(2.5, abs=5e-3)

    g = 9.81
    csv = root / "readings.csv"
    csv.write_text("angle [deg],u [mV]\n" + "".join(
        f"{a},{float(2.5 + 0.1 * g * np.sin(np.radians(a))) * 1e3!r}\n" for a in (270, 0, 90, 180)))
    e = _inertest(["estimate", "acme.two_point", "--data", str(csv), "--json",
                   "--set", f"gravity={g} m/s^2"], root, env)
    assert e.returncode == 0, e.stderr
    doc = json.loads(e.stdout)
    assert doc["procedure"] == "acme.two_point"
    assert doc["parameters"]["bias_x"]["value"] == pytest.approx(2.5, rel=1e-12)
    assert doc["parameters"]["scale_factor_x"]["value"] == pytest.approx(0.1, rel=1e-12)

    h = _inertest(["estimate", "acme.two_point", "--help"], root, env)
    assert h.returncode == 0 and "ACME method 7" in h.stdout and "  angle " in h.stdout


def _find_params(doc, target: str) -> dict:
    """The parameter table of estimate ``target`` in results.json."""
    for est in doc.get("estimates", []):
        if est.get("target") == target:
            ps = est["parameters"]
            return ps if isinstance(ps, dict) else {p["name"]: p for p in ps}
    raise AssertionError(f"no estimate {target!r} in {list(doc)}")


def test_without_the_plugin_the_procedure_is_unknown(plugin_env, virtual_rig_path):
    root, _ = plugin_env
    c = _inertest(["check", "m.itm"], root, dict(os.environ))
    assert c.returncode == 1 and "E210" in c.stderr and "acme.two_point" in c.stderr


def test_broken_plugin_is_one_line_error_naming_the_package(plugin_env):
    root, env = plugin_env
    broken = root / "broken_site"
    (broken / "acme_inertest").mkdir(parents=True, exist_ok=True)
    site = Path(env["PYTHONPATH"].split(os.pathsep)[0])
    for d in site.glob("acme_inertest-*.dist-info"):  # the same metadata, a failing module
        dest = broken / d.name
        if not dest.exists():
            import shutil

            shutil.copytree(d, dest)
    (broken / "acme_inertest" / "__init__.py").write_text("import acme_missing_dependency\n")
    env2 = dict(env, PYTHONPATH=str(broken))
    c = _inertest(["check", "m.itm"], root, env2)
    assert c.returncode == 1
    assert c.stderr.count("\n") == 1, c.stderr
    assert c.stderr.startswith("error: procedure plugin 'acme' (module acme_inertest, package "
                               "acme-inertest 1.2.3) cannot be imported: ModuleNotFoundError")
    assert textwrap.shorten(c.stderr, 400).count("acme_missing_dependency") == 1

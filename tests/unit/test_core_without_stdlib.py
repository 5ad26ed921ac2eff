"""The core imports and checks without the standard library, the rigs or scipy installed.

Each case runs in a fresh interpreter whose import system refuses ``stdlib_procedures``,
``rigs`` and ``scipy``, as on an install where they are missing. This proves there is no import
cycle between ``inertest_dsl`` and them, and that a method calling a stdlib procedure then
fails with a one-line error naming the broken plugin (not ``E210 unknown procedure``).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

BLOCKER = textwrap.dedent("""
    import importlib.abc, sys
    BLOCKED = ("stdlib_procedures", "rigs", "scipy")

    class Blocker(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            return None

    sys.meta_path.insert(0, Blocker())
    for m in list(sys.modules):
        if m.split(".")[0] in BLOCKED:
            del sys.modules[m]
""")


def _run(body: str, repo_root, *, no_plugins: bool = False) -> dict:
    pre = ""
    if no_plugins:  # an install that declares no procedure plugin at all
        pre = ("import importlib.metadata as md\n"
               "_eps = md.entry_points\n"
               "md.entry_points = lambda **kw: [] if kw.get('group') == 'inertest.procedures' "
               "else _eps(**kw)\n")
    code = BLOCKER + pre + textwrap.dedent(body)
    p = subprocess.run([sys.executable, "-c", code], cwd=repo_root, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_core_modules_import_without_stdlib_rigs_scipy(repo_root):
    out = _run("""
        import importlib, json, sys
        mods = ["inertest_dsl", "inertest_dsl.check", "inertest_dsl.check.library",
                "inertest_dsl.estimates", "inertest_dsl.plugins", "inertest_dsl.executor",
                "inertest_dsl.records", "inertest_dsl.verdicts", "inertest_dsl.plan",
                "inertest_dsl.cli", "inertest_dsl.cli_run", "inertest_dsl.cli_estimate",
                "inertest_dsl.tables"]
        for m in mods:
            importlib.import_module(m)
        leaked = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
        print(json.dumps({"leaked": leaked}))
    """, repo_root)
    assert out["leaked"] == []


def test_stdlib_call_with_stdlib_missing_is_one_line_config_error(repo_root):
    out = _run("""
        import contextlib, io, json
        from inertest_dsl.errors import ConfigError
        from inertest_dsl.check import check_file
        from inertest_dsl.cli import main
        try:
            check_file("examples/methods/imu_accel_8pos.itm")
            raised = None
        except ConfigError as e:
            raised = str(e)
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            rc = main(["check", "examples/methods/imu_accel_8pos.itm"])
        erre = io.StringIO()
        with contextlib.redirect_stderr(erre):
            rce = main(["estimate", "imu.accel_triad_8pos", "--data", "x.csv"])
        print(json.dumps({"raised": raised, "rc": rc, "err": err.getvalue(),
                          "rce": rce, "erre": erre.getvalue()}))
    """, repo_root)
    assert out["raised"] is not None
    assert "procedure plugin 'stdlib'" in out["raised"] and "stdlib_procedures" in out["raised"]
    assert "package inertest" in out["raised"] and "\n" not in out["raised"]
    assert out["rc"] == 1
    assert out["err"].startswith("error: procedure plugin 'stdlib'")
    assert out["err"].count("\n") == 1 and "E210" not in out["err"]
    assert out["rce"] == 1 and out["erre"].startswith("error: procedure plugin 'stdlib'")


def test_core_alone_checks_a_method_with_its_own_procedures(repo_root, tmp_path):
    m = tmp_path / "own.itm"
    m.write_text(textwrap.dedent("""\
        method "own procedures only"
        version 1.0.0
        purpose "core without plugins"
        dut accelerometer {
          model "X"
          serial "1"
        }
        rig {
          head  : dividing_head(axes: 1, spindle: horizontal)
          meter : voltmeter
        }
        procedure my.two(head: rotary_axis, meter: channel) {
          for a in [0 deg, 180 deg] {
            head.move a at 10 deg/s
            record meter for 1 s as position(angle: a)
          }
        }
        sequence {
          my.two(head: head, meter: meter)
          cal = accel.tumble_2pos(head: head, meter: meter)
        }
    """))
    out = _run(f"""
        import json
        from inertest_dsl.check import check_file
        res = check_file({str(m)!r})
        print(json.dumps({{"codes": [d.code for d in res.sink.errors]}}))
    """, repo_root, no_plugins=True)
    # nothing installed provides accel.tumble_2pos: that one call is a user-facing E210
    assert out["codes"] == ["E210"]

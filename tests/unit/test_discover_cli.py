"""``inertest list``, ``describe``, ``--version`` and the help texts, all derived from the plugins."""

from __future__ import annotations

import argparse
import json
import re

import pytest

from inertest_dsl import __version__
from inertest_dsl.check import check_file
from inertest_dsl.check.library import stdlib
from inertest_dsl.cli import build_parser, main
from inertest_dsl.discover import plain, procedures, stats_functions
from inertest_dsl.estimates import estimator_ids

RST = re.compile(r"``|:[a-z]+:`|`[^`\s][^`]*`_?")
HEADER = 'method "example"\nversion 1.0.0\npurpose "example"\ndut imu {\n  model "M"\n' \
         '  serial required\n  output voltage\n}\n'


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"inertest {__version__}"


def test_list_json_has_every_registered_procedure_estimator_and_stats_function(capsys):
    assert main(["list", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    ids = {p["id"] for p in data["procedures"]}
    assert ids == set(stdlib()[0])  # every plan of every installed plugin, nothing else
    named = {p["estimator"] for p in data["procedures"]} | {e["id"] for e in data["estimators"]}
    assert set(estimator_ids()) <= named
    for p in data["procedures"]:
        assert p["title"] and p["outputs"] and p["signature"].startswith(p["id"] + "(")
    tumble = next(p for p in data["procedures"] if p["id"] == "accel.tumble_2pos")
    assert tumble["textbook"].startswith("§2.4.1") and "bias_x" in tumble["outputs"]
    import stdlib_procedures.stats as st

    assert {s["id"] for s in data["stats"]} >= {"stats.lsq_line", "stats.outliers_tg"}
    assert all(hasattr(st, s["id"].split(".", 1)[1]) for s in data["stats"])


def test_list_text_and_describe(capsys):
    assert main(["list"]) == 0
    text = capsys.readouterr().out
    assert "accel.tumble_2pos" in text and "stats.lsq_line" in text
    assert main(["describe", "accel.tumble_2pos"]) == 0
    text = capsys.readouterr().out
    for part in ("dwell: time = 60 s", "rate: angular_rate = 10 deg/s", "head           rotary_axis",
                 "scale_factor_x               V/(m/s^2) (reported in V/g)", "example:",
                 "result = accel.tumble_2pos(head: head, meter: meter)"):
        assert part in text, part
    assert main(["describe", "tumble_2pos"]) == 1
    assert "did you mean accel.tumble_2pos" in capsys.readouterr().err
    # stats.outliers_tg is a registered estimator (inertest estimate); a stats function that
    # is not is described by its signature
    assert main(["describe", "stats.outliers_tg"]) == 0
    assert "stats.outliers_tg (estimator without a plan" in capsys.readouterr().out
    assert main(["describe", "stats.tg_limit"]) == 0
    assert "stats.tg_limit(q: float, n: int, extend: bool = False)" in capsys.readouterr().out


@pytest.mark.parametrize("proc", procedures(), ids=lambda p: p.id)
def test_every_example_call_checks(proc, tmp_path):
    """The example is a method body that passes the checker (roles of the default kinds)."""
    path = tmp_path / "example.itm"
    path.write_text(HEADER + proc.example() + "\n")
    res = check_file(str(path))
    assert res.ok, res.sink.render()


def _parsers(p: argparse.ArgumentParser, path=("inertest",)):
    yield path, p
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sp in a.choices.items():
                yield from _parsers(sp, path + (name,))


def test_help_texts_have_no_rst_markup_and_every_run_option_is_described(capsys):
    seen = 0
    for path, p in _parsers(build_parser()):
        seen += 1
        texts = [p.description or ""] + [a.help or "" for a in p._actions]
        for t in texts:
            assert not RST.search(t), f"{' '.join(path)}: {t!r}"
        if path[-1] == "run":
            undocumented = [a.dest for a in p._actions if not a.help]
            assert not undocumented, undocumented
    assert seen > 15
    for eid in estimator_ids():
        main(["estimate", eid, "--help"])
        out = capsys.readouterr().out
        assert not RST.search(out), (eid, RST.search(out).group(0))
    main(["list"])
    assert not RST.search(capsys.readouterr().out)


def test_plain_strips_markup():
    assert plain("flag ``polarity_reversed``; see :func:`stats.lsq_line` and `x`::") == \
        "flag polarity_reversed; see stats.lsq_line and x:"
    assert stats_functions()  # the stdlib's stats module is found through its plugin

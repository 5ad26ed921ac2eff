"""``vib.accel_acoustic``'s spectrum arguments, refused at check time at the argument (E372-E374).

Band levels with a spectrum other than "bands" used to be ignored without a word (the source
played its own band); "bands" without band levels and an unknown spectrum word were reported
twice, at the whole call, as the plan's ``level`` statements saw them. The estimator's
``advise`` hook now refuses each at the argument, the plan plays none of them, and ``inertest
run`` opens no rig for such a method.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.cli import main
from inertest_dsl.errors import ProcedureError
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

REPO = Path(__file__).resolve().parents[2]
LAB = REPO / "grammar" / "samples" / "lab.toml"
BANDS = ("[128 dB_SPL, 131 dB_SPL, 134 dB_SPL, 135 dB_SPL, 134 dB_SPL, 131 dB_SPL, 128 dB_SPL, "
         "124 dB_SPL]")
L = "140.87 dB_SPL"  # their energetic sum


def method(args: str) -> str:
    return ('method "acoustic"\nversion 1.0.0\npurpose "p"\n'
            'dut accelerometer { model "AK-10" serial required }\n'
            "rig { head : dividing_head(axes: 1, spindle: horizontal)  horn : acoustic  "
            "meter : voltmeter }\n"
            "sequence {\n"
            f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, levels: [{L}], "
            f"reversed_level: {L}" + (f",\n                           {args}" if args else "")
            + ")\n"
            "}\nteardown { horn.off }\n")


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """The samples' lab, its horn reaching down to the 63 Hz octave band (E369 otherwise)."""
    text = LAB.read_text(encoding="utf-8")
    wide = text.replace('frequency = ["100 Hz", "10 kHz"]', 'frequency = ["45 Hz", "10 kHz"]')
    assert wide != text
    p = tmp_path_factory.mktemp("lab") / "lab.toml"
    p.write_text(wide, encoding="utf-8")
    return load_rig(p)


def errors(text: str, rig):
    res = check_source(SourceText("m.itm", text), rig)
    return res, [d for d in res.sink.errors]


def col(text: str, needle: str, line: int = 8) -> int:
    return text.splitlines()[line - 1].index(needle) + 1


@pytest.mark.parametrize("spectrum, plays", [(None, "its own band"),
                                             ('"pink"', "a pink spectrum across its band"),
                                             ('"white"', "a white spectrum across its band")])
def test_band_levels_without_bands_is_an_error_at_band_levels(lab, spectrum, plays) -> None:
    args = (f"spectrum: {spectrum}, " if spectrum else "") + f"band_levels: {BANDS}"
    text = method(args)
    res, errs = errors(text, lab)
    assert not res.ok and res.plan is None
    assert [e.code for e in errs] == ["E372"], res.sink.render()
    e = errs[0]
    assert (e.span.line, e.span.column) == (8, col(text, "[128"))
    assert e.span.end_column == col(text, "124 dB_SPL]") + len("124 dB_SPL]")
    word = spectrum.strip('"') if spectrum else "rig"
    assert e.message == (f"vib.accel_acoustic: band_levels gives 8 band level(s), but spectrum "
                         f"is '{word}': the source would play {plays} and the band levels would "
                         f"be ignored; write spectrum: \"bands\" to play them, or leave "
                         f"band_levels out")
    shown = e.render().splitlines()
    assert shown[0].startswith(f"m.itm:8:{e.span.column}: error E372: ")
    assert shown[-1].strip().startswith("|") and set(shown[-1].split("|", 1)[1].strip()) == {"^"}


def test_bands_without_levels_is_one_error_at_spectrum(lab) -> None:
    text = method('spectrum: "bands"')
    res, errs = errors(text, lab)
    assert [e.code for e in errs] == ["E373"], res.sink.render()  # no E368 from the plan
    e = errs[0]
    assert (e.span.line, e.span.column) == (8, col(text, '"bands"'))
    assert 'spectrum "bands" needs band_levels' in e.message and "lowest band first" in e.message


@pytest.mark.parametrize("word, hint", [("band", "; did you mean 'bands'?"), ("brown", "")])
def test_an_unknown_spectrum_word_is_one_error_at_spectrum(lab, word, hint) -> None:
    text = method(f'spectrum: "{word}"')
    res, errs = errors(text, lab)
    assert [e.code for e in errs] == ["E374"], res.sink.render()
    e = errs[0]
    assert (e.span.line, e.span.column) == (8, col(text, f'"{word}"'))
    assert e.message.endswith(f"'white' or 'bands' (the levels of band_levels){hint}")


@pytest.mark.parametrize("args", ["", 'spectrum: "pink"',
                                  f'spectrum: "bands", band_levels: {BANDS}',
                                  'spectrum: "rig", band_levels: []'])
def test_consistent_spectrum_arguments_check_clean(lab, args) -> None:
    res, errs = errors(method(args), lab)
    assert res.ok and not errs, res.sink.render()
    levels = [s for s in res.plan.sequence if s.op == "excite" and s.kind == "level"]
    assert len(levels) == 2
    banded = ["band_fc" in s.params for s in levels]
    assert banded == [args.startswith('spectrum: "bands"')] * 2


def test_a_positional_or_indirect_argument_is_located_too(lab) -> None:
    """The span is the argument's value wherever the call writes it (a parameter here)."""
    text = method("band_levels: bl").replace(
        "sequence {", f"parameters {{ bl : list[sound_level] = {BANDS} }}\nsequence {{")
    res, errs = errors(text, lab)
    assert [e.code for e in errs] == ["E372"]
    assert (errs[0].span.line, errs[0].span.column) == (9, col(text, "bl)", 9))


def test_nothing_runs_and_no_rig_is_opened(tmp_path, capsys, monkeypatch) -> None:
    m = tmp_path / "m.itm"
    m.write_text(method(f"band_levels: {BANDS}"), encoding="utf-8")
    opened = []
    import inertest_dsl.api as api

    monkeypatch.setattr(api, "open_rig", lambda *a, **k: opened.append(a) or 1 / 0)
    rc = main(["run", str(m), "--rig", str(LAB), "--dut", "serial=1", "--quiet",
               "--out", str(tmp_path / "runs")])
    err = capsys.readouterr().err
    assert rc != 0 and "error E372" in err and f"{m}:8:" in err
    assert not opened  # the rig was never opened: nothing went to any device
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


def test_the_estimator_refuses_band_levels_without_bands_too() -> None:
    """``inertest estimate --set band_levels=...`` has no check: the estimator says it."""
    from stdlib_procedures.accel_acoustic import acoustic

    rows = [{"state": "baseline", "spl": 0.0, "u_mean": 0.0, "u_mean_u": 1e-4, "n": 100},
            {"state": "on", "spl": 140.0, "u_mean": 0.0, "u_mean_u": 1e-4, "n": 100}]
    with pytest.raises(ProcedureError, match="band_levels are given, but spectrum is 'pink'"):
        acoustic(rows, scale_factor=0.1, area=4e-4, mass=0.05, spectrum="pink",
                 band_levels=[140.0] * 8)


def test_a_malformed_advice_is_a_warning_not_a_crash(lab, monkeypatch) -> None:
    from inertest_dsl.estimates import estimator

    spec = estimator("vib.accel_acoustic")
    import dataclasses

    import inertest_dsl.check.observability as O

    bad = dataclasses.replace(spec, advise=lambda call, rows: [("X1", "odd"), 42])
    monkeypatch.setattr(O, "estimator", lambda eid: bad if eid == spec.id else estimator(eid))
    res, errs = errors(method(""), lab)
    assert res.ok and not errs
    warns = [(w.code, w.message) for w in res.sink.warnings if w.code == "W282"]
    assert len(warns) == 2 and "is not E/W and 3 digits" in warns[0][1] and "42" in warns[1][1]

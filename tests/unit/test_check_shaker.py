"""Shaker and acoustic statements against the device envelope: located diagnostics (E209, E246)
before anything is sent; a limit hit at run time aborts to the safe state (excitation off)."""

from __future__ import annotations

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.source import SourceText
from tests.verification import vib_kit as V


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return V.write_rig(tmp_path_factory.mktemp("shaker_check"),
                       psd_nav="20 0.002, 80 0.01, 350 0.01, 2000 0.002", psd_bad="20 x")


def diags(rig, body: str, roles=("vib", "meter")):
    res = check_source(SourceText("m.itm", V.method(list(roles), body)), rig)
    return [(d.code, d.message, d.span.line if d.span else None) for d in res.sink.items
            if d.severity == "error"]


def test_clean_profile_passes(rig):
    assert diags(rig, "  vib.sine 100 Hz at 5 g pk for 1 s\n  vib.off\n"
                      "  vib.random profile \"nav\" for 2 s\n  vib.off") == []


@pytest.mark.parametrize("stmt, words", [
    ("vib.sine 10 Hz at 10 g pk for 1 s", "displacement amplitude at 10 Hz"),
    ("vib.sine 25 Hz at 30 g pk for 1 s", "velocity amplitude at 25 Hz"),
    ("vib.sine 500 Hz at 70 g pk for 1 s", "force (moving mass x acceleration)"),
    ("vib.sweep 5 Hz to 2 kHz at 2 g pk rate 1 oct/min", "displacement amplitude at 5 Hz"),
    ("vib.random profile \"nav\" at 20 g rms for 10 s", "drive peak (3 x rms acceleration)"),
    ("vib.random profile \"nav\" at 25 g rms for 10 s", "random rating 0.3 x force"),
    ("vib.shock half_sine 100 g 11 ms", "velocity change of the pulse"),
])
def test_envelope_violations_are_located(rig, stmt, words):
    d = diags(rig, f"  {stmt}\n  vib.off")
    assert any(c == "E209" and words in m and line == 16 for c, m, line in d), d


def test_unknown_and_malformed_profiles(rig):
    d = diags(rig, "  vib.random profile \"nope\" for 10 s\n  vib.off")
    assert d and d[0][0] == "E246" and "psd_nope" in d[0][1] and "known: bad, nav" in d[0][1]
    d = diags(rig, "  vib.random profile \"bad\" for 10 s\n  vib.off")
    assert d and d[0][0] == "E246" and "not a number" in d[0][1]


def test_sound_level_against_envelope(rig):
    d = diags(rig, "  horn.level 170 dB\n  horn.off", roles=("horn", "meter"))
    assert any(c == "E209" and "sound level" in m for c, m, _ in d), d


def test_limit_at_run_time_aborts_with_excitation_off(tmp_path):
    """An amplifier too weak for the level: the run aborts, the shaker and the DUT input are off."""
    from inertest_dsl.api import run_method
    from rigs.fmu.rig import FmuRig

    rig = V.write_rig(tmp_path, par_U_max=1.0)
    res = check_source(SourceText("m.itm", V.method(["vib", "meter"],
                                                    "  vib.sine 100 Hz at 20 g pk for 1 s\n"
                                                    "  vib.off")), rig)
    assert res.plan is not None, res.sink.render()
    fr = FmuRig(rig, truth=V.truth(None, noise=False), seed=1)
    try:
        r = run_method(res.plan, fr, dut={f: "x" for f in res.plan.dut_required}, seed=1)
        assert r.status == "aborted" and "limit" in str(r.fault)
        sh = fr.exciters["shk1"]
        assert sh.fmu.get("cmd_mode")[0] == 0 and sh.cmd == {"vib_kind": 0}
        assert fr.instruments["av20"].fmu.get("vib_kind")[0] == 0
        assert sh.log and sh.log[0]["kind"] == "sine"  # what was commanded
    finally:
        fr.close()

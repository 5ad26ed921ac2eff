"""Fuzz the checker and the rig loader with hostile mutations of the shipped files (issue 7).

Deep nesting, huge or overflowing numbers, wrong and unknown units, bad encodings and truncated
files: the checker answers with diagnostics (one-line messages, located when the file could be
read) and the rig loader with a ``RigFile`` or a one-line ``ConfigError``; no other exception
escapes. Bounded by ``max_examples`` (a few seconds per test on the 2-core CI machine);
derandomized in CI, ``make fuzz`` explores (tests/fuzz_profiles.py).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from inertest_dsl.check import check_file, check_source
from inertest_dsl.errors import ConfigError
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from tests.fuzz_profiles import examples

# a numpy warning printed on the user's terminal is a finding too (overflow, 0/0)
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

ROOT = Path(__file__).resolve().parents[2]
# the invalid samples too: each is one construct away from valid (spectra, servo, centrifuge
# payloads ...), so their mutants reach checks the examples do not; the examples stay last
METHODS = sorted((ROOT / "grammar" / "samples" / "valid").glob("*.itm")) \
    + sorted((ROOT / "grammar" / "samples" / "invalid").glob("*.itm")) \
    + sorted((ROOT / "examples" / "methods").glob("*.itm"))
RIGS = sorted((ROOT / "examples" / "rigs").glob("*.toml")) + [ROOT / "grammar" / "samples" / "lab.toml"]
VIRTUAL = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
FUZZ = settings(max_examples=examples(120))  # the rest from tests/fuzz_profiles.py

NUMBERS = st.sampled_from(["1e309", "1e308", "-1e308", "18446744073709551616", "1e-400", "0",
                           "-0", "1e300", "9" * 400, "1.7976931348623157e308", "-1", "0.0"])
UNITS = st.sampled_from(["sec", "deg/deg/deg", "mV/deg/s", "K", "degC", "g", "rpm", "%", "furlong",
                         "deg^1000", "deg^-99999", "(deg/s", "√", "sqrt(", "m/s^2/s^2", "µ", "Hz",
                         "dB", "", "s s", "ms^0.5"])
JUNK = st.sampled_from(["{", "}", "(", ")", "[", "]", ",", ":", "±", "\"", "#", "\\", "\x00",
                        "\ufeff", "é", "\u202e", "\t", "\r", "\n", "-", "--", "+", "*", "/", "..",
                        "if", "for", "else", "procedure", "sequence {", "wait", "record", "1e309 s"])


def _nest(kind: str, n: int) -> str:
    return {"if": "if true {\n" * n + "wait 1 s\n" + "}\n" * n,
            "for": "".join(f"for i{k} in [1] {{\n" for k in range(n)) + "wait 1 s\n" + "}\n" * n,
            "call": "x = " + "f(" * n + "1" + ")" * n + "\n",
            "neg": "wait " + "-" * n + "1 s\n",
            "sum": "wait " + " + ".join(["1 s"] * n) + "\n",
            "list": "x = " + "[" * n + "1" + "]" * n + "\n",
            "paren": "wait " + "(" * n + "1 s" + ")" * n + "\n"}[kind]


@st.composite
def mutated_method(draw) -> str:
    text = METHODS[draw(st.integers(0, len(METHODS) - 1))].read_text("utf-8")
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["number", "unit", "junk", "nest", "truncate", "delete", "dup"]))
        pos = draw(st.integers(0, max(len(text) - 1, 0)))
        if op == "number":
            digits = [i for i, c in enumerate(text) if c.isdigit()]
            if digits:
                i = digits[draw(st.integers(0, len(digits) - 1))]
                j = i
                while j < len(text) and (text[j].isdigit() or text[j] == "."):
                    j += 1
                text = text[:i] + draw(NUMBERS) + text[j:]
        elif op == "unit":
            text = text[:pos] + draw(NUMBERS) + " " + draw(UNITS) + text[pos:]
        elif op == "junk":
            text = text[:pos] + draw(JUNK) + text[pos:]
        elif op == "nest":
            at = text.rfind("}")
            snippet = _nest(draw(st.sampled_from(["if", "for", "call", "neg", "sum", "list",
                                                  "paren"])), draw(st.sampled_from([2, 40, 300])))
            text = text[:at] + snippet + text[at:] if at >= 0 else text + snippet
        elif op == "truncate":
            text = text[:pos]
        elif op == "delete":
            text = text[:pos] + text[pos + draw(st.integers(1, 40)):]
        else:
            text = text[:pos] + text[pos:pos + draw(st.integers(1, 200))] + text[pos:]
    return text


def _assert_diagnostics(res) -> None:
    for d in res.sink.items:
        assert d.code[:1] in "EW" and d.code[1:].isdigit(), d.code
        assert d.message and "\n" not in d.message, d.message
        assert "Traceback" not in d.message
        d.render()  # renders without error, caret included
    if res.ok and res.plan is not None:
        assert 0.0 <= res.plan.duration < float("inf")


@FUZZ
@given(text=mutated_method(), with_rig=st.booleans())
def test_checker_never_raises_on_mutated_methods(text, with_rig):
    _assert_diagnostics(check_source(SourceText(str(METHODS[0]), text), VIRTUAL if with_rig else None))


@FUZZ
@given(data=st.binary(max_size=400), prefix=st.sampled_from([b"", b"\xef\xbb\xbf", b"\xff\xfe",
                                                             b'method "x"\n']))
def test_checker_never_raises_on_bytes(tmp_path_factory, data, prefix):
    p = tmp_path_factory.mktemp("fuzz") / "m.itm"
    p.write_bytes(prefix + data)
    _assert_diagnostics(check_file(p, rig=VIRTUAL))


QUANTITY_VALUES = st.one_of(
    st.builds(lambda n, u: f'"{n} {u}"', NUMBERS, UNITS),
    st.sampled_from(["30", "1e309", "inf", "nan", "-inf", "true", '""', "[]", "{}",
                     "18446744073709551616", '["1 deg"]', '["1 deg", "2 deg", "3 deg"]',
                     "[" * 200 + "]" * 200, '{ x = "1 s" }', '"\\u0000"']))


@st.composite
def mutated_rig(draw) -> bytes:
    text = RIGS[draw(st.integers(0, len(RIGS) - 1))].read_text("utf-8")
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["value", "key", "reserved", "truncate", "junk", "dialect",
                                   "axes"]))
        i = draw(st.integers(0, max(len(lines) - 1, 0)))
        if op == "value" and lines and "=" in lines[i]:
            lines[i] = lines[i].split("=", 1)[0] + "= " + draw(QUANTITY_VALUES)
        elif op == "key":
            lines.insert(i, draw(st.sampled_from(["speed", "rate", "kind", "axes", "thermal",
                                                  "noise", "envelope", "tau"]))
                         + " = " + draw(QUANTITY_VALUES))
        elif op == "reserved":
            lines.insert(0, draw(st.sampled_from(['path = "x"', 'sha256 = "x"', 'text = "x"',
                                                  "name = 5", 'name = "n"'])))
        elif op == "truncate":
            cut = draw(st.integers(0, len(text)))
            return text[:cut].encode("utf-8", "replace")
        elif op == "junk":
            lines.insert(i, draw(JUNK))
        elif op == "dialect":
            lines.append('[devices.zz]\nkind = "rate_table"\n[devices.zz.driver]\ntransport = "scpi"\n'
                         'resource = "TCPIP::127.0.0.1::1::SOCKET"\ndialect = '
                         + draw(st.sampled_from(['"nope"', '"acutrol"', "5", '""', "{ x = 1 }"])))
        else:
            lines.append('[devices.zz]\nkind = "table_2axis"\naxes = ' + draw(NUMBERS.filter(
                lambda s: "." not in s and "e" not in s)))
    data = "\n".join(lines).encode("utf-8")
    if draw(st.booleans()):
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.sampled_from([b"\xff", b"\x00", b"\xc3", b"\xed\xa0\x80"])) + data[at:]
    return data


@FUZZ
@given(data=mutated_rig())
def test_rig_loader_raises_only_config_errors(tmp_path_factory, data):
    p = tmp_path_factory.mktemp("fuzz") / "rig.toml"
    p.write_bytes(data)
    try:
        rig = load_rig(p)
    except ConfigError as e:
        assert "\n" not in str(e) and str(e).startswith(str(p)), str(e)
        return
    # a rig the loader accepts can be checked against
    for m in METHODS[-4:]:
        _assert_diagnostics(check_source(SourceText.from_path(m), rig))


def test_a_planned_value_that_overflows_the_design_is_a_diagnostic():
    """Found by the mutation fuzzer: ``lockin_expected = 0.1e308 deg/s`` made the observability
    SVD fail to converge (a traceback); it is E280 at the call now."""
    text = (ROOT / "examples" / "methods" / "rlg_lockin.itm").read_text().replace(
        "lockin_expected : angular_rate = 0.05 deg/s",
        "lockin_expected : angular_rate = 0.1e308 deg/s")
    assert "0.1e308" in text
    res = check_source(SourceText("rlg.itm", text), None)
    assert any(d.code == "E280" and "not finite" in d.message for d in res.sink.items)


def test_a_band_level_past_the_float_range_of_its_power_is_a_diagnostic():
    """Found by the mutation digest (bench/front_end_digest.py): a band level of 5000 dB_SPL
    overflowed 10^(L/10) in the energetic sum (an OverflowError); it is E370 now."""
    path = ROOT / "grammar" / "samples" / "invalid" / "e370_spectrum_overall.itm"
    text = path.read_text("utf-8").replace("[128 dB_SPL,", "[5000 dB_SPL,", 1)
    assert "[5000 dB_SPL," in text
    res = check_source(SourceText(str(path), text), VIRTUAL)
    assert not res.ok
    assert any(d.code == "E370" and "5000.00 dB" in d.message for d in res.sink.errors), \
        [d.render() for d in res.sink.items]


@pytest.mark.filterwarnings("error")  # nor a numpy warning from the uncertainty prediction
def test_a_record_of_more_revolutions_than_a_float_counts_is_a_diagnostic():
    """Found by the exploring fuzzer: ``dwell: 1e308 s`` on a turning centrifuge made the
    whole-revolution window ``ceil(1e308 s / period)`` an OverflowError; it is E259 now."""
    text = (ROOT / "examples" / "methods" / "centrifuge_linearity.itm").read_text()
    text = text.replace("degree: 3, settle: 5 s, dwell: 10 s", "degree: 3, settle: 5 s, dwell: 1e308 s")
    assert "dwell: 1e308 s" in text
    res = check_source(SourceText("centrifuge.itm", text), VIRTUAL)
    assert not res.ok
    assert any(d.code == "E259" for d in res.sink.errors), [d.render() for d in res.sink.items]


@pytest.mark.filterwarnings("error")
def test_a_design_whose_column_norms_overflow_is_analysed_without_warnings():
    """Found by the exploring fuzzer: with ``lockin_expected = 1e150 deg/s`` the design is
    finite but its column norms squared entries past 1e308 (numpy overflow warnings, and an
    E280 rank report from the infinite norms); the norms are scaled first now."""
    text = (ROOT / "examples" / "methods" / "rlg_lockin.itm").read_text().replace(
        "lockin_expected : angular_rate = 0.05 deg/s",
        "lockin_expected : angular_rate = 1e150 deg/s")
    assert "1e150" in text
    res = check_source(SourceText("rlg.itm", text), VIRTUAL)
    assert not res.ok  # the rate is far past the table's envelope (E204)
    assert "E204" in res.sink.codes() and "E280" not in res.sink.codes()


@pytest.mark.parametrize("written, huge", [
    ("rates: [12 deg/s,", "rates: [1.7976931348623157e308 deg/s,"),
    ("average: 30 s,\n", "average: 1e308 s,\n")])
def test_a_window_or_rate_past_the_float_range_is_rejected_without_warnings(written, huge):
    """Found by the exploring fuzzer: the DUT's mean kinematics over a turning table's window
    overflowed (numpy warnings) for a rate of 1.8e308 deg/s or a 1e308 s average."""
    text = (ROOT / "examples" / "methods" / "gyro_block_gdrift.itm").read_text()
    assert written in text
    for rig in (None, VIRTUAL):
        res = check_source(SourceText("gdrift.itm", text.replace(written, huge, 1)), rig)
        assert not res.ok and res.plan is None and "E259" in res.sink.codes()

"""The generic SCPI sound-level controller (``generic-acoustic``) against its loopback simulator.

The simulator has the acoustic-chamber FMU behind it (alone here; with the whole lab's FMU rig
in ``test_acoustic_statement_runs_on_the_driver_path``): band and set point, start, the
level-reached and status queries, the control-microphone readback, abort; limits refused before
anything is sent; an open door interlock is a ``DeviceFault`` with the source off.
"""

from __future__ import annotations

import math

import pytest

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault
from inertest_dsl.rig import Exciter
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

SCALE = 50.0


def acoustic_table(**params) -> dict:
    return {"kind": "acoustic",
            "envelope": {"level": "150 dB_SPL", "frequency": ["45 Hz", "10 kHz"]},
            "parameters": {"par_f_lo": "100 Hz", "par_f_hi": "8 kHz", "par_fluct": 0.0,
                           "par_band_error": 0.0, "par_mic_error": 0.0, **params},
            "driver": {"transport": "scpi", "dialect": "generic-acoustic",
                       "resource": "TCPIP::10.0.0.8::5025::SOCKET"}}


@pytest.fixture
def lab():
    with Lab.from_config({"ac1": acoustic_table()}, time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def horn(lab: Lab):
    d = lab.driver("ac1", timeout=0.5)
    d.connect()
    d.enable()
    yield d
    d.close()


def sent(d) -> list[str]:
    return [e.command for e in d.transport.trace if e.kind == "write"]


def test_level_is_reached_and_read_back_then_off(horn) -> None:
    assert isinstance(horn, Exciter)
    horn.excite("level", {"level": 140.0})
    assert horn.level_reached() and horn.status() == "RUN"
    # the control microphone holds the level (the model's within its stable band)
    assert horn.spl == pytest.approx(140.0, abs=1.0)
    assert horn.read_spl() == pytest.approx(140.0, abs=1.0)
    # no spectrum: a zero band count restores the controller's default shape
    assert sent(horn)[-5:] == ["BAND:LOW 100", "BAND:HIGH 8000", "BAND:COUN 0", "SOUR:SPL 140",
                               "SOUR:INIT"]
    assert "MEAS:SPL?" in [e.command for e in horn.transport.trace]
    horn.excite("level", {"level": 130.0})  # a new set point: the running source off first
    assert sent(horn)[-6:] == ["ABOR", "BAND:LOW 100", "BAND:HIGH 8000", "BAND:COUN 0",
                               "SOUR:SPL 130", "SOUR:INIT"]
    assert horn.read_spl() == pytest.approx(130.0, abs=1.0)
    horn.excite("off", {})
    assert horn.status() == "IDLE" and sent(horn)[-1] == "ABOR" and horn.read_spl() == 0.0
    # every exchange is in the trace, the error queue read after each command
    tr = horn.transport.trace
    for e, nxt in zip(tr, tr[1:]):
        if e.kind == "write" and e.command != "ABOR":  # abort never waits on the queue
            assert nxt.command == "SYST:ERR?", (e.command, nxt.command)


OCT_FC = [1000.0 * 2.0 ** k for k in range(-4, 4)]
OCT_SPL = [126.0, 129.0, 132.0, 133.0, 132.0, 130.0, 127.0, 123.0]


def test_band_levels_go_out_and_the_model_applies_them(horn, lab) -> None:
    """A band spectrum: count, then centre and level per band, before the set point; the
    simulator hands them to the acoustic model, whose band is then the bands' outer edges."""
    horn.excite("level", {"level": 138.5, "band_fc": OCT_FC, "band_spl": OCT_SPL})
    lines = sent(horn)
    k = lines.index("BAND:COUN 8")
    assert lines[k + 1:k + 3] == ["BAND:FREQ 1,62.5", "BAND:SPL 1,126"]
    assert lines[k + 15:k + 17] == ["BAND:FREQ 8,8000", "BAND:SPL 8,123"]
    assert lines[-2:] == ["SOUR:SPL 138.5", "SOUR:INIT"]
    host = lab.hosts["ac1"]
    assert host.read("band_lo") == pytest.approx(62.5 / 2 ** 0.5)
    assert host.read("band_hi") == pytest.approx(8000 * 2 ** 0.5)
    assert horn.read_spl() == pytest.approx(138.5, abs=1.0)
    # a shape, then nothing: the shape word, then a zero count (the rig band, pink)
    horn.excite("level", {"level": 130.0, "spectrum": "white", "spectrum_slope": 0.0})
    assert "BAND:SHAP WHITE" in sent(horn)[-4:] and host.read("slope") == 0.0
    assert host.read("band_lo") == pytest.approx(100.0)
    horn.excite("level", {"level": 130.0})
    assert "BAND:COUN 0" in sent(horn)[-4:] and host.read("slope") == -1.0


def test_a_band_outside_the_range_is_refused_before_sending(horn) -> None:
    n = len(horn.transport.trace)
    with pytest.raises(CapabilityError, match=r"band at 2e\+04 Hz outside"):
        horn.excite("level", {"level": 130.0, "band_fc": OCT_FC[:-1] + [20000.0],
                              "band_spl": OCT_SPL})
    assert len(horn.transport.trace) == n


@pytest.mark.parametrize("level, words", [(155.0, "above the maximum 150 dB"),
                                          (0.0, "not a source level")])
def test_limits_are_checked_before_anything_is_sent(horn, level, words) -> None:
    n = len(horn.transport.trace)
    with pytest.raises(CapabilityError, match=words):
        horn.excite("level", {"level": level})
    assert len(horn.transport.trace) == n  # nothing went to the controller
    with pytest.raises(CapabilityError, match="cannot 'sine'"):
        horn.excite("sine", {"frequency": 100.0, "amplitude": 1.0})
    assert len(horn.transport.trace) == n


def test_a_band_outside_the_envelope_is_refused_before_sending() -> None:
    with Lab.from_config({"ac1": acoustic_table(par_f_hi="12 kHz")}, time_scale=SCALE) as lab:
        with lab.driver("ac1", timeout=0.5) as d:
            n = len(d.transport.trace)
            with pytest.raises(CapabilityError, match=r"band \[100, 12000\] Hz outside"):
                d.excite("level", {"level": 120.0})
            assert len(d.transport.trace) == n


def test_door_interlock_trips_the_source_and_safe_state_is_off(horn, lab) -> None:
    horn.excite("level", {"level": 135.0})
    lab.faults("ac1").trip_interlock()
    with pytest.raises(DeviceFault, match="ALARM"):
        horn.check_alarms()
    with pytest.raises(Exception, match="Interlock|interlock"):
        horn.excite("level", {"level": 135.0})
    lab.faults("ac1").reset_interlock()
    assert horn.safe_state() == [] and sent(horn)[-1] == "ABOR" and horn.status() == "IDLE"


def test_a_binding_without_the_limits_is_a_one_line_error() -> None:
    from rigs.drivers import make_driver

    table = acoustic_table()
    del table["envelope"]["level"]
    with pytest.raises(ConfigError, match=r"devices\.ac1\.envelope: .*level") as e:
        make_driver(table, device_id="ac1", source="lab.toml")
    assert "\n" not in str(e.value)
    table = acoustic_table(par_f_lo="9 kHz")
    with pytest.raises(ConfigError, match=r"devices\.ac1\.parameters: band .* is empty"):
        make_driver(table, device_id="ac1", source="lab.toml")


LAB_RIG = """
name = "acoustic lab"
[site]
latitude = "50.45 deg"
gravity = "9.80665 m/s^2"

[devices.ac1]
kind = "acoustic"
fmu = "acoustic_chamber"
driver = { transport = "scpi", dialect = "generic-acoustic", resource = "TCPIP::127.0.0.1::1::SOCKET" }
[devices.ac1.envelope]
level = "150 dB_SPL"
frequency = ["45 Hz", "10 kHz"]
[devices.ac1.parameters]
par_fluct = 0.0
{extra}

[devices.dmm1]                       # the DUT behind a DMM
kind = "accelerometer"
fmu = "accel_single_axis"
driver = { transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }
channels = ["u_mean"]
[devices.dmm1.parameters]
k1 = 0.1
K0 = 0.0
allan_N = 1.0e-5

[roles]
horn = "ac1"
meter = "dmm1"
"""

LAB_METHOD = """
method "acoustic level through the sound-level controller"
version 1.0.0
purpose "an SPL statement on the driver path"
unattended allowed
dut accelerometer { model "AV-20" serial required output voltage }
rig { horn : acoustic  meter : voltmeter }
sequence {
  record meter for 1 s as level(spl: 0)
  horn.level 140 dB for 1 s
  record meter for 1 s as level(spl: 140)
  horn.off
}
teardown { horn.off }
"""


# The lab must step its models as fast as its clock runs, or every query waits on a growing
# backlog. The band (to 10 kHz) costs the DUT model 16 ms CPU per lab second alone; under load
# 8 on 2 cores a lab second took ~0.1-0.15 s wall, so x10 ran 1-1.5x behind its clock (replies
# up to 2.8 s, VI_ERROR_TMO; 20x failed at load 7). x4 keeps it at ~0.5.
LAB_SCALE = 4.0


def _lab_run(tmp_path, extra: str = "", method_text: str = LAB_METHOD):
    """The FMU-backed lab in this process, a rig file bound to it, ``api.run_method`` on the
    driver path; the run's record (results and transaction trace) read back from its folder."""
    import json
    import tomllib

    from inertest_dsl import api
    from rigs.simulators.fmu_bridge import FmuBridge
    from tests.integration.lab_support import servers_closed, write_rig

    text = LAB_RIG.replace("{extra}", extra)
    rig = write_rig(tmp_path, text)
    method = tmp_path / "acoustic.itm"
    method.write_text(method_text, encoding="utf-8")
    bridge = FmuBridge.from_rig(rig, seed=2)
    devices = tomllib.loads(text)["devices"]
    try:
        with Lab.from_config(devices, time_scale=LAB_SCALE, physics=bridge.physics_for(devices)) as lab:
            bridge.attach(lab.clock)
            bound = tmp_path / "bound.toml"
            bound.write_text(text + "\n[resources]\n" + "".join(
                f'{k} = "{v}"\n' for k, v in lab.resources.items()), encoding="utf-8")
            result = api.run_method(method, bound, dut={"serial": "S1"}, path="drivers",
                                    yes=True, time_scale=LAB_SCALE, out=tmp_path / "runs",
                                    handle_signals=False)
        assert servers_closed(lab)
    finally:
        bridge.close()
    folder = next(p for p in (tmp_path / "runs").iterdir() if p.is_dir())
    record = json.loads((folder / "record.json").read_text())
    return result, record["transactions"]


def test_acoustic_statement_runs_on_the_driver_path(tmp_path) -> None:
    """The SPL statement goes out as the controller's commands against the lab's acoustic model,
    the microphone readback is recorded, and the run ends with the source off."""
    result, trace = _lab_run(tmp_path)
    assert result.status == "completed", result.fault
    ac = [t for t in trace if t["device"] == "ac1"]
    cmds = [t["command"] for t in ac]
    for cmd in ("BAND:LOW 45", "BAND:HIGH 10000", "SOUR:SPL 140", "SOUR:INIT", "STAT:LEV?"):
        assert cmd in cmds, cmd
    mic = [float(t["reply"]) for t in ac if t["command"] == "MEAS:SPL?" and t.get("reply")]
    assert mic and mic[0] == pytest.approx(140.0, abs=1.5)
    assert [t["command"] for t in ac if t["kind"] == "write"][-1] == "ABOR"
    assert any(t["kind"] == "safe_state" and t["reply"] == "safe" for t in ac)


def test_a_band_spectrum_runs_on_the_driver_path(tmp_path) -> None:
    """``level ... spectrum [octave bands]`` goes out as the band commands before the set point;
    the records taken while the source sounds carry the microphone (``spl_meas``)."""
    bands = ", ".join(f"{x:g} dB_SPL" for x in OCT_SPL)
    overall = 10 * math.log10(sum(10 ** (x / 10) for x in OCT_SPL))
    text = LAB_METHOD.replace("horn.level 140 dB for 1 s",
                              f"horn.level {overall:.4f} dB_SPL spectrum [{bands}] for 1 s")
    text = text.replace("as level(spl: 140)", f"as level(spl: {overall:.4f})")
    result, trace = _lab_run(tmp_path, method_text=text)
    assert result.status == "completed", result.fault
    cmds = [t["command"] for t in trace if t["device"] == "ac1" and t["kind"] == "write"]
    k = cmds.index("BAND:COUN 8")
    assert cmds[k + 1:k + 3] == ["BAND:FREQ 1,62.5", "BAND:SPL 1,126"]
    assert next(i for i, c in enumerate(cmds) if c.startswith("SOUR:SPL")) > k + 16
    rows = [r.row for r in result.readings]
    assert "spl_meas" not in rows[0]                       # before the source: none
    assert rows[1]["spl_meas"] == pytest.approx(overall, abs=1.0)

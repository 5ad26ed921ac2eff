"""The generic SCPI vibration controller (``generic-vcs``) against its loopback simulator.

The simulator has the shaker FMU behind it (alone here; with the whole lab's FMU rig in
``test_shaker_statements_run_on_the_driver_path``, where the DUT behind the DMM feels the
vibration): sine dwell, sweep, random by stored test, shock, abort, the level-reached and status
queries, the control-accelerometer readback; limits refused before anything is sent; a
controller alarm or an open amplifier interlock is a ``DeviceFault`` with the drive off.
"""

from __future__ import annotations

import pytest

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault
from inertest_dsl.rig import Exciter
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

G = 9.80665
SCALE = 50.0
PSD = "20 0.002, 80 0.01, 350 0.01, 2000 0.002"


def shaker_table(**params) -> dict:
    return {"kind": "shaker", "spindle": "vertical",
            "envelope": {"frequency": ["5 Hz", "3 kHz"], "acceleration": "50 g",
                         "force": "5000 N", "displacement": "12.5 mm", "velocity": "1.5 m/s",
                         "moving_mass": "7.5 kg"},
            "parameters": {"psd_nav": PSD, **params},
            "driver": {"transport": "scpi", "dialect": "generic-vcs",
                       "resource": "TCPIP::10.0.0.7::5025::SOCKET", "profiles": {"nav": 3}}}


@pytest.fixture
def lab():
    with Lab.from_config({"shk1": shaker_table()}, time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def vcs(lab: Lab):
    d = lab.driver("shk1", timeout=0.5)
    d.connect()
    d.enable()
    yield d
    d.close()


def sent(d) -> list[str]:
    return [e.command for e in d.transport.trace if e.kind == "write"]


def test_sine_sweep_random_shock_and_abort(vcs) -> None:
    assert isinstance(vcs, Exciter)
    vcs.excite("sine", {"frequency": 120.0, "amplitude": 2 * G, "qualifier": "pk"})
    assert vcs.level_reached() and vcs.status() == "RUN"
    # the control accelerometer holds the level (the model's control channel)
    assert vcs.read_control() == pytest.approx(2 * G, rel=0.02)
    assert {"SOUR:FREQ 120", "SOUR:LEV 2", "SINE:INIT"} <= set(sent(vcs))
    vcs.excite("off", {})
    assert vcs.status() == "IDLE" and sent(vcs)[-1] == "ABOR"
    vcs.excite("sweep", {"f_start": 20.0, "f_stop": 200.0, "amplitude": G, "qualifier": "pk",
                         "sweep_rate": 2.0 / 60.0})
    assert "SWE:RATE 2" in sent(vcs) and vcs.status() == "RUN"
    vcs.off()
    vcs.excite("random", {"profile": "nav", "amplitude": G, "qualifier": "rms"})
    assert "RAND:PROF 3" in sent(vcs) and vcs.read_control() == pytest.approx(G, rel=0.02)
    vcs.off()
    vcs.excite("shock", {"shape": "half_sine", "peak": 20 * G, "duration": 0.011})
    assert {"SHOC:SHAP HSIN", "SHOC:PEAK 20", "SHOC:DUR 11", "SHOC:INIT"} <= set(sent(vcs))
    assert vcs.status() == "DONE"  # the pulse was delivered before excite returned
    assert vcs.safe_state() == [] and vcs.status() == "IDLE"
    # every exchange is in the trace, the error queue read after each command
    tr = vcs.transport.trace
    assert all(e.t_end >= e.t_start for e in tr)
    for e, nxt in zip(tr, tr[1:]):
        if e.kind == "write" and e.command != "ABOR":  # abort never waits on the queue
            assert nxt.command == "SYST:ERR?", (e.command, nxt.command)


@pytest.mark.parametrize("kind, params, words", [
    ("sine", {"frequency": 10.0, "amplitude": 10 * G, "qualifier": "pk"}, "displacement"),
    ("sine", {"frequency": 4000.0, "amplitude": G, "qualifier": "pk"}, "frequency"),
    ("sine", {"frequency": 500.0, "amplitude": 70 * G, "qualifier": "pk"}, "force"),
    ("random", {"profile": "nav", "amplitude": 25 * G, "qualifier": "rms"}, "random rating"),
    ("shock", {"shape": "half_sine", "peak": 100 * G, "duration": 0.011}, "velocity change"),
    ("random", {"profile": "other", "amplitude": G, "qualifier": "rms"}, "not a stored test"),
])
def test_limits_are_checked_before_anything_is_sent(vcs, kind, params, words) -> None:
    n = len(vcs.transport.trace)
    with pytest.raises(CapabilityError, match=words):
        vcs.excite(kind, params)
    assert len(vcs.transport.trace) == n  # nothing went to the controller


def test_controller_alarm_is_a_fault_with_the_drive_off(tmp_path) -> None:
    """The amplifier's voltage limit (a model limit below the envelope) aborts the test."""
    with Lab.from_config({"shk1": shaker_table(par_U_max=1.0)}, time_scale=SCALE) as lab:
        d = lab.driver("shk1", timeout=0.5)
        with d:
            d.enable()
            with pytest.raises(DeviceFault, match="drive off"):
                d.excite("sine", {"frequency": 100.0, "amplitude": 20 * G, "qualifier": "pk"})
            assert sent(d)[-1] == "ABOR" and d.status() == "IDLE"
            assert any("+301" in (e.reply or "") for e in d.transport.trace)  # the reason


def test_amplifier_interlock_trips_the_running_test(vcs, lab) -> None:
    vcs.excite("sine", {"frequency": 80.0, "amplitude": G, "qualifier": "pk"})
    lab.faults("shk1").trip_interlock()
    with pytest.raises(DeviceFault, match="ALARM"):
        vcs.check_alarms()
    with pytest.raises(Exception, match="Interlock|interlock"):
        vcs.excite("sine", {"frequency": 80.0, "amplitude": G, "qualifier": "pk"})
    lab.faults("shk1").reset_interlock()
    assert vcs.safe_state() == []


def test_a_binding_without_the_limits_is_a_one_line_error() -> None:
    from rigs.drivers import make_driver

    table = shaker_table()
    del table["envelope"]["moving_mass"]
    with pytest.raises(ConfigError, match=r"devices\.shk1\.envelope: .*moving_mass") as e:
        make_driver(table, device_id="shk1", source="lab.toml")
    assert "\n" not in str(e.value)
    table = shaker_table()
    table["driver"]["profiles"] = {"nav": "three"}
    with pytest.raises(ConfigError, match=r"driver\.profiles\.nav"):
        make_driver(table, device_id="shk1", source="lab.toml")


LAB_RIG = f"""
name = "shaker lab"
[site]
latitude = "50.45 deg"
gravity = "9.80665 m/s^2"

[devices.shk1]
kind = "shaker"
fmu = "shaker"
spindle = "vertical"
driver = {{ transport = "scpi", dialect = "generic-vcs", resource = "TCPIP::127.0.0.1::1::SOCKET", profiles = {{ nav = 3 }} }}
[devices.shk1.envelope]
frequency = ["5 Hz", "3 kHz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "7.5 kg"
[devices.shk1.parameters]
psd_nav = "{PSD}"
par_level_sigma = 0.0
par_ctrl_sens_error = 0.0
par_fix_fn = 0.0
par_cross_ratio = 0.0
{{extra}}

[devices.dmm1]                       # the DUT (IA up, along the shaker) behind a DMM
kind = "accelerometer"
fmu = "accel_single_axis"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
channels = ["u_mean"]
[devices.dmm1.parameters]
k1 = 0.1
K0 = 0.0
K2 = 2.0e-3
ia_b_x = 0.0
ia_b_z = 1.0
pa_b_x = 1.0
pa_b_y = 0.0
oa_b_y = 1.0
oa_b_z = 0.0
dyn_model = 0
allan_N = 1.0e-5

[roles]
vib = "shk1"
meter = "dmm1"
"""

LAB_METHOD = """
method "shaker statements through the vibration controller"
version 1.0.0
purpose "sine, sweep, random and shock on the driver path"
unattended allowed
dut accelerometer { model "AV-20" serial required output voltage }
rig { vib : shaker  meter : voltmeter }
sequence {
  record meter for 2 s as level(a: 0 g)
  vib.sine 1 kHz at 2 g pk
  record meter for 2 s as level(a: 2 g)
  vib.sweep 20 Hz to 200 Hz at 1 g pk rate 30 oct/min
  wait 1 s
  vib.random profile "nav" at 1 g rms for 1 s
  vib.shock half_sine 20 g 11 ms
  vib.off
}
teardown { vib.off }
"""

# The FMU-backed lab's clock runs LAB_SCALE times the wall clock. A rectified mean 21 % low at
# x20 in a loaded suite was blamed on the speed; it was the cut steps (test_fmu_bridge_grid).
LAB_SCALE = 5.0


def _lab_run(tmp_path, extra: str = ""):
    """The FMU-backed lab in this process, a rig file bound to it, ``api.run_method`` on the
    driver path; the run's record (results and transaction trace) read back from its folder."""
    import json
    import tomllib

    from inertest_dsl import api
    from rigs.simulators.fmu_bridge import FmuBridge
    from tests.integration.lab_support import servers_closed, write_rig

    text = LAB_RIG.replace("{extra}", extra)
    rig = write_rig(tmp_path, text)
    method = tmp_path / "shaker.itm"
    method.write_text(LAB_METHOD, encoding="utf-8")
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


def test_shaker_statements_run_on_the_driver_path(tmp_path) -> None:
    """Every shaker statement goes out as the controller's commands, and the shaker model
    behind the simulator reaches the DUT: the DMM sees the rectified mean k1 K2 a^2 / 2. Each
    DMM sample is a whole step of the DUT model (test_fmu_bridge_grid); when a server's "now"
    cut steps short, the mean came out 13 % low in a CI run."""
    result, trace = _lab_run(tmp_path)
    assert result.status == "completed", result.fault
    levels = {r.row["a"]: r.row["u_mean"] for r in result.readings}
    shift = levels[2 * G] - levels[0.0]
    assert shift == pytest.approx(0.1 * 2e-3 * (2 * G) ** 2 / 2, rel=0.01)
    shk = [t["command"] for t in trace if t["device"] == "shk1"]
    for cmd in ("SINE:INIT", "SWE:INIT", "RAND:PROF 3", "RAND:INIT", "SHOC:INIT", "MEAS:LEV?",
                "STAT:LEV?"):
        assert cmd in shk, cmd
    assert shk[-1] == "ABOR" or trace[-1]["kind"] == "safe_state"


def test_a_limit_on_the_driver_path_aborts_to_the_safe_state(tmp_path) -> None:
    result, trace = _lab_run(tmp_path, extra="par_U_max = 1.0")
    assert result.status == "aborted" and "drive off" in str(result.fault)
    shk = [t for t in trace if t["device"] == "shk1"]
    assert [t["command"] for t in shk if t["kind"] == "write"][-1] == "ABOR"
    assert any(t["kind"] == "safe_state" and t["reply"] == "safe" for t in shk)

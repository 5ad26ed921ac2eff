"""Shared helpers of the virtual-lab tests: rig files, the FMU-backed lab, a driver rig."""

from __future__ import annotations

import contextlib
import socket
import tomllib
from pathlib import Path
from typing import Any, Callable

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.drivers.rig import DriverRig
from rigs.fmu.rig import FmuRig
from rigs.simulators.fmu_bridge import FmuBridge
from rigs.simulators.lab import Lab

REPO = Path(__file__).resolve().parents[2]

# site and a motorised dividing head behind an Acutrol-style controller, shared by both rigs
_SITE_AND_HEAD = """[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"

[devices.odg5]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
driver = { transport = "scpi", dialect = "acutrol", resource = "TCPIP::127.0.0.1::1::SOCKET" }
[devices.odg5.envelope]
angle = ["-720 deg", "720 deg"]
rate = "30 deg/s"
accel = "60 deg/s^2"
"""

IMU_RIG = f"""
name = "two-path imu"
{_SITE_AND_HEAD}
[devices.imu1]
kind = "imu"
fmu = "imu_triads"
truth = "{REPO}/rigs/truth/imu_nominal.toml"
driver = {{ transport = "udp", dialect = "xsens-mti", resource = "udp://127.0.0.1:1" }}

[roles]
head = "odg5"
imu = "imu1"
"""

THERMAL_RIG = f"""
name = "two-path thermal"
{_SITE_AND_HEAD}
[devices.ch1]
kind = "climatic_chamber"
fmu = "climatic_chamber"
driver = {{ transport = "ascii", dialect = "thermotron", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
safe_temperature = "25 degC"
[devices.ch1.parameters]
par_tau_out = 20.0
par_C_air = 500.0
[devices.ch1.envelope]
temperature = ["-70 degC", "100 degC"]
ramp = "5 K/min"

[devices.dmm1]
kind = "accelerometer"
fmu = "accel_single_axis"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
channels = ["u"]
[devices.dmm1.parameters]
k1 = 0.10197162
K0 = 24.516625
bias_tempco = 5.0e-5
scale_factor_tempco_rel = 5.0e-5
allan_N = 4.9e-4
tau_th = 20.0
T_sensor_noise = 0.0

[roles]
head = "odg5"
chamber = "ch1"
meter = "dmm1"
"""

IMU_METHOD = """
method "two-path 8-position triad"
version 1.0.0
purpose "the same plan on the FMU rig and through the real drivers"
dut imu { model "BINS-3" serial required }
rig { head : dividing_head(axes: 1)  imu : imu }
sequence { acc = imu.accel_triad_8pos(head: head, imu: imu, average: 6 s, settle: 1 s) }
teardown { head.move 0 deg }
"""

THERMAL_METHOD = """
method "two-path thermal tumble"
version 1.0.0
purpose "the same thermal plan on the FMU rig and through the real drivers"
dut accelerometer { model "AK-10" serial required }
rig { head : dividing_head(axes: 1)  chamber : climatic_chamber  meter : voltmeter }
sequence {
  tc = thermal.accel_linear(chamber: chamber, head: head, meter: meter, T_test: 40 degC,
                            ramp: 5 K/min, tolerance: 0.5 K, window: 2 min, timeout: 1 h,
                            dwell: 10 s, settle: 2 s)
}
teardown { head.move 0 deg  chamber.temperature 25 degC }
"""


class HandClock:
    """A lab clock the test moves by hand (``t``, lab seconds)."""

    time_scale = 1.0

    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def write_rig(tmp_path: Path, text: str, name: str = "lab.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return load_rig(p)


def plan_for(method: str, rig):
    res = check_source(SourceText("method.itm", method), rig)
    assert res.ok, res.sink.render()
    return res.plan


@contextlib.contextmanager
def virtual_lab(rig, time_scale: float, seed: int = 2, timeout: float = 5.0,
                truth: dict | None = None, monitor_period: float | None = None):
    """FMU-backed simulators for every device (the models' ``truth`` when given), and a
    DriverRig bound to them (its alarm monitor every ``monitor_period`` lab seconds)."""
    bridge = FmuBridge.from_rig(rig, seed=seed, truth=truth)
    devices = tomllib.loads(rig.text)["devices"]
    monitor = {} if monitor_period is None else {"monitor_period": monitor_period}
    try:
        with Lab.from_config(devices, time_scale=time_scale,
                             physics=bridge.physics_for(devices)) as lab:
            bridge.attach(lab.clock)
            drv = DriverRig(rig, resources=lab.resources, time_scale=time_scale,
                            on_mount=bridge.mount, **monitor,
                            driver_options={d: {"timeout": timeout} for d in rig.devices
                                            if rig.devices[d].kind != "imu"})
            try:
                yield lab, drv, bridge
            finally:
                drv.close()
        assert lab.closed
        assert servers_closed(lab), "a simulator socket is still open"
    finally:
        bridge.close()


def both_paths(tmp_path: Path, rig_text: str, method: str, time_scale: float, *,
               truth: dict | None = None, on_lab: Callable[[FmuBridge], None] | None = None,
               **lab: Any):
    """The same plan on the FMU rig (seed 1) and through the drivers on the virtual lab
    (:func:`virtual_lab` with ``lab``), both with the models' ``truth`` when given; both runs
    completed. ``on_lab(bridge)`` inspects the lab's models after the driver run. Returns
    (FMU result, driver result, the driver path's transactions)."""
    rig = write_rig(tmp_path, rig_text)
    plan = plan_for(method, rig)
    fmu = FmuRig(rig, truth=truth, seed=1)
    try:
        r_fmu = Executor(plan, fmu).run()
    finally:
        fmu.close()
    with virtual_lab(rig, time_scale, truth=truth, **lab) as (_, drv, bridge):
        r_drv = Executor(plan, drv, Operator()).run()
        trace = drv.transactions()
        if on_lab is not None:
            on_lab(bridge)
    assert r_fmu.status == "completed", r_fmu.fault
    assert r_drv.status == "completed", r_drv.fault
    return r_fmu, r_drv, trace


def servers_closed(lab) -> bool:
    """Every listening socket of the lab's servers is closed (checked on the objects, so that a
    port reused at once by a parallel test worker cannot look like a leak)."""
    for server in lab.servers.values():
        for sock in (getattr(getattr(server, "_srv", None), "socket", None),
                     getattr(server, "_sock", None)):
            if sock is not None and sock.fileno() != -1:
                return False
        transport = getattr(getattr(server, "_server", None), "transport", None)
        if transport is not None and not transport.is_closing():
            return False
    return True


def port_closed(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.2)
        return s.connect_ex(("127.0.0.1", port)) != 0


# a long soak on the thermal lab rig, for drills that interrupt a driver run mid-soak
SOAK_DRILL_METHOD = """method "soak drill on drivers"
version 1.0.0
purpose "a long soak to be signalled"
unattended allowed
dut accelerometer { model "AK-10" serial required }
rig { head : dividing_head(axes: 1)  chamber : climatic_chamber  meter : voltmeter }
setup { mount dut on head: z along spindle, y along zero_mark }
sequence {
  head.move 90 deg
  chamber.temperature 40 degC ramp 5 K/min
  chamber.soak until stable within 0.1 K over 30 min timeout 10 h
  record meter for 10 s as position(angle: 90 deg)
}
teardown { head.move 0 deg }
"""

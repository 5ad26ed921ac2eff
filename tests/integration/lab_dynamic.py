"""Rig files and methods of the dynamic-equipment lab tests (centrifuge, supplies, servo)."""

from __future__ import annotations

from tests.integration.lab_support import REPO

_SITE = """[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"
"""

CENTRIFUGE_RIG = f"""
name = "two-path centrifuge"
{_SITE}
[devices.cf1]
kind = "centrifuge"
fmu = "centrifuge"
driver = {{ transport = "scpi", dialect = "acutrol-centrifuge", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.cf1.envelope]
radius = "1.0 m"
rate = "600 rpm"
acceleration = "60 g"
accel = "20 rad/s^2"
[devices.cf1.parameters]
par_rate_noise = 1e-5

[devices.ak50]
kind = "accelerometer"
fmu = "accel_single_axis"
truth = "{REPO}/rigs/truth/ak50_centrifuge.toml"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
channels = ["u"]
[devices.ak50.envelope]
input_range = "50 g"
sample_rate = "100 Hz"

[roles]
arm = "cf1"
hgmeter = "ak50.u"
"""

# the example's linearity calibration, shortened: 5 levels up and down, short dwells
CENTRIFUGE_METHOD = """
method "two-path centrifuge linearity"
version 1.0.0
purpose "the same centrifuge plan on the FMU rig and through the real drivers"
dut accelerometer { model "AK-50" serial required }
rig { arm : centrifuge  hgmeter : voltmeter }
sequence {
  lin = accel.centrifuge_linear(arm: arm, meter: hgmeter, radius: 1 m, rated: 50 g,
                                fractions: [0.2, 0.4, 0.6, 0.8, 1.0],
                                descending: [1.0, 0.8, 0.6, 0.4, 0.2],
                                repeats: 1, settle: 2 s, dwell: 4 s, radius_u: 0.5 mm)
}
teardown { arm.stop }
"""

# ---------------------------------------------------------------- supplies and coils (E36xx)
_AK10 = {"k1": 0.102, "K0": 0.2, "delta_o": 2e-4, "delta_p": -1.5e-4, "allan_N": 4.9e-4,
         "V_nom": 15.0, "supply_sens_bias": 3e-3, "supply_sens_sf_rel": -1e-3,
         "mag_sens_bias_x": 15.0, "mag_sens_bias_y": -10.0, "mag_sens_bias_z": 8.0,
         "mag_sens_sf_x": 1.5, "mag_sens_sf_y": -1.0, "mag_sens_sf_z": 0.5,
         "mag_sens_bias_quad": 2e3}
_PARAMS = "\n".join(f"{k} = {v!r}" for k, v in _AK10.items())

# a dividing head behind an Acutrol-style controller, fast enough for short dwells
HEAD = """[devices.odg5]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
driver = { transport = "scpi", dialect = "acutrol", resource = "TCPIP::127.0.0.1::1::SOCKET" }
[devices.odg5.envelope]
angle = ["-720 deg", "720 deg"]
rate = "360 deg/s"
accel = "720 deg/s^2"
"""
SITE_AND_HEAD = _SITE + "\n" + HEAD

# the AV-20 of the acoustic lab rigs: IA along the horn's axis, its step means behind a DMM
AV20_K1, AV20_AREA, AV20_MASS = 0.10197162, 4e-4, 0.05


def horn_and_av20(sample_rate: str = "100 Hz", horn: str = "", dut: str = "") -> str:
    """Rig sections of the acoustic horn ``ac1`` (``generic-acoustic``) and the AV-20 ``av20``
    behind a 34465A (``u_mean``); ``horn`` and ``dut`` are extra parameter lines."""
    return f"""[devices.ac1]
kind = "acoustic"
fmu = "acoustic_chamber"
driver = {{ transport = "scpi", dialect = "generic-acoustic", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.ac1.envelope]
level = "160 dB_SPL"
frequency = ["45 Hz", "10 kHz"]
[devices.ac1.parameters]
par_tau = 0.2
{horn}
[devices.av20]
kind = "accelerometer"
fmu = "accel_single_axis"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
channels = ["u_mean"]
[devices.av20.envelope]
input_range = "50 g"
sample_rate = "{sample_rate}"
[devices.av20.parameters]
k1 = {AV20_K1!r}
K0 = 0.2
allan_N = 4.9e-4
dyn_model = 1
f0 = 2000.0
xi = 0.6
range = 490.0
acoustic_area = {AV20_AREA!r}
acoustic_mass = {AV20_MASS!r}
{dut}
"""

EMC_RIG = f"""
name = "driver-path supplies"
{SITE_AND_HEAD}
[devices.hc1]
kind = "helmholtz"
fmu = "helmholtz"
driver = {{ transport = "scpi", dialect = "keysight-e36xx", resource = "TCPIP::127.0.0.1::1::SOCKET", outputs = [1, 2, 3], compliance = "12 V" }}
sim = {{ load_ohm = 0.5 }}
[devices.hc1.envelope]
field = "2 mT"
current = "20 A"
[devices.hc1.parameters]
par_coil_constant_1 = 1.0e-4
par_coil_constant_2 = 1.0e-4
par_coil_constant_3 = 1.0e-4

[devices.ps1]
kind = "power_supply"
fmu = "power_supply"
driver = {{ transport = "scpi", dialect = "keysight-e36xx", resource = "TCPIP::127.0.0.1::1::SOCKET", power_on = "15 V" }}
[devices.ps1.envelope]
voltage = ["0 V", "18 V"]
current = "0.5 A"
[devices.ps1.parameters]
cmd_V = 15.0

[devices.ak10]
kind = "accelerometer"
fmu = "accel_single_axis"
channels = ["u"]
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.ak10.parameters]
{_PARAMS}

[roles]
head = "odg5"
coils = "hc1"
supply = "ps1"
meter = "ak10.u"
"""

_EMC = """method "driver-path {pid}"
version 1.0.0
purpose "the plan through the supply and coil drivers"
dut accelerometer {{ model "AK-10" serial required }}
rig {{
  head : dividing_head(axes: 1, spindle: horizontal)
  coils : helmholtz
  supply : power_supply
  meter : voltmeter
}}
sequence {{
  cal = {call}
}}
teardown {{ coils.off  supply.voltage 15 V  head.move 0 deg }}
"""
_FAST = "dwell: 2 s, settle: 0.5 s, rate: 360 deg/s"
EMC_METHODS = {
    "accel.supply_sensitivity": _EMC.format(
        pid="supply sensitivity",
        call="accel.supply_sensitivity(head: head, supply: supply, meter: meter, "
             f"supplies: [14 V, 15 V, 16 V], warmup: 1 s, {_FAST})"),
    "emc.accel_helmholtz": _EMC.format(
        pid="magnetic susceptibility",
        call=f"emc.accel_helmholtz(head: head, coils: coils, meter: meter, field: 1 mT, {_FAST})"),
}
_cc = __import__("math").cos(_AK10["delta_p"]) * __import__("math").cos(_AK10["delta_o"])
EMC_TRUTH = {
    "accel.supply_sensitivity": {"supply_sens_bias": _AK10["supply_sens_bias"],
                                 "supply_sens_sf_rel": _AK10["supply_sens_sf_rel"],
                                 "scale_factor_x": _AK10["k1"] * _cc},
    "emc.accel_helmholtz": {**{f"mag_sens_bias_{a}": _AK10[f"mag_sens_bias_{a}"] / _cc
                               for a in "xyz"},
                            **{f"mag_sens_sf_{a}": _AK10[f"mag_sens_sf_{a}"] for a in "xyz"}},
}

# ---------------------------------------------------------------- servo table (acutrol-servo)
SERVO_RIG = f"""
name = "driver-path servo table"
[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"
azimuth = "0 deg"
[devices.tt2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
settle = "0.1 s"
driver = {{ transport = "scpi", dialect = "acutrol-servo", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "100 deg/s"
accel = "500 deg/s^2"
[devices.tt2.servo]
axis = "inner"
sources = ["fg1.u_po"]
[devices.tt2.crossing_reader]
axis = "inner"
steps = ["1 deg", "10 deg"]
[devices.fg1]
kind = "floated_gyro"
fmu = "floated_gyro"
channels = ["i_tm", "omega_ind", "u_po"]
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.fg1.envelope]
sample_rate = "100 Hz"
[roles]
table = "tt2"
gyro = "fg1"
"""

SERVO_METHOD = """method "driver-path servo"
version 1.0.0
purpose "servo scheme through the external-input mode and the crossing latch"
dut gyro { model "FG-1" serial required }
rig {
  table : table_2axis
  gyro : channel
}
sequence {
  r = gyro.servo_vertical(servo_table: table, fgyro: gyro, revolutions: 0.25)
}
teardown { table.stop }
"""

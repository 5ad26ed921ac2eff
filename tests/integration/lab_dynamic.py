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

"""The virtual lab's FMU bridge samples the instrument on its own grid, whoever asks when.

The lab's servers each advance the bridge to their own "now" (a shaker query, a DMM sample, a
table readback), at wall-clock moments. A sample is the model's step mean over a whole sample
period: a step cut short at someone's "now" read a 1 kHz vibration nearly at one instant, and
one such DMM reading moved a 6-s record's rectified mean by up to 17 % (CI, 2026-12-21).
"""

from __future__ import annotations

import random

import pytest

from rigs.simulators.fmu_bridge import FmuBridge
from tests.integration.lab_support import write_rig

G = 9.80665

RIG = """
name = "bridge grid"
[site]
latitude = "50.45 deg"
gravity = "9.80665 m/s^2"

[devices.shk1]
kind = "shaker"
fmu = "shaker"
spindle = "vertical"
[devices.shk1.envelope]
frequency = ["5 Hz", "3 kHz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "7.5 kg"
[devices.shk1.parameters]
par_level_sigma = 0.0
par_ctrl_sens_error = 0.0
par_fix_fn = 0.0
par_cross_ratio = 0.0

[devices.dmm1]
kind = "accelerometer"
fmu = "accel_single_axis"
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
allan_N = 0.0
allan_B = 0.0
allan_K = 0.0

[roles]
vib = "shk1"
meter = "dmm1"
"""


class HandClock:
    """A lab clock the test moves by hand."""

    time_scale = 1.0

    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


@pytest.fixture
def bridge(tmp_path):
    b = FmuBridge.from_rig(write_rig(tmp_path, RIG), seed=2)
    clock = HandClock()
    b.attach(clock)
    yield b, clock
    b.close()


def _samples(b, clock, t: float, n: int, rng: random.Random) -> list[float]:
    """n DMM samples 20 ms apart after t, three other servers syncing at random in between."""
    got = []
    for _ in range(n):
        t += 0.02
        for _ in range(3):
            clock.t = t - rng.uniform(0.0, 0.02)
            b.sync()
        got.append(b.sample_at(t, "dmm1")[0])
        clock.t = t
    return got


def test_samples_are_whole_steps_whatever_times_the_servers_sync_at(bridge) -> None:
    b, clock = bridge
    rng = random.Random(5)
    still = _samples(b, clock, 0.0, 20, rng)
    vib = b.physics_for({"shk1": {"kind": "shaker"}})["shk1"]
    vib.command("excite", ("sine", {"frequency": 1000.0, "amplitude": 2 * G, "qualifier": "pk"}))
    shaken = _samples(b, clock, clock.t + 0.5, 200, rng)
    steps = [t1 - t0 for t0, t1 in zip(b.times, b.times[1:])]
    assert min(steps) == pytest.approx(1.0 / b.fs, rel=1e-6)
    assert max(steps) == pytest.approx(1.0 / b.fs, rel=1e-6)
    # each sample is a whole 10-ms mean over 10 drive periods: the fundamental cancels and
    # every sample reads the rectified k1 K2 a^2 / 2 (a cut step read up to k1 a = 2 V off it)
    k1, K2, a = 0.1, 2e-3, 2 * G
    base = sum(still) / len(still)
    assert max(abs(u - base - k1 * K2 * a**2 / 2) for u in shaken) < 1e-6

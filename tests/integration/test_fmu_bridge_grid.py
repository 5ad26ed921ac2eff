"""The virtual lab's FMU bridge samples the instrument on its own grid, whoever asks when.

The lab's servers each advance the bridge to their own "now" (a shaker query, a DMM sample, a
table readback), at wall-clock moments. A sample is the model's step mean over a whole sample
period. A step cut short at someone's "now" read a 1 kHz vibration nearly at one instant, up to
k1 a = 2 V off: one such reading among a 6-s record's 300 can move its 38-mV rectified mean by
17 % (CI saw it 13 % low).
"""

from __future__ import annotations

import random

import pytest

from rigs.simulators.fmu_bridge import FmuBridge
from tests.integration.lab_support import HandClock, write_rig
from tests.integration.test_driver_shaker import LAB_RIG

G = 9.80665

# the shaker test's lab: the DUT (IA up, along the shaker) behind a DMM, here without its noise
RIG = LAB_RIG.replace("{extra}", "").replace("allan_N = 1.0e-5", "allan_N = 0.0")
assert "allan_N = 0.0" in RIG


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

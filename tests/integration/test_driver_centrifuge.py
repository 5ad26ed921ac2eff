"""Centrifuge through the Acutrol-style rate-table dialect, against its loopback simulator; and
the two-path agreement of a centrifuge linearity method (FMU rig vs drivers on the lab).

Two-path tolerance rule: each estimated parameter of the two runs (independent noise seeds)
differs by less than 4 combined standard uncertainties, |a - b| < 4 sqrt(u_a^2 + u_b^2); the
pooled mean of the squared ratios stays below 4 (a systematic difference between the paths
would show as many large ratios, not one).
"""

from __future__ import annotations

import math

import pytest

from inertest_dsl.errors import CapabilityError, ConfigError
from inertest_dsl.rig import RateAxis
from rigs.drivers import make_driver
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed
from tests.integration.lab_dynamic import CENTRIFUGE_METHOD, CENTRIFUGE_RIG
from tests.integration.lab_support import both_paths

pytestmark = pytest.mark.wallclock

SCALE = 100.0
RPM = 2 * math.pi / 60
G = 9.80665


def _device(**driver):
    return {"kind": "centrifuge",
            "envelope": {"radius": "1.0 m", "rate": "600 rpm", "acceleration": "60 g",
                         "accel": "20 rad/s^2"},
            "driver": {"transport": "scpi", "dialect": "acutrol-centrifuge",
                       "resource": "TCPIP::10.0.0.9::9888::SOCKET", **driver}}


@pytest.fixture
def lab():
    with Lab.from_config({"cf1": _device(payload="2 kg", capacity="100 g*kg")},
                         time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def arm(lab: Lab):
    a = lab.driver("cf1", timeout=0.5)
    a.enable()
    yield a
    a.close()


def _lines(arm) -> list[str]:
    return [e.command for e in arm.transport.trace]


def test_spin_ramp_readback_and_stop_to_rest(arm) -> None:
    assert isinstance(arm, RateAxis)
    w = math.sqrt(20 * G / 1.0)                       # 20 g at 1 m
    arm.set_rate(w)
    assert arm.rate() == pytest.approx(w, rel=1e-3)
    lines = _lines(arm)
    ramp = next(i for i, ln in enumerate(lines) if ln.startswith(":demand:ramp"))
    demand = next(i for i, ln in enumerate(lines) if ln.startswith(":demand:rate"))
    assert ramp < demand                              # ramp limit before the first demand
    assert f"{w / RPM:.5f}" in lines[demand]          # demanded in rpm
    assert any(ln.startswith(":status:atspeed?") for ln in lines[demand:])
    arm.stop()
    assert arm.at_rest() and abs(arm.rate()) < 1e-9
    assert all(e.reply is not None or e.kind == "write" for e in arm.transport.trace)


def test_limits_are_checked_before_any_command(arm) -> None:
    n = len(arm.transport.trace)
    with pytest.raises(CapabilityError, match="rate"):
        arm.set_rate(700 * RPM)                       # above 600 rpm
    # 100 g*kg / 2 kg = 50 g with the payload, below the 60 g machine rating
    with pytest.raises(CapabilityError, match=r"50 g \(capacity 100 g\*kg with 2 kg payload\)"):
        arm.set_rate(math.sqrt(55 * G))
    assert len(arm.transport.trace) == n              # nothing was sent
    arm.set_rate(math.sqrt(49 * G))                   # just inside: accepted
    arm.stop()


def test_safe_state_decelerates_to_rest_before_the_interlock_opens(arm) -> None:
    arm.set_rate(150 * RPM)                          # 25 g at 1 m
    start = len(arm.transport.trace)
    assert arm.safe_state() == []
    lines = _lines(arm)[start:]
    stop = next(i for i, ln in enumerate(lines) if ln.startswith(":demand:stop"))
    rest = max(i for i, ln in enumerate(lines) if ln.startswith(":status:atrest?"))
    opened = next(i for i, ln in enumerate(lines) if ln.startswith(":interlock:open"))
    assert stop < rest < opened
    assert arm.transport.trace[start + rest].reply == "1"


def test_binding_errors_are_one_line() -> None:
    dev = _device(payload="2 kg")
    with pytest.raises(ConfigError, match="payload and capacity go together"):
        make_driver(dev, device_id="cf1", source="lab.toml")
    dev = _device(payload="2 kg", capacity="lots")
    with pytest.raises(ConfigError, match=r"lab.toml: devices.cf1.driver.capacity"):
        make_driver(dev, device_id="cf1", source="lab.toml")
    dev = _device()
    del dev["envelope"]["radius"]
    with pytest.raises(ConfigError, match="envelope.radius"):
        make_driver(dev, device_id="cf1", source="lab.toml")


def test_centrifuge_linearity_two_paths_agree(tmp_path) -> None:
    def arm_at_rest(bridge) -> None:   # teardown on the driver path
        assert bridge.rig.centrifuges["cf1"].true[0] == 0.0

    r_fmu, r_drv, trace = both_paths(tmp_path, CENTRIFUGE_RIG, CENTRIFUGE_METHOD, 20.0,
                                     on_lab=arm_at_rest)
    a, b = r_fmu.estimates["lin"], r_drv.estimates["lin"]
    ratios = {n: abs(p.value - b.parameters[n].value) / math.hypot(p.u, b.parameters[n].u)
              for n, p in a.parameters.items() if p.u > 0}
    assert max(ratios.values()) < 4.0, ratios
    assert sum(r * r for r in ratios.values()) / len(ratios) < 4.0, ratios
    # both recover the injected scale factor within their uncertainty
    for est in (a, b):
        k = est.parameters["scale_factor_x"]
        assert abs(k.value - 0.010197162) < 4 * k.u
    assert any(t["command"].startswith(":demand:rate") for t in trace)
    assert any(t["kind"] == "safe_state" or t["command"].startswith(":demand:stop") for t in trace)

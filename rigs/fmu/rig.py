"""FmuRig: the rig file's devices as FMU co-simulation models on a virtual clock.

Data flow: the rig file and truth (:mod:`rigs.fmu.truth`) give each FMU its start values; the
devices (:mod:`rigs.fmu.devices`) turn protocol commands into FMU inputs; this module computes
the DUT's true specific force and angular rate from the positioner truth, the mount, site
gravity, latitude and Earth rate, feeds them to the instrument FMU and
advances time (long waits coarsely); record windows (:mod:`rigs.fmu.window`) step the DUT at its
sample period. :func:`open_rig` is the ``inertest.rigs`` factory named ``fmu``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Collection, Mapping, Sequence

import numpy as np

from inertest_dsl import kinematics as K
from inertest_dsl.catalogue import family, safe_state_order
from inertest_dsl.errors import ConfigError, RigError
from inertest_dsl.rig import SampleBlock
from inertest_dsl.rigfile import Device, RigFile

from . import vibration  # noqa: F401 - registers the shaker and acoustic exciters
from .arm import FmuCentrifuge, centrifuge_start
from .devices import FmuChamber, FmuInstrument, FmuPositioner, RoleChannel, VirtualClock
from .pose import SinglePose
from .servo import SERVO_STEP
from .exciters import EXCITERS, FmuExciter, make_exciter
from .slave import FmuInstance, check_names
from .truth import expected_value, load_truth
from .window import acquire_window, iter_window

__all__ = ["FmuRig", "open_rig", "load_truth", "FmuPositioner", "FmuChamber", "FmuInstrument",
           "RoleChannel", "VirtualClock"]

COARSE_STEP = 10.0  # s, equipment FMUs during waits (positioner profiles are analytic)
POLL_STEP = 0.1  # s, while waiting for in-position / rate-stable
DUT_MODELS = {"accel_single_axis", "imu_triads", "rate_gyro", "floated_gyro", "optical_gyro", "dtg",
              "gyro_block"}
CASE_T_INPUT = {"accel_single_axis": "T_case", "rate_gyro": "T_case", "imu_triads": "T",
                "floated_gyro": "T", "optical_gyro": "T", "dtg": "T", "gyro_block": "T"}
OPTICAL_TYPES = {"fog": 0, "rlg": 1}  # device kind -> optical_gyro gyro_type


def _model_name(binding: str) -> str:
    return Path(binding).name.removesuffix(".fmu")


def _opens(dev_id: str, dev: Device, devices: Collection[str] | None) -> bool:
    """Whether a run opens this device: every device when the plan's set is unknown; else the
    devices the plan binds, plus every positioner and chamber, because those carry or surround
    the DUT whether or not the method commands them (an unbound DUT is simply not mounted, an
    unbound shaker or centrifuge is idle and carries nothing)."""
    if devices is None or dev_id in devices:
        return True
    return family(dev.kind) in ("positioner", "chamber")


class FmuRig:
    """All FMU-bound devices of a rig file, co-simulated on one virtual clock."""

    def __init__(self, rig: RigFile, truth: Mapping[str, Mapping[str, Any]] | None = None,
                 seed: int = 1, truth_file: str | None = None,
                 devices: Collection[str] | None = None) -> None:
        self.rigfile, self.seed = rig, seed
        self.simulated = True
        self.on_mount: Callable[[str, np.ndarray], None] | None = None  # e.g. a test's observer
        self.t = 0.0
        self.clock = VirtualClock(self)
        self.time_share: Any = None  # a parallel block's scheduler (SharedTime), while it runs
        self.positioners: dict[str, FmuPositioner] = {}
        self.chambers: dict[str, FmuChamber] = {}
        self.instruments: dict[str, FmuInstrument] = {}
        self.centrifuges: dict[str, FmuCentrifuge] = {}
        self.exciters: dict[str, FmuExciter] = {}
        self.instances: list[FmuInstance] = []
        self.unopened: set[str] = set()  # FMU-bound devices this run's plan does not use
        self.truth: dict[str, dict[str, Any]] = {}
        self.injected: dict[str, dict[str, Any]] = {}
        self.mount_role: str | None = None
        self.C_b_p = np.eye(3)
        self.steps = 0
        self._mount_version = 0
        self._pose_key: tuple | None = None
        self._pose_val = None
        self._inputs_key: tuple | None = None
        self._arm_tilt: float | None = None
        self._single_key: tuple | None = None
        self._single: SinglePose | None = None
        base = Path(rig.path).parent if rig.path else Path(".")
        try:
            # equipment first: a DUT inside a chamber starts at the chamber's OUT temperature
            items = list(enumerate(rig.devices.items()))
            items.sort(key=lambda x: _model_name(x[1][1].fmu or "") in DUT_MODELS)
            for i, (dev_id, dev) in items:
                if dev.fmu is None:
                    continue
                if not _opens(dev_id, dev, devices):
                    self.unopened.add(dev_id)
                    continue
                self._add(dev_id, dev, i, truth, truth_file, base)
        except Exception:
            self.close()
            raise
        self.role_to_device = {r: t.split(".", 1) for r, t in rig.roles.items()}
        self._temperature = 298.15

    def _add(self, dev_id: str, dev: Device, i: int, truth, truth_file, base: Path) -> None:
        model = _model_name(dev.fmu or "")
        start: dict[str, Any] = dict(dev.parameters)
        if model == "positioner":
            start.setdefault("par_n_axes", max(dev.axes, 1))
            start.setdefault("par_rng_seed", self.seed * 1000 + i)
            for k in range(1, max(dev.axes, 1) + 1):
                if "rate" in dev.envelope:
                    start.setdefault(f"par_rate_max_{k}", dev.envelope["rate"])
                if "accel" in dev.envelope:
                    start.setdefault(f"par_accel_max_{k}", dev.envelope["accel"])
        elif model == "climatic_chamber":
            start.setdefault("par_rng_seed", self.seed * 1000 + i)
        elif model == "centrifuge" or model in EXCITERS:
            if model in EXCITERS:
                start = {k: v for k, v in start.items() if not isinstance(v, str)}  # psd_* profiles
            if truth and dev_id in truth:  # equipment truth: radius error, coil-constant error
                check_names(model, truth[dev_id].keys(), source="truth")
                start.update(truth[dev_id])
                self.truth[dev_id] = dict(truth[dev_id])
            if model in EXCITERS:
                self.exciters[dev_id] = make_exciter(self, dev_id, dev, model, start,
                                                     self.seed * 1000 + i)
                return
            for k, v in centrifuge_start(dev, self.seed * 1000 + i).items():
                start.setdefault(k, v)
        elif model in DUT_MODELS:
            tr: dict[str, Any] = {}
            path = truth_file or dev.truth
            if path:
                tr.update(load_truth(path, base))
            if truth and dev_id in truth:
                tr.update(truth[dev_id])
            check_names(model, tr.keys(), source=str(path or "truth"))
            if model == "gyro_block":  # each gyro's axes: unit, perpendicular, right-handed
                from .block_truth import check_block_truth

                check_block_truth(tr, str(path or "truth"))
            self.truth[dev_id] = dict(tr)
            self.injected[dev_id] = {**dev.parameters, **tr}  # rig-file parameters included
            start.update(tr)
            start.setdefault("rng_seed", self.seed * 1000 + i)
            if model == "optical_gyro":
                self._optical_start(dev_id, dev, start)
            if self.chambers:
                T0 = next(iter(self.chambers.values())).true_out()
                start.setdefault(CASE_T_INPUT[model], T0)
        else:
            known = ", ".join(["positioner", "climatic_chamber", "centrifuge", *EXCITERS,
                               *sorted(DUT_MODELS)])
            raise ConfigError(f"{self.rigfile.path}: devices.{dev_id}.fmu: unknown model "
                              f"'{model}' (models: {known})")
        fmu = FmuInstance(model, start, dev_id)
        self.instances.append(fmu)
        if model == "positioner":
            self.positioners[dev_id] = FmuPositioner(self, dev_id, dev, fmu)
        elif model == "climatic_chamber":
            self.chambers[dev_id] = FmuChamber(self, dev_id, dev, fmu)
        elif model == "centrifuge":
            self.centrifuges[dev_id] = FmuCentrifuge(self, dev_id, dev, fmu)
        else:
            fs = float(start.get("fs", dev.envelope.get("sample_rate", 100.0)))
            self.instruments[dev_id] = FmuInstrument(self, dev_id, dev, model, fmu, fs)

    def _optical_start(self, dev_id: str, dev: Device, start: dict[str, Any]) -> None:
        """gyro_type from the device kind (fog/rlg); the FMU's fs from the sample rate."""
        if dev.kind in OPTICAL_TYPES:
            given = start.get("gyro_type", OPTICAL_TYPES[dev.kind])
            if int(given) != OPTICAL_TYPES[dev.kind]:
                raise ConfigError(f"{self.rigfile.path}: devices.{dev_id}: gyro_type = {given} "
                                  f"contradicts kind = \"{dev.kind}\"")
            start["gyro_type"] = OPTICAL_TYPES[dev.kind]
        if "sample_rate" in dev.envelope:
            start.setdefault("fs", float(dev.envelope["sample_rate"]))
        self.injected[dev_id]["gyro_type"] = start.get("gyro_type", 0)

    # ------------------------------------------------------------ Rig protocol
    def device(self, role: str) -> Any:
        target = self.role_to_device.get(role)
        if target is None:
            raise RigError(f"role '{role}' is not bound in {self.rigfile.path}", rig="fmu",
                           command="device")
        dev_id = target[0]
        sel = target[1] if len(target) > 1 else None
        for table in (self.positioners, self.chambers, self.centrifuges, self.exciters):
            if dev_id in table:
                return table[dev_id]
        if dev_id in self.instruments:
            return RoleChannel(self.instruments[dev_id], sel)
        if dev_id in self.unopened:
            raise RigError(f"device '{dev_id}' of role '{role}' was not opened: the run's plan "
                           f"does not bind it", rig="fmu", command="device")
        raise RigError(f"device '{dev_id}' of role '{role}' has no FMU binding", rig="fmu",
                       command="device")

    def mount(self, fixture_role: str, C_b_p: np.ndarray) -> None:
        target = self.role_to_device.get(fixture_role)
        self.mount_role = target[0] if target else None
        self.C_b_p = np.asarray(C_b_p, dtype=float).reshape(3, 3)
        self._mount_version += 1
        for inst in self.instruments.values():
            inst.mounted(self._mount_version)  # per-mount draws of the model (run_index)
        self._update_dut_inputs()
        if self.on_mount is not None:
            self.on_mount(fixture_role, self.C_b_p)

    def equipment(self) -> list[dict[str, Any]]:
        """REC-15/16: every simulated device with its FMU model and source hash."""
        from .build import source_hash

        out = []
        for inst in self.instances:
            out.append({"device": inst.name, "model": inst.model, "fmu_sha256": source_hash(inst.model),
                        "simulated": True})
        return out

    def ambient(self) -> dict[str, float]:
        """Simulated laboratory conditions (CND-30): SI values, the chamber's environment."""
        T_env = 296.15
        for c in self.chambers.values():
            T_env = float(c.device.parameters.get("par_T_env", T_env))
        return {"temperature": T_env, "pressure": 750 * 133.322387415, "humidity": 0.50}

    def expected_value(self, procedure: str, parameter: str,
                       T_dut: float | None = None) -> float | None:
        """The injected model value an estimated ``parameter`` of ``procedure`` estimates (at
        ``T_dut`` K), or None; works after :meth:`close` (``TruthLabels`` protocol)."""
        return expected_value(self.injected, procedure, parameter, T_dut,
                              gravity=self.rigfile.site.gravity)

    def guard_temperature(self, role: str, target: float, band: float) -> None:
        """The models hold their setpoints exactly: nothing drifts, nothing to watch."""

    def transactions(self, since: int = 0) -> list[dict[str, Any]]:
        """No instrument traffic on a co-simulation."""
        return []

    def safe_state(self) -> None:
        """Exciters off and centrifuges stopped, then positioners to rest, chambers to standby
        and supplies to their safe level (the catalogue's order); every device is attempted."""
        errors = []
        devices: dict[str, Any] = {**self.exciters, **self.centrifuges, **self.positioners,
                                   **self.chambers}
        order = safe_state_order({d: self.rigfile.devices[d].kind for d in devices})
        for dev_id, dev in ((d, devices[d]) for d in order):
            try:
                dev.safe_state()
            except Exception as e:  # noqa: BLE001 - the other devices must still be made safe
                errors.append(f"{dev_id}: {type(e).__name__}: {e}")
        if errors:
            raise RigError("safe state incomplete: " + "; ".join(errors), rig="fmu",
                           command="safe_state", status="incomplete")

    def close(self) -> None:
        for inst in self.instances:
            try:
                inst.terminate()
            except Exception:  # closing must never hide the original error
                pass
        self.instances = []

    # ------------------------------------------------------------ kinematics
    def _pose(self, angles_offset: np.ndarray | None = None):
        """True (f^b, ω^b) of the DUT now, or for per-sample angle offsets (vectorised).

        The static pose is cached on (angles, rates, mount): long waits and static records
        reuse it instead of recomputing the chain.
        """
        if angles_offset is None:
            pos = self.positioners.get(self.mount_role or "")
            arm = self.centrifuges.get(self.mount_role or "")
            key = (pos.state[:, :2].tobytes() if pos is not None else
                   arm.state[:7].tobytes() if arm is not None else b"", self._mount_version)
            if key == self._pose_key:
                return self._pose_val
            val = self._pose_compute(None)
            self._pose_key, self._pose_val = key, val
            return val
        return self._pose_compute(angles_offset)

    def _pose_compute(self, angles_offset: np.ndarray | None):
        lat = self.rigfile.site.latitude or 0.0
        g = self.rigfile.site.gravity
        arm = self.centrifuges.get(self.mount_role or "")
        if arm is not None:
            f, w, _ = self._arm_pose(arm)
            return f[None, :], w[None, :]
        pos = self.positioners.get(self.mount_role or "")
        if pos is None:
            C = self.C_b_p[None, :, :]
            f = g * C[:, 2, :]
            w = np.einsum("nji,j->ni", C, K.earth_rate_level(lat))
            return f, w
        if angles_offset is None:       # one sample: plain 3x3 algebra (pose_batch to ~1e-15)
            return self._single_pose(pos)(pos.state[:, 0].tolist(), pos.state[:, 1].tolist())
        angs = pos.state[None, :, 0] + angles_offset
        return K.pose_batch(pos.axes, angs, pos.state[:, 1], self.C_b_p, g, lat, self._tilt(pos))

    def _single_pose(self, pos: FmuPositioner) -> SinglePose:
        key = (pos.id, self._mount_version)
        if self._single_key != key:
            self._single_key = key
            self._single = SinglePose(pos.axes, self.C_b_p, self.rigfile.site.gravity,
                                      self.rigfile.site.latitude or 0.0, self._tilt(pos))
        return self._single

    def _arm_pose(self, arm: FmuCentrifuge):
        """f^b, ω^b, C_b^l of the DUT on the arm, from the model's true state."""
        rate, rate_dot, theta, radius, stage_rate, stage_angle = arm.true
        tilt = float(arm.fmu.get("par_tilt")[0]) if self._arm_tilt is None else self._arm_tilt
        self._arm_tilt = tilt
        return K.centrifuge_pose(rate, rate_dot, radius, theta, arm.mounted(self.C_b_p),
                                 self.rigfile.site.gravity, self.rigfile.site.latitude or 0.0,
                                 tilt, stage_angle, stage_rate)

    def body_attitude(self) -> np.ndarray:
        """C_b^l of the DUT now (true pose): what a field held in body axes is solved with."""
        arm = self.centrifuges.get(self.mount_role or "")
        if arm is not None:
            return self._arm_pose(arm)[2]
        pos = self.positioners.get(self.mount_role or "")
        if pos is None:
            return self.C_b_p
        return K.chain(pos.axes, list(pos.state[:, 0]), self.C_b_p, self._tilt(pos))

    def _tilt(self, pos: FmuPositioner) -> np.ndarray:
        p = pos.device.parameters
        tx, ty = float(p.get("par_tilt_x", 0.0)), float(p.get("par_tilt_y", 0.0))
        if tx == 0.0 and ty == 0.0:
            return np.eye(3)
        return K.rot((1, 0, 0), tx) @ K.rot((0, 1, 0), ty)

    def dut_sensor_temperature(self) -> float | None:
        for inst in self.instruments.values():
            if inst.read_T is not None:
                return float(inst.read_T()[0])
        return None

    def _dut_temperature(self) -> float:
        for c in self.chambers.values():
            return c.true_out()
        return self._temperature

    def _update_dut_inputs(self) -> None:
        if not self.instruments:
            return
        f, w = self._pose()
        T = self._dut_temperature()
        key = (id(f), T, tuple(e.version for e in self.exciters.values()))
        if key == self._inputs_key:
            return
        self._inputs_key = key
        extra: dict[str, Any] = {}
        if self.exciters:
            C_b_l = self.body_attitude()
            for e in self.exciters.values():
                extra.update(e.dut_inputs(C_b_l))
        for inst in self.instruments.values():
            inst.set_inputs(*f[0], *w[0])
            inst.set_temp(T)
            if extra:
                inst.set_extra(extra)

    # ------------------------------------------------------------ time
    def _step_equipment(self, h: float) -> None:
        for p in self.positioners.values():
            before = p.state.copy() if p.readers else None
            if p.servos:
                p.servo_step(h)
            p.fmu.do_step(self.t, h)
            p.refresh()
            if before is not None:
                p.scan_crossings(self.t, h, before)
        for a in self.centrifuges.values():
            a.fmu.do_step(self.t, h)
            a.refresh()
        for e in self.exciters.values():
            e.fmu.do_step(self.t, h)
            e.refresh()
        for c in self.chambers.values():
            c.fmu.do_step(self.t, h)
            c.refresh()
        self.steps += (len(self.positioners) + len(self.chambers) + len(self.centrifuges)
                       + len(self.exciters))

    # ------------------------------------------------------------ shared time (parallel blocks)
    time_kind = "virtual"

    def share_time(self, share: Any) -> None:
        """While a parallel block runs, its branches wait through ``share`` (``SharedTime``)."""
        self.time_share = share

    def pass_time(self, dt: float, h_max: float) -> None:
        """The scheduler lets ``dt`` s pass for every model."""
        self._advance(dt, h_max)

    def _branch_share(self) -> Any:
        share = self.time_share
        return share if share is not None and share.in_branch() else None

    def advance(self, dt: float, h_max: float = COARSE_STEP) -> None:
        share = self._branch_share()
        if share is not None:
            share.wait(dt, h_max)
            return
        self._advance(dt, h_max)

    def _advance(self, dt: float, h_max: float = COARSE_STEP) -> None:
        end = self.t + dt
        loops = [lp for p in self.positioners.values() for lp in p.servos.values()]
        if loops:
            h_max = max(h_max, SERVO_STEP)
        while self.t < end - 1e-9:
            h = min(h_max, end - self.t)
            self._update_dut_inputs()
            for inst in self.instruments.values():
                inst.fmu.do_step(self.t, h)
            for lp in loops:
                lp.after_source_step(float(lp._read()[0]))
            self._step_equipment(h)
            self.t += h
            self.steps += len(self.instruments)

    def advance_until(self, done, timeout: float, what: str) -> None:
        """Step until ``done()``; the first step comes before the first test, because the
        status outputs only reflect a new command after a doStep."""
        share = self._branch_share()
        if share is not None:  # a branch of a parallel block: the scheduler polls
            if not share.wait_until(done, timeout):
                raise RigError(f"{what}: not done after {timeout:g} s of virtual time",
                               rig="fmu", command=what, function="doStep", status="timeout")
            return
        t0 = self.t
        self.advance(POLL_STEP, POLL_STEP)
        while not done():
            if self.t - t0 > timeout:
                raise RigError(f"{what}: not done after {timeout:g} s of virtual time",
                               rig="fmu", command=what, function="doStep", status="timeout")
            self.advance(POLL_STEP, POLL_STEP)

    def acquire(self, inst: FmuInstrument, duration: float, interval: float | None,
                channels: Sequence[str] | None) -> SampleBlock:
        """One record window (:func:`rigs.fmu.window.acquire_window`)."""
        return acquire_window(self, inst, duration, interval, channels)

    def acquire_blocks(self, inst: FmuInstrument, duration: float, interval: float | None,
                       channels: Sequence[str] | None, block_samples: int):
        """One record window in blocks of about ``block_samples`` samples (constant memory)."""
        return iter_window(self, inst, duration, interval, channels, block_samples)


def open_rig(rigfile: RigFile, *, seed: int | None = None, truth_file: str | None = None,
             time_scale: float = 1.0, build: bool = True,
             on_mount: Callable[[str, np.ndarray], None] | None = None,
             devices: Collection[str] | None = None,
             truth: Mapping[str, Mapping[str, Any]] | None = None) -> FmuRig:
    """``inertest.rigs`` factory ``fmu``: build the models if asked, then co-simulate them
    (only ``devices`` and the positioners and chambers, when given; see :func:`_opens`).
    ``truth`` overrides model parameters per device on top of the truth files."""
    if build:
        from .build import build_all

        build_all()
    rig = FmuRig(rigfile, truth, seed=1 if seed is None else seed, truth_file=truth_file,
                 devices=devices)
    rig.on_mount = on_mount
    return rig

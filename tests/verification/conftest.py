"""Helpers of the dry-run verification: rig files and truths in tmp dirs, plans, runs, truth maps.

The tests go through the real path: method text -> ``check_source`` against a rig file written to
a tmp dir -> ``inertest_dsl.api.run_method`` on ``FmuRig`` with an injected truth -> estimates vs.
truth.
Helpers are reached through the ``kit`` fixture (tests/conftest.py has the same module name).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np
import pytest
from scipy import stats as sps

from inertest_dsl import plan as P
from inertest_dsl.check import check_source
from inertest_dsl.api import run_method
from inertest_dsl.executor import RunResult
from inertest_dsl.rigfile import RigFile, load_rig
from inertest_dsl.source import SourceText

LAT_DEG = 50.45
G_SITE = 9.8107
T_H = 298.15

# ------------------------------------------------------------------ rig files

_HEAD = """
[devices.odg5]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
settle = "0.1 s"
[devices.odg5.envelope]
angle = ["-720 deg", "720 deg"]
rate = "{head_rate}"
accel = "{head_accel}"
"""
_TABLE = """
[devices.rt1]
kind = "rate_table"
spindle = "vertical"
fmu = "positioner"
settle = "0.1 s"
[devices.rt1.envelope]
angle = ["-1e9 deg", "1e9 deg"]
rate = "500 deg/s"
accel = "{table_accel}"
"""
_CHAMBER = """
[devices.ch1]
kind = "climatic_chamber"
fmu = "climatic_chamber"
safe_temperature = "25 degC"
[devices.ch1.envelope]
temperature = ["-70 degC", "100 degC"]
ramp = "600 K/min"
stability = "0.1 K"
"""
_ACCEL = """
[devices.ak10]
kind = "accelerometer"
fmu = "accel_single_axis"
channels = ["u"]{truth}
[devices.ak10.envelope]
input_range = "10 g"
sample_rate = "100 Hz"
"""
_IMU = """
[devices.imu1]
kind = "imu"
fmu = "imu_triads"{truth}
channels = ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"]
[devices.imu1.envelope]
input_range = "10 g"
rate_range = "400 deg/s"
sample_rate = "100 Hz"
"""
_GYRO = """
[devices.rg1]
kind = "gyro"
fmu = "rate_gyro"{truth}
channels = ["u"]
noise = {{ u = "3e-4 V" }}
[devices.rg1.envelope]
rate_range = "450 deg/s"
sample_rate = "100 Hz"
"""
_BLOCKS = {"head": (_HEAD, "odg5"), "table": (_TABLE, "rt1"), "chamber": (_CHAMBER, "ch1"),
           "meter": (_ACCEL, "ak10.u"), "imu": (_IMU, "imu1"), "rate_gyro": (_GYRO, "rg1.u")}
DEVICE_OF = {"head": "odg5", "table": "rt1", "chamber": "ch1", "meter": "ak10", "imu": "imu1",
             "rate_gyro": "rg1"}

# a fast chamber: continuous PI control (no compressor hysteresis), no ramp limit, small OUT lag
FAST_CHAMBER = {"par_stage_logic": False, "par_ramp_max": 0.0, "par_tau_out": 5.0,
                "par_P_heat_max": 2.0e5, "par_Q_cool_cascade": 2.0e5, "par_Kp": 5.0e4,
                "par_Ti": 20.0}


def rig_text(roles: Iterable[str], *, latitude: float = LAT_DEG, gravity: float = G_SITE,
             gravity_u: float = 0.0, head_rate: str = "360 deg/s",
             head_accel: str = "3600 deg/s^2", table_accel: str = "2000 deg/s^2",
             parameters: Mapping[str, Mapping[str, Any]] | None = None, truth_file: str | None = None) -> str:
    """A rig file with the devices of ``roles`` (head, table, chamber, meter, imu)."""
    roles = list(roles)
    out = ['name = "dry-run test rig"', "[site]", f'latitude = "{latitude!r} deg"',
           f'gravity = "{gravity!r} m/s^2"', f'gravity_u = "{gravity_u!r} m/s^2"',
           'azimuth = "0 deg"']
    for r in roles:
        truth = f'\ntruth = "{truth_file}"' if truth_file else ""
        block = _BLOCKS[r][0].format(head_rate=head_rate, head_accel=head_accel,
                                     table_accel=table_accel, truth=truth)
        out.append(block)
        dev = DEVICE_OF[r]
        params = dict((parameters or {}).get(r, {}))
        if r == "chamber":
            params = {**FAST_CHAMBER, **params}
        if params:
            out.append(f"[devices.{dev}.parameters]")
            for k, v in params.items():
                out.append(f"{k} = {_toml(v)}")
    out.append("[roles]")
    for r in roles:
        out.append(f'{r} = "{_BLOCKS[r][1]}"')
    return "\n".join(out) + "\n"


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(float(v)) if isinstance(v, float) else repr(v)


def write_truth(path: Path, truth: Mapping[str, float]) -> Path:
    path.write_text("".join(f"{k} = {_toml(v)}\n" for k, v in truth.items()), encoding="utf-8")
    return path


def write_rig(dir_: Path, roles: Iterable[str], name: str = "rig.toml", **kw: Any) -> RigFile:
    p = Path(dir_) / name
    p.write_text(rig_text(roles, **kw), encoding="utf-8")
    return load_rig(p)


# ------------------------------------------------------------------ methods and plans

_RIG_DECL = {"head": "head : dividing_head(axes: 1, spindle: horizontal)",
             "table": "table : rate_table(axes: 1)", "chamber": "chamber : climatic_chamber",
             "meter": "meter : voltmeter", "imu": "imu : imu",
             "rate_gyro": "rate_gyro : voltmeter"}


def method_text(roles: Iterable[str], sequence: str, *, dut: str = "imu",
                procedures: str = "", teardown: str = "", criteria: str = "",
                title: str = "dry-run verification") -> str:
    rig = "\n".join(f"  {_RIG_DECL[r]}" for r in roles)
    model = {"accelerometer": "AK-10", "gyro": "RG-1"}.get(dut, "BINS-3")
    txt = (f'method "{title}"\nversion 1.0.0\npurpose "closed-loop dry run"\n\n'
           f'dut {dut} {{\n  model "{model}"\n  serial required\n}}\n\nrig {{\n{rig}\n}}\n\n'
           f"{procedures}\n"
           f"sequence {{\n{sequence}\n}}\n")
    if teardown:
        txt += f"\nteardown {{\n{teardown}\n}}\n"
    if criteria:
        txt += f"\ncriteria {{\n{criteria}\n}}\n"
    return txt


def compile_plan(text: str, rig: RigFile, name: str = "dry_run.itm") -> P.Plan:
    res = check_source(SourceText(name, text), rig)
    errors = [d for d in res.sink.items if d.severity == "error"]
    assert not errors and res.plan is not None, res.sink.render()
    return res.plan


def dry_run(plan: P.Plan, rig: RigFile, truth: Mapping[str, Mapping[str, Any]], seed: int = 1,
            keep_raw: bool = False) -> RunResult:
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={k: dict(v) for k, v in truth.items()}, seed=seed)
    try:
        r = run_method(plan, fr, dut={f: "dry-run" for f in plan.dut_required},
                       keep_raw=keep_raw, seed=seed)
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    return r


# ------------------------------------------------------------------ truths

def accel_truth(rng: np.random.Generator | None, *, noise: bool = True, **over: float) -> dict:
    """A single-axis pendulous accelerometer (accel_single_axis FMU names)."""
    if rng is None:
        t = {"k1": 0.10197162, "K0": 0.2451, "delta_o": 2.0e-4, "delta_p": -1.5e-4}
    else:
        t = {"k1": 0.102 * (1 + rng.uniform(-0.02, 0.02)), "K0": rng.uniform(-0.5, 0.5),
             "delta_o": rng.uniform(-5e-4, 5e-4), "delta_p": rng.uniform(-5e-4, 5e-4)}
    t["allan_N"] = 4.9e-4 if noise else 0.0
    t.update(over)
    return t


def accel_expected(t: Mapping[str, float], g: float = G_SITE, dT: float = 0.0) -> dict[str, float]:
    """Exact closed forms of the estimator outputs for the accel_single_axis model at T_H + dT
    (IA = x, PA = y, OA = z; the linear term on the real IA of 10-accel §1.3)."""
    k1, K0 = t.get("k1", 1.0), t.get("K0", 0.0)
    do, dp = t.get("delta_o", 0.0), t.get("delta_p", 0.0)
    a = t.get("bias_tempco", 0.0) + (t.get("bias_tempco_below", 0.0) if dT < 0 else t.get("bias_tempco_above", 0.0))
    b = t.get("scale_factor_tempco_rel", 0.0) + (t.get("scale_factor_tempco_rel_below", 0.0) if dT < 0
                                                 else t.get("scale_factor_tempco_rel_above", 0.0))
    u0 = k1 * K0 + a * dT + t.get("bias_tempco_2", 0.0) * dT**2 + t.get("bias_tempco_3", 0.0) * dT**3
    rel = 1 + b * dT + t.get("scale_factor_tempco_rel_2", 0.0) * dT**2 + t.get("scale_factor_tempco_rel_3", 0.0) * dT**3
    k = k1 * rel
    kx, ky, kz = k * math.cos(dp) * math.cos(do), k * math.cos(dp) * math.sin(do), -k * math.sin(dp)
    kip = k * t.get("K_ip", 0.0)
    return {"bias_x": u0, "scale_factor_x": kx, "bias_in_x": u0 / kx,
            "bias_pair_mean_x": u0, "bias_pair_mean_y": u0, "bias_pair_mean_z": u0,
            "cross_coupling_xy": ky, "cross_coupling_xz": kz,
            "misalignment_xz": ky / kx, "misalignment_xy": -kz / kx,
            "vibropendulous_x": kip, "head_zero_error": 0.0, "scale_factor_rot": k * math.cos(dp),
            "fourier_C0": u0, "fourier_C1": kx * g, "fourier_C2": ky * g,
            "fourier_C3": kip * g**2 / 2, "fourier_C4": 0.0}


def thermal_expected(t: Mapping[str, float]) -> dict[str, float]:
    """Outputs of thermal.accel_linear / _piecewise / _cubic for the accel_single_axis truth: values
    at T_H and slopes with respect to T - T_H (scale factor along the real IA: k1 cos dp cos do)."""
    e = accel_expected(t)
    u0, kx = e["bias_x"], e["scale_factor_x"]
    a, b = t.get("bias_tempco", 0.0), t.get("scale_factor_tempco_rel", 0.0)
    out = {"bias_x": u0, "scale_factor_x": kx, "bias_tempco_x": a, "scale_factor_tempco_x": kx * b,
           "scale_factor_tempco_rel_x": b}
    for side in ("below", "above"):
        out[f"bias_tempco_{side}_x"] = a + t.get(f"bias_tempco_{side}", 0.0)
        out[f"scale_factor_tempco_rel_{side}_x"] = b + t.get(f"scale_factor_tempco_rel_{side}", 0.0)
    ca = [u0, a, t.get("bias_tempco_2", 0.0), t.get("bias_tempco_3", 0.0)]
    cb = [1.0, b, t.get("scale_factor_tempco_rel_2", 0.0), t.get("scale_factor_tempco_rel_3", 0.0)]
    for k in range(4):
        out[f"tempco_poly_bias_x_{k}"] = ca[k]
        out[f"tempco_poly_scale_factor_x_{k}"] = kx * cb[k]
    return out


def imu_truth(rng: np.random.Generator | None, *, noise: bool = True, products: bool = False,
              gyro: bool = False) -> dict:
    """imu_triads FMU truth: biases, K (and M), or B_w and S; cross terms ~1e-3 of the diagonal."""
    r = rng if rng is not None else np.random.default_rng(12345)
    t: dict[str, float] = {}
    if gyro:
        for i in range(1, 4):
            t[f"B_w_{i}"] = r.uniform(-3e-3, 3e-3)
            for j in range(1, 4):
                t[f"S_{i}{j}"] = 0.573 * (1 + r.uniform(-0.01, 0.01)) if i == j else r.uniform(-6e-4, 6e-4)
        t["gyro_sigma"] = 2.0e-4 if noise else 0.0
    else:
        for i in range(1, 4):
            t[f"B_a_{i}"] = r.uniform(-1e-2, 1e-2)
            for j in range(1, 4):
                t[f"K_{i}{j}"] = 0.102 * (1 + r.uniform(-0.01, 0.01)) if i == j else r.uniform(-1e-4, 1e-4)
                if products:
                    t[f"M_{i}{j}"] = r.uniform(-2e-5, 2e-5)
        t["accel_sigma"] = 3.0e-4 if noise else 0.0
    return t


_PAIRS = {"xy": 1, "yz": 2, "zx": 3}


def imu_expected(t: Mapping[str, float], gyro: bool = False, products: bool = False) -> dict[str, float]:
    """B, K (S), misalignments and cross products of the imu_triads truth (30-imu §1.2)."""
    B, Kn = ("B_w", "S") if gyro else ("B_a", "K")
    eye = np.eye(3)
    K = np.array([[t.get(f"{Kn}_{i}{j}", eye[i - 1, j - 1]) for j in (1, 2, 3)] for i in (1, 2, 3)])
    out = {}
    for a, i in zip("xyz", range(3)):
        out[f"bias_{a}"] = t.get(f"{B}_{i + 1}", 0.0)
        for b, j in zip("xyz", range(3)):
            out[f"scale_factor_{a}" if i == j else f"cross_coupling_{a}{b}"] = K[i, j]
    # misalignments (30-imu §1.2): the estimator's own table
    from stdlib_procedures.imu_accel import _MIS, _kname
    for mis, ((r, c), sg) in _MIS.items():
        out[mis] = sg * out[_kname(r, c)] / out[_kname(r, r)]
    if products:
        for a, i in zip("xyz", range(1, 4)):
            for p, c in _PAIRS.items():
                out[f"cross_product_{a}_{p}"] = t.get(f"M_{i}{c}", 0.0)
    return out


# ------------------------------------------------------------------ statistics

def z_scores(est, expected: Mapping[str, float], names: Iterable[str] | None = None) -> dict[str, float]:
    names = list(names) if names is not None else [n for n in expected if n in est.parameters]
    out = {}
    for n in names:
        p = est.parameters[n]
        assert p.u > 0 and math.isfinite(p.u), (n, p.u)
        out[n] = abs(p.value - expected[n]) / p.u
    return out


def relative_errors(est, expected: Mapping[str, float], scale: Mapping[str, float] | None = None,
                    names: Iterable[str] | None = None) -> dict[str, float]:
    """|error| / max(|truth|, scale[name]) (scale for parameters whose truth is 0)."""
    names = list(names) if names is not None else [n for n in expected if n in est.parameters]
    scale = scale or {}
    return {n: abs(est.parameters[n].value - expected[n]) / max(abs(expected[n]), scale.get(n, 0.0), 1e-300)
            for n in names}


class Coverage:
    """Pooled |err|/u over Monte-Carlo runs: max, k = 2 coverage, and the 4u allowance.

    Parameters from relative-weight fits carry a finite dof; |err|/u then follows Student's t and
    the k = 2 coverage expected is P(|t_dof| < 2) (92 % at dof 8), not 95.45 %. ``check`` compares
    the observed k = 2 coverage with that expectation (+-3 %) and the coverage at
    k = t_0.975(dof) with 95 +- 3 %; for absolute weights (dof None) both are the k = 2 test.
    """

    def __init__(self, pid: str) -> None:
        self.pid, self.runs, self.dofs, self.p4 = pid, [], [], []
        self.withheld = 0

    def add(self, zs: Mapping[str, float], dof: Mapping[str, float | None] | None = None) -> None:
        dof = dict(dof or {})
        self.runs.append(dict(zs))
        self.dofs.append(dof)
        self.p4.append(min(1.0, sum(2 * (sps.t.sf(4, dof[n]) if dof.get(n) else sps.norm.sf(4))
                                    for n in zs)))

    def _z(self):
        z = np.concatenate([list(r.values()) for r in self.runs])
        d = np.concatenate([[dd.get(n) or np.inf for n in r] for r, dd in zip(self.runs, self.dofs)])
        return z, d.astype(float)

    @property
    def coverage(self) -> float:
        z, _ = self._z()
        return float(np.mean(z < 2.0))

    @property
    def expected_k2(self) -> float:
        _, d = self._z()
        return float(np.mean([1 - 2 * (sps.t.sf(2, x) if np.isfinite(x) else sps.norm.sf(2)) for x in d]))

    @property
    def coverage_t(self) -> float:
        z, d = self._z()
        k = np.where(np.isfinite(d), sps.t.ppf(0.975, np.where(np.isfinite(d), d, 1.0)), 2.0)
        return float(np.mean(z < k))

    @property
    def zmax(self) -> float:
        return max(max(r.values()) for r in self.runs)

    def per_parameter(self) -> dict[str, float]:
        names = self.runs[0].keys()
        return {n: round(float(np.mean([r[n] < 2 for r in self.runs])), 3) for n in names}

    def summary(self) -> str:
        return (f"{self.pid}: runs {len(self.runs)}, k=2 coverage {self.coverage:.4f} "
                f"(expected {self.expected_k2:.4f}), t-coverage {self.coverage_t:.4f}, "
                f"max |err|/u {self.zmax:.2f}, withheld {self.withheld}")

    def check_tails(self, report: str) -> None:
        """At most the expected number (Poisson, 0.1 % tail) of runs with an error >= 4u, and
        few withheld outputs."""
        bad = sum(max(r.values()) >= 4 for r in self.runs)
        allowed = int(sps.poisson.ppf(0.999, sum(self.p4)))
        assert bad <= allowed, f"{report}: {bad} runs with |err| >= 4u (allowed {allowed})"
        assert self.withheld <= 0.05 * len(self.runs) * 3, report

    def verify(self, full: bool) -> None:
        """``check`` for a full set (``make verify``, >= 200 runs), else ``check_small``."""
        self.check() if full else self.check_small()

    def check(self, tol: float = 0.03) -> None:
        report = self.summary()
        print(report)
        log = os.environ.get("INERTEST_COVERAGE_LOG")
        if log:
            with open(log, "a", encoding="utf-8") as fh:
                fh.write(report + "\n")
        self.check_tails(report)
        assert abs(self.coverage - self.expected_k2) <= tol, f"{report}; per parameter {self.per_parameter()}"
        assert abs(self.coverage_t - 0.95) <= tol, f"{report}; per parameter {self.per_parameter()}"

    def chi2_per_run(self) -> np.ndarray:
        """Per run, the mean of q = x**2 over its parameters, x the normal quantile of the same
        two-sided tail as |err|/u (Student's t for a finite dof): E[q] = 1 when u is right."""
        out = []
        for r, dd in zip(self.runs, self.dofs):
            z = np.array(list(r.values()), dtype=float)
            d = np.array([dd.get(n) or np.inf for n in r], dtype=float)
            tail = np.where(np.isfinite(d), sps.t.sf(z, np.where(np.isfinite(d), d, 1.0)), sps.norm.sf(z))
            out.append(float(np.mean(sps.norm.isf(np.maximum(tail, 1e-300)) ** 2)))
        return np.array(out)

    def check_small(self, k: float = 4.0) -> None:
        """The check of a small seeded CI set (20-40 runs; ``check`` needs ~200 for its +-3 %).

        The pooled mean q of the normal-equivalent z**2 must be 1: |ln q| within k relative
        standard errors, taken from the spread of the runs' own means (runs are independent, the
        parameters of one run need not be: misalignments follow the cross couplings). A u stated
        a factor f off gives q = 1/f**2 (sqrt(2) too large: 0.5; too small: 2), a 1u bias in
        every parameter q = 2. The 4u allowance of ``check`` holds as well.
        """
        q = self.chi2_per_run()
        se = float(np.std(q, ddof=1) / q.mean() / math.sqrt(q.size))
        report = f"{self.summary()}, mean q {q.mean():.3f} (relative se {se:.3f})"
        print(report)
        self.check_tails(report)
        assert abs(math.log(q.mean())) <= k * se, f"{report}; per parameter {self.per_parameter()}"


def monte_carlo(pid: str, plan: P.Plan, rig: RigFile, make: Callable[[np.random.Generator], tuple],
                target: str = "cal", runs: int = 200, seed: int = 0,
                names: Iterable[str] | None = None) -> "Coverage":
    """``runs`` dry runs of one checked plan, each with its own seed and random truth.
    ``make(rng) -> (truth {device: {...}}, expected {param: value})``."""
    cov = Coverage(pid)
    rng = np.random.default_rng(seed)
    for i in range(runs):
        truth, expected = make(rng)
        r = dry_run(plan, rig, truth, seed=seed * 10000 + i + 1)
        est = r.estimates[target]
        use = [n for n in (names or expected) if n in est.parameters]
        missing = [n for n in (names or []) if n not in est.parameters]
        if "bias_depends_on_mounting" in est.flags:
            # the gyro bias-consistency test (chi2, p = 0.01 per channel) withholds the common
            # bias of the flagged channels: a designed false-alarm rate, counted below
            cov.withheld += len(missing)
            missing = [n for n in missing if not n.startswith("bias_")]
        assert not missing, (pid, missing, est.flags, est.warnings)
        cov.add(z_scores(est, expected, use), {n: est.parameters[n].dof for n in use})
    return cov


class Kit:
    """The helpers as one object (fixture ``kit``)."""

    LAT_DEG, G_SITE, T_H, DEVICE_OF = LAT_DEG, G_SITE, T_H, DEVICE_OF
    rig_text = staticmethod(rig_text)
    write_rig = staticmethod(write_rig)
    write_truth = staticmethod(write_truth)
    method_text = staticmethod(method_text)
    compile_plan = staticmethod(compile_plan)
    dry_run = staticmethod(dry_run)
    accel_truth = staticmethod(accel_truth)
    accel_expected = staticmethod(accel_expected)
    thermal_expected = staticmethod(thermal_expected)
    monte_carlo = staticmethod(lambda *a, **kw: monte_carlo(*a, **kw))
    imu_truth = staticmethod(imu_truth)
    imu_expected = staticmethod(imu_expected)
    z_scores = staticmethod(z_scores)
    relative_errors = staticmethod(relative_errors)
    Coverage = Coverage


@pytest.fixture(scope="session")
def kit() -> Kit:
    from rigs.fmu.build import build_all

    build_all()
    return Kit()

"""From a record step's samples to one estimator row: channel means, batch-means u, kinematics.

The row holds SI floats: channel means and their standard uncertainty (``<name>_u``), the tags
written in the method, the mean specific force and angular rate in body axes computed from the
*measured* positioner angles and rates, and the mean DUT temperature.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import kinematics as K
from . import plan as P
from .exact_sum import exact_sum
from .rig import SampleBlock

BATCHES = 50  # batch-means rule (conventions §10: m >= 10); 50 keeps u itself precise

Mount = tuple[str, np.ndarray]  # (fixture role, C_b_p)


def reduce_record(plan: P.Plan, step: P.Record, block: SampleBlock, mount: Mount | None,
                  now: float) -> dict[str, Any]:
    """The estimator row of one record step (``now``: the rig clock, for an empty block)."""
    row: dict[str, Any] = dict(step.tags)
    row["t"] = float(block.t[0]) if len(block.t) else now
    row["n"] = int(len(block.t))
    for name, x in block.channels.items():
        x = np.asarray(x, dtype=float)
        row[name] = float(x.mean())
        row[f"{name}_u"] = batch_u(x)
    kin = mean_kinematics(plan, block, mount)
    row.update(kin if kin else step.nominal)
    T = block.context.get("T_dut")
    if T is not None and len(T):
        row["T_dut"] = float(np.mean(T))
    for key, x in block.context.items():  # an acoustic source's control microphone (dB SPL)
        if key.startswith("spl:") and len(x) and "spl_meas" not in row:
            x = np.asarray(x, dtype=float)
            row["spl_meas"] = float(x.mean())
            row["spl_meas_u"] = batch_u(x)
    return row


def mean_kinematics(plan: P.Plan, block: SampleBlock, mount: Mount | None) -> dict[str, float]:
    """Mean f^b and ω^b over the window from the *measured* angles (the regressors are
    what the rig measured, not the commanded pose)."""
    if mount is None:
        return {}
    role, C_b_p = mount
    binding = plan.role(role)
    if binding is not None and binding.radius is not None:
        return _arm_kinematics(plan, binding, block, C_b_p)
    if binding is None or not binding.chain:
        return {}
    axes = [np.array(a) for a in binding.chain]
    angles = [block.context.get(f"angle:{binding.device}:{k}") for k in range(len(axes))]
    rates = [block.context.get(f"rate:{binding.device}:{k}") for k in range(len(axes))]
    if any(a is None for a in angles):
        return {}
    site = plan.site
    lat, g = site.get("latitude") or 0.0, site.get("gravity") or 9.80665
    A = np.column_stack(angles)
    Rt = np.column_stack(rates)
    if np.ptp(A, axis=0).max(initial=0.0) < 1e-12 and np.abs(Rt).max(initial=0.0) < 1e-12:
        A, Rt = A[:1], Rt[:1]
    f, w = K.mean_kinematics(axes, A, Rt, C_b_p, g, lat)
    return {"f_x": f[0], "f_y": f[1], "f_z": f[2],
            "omega_x": w[0], "omega_y": w[1], "omega_z": w[2]}


def _arm_kinematics(plan: P.Plan, binding: P.RoleBinding, block: SampleBlock,
                    C_b_c: np.ndarray) -> dict[str, float]:
    """A DUT on a centrifuge arm: the mean *measured* spin rate (``spin_rate``, rad/s) and f^b,
    ω^b at the nominal radius with the spin axis up."""
    rates = block.context.get(f"rate:{binding.device}:0")
    if rates is None or not len(rates):
        return {}
    w = float(np.mean(rates))
    g = plan.site.get("gravity") or 9.80665
    f, om, _ = K.centrifuge_pose(w, 0.0, float(binding.radius or 0.0), 0.0, C_b_c, g, 0.0)
    return {"spin_rate": w, "spin_rate_sq": float(np.mean(np.square(rates))),
            "f_x": float(f[0]), "f_y": float(f[1]), "f_z": float(f[2]),
            "omega_x": float(om[0]), "omega_y": float(om[1]), "omega_z": float(om[2])}


def batch_u(x: np.ndarray) -> float:
    """Standard uncertainty of the mean by batch means (m = 50, or 10 for short records)."""
    n = len(x)
    nb = BATCHES if n >= 10 * BATCHES else 10
    if n >= 2 * nb:
        m = n // nb
        means = x[: m * nb].reshape(nb, m).mean(axis=1)
        u = float(means.std(ddof=1) / math.sqrt(nb))
    else:
        u = float(x.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    if u == 0.0 and n:
        # a constant record (noise-free model, noise below the ADC step): the estimators need
        # u > 0, so floor u at the floating-point resolution of the samples
        u = float(np.finfo(float).eps * max(float(np.abs(x).max()), 1.0))
    return u


def batch_dof(n: int) -> int | None:
    """Degrees of freedom of :func:`batch_u` for a record of ``n`` samples (batches - 1, or
    n - 1 for a record too short to batch; None when u is only the floating-point floor)."""
    n = int(n)
    nb = BATCHES if n >= 10 * BATCHES else 10
    if n >= 2 * nb:
        return nb - 1
    return n - 1 if n > 1 else None


def batch_samples(n: int) -> int:
    """Samples the batch means of :func:`batch_u` use for a record of ``n`` samples (whole
    batches; all ``n`` for a record too short to batch): u^2 times this estimates the
    per-sample variance of a white record."""
    n = int(n)
    nb = BATCHES if n >= 10 * BATCHES else 10
    return (n // nb) * nb if n >= 2 * nb else n


def crossing_row(ex, step: P.RecordCrossings, events: list, dev) -> dict[str, Any]:
    """The estimator row of a crossing record: its tags, the mark angles and times (lists),
    and the geometry from the *measured* angles of the other axes and the mount: C_b^l with
    the recorded axis at 0 (``C0_ij``), the axis in ENU (``t_e, t_n, t_u``), ``sense``."""
    row: dict[str, Any] = dict(step.tags)
    row["crossing_angle"] = [float(e[1]) for e in events]
    row["crossing_t"] = [float(e[2]) + ex.t_offset for e in events]
    row["n"] = len(events)
    row["t"] = row["crossing_t"][0] if events else ex.now()
    row["step"] = step.step
    row["sense"] = step.nominal.get("sense", 1.0)
    binding = ex.plan.role(step.role)
    if ex.mount is None or binding is None or not binding.chain:
        row.update({k: v for k, v in step.nominal.items() if k.startswith(("C0_", "t_"))})
        return row
    axes = [np.array(a) for a in binding.chain]
    angles = [float(dev.angle(j)) for j in range(len(axes))]
    angles[step.axis] = 0.0
    C0 = K.chain(axes, angles, ex.mount[1])
    A = np.eye(3)
    for j in range(step.axis):
        A = A @ K.rot(axes[j], angles[j])
    t = A @ axes[step.axis]
    row.update({f"C0_{i + 1}{j + 1}": float(C0[i, j]) for i in range(3) for j in range(3)})
    row.update({"t_e": float(t[0]), "t_n": float(t[1]), "t_u": float(t[2])})
    return row


# ------------------------------------------------------------------ long records, in blocks
STREAM_SAMPLES = 1 << 20  # records longer than this are averaged block by block (constant memory)


class StreamReducer:
    """The estimator row of one record step from its samples block by block (``add``), so that
    a record of any length costs the memory of one block.

    ``n`` is the number of samples the window takes (known before it starts). The batch means
    (u by batch means) are exactly those of :func:`batch_u`; the channel and temperature means
    are sums over the blocks (equal to ``np.mean`` of the whole record within a few ulp); the
    mean kinematics are those of the first sample when the positioner stood still, else the
    mean of the per-sample poses.
    """

    def __init__(self, plan: P.Plan, step: P.Record, mount: Mount | None, n: int) -> None:
        self.plan, self.step, self.mount, self.n = plan, step, mount, int(n)
        nb = BATCHES if self.n >= 10 * BATCHES else 10
        self.nb, self.m = nb, (self.n // nb if self.n >= 2 * nb else 0)
        self.seen = 0
        self.t0: float | None = None
        self.sums: dict[str, float] = {}
        self.pending: dict[str, np.ndarray] = {}  # samples of the batch being filled
        self.batch_means: dict[str, list[float]] = {}
        self.scale: dict[str, float] = {}
        self.T_sum, self.T_n = 0.0, 0
        self.kin: dict[str, Any] = {}

    def add(self, block: SampleBlock) -> None:
        k = len(block.t)
        if k == 0:
            return
        if self.t0 is None:
            self.t0 = float(block.t[0])
        for name, x in block.channels.items():
            x = np.asarray(x, dtype=float)
            self.sums[name] = self.sums.get(name, 0.0) + exact_sum(x)
            self.scale[name] = max(self.scale.get(name, 0.0), float(np.abs(x).max()))
            if self.m:
                self._batches(name, x)
        T = block.context.get("T_dut")
        if T is not None and len(T):
            self.T_sum += exact_sum(np.asarray(T, dtype=float))
            self.T_n += len(T)
        self._kinematics(block)
        self.seen += k

    def _batches(self, name: str, x: np.ndarray) -> None:
        means = self.batch_means.setdefault(name, [])
        buf = self.pending.get(name)
        x = x if buf is None or buf.size == 0 else np.concatenate([buf, x])
        full = min(len(x) // self.m, self.nb - len(means))
        if full:
            means.extend(x[: full * self.m].reshape(full, self.m).mean(axis=1).tolist())
        rest = x[full * self.m:]
        self.pending[name] = rest[: max(0, (self.nb - len(means)) * self.m)].copy()

    def _kinematics(self, block: SampleBlock) -> None:
        if self.mount is None:
            return
        role, C_b_p = self.mount
        binding = self.plan.role(role)
        if binding is None or not binding.chain:
            return
        axes = [np.array(a) for a in binding.chain]
        angles = [block.context.get(f"angle:{binding.device}:{k}") for k in range(len(axes))]
        rates = [block.context.get(f"rate:{binding.device}:{k}") for k in range(len(axes))]
        if any(a is None for a in angles):
            self.kin["off"] = True
            return
        A, Rt = np.column_stack(angles), np.column_stack(rates)
        kin = self.kin
        lo, hi = A.min(axis=0), A.max(axis=0)
        kin["lo"] = lo if "lo" not in kin else np.minimum(kin["lo"], lo)
        kin["hi"] = hi if "hi" not in kin else np.maximum(kin["hi"], hi)
        kin["rmax"] = max(kin.get("rmax", 0.0), float(np.abs(Rt).max(initial=0.0)))
        kin.setdefault("first", (A[:1], Rt[:1], axes, C_b_p))
        site = self.plan.site
        lat, g = site.get("latitude") or 0.0, site.get("gravity") or 9.80665
        f, w = K.pose_batch(axes, A, Rt, C_b_p, g, lat)
        kin["f"] = kin.get("f", 0.0) + f.sum(axis=0)
        kin["w"] = kin.get("w", 0.0) + w.sum(axis=0)

    def row(self, now: float) -> dict[str, Any]:
        """The row :func:`reduce_record` gives for the whole record."""
        n = self.seen
        row: dict[str, Any] = dict(self.step.tags)
        row["t"] = self.t0 if self.t0 is not None else now
        row["n"] = int(n)
        for name, s in self.sums.items():
            row[name] = s / n
            means = self.batch_means.get(name, [])
            if self.m and len(means) == self.nb and n == self.n:
                u = float(np.asarray(means).std(ddof=1) / math.sqrt(self.nb))
            else:
                u = 0.0
            if u == 0.0 and n:
                u = float(np.finfo(float).eps * max(self.scale[name], 1.0))
            row[f"{name}_u"] = u
        kin = self._kin_row()
        row.update(kin if kin else self.step.nominal)
        if self.T_n:
            row["T_dut"] = self.T_sum / self.T_n
        return row

    def _kin_row(self) -> dict[str, float]:
        kin = self.kin
        if not kin or kin.get("off") or "first" not in kin:
            return {}
        site = self.plan.site
        lat, g = site.get("latitude") or 0.0, site.get("gravity") or 9.80665
        if np.max(kin["hi"] - kin["lo"], initial=0.0) < 1e-12 and kin["rmax"] < 1e-12:
            A, Rt, axes, C_b_p = kin["first"]
            f, w = K.mean_kinematics(axes, A, Rt, C_b_p, g, lat)
        else:
            f, w = kin["f"] / self.seen, kin["w"] / self.seen
        return {"f_x": f[0], "f_y": f[1], "f_z": f[2],
                "omega_x": w[0], "omega_y": w[1], "omega_z": w[2]}

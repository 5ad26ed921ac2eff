"""E235 under a vibration: the DUT's specific force is the static load plus the vibration peak.

A record that runs while a shaker excites (``during vib.sine ...``, a parallel branch, or an
excitation left on) sees, on each body axis i, the static specific force f_i(t) of its pose (a
rotating table or a spinning centrifuge arm: sampled over the window) plus the vibration along
the shaker axis d (level frame, as the FMU rig drives it): |f_i(t)| + a_pk |d^b_i(t)|. The peak
a_pk is the sine or sweep amplitude, 3 x rms for a random profile (the drive clipping of
``envelope_vib``), the shock peak. The largest value over the window and the axes is compared
with the DUT's ``input_range``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import catalogue
from .. import kinematics as K
from .. import plan as P
from ..errors import ConfigError
from ..psd_profile import PSD_PREFIX, parse_psd, random_rms
from ..units import display

VIB_KINDS = ("sine", "sweep", "random", "shock")
VIB_DEVICES = ("shaker", "vibro_centrifuge", "shock_machine")
CLIP_SIGMA = 3.0  # random peak = 3 x rms (as envelope_vib)
N_SAMPLES = 64  # poses per window when the carrier turns


@dataclass
class Vibration:
    """One excitation on: its role, line, peak acceleration and level-frame axis, [t0, t1)."""

    role: str
    line: int
    kind: str
    peak: float
    axis_l: np.ndarray
    t0: float
    t1: float


def _axis_l(dev) -> np.ndarray:
    a = np.array(dev.axis if dev.axis is not None else
                 ((1.0, 0.0, 0.0) if dev.spindle == "horizontal" else (0.0, 0.0, 1.0)), float)
    return a / np.linalg.norm(a)


def _peak(step: P.Excite, dev) -> float | None:
    p = step.params
    if step.kind == "shock":
        v = p.get("peak")
        return float(v) if isinstance(v, float) else None
    a = p.get("amplitude")
    q = p.get("qualifier")
    if step.kind == "random":
        text = dev.parameters.get(PSD_PREFIX + str(p.get("profile", "")))
        if not isinstance(text, str):
            return None  # the profile lives in a controller: nothing to add here
        try:
            pts = parse_psd(text, "profile")
        except ConfigError:
            return None  # E246 says so
        return CLIP_SIGMA * random_rms(a if isinstance(a, float) else None, q, pts)
    if not isinstance(a, float):
        return None
    return a * math.sqrt(2) if q == "rms" else a / 2 if q == "pkpk" else a


class LoadTracker:
    """The excitations on at each moment of the planned time line (fed step by step)."""

    def __init__(self) -> None:
        self.on: dict[str, Vibration] = {}
        self.pending: list = []  # (EnvelopeCheck, t0, t1) of unreported records in a parallel

    def recheck(self, role: str, in_parallel: bool) -> None:
        """An excitation of ``role`` began in a parallel branch: the records of the earlier
        branches it overlaps are checked again."""
        if not in_parallel:
            self.pending.clear()
            return
        v = self.on.get(role)
        if v is None:
            return
        keep = []
        for c, t0, t1 in self.pending:
            if v.t0 < t1 and v.t1 > t0:
                c.reported = check_record(c, self.during(t0, t1), c.poses())
            if not c.reported:
                keep.append((c, t0, t1))
        self.pending = keep

    def excite(self, step: P.Excite, dev, t: float, in_parallel: bool = False) -> None:
        old = self.on.pop(step.role, None)
        if not in_parallel:  # the time line only moves on: what ended is past
            for k in [k for k, v in self.on.items() if "@" in k and v.t1 <= t]:
                del self.on[k]
        if old is not None and old.t1 > t and in_parallel:
            # a new command replaces the old one from now on; another branch of the block
            # (placed from the block's start) may still record during the old one
            self.on[f"{step.role}@{old.t0!r}"] = Vibration(**{**old.__dict__, "t1": t})
        if step.kind not in VIB_KINDS or dev is None or dev.kind not in VIB_DEVICES:
            return
        peak = _peak(step, dev)
        if not peak:
            return
        t1 = t + step.hold if step.hold else math.inf
        if step.kind == "shock":
            t1 = t + 3.0 * float(step.params.get("duration") or 0.0) + 0.01
        self.on[step.role] = Vibration(step.role, step.where.line, step.kind, peak, _axis_l(dev),
                                       t, t1)

    def during(self, t0: float, t1: float) -> list[Vibration]:
        """Excitations overlapping the window [t0, t1]."""
        return [v for v in self.on.values() if v.t0 < t1 and v.t1 > t0]


def record_poses(elab, seconds: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Static specific force f^b (n, 3) and C_b^l (n, 3, 3) of the mounted DUT over a record
    window of ``seconds`` from the commanded state (a turning carrier: sampled over the window
    or one revolution, whichever is shorter)."""
    if not elab.mounts:
        return None
    role, C_b_p = next(iter(elab.mounts.values()))
    b = elab.bindings.get(role)
    if b is None:
        return None
    angles, rates = elab.timing.state(role)
    g = elab.rig.site.gravity
    if catalogue.family(b.device.kind) == "centrifuge":
        radius = b.device.envelope.get("radius") or 0.0
        rate = rates[0]
        thetas = np.linspace(0.0, 2 * math.pi, N_SAMPLES, endpoint=False) if rate else [0.0]
        fs, Cs = [], []
        for th in thetas:
            f, _w, C = K.centrifuge_pose(rate, 0.0, radius, th, C_b_p, g, 0.0,
                                         stage_angle=angles[0])
            fs.append(f)
            Cs.append(C)
        return np.array(fs), np.array(Cs)
    axes = K.default_chain(b.device.axes, b.device.axis_vector())
    if len(axes) != len(angles):
        return None
    turning = [abs(r) for r in rates if r]
    n = N_SAMPLES if turning else 1
    span = min(seconds, 2 * math.pi / max(turning)) if turning else 0.0
    ts = span * np.arange(n) / n
    Cs = np.array([K.chain(axes, list(np.asarray(angles) + t * np.asarray(rates)), C_b_p)
                   for t in ts])
    return g * Cs[:, 2, :], Cs


def check_record(c, vibs: list[Vibration], poses) -> bool:
    """E235 for one record with the vibrations ``vibs`` on (``c`` an ``EnvelopeCheck``; the
    caller skips records whose static load alone was reported, and over-range steps)."""
    lim = c.env.get("input_range")
    if not vibs or poses is None or not lim or lim <= 0:
        return False
    f, Cs = poses
    add = np.zeros(f.shape)
    for v in vibs:
        add += v.peak * np.abs(np.einsum("nji,j->ni", Cs, v.axis_l))  # |C^T d| per axis
    static = float(np.max(np.abs(f)))
    total = float(np.max(np.abs(f) + add))
    if total > lim * (1 + 1e-9):
        what = ", ".join(f"{v.kind} of role '{v.role}' (line {v.line}, peak "
                         f"{display(v.peak, 'acceleration')})" for v in vibs)
        c.sink.error("E235", f"the DUT's specific force with the vibration "
                             f"{display(total, 'acceleration')} (static "
                             f"{display(static, 'acceleration')} plus the {what}) exceeds the "
                             f"input range {display(lim, 'acceleration')} of role '{c.role}' "
                             f"(device '{c.device_id}' in {c.where('input_range')})", c.whole)
        return True
    return False


__all__ = ["LoadTracker", "Vibration", "check_record", "record_poses"]

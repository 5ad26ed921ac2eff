"""Estimator speed at every size: imu.general_lsq vs imucal on the same Ferraris data, and the
8-position estimate from 10^3 to 10^6 readings (time, CPU, working memory).

Ferraris (6 static positions + 3 full turns, 100 Hz raw samples, the same arrays for both):
imucal's ``FerrarisCalibration.compute`` against region means -> rows -> ``imu.general_lsq``
(accel triad, then gyro triad with bias, g-sensitivity and rate blocks), medians of --runs
runs; errors of both against the truth. Goal: inertest's time <= imucal's, errors <= imucal's.
Scaling: ``imu.accel_triad_8pos`` on the 8 positions repeated to N readings; goal 10^6 readings
in < 10 s and < 1 GB working memory (peak traced allocation above the rows), linear in N.

    .venv/bin/python bench/estimators.py [--runs 200] [--sizes 1e3,3e3,1e5,1e6]
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from inertest_dsl.estimates import estimator  # noqa: E402

G = 9.80665
FS = 100.0


def _median(fn, runs: int) -> tuple[float, object]:
    out = fn()
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def _medians_interleaved(fns, runs: int) -> list[tuple[float, float, object]]:
    """Median wall and CPU time of each of ``fns``, run in turn (the machine's load hits all
    alike; CPU time is the figure a loaded shared machine distorts least)."""
    outs = [fn() for fn in fns]
    wall: list[list[float]] = [[] for _ in fns]
    cpu: list[list[float]] = [[] for _ in fns]
    for _ in range(runs):
        for k, fn in enumerate(fns):
            t, c = time.perf_counter(), time.thread_time()
            outs[k] = fn()
            cpu[k].append(time.thread_time() - c)
            wall[k].append(time.perf_counter() - t)
    return [(statistics.median(w), statistics.median(c), o) for w, c, o in zip(wall, cpu, outs)]


# --------------------------------------------------------------------------- Ferraris data

def _rot(axis: int, th: np.ndarray) -> np.ndarray:
    """Body-to-level rotations about body ``axis`` by angles ``th`` (k x 3 x 3)."""
    c, s = np.cos(th), np.sin(th)
    R = np.zeros((th.size, 3, 3))
    i, j = [a for a in range(3) if a != axis]
    R[:, axis, axis] = 1
    R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
    return R


def ferraris_data(seed: int = 0, static_s: float = 5.0, turn_s: float = 4.0):
    """Truth and raw samples: positions +x/-x/+y/-y/+z/-z up, then one -360 deg turn about x,
    y, z (starting +z up for x and y, +x up for z)."""
    rng = np.random.default_rng(seed)
    Ka = np.diag([1.02, 0.98, 1.01]) + rng.uniform(-0.01, 0.01, (3, 3))
    ba = rng.uniform(-0.2, 0.2, 3)
    Kg = np.diag([0.99, 1.03, 1.0]) + rng.uniform(-0.01, 0.01, (3, 3))
    bg = rng.uniform(-0.02, 0.02, 3)
    Kga = rng.uniform(-1e-3, 1e-3, (3, 3))
    na, ng = 2e-3, 1e-3
    regions = {}
    ns = int(static_s * FS)
    for k, ax in enumerate("xyz"):
        for sg, tag in ((1, "p"), (-1, "a")):
            f = np.zeros((ns, 3))
            f[:, k] = sg * G
            regions[f"acc_{ax}_{tag}"] = ba + f @ Ka.T + rng.normal(0, na, (ns, 3))
            regions[f"gyr_{ax}_{tag}"] = bg + f @ Kga.T + rng.normal(0, ng, (ns, 3))
    nt = int(turn_s * FS)
    rate = -2 * np.pi / turn_s
    kin = {}
    for k, ax in enumerate("xyz"):
        th = rate * (np.arange(nt) + 0.5) / FS
        up0 = np.array([0, 0, G]) if ax != "z" else np.array([G, 0, 0])
        f = np.einsum("kji,j->ki", _rot(k, th), up0)     # f^b = C^T f^l, level "up" fixed
        w = np.zeros((nt, 3))
        w[:, k] = rate
        regions[f"acc_{ax}_rot"] = ba + f @ Ka.T + rng.normal(0, na, (nt, 3))
        regions[f"gyr_{ax}_rot"] = bg + w @ Kg.T + f @ Kga.T + rng.normal(0, ng, (nt, 3))
        kin[ax] = (f.mean(axis=0), w.mean(axis=0))
    return {"Ka": Ka, "ba": ba, "Kg": Kg, "bg": bg, "Kga": Kga}, regions, kin


def ferraris_rows(regions, kin):
    """Region means -> the rows of the accel triad (6 positions) and of the gyro triad (those
    6 at rest, then the 3 turns)."""
    acc, gyr = [], []
    for k, ax in enumerate("xyz"):
        for sg, tag in ((1, "p"), (-1, "a")):
            f = np.zeros(3)
            f[k] = sg * G
            a = regions[f"acc_{ax}_{tag}"].mean(axis=0)
            g = regions[f"gyr_{ax}_{tag}"].mean(axis=0)
            nom = {"f_x": f[0], "f_y": f[1], "f_z": f[2]}
            acc.append({**nom, "accel_x": a[0], "accel_y": a[1], "accel_z": a[2]})
            gyr.append({**nom, "omega_x": 0.0, "omega_y": 0.0, "omega_z": 0.0,
                        "gyro_x": g[0], "gyro_y": g[1], "gyro_z": g[2]})
    for ax in "xyz":
        f, w = kin[ax]
        g = regions[f"gyr_{ax}_rot"].mean(axis=0)
        gyr.append({"f_x": f[0], "f_y": f[1], "f_z": f[2], "omega_x": w[0], "omega_y": w[1],
                    "omega_z": w[2], "gyro_x": g[0], "gyro_y": g[1], "gyro_z": g[2]})
    return acc, gyr


def _lsq_accel(acc):
    return estimator("imu.general_lsq").func(acc, gravity=G)


def _lsq_gyro(gyr):
    return estimator("imu.general_lsq").func(gyr, triad="gyro", blocks=("bias", "linear", "rate"),
                                             gravity=G)


def inertest_ferraris(regions, kin):
    """Region means -> rows -> imu.general_lsq (accel, then gyro)."""
    acc, gyr = ferraris_rows(regions, kin)
    return _lsq_accel(acc), _lsq_gyro(gyr)


def _mat(e, fmt):
    return np.array([[e[fmt(j, m)].value for m in "xyz"] for j in "xyz"])


def ferraris(runs: int) -> bool:
    from imucal import FerrarisCalibration, FerrarisSignalRegions

    truth, regions, kin = ferraris_data()
    sr = FerrarisSignalRegions(**regions)
    cal = FerrarisCalibration(grav=G, expected_angle=-2 * np.pi)
    (ti, pi, ci), (tm, pm, (ea, eg)) = _medians_interleaved(
        [lambda: cal.compute(sr, FS, "a.u.", "a.u."), lambda: inertest_ferraris(regions, kin)], runs)
    kn = lambda j, m: f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"  # noqa: E731
    err = {"imucal": {"K_a": ci.K_a @ ci.R_a, "b_a": ci.b_a, "K_g": ci.K_g @ ci.R_g,
                      "b_g": ci.b_g, "K_ga": ci.K_ga},
           "inertest": {"K_a": _mat(ea, kn), "b_a": np.array([ea[f"bias_{j}"].value for j in "xyz"]),
                        "K_g": _mat(eg, kn), "b_g": np.array([eg[f"bias_{j}"].value for j in "xyz"]),
                        "K_ga": _mat(eg, lambda j, m: f"g_sens_matrix_{j}{m}")}}
    tr = {"K_a": truth["Ka"], "b_a": truth["ba"], "K_g": truth["Kg"], "b_g": truth["bg"],
          "K_ga": truth["Kga"]}
    print("Ferraris calibration (6 positions + 3 turns, 100 Hz, the same raw samples)")
    print(f"  {'median of ' + str(runs) + ', interleaved':36s} {'wall ms':>8s} {'CPU ms':>8s}")
    print(f"  {'imucal FerrarisCalibration.compute':36s} {ti * 1e3:8.3f} {pi * 1e3:8.3f}")
    print(f"  {'inertest imu.general_lsq x2':36s} {tm * 1e3:8.3f} {pm * 1e3:8.3f}   ratio wall "
          f"{tm / ti:.2f}, CPU {pm / pi:.2f} (goal <= 1)")
    acc, gyr = ferraris_rows(regions, kin)
    (tr_, pr_, _), (ta_, pa_, _), (tg_, pg_, _) = _medians_interleaved(
        [lambda: ferraris_rows(regions, kin), lambda: _lsq_accel(acc), lambda: _lsq_gyro(gyr)],
        runs)
    for what, w, c in (("of which region means -> rows", tr_, pr_),
                       ("         accel triad lsq", ta_, pa_), ("         gyro triad lsq", tg_, pg_)):
        print(f"  {what:36s} {w * 1e3:8.3f} {c * 1e3:8.3f}   ({c / pi:.2f}x imucal's CPU)")
    ok = tm <= ti
    print(f"  {'max |error| vs truth':22s} {'imucal':>10s} {'inertest':>10s}")
    for k in tr:
        a, b = (float(np.max(np.abs(err[s][k] - tr[k]))) for s in ("imucal", "inertest"))
        ok &= b <= a * 1.05
        print(f"  {k:22s} {a:10.2e} {b:10.2e}")
    return ok


# --------------------------------------------------------------------------- scaling

_POS8 = [("A", 0), ("A", 90), ("A", 180), ("A", 270), ("B", 0), ("B", 90), ("B", 180), ("B", 270)]


def rows_8pos(n: int, seed: int = 1) -> list[dict]:
    from stdlib_procedures._rows import up_north

    rng = np.random.default_rng(seed)
    B = rng.uniform(-0.05, 0.05, 3)
    K = np.diag([0.1, 0.12, 0.09]) + rng.uniform(-1e-4, 1e-4, (3, 3))
    att = [(m, np.radians(a), G * up_north(m, np.radians(a), "")[0]) for m, a in _POS8]
    u = 1e-6
    Y = rng.normal(0, u, (n, 3))
    rows = []
    for i in range(n):
        m, a, f = att[i % 8]
        y = B + K @ f + Y[i]
        rows.append({"mounting": m, "angle": a, "accel_x": y[0], "accel_y": y[1], "accel_z": y[2],
                     "accel_x_u": u, "accel_y_u": u, "accel_z_u": u})
    return rows


def scaling(sizes) -> bool:
    fn = estimator("imu.accel_triad_8pos").func
    fn(rows_8pos(16), gravity=G)
    print("imu.accel_triad_8pos, 8 positions repeated to N readings (absolute weights)")
    print(f"  {'N':>9} {'wall s':>8} {'CPU s':>8} {'us/row':>7} {'work MB':>8} {'rows MB':>8}")
    ok, per = True, []
    for n in sizes:
        rows = rows_8pos(n)
        gc.collect()
        t, c = time.perf_counter(), time.process_time()
        fn(rows, gravity=G)
        t, c = time.perf_counter() - t, time.process_time() - c
        tracemalloc.start()
        base = tracemalloc.get_traced_memory()[0]
        fn(rows, gravity=G)
        work = (tracemalloc.get_traced_memory()[1] - base) / 2**20
        tracemalloc.stop()
        rows_mb = _rows_mb(rows)
        per.append(c / n)
        print(f"  {n:>9} {t:>8.3f} {c:>8.3f} {c / n * 1e6:>7.2f} {work:>8.0f} {rows_mb:>8.0f}")
        if n >= 10**6:
            ok &= c < 10 and work < 1024
        del rows
    if len(per) > 1:
        print(f"  CPU per row, largest / smallest N: {per[-1] / per[0]:.2f} (linear: ~1 or less)")
    return ok


def _rows_mb(rows) -> float:
    r = rows[0]
    one = sys.getsizeof(r) + sum(sys.getsizeof(v) for v in r.values() if not isinstance(v, str))
    return (one + 8) * len(rows) / 2**20


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--sizes", default="1e3,3e3,1e5,1e6")
    args = ap.parse_args()
    try:
        import imucal  # noqa: F401
    except ImportError:
        print("bench/estimators.py needs imucal (pip install -e '.[bench]')", file=sys.stderr)
        return 2
    ok = ferraris(args.runs)
    print()
    ok &= scaling([int(float(s)) for s in args.sizes.split(",")])
    print("goals met" if ok else "goal missed (see above)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

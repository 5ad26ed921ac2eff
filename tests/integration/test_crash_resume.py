"""Crash and resume: dry runs killed with SIGKILL at random points (mid-soak and mid-record
among them) leave a folder inertest reads, and ``inertest resume`` completes each with estimates
that agree with an uninterrupted run within 2u.

The kill set forks a child that runs ``inertest run`` (``cli.main``) with everything imported,
so a kill costs the run's own time, not an interpreter start; one more test does the same with
real ``inertest`` subprocesses. ``INERTEST_CRASH_KILLS`` raises the number of kills and
``INERTEST_CRASH_METHOD`` picks another method (``make verify`` runs larger sets).
"""

from __future__ import annotations

import math
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from inertest_dsl.check import check_file
from inertest_dsl.cli import main
from inertest_dsl.documents import RunStart, StepDone
from inertest_dsl.journal import JOURNAL, read_journal
from inertest_dsl.records import read_run

REPO = Path(__file__).resolve().parents[2]
AK10 = REPO / "examples/methods/ak10_acceptance.itm"  # 3 soaks, 6 records of 60 s
METHOD = REPO / os.environ.get("INERTEST_CRASH_METHOD", str(AK10))
RIG = REPO / "examples/rigs/virtual.toml"
KILLS = int(os.environ.get("INERTEST_CRASH_KILLS", "20"))


def _run_args(out: Path, rig: Path = RIG) -> list[str]:
    return ["run", str(METHOD), "--rig", str(rig), "--dut", "serial=K-1", "--quiet",
            "--out", str(out), "--seed", "5"]


def _child(argv: list[str]) -> int:
    pid = os.fork()
    if pid == 0:  # the child: an `inertest run` (or resume), killed by the parent
        code = 3
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            code = main(argv)
        finally:
            os._exit(code)
    return pid


def _folder(out: Path) -> Path | None:
    runs = [p for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")] \
        if out.exists() else []
    return runs[0] if runs else None


def _kill_when(pid: int, ready, delay: float) -> None:
    """SIGKILL ``pid`` ``delay`` s after ``ready()`` first holds."""
    t_end = time.monotonic() + 60
    while not ready() and time.monotonic() < t_end:
        if os.waitpid(pid, os.WNOHANG)[0]:
            pytest.fail("the run ended before it could be killed")
        time.sleep(0.0005)
    time.sleep(delay)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)


def _kill_at(out: Path, delay: float, rig: Path = RIG) -> Path | None:
    """Start a run, SIGKILL it ``delay`` s after its folder appeared; the folder (or None)."""
    pid = _child(_run_args(out, rig))
    _kill_when(pid, lambda: _folder(out) is not None, delay)
    return _folder(out)


def _in_progress(folder: Path, plan) -> str:
    """What the killed run was doing: the op of the first step without a StepDone."""
    j = read_journal(folder)
    if j.stop is not None:
        return "finished"
    done = {d.n for d in j.of(StepDone) if not d.op.startswith("restore:")}
    steps = list(plan.commands())
    k = 0
    while k + 1 in done:
        k += 1
    return steps[k].op if k < len(steps) else "teardown"


def _z_scores(ref, got) -> dict[str, float]:
    """(got - ref) / u of the difference, per parameter of every estimate of the reference."""
    z = {}
    assert len(got.results.estimates) == len(ref.results.estimates)
    for a in ref.results.estimates:
        b = got.estimate(a.target, a.index)
        assert b is not None, f"{a.target}[{a.index}] missing after resume"
        for pa in a.parameters:
            pb = next(p for p in b.parameters if p.name == pa.name)
            z[f"{a.target}[{a.index_in_method_unit}].{pa.name}"] = \
                (pb.value - pa.value) / math.hypot(pa.u, pb.u)
    return z


def _same_before_kill(ref, killed) -> None:
    """Estimates the killed run had finished: the seeded dry run is deterministic up to the
    kill, and the resume keeps them, so they equal the reference's to the last digit."""
    for b in killed.results.estimates:
        a = ref.estimate(b.target, b.index)
        assert [p.value for p in a.parameters] == [p.value for p in b.parameters]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    t0 = time.monotonic()
    assert main(_run_args(out)) == 0
    wall = time.monotonic() - t0
    run = read_run(_folder(out))
    assert run.status == "completed" and run.final
    return run, wall


def test_kills_at_random_points_then_resume(reference, tmp_path, capsys):
    ref, _ = reference
    plan = check_file(METHOD, RIG).plan
    j = read_journal(ref.folder)
    steps = {d.n: d for d in j.of(StepDone)}
    ops = {s.n: s.op for s in steps.values()}
    first_wall = min(s.wall_start for s in steps.values())
    windows = {op: [(s.wall_start - first_wall, s.wall_stop - first_wall)
                    for s in steps.values() if ops[s.n] == op] for op in ("soak", "record")}
    span = max(s.wall_stop for s in steps.values()) - first_wall
    rng = random.Random(7)
    delays = []
    for op in ("soak", "record"):  # three aimed at each kind of long step the method has
        for a, b in rng.sample(windows[op], min(3, len(windows[op]))):
            delays.append(rng.uniform(a, b))
    delays += [rng.uniform(0, span) for _ in range(KILLS - len(delays))]
    seen: dict[str, int] = {}
    failures: list[str] = []
    zs: list[float] = []
    i = -1
    while delays and i < 3 * KILLS:
        i += 1
        delay = delays.pop(0)
        out = tmp_path / f"k{i:02d}"
        folder = _kill_at(out, delay)
        assert folder is not None
        doing = _in_progress(folder, plan)
        seen[doing] = seen.get(doing, 0) + 1
        killed = read_run(folder)  # every kill leaves a folder inertest reads
        assert killed.run_id == folder.name
        if doing == "finished":  # this run was faster than the reference: aim inside its span
            fast = [d for d in read_journal(folder).of(StepDone)]
            span = min(span, max(d.wall_stop for d in fast) - min(d.wall_start for d in fast))
            delays.append(rng.uniform(0, 0.8 * span))
            continue
        assert killed.status == "interrupted" and not killed.final
        assert main(["resume", str(folder), "--no-build"]) == 0, capsys.readouterr().err
        done = read_run(folder)
        assert done.final and done.status == "completed"
        assert done.record.interruptions and done.record.interruptions[0]["resumed_utc"]
        assert done.record.interruptions[0]["after_step"] == killed.done_steps
        for b in killed.results.estimates:  # kept through the resume as they were
            assert done.estimate(b.target, b.index) == b
        _same_before_kill(ref, killed)
        z = _z_scores(ref, done)
        kept = {f"{b.target}[{b.index_in_method_unit}]" for b in killed.results.estimates}
        zs.extend(v for k, v in z.items() if k.split(".")[0] not in kept)  # measured anew
        big = {k: round(v, 2) for k, v in z.items() if abs(v) > 4}
        if big:
            failures.append(f"kill {i} during {doing} (after step {killed.done_steps}): {big}")
        capsys.readouterr()
    print("kills by step in progress:", dict(sorted(seen.items())))
    # the part after a kill is measured again with fresh noise: those estimates are independent
    # measurements of the same quantities, so |z| <= 2 (2u of the difference) holds for about
    # 95 % of them by chance alone (and the parameters of one estimate are correlated); a resume
    # that lost or repeated readings, used a wrong row or skipped a soak pushes them far out
    outside = sum(abs(v) > 2 for v in zs)
    print(f"{len(zs)} parameter comparisons, {outside} beyond 2u, max |z| "
          f"{max(map(abs, zs)):.2f}")
    assert not failures, "\n".join(failures)
    assert outside <= max(3, 0.15 * len(zs)), f"{outside} of {len(zs)} beyond 2u"
    assert all(seen.get(op, 0) >= 1 for op in ("soak", "record") if windows[op]), seen
    assert sum(v for k, v in seen.items() if k != "finished") >= KILLS, seen


def test_a_finished_run_has_nothing_to_resume(reference, capsys):
    ref, _ = reference
    assert main(["resume", str(ref.folder)]) == 0
    assert "nothing to resume" in capsys.readouterr().out


def test_resume_refuses_a_changed_method(reference, tmp_path, capsys):
    ref, _ = reference
    out = tmp_path / "k"
    folder = _kill_at(out, 0.05)
    changed = tmp_path / "m.itm"
    text = METHOD.read_text()
    changed.write_text(text.replace("version ", "version 9", 1))  # any edit changes the hash
    rc = main(["resume", str(folder), "--method", str(changed)])
    err = capsys.readouterr().err
    assert rc == 1 and "changed since the run started" in err and str(changed) in err
    rc = main(["resume", str(folder), "--dut", "serial=OTHER"])
    assert rc == 1 and "DUT serial is 'OTHER', the run was on 'K-1'" in capsys.readouterr().err


def test_inertest_subprocess_killed_and_resumed(reference, tmp_path):
    """The same with the real command line: `inertest run` killed, `inertest resume` ends it."""
    ref, wall = reference
    exe = [sys.executable, "-m", "inertest_dsl.cli"]
    out = tmp_path / "runs"
    proc = subprocess.Popen(exe + _run_args(out), cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and proc.poll() is None:
        f = _folder(out)
        if f is not None and len(read_journal(f).docs) >= 12:
            break
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    folder = _folder(out)
    killed = read_run(folder)
    assert killed.status == "interrupted", killed.status
    r = subprocess.run(exe + ["resume", str(folder)], cwd=REPO, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"run record: {folder}" in r.stdout and "continuing with step" in r.stdout
    done = read_run(folder)
    assert done.status == "completed"
    _same_before_kill(ref, killed)
    assert all(abs(z) <= 4 for z in _z_scores(ref, done).values())
    assert (folder / JOURNAL).is_file() and done.record.raw_data is not None


def test_a_resume_killed_too_is_resumed_again(reference, tmp_path, capsys):
    ref, _ = reference
    out = tmp_path / "k"

    def done_after(k: int, op: str):  # the journal shows a `op` step done after RunStart k
        def ready() -> bool:
            f = _folder(out)
            docs = read_journal(f).docs if f is not None and (f / JOURNAL).exists() else []
            starts = [i for i, d in enumerate(docs) if isinstance(d, RunStart)]
            return len(starts) >= k and any(isinstance(d, StepDone) and d.op == op
                                            for d in docs[starts[k - 1]:])
        return ready

    pid = _child(_run_args(out))
    _kill_when(pid, done_after(1, "soak"), 0.0)  # a setpoint reached: the resume must re-soak
    folder = _folder(out)
    first = read_run(folder)
    pid = _child(["resume", str(folder), "--no-build"])
    _kill_when(pid, done_after(2, "record"), 0.0)
    second = read_run(folder)
    assert second.status == "interrupted" and second.done_steps >= first.done_steps
    assert main(["resume", str(folder), "--no-build"]) == 0, capsys.readouterr().err
    done = read_run(folder)
    assert done.status == "completed" and done.final
    cuts = done.record.interruptions
    assert [c["after_step"] for c in cuts] == [first.done_steps, second.done_steps]
    assert all(c["resumed_utc"] and c["how"].startswith("killed") for c in cuts)
    assert [c["resumed_from_step"] for c in cuts] == [first.done_steps + 1,
                                                     second.done_steps + 1]
    restores = [s for s in done.record.steps if s["op"].startswith("restore:")]
    assert {s["op"] for s in restores} >= {"restore:mount", "restore:temperature",
                                           "restore:soak", "restore:move"}
    _same_before_kill(ref, first)
    assert all(abs(z) <= 4 for z in _z_scores(ref, done).values())


def test_resume_refuses_another_truth(tmp_path, repo_root, capsys):
    import re

    rig = tmp_path / "ak10-only.toml"  # --truth applies to every DUT model: one DUT here
    text = RIG.read_text()
    text = re.sub(r"\[devices\.imu1\].*?(?=\[devices\.(?!imu1)|\[roles\])", "", text,
                  flags=re.S)
    text = text.replace('imu = "imu1"\n', "").replace("../../rigs", str(repo_root / "rigs"))
    rig.write_text(text)
    nominal = (repo_root / "rigs/truth/ak10_nominal.toml").read_text()
    folder = _kill_at(tmp_path / "k", 0.05, rig)
    other = tmp_path / "other.toml"
    other.write_text(nominal.replace("k1 = 0.10197162", "k1 = 0.1021"))
    rc = main(["resume", str(folder), "--no-build", "--truth", str(other)])
    err = capsys.readouterr().err
    assert rc == 1 and "truth differs from the run's" in err, err


def _journal_cut(ref_folder: Path, dest: Path, keep) -> Path:
    """A copy of the finished reference run as a kill would have left it: the journal up to the
    last line ``keep(doc)`` accepts, no final files (they are written after the RunStop)."""
    import json
    import shutil

    folder = dest / ref_folder.name
    shutil.copytree(ref_folder, folder)
    for name in ("record.json", "results.json", "raw.h5"):
        (folder / name).unlink(missing_ok=True)
    lines = (folder / JOURNAL).read_text(encoding="utf-8").splitlines(keepends=True)
    docs = read_journal(folder).docs
    last = max(i for i, d in enumerate(docs) if keep(d))
    assert len(lines) == len(docs)
    (folder / JOURNAL).write_text("".join(lines[:last + 1]) + lines[last + 1][:40],  # torn
                                  encoding="utf-8")
    return folder


def test_a_run_killed_inside_its_teardown_is_resumed(reference, tmp_path, capsys):
    """Cut after the first teardown step: the sequence was complete, so the resume replays it
    (no rig command, the same rows), runs the whole teardown again and then the safe state,
    and gives the reference's estimates and verdicts exactly; the record says where it was cut."""
    from inertest_dsl.record_build import sequence_steps

    ref, _ = reference
    plan = check_file(METHOD, RIG).plan
    n_seq, total = sequence_steps(plan), len(list(plan.commands()))
    assert total > n_seq + 1, "the method needs two teardown steps for this test"
    folder = _journal_cut(ref.folder, tmp_path,
                          lambda d: isinstance(d, StepDone) and d.n == n_seq + 1)
    killed = read_run(folder)
    assert killed.status == "interrupted" and killed.done_steps == n_seq + 1
    assert "in the teardown" in killed.record.fault
    assert main(["resume", str(folder), "--no-build"]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "the sequence was complete" in out and f"(step {n_seq + 1})" in out, out
    done = read_run(folder)
    assert done.final and done.status == "completed" and done.done_steps == total
    (cut,) = done.record.interruptions
    assert cut["after_step"] == killed.done_steps == n_seq + 1 and cut["during"] == "teardown"
    assert cut["resumed_from_step"] == n_seq + 1
    resumed = [s for s in done.record.steps if s["n"] > n_seq]
    assert not any(s["op"].startswith("restore:") for s in done.record.steps)
    assert {s["section"] for s in resumed} == {"teardown"}
    assert all(abs(z) < 1e-6 for z in _z_scores(ref, done).values())
    assert [(c.text, c.outcome) for c in done.results.criteria] == \
        [(c.text, c.outcome) for c in ref.results.criteria]
    assert done.results.outcome == ref.results.outcome


def test_a_run_killed_at_its_first_step_is_resumed(reference, tmp_path, capsys):
    """Cut right after the RunStart (killed inside step 1): the resume runs everything."""
    ref, _ = reference
    folder = _journal_cut(ref.folder, tmp_path, lambda d: isinstance(d, RunStart))
    killed = read_run(folder)
    assert killed.status == "interrupted" and killed.done_steps == 0
    assert main(["resume", str(folder), "--no-build"]) == 0, capsys.readouterr().err
    assert "nothing was done yet; starting from step 1" in capsys.readouterr().out
    done = read_run(folder)
    assert done.final and done.status == "completed" and done.done_steps == ref.done_steps
    (cut,) = done.record.interruptions
    assert cut["after_step"] == 0 and cut["resumed_from_step"] == 1 and cut["during"] == "setup"
    assert all(abs(z) <= 4 for z in _z_scores(ref, done).values())  # fresh noise: within 4u
    assert len(done.results.criteria) == len(ref.results.criteria)

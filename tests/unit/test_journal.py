"""The journal: one fsynced JSON line per document, a folder that appears whole, raw files per
record step with units and metadata, and a reader that survives a kill at any byte."""

from __future__ import annotations

import json

import h5py
import pytest

from inertest_dsl.check import check_file
from inertest_dsl.documents import Reading, RunStart, RunStop
from inertest_dsl.errors import ConfigError
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.journal import JOURNAL, Journal, read_journal
from inertest_dsl.records import RecordWriter, documents_from_result, read_run
from rigs.fake import FakeRig


@pytest.fixture(scope="module")
def docs(repo_root, virtual_rig_path):
    plan = check_file(repo_root / "examples/methods/ak10_acceptance.itm", virtual_rig_path).plan
    rig = FakeRig.from_plan(plan, seed=3, options={"ch1": {"tau": 30.0}})
    result = Executor(plan, rig, Operator(), keep_raw=True).run()
    assert result.status == "completed", result.fault
    return plan, documents_from_result(result, "RUN-1", simulated=True, dut={"serial": "SN-7"},
                                       seed=3)


def _journal(tmp_path, plan, docs, n=None):
    folder = tmp_path / "RUN-1"
    j, w = Journal.for_plan(folder, plan), RecordWriter(folder, plan)
    for d in docs[:n]:
        j(d)
        w(d)
    j.close()
    return folder


def test_every_document_is_one_line_and_reads_back(tmp_path, docs):
    plan, stream = docs
    folder = _journal(tmp_path, plan, stream)
    lines = (folder / JOURNAL).read_text().splitlines()
    assert len(lines) == len(stream)
    back = read_journal(folder)
    assert not back.torn and [d.kind for d in back.docs] == [d.kind for d in stream]
    assert isinstance(back.start, RunStart) and isinstance(back.stop, RunStop)
    r0 = next(d for d in stream if isinstance(d, Reading))
    r1 = next(d for d in back.docs if isinstance(d, Reading))
    assert r1.row == r0.row  # the averaged row and its u survive the round trip exactly


def test_folder_appears_with_its_first_document(tmp_path, docs):
    plan, stream = docs
    folder = tmp_path / "RUN-1"
    j = Journal.for_plan(folder, plan)
    assert not folder.exists()
    j(stream[0])
    assert (folder / JOURNAL).is_file() and (folder / "plan.json").is_file()
    assert read_journal(folder).start.run_id == "RUN-1"
    assert not list(tmp_path.glob(".*.tmp"))
    j.close()  # no RunStop: the test closes the journal (a ResourceWarning otherwise)
    with pytest.raises(ConfigError, match="exists already"):
        Journal.for_plan(folder, plan)(stream[0])


def test_torn_last_line_is_dropped_damage_before_it_is_an_error(tmp_path, docs):
    plan, stream = docs
    folder = _journal(tmp_path, plan, stream, n=12)
    data = (folder / JOURNAL).read_bytes()
    lines = data.split(b"\n")
    (folder / JOURNAL).write_bytes(data[:-1 - len(lines[-2]) // 2])  # half the last line
    back = read_journal(folder)
    assert back.torn and len(back.docs) == 11
    bad = b"\n".join(lines[:3] + [b'{"kind": "step_done", "n": '] + lines[4:])
    (folder / JOURNAL).write_bytes(bad)
    with pytest.raises(ConfigError, match=r"journal.jsonl:4: damaged journal line"):
        read_journal(folder)


def test_a_kill_after_any_byte_leaves_a_readable_folder(tmp_path, docs):
    """Cut the journal at every document boundary and inside every tenth line: read_run reads
    each prefix, says 'interrupted' and how far the run got."""
    plan, stream = docs
    folder = _journal(tmp_path, plan, stream)
    full = (folder / JOURNAL).read_bytes()
    for f in ("record.json", "results.json"):
        (folder / f).unlink()
    ends = [i + 1 for i, b in enumerate(full) if b == ord("\n")]
    cuts = ends[:-1] + [(a + b) // 2 for a, b in zip(ends[::10], ends[1::10])]
    last_done = 0
    for cut in sorted(cuts):
        (folder / JOURNAL).write_bytes(full[:cut])
        run = read_run(folder)
        assert run.status == "interrupted" and not run.final
        assert run.done_steps >= last_done  # never goes backwards as the journal grows
        last_done = run.done_steps
        assert run.record.fault.startswith(f"interrupted after step {run.done_steps} of")
    # every step, teardown included (the resume point, capped at the sequence, is ResumeLog's)
    assert last_done == len(plan.setup) + len(plan.sequence) + len(plan.teardown)


def test_raw_files_units_metadata_and_used_devices_only(tmp_path, docs):
    plan, stream = docs
    folder = _journal(tmp_path, plan, stream)
    files = sorted((folder / "raw").glob("record_*.h5"))
    readings = [d for d in stream if isinstance(d, Reading)]
    assert [f.name for f in files] == [f"record_{r.n:04d}.h5" for r in readings]
    used = {r.device for r in plan.roles}
    for f in files:
        with h5py.File(f, "r") as h5:
            assert h5.attrs["run_id"] == "RUN-1"
            assert h5.attrs["method_sha256"] == plan.method_sha256
            assert json.loads(h5.attrs["dut"]) == {"serial": "SN-7"}
            seen = []
            h5.visititems(lambda name, obj: seen.append((name, obj))
                          if isinstance(obj, h5py.Dataset) else None)
            assert seen and all(obj.attrs["unit"] not in ("", "unknown") for _, obj in seen)
            units = {name: obj.attrs["unit"] for name, obj in seen}
            assert units["t"] == "s" and units["channels/u"] == "V"
            assert units["context/T_dut"] == "K" and units["context/angle.odg5.0"] == "rad"
            for name in h5["context"]:
                if "." in name:
                    assert name.split(".")[1] in used  # rt1 (not in the method) is left out


def test_raw_index_opens_from_any_working_directory(tmp_path, docs, monkeypatch):
    plan, stream = docs
    folder = _journal(tmp_path, plan, stream)
    monkeypatch.chdir(tmp_path.parent)
    with h5py.File(folder / "raw.h5", "r") as h5:
        groups = sorted(h5)
        assert groups and h5[groups[0]]["channels/u"].shape[0] > 0


def test_context_of_devices_outside_the_method_is_not_kept(tmp_path, docs):
    import numpy as np

    from inertest_dsl.rig import SampleBlock

    plan, stream = docs
    folder = tmp_path / "RUN-1"
    j = Journal.for_plan(folder, plan)
    j(stream[0])
    t = np.arange(3.0)
    block = SampleBlock(t=t, channels={"u": t}, context={"angle:odg5:0": t, "angle:rt1:0": t,
                                                         "T_dut": t})
    j(Reading(run_id="RUN-1", n=5, row={"u": 1.0}, block=block))
    j.close()
    with h5py.File(folder / "raw" / "record_0005.h5", "r") as h5:
        assert sorted(h5["context"]) == ["T_dut", "angle.odg5.0"]


def test_show_reads_a_killed_run_and_can_write_its_record(tmp_path, docs, capsys):
    from inertest_dsl.cli import main
    from inertest_dsl.records import RecordDoc

    plan, stream = docs
    folder = _journal(tmp_path, plan, stream, n=20)  # killed: no RunStop, no final files
    assert not (folder / "record.json").exists()
    assert main(["show", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "interrupted" in out and "rebuilt from the journal" in out
    assert main(["show", str(folder), "--write"]) == 0
    rec = RecordDoc.model_validate_json((folder / "record.json").read_text())
    assert rec.status == "interrupted" and rec.interruptions[0]["resumed_utc"] is None
    assert rec.raw_data is not None and rec.raw_files  # the raw index of the steps done
    with h5py.File(folder / rec.raw_data.path, "r") as h5:
        assert sorted(h5) == [f.path.split("/")[1][:-3] for f in rec.raw_files]
    assert main(["show", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a run folder" in err[0]

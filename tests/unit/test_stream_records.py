"""Long records in blocks: the streamed window is the whole window bitwise, the streamed row is
the in-memory row (u bitwise, means within a few ulp), raw files are the same, memory does not
keep the samples of a run that writes a folder."""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from inertest_dsl import handlers
from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.reduction import StreamReducer, reduce_record
from inertest_dsl.source import SourceText

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import optical_kit as ok  # noqa: E402

CALL = ("table.rate 10 deg/s\n  wait 1 s\n  record gyro for 123.4 s as spin(rate: 10 deg/s)\n"
        "  table.stop\n  wait 2 s\n  record gyro for 61.7 s as still(rate: 0 deg/s)")


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from rigs.fmu.build import build_all

    build_all()
    d = tmp_path_factory.mktemp("stream")
    rig = ok.write_rig(d, "fog", fs=100.0)
    text = ok.method("mount dut on table: z along spindle, y along north\n  " + CALL)
    res = check_source(SourceText("s.itm", text), rig)
    assert res.plan is not None, res.sink.render()
    truth = {"fog1": ok.fog_truth(None, allan_B=1e-7, allan_Q=1e-7)}
    return rig, res.plan, truth


def _run(rig, plan, truth, out=None):
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth=truth, seed=3)
    try:
        return run_method(plan, fr, dut={"serial": "S"}, out=out, seed=3)
    finally:
        fr.close()


def test_blocks_are_the_window_bitwise(setup):
    from rigs.fmu.rig import FmuRig

    rig, _plan, truth = setup
    out = []
    for chunk in (None, 700):
        fr = FmuRig(rig, truth=truth, seed=3)
        try:
            fr.device("table").set_rate(0.2)
            fr.advance(5.0)
            inst = fr.instruments["fog1"]
            out.append(list(fr.acquire_blocks(inst, 33.3, None, None, chunk or 10**9)))
        finally:
            fr.close()
    whole, parts = out[0][0], out[1]
    assert len(parts) == 5  # 3330 samples in blocks of 700 (whole equipment blocks)
    assert np.array_equal(whole.t, np.concatenate([p.t for p in parts]))
    for k, x in whole.channels.items():
        assert np.array_equal(x, np.concatenate([p.channels[k] for p in parts]))
    for k, x in whole.context.items():
        assert np.array_equal(x, np.concatenate([p.context[k] for p in parts]))


def test_streamed_row_equals_the_in_memory_row(setup):
    rig, plan, truth = setup
    r = _run(rig, plan, truth)
    for reading, step in zip(r.readings, [s for s in plan.sequence if s.op == "record"]):
        block = reading.block
        whole = reduce_record(plan, step, block, ("table", _mount(plan)), 0.0)
        red = StreamReducer(plan, step, ("table", _mount(plan)), len(block.t))
        for i in range(0, len(block.t), 997):
            sl = slice(i, i + 997)
            from inertest_dsl.rig import SampleBlock

            red.add(SampleBlock(block.t[sl], {k: v[sl] for k, v in block.channels.items()},
                                {k: v[sl] for k, v in block.context.items()}))
        row = red.row(0.0)
        assert row.keys() == whole.keys()
        for k, v in whole.items():
            if k.endswith("_u") or k in ("t", "n") or isinstance(v, str):
                assert row[k] == v, k  # batch means: bitwise
            else:
                # numpy sums the per-sample poses in order (error ~ n ulp), the blocks by fsum
                tol = 1e-12 if k[:2] in ("f_", "om") else 1e-14
                assert row[k] == pytest.approx(v, rel=tol, abs=1e-15 if tol > 1e-14 else 1e-300), k


def _mount(plan):
    m = next(s for s in plan.sequence if s.op == "mount")
    return np.array(m.C_b_p, dtype=float).reshape(3, 3)


def test_long_records_stream_to_raw_h5(setup, tmp_path, monkeypatch):
    rig, plan, truth = setup
    ref = _run(rig, plan, truth, out=tmp_path / "ref")
    monkeypatch.setattr(handlers, "STREAM_SAMPLES", 5000)  # both records are "long" now
    got = _run(rig, plan, truth, out=tmp_path / "stream")
    assert ref.status == got.status == "completed"
    assert all(x.block is None for x in got.readings + ref.readings)  # on disk, not in memory
    for a, b in zip(ref.readings, got.readings):
        for k, v in a.row.items():
            if k.endswith("_u") or k in ("t", "n") or isinstance(v, str):
                assert b.row[k] == v, k
            else:
                tol = 1e-12 if k[:2] in ("f_", "om") else 1e-14
                assert b.row[k] == pytest.approx(v, rel=tol, abs=1e-15 if tol > 1e-14 else 1e-300), k
    with h5py.File(ref.folder / "raw.h5") as fa, h5py.File(got.folder / "raw.h5") as fb:
        assert sorted(fa) == sorted(fb)
        for rec in fa:
            names = []
            fa[rec].visit(names.append)
            for nm in names:
                if isinstance(fa[rec][nm], h5py.Dataset):
                    assert np.array_equal(fa[rec][nm][()], fb[rec][nm][()]), (rec, nm)
                    assert fa[rec][nm].attrs["unit"] == fb[rec][nm].attrs["unit"]
            for key in ("run_id", "step", "call"):
                assert (key in fa[rec].attrs) == (key in fb[rec].attrs)

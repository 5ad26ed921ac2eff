"""A run that writes a folder holds no raw samples of the records it has finished: its peak
memory does not grow with the number of records (the record builder kept every reading's raw
block to the end of the run: 10 x 10 h at 100 Hz would have been gigabytes)."""

from __future__ import annotations

import gc
import tracemalloc
from pathlib import Path

from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

REPO = Path(__file__).resolve().parents[2]
RIG = REPO / "examples" / "rigs" / "virtual.toml"
METHOD = ('method "memory"\nversion 1.0.0\npurpose "peak memory"\n'
          'dut gyro {\n  model "FOG-1"\n  serial required\n}\n'
          'rig {\n  table : rate_table(axes: 1)\n  fog : channel\n}\n'
          'sequence {\n  bias = gyro.optical_bias(table: table, gyro: fog, runs: 1, '
          'segments: {n}, segment: 20 s, warmup: 1 s, off_time: 1 s)\n}\n')


def _peak(n: int, out: Path) -> int:
    rig = load_rig(RIG)
    res = check_source(SourceText("memory.itm", METHOD.replace("{n}", str(n))), rig)
    assert res.plan is not None, res.sink.render()
    gc.collect()
    tracemalloc.start()
    try:
        r = run_method(res.plan, str(RIG), dut={"serial": "MEM"}, out=str(out), seed=1)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert r.status == "completed", r.fault
    assert all(x.block is None for x in r.readings)
    return peak


def test_peak_memory_does_not_grow_with_the_records(tmp_path):
    from rigs.fmu.build import build_all

    build_all()
    _peak(2, tmp_path / "warm")  # imports and caches outside the measurement
    few, many = _peak(4, tmp_path / "few"), _peak(24, tmp_path / "many")
    per_record = 2000 * 8 * 8  # 20 s at 100 Hz: t, 2 channels and 5 context arrays of float64
    assert many - few < 4 * per_record, (few, many, (many - few) / 20 / per_record)
    assert any((tmp_path / "many").rglob("raw/*.h5"))  # the samples went to disk

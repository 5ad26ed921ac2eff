"""``--out`` is checked before the first command: exists or can be created, is a directory,
is writable, has room for the predicted raw data; each failure is one line and nothing runs."""

from __future__ import annotations

import os
import shutil
from collections import namedtuple

import pytest

from inertest_dsl import preflight
from inertest_dsl.check import check_source
from inertest_dsl.cli import main
from inertest_dsl.errors import ConfigError
from inertest_dsl.preflight import check_out_dir, predict_raw_bytes
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

METHOD = """method "out"
version 1.0.0
purpose "preflight"
dut imu {
  model "BINS-3"
  serial required
}
rig {
  head : dividing_head(axes: 1, spindle: horizontal)
  imu  : imu
}
setup { mount dut on head: z along spindle, y along zero_mark }
sequence {
  record imu for 10 s as position(angle: 0 deg)
  record imu for 20 s as position(angle: 0 deg)
}
"""


@pytest.fixture(scope="module")
def rig(virtual_rig_path):
    return load_rig(virtual_rig_path)


@pytest.fixture(scope="module")
def plan(rig):
    res = check_source(SourceText("o.itm", METHOD), rig)
    assert res.plan is not None, res.sink.render()
    return res.plan


def test_predicted_raw_bytes_from_record_steps_channels_and_rate(plan, rig):
    # 30 s at 100 Hz; t + 6 channels + T_dut + angle and rate of the 1 head axis = 10 arrays
    want = 30 * 100 * 10 * 8 + 2 * preflight.RECORD_OVERHEAD
    assert predict_raw_bytes(plan, rig) == want


def test_a_missing_folder_is_created(plan, rig, tmp_path):
    out = tmp_path / "a" / "b"
    assert check_out_dir(out, plan, rig) == out and out.is_dir()


def test_not_a_directory(plan, rig, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ConfigError, match=r"--out .*file: not a directory$"):
        check_out_dir(f, plan, rig)


def test_cannot_be_created(plan, rig, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ConfigError, match="cannot create the directory"):
        check_out_dir(f / "sub", plan, rig)


def test_not_writable(plan, rig, tmp_path):
    if os.geteuid() == 0:  # root writes anywhere on a normal filesystem: use one nobody can
        target = "/proc/self"
    else:
        target = tmp_path / "ro"
        target.mkdir()
        target.chmod(0o500)
    with pytest.raises(ConfigError, match="not writable"):
        check_out_dir(target, plan, rig)


def test_not_enough_free_disk(plan, rig, tmp_path, monkeypatch):
    Usage = namedtuple("Usage", "total used free")
    need = predict_raw_bytes(plan, rig)
    monkeypatch.setattr(shutil, "disk_usage", lambda p: Usage(10**9, 10**9 - need, need))
    with pytest.raises(ConfigError, match=r"free, the run needs about .* \(raw data of 2 record"):
        check_out_dir(tmp_path, plan, rig)
    monkeypatch.setattr(shutil, "disk_usage", lambda p: Usage(10**12, 0, 10**12))
    assert check_out_dir(tmp_path, plan, rig) == tmp_path


def test_cli_bad_out_is_one_line_and_nothing_is_run(tmp_path, virtual_rig_path, capsys,
                                                    monkeypatch):
    m = tmp_path / "o.itm"
    m.write_text(METHOD)
    f = tmp_path / "taken"
    f.write_text("x")
    opened = []
    import inertest_dsl.api as api

    monkeypatch.setattr(api, "open_rig", lambda *a, **k: opened.append(a) or 1 / 0)
    rc = main(["run", str(m), "--rig", str(virtual_rig_path), "--dut", "serial=1", "--quiet",
               "--out", str(f)])
    err = capsys.readouterr().err
    assert rc == 1 and err == f"error: --out {f}: not a directory\n"
    assert not opened  # the rig was never opened

"""`inertest estimate stats.allan_variance --data runs/ID/raw.h5 --record N --channel u` on a
dry run of noise.allan, and one-line errors for bad files, records and channels."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from inertest_dsl.cli import main
from stdlib_procedures.allan_variance import allan_variance

METHOD = """method "AK-10 noise, short"
version 1.0.0
purpose "short noise record"

dut accelerometer {
  model "AK-10"
  serial required
  output voltage
}

rig {
  meter : voltmeter
}

sequence {
  av = noise.allan(meter: meter, duration: 60 s, interval: 10 ms, warmup: 1 s,
                   scale_factor: 0.10197162, monte_carlo: 0)
}
"""


RIG = """name = "noise rig"
[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"

[devices.ak10]
kind = "accelerometer"
fmu = "accel_single_axis"
truth = "{truth}"
channels = ["u"]

[devices.ak10.envelope]
input_range = "10 g"
sample_rate = "100 Hz"

[roles]
meter = "ak10.u"
"""


@pytest.fixture(scope="module")
def run_dir(repo_root, tmp_path_factory):
    d = tmp_path_factory.mktemp("noise_run")
    m = d / "noise.itm"
    m.write_text(METHOD, encoding="utf-8")
    rig = d / "rig.toml"
    rig.write_text(RIG.format(truth=repo_root / "rigs/truth/ak10_noise.toml"), encoding="utf-8")
    rc = main(["run", str(m), "--rig", str(rig), "--dut", "serial=N-1", "--quiet",
               "--out", str(d / "runs")])
    assert rc == 0
    (folder,) = [p for p in (d / "runs").iterdir() if (p / "raw.h5").exists()]
    return folder


def test_allan_variance_of_a_raw_record(run_dir, capsys):
    with h5py.File(run_dir / "raw.h5") as h5:
        key = max((k for k in h5 if k.startswith("record_")), key=lambda k: h5[k]["t"].size)
        u = h5[key]["channels/u"][()]
        t = h5[key]["t"][()]
    n = int(key.split("_")[1])
    capsys.readouterr()
    rc = main(["estimate", "stats.allan_variance", "--data", str(run_dir / "raw.h5"),
               "--record", str(n), "--channel", "u", "--set", "grid=octave", "--json"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    doc = json.loads(out.out)
    want = allan_variance(u, float(np.median(np.diff(t))), grid="octave")
    np.testing.assert_allclose([r["adev"] for r in doc["table"]], want.adev, rtol=1e-12)
    assert doc["parameters"]["tau0"]["value"] == pytest.approx(0.01)
    # the same through the procedure's own estimator, from the file
    rc = main(["estimate", "noise.allan", "--data", str(run_dir / "raw.h5"), "--record", str(n),
               "--set",
               "scale_factor=0.10197162", "--set", "monte_carlo=0"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    assert "allan_N" in out.out and "allan_Q" in out.out


@pytest.mark.parametrize("args, message", [
    (["--record", "99"], "no record 99 (records: "),
    (["--channel", "gyro_z"], "no channel 'gyro_z' (channels: u)"),
])
def test_bad_record_or_channel_one_line(run_dir, capsys, args, message):
    rc = main(["estimate", "stats.allan_variance", "--data", str(run_dir / "raw.h5"), *args])
    err = capsys.readouterr().err
    assert rc != 0 and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_bad_files_one_line(tmp_path, capsys):
    bad = tmp_path / "x.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"junk" * 10)
    for data, message in [(tmp_path / "none.h5", "no such file"), (bad, "not a readable HDF5"),
                          (tmp_path, "not a regular file")]:
        rc = main(["estimate", "stats.allan_variance", "--data", str(data)])
        err = capsys.readouterr().err
        assert rc != 0 and message in err, err
        assert len(err.strip().splitlines()) == 1
    csv = tmp_path / "s.csv"
    csv.write_text("u [V]\n" + "\n".join(str(v) for v in np.random.default_rng(0).normal(size=500)))
    rc = main(["estimate", "stats.allan_variance", "--data", str(csv)])
    assert rc != 0 and "no time stamps" in capsys.readouterr().err
    rc = main(["estimate", "stats.allan_variance", "--data", str(csv), "--set", "sample_rate=100 Hz"])
    assert rc == 0
    rc = main(["estimate", "stats.lsq_line", "--data", str(csv), "--record", "1"])
    assert rc != 0 and "--record and --channel select a time series" in capsys.readouterr().err

"""The run catalog and ``inertest history``: 5 dry runs of one serial whose truth drifts.

The IMU's x bias drifts by 40 uV per run (U of one estimate is about 2.5 uV), the other
parameters stay put: the trend of bias_x is significant and flagged as moved since the last
calibration, bias_y is neither. The same catalog is then written to a PostgreSQL server that
the test starts itself (skipped with the reason when the server binaries are not installed).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from inertest_dsl.catalog import Catalog, catalog_url
from inertest_dsl.cli import main

REPO = Path(__file__).resolve().parents[2]
METHOD = REPO / "examples/methods/imu_accel_8pos.itm"
RIG = REPO / "examples/rigs/virtual.toml"
TRUTH = REPO / "rigs/truth/imu_nominal.toml"
B0, STEP = 0.0052, 4.0e-5  # V: B_a_1 of run k is B0 + k*STEP


def _rig_with_truth(tmp: Path, k: int) -> Path:
    """A copy of the virtual rig whose IMU truth is the nominal one with B_a_1 drifted."""
    truth = tmp / f"truth_{k}.toml"
    text = TRUTH.read_text()
    truth.write_text(re.sub(r"(?m)^B_a_1 = .*$", f"B_a_1 = {B0 + k * STEP!r}", text))
    rig = RIG.read_text().replace('"../../rigs/truth/imu_nominal.toml"', json.dumps(str(truth)))
    rig = rig.replace('"../../', json.dumps(str(REPO))[:-1] + '/')  # other relative paths
    path = tmp / f"rig_{k}.toml"
    path.write_text(rig)
    return path


@pytest.fixture(scope="module")
def drift_runs(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("drift")
    out = tmp / "runs"
    for k in range(5):
        rc = main(["run", str(METHOD), "--rig", str(_rig_with_truth(tmp, k)), "--dut",
                   "serial=DRIFT-7", "--quiet", "--out", str(out), "--seed", "10"])
        assert rc == 0
        time.sleep(0.02)  # distinct start times
    return out


def test_every_run_is_cataloged_and_history_flags_the_drift(drift_runs, tmp_path, capsys):
    capsys.readouterr()
    cat = drift_runs / "catalog.sqlite"
    assert cat.is_file()
    html = tmp_path / "history.html"
    assert main(["history", "DRIFT-7", "--catalog", str(cat), "--html", str(html)]) == 0
    text = capsys.readouterr().out
    assert "DUT DRIFT-7: 5 run(s)" in text
    block = text.split("acc.bias_x")[1].split("\n\n")[0]
    assert "SIGNIFICANT TREND" in block and "MOVED SINCE LAST CALIBRATION" in block
    block_y = text.split("acc.bias_y")[1].split("\n\n")[0]
    assert "<-" not in block_y.split("\n")[0]  # same noise, no drift: neither flag
    page = html.read_text()
    assert page.count("<svg") >= 12 and "significant trend" in page

    assert main(["history", "DRIFT-7", "--catalog", str(cat), "--parameter", "bias_x",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (p,) = data["parameters"]
    values = [r["value"] for r in p["runs"]]
    steps = [b - a for a, b in zip(values, values[1:])]
    assert all(abs(s - STEP) < 4 * r["U"] for s, r in zip(steps, p["runs"]))  # the truth's drift
    assert p["trend"]["significant"] and p["since_last_calibration"]["moved"]
    assert abs(p["since_last_calibration"]["delta"] - STEP) < p["since_last_calibration"]["U_delta"]


def test_catalog_add_indexes_existing_folders(drift_runs, tmp_path, capsys):
    url = f"sqlite:///{tmp_path / 'other.sqlite'}"
    assert main(["catalog", "add", str(drift_runs), "--catalog", url]) == 0
    assert "5 run(s) indexed" in capsys.readouterr().out
    assert main(["catalog", "add", str(drift_runs), "--catalog", url]) == 0  # idempotent
    cat = Catalog(url)
    try:
        assert len(cat.runs_of("DRIFT-7")) == 5
        assert len(cat.results_of("DRIFT-7", "bias_x")) == 5
    finally:
        cat.close()
    assert main(["history", "NOPE", "--catalog", url]) == 1
    assert "serials in the catalog: DRIFT-7" in capsys.readouterr().err
    assert main(["catalog", "add", str(tmp_path / "missing"), "--catalog", url]) == 1
    assert main(["history", "X", "--catalog", "nosuchdb://x"]) == 1
    assert "not a database URL" in capsys.readouterr().err


def test_catalog_url_defaults():
    assert catalog_url(None, "runs").endswith("/runs/catalog.sqlite")
    assert catalog_url("postgresql://u@h/db") == "postgresql://u@h/db"


# ----------------------------------------------------------------- PostgreSQL
def _pg_bin() -> Path | None:
    for d in sorted(Path("/usr/lib/postgresql").glob("*/bin"), reverse=True):
        if (d / "initdb").is_file() and (d / "pg_ctl").is_file():
            return d
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def postgres_url():
    """A PostgreSQL server of the test's own, on a free loopback port, stopped afterwards."""
    bin_ = _pg_bin()
    if bin_ is None:
        pytest.skip("PostgreSQL server binaries not installed (apt-get install postgresql); "
                    "the catalog is tested on SQLite only")
    pytest.importorskip("psycopg", reason="psycopg (the PostgreSQL driver) is not installed")
    root = Path(tempfile.mkdtemp(prefix="inertest-pg-"))
    as_user: list[str] = []
    if os.geteuid() == 0:  # initdb refuses root: run the server as the postgres user
        shutil.chown(root, "postgres")
        as_user = ["runuser", "-u", "postgres", "--"]
    data, port = root / "data", _free_port()
    try:
        subprocess.run([*as_user, str(bin_ / "initdb"), "-D", str(data), "-U", "inertest",
                        "--auth=trust", "-E", "UTF8"], check=True, capture_output=True)
        subprocess.run([*as_user, str(bin_ / "pg_ctl"), "-D", str(data), "-w", "-l",
                        str(root / "log"), "-o",
                        f"-p {port} -c listen_addresses=127.0.0.1 -k {root}", "start"],
                       check=True, capture_output=True, timeout=60)
        yield f"postgresql://inertest@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run([*as_user, str(bin_ / "pg_ctl"), "-D", str(data), "-m", "fast", "-w",
                        "stop"], capture_output=True, timeout=60)
        shutil.rmtree(root, ignore_errors=True)


def test_the_same_history_from_postgresql(drift_runs, postgres_url, capsys):
    capsys.readouterr()
    assert main(["catalog", "add", str(drift_runs), "--catalog", postgres_url]) == 0
    assert "5 run(s) indexed" in capsys.readouterr().out
    assert main(["history", "DRIFT-7", "--catalog", postgres_url, "--parameter", "bias_x",
                 "--json"]) == 0
    pg = json.loads(capsys.readouterr().out)
    assert main(["history", "DRIFT-7", "--catalog", str(drift_runs / "catalog.sqlite"),
                 "--parameter", "bias_x", "--json"]) == 0
    lite = json.loads(capsys.readouterr().out)
    assert pg["parameters"] == lite["parameters"]
    assert pg["parameters"][0]["trend"]["significant"]

"""inertest predict: seeded Monte-Carlo dry runs with truths drawn from the rig file's priors,
in this process or on a dask.distributed cluster reached by address (same figures)."""

from __future__ import annotations

import json
import socket
from pathlib import Path

import pytest

from inertest_dsl import api
from inertest_dsl import predict as PR
from inertest_dsl.cli import main
from inertest_dsl.errors import ConfigError
from inertest_dsl.rigfile import load_rig

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "examples" / "rigs" / "virtual.toml"

METHOD = ROOT / "examples" / "methods" / "ak10_quick_tumble.itm"


@pytest.fixture(scope="module")
def setup():
    rf = load_rig(RIG)
    res = api.check_file(METHOD, rf)
    assert res.ok, res.sink.render()
    return METHOD, res.plan, rf


def _figures(pred):
    return [(t.seed, t.status, t.parameters, t.criteria) for t in pred.trials]


def test_serial_trials_draw_the_priors_and_repeat_exactly(setup):
    _, plan, rf = setup
    a = PR.predict(plan, rf, 6, seed=3, scheduler="serial")
    b = PR.predict(plan, rf, 6, seed=3, scheduler="serial")
    assert _figures(a) == _figures(b) and not a.failed
    # every trial its own truth: the injected bias k1*K0 differs between trials
    biases = {p.expected for t in a.trials for p in t.parameters if p.name == "bias_x"}
    assert len(biases) == 6
    s = {p.name: p for p in a.parameters}
    assert s["bias_x"].coverage_k2 is not None and s["bias_x"].bias is not None
    assert s["bias_in_x"].coverage_k2 is None  # the rig does not label it: spread of values
    assert 0 < s["scale_factor_x"].u_predicted < 1e-4
    for c in a.criteria:
        assert sum(c.outcomes.values()) == pytest.approx(1.0)
        assert c.false_accept is not None and 0 <= c.false_accept <= c.outcomes["PASS"]
    assert PR.predict(plan, rf, 6, seed=4, scheduler="serial").trials[0].seed != a.trials[0].seed


def test_a_cluster_reached_by_address_gives_the_serial_figures(setup):
    from dask.distributed import LocalCluster

    _, plan, rf = setup
    serial = PR.predict(plan, rf, 6, seed=5, scheduler="serial")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        remote = PR.predict(plan, rf, 6, seed=5, scheduler=cluster.scheduler_address)
    assert remote.workers == 2 and remote.scheduler == cluster.scheduler_address
    assert _figures(remote) == _figures(serial)
    assert [vars(p) for p in remote.parameters] == [vars(p) for p in serial.parameters]


def test_cli_json_on_the_default_local_cluster(setup, capsys):
    method, _, _ = setup
    code = main(["predict", str(method), "--rig", str(RIG), "--trials", "2",
                 "--workers", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out
    assert out["trials"] == 2 and out["failed"] == 0 and out["scheduler"].startswith("local")
    assert {p["name"] for p in out["parameters"]} >= {"bias_x", "scale_factor_x"}


def test_an_unreachable_scheduler_is_one_line(setup, monkeypatch):
    _, plan, rf = setup
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setattr(PR, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(ConfigError, match="cannot reach the dask scheduler"):
        PR.predict(plan, rf, 2, scheduler=f"tcp://127.0.0.1:{port}")


def test_bad_trials_and_a_rig_without_truth_injection(setup):
    _, plan, rf = setup
    with pytest.raises(ConfigError, match="at least 1"):
        PR.predict(plan, rf, 0, scheduler="serial")
    from inertest_dsl.rigopen import open_rig

    with pytest.raises(ConfigError, match="takes no injected truth"):
        open_rig(rf, "fake", truth={"ak10": {"k1": 0.1}})

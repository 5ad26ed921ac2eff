"""`inertest run --truth FILE` with a file that cannot be a truth file: one line, no run."""

from __future__ import annotations

import pytest

from inertest_dsl.cli import main


@pytest.mark.parametrize("truth", ["/dev/zero", "DIR", "LATIN1"])
def test_run_with_an_unreadable_truth_file_stops_before_the_run(
        repo_root, virtual_rig_path, tmp_path, capsys, truth):
    if truth == "DIR":
        truth = str(tmp_path)
    elif truth == "LATIN1":
        p = tmp_path / "truth.toml"
        p.write_bytes(b"k1 = 0.1 # \xb0C\n")
        truth = str(p)
    out_dir = tmp_path / "runs"
    rc = main(["run", str(repo_root / "examples/methods/ak10_acceptance.itm"), "--rig",
               str(virtual_rig_path), "--dut", "serial=T-1", "--quiet", "--out", str(out_dir),
               "--truth", truth])
    out = capsys.readouterr()
    assert rc in (1, 2)
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.err, out.err
    assert f"{truth}: cannot read truth file (" in lines[0]
    assert not out_dir.exists() or not any(out_dir.iterdir()), "no run record: nothing ran"

"""report.html: written by every run, remade by ``inertest report`` from the folder alone.

One dry run of the demo method (figures on) is shared by the module; the killed and resumed
variants are made from copies of its folder with the journal cut after a step.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from inertest_dsl.cli import main
from inertest_dsl.figures import Figure, curve_extra, curves_of, register_figure
from inertest_dsl.figures import _MAKERS
from inertest_dsl.journal import JOURNAL
from inertest_dsl.report import REPORT_FILE, write_report

REPO = Path(__file__).resolve().parents[2]
METHOD = REPO / "examples/methods/imu_accel_8pos.itm"
RIG = REPO / "examples/rigs/virtual.toml"


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory, monkeypatch_module) -> Path:
    monkeypatch_module.setenv("INERTEST_REPORT_FIGURES", "1")
    out = tmp_path_factory.mktemp("runs")
    rc = main(["run", str(METHOD), "--rig", str(RIG), "--dut", "serial=REP-1", "--quiet",
               "--out", str(out), "--operator", "A. Tester", "--no-catalog"])
    assert rc == 0
    return next(p for p in out.iterdir() if p.is_dir())


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def _tables(html: str) -> dict[str, list[str]]:
    """parameter name -> the cells of its row in the estimates tables."""
    out = {}
    for row in re.findall(r"<tr><td>(\w+)</td>(.*?)</tr>", html):
        out[row[0]] = re.findall(r"<td[^>]*>(.*?)</td>", row[1])
    return out


def test_every_run_writes_a_self_contained_report(demo_run):
    html = (demo_run / REPORT_FILE).read_text(encoding="utf-8")
    results = json.loads((demo_run / "results.json").read_text())
    record = json.loads((demo_run / "record.json").read_text())
    # identity, hashes, DUT, personnel, the simulated marking
    for text in (record["method"]["sha256"], record["rig"]["sha256"], "REP-1", "A. Tester",
                 "SIMULATED", record["method"]["version"], "imu_accel_8pos",
                 "calibration of the accelerometer triad"):
        assert text in html, text
    # every estimated parameter with its value and U in the report unit
    rows = _tables(html)
    for e in results["estimates"]:
        for p in e["parameters"]:
            assert p["name"] in rows, p["name"]
    bias = rows["bias_x"]
    p = next(p for p in results["estimates"][0]["parameters"] if p["name"] == "bias_x")
    assert abs(float(bias[0]) - p["value"]) <= p["U"]  # value rounded to the resolution of U
    assert float(bias[2]) == pytest.approx(p["U"], rel=0.05) and bias[3] == "V"
    # criteria with outcome and decision rule, every one of them
    for c in results["criteria"]:
        assert c["text"].replace("<", "&lt;") in html
    assert html.count("simple acceptance") == len(results["criteria"])
    # figures: inline SVG, nothing fetched from anywhere
    assert html.count("<svg") >= 2
    assert "Readings and residuals: acc" in html and "Angle and rate profiles" in html
    assert not re.search(r"""(src|href)=["']?(https?:|//|file:)""", html)
    assert "<script" not in html and "<link" not in html
    # the step log and the operator prompts
    assert "Mount B" in html and html.count("<td class=\"num\">") > 50


def test_report_command_rebuilds_it_from_the_folder_alone(demo_run, tmp_path, capsys):
    copy = tmp_path / demo_run.name
    shutil.copytree(demo_run, copy)
    (copy / REPORT_FILE).unlink()
    out = tmp_path / "elsewhere" / "protocol.html"
    assert main(["report", str(copy), "-o", str(out)]) == 0
    assert "protocol.html" in capsys.readouterr().out
    html = out.read_text(encoding="utf-8")
    assert not (copy / REPORT_FILE).exists()
    assert _tables(html).keys() == _tables((demo_run / REPORT_FILE).read_text()).keys()
    assert main(["report", str(tmp_path / "nothing")]) == 1
    assert "no such run folder" in capsys.readouterr().err


def _cut_journal(folder: Path, after_step: int) -> None:
    """Make ``folder`` look like a run killed after ``after_step``: the journal stops there."""
    keep = []
    for line in (folder / JOURNAL).read_text().splitlines():
        doc = json.loads(line)
        if doc["kind"] == "step_done" and doc["n"] > after_step:
            break
        keep.append(line)
    (folder / JOURNAL).write_text("\n".join(keep) + "\n")
    for name in ("record.json", "results.json", REPORT_FILE, "raw.h5"):
        (folder / name).unlink(missing_ok=True)


def test_report_of_a_killed_run_and_of_its_resume(demo_run, tmp_path, capsys):
    killed = tmp_path / "out" / demo_run.name
    shutil.copytree(demo_run, killed)
    _cut_journal(killed, 12)
    assert main(["report", str(killed), "--no-figures"]) == 0
    html = (killed / REPORT_FILE).read_text()
    assert "interrupted" in html and "rebuilt from the journal" in html
    assert "No estimates." in html  # the estimator had not run yet
    assert main(["resume", str(killed), "--method", str(METHOD), "--rig", str(RIG)]) == 0
    capsys.readouterr()
    html = (killed / REPORT_FILE).read_text()  # the resume wrote a fresh one
    assert "killed: the journal ends without a RunStop" in html and "resumed" in html
    assert "bias_x" in _tables(html)


def test_plugins_add_figures_and_a_broken_one_does_not_stop_the_report(demo_run, tmp_path):
    key, value = curve_extra("allan_x", [0.1, 1.0, 10.0], [3e-3, 1e-3, 4e-4], kind="allan",
                             x_label="tau [s]", y_label="ADEV [V]")
    assert curves_of({key: value, "curve:bad": "not json", "other": 1.0})[0][0] == "allan_x"
    copy = tmp_path / demo_run.name
    shutil.copytree(demo_run, copy)
    res = json.loads((copy / "results.json").read_text())
    res["estimates"][0]["extra"][key] = value
    (copy / "results.json").write_text(json.dumps(res))

    @register_figure("test.extra", order=99)
    def extra(run):
        yield Figure(title="A plugin figure", svg="<svg xmlns='http://www.w3.org/2000/svg'/>")

    @register_figure("test.broken", order=98)
    def broken(run):
        raise RuntimeError("no data for it")
        yield  # pragma: no cover

    try:
        html = write_report(copy).read_text()
    finally:
        _MAKERS.pop("test.extra", None)
        _MAKERS.pop("test.broken", None)
    assert "Allan deviation: acc allan_x" in html and "A plugin figure" in html
    assert "figure &#39;test.broken&#39;" in html and "no data for it" in html


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def test_the_report_renders_in_headless_chromium(demo_run, tmp_path):
    """Open report.html in a real Chromium: the estimates table and every figure render, no
    broken images, no console errors; the screenshot stays in the test's tmp folder."""
    exe = _chromium()
    if exe is None:
        pytest.skip("Chromium is not installed (apt-get install chromium; .ci/run does it)")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="the playwright package is not installed")
    errors: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1100, "height": 1400})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("requestfailed", lambda r: errors.append(f"request failed: {r.url}"))
            page.goto((demo_run / REPORT_FILE).resolve().as_uri(), wait_until="load")
            table = page.locator("table.estimates").first
            assert table.is_visible()
            rows = table.locator("tr").count()
            first = table.locator("tr").nth(1).locator("td").all_inner_texts()
            figs = page.evaluate("""() => [...document.querySelectorAll('figure.plot svg')]
                .map(s => { const b = s.getBoundingClientRect();
                            return [b.width, b.height, s.querySelectorAll('path').length]; })""")
            broken = page.evaluate("""() => [...document.images]
                .filter(i => !i.complete || i.naturalWidth === 0).map(i => i.alt)""")
            banner = page.locator("#simulated").inner_text()
            shot = tmp_path / "report.png"
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    assert rows == 1 + 18 and first[0] == "bias_x" and first[4] == "V"
    assert len(figs) >= 2 and all(w > 300 and h > 100 and n > 10 for w, h, n in figs), figs
    assert not broken and not errors, (broken, errors)
    assert banner.startswith("SIMULATED")
    assert shot.stat().st_size > 50_000
    # --pdf prints the same file with the installed Chromium
    pdf = tmp_path / "protocol.pdf"
    assert main(["report", str(demo_run), "-o", str(tmp_path / "protocol.html"), "--pdf",
                 str(pdf), "--no-figures"]) == 0
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 20_000

"""``trainbridge report``: the HTML opened in a real headless Chromium (selenium + chromedriver)
and the PDF Chromium prints of it.

For one result (a 15 m slab under two ICE3 cars) and for a small sweep (the same slab, two HSLM
trains, three speeds):

- every figure is there and decoded by the browser (``naturalWidth > 0``), every table is there;
- the checks table's numbers (the SI values in ``data-value`` and the text shown) are those of
  ``trainbridge check --json`` for the same file or directory, row by row, with the same verdicts;
- the modes table against beam theory: the first bending frequency of a simply supported
  Euler-Bernoulli beam f1 = pi / (2 L^2) sqrt(EI / m) (Blevins, Formulas for Natural Frequency and
  Mode Shape, 1979, Table 8-1), and the damping ratio given at the two lowest vertical modes
  (Rayleigh damping through two modes, Chopra, Dynamics of Structures, section 11.4);
- the sweep's resonance speeds against v_i = f0 D / i (EN 1991-2:2003 6.4.6.2, D of HSLM-A1 and
  A4 from EN 1991-2:2003 Table 6.3) with f0 of beam theory, and its statistics table's value at
  each speed against the largest peak over the trains read from sweep.json with numpy;
- the PDF starts with %PDF, has at least one page (pdfinfo) and its text (pdftotext) holds the
  verdict.

The tests skip only when Chromium or chromedriver is missing (``make test`` installs them from
the Makefile's APT_PACKAGES).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

TRAINBRIDGE = Path(sys.executable).with_name("trainbridge")
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
needs_browser = pytest.mark.skipif(BROWSER is None or DRIVER is None,
                                   reason="no headless browser: install the Debian packages chromium and "
                                          "chromium-driver (the Makefile's APT_PACKAGES; make test does)")

#: The slab of the sweep tests (tests/sweep/test_sweep_dataset.py): E I and the mass per length m
#: give its beam-theory frequency below.
SLAB = """
[bridge]
name = "15 m slab"
spans = ["15 m"]
elements_per_span = 10
track_type = "ballasted"
damping = 0.0185

[bridge.section]
name = "slab"
E = "34 GPa"
nu = 0.2
A = "6.8 m^2"
Iy = "0.40942 m^4"
Iz = "36.267 m^4"
J = "1.5231 m^4"
polar_inertia = "9.2e4 kg m^2/m"
rho = "2500 kg/m^3"
added_mass = "6.3 t/m"
"""
E, I, M, L = 34e9, 0.40942, 2500 * 6.8 + 6300.0, 15.0

ONE = 'name = "one"\n' + SLAB + """
[train]
formation = ["ice3_motor", "ice3_trailer"]
name = "two ICE3 cars"

[analysis]
speeds_kmh = [250]
approach = "0 m"
tail = "0.1 s"
dt = "2 ms"

[output]
format = "netcdf"
floor_points = [[0.0, 0.0], [10.0, 1.0]]
"""

SWEEP = 'name = "tiny"\n' + SLAB + """
[train]
library = ["hslm_a1", "hslm_a4"]
moving_forces = true

[analysis]
speeds_kmh = [200, 250, 300]
approach = "0 m"
tail = "0.1 s"
dt = "2 ms"

[output]
format = "netcdf"
"""

#: Coach length D [m] of HSLM-A1 and A4, EN 1991-2:2003 Table 6.3.
HSLM_D = {"hslm_a1": 18.0, "hslm_a4": 21.0}


def beam_f1() -> float:
    """First bending frequency [Hz] of the simply supported slab (Euler-Bernoulli)."""
    return math.pi / (2 * L ** 2) * math.sqrt(E * I / M)


def cli(*args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([str(TRAINBRIDGE), *map(str, args)], capture_output=True, text=True, env=env, timeout=900)


def cli_ok(*args) -> str:
    done = cli(*args)
    assert done.returncode in (0, 1), done.stderr  # 1: check found a failed row (the sweep does)
    return done.stdout


@pytest.fixture(scope="module")
def driver():
    if BROWSER is None or DRIVER is None:
        pytest.skip("no headless browser: install the Debian packages chromium and chromium-driver")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = BROWSER
    for flag in ("--headless=new", "--disable-gpu", "--no-sandbox", "--window-size=1280,1600"):
        options.add_argument(flag)
    browser = webdriver.Chrome(service=Service(DRIVER), options=options)
    yield browser
    browser.quit()


@pytest.fixture(scope="module")
def one(tmp_path_factory):
    """A results file, its report (HTML and PDF) and its check --json."""
    tmp = tmp_path_factory.mktemp("one")
    (tmp / "one.toml").write_text(ONE)
    cli_ok("run", "-q", tmp / "one.toml", "-o", tmp / "one.nc")
    cli_ok("report", tmp / "one.nc", "-o", tmp / "one.html", "--pdf")
    return tmp / "one.html", json.loads(cli("check", tmp / "one.nc", "--json").stdout)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    (tmp / "tiny.toml").write_text(SWEEP)
    cli_ok("sweep", "-q", tmp / "tiny.toml", "-o", tmp / "tiny-sweep", "--workers", "1")
    cli_ok("report", tmp / "tiny-sweep", "--pdf")
    return tmp / "tiny-sweep" / "report.html", json.loads(cli("check", tmp / "tiny-sweep", "--json").stdout)


# ------------------------------------------------------------------------------------ helpers
def open_page(driver, html: Path):
    driver.get(html.resolve().as_uri())
    assert driver.execute_script("return document.readyState") == "complete"
    return driver


def figures(driver) -> dict[str, dict]:
    """id -> what the browser made of each figure's image."""
    return {f["id"]: f for f in driver.execute_script(
        "return Array.from(document.querySelectorAll('figure')).map(f => { const i = f.querySelector('img');"
        " return {id: f.id, complete: i !== null && i.complete, width: i ? i.naturalWidth : 0,"
        " height: i ? i.naturalHeight : 0, src: i ? i.getAttribute('src').slice(0, 22) : ''}; })")}


def table(driver, table_id: str) -> list[list[dict]]:
    """The body rows of a table: per cell its text and data attributes."""
    rows = driver.execute_script(
        "const t = document.getElementById(arguments[0]); if (!t) return null;"
        "return Array.from(t.tBodies[0].rows).map(r => Array.from(r.cells).map(c => ({text: c.textContent,"
        " data: Object.assign({}, c.dataset)})));", table_id)
    assert rows is not None, f"no table {table_id!r} in the report"
    return rows


def assert_figures_rendered(driver, expected: list[str]) -> None:
    found = figures(driver)
    assert set(expected) <= set(found), f"figures missing: {set(expected) - set(found)}"
    for fid, f in found.items():
        # a PNG the browser decoded has its pixel size; a broken or empty image has 0
        assert f["complete"] and f["width"] > 100 and f["height"] > 100, (fid, f)
        assert f["src"].startswith("data:image/png;base64"), fid  # embedded, no other file


def assert_checks_equal(driver, expected: dict) -> None:
    """The checks table against ``trainbridge check --json``: the same rows, SI values equal to
    the bit (repr round trip), the text shown within its 4 significant digits, the same verdicts."""
    from trainbridge.indices.checks import display_unit

    rows = {r[0]["data"]["name"]: r for r in table(driver, "checks")}
    assert set(rows) == ({r["name"] for r in expected["rows"]} | set(expected["not_applicable"])
                         | set(expected["skipped"]))
    for want in expected["rows"]:
        got = rows[want["name"]]
        by_field = {c["data"]["field"]: c for c in got if "field" in c["data"]}
        factor = display_unit(want["name"], want["unit"])[1]
        for name in ("value", "limit", "utilisation"):
            assert float(by_field[name]["data"]["value"]) == want[name], (want["name"], name)
        for name in ("value", "limit"):
            shown = float(by_field[name]["text"])
            # 4 significant digits: |rounding| <= 5e-4 relative (plus one unit in the last place near 0)
            assert shown == pytest.approx(want[name] * factor, rel=5.001e-4, abs=1e-300), (want["name"], name)
        verdict = next(c for c in got if "verdict" in c["data"])
        assert verdict["text"] == want["result"]
    for name in expected["not_applicable"]:
        assert any(c["text"] == "N/A" for c in rows[name])
    for name in expected["skipped"]:
        assert any(c["text"] == "NOT EVALUATED" for c in rows[name])
    assert driver.find_element("id", "verdict").text == f"Verdict: {expected['verdict']}"


def assert_pdf(pdf: Path, verdict: str) -> None:
    data = pdf.read_bytes()
    assert data[:5] == b"%PDF-"
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True).stdout
    pages = int(next(line.split()[1] for line in info.splitlines() if line.startswith("Pages:")))
    assert pages >= 1
    text = subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
    assert f"Verdict: {verdict}" in text
    assert "Checks against their limits" in text


def assert_modes(driver) -> None:
    """Mode 1 against beam theory; the two lowest vertical modes carry the ratio the scenario
    gives them (damping = 0.0185 puts it there)."""
    modes = table(driver, "modes")
    f1 = float(modes[0][1]["data"]["value"])
    # 10 consistent-mass Euler-Bernoulli elements are within 0.1 % of the beam's f1; 0.5 % also
    # covers the shear-free/rotary-inertia-free idealisation of the reference
    assert f1 == pytest.approx(beam_f1(), rel=5e-3)
    vertical = [r for r in modes if r[2]["text"] == "vertical"][:2]
    assert len(vertical) == 2
    for row in vertical:  # Rayleigh through these two modes: exact there (to rounding)
        assert float(row[3]["data"]["value"]) == pytest.approx(0.0185, rel=1e-9)


# -------------------------------------------------------------------------------------- tests
@pytest.mark.slow  # 41 s in the full suite on the loaded 2-core machine (load ~7)
@needs_browser
def test_report_of_one_result(driver, one):
    html, expected = one
    page = open_page(driver, html)
    assert page.execute_script("return document.body.dataset.reportKind") == "result"
    assert_figures_rendered(page, ["figure-deck_histories", "figure-wheel_forces", "figure-car_body_accelerations"])
    for tid in ("model", "modes", "inputs", "checks"):
        assert table(page, tid), tid
    assert_checks_equal(page, expected)
    assert_modes(page)
    hashes = {r[0]["text"]: r[1]["text"] for r in table(page, "inputs")}
    import hashlib

    assert hashes["scenario text"] == hashlib.sha256(ONE.encode()).hexdigest()
    assert page.find_element("id", "inputs-section-text").text.strip() == ONE.strip()
    assert_pdf(html.with_suffix(".pdf"), expected["verdict"])
    # nothing outside the file: no script, no link, every src a data: URL
    source = html.read_text()
    for outside in ("<script", "<link", 'src="http', "url("):
        assert outside not in source


@pytest.mark.slow  # 85 s in the full suite on the loaded 2-core machine (load ~7)
@needs_browser
def test_report_of_a_sweep(driver, sweep):
    html, expected = sweep
    directory = html.parent
    page = open_page(driver, html)
    assert page.execute_script("return document.body.dataset.reportKind") == "sweep"
    manifest = json.loads((directory / "sweep.json").read_text())
    kept = sorted(p.stem for p in directory.glob("hslm_*.nc"))
    assert kept  # histories = "governing" keeps the governing cases' files
    expected_figures = ["figure-sweep_envelope"] + [f"figure-case{k}-deck_histories" for k in range(1, len(kept) + 1)]
    assert_figures_rendered(page, expected_figures)
    for tid in ("model", "modes", "inputs", "checks", "resonance-speeds", "summary", "governing",
                "statistics-deck_acceleration", "statistics-deck_displacement"):
        assert table(page, tid), tid
    assert_checks_equal(page, expected)
    assert_modes(page)
    hashes = {r[0]["text"]: r[1]["text"] for r in table(page, "inputs")}
    assert hashes["scenario text"] == manifest["scenario_sha256"]
    # resonance speeds: v_i = f0 D / i for each train's D, f0 of beam theory (0.5 % as above)
    shown = sorted(float(r[1]["data"]["value"]) for r in table(page, "resonance-speeds"))
    orders = sorted(int(r[0]["text"]) for r in table(page, "resonance-speeds"))
    want = sorted(beam_f1() * d / i for d in HSLM_D.values() for i in sorted(set(orders)))
    np.testing.assert_allclose(shown, want, rtol=5e-3)
    # the statistics' value per speed: the largest peak over the trains in sweep.json (one sample each)
    for name in ("deck_acceleration", "deck_displacement"):
        rows = table(page, f"statistics-{name}")
        for row in rows:
            kmh = float(row[0]["text"])
            peaks = [(e["peaks"][name], e["train"]) for e in manifest["cases"].values()
                     if abs(e["speed"] * 3.6 - kmh) < 1e-6]
            value, train = max(peaks)
            assert float(row[1]["data"]["value"]) == value
            assert row[6]["text"] == train
    # the governing cases' table names the kept files
    governing = table(page, "governing")
    assert {r[3]["text"] for r in governing} <= {f"{stem}.nc" for stem in kept}
    assert_pdf(html.with_suffix(".pdf"), expected["verdict"])


def test_pdf_without_a_browser_exits_2_naming_what_to_install(tmp_path):
    """No browser: --pdf is an input problem (exit 2) that names the Debian package; nothing is
    written. (Runs without a browser too: TRAINBRIDGE_BROWSER names one that does not exist.)"""
    results = tmp_path / "x.nc"
    results.write_bytes(b"not read: the browser is looked for first")
    env = {**os.environ, "TRAINBRIDGE_BROWSER": str(tmp_path / "no-such-browser")}
    done = cli("report", results, "--pdf", env=env)
    assert done.returncode == 2, done.stderr
    assert "apt-get install chromium" in done.stderr and "TRAINBRIDGE_BROWSER" in done.stderr
    assert not list(tmp_path.glob("*.html")) and not list(tmp_path.glob("*.pdf"))


@pytest.mark.slow  # 15 s in the full suite on the loaded 2-core machine (load ~7)
def test_bad_inputs_exit_2(tmp_path):
    """A missing path, a file that is not a results file, an output that is not .html: exit 2
    with a message naming the file."""
    done = cli("report", tmp_path / "missing.nc")
    assert done.returncode == 2 and "missing.nc" in done.stderr
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"junk")
    done = cli("report", junk)
    assert done.returncode == 2 and "junk.nc" in done.stderr
    done = cli("report", junk, "-o", tmp_path / "report.txt")
    assert done.returncode == 2 and "report.txt" in done.stderr
    empty = tmp_path / "empty-dir"
    empty.mkdir()
    done = cli("report", empty)
    assert done.returncode == 2 and "sweep.json" in done.stderr
    (empty / "sweep.json").write_text("{}")
    (empty / "envelope.nc").write_bytes(b"junk")
    done = cli("report", empty / "envelope.nc")  # a file of a sweep: the directory is meant
    assert done.returncode == 2 and f"trainbridge report {empty}" in done.stderr


@pytest.mark.slow  # 18 s in the full suite on the loaded 2-core machine (load ~7)
def test_report_of_a_python_api_result_says_what_it_does_not_know(tmp_path):
    """A result of the Python API records no scenario: the report takes the model from the run's
    metadata (spans and frequencies as recorded), says the damping is not known, shows the
    metadata with its hash, and its checks table is still that of check_result. (No browser: the
    HTML is read with the standard library's parser.)"""
    from html.parser import HTMLParser

    from cases import light_girder
    import trainbridge as tb
    from trainbridge.indices import check_result
    from trainbridge.report import build_report, render_html

    bridge = light_girder(12e3)
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")], name="one car")
    result = tb.simulate(bridge, train, 250 / 3.6, approach=5.0, tail=0.2, record_nodes=[4, 8, 12],
                         floor_points=[[0.0, 0.0]])
    result.metadata.pop("scenario", None)
    path = result.save(tmp_path / "api.nc")
    content = build_report(path)
    assert content.kind == "result" and content.check.as_dict() == check_result(result).as_dict()

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.tables, self.current, self.text = {}, None, []

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.current = dict(attrs)["id"]
                self.tables[self.current] = []
            elif tag == "tr" and self.current:
                self.tables[self.current].append([])
            elif tag == "td":
                self.text = []

        def handle_endtag(self, tag):
            if tag == "td" and self.current:
                self.tables[self.current][-1].append("".join(self.text))
            elif tag == "table":
                self.current = None

        def handle_data(self, data):
            self.text.append(data)

    parser = Cells()
    parser.feed(render_html(content))
    facts = {row[0]: row[1] for row in parser.tables["model"] if row}
    spans = result.metadata["bridge_info"]["spans"]
    assert facts["spans"].startswith(f"span 1: {spans[0][0]:.4g}–{spans[0][1]:.4g} m")
    modes = [row for row in parser.tables["modes"] if row]
    recorded = result.metadata["bridge_info"]["frequencies"]
    assert [float(r[1]) for r in modes] == pytest.approx(recorded[:len(modes)], rel=5e-4)  # shown to 4 digits
    assert all(r[3] == "–" for r in modes)  # the damping is not known, not 0
    inputs = {row[0]: row[1] for row in parser.tables["inputs"] if row}
    assert len(inputs["run metadata (canonical JSON)"]) == 64

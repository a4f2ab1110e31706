"""Sweeps compute exactly the scenario their manifest records, on a real Dask cluster.

A long-lived Dask ``LocalCluster`` (one worker process, started once for the module, in its own
working directory) runs sweeps of a small Biggs sprung-mass scenario (25 m beam, 10 elements,
2 ms; its vehicle in a train file next to it): edits of the scenario and of its train file between
sweeps and while a sweep starts, a resume over a case of another content, a relative ``-o``, an
HTTP address and a TLS cluster made with ``openssl``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from tolerances import ROUND_OFF

distributed = pytest.importorskip("distributed")

from trainbridge.cli import EXIT_CASES_FAILED, main  # noqa: E402
from trainbridge.sweep import cases as sweep_cases  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
SPEEDS = "90,110"


def _scenario(directory: Path) -> Path:
    """The cheap Biggs scenario (about 0.1 s a case) with its train file, in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    shutil.copy(EXAMPLES / "biggs_vehicle.toml", directory / "biggs_vehicle.toml")
    text = (EXAMPLES / "biggs_sprung_mass.toml").read_text()
    for old, new in (("elements_per_span = 40", "elements_per_span = 10"), ('dt = "0.2 ms"', 'dt = "2 ms"'),
                     ("record_nodes = [20]", "record_nodes = [5]"), ('format = "npz"', 'format = "netcdf"')):
        assert old in text
        text = text.replace(old, new)
    path = directory / "biggs_sprung_mass.toml"
    path.write_text(text)
    return path


def _edit_scenario(path: Path) -> None:
    """A stiffer beam: every peak changes (E 2.87e9 -> 4.0e9 Pa)."""
    text = path.read_text()
    assert "E = 2.87e9" in text
    path.write_text(text.replace("E = 2.87e9", "E = 4.0e9"))


def _edit_train(directory: Path) -> None:
    """A heavier sprung mass in the train file (5750 -> 9000 kg)."""
    path = directory / "biggs_vehicle.toml"
    text = path.read_text()
    assert "sprung_mass = [5750.0]" in text
    path.write_text(text.replace("sprung_mass = [5750.0]", "sprung_mass = [9000.0]"))


def _manifest(out: Path) -> dict:
    return json.loads((out / "sweep.json").read_text())


def _peak(out: Path, stem: str = "v0110.00kmh", name: str = "deck_displacement") -> float:
    return float(_manifest(out)["cases"][stem]["peaks"][name])


def _sweep(scenario: Path, out: Path, *extra: str, speeds: str = SPEEDS) -> int:
    return main(["sweep", str(scenario), "--speeds", speeds, "--histories", "none", "-o", str(out), "-q", *extra])


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """One Dask worker process for the whole module (as a cluster that outlives sweeps), started
    in a working directory of its own."""
    home = tmp_path_factory.mktemp("dask-worker-home")
    before = os.getcwd()
    os.chdir(home)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                          dashboard_address=None, worker_dashboard_address=None) as made:
                os.chdir(before)
                yield made
    finally:
        os.chdir(before)


@pytest.mark.slow  # 9 s in the full suite on the loaded 2-core machine (load ~7)
def test_an_edit_between_two_sweeps_on_one_cluster_is_computed(cluster, tmp_path):
    """Dask workers cached the scenario by path for their whole life: a sweep started after the
    scenario file was edited was computed with the old content under the new hash. The second
    sweep on the same worker gives the peaks of a local-pool run of the edited file, not those of
    the first sweep."""
    scenario = _scenario(tmp_path / "s")
    address = cluster.scheduler_address
    assert _sweep(scenario, tmp_path / "first", "--scheduler", address, speeds="110") == 0
    _edit_scenario(scenario)
    assert _sweep(scenario, tmp_path / "edited", "--scheduler", address, speeds="110") == 0
    assert _sweep(scenario, tmp_path / "edited-local", "--workers", "1", speeds="110") == 0
    first, edited, local = (_peak(tmp_path / d) for d in ("first", "edited", "edited-local"))
    assert abs(edited - first) > 0.05 * abs(first)  # the edit matters
    assert edited == pytest.approx(local, rel=1e-9)
    for out in ("first", "edited"):  # each case records the content the manifest records
        manifest = _manifest(tmp_path / out)
        assert {e["content_sha256"] for e in manifest["cases"].values()} == {manifest["content_sha256"]}


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_train_file_edit_between_two_sweeps_on_one_cluster_is_computed(cluster, tmp_path):
    """Ship the hashes of every file the scenario reads (here its train file): a sweep on the same
    long-lived worker after the train file was edited gives the peaks of a local-pool run of the
    edited file, not the old train's."""
    scenario = _scenario(tmp_path / "s")
    address = cluster.scheduler_address
    assert _sweep(scenario, tmp_path / "first", "--scheduler", address, speeds="110") == 0
    _edit_train(scenario.parent)
    assert _sweep(scenario, tmp_path / "train", "--scheduler", address, speeds="110") == 0
    assert _sweep(scenario, tmp_path / "train-local", "--workers", "1", speeds="110") == 0
    first, heavier, heavier_local = (_peak(tmp_path / d) for d in ("first", "train", "train-local"))
    assert abs(heavier - first) > 0.05 * abs(first)
    assert heavier == pytest.approx(heavier_local, rel=1e-9)
    assert _manifest(tmp_path / "train")["cases"]["v0110.00kmh"]["input_sha256"] != \
        _manifest(tmp_path / "first")["cases"]["v0110.00kmh"]["input_sha256"]


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_an_edit_while_the_sweep_starts_mixes_nothing(cluster, tmp_path, monkeypatch):
    """Editing the scenario while a sweep starts mixed contents (the workers re-read the file,
    their cases stored under the original hash): the scenario edited right after the sweep read
    it gives every case the original content's hash and peaks; a train file edited then is
    refused by the workers, naming the file, and never used."""
    scenario = _scenario(tmp_path / "s")
    assert _sweep(scenario, tmp_path / "reference", "--workers", "1") == 0
    real_open = sweep_cases.open_manifest
    edits = []

    def open_then_edit(directory, loaded):
        manifest = real_open(directory, loaded)
        edits.pop()()  # the file changes once the sweep has read and hashed it
        return manifest

    monkeypatch.setattr(sweep_cases, "open_manifest", open_then_edit)
    edits.append(lambda: _edit_scenario(scenario))
    assert _sweep(scenario, tmp_path / "during", "--scheduler", cluster.scheduler_address) == 0
    manifest = _manifest(tmp_path / "during")
    assert {e["content_sha256"] for e in manifest["cases"].values()} == {manifest["content_sha256"]}
    assert _peak(tmp_path / "during") == pytest.approx(_peak(tmp_path / "reference"), rel=1e-9)

    edits.append(lambda: _edit_train(scenario.parent))
    assert _sweep(scenario, tmp_path / "train", "--scheduler", cluster.scheduler_address) == EXIT_CASES_FAILED
    cases = _manifest(tmp_path / "train")["cases"]
    assert cases and all(e["status"] == "failed" for e in cases.values())
    assert all("biggs_vehicle.toml" in e["message"] and "changed since the sweep started" in e["message"]
               and e["exit_code"] == 2 for e in cases.values())


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
def test_resume_recomputes_a_case_of_another_content(tmp_path, recwarn):
    """A resume used cases computed from another content beside the manifest's: a finished case
    whose recorded content hash differs from the manifest's is not used; it is computed again and
    the sweep says so."""
    from trainbridge.sweep import run_sweep

    scenario = _scenario(tmp_path / "s")
    out = tmp_path / "out"
    run_sweep(scenario, out, speeds=[90 / 3.6, 110 / 3.6], workers=1, histories="none")
    manifest = _manifest(out)
    good = manifest["cases"]["v0110.00kmh"]["peaks"]["deck_displacement"]
    manifest["cases"]["v0110.00kmh"]["content_sha256"] = "0" * 64
    manifest["cases"]["v0110.00kmh"]["peaks"]["deck_displacement"] = 1e9  # what the other content gave
    (out / "sweep.json").write_text(json.dumps(manifest))
    with pytest.warns(Warning, match="another content"):
        summary = run_sweep(scenario, out, speeds=[90 / 3.6, 110 / 3.6], workers=1, histories="none")
    assert len(summary.recomputed) == 1 and "110" in summary.recomputed[0]
    assert (summary.computed, summary.skipped) == (1, 1)
    entry = _manifest(out)["cases"]["v0110.00kmh"]
    assert entry["content_sha256"] == manifest["content_sha256"]
    assert entry["peaks"]["deck_displacement"] == pytest.approx(good, rel=ROUND_OFF)


@pytest.mark.slow  # 11 s in the full suite on the loaded 2-core machine (load ~7)
def test_resume_recomputes_a_results_file_of_another_content(tmp_path, recwarn):
    """Resume added cases of the original content beside the edited ones: a results file without
    its manifest entry (a sweep killed between the two) counts as finished only when the scenario
    it records has the manifest's content; another content's file is not used (computed again)."""
    from trainbridge.sweep import run_sweep

    scenario = _scenario(tmp_path / "s")
    speeds = [90 / 3.6, 110 / 3.6]
    run_sweep(scenario, tmp_path / "out", speeds=speeds, workers=1, histories="all")
    other = _scenario(tmp_path / "other")
    _edit_scenario(other)
    run_sweep(other, tmp_path / "edited", speeds=speeds, workers=1, histories="all")
    manifest = _manifest(tmp_path / "out")
    good = manifest["cases"]["v0110.00kmh"]["peaks"]["deck_displacement"]
    del manifest["cases"]["v0110.00kmh"], manifest["cases"]["v0090.00kmh"]  # killed before these entries
    (tmp_path / "out" / "sweep.json").write_text(json.dumps(manifest))
    shutil.copy(tmp_path / "edited" / "v0110.00kmh.nc", tmp_path / "out" / "v0110.00kmh.nc")
    with pytest.warns(Warning, match="another content"):
        summary = run_sweep(scenario, tmp_path / "out", speeds=speeds, workers=1, histories="all")
    assert (summary.computed, summary.skipped, len(summary.recomputed)) == (1, 1, 1)  # 90 km/h: its own file
    entry = _manifest(tmp_path / "out")["cases"]["v0110.00kmh"]
    assert entry["peaks"]["deck_displacement"] == pytest.approx(good, rel=ROUND_OFF)


def test_relative_output_directory_on_dask(cluster, tmp_path, monkeypatch):
    """Dask with a relative -o: paths were resolved against each worker's working directory
    (every case failed). Here the worker's directory is another one: the files land under ours."""
    scenario = _scenario(tmp_path / "s")
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(scenario), "--speeds", SPEEDS, "--histories", "all", "-o", "rel",
                 "--scheduler", cluster.scheduler_address, "-q"]) == 0
    assert sorted(p.name for p in (tmp_path / "rel").glob("v*.nc")) == ["v0090.00kmh.nc", "v0110.00kmh.nc"]
    assert all(e["status"] == "done" for e in _manifest(tmp_path / "rel")["cases"].values())


def test_dashboard_address_fails_fast_and_creates_nothing(tmp_path, capsys):
    """An unsupported scheduler address (the dashboard's http:// URL) gave the right one-line
    error, then a 32 s stall and a traceback from Client.__del__, and sweep.json and the lock were
    created before the address was checked: exit 2 within seconds, nothing created, no traceback
    (the command run as a process, so that a traceback at its exit would show)."""
    scenario = _scenario(tmp_path / "s")
    out = tmp_path / "out"
    argv = ["sweep", str(scenario), "--speeds", SPEEDS, "--scheduler", "http://127.0.0.1:8787", "-o", str(out), "-q"]
    t0 = time.monotonic()
    assert main(argv) == 2
    assert time.monotonic() - t0 < 5.0
    assert "dashboard" in capsys.readouterr().err
    assert not out.exists()
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "trainbridge", *argv], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert time.monotonic() - t0 < 30.0  # the stall alone was 32 s (the machine's cores are shared)
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
    assert "--scheduler 'http://127.0.0.1:8787'" in done.stderr and "dashboard" in done.stderr
    assert not out.exists()


# ------------------------------------------------------------------------------------------- TLS
def _certificates(directory: Path) -> dict[str, Path]:
    """A certificate authority and one certificate it signed (for the scheduler, the worker and
    the client), made with openssl; skipped when openssl is not there."""
    openssl = shutil.which("openssl")
    if openssl is None:
        pytest.skip("openssl is not installed: no certificates for a TLS cluster")
    d = directory
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    steps = [[openssl, "req", "-x509", *ec, "-keyout", d / "ca.key", "-out", d / "ca.pem", "-days", "1",
              "-subj", "/CN=trainbridge test CA"],
             [openssl, "req", *ec, "-keyout", d / "node.key", "-out", d / "node.csr", "-subj", "/CN=localhost"],
             [openssl, "x509", "-req", "-in", d / "node.csr", "-CA", d / "ca.pem", "-CAkey", d / "ca.key",
              "-CAcreateserial", "-out", d / "node.pem", "-days", "1"]]
    for step in steps:
        subprocess.run([str(a) for a in step], check=True, capture_output=True, timeout=60)
    return {"ca": d / "ca.pem", "cert": d / "node.pem", "key": d / "node.key"}


def _without_dask_tls() -> dict:
    return {k: v for k, v in os.environ.items() if not k.startswith("DASK_DISTRIBUTED__COMM__TLS")}


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_tls_cluster_with_the_tls_options(tmp_path):
    """Dask: accept Dask's TLS security for clusters that are not private. A real TLS
    LocalCluster (certificates by openssl, encryption required) runs the sweep given
    --tls-ca-file/--tls-cert/--tls-key; without certificates, or certificates for a tcp:// address,
    exit 2 at once."""
    from distributed.security import Security

    pem = _certificates(tmp_path)
    files = dict(tls_ca_file=str(pem["ca"]), require_encryption=True)
    for role in ("scheduler", "worker", "client"):
        files[f"tls_{role}_cert"], files[f"tls_{role}_key"] = str(pem["cert"]), str(pem["key"])
    scenario = _scenario(tmp_path / "s")
    options = ["--tls-ca-file", str(pem["ca"]), "--tls-cert", str(pem["cert"]), "--tls-key", str(pem["key"])]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://",
                                      security=Security(**files), dashboard_address=None) as tls:
            assert tls.scheduler_address.startswith("tls://")
            assert _sweep(scenario, tmp_path / "tls", "--scheduler", tls.scheduler_address, *options) == 0
            t0 = time.monotonic()  # no certificates: said at once, no 32 s stall or traceback at exit
            done = subprocess.run([sys.executable, "-m", "trainbridge", "sweep", str(scenario), "--speeds", SPEEDS,
                                   "--scheduler", tls.scheduler_address, "-o", str(tmp_path / "none"), "-q"],
                                  capture_output=True, text=True, timeout=120, env=_without_dask_tls())
            assert done.returncode == 2 and "needs this client's certificates" in done.stderr, done.stderr
            assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
            assert time.monotonic() - t0 < 30.0 and not (tmp_path / "none").exists()
    assert all(e["status"] == "done" for e in _manifest(tmp_path / "tls")["cases"].values())
    assert _sweep(scenario, tmp_path / "tcp", "--scheduler", "tcp://127.0.0.1:1", *options) == 2
    assert not (tmp_path / "tcp").exists()
    assert _sweep(scenario, tmp_path / "half", "--scheduler", "tls://127.0.0.1:1",
                  "--tls-cert", str(pem["cert"])) == 2  # no certificate authority: said, not tried
    assert _sweep(scenario, tmp_path / "local", *options) == 2  # certificates without a scheduler: refused
    assert not (tmp_path / "local").exists()

"""The command as a new user meets it: optional extras, the library listing, the README's claims."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from trainbridge.cli import main

from cli.test_cli import _biggs_copy as _biggs  # the Biggs scenario in a clean directory, NetCDF output

ROOT = Path(__file__).resolve().parents[2]


def test_plot_without_matplotlib_names_the_extra(tmp_path):
    """`trainbridge plot` without matplotlib is a missing optional dependency, not a bug: exit 2
    and the extra to install (it said "this is a bug" and exited 70). matplotlib is hidden in a
    fresh interpreter by ``sys.modules['matplotlib'] = None`` (import then raises ImportError)."""
    scenario = _biggs(tmp_path)
    results = tmp_path / "biggs.nc"
    assert main(["run", str(scenario), "-o", str(results), "-q"]) == 0
    code = ("import sys; sys.modules['matplotlib'] = None; from trainbridge.cli import main; "
            f"sys.exit(main(['plot', {str(results)!r}, '-o', {str(tmp_path / 'fig')!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2, done.stderr
    assert "pip install 'trainbridge[plot]'" in done.stderr
    assert "bug" not in done.stderr
    assert not (tmp_path / "fig").exists()


@pytest.mark.parametrize("module, extra", [("matplotlib.pyplot", "plot"), ("distributed", "dask"),
                                           ("openseespy.opensees", "opensees")])
def test_missing_optional_modules_map_to_their_extra(module, extra):
    """Every optional dependency of pyproject.toml maps to the extra that installs it (exit 2)."""
    import tomllib

    from trainbridge.cli import EXIT_INPUT, classify

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert extra in extras
    code, message = classify(ModuleNotFoundError(f"No module named {module!r}", name=module))
    assert code == EXIT_INPUT and f"trainbridge[{extra}]" in message
    code, _ = classify(ModuleNotFoundError("No module named 'nonexistent_dep'", name="nonexistent_dep"))
    assert code == 70  # a module the package needs and does not have stays a bug


def test_license_is_shipped_with_the_metadata(tmp_path):
    """The BSD-3-Clause of the metadata is a LICENSE file that the wheel and sdist carry
    (PEP 639 ``license-files``)."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "BSD-3-Clause"
    assert project["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert "BSD 3-Clause License" in text and "the trainbridge developers" in text
    pytest.importorskip("scikit_build_core")  # the build backend writes the wheel's metadata
    code = ("import sys; from scikit_build_core import build; "
            "print(build.prepare_metadata_for_build_wheel(sys.argv[1]))")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    info = tmp_path / done.stdout.strip().splitlines()[-1]
    metadata = (info / "METADATA").read_text()
    assert "License-Expression: BSD-3-Clause" in metadata and "License-File: LICENSE" in metadata
    assert (info / "licenses" / "LICENSE").read_text() == text


# ------------------------------------------------------------------------------------- list
def test_list_shows_every_library_entry_with_its_sources(capsys):
    """`trainbridge list` names every library train, vehicle and spectrum (the lists the package
    itself uses: library.train_names(), vehicle_names(), SPECTRUM_NAMES), each with at least one
    source, and the text fits 100 columns."""
    from trainbridge import library
    from trainbridge.irregularity.spectra import SPECTRUM_NAMES

    assert main(["list", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    expected = {"trains": library.train_names(), "vehicles": library.vehicle_names(),
                "spectra": list(SPECTRUM_NAMES)}
    for kind, names in expected.items():
        assert [e["name"] for e in data[kind]] == names
        assert all(e["sources"] and all(s.strip() for s in e["sources"]) for e in data[kind]), kind
    assert main(["list"]) == 0
    text = capsys.readouterr().out
    assert all(len(line) <= 100 for line in text.splitlines())
    for names in expected.values():
        assert all(f"  {name}:" in text for name in names)


def test_list_of_one_part_and_a_bad_part(capsys):
    assert main(["list", "spectra"]) == 0
    out = capsys.readouterr().out
    assert "german_low" in out and "ice3_8car" not in out
    with pytest.raises(SystemExit) as exit_info:  # a usage error: argparse exits with our code 2
        main(["list", "locomotives"])
    assert exit_info.value.code == 2
    assert "'locomotives': expected trains, vehicles or spectra" in capsys.readouterr().err


# ----------------------------------------------------------------------------------- README
def test_readme_lists_the_library_trains():
    """The trains the README lists are exactly library.train_names() (it listed China Star and
    Pioneer, which are single vehicles, not trains)."""
    import re

    from trainbridge import library

    text = (ROOT / "README.md").read_text()
    block = text[text.index("Library trains:"):text.index("The library also has")]
    assert sorted(re.findall(r"`([a-z0-9_]+)`", block)) == sorted(library.train_names())
    vehicles = text[text.index("The library also has"):]
    vehicles = vehicles[:vehicles.index("\n- ")]  # to the next item of the list
    assert set(re.findall(r"`([a-z0-9_]+)`", vehicles)) <= set(library.vehicle_names())


def test_readme_starts_with_the_one_prerequisite():
    """The README's first command works on a minimal Debian 12, which has no make."""
    text = (ROOT / "README.md").read_text()
    first = text[text.index("```bash\n") + 8:].splitlines()[0]
    assert first.startswith("apt-get update && apt-get install -y make")


# ------------------------------------------------------------------------------------- info
def test_info_estimates_disk_to_the_written_file(tmp_path, capsys):
    """`info` estimates a case's results file from Scenario.memory_estimate (float64 histories):
    the Biggs case's written NetCDF file is within 5 % of it (the estimate leaves out the HDF5
    headers, the metadata and the scenario text, about 0.2 % here), and the run time is estimated
    from a calibration pass (positive, finite)."""
    scenario = _biggs(tmp_path)
    assert main(["info", str(scenario), "--json"]) == 0
    estimates = json.loads(capsys.readouterr().out)["estimates"]
    (case,) = estimates["cases"]
    assert case["n_samples"] == 4501  # 0.9 s crossing (25 m at 100 km/h) at 0.2 ms, both ends included
    assert 0 < case["seconds"] < 3600
    calibration = next(iter(estimates["calibration"].values()))
    assert calibration["bridge_s_per_step"] > 0 and calibration["vehicle_s_per_step"] > 0
    results = tmp_path / "biggs.nc"
    assert main(["run", str(scenario), "-o", str(results), "-q"]) == 0
    assert results.stat().st_size == pytest.approx(case["file_bytes"], rel=0.05)
    assert main(["info", str(scenario)]) == 0
    text = capsys.readouterr().out
    assert "estimates" in text and "results file" in text
    assert all(len(line) <= 100 for line in text.splitlines()[text.splitlines().index(
        "estimates (rough: the machine, its load and the passes needed change them):"):])

"""The committed type stubs of the compiled core (python/trainbridge/_core/*.pyi) are what
pybind11-stubgen generates from the installed ``trainbridge._core``: a change to cpp/bindings
without ``make stubs`` fails here (CI builds the module from the committed sources)."""

import ast
import difflib
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pybind11_stubgen", reason="pybind11-stubgen (the test extra) is not installed")

COMMITTED = Path(__file__).resolve().parents[1] / "python" / "trainbridge" / "_core"


def _stubs(directory: Path) -> dict[str, str]:
    return {p.relative_to(directory).as_posix(): p.read_text(encoding="utf-8")
            for p in sorted(directory.rglob("*.pyi"))}


def test_committed_stubs_are_valid_python():
    stubs = _stubs(COMMITTED)
    assert "__init__.pyi" in stubs
    for name, text in stubs.items():
        ast.parse(text, filename=name)


def test_committed_stubs_match_the_installed_module(tmp_path):
    run = subprocess.run([sys.executable, "-m", "pybind11_stubgen", "--exit-code", "trainbridge._core",
                          "-o", str(tmp_path)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"pybind11-stubgen failed:\n{run.stdout}\n{run.stderr}"
    fresh, committed = _stubs(tmp_path / "trainbridge" / "_core"), _stubs(COMMITTED)
    diff = "".join("".join(difflib.unified_diff(committed.get(name, "").splitlines(True),
                                                fresh.get(name, "").splitlines(True),
                                                f"committed/_core/{name}", f"generated/_core/{name}"))
                   for name in sorted(set(fresh) | set(committed)))
    if diff:
        pytest.fail("python/trainbridge/_core/*.pyi differ from the installed trainbridge._core; run `make stubs` "
                    "and commit the stubs:\n" + diff)

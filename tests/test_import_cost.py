"""What a plain ``import trainbridge`` and the command line's start-up load.

The package resolves its public names on first use (PEP 562), so that a process which only asks
for the version, or a sweep worker which never plots, does not pay for the heavy optional
libraries. These tests look at ``sys.modules`` of a fresh interpreter, not at a clock: a timing
belongs in ``bench/python/bench_startup.py``, where the machine load is stated.
"""

import json
import subprocess
import sys

import pytest

# Libraries that a bare import must not load: each costs 0.1-1 s of start-up and most runs
# never need it (xarray/NetCDF only to read or write files, pydantic only for scenario files,
# matplotlib only for figures).
HEAVY = ("xarray", "pydantic", "matplotlib", "h5py", "netCDF4", "h5netcdf", "pint", "dask", "pandas",
         "scipy.signal", "scipy.stats", "scipy.interpolate", "scipy.linalg")


def _fresh(code: str) -> dict:
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_import_trainbridge_loads_no_heavy_library():
    loaded = _fresh("import json, sys, trainbridge; "
                    f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    assert loaded == [], f"import trainbridge loaded {loaded}"


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_every_public_name_resolves_and_is_listed():
    """Every name of ``__all__`` is reachable as an attribute and by ``from trainbridge import``,
    ``dir()`` lists it, and an unknown name is still an AttributeError."""
    code = """
import json, sys, trainbridge
missing = [n for n in trainbridge.__all__ if getattr(trainbridge, n, None) is None]
not_listed = sorted(set(trainbridge.__all__) - set(dir(trainbridge)))
ns = {}
exec("from trainbridge import " + ", ".join(n for n in trainbridge.__all__ if n != "__version__"), ns)
try:
    trainbridge.no_such_name
    unknown = "resolved"
except AttributeError as err:
    unknown = str(err)
print(json.dumps({"missing": missing, "not_listed": not_listed, "n": len(trainbridge.__all__),
                  "unknown": unknown, "version": trainbridge.__version__,
                  "same": trainbridge.Bridge is sys.modules["trainbridge.bridge"].Bridge
                          and trainbridge.indices is sys.modules["trainbridge.indices"]}))
"""
    out = _fresh(code)
    assert out["missing"] == [] and out["not_listed"] == []
    assert out["n"] > 40  # the public names of the package (about 50): the test saw them all
    assert "no_such_name" in out["unknown"]
    assert out["same"], "a lazy name must be the object its module defines, a submodule the module itself"
    assert out["version"]


@pytest.mark.parametrize("names, allowed", [
    # the builder needs numpy and the compiled core only
    ("Bridge, Section", ()),
    # scenario files are validated by pydantic; no file reader, plotting or signal processing yet
    ("Scenario, load_scenario", ("pydantic",)),
])
def test_importing_a_name_loads_only_what_it_needs(names, allowed):
    loaded = _fresh(f"import json, sys\nfrom trainbridge import {names}\n"
                    f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    assert sorted(loaded) == sorted(allowed)


def test_command_line_start_up_loads_no_numerics():
    """``trainbridge --version`` (and argument parsing of every command) imports neither numpy
    nor a command's module: a command's module is imported when that command runs."""
    code = """
import contextlib, io, json, sys
from trainbridge.cli import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main(["--version"])
print(json.dumps({"code": code, "printed": out.getvalue().strip(),
                  "loaded": [m for m in ("numpy", "trainbridge.cli.commands", "trainbridge._core")
                             + %r if m in sys.modules]}))
""" % (HEAVY,)
    out = _fresh(code)
    assert out["code"] == 0 and out["printed"]
    # the version comes from the compiled core (the one place it is defined)
    assert [m for m in out["loaded"] if m != "trainbridge._core"] == []

"""Process start-up: ``import trainbridge``, ``trainbridge --version`` and ``trainbridge info``, today
against a former commit, measured the same way and interleaved in one run.

Each measurement is the wall time of a fresh interpreter (``subprocess``, ``time.perf_counter``
around it), ``--repeat`` times, median. To run a former commit beside today's without a second
build, its ``python/`` tree is extracted (``git archive``) into a temporary directory, today's is
copied beside it, the compiled core of the installed package is linked into both, and both are run as
``python -S -c "sys.path[:0] = [<tree>, <site-packages>]; ..."`` (``-S``: no site hooks, so the
editable install's finder does not redirect ``trainbridge`` to the working tree; both contenders pay
the same). The installed ``trainbridge`` entry point of today is timed as well (what a user runs).

- ``import``: ``import trainbridge``
- ``version``: ``trainbridge.cli.main(["--version"])``
- ``info``: ``trainbridge.cli.main(["info", SCENARIO])``: start-up, reading and validating the
  scenario, building the bridge and its lowest modes (the work of ``info`` itself is included:
  compare with ``import`` to see the start-up share)
- ``info imports``: the modules ``info`` imports before it reads the file
  (``trainbridge.cli.commands``, ``trainbridge.scenario``)

One untimed run of each first compiles the bytecode of both trees. The machine load
(``os.getloadavg``) is printed before and after.

    python bench/python/bench_startup.py [--before b701c36] [--repeat 5] [--scenario FILE]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SITE = sysconfig.get_paths()["purelib"]


def tree_of(commit: str | None) -> Path:
    """The python/ tree of ``commit`` (None: the working tree) with the installed compiled core
    linked in."""
    where = Path(tempfile.mkdtemp(prefix=f"trainbridge-{commit or 'work'}-"))
    if commit is None:
        shutil.copytree(ROOT / "python", where / "python", ignore=shutil.ignore_patterns("__pycache__"))
    else:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "python"], check=True,
                                 capture_output=True).stdout
        with tarfile.open(fileobj=BytesIO(archive)) as tar:
            tar.extractall(where, filter="data")
    installed = Path(SITE) / "trainbridge"
    for compiled in installed.glob("_core*.so"):
        (where / "python" / "trainbridge" / compiled.name).symlink_to(compiled)
    return where / "python"


def wall(argv: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    run = subprocess.run(argv, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - t0
    if run.returncode != 0:
        raise RuntimeError(f"{argv} failed:\n{run.stderr[-2000:]}")
    return seconds


def isolated(tree: Path, code: str) -> list[str]:
    prelude = f"import sys; sys.path[:0] = [{str(tree)!r}, {SITE!r}]; "
    return [sys.executable, "-S", "-W", "ignore", "-c", prelude + code]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default="b701c36", help="commit to compare with")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scenario", type=Path, default=ROOT / "examples" / "scenarios" / "hslm_15m.toml")
    args = parser.parse_args()
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    trees = {"before": tree_of(args.before), "after": tree_of(None)}
    scenario = str(args.scenario.resolve())
    commands = {
        "import": "import trainbridge",
        "version": "from trainbridge.cli import main; sys.exit(main(['--version']))",
        "info imports": "import trainbridge.cli.commands, trainbridge.scenario",
        "info": f"from trainbridge.cli import main; sys.exit(main(['info', {scenario!r}]))",
    }
    entry_point = Path(sys.executable).with_name("trainbridge")
    print(f"load average at start: {os.getloadavg()}  (2-core machine, shared)")
    times: dict[tuple[str, str], list[float]] = {}
    for code in commands.values():  # untimed: compiles both trees' bytecode
        for tree in trees.values():
            wall(isolated(tree, code), env)
    for _ in range(args.repeat):  # interleaved: each repetition runs every contender once
        for what, code in commands.items():
            for who, tree in trees.items():
                times.setdefault((what, who), []).append(wall(isolated(tree, code), env))
        times.setdefault(("version", "entry point"), []).append(wall([str(entry_point), "--version"], env))
    print(f"{'':<14} {'before ' + args.before + ' [s]':>18} {'after [s]':>10} {'before/after':>13}")
    for what in commands:
        b, a = statistics.median(times[(what, "before")]), statistics.median(times[(what, "after")])
        print(f"{what:<14} {b:>18.3f} {a:>10.3f} {b / a:>13.1f}")
    print(f"{'trainbridge --version (installed entry point, today)':<54} "
          f"{statistics.median(times[('version', 'entry point')]):.3f} s")
    print(f"medians of {args.repeat}; load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    sys.exit(main())

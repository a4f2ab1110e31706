"""A fuzz run over every file kind trainbridge reads, through the command line (the fault
requirement: "a fuzz run over every file kind the package reads ... ends with no exit 70, no
traceback, no hang").

A base set of small, valid files is made once (a scenario of a sprung mass on a 25 m beam with a
coarse step, its train file, a measured profile CSV, a bridge imported as matrices and one from a
modal table, a results file of each format, a finished sweep directory). Each mutation copies the
base into a fresh directory, mutates one file and runs the command that reads it, in this process
(``trainbridge.cli.main([...])``, stdout and stderr captured), with a per-case alarm:

============  ===================================================  ==========================
kind          file                                                 command
============  ===================================================  ==========================
scenario      tiny.toml                                            info, run
train         vehicle.toml                                         run
profile       profile.csv (a measured profile)                     run
axle_table    axles.csv (a train of axles, semicolons, decimal ,)  run
track_parts   defects.toml (piecewise-linear profile, a weld)      info, run
results_le    sections.nc (a results file with load effects)       check
matrices      imported/K.mtx, M.mtx, dofs.csv, nodes.csv, ...      info
modal         modes/frequencies.csv, shapes.csv, nodes.csv         info
results_nc    tiny.nc                                              check, plot (1 in 10)
results_npz   tiny.npz                                             check
manifest      sweep/sweep.json                                     sweep (resume, 1 worker)
dataset       sweep/sweep.nc, sweep/envelope.nc                    check DIR
============  ===================================================  ==========================

Mutators: byte flips, truncation, deletion / duplication of lines, NUL and control bytes, very long
strings (every file); for TOML and JSON, type swaps of a value (string, number, list, table, huge,
negative, NaN, inf, empty), key deletion and injection; for CSV, a cell replaced by text, NaN, inf,
a huge or negative number or nothing, a column dropped; for HDF5/NetCDF and .npz, a variable or an
attribute deleted, retyped (strings), reshaped or filled with NaN.

Outcome of a mutation: the exit code, whether a traceback was printed, the time. A finding is an
exit 70, an exit code the CLI does not define, a traceback, or a hang (no answer in ``--timeout``
seconds). Usage::

    python tests/faults/fuzz.py --n 3000 [--seed 0] [--start 0] [--base DIR] [--kinds scenario,train] [--json out.json]

prints the counts by exit code and file kind and each finding, and exits 1 if there is any. The
cases are a function of the seed and of the base files' bytes (a manifest holds timings and
paths): ``--start K --base WORK/base`` replays cases K .. n-1 of an earlier run on its base files.

A hang is an alarm that interrupted the command wherever it was, in an import too: the process
may then hold a half-imported module (seen: a NameError in asyncio, "xarray has no attribute
backends" in the next case) or a lock taken just before the alarm. The worker process therefore
ends after a hang and the next case runs in a fresh one. A hang records where the alarm landed
(the last frames), the process's CPU seconds against the wall seconds, the load average and the
machine's CPU and I/O stall seconds over the case (``/proc/pressure``): a command that computed
for the whole limit is a hang of its own, one that got a few CPU seconds in it waited for the
machine.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import random
import re
import shutil
import signal
import sys
import tempfile
import time
import tomllib
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "scenarios"
KNOWN_EXIT_CODES = {0, 1, 2, 3, 4, 5, 130}

# ------------------------------------------------------------------------------- the base files
TINY = """\
name = "tiny"
description = "fuzz base: a sprung mass on a 25 m beam"

[bridge]
name = "beam"
spans = [25.0]
elements_per_span = 6
track_type = "ballasted"

[bridge.section]
name = "beam"
E = 2.87e9
nu = 0.25
A = 2.303
Iy = 2.90
Iz = 29.0
J = 2.90
rho = 1000.0
polar_inertia = 3.19e4

[train]
file = "vehicle.toml"

[analysis]
speed_kmh = 100
dt = "2 ms"             # 10 steps per period of the 43 Hz cut-off: the deck acceleration is checked
approach = 0.0
tail = 0.0

[output]
record_nodes = [3]
format = "netcdf"
"""

PROFILED = TINY.replace('name = "tiny"', 'name = "profiled"').replace(
    "[analysis]", '[track]\nprofile = "profile.csv"\nunits = "mm"\n\n[analysis]').replace(
    "approach = 0.0", "approach = 5.0")

IMPORTED = """\
name = "imported"
[bridge]
name = "imported box girders"
track_type = "ballasted"
matrices = { path = "imported", format = "matrix_market" }
[train]
file = "vehicle.toml"
[analysis]
speed_kmh = 200
dt = "5 ms"
[output]
record_nodes = [8]
"""

MODAL = """\
name = "modal"
[bridge]
name = "modal box girders"
track_type = "ballasted"
spans = [["0 m", "32 m"], ["32 m", "64 m"], ["64 m", "96 m"]]
[bridge.modes]
path = "modes"
[[bridge.modes.track_lines]]
nodes = [%s]
eccentricity = "2.5 m"
height = "1.64 m"
half_gauge = "0.75 m"
[train]
file = "vehicle.toml"
[analysis]
speed_kmh = 200
dt = "5 ms"
[output]
record_nodes = [8]
""" % ", ".join(str(k) for k in range(51))

SWEEP = TINY.replace('name = "tiny"', 'name = "swept"').replace("speed_kmh = 100", "speeds_kmh = [100, 120]")

# a train of moving forces from a table of axles, and a track of closed-form parts (a rounded hump
# and a dipped weld on a random sample)
TABLED = TINY.replace('name = "tiny"', 'name = "tabled"').replace('file = "vehicle.toml"', 'file = "axles.csv"')
DEFECTS = TINY.replace('name = "tiny"', 'name = "defects"').replace("[analysis]", """\
[track]
spectrum = "german_low"
seed = 1
[track.profile]
kind = "piecewise_linear"
points = [[5.0, 0.0], [10.0, "5 mm"], [15.0, 0.0]]
radius = 500.0
[[track.defects]]
kind = "dipped_weld"
x = 12.0
depth = 0.002
length = 1.0
rail = "both"

[analysis]""").replace("approach = 0.0", "approach = 5.0")
# a run with load effects: its results file holds load_effect / static_load_effect
SECTIONS = TINY.replace('name = "tiny"', 'name = "sections"').replace(
    'file = "vehicle.toml"', 'file = "axles.csv"').replace(
    "record_nodes = [3]", 'record_nodes = [3]\nsections = ["midspans", "reactions"]')


def axles_csv() -> str:
    return ("Train for the fuzz run\nvehicle;axle;position [m];load [kN]\n"
            "1;1;0,0;170\n1;2;2,5;170\n1;3;15,0;170\n1;4;17,5;170\n2;5;26,4;165,5\n2;6;28,9;165,5\n")


def profile_csv() -> str:
    lines = ["# measured profile (synthetic)", "x [m],z_left [mm],z_right [mm],y_left [mm],y_right [mm]"]
    for k in range(161):
        x = -10.0 + 0.25 * k
        lines.append(f"{x:.2f},{math.sin(x / 3):.4f},{math.cos(x / 4):.4f},{0.5 * math.sin(x / 5):.4f},"
                     f"{0.5 * math.cos(x / 6):.4f}")
    return "\n".join(lines) + "\n"


def make_base(directory: Path) -> Path:
    """The valid files every mutation starts from (runs the tiny scenario and a 2-case sweep)."""

    directory.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(EXAMPLES / "biggs_vehicle.toml", directory / "vehicle.toml")
    (directory / "tiny.toml").write_text(TINY)
    (directory / "profiled.toml").write_text(PROFILED)
    (directory / "profile.csv").write_text(profile_csv())
    (directory / "imported.toml").write_text(IMPORTED)
    (directory / "modal.toml").write_text(MODAL)
    (directory / "swept.toml").write_text(SWEEP)
    (directory / "tabled.toml").write_text(TABLED)
    (directory / "defects.toml").write_text(DEFECTS)
    (directory / "sections.toml").write_text(SECTIONS)
    (directory / "axles.csv").write_text(axles_csv())
    shutil.copytree(EXAMPLES / "box_girder_matrices", directory / "imported")
    shutil.copytree(EXAMPLES / "box_girder_modes", directory / "modes")
    for argv in (["run", "-q", str(directory / "tiny.toml"), "-o", str(directory / "tiny.nc")],
                 ["run", "-q", str(directory / "tiny.toml"), "-o", str(directory / "tiny.npz")],
                 ["run", "-q", str(directory / "sections.toml"), "-o", str(directory / "sections.nc")],
                 ["sweep", "-q", str(directory / "swept.toml"), "-o", str(directory / "sweep"), "--workers", "1"]):
        code, out, err, _ = call(argv, timeout=300)
        if code != 0:
            raise RuntimeError(f"base {argv}: exit {code}\n{err}")
    return directory


# ------------------------------------------------------------------------------------ mutators
NASTY_VALUES = ["", "abc", "\x00", "\x1b[2J", "x" * 100000, "../../etc/passwd", "-rf", "12 furlongs",
                0, -1, 1, 2**63, -(2**63) - 1, 10**30, 1e308, -1e308, 1e-308, 5e-324, float("nan"),
                float("inf"), float("-inf"), -0.0, True, False, [], [1, "a"], [[1]], [float("nan")],
                [0] * 2000, {}, {"x": 1}]


def _json_safe(value):
    return value if not isinstance(value, float) or math.isfinite(value) else str(value)


def flip_bytes(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    for _ in range(rng.choice([1, 2, 8, 64])):
        if b:
            b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
    return bytes(b)


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[:rng.randrange(len(data) + 1)] if data else data


def insert_control(data: bytes, rng: random.Random) -> bytes:
    k = rng.randrange(len(data) + 1)
    return data[:k] + rng.choice([b"\x00", b"\x00" * 50, b"\x1b[2J", b"\x07\x08\x7f", b"\r", b"\xff\xfe"]) + data[k:]


def long_string(data: bytes, rng: random.Random) -> bytes:
    k = rng.randrange(len(data) + 1)
    return data[:k] + rng.choice([b"a", b"9", b"\xf0\x9f\x98\x80", b","]) * rng.choice([1000, 100000]) + data[k:]


def lines_op(data: bytes, rng: random.Random) -> bytes:
    lines = data.splitlines(keepends=True)
    if not lines:
        return data
    k = rng.randrange(len(lines))
    op = rng.choice(["delete", "duplicate", "swap", "empty"])
    if op == "delete":
        del lines[k]
    elif op == "duplicate":
        lines.insert(k, lines[k])
    elif op == "swap":
        j = rng.randrange(len(lines))
        lines[k], lines[j] = lines[j], lines[k]
    else:
        lines[k] = b"\n"
    return b"".join(lines)


BYTE_MUTATORS = [flip_bytes, truncate, insert_control, long_string, lines_op]
TEXT_MUTATORS = BYTE_MUTATORS
BINARY_MUTATORS = [flip_bytes, truncate, insert_control]


def _leaves(tree, prefix=()):
    """(path, value) of every value of a parsed TOML/JSON tree, tables and lists included."""
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield prefix + (key,), value
            yield from _leaves(value, prefix + (key,))
    elif isinstance(tree, list):
        for k, value in enumerate(tree[:20]):
            yield prefix + (k,), value
            yield from _leaves(value, prefix + (k,))


def _parent(tree, path):
    for key in path[:-1]:
        tree = tree[key]
    return tree


def mutate_tree(tree, rng: random.Random):
    """A type swap, deletion or injection at a random place of a parsed TOML/JSON document."""
    leaves = list(_leaves(tree))
    op = rng.choice(["swap", "swap", "swap", "delete", "inject"])
    if not leaves or op == "inject":
        tables = [(), *(p for p, v in leaves if isinstance(v, dict))]
        where = rng.choice(tables)
        target = _parent(tree, where + ("",)) if where else tree
        known = sorted({p[-1] for p, _ in leaves if isinstance(p[-1], str)}) or ["x"]
        key = rng.choice(known + ["unknown_key", "", "\x00", "a" * 300])
        target[key] = rng.choice(NASTY_VALUES)
        return tree
    path, _ = rng.choice(leaves)
    parent = _parent(tree, path)
    if op == "delete":
        del parent[path[-1]]
    else:
        parent[path[-1]] = rng.choice(NASTY_VALUES)
    return tree


_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(key) -> str:
    key = str(key)
    return key if _BARE.match(key) else json.dumps(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON escapes are TOML basic-string escapes
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def dump_toml(tree: dict) -> str:
    """A TOML document of ``tree`` (every key dotted from the root: valid for any nesting)."""
    lines = []

    def walk(node, prefix):
        for key, value in node.items():
            name = prefix + [_toml_key(key)]
            if isinstance(value, dict) and value:
                walk(value, name)
            else:
                lines.append(f"{'.'.join(name)} = {_toml_value(value)}")

    walk(tree, [])
    return "\n".join(lines) + "\n"


def mutate_toml(data: bytes, rng: random.Random) -> bytes:
    tree = tomllib.loads(data.decode())
    return dump_toml(mutate_tree(tree, rng)).encode()


def mutate_json(data: bytes, rng: random.Random) -> bytes:
    tree = json.loads(data.decode())
    tree = mutate_tree(tree, rng)
    return json.dumps(tree, default=str).encode()


CELL_VALUES = ["abc", "nan", "inf", "-inf", "1e308", "-1e308", "-1", "0", "", "1e-320", "ü", "\x00", '"', "9" * 400]


def mutate_csv(data: bytes, rng: random.Random) -> bytes:
    lines = data.decode().splitlines()
    rows = [k for k, line in enumerate(lines) if line and not line.startswith("#")]
    if not rows:
        return data
    k = rng.choice(rows)
    sep = ";" if ";" in lines[k] else ","  # an axle table pasted from a spreadsheet: semicolons
    cells = lines[k].split(sep)
    if rng.random() < 0.2:  # drop a column everywhere
        j = rng.randrange(len(cells))
        lines = [sep.join(c for i, c in enumerate(line.split(sep)) if i != j) if line and not line.startswith("#")
                 else line for line in lines]
    else:
        cells[rng.randrange(len(cells))] = rng.choice(CELL_VALUES)
        lines[k] = sep.join(cells)
    return ("\n".join(lines) + "\n").encode()


def mutate_hdf5(path: Path, rng: random.Random) -> None:
    """Delete, retype, reshape or NaN-fill a variable, or delete / retype an attribute (in place)."""
    import h5py
    import numpy as np

    with h5py.File(path, "r+") as f:
        names = []
        f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
        holders = [f] + [f[n] for n in names]
        op = rng.choice(["delete", "strings", "reshape", "nan", "attr_delete", "attr_swap"])
        if op.startswith("attr"):
            holder = rng.choice([h for h in holders if len(h.attrs)] or [f])
            keys = list(holder.attrs)
            if not keys:
                return
            key = rng.choice(keys)
            if op == "attr_delete":
                del holder.attrs[key]
            else:
                holder.attrs[key] = rng.choice(["\x1b[2Jjunk", np.arange(3.0), 7, np.float64("nan"), "{]", "[1, 2]"])
            return
        # dimension scales cannot be deleted while attached: operate on the data of ordinary ones
        name = rng.choice(names)
        data = f[name]
        shape, attrs = data.shape, dict(data.attrs)
        if op == "delete":
            try:
                del f[name]
            except Exception:
                return
            return
        if op == "strings":
            new = np.full(shape if len(shape) else (), b"1.5", dtype="S3")
        elif op == "reshape":
            new = np.zeros((3, 2, 1))
        else:
            new = np.full(shape, np.nan)
        try:
            del f[name]
            f[name] = new
        except Exception:
            return
        for k, v in attrs.items():
            if k not in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
                with contextlib.suppress(Exception):
                    f[name].attrs[k] = v


def mutate_npz(path: Path, rng: random.Random) -> None:
    import numpy as np

    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    key = rng.choice(sorted(arrays))
    op = rng.choice(["delete", "strings", "reshape", "nan", "inject", "object_json"])
    if op == "delete":
        del arrays[key]
    elif op == "strings":
        arrays[key] = np.full(arrays[key].shape, "1.5")
    elif op == "reshape":
        arrays[key] = np.zeros((3, 2, 1))
    elif op == "nan":
        arrays[key] = np.full(arrays[key].shape, np.nan)
    elif op == "inject":
        arrays["unknown_" + key] = np.arange(4)
    else:
        arrays[key] = np.array(rng.choice(['[1, 2]', '{"a": 1}', "\x00", '{"format": 99}', "null"]))
    np.savez(path, **arrays)


# ------------------------------------------------------------------------------- the file kinds
# kind -> (files it can mutate, relative to the case directory; structured mutator or None; commands)
def _commands(kind: str, rng: random.Random, d: Path) -> list[str]:
    q = ["-q"]
    if kind == "scenario":
        return ["info", str(d / "tiny.toml")] if rng.random() < 0.5 else \
            ["run", *q, str(d / "tiny.toml"), "-o", str(d / "out.nc")]
    if kind == "train":
        return ["run", *q, str(d / "tiny.toml"), "-o", str(d / "out.npz")]
    if kind == "profile":
        return ["run", *q, str(d / "profiled.toml"), "-o", str(d / "out.npz")]
    if kind == "axle_table":
        return ["run", *q, str(d / "tabled.toml"), "-o", str(d / "out.npz")]
    if kind == "track_parts":
        return ["info", str(d / "defects.toml")] if rng.random() < 0.3 else \
            ["run", *q, str(d / "defects.toml"), "-o", str(d / "out.npz")]
    if kind == "results_load_effects":
        return ["check", str(d / "sections.nc")]
    if kind == "matrices":
        return ["info", str(d / "imported.toml")]
    if kind == "modal":
        return ["info", str(d / "modal.toml")]
    if kind == "results_nc":
        if rng.random() < 0.1:
            return ["plot", str(d / "tiny.nc"), "-o", str(d / "figures")]
        return ["check", str(d / "tiny.nc")]
    if kind == "results_npz":
        return ["check", str(d / "tiny.npz")]
    if kind == "manifest":
        return ["sweep", *q, str(d / "swept.toml"), "-o", str(d / "sweep"), "--workers", "1"]
    if kind == "dataset":
        return ["check", str(d / "sweep")] if rng.random() < 0.7 else ["check", str(d / "sweep" / "envelope.nc")]
    raise KeyError(kind)


KINDS = {
    "scenario": (["tiny.toml"], "toml"),
    "train": (["vehicle.toml"], "toml"),
    "profile": (["profile.csv"], "csv"),
    "axle_table": (["axles.csv"], "csv"),
    "track_parts": (["defects.toml"], "toml"),
    "results_load_effects": (["sections.nc"], "hdf5"),
    "matrices": (["imported/K.mtx", "imported/M.mtx", "imported/C.mtx", "imported/dofs.csv",
                  "imported/nodes.csv", "imported/track_lines.csv"], "csv"),
    "modal": (["modes/frequencies.csv", "modes/shapes.csv", "modes/nodes.csv"], "csv"),
    "results_nc": (["tiny.nc"], "hdf5"),
    "results_npz": (["tiny.npz"], "npz"),
    "manifest": (["sweep/sweep.json"], "json"),
    "dataset": (["sweep/sweep.nc", "sweep/envelope.nc"], "hdf5"),
}
STRUCTURED = {"toml": mutate_toml, "json": mutate_json, "csv": mutate_csv}


def mutate(kind: str, directory: Path, rng: random.Random) -> str:
    """Mutate one file of ``kind`` in ``directory``; the description of what was done."""
    files, style = KINDS[kind]
    name = rng.choice(files)
    path = directory / name
    structured = rng.random() < 0.6
    if style in ("hdf5", "npz"):
        if structured:
            (mutate_hdf5 if style == "hdf5" else mutate_npz)(path, rng)
            return f"{name}: structured"
        mutator = rng.choice(BINARY_MUTATORS)
    elif structured:
        mutator = STRUCTURED[style]
    else:
        mutator = rng.choice(TEXT_MUTATORS)
    data = path.read_bytes()
    try:
        new = mutator(data, rng)
    except (ValueError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        new = flip_bytes(data, rng)
    path.write_bytes(new)
    return f"{name}: {mutator.__name__}"


# ------------------------------------------------------------------------------------- running
class Hang(BaseException):
    """Raised by the alarm: the command did not answer in time (not an Exception: main lets it by)."""


def _alarm(signum, frame):
    raise Hang()


def call(argv: list[str], timeout: float) -> tuple[int | str, str, str, float]:
    """(exit code or "hang"/"escaped", stdout, stderr, seconds) of ``trainbridge ARGV`` in this process;
    for a hang, stderr ends with the last frames the alarm interrupted."""
    from trainbridge.cli import main

    out, err = io.StringIO(), io.StringIO()
    started = time.perf_counter()
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("default")  # every warning shown, as on a fresh command line
                try:
                    code = main(argv)
                except SystemExit as stop:  # argparse
                    code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 2)
    except Hang:
        import traceback

        err.write("the alarm interrupted:\n" + "".join(traceback.format_exc(limit=-HANG_FRAMES)))
        code = "hang"
    except BaseException:  # noqa: BLE001 - anything main let through is a finding
        import traceback

        err.write(traceback.format_exc())
        code = "escaped"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - started


#: The frames of a hang's traceback kept (where the alarm landed).
HANG_FRAMES = 6

#: The worker's exit code after a hang: ended on purpose, the next case in a fresh process.
RESTART = 75

PRESSURE = Path("/proc/pressure")


def machine_state() -> dict:
    """This process's CPU seconds (its children's too), the 1-minute load average and the
    machine's cumulative stall seconds (``/proc/pressure/{cpu,io}``, "some": at least one task
    waited; absent where the kernel has no PSI)."""
    import resource

    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    state = {"cpu": own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime,
             "load": os.getloadavg()[0]}
    for resource_name in ("cpu", "io"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            some = (PRESSURE / resource_name).read_text().splitlines()[0]
            state[f"{resource_name}_stall"] = int(some.rsplit("total=", 1)[1]) / 1e6
    return state


def hang_context(before: dict, after: dict, seconds: float) -> dict:
    """What tells a hang of the command from a wait for the machine: the wall and CPU seconds of
    the case, the load average at its start and end, the machine's stall seconds during it."""
    context = {"wall_seconds": round(seconds, 1), "cpu_seconds": round(after["cpu"] - before["cpu"], 1),
               "load": [round(before["load"], 2), round(after["load"], 2)]}
    for key in ("cpu_stall", "io_stall"):
        if key in before and key in after:
            context[f"{key}_seconds"] = round(after[key] - before[key], 1)
    return context


def describe_hang(context: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in context.items())


def is_finding(code, err: str, out: str) -> bool:
    return code not in KNOWN_EXIT_CODES or "Traceback" in err or "Traceback" in out


def run_cases(base: Path, work: Path, first: int, n: int, seed: int, kinds: list[str], timeout: float,
              emit) -> int:
    """Mutations ``first`` .. ``n - 1`` in this process: ``emit({"start": k})`` before each, then
    ``emit(outcome)`` (a process that dies in between names its case). Returns 0, or
    :data:`RESTART` right after a hang (this process is not trusted with another case)."""
    for k in range(first, n):
        kind = kinds[k % len(kinds)]
        rng = random.Random(f"{seed}-{k}")
        case = work / f"case{k}"
        shutil.rmtree(case, ignore_errors=True)
        shutil.copytree(base, case, symlinks=True)
        what = mutate(kind, case, rng)
        argv = _commands(kind, rng, case)
        emit({"start": k, "kind": kind, "mutation": what, "argv": argv[0]})
        before = machine_state()
        code, out, err, took = call(argv, timeout)
        context = hang_context(before, machine_state(), took) if code == "hang" else None
        finding = is_finding(code, err, out)
        if finding:
            keep = work / f"finding{k}"
            if not keep.exists():
                shutil.copytree(case, keep, symlinks=True)
        shutil.rmtree(case, ignore_errors=True)
        outcome = {"case": k, "kind": kind, "mutation": what, "argv": argv[0], "exit": code,
                   "seconds": round(took, 3), "finding": finding, "stderr": err[-3000:] if finding else ""}
        if context is not None:
            outcome["hang"] = context
        emit(outcome)
        if code == "hang":
            return RESTART
    return 0


def _worker(args) -> int:
    """The child process of :func:`run_fuzz`: the outcomes as JSON lines on the file descriptor given."""
    limit_memory(args.memory)
    channel = os.fdopen(args.channel, "w", buffering=1)
    kinds = args.kinds.split(",")

    def emit(record):
        channel.write(json.dumps(record, default=_json_safe) + "\n")
        channel.flush()

    return run_cases(args.base, args.work, args.first, args.n, args.seed, kinds, args.timeout, emit)


def run_fuzz(n: int, seed: int, kinds: list[str] | None = None, timeout: float = 30.0, work: Path | None = None,
             log=None, verbose: bool = False, memory: float = 6.0, start: int = 0, base: Path | None = None) -> dict:
    """Run mutations ``start`` .. ``n - 1`` (the kinds in turn, each mutation from ``seed``) in a
    child process, started again after one that crashes or hangs (it ends itself after an alarm,
    is killed ``timeout`` + 30 s after a case started without an answer); the counts by kind and
    exit code, and the findings. ``base``: the base files of an earlier run (default: made anew)."""
    import subprocess
    import threading

    kinds = kinds or list(KINDS)
    own = work is None
    work = Path(tempfile.mkdtemp(prefix="trainbridge-fuzz-")) if own else work
    counts: dict[str, Counter] = defaultdict(Counter)
    seconds: dict[str, float] = defaultdict(float)
    findings = []
    slowest = [0.0, None]

    def record(outcome):
        kind, code = outcome["kind"], outcome["exit"]
        counts[kind][str(code)] += 1
        seconds[kind] += outcome["seconds"]
        if outcome["seconds"] > slowest[0]:
            slowest[:] = [outcome["seconds"], f"{kind} {outcome['mutation']} {outcome['argv']}"]
        if outcome["finding"]:
            findings.append(outcome)
            if log:
                hang = f" ({describe_hang(outcome['hang'])})" if outcome.get("hang") else ""
                print(f"FINDING case {outcome['case']} {kind} {outcome['mutation']}: {outcome['argv']} exit {code}"
                      f"{hang}\n{outcome['stderr'][-1500:]}", file=log, flush=True)

    try:
        base = make_base(work / "base") if base is None else Path(base).resolve()
        done = start
        while done < n:
            read, write = os.pipe()
            child = subprocess.Popen(
                [sys.executable, __file__, "--_worker", "--channel", str(write), "--base", str(base),
                 "--work", str(work),
                 "--first", str(done), "--n", str(n), "--seed", str(seed), "--kinds", ",".join(kinds),
                 "--timeout", str(timeout), "--memory", str(memory)],
                pass_fds=(write,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            os.close(write)
            lines: list = []
            reader = threading.Thread(target=lambda: lines.extend(os.fdopen(read)), daemon=True)
            reader.start()
            started, seen, current, at_start = time.monotonic(), 0, None, machine_state()
            while True:
                reader.join(0.2)
                while seen < len(lines):
                    message = json.loads(lines[seen])
                    seen += 1
                    if "start" in message:
                        current, started, at_start = message, time.monotonic(), machine_state()
                        if verbose and log:
                            print(f"case {message['start']} {message['kind']} {message['mutation']}: {message['argv']}",
                                  file=log, flush=True)
                    else:
                        record(message)
                        done, current = message["case"] + 1, None
                        if log and done % 100 == 0:
                            print(f"{done}/{n} mutations, {len(findings)} findings", file=log, flush=True)
                if not reader.is_alive():
                    break
                if current is not None and time.monotonic() - started > timeout + 30:
                    child.kill()  # a hang the alarm could not break (in C code)
            code = child.wait()
            if done >= n:
                break
            if current is None and code == RESTART:  # after a hang: the next case in a fresh process
                continue
            # the child died (or was killed) in the middle of a case: that case is a finding
            if current is None:
                raise RuntimeError(f"the fuzz worker ended (exit {code}) between cases at {done}")
            k = current["start"]
            took = time.monotonic() - started
            outcome = {"case": k, "kind": current["kind"], "mutation": current["mutation"], "argv": current["argv"],
                       "exit": "hang" if took > timeout + 30 else f"crash {code}", "seconds": round(took, 3),
                       "finding": True, "stderr": ""}
            if outcome["exit"] == "hang":  # the child's CPU seconds are gone with it: the machine's side only
                outcome["hang"] = {key: value for key, value in hang_context(at_start, machine_state(), took).items()
                                   if key != "cpu_seconds"}
            record(outcome)
            done = k + 1
        return {"n": n, "start": start, "seed": seed, "counts": {k: dict(v) for k, v in counts.items()},
                "seconds": {k: round(v, 1) for k, v in seconds.items()}, "slowest": slowest, "findings": findings}
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)


def limit_memory(gigabytes: float) -> None:
    """Cap this process's address space (a mutation that asks for a huge model fails, not the machine)."""
    import resource

    cap = int(gigabytes * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=300, help="mutations (default 300)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--start", type=int, default=0, help="the first case (replays cases START .. N-1)")
    parser.add_argument("--kinds", help=f"comma list of {', '.join(KINDS)} (default all)")
    parser.add_argument("--timeout", type=float, default=90.0, help="seconds per mutation before it is a hang")
    parser.add_argument("--memory", type=float, default=6.0, help="address-space cap [GiB]")
    parser.add_argument("--work", type=Path, help="keep the files here (and a copy of each finding)")
    parser.add_argument("--json", type=Path, help="write the counts and findings as JSON")
    parser.add_argument("--verbose", action="store_true", help="name each mutation before it runs")
    parser.add_argument("--_worker", action="store_true", help=argparse.SUPPRESS)
    for name in ("--channel", "--first"):
        parser.add_argument(name, type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--base", type=Path, help="the base files of an earlier run (WORK/base), to replay its cases")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if args._worker:
        return _worker(args)
    kinds = [k.strip() for k in args.kinds.split(",")] if args.kinds else None
    if args.work:
        args.work.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    report = run_fuzz(args.n, args.seed, kinds, args.timeout, args.work, log=sys.stderr, verbose=args.verbose,
                      memory=args.memory, start=args.start, base=args.base)
    total = Counter()
    first = f" from case {args.start}" if args.start else ""
    print(f"{args.n - args.start} mutations{first}, seed {args.seed}, {time.perf_counter() - started:.0f} s")
    for kind, counts in report["counts"].items():
        total.update(counts)
        print(f"  {kind:12s} " + ", ".join(f"exit {c}: {m}" for c, m in sorted(counts.items()))
              + f"  ({report['seconds'][kind]} s)")
    print("  all          " + ", ".join(f"exit {c}: {m}" for c, m in sorted(total.items())))
    print(f"slowest: {report['slowest'][0]:.1f} s ({report['slowest'][1]})")
    for f in report["findings"]:
        last = f["stderr"].strip().splitlines()[-1:] or [""]
        hang = f" ({describe_hang(f['hang'])})" if f.get("hang") else ""
        print(f"FINDING case {f['case']} {f['kind']} ({f['mutation']}) {f['argv']}: exit {f['exit']}{hang}: "
              f"{last[0][:300]}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1, default=_json_safe))
    return 1 if report["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())

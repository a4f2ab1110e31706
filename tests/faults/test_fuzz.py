"""The fuzz run of ``tests/faults/fuzz.py`` over every file kind the package reads, a fixed-seed
subset (the fault requirement: "a fuzz run over every file kind the package reads (scenario,
train, model, profile, results, manifest ...) ends with no exit 70, no traceback, no hang").

The full run (``python tests/faults/fuzz.py --n 3000``) prints the counts by exit code and kind.
"""

from __future__ import annotations

import math
import random
import sys
import tomllib
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fuzz  # noqa: E402

#: the kinds in turn; the sweep kinds (a resume, a sweep check: ~1-4 s each) less often than the others
SUBSET_KINDS = ["scenario", "train", "profile", "axle_table", "track_parts", "matrices", "modal", "results_nc",
                "results_npz"] * 3 + ["manifest", "dataset", "results_load_effects"]
SUBSET_N = 300


def test_dump_toml_writes_what_tomllib_reads_back():
    """The harness's TOML writer: every nasty value and nesting it writes reads back as written
    (else a 'type swap' would test the writer, not the reader)."""
    tree = {"a": {"b": {"c": 1}}, "list": [{"x": 1}, {"y": "z"}], "": "empty key", "a b": 2}
    for k, value in enumerate(fuzz.NASTY_VALUES):
        tree.setdefault("t", {})[f"v{k}"] = value
    back = tomllib.loads(fuzz.dump_toml(tree))
    for k, value in enumerate(fuzz.NASTY_VALUES):
        got = back["t"][f"v{k}"]
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(got)
        elif isinstance(value, list) and value and isinstance(value[0], float) and math.isnan(value[0]):
            assert len(got) == 1 and math.isnan(got[0])
        else:
            assert got == value and type(got) is type(value), (value, got)
    assert back["a"] == {"b": {"c": 1}} and back["list"] == [{"x": 1}, {"y": "z"}] and back["a b"] == 2


def test_mutations_change_the_file_and_are_reproducible(tmp_path):
    """Every kind's mutation of a copy changes its file, and the same seed gives the same bytes
    (a finding can be replayed)."""
    base = tmp_path / "base"
    base.mkdir()
    (base / "tiny.toml").write_text(fuzz.TINY)
    (base / "profile.csv").write_text(fuzz.profile_csv())
    outputs = []
    for attempt in range(2):
        case = tmp_path / f"case{attempt}"
        case.mkdir()
        for name in ("tiny.toml", "profile.csv"):
            (case / name).write_bytes((base / name).read_bytes())
        for kind in ("scenario", "profile"):
            fuzz.mutate(kind, case, random.Random(f"7-{kind}"))
        outputs.append([(case / n).read_bytes() for n in ("tiny.toml", "profile.csv")])
    assert outputs[0] == outputs[1]
    assert outputs[0][0] != fuzz.TINY.encode() and outputs[0][1] != fuzz.profile_csv().encode()


@pytest.mark.slow  # 56 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_fixed_seed_subset_of_every_file_kind_gives_no_exit_70_no_traceback_no_hang(tmp_path):
    """300 mutations (seed 0) of every file kind through info, run, check, plot and a sweep resume:
    no exit 70, no exit code the CLI does not define, no traceback, no hang (60 s per case), no
    crash of the process (a child process runs them and is restarted after one)."""
    report = fuzz.run_fuzz(SUBSET_N, seed=0, kinds=SUBSET_KINDS, timeout=60.0, work=tmp_path, memory=6.0)
    assert set(report["counts"]) == set(fuzz.KINDS)  # every kind was mutated
    assert sum(sum(c.values()) for c in report["counts"].values()) == SUBSET_N
    assert all(c.get("2", 0) > 0 for c in report["counts"].values())  # the mutations reach the readers
    summary = [f"case {f['case']} {f['kind']} ({f['mutation']}) {f['argv']}: exit {f['exit']}: "
               f"{(f['stderr'].strip().splitlines() or [''])[-1][:300]}" for f in report["findings"]]
    assert not summary, "\n".join(summary)

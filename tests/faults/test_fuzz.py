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


def test_a_hang_names_where_the_alarm_landed(monkeypatch):
    """A command that does not answer in time is a hang; its stderr names the function the alarm
    interrupted (where it was stuck), and its CPU seconds against its wall seconds are measured."""
    import trainbridge.cli

    def stuck_in_a_loop(argv):
        while True:
            pass

    monkeypatch.setattr(trainbridge.cli, "main", stuck_in_a_loop)
    before = fuzz.machine_state()
    code, _out, err, seconds = fuzz.call(["info"], timeout=0.3)
    context = fuzz.hang_context(before, fuzz.machine_state(), seconds)
    assert code == "hang" and "stuck_in_a_loop" in err
    assert 0.3 <= seconds < 5.0  # the alarm at 0.3 s; 5 s: a loaded machine's delay in answering it
    assert context["wall_seconds"] == round(seconds, 1) and 0.0 <= context["cpu_seconds"] <= seconds + 0.1
    assert len(context["load"]) == 2


def test_the_worker_process_ends_after_a_hang(tmp_path, monkeypatch):
    """After a hang the worker runs no further case: the alarm may have landed in an import (a
    half-imported module: the next case's false exit 70 or InputError) or just after a lock was
    taken (the next case waits for it), so the next case runs in a fresh process (RESTART)."""
    base = tmp_path / "base"
    base.mkdir()
    (base / "tiny.toml").write_text(fuzz.TINY)
    answers = iter([(0, "", "", 0.1), ("hang", "", "the alarm interrupted: ...", 2.0), (0, "", "", 0.1)])
    monkeypatch.setattr(fuzz, "call", lambda argv, timeout: next(answers))
    records = []
    code = fuzz.run_cases(base, tmp_path, 0, 3, seed=1, kinds=["scenario"], timeout=2.0, emit=records.append)
    assert code == fuzz.RESTART
    assert [r.get("start", r.get("case")) for r in records] == [0, 0, 1, 1]  # case 2 not started here
    hang = records[-1]
    assert hang["exit"] == "hang" and hang["finding"] and set(hang["hang"]) >= {"wall_seconds", "cpu_seconds", "load"}
    assert (tmp_path / "finding1" / "tiny.toml").exists()  # the mutated file kept for a replay

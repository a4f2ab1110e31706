"""trainbridge._files.write_atomic, the one atomic write of every file the package writes (results,
figures, reports, tables): the file complete under its final name or not there, the sweep
workers' guard asked before the rename."""

from pathlib import Path

import pytest

from trainbridge import _files, results
from trainbridge.errors import InputError


def test_writes_the_file_and_leaves_nothing_else(tmp_path):
    path = _files.write_atomic(tmp_path / "a.txt", lambda tmp: Path(tmp).write_text("done"), need=4)
    assert path == tmp_path / "a.txt" and path.read_text() == "done"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_the_guard_is_asked_with_the_final_path_before_the_rename(tmp_path, monkeypatch):
    """A guard that refuses (a sweep worker whose sweep is gone): nothing under the final name, no
    temporary file left, the earlier file intact."""
    (tmp_path / "a.txt").write_text("old")
    asked = []

    def refuse(path):
        asked.append(path)
        raise InputError(f"{path}: the sweep no longer holds the lock")

    monkeypatch.setattr(_files, "WRITE_GUARD", refuse)
    with pytest.raises(InputError, match="no longer holds the lock"):
        _files.write_atomic(tmp_path / "a.txt", lambda tmp: Path(tmp).write_text("new"))
    assert asked == [tmp_path / "a.txt"]
    assert (tmp_path / "a.txt").read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_the_results_name_is_the_same_function():
    assert results._write_atomic is _files.write_atomic


def test_a_missing_directory_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        _files.write_atomic(tmp_path / "no" / "a.txt", lambda tmp: Path(tmp).write_text("x"))

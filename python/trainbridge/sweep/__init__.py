"""Sweeps of a scenario over trains x speeds: the cases, their execution (local pool, Dask or
here), resume from the sweep directory, the envelope over speeds and its check.

The submodules: :mod:`.cases` (cases, workers, the lock, :func:`run_sweep`), :mod:`.manifest`
(``sweep.json``), :mod:`.peaks` (a case's peaks, where and when), :mod:`.statistics` (over the
irregularity samples), :mod:`.dataset` (``sweep.nc``), :mod:`.envelope` (``envelope.nc``),
:mod:`.summary` (the per-speed table a person reads), :mod:`.check` (the check of an envelope),
:mod:`.progress` (the bar over the cases).
Names are imported on first use, so that ``import trainbridge.sweep`` costs nothing.
"""

from __future__ import annotations

import importlib

_NAMES = {
    "run_sweep": "cases", "SweepSummary": "cases", "run_one": "cases", "run_case": "cases", "cases_of": "cases",
    "select_case": "cases", "scenario_trains": "cases", "scenario_seeds": "cases", "CONNECT_TIMEOUT": "cases",
    "HISTORIES": "cases", "SOLVERS": "cases", "case_record": "cases", "kernel_applies": "cases",
    "kernel_available": "cases", "write_reference": "cases",
    "SWEEP_DATASET": "dataset", "build_sweep": "dataset", "load_reference": "dataset",
    "case_peaks": "peaks", "sample_statistics": "statistics", "en1990_kn": "statistics",
    "write_sweep_files": "envelope",
    "SUMMARY_CSV": "summary", "summary_table": "summary", "write_summary_csv": "summary",
    "MANIFEST": "manifest",
    "ENVELOPE": "envelope", "build_envelope": "envelope", "combine_envelopes": "envelope",
    "load_envelope": "envelope", "write_envelope": "envelope",
    "check_sweep": "check", "check_envelope": "check",
}


def __getattr__(name: str):
    module = _NAMES.get(name)
    if module is None:
        raise AttributeError(f"module 'trainbridge.sweep' has no attribute {name!r}")
    return getattr(importlib.import_module(f"trainbridge.sweep.{module}"), name)


def __dir__():
    return sorted(list(globals()) + list(_NAMES))


__all__ = sorted(_NAMES)

"""Command-line wiring of sweeps; the logic is the library module :mod:`trainbridge.sweep`
(these names are kept here for the callers of the command-line module)."""

from __future__ import annotations

from trainbridge.sweep.cases import (
    CONNECT_TIMEOUT,
    SweepSummary,
    cases_of,
    run_case,
    run_one,
    run_sweep,
    scenario_trains,
    select_case,
)
from trainbridge.sweep.check import check_envelope, check_sweep
from trainbridge.sweep.envelope import ENVELOPE, build_envelope, combine_envelopes, load_envelope, write_envelope
from trainbridge.sweep.manifest import MANIFEST

__all__ = ["run_one", "cases_of", "select_case", "run_case", "run_sweep", "SweepSummary", "load_envelope",
           "check_sweep", "check_envelope", "combine_envelopes", "write_envelope", "build_envelope",
           "scenario_trains", "CONNECT_TIMEOUT", "MANIFEST", "ENVELOPE"]

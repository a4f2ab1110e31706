"""A sweep with load effects: its cases run on the time-stepping path (the modal kernel's read-outs
are linear in the modal displacements, while section forces need M_e ü_e and the element's share of
the wheel loads), and the sweep dataset and envelope carry φ'_dyn and the EN 1991-2 6.4.6.5(3)
dynamic factor of every case, equal to those of the case run alone (same solver, same index code)."""

from pathlib import Path

import numpy as np
import pytest

from trainbridge.indices import check_result
from trainbridge.results import read_dataset
from trainbridge.scenario import load_scenario
from trainbridge.sweep import run_sweep

from load_effects.test_scenario import BASE  # tests/ is on sys.path (conftest.py)


@pytest.mark.slow  # 15 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_dataset_and_envelope_carry_the_load_effect_indices(tmp_path):
    text = BASE.format(output="load_effects = true", checks="").replace(
        "speed_kmh = 200", "speed_range_kmh = { start = 160, stop = 200, step = 40 }")
    path = Path(tmp_path) / "le.toml"
    path.write_text(text)
    summary = run_sweep(path, tmp_path / "sweep", workers=1, histories="none")
    assert summary.solver == "fe"
    ds = read_dataset(tmp_path / "sweep" / "sweep.nc")
    env = read_dataset(tmp_path / "sweep" / "envelope.nc")
    scenario = load_scenario(path)
    alone = check_result(scenario.run(200 / 3.6))["dynamic_factor"]
    got = ds["dynamic_factor"].sel(train="hslm_a1", sample=0).values
    assert float(got[-1]) == alone.value
    assert np.all(np.isfinite(ds["dynamic_enhancement_bending_moment"].values))
    assert np.array_equal(env["dynamic_factor"].values, ds["dynamic_factor"].max(("train", "sample")).values)
    # the sweep's check: the governing speed's factor against Φ2 of the 20 m span,
    # 1.44 / (sqrt(20) - 0.2) + 0.82 = 1.15707 (EN 1991-2 eq. 6.4)
    row = summary.report["dynamic_factor"]
    assert row.limit == pytest.approx(1.15707, rel=1e-5)
    assert row.value == float(np.nanmax(env["dynamic_factor"].values))

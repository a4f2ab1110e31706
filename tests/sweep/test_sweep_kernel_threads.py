"""The modal kernel of a sweep on the local workers' threads (an HSLM sweep at the speed of
the physics: the kernel's cases are spread over the cores): ``workers=2`` writes the same sweep
dataset, envelopes and summary, bit for bit, as ``workers=1``."""

from __future__ import annotations

import pytest

from trainbridge.results import read_dataset
from trainbridge.sweep import run_sweep

from tests.sweep.test_sweep_dataset import _scenario


@pytest.mark.slow  # 23 s in the full suite on the loaded 2-core machine (load ~7)
def test_kernel_threads_give_the_single_thread_dataset_bit_for_bit(tmp_path, monkeypatch):
    """run_sweep(solver="modal") with 1 and with 2 workers: every variable of sweep.nc and
    envelope.nc the same bytes, summary.csv the same; and the kernel was asked for 2 threads."""
    mf = pytest.importorskip("trainbridge.moving_force", reason="the modal moving-force kernel is not in this build")
    asked = []
    original = mf.moving_force_sweep

    def spy(*args, **kwargs):
        asked.append(kwargs.get("threads", 1))
        return original(*args, **kwargs)

    monkeypatch.setattr(mf, "moving_force_sweep", spy)
    path = _scenario(tmp_path, speeds=(200, 250, 300, 350))
    for workers in (1, 2):
        run_sweep(path, tmp_path / f"w{workers}", solver="modal", workers=workers, histories="none")
    assert asked == [1, 2]
    for name in ("sweep.nc", "envelope.nc"):
        one, two = read_dataset(tmp_path / "w1" / name), read_dataset(tmp_path / "w2" / name)
        assert set(one.variables) == set(two.variables)
        for var in one.variables:
            assert one[var].values.tobytes() == two[var].values.tobytes(), (name, var)
    assert (tmp_path / "w1" / "summary.csv").read_bytes() == (tmp_path / "w2" / "summary.csv").read_bytes()

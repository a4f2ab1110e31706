"""trainbridge._butterworth against scipy.signal: the same low-pass sections and initial
conditions bit for bit, so that a kernel can design its deck-acceleration filter without the
start-up cost of importing scipy.signal (issue 11, process cost) and give the same peaks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from trainbridge import _butterworth

scipy_signal = pytest.importorskip("scipy.signal")


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 6, 8])
def test_sections_and_initial_conditions_equal_scipys_bit_for_bit(order):
    """butter(order, f, fs=..., output="sos") and sosfilt_zi: equal bytes over the EN cut-offs
    (20-200 Hz after the zero-phase design shift) and time steps from 0.1 to 2 ms."""
    rng = np.random.default_rng(11)
    cutoffs = np.concatenate([[30.0, 41.0, 48.6], rng.uniform(5.0, 200.0, 40)])
    for dt in (1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3):
        for cutoff in cutoffs:
            design = cutoff * (math.sqrt(2.0) - 1.0) ** (-1.0 / (2 * order))
            if design >= 0.99 * 0.5 / dt:
                continue
            ours = _butterworth.lowpass_sos(order, design, 1.0 / dt)
            theirs = scipy_signal.butter(order, design, btype="low", fs=1.0 / dt, output="sos")
            assert ours.shape == theirs.shape and ours.tobytes() == theirs.tobytes(), (order, cutoff, dt)
            assert _butterworth.sosfilt_zi(ours).tobytes() == scipy_signal.sosfilt_zi(theirs).tobytes()


def test_a_corner_at_or_above_nyquist_is_refused():
    """A corner the sampling cannot hold is a ValueError, as in scipy (the callers leave the
    record unfiltered before)."""
    with pytest.raises(ValueError, match="fs/2"):
        _butterworth.lowpass_sos(4, 600.0, 1000.0)
    with pytest.raises(ValueError, match="order"):
        _butterworth.lowpass_sos(0, 10.0, 1000.0)


def test_no_scipy_signal_import():
    """Designing the filter does not import scipy.signal (its start-up cost is what is saved)."""
    import subprocess
    import sys

    code = ("import sys; from trainbridge import _butterworth; _butterworth.sosfilt_zi("
            "_butterworth.lowpass_sos(4, 45.8, 1000.0)); print('scipy.signal' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"

"""Models shared by the coupling tests (models under test, not references)."""

import numpy as np

import trainbridge as tb
# The Biggs beam (25 m, EI = 8.323e9 N m², mu = 2303 kg/m; undamped unless a Rayleigh damping ratio
# is given) and the 3 x 32 m PC box girder (R1 values, 2 % Rayleigh damping, 12 t/m of superimposed
# dead load): the package's samples, numbers and sources in docs/samples.md.
from trainbridge.samples import biggs_beam, box_girder_3x32  # noqa: F401  (the coupling tests import them here)


def sine_irregularity(train: tb.Train, speed: float, dt: float, n_steps: int, front0: float) -> np.ndarray:
    """Rail excitation of a smooth made-up track (vertical, cross-level and alignment waves of
    12-31 m), with exact total time derivatives, (n_steps+1, n_wheelsets, 9)."""
    t = dt * np.arange(n_steps + 1)
    x = front0 + speed * t[:, None] - train.axle_positions[None, :]
    e = np.zeros(x.shape + (9,))
    for base, amp, lam, phase in ((0, 2e-3, 31.0, 0.3), (3, 1.5e-3, 17.0, 1.1), (6, 2.5e-3, 12.0, 2.0)):
        k = 2 * np.pi / lam
        e[..., base] = amp * np.sin(k * x + phase)
        e[..., base + 1] = amp * k * speed * np.cos(k * x + phase)
        e[..., base + 2] = -amp * (k * speed) ** 2 * np.sin(k * x + phase)
    return e

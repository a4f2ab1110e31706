"""Plot helper: the Welch PSD of a profile against its target spectrum."""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError
from trainbridge.irregularity.spectra import COMPONENTS, Spectrum, as_spectrum_set


def welch_psd(profile, component: str = "vertical", nperseg: int | None = None):
    """One-sided Welch PSD of a profile component on its analysis grid.

    Returns ``(omega, S)`` in rad/m and m²/(rad/m) (converted from scipy's per-1/m estimate by
    ``S_Ω = S_f / 2π``). Hann window, 50 % overlap, mean removed per segment. The default segment
    is the power of two ≥ 4 λ_max / dx (four Welch bins below the band's lowest frequency), capped
    at the number of samples.
    """
    if component not in COMPONENTS:
        raise InputError(f"unknown component {component!r}; expected one of {', '.join(COMPONENTS)}")
    x = profile.grid()
    values = getattr(profile.evaluate_components(x), component)
    if nperseg is None:
        lam_max = profile.band[1] if profile.band is not None else profile.length / 8
        nperseg = 1 << max(4, math.ceil(math.log2(4.0 * lam_max / profile.dx)))
    nperseg = int(min(nperseg, values.size))
    from scipy import signal  # here, not at import: scipy.signal costs start-up

    f, s_f = signal.welch(values, fs=1.0 / profile.dx, window="hann", nperseg=nperseg,
                          noverlap=nperseg // 2, detrend="constant", scaling="density")
    return 2.0 * math.pi * f[1:], s_f[1:] / (2.0 * math.pi)


def plot_psd_check(profile, spectrum=None, component: str = "vertical", ax=None,
                   nperseg: int | None = None):
    """Plot the sample PSD (Welch) of ``profile`` against the target spectrum, log-log.

    ``spectrum`` is a :class:`~trainbridge.irregularity.Spectrum`, a spectrum set or its name;
    default the spectra the profile was drawn from. Draws the lines "sample (Welch)" and "target
    …", and marks the band edges. Returns the matplotlib Axes (a new figure if ``ax`` is None).
    """
    import matplotlib.pyplot as plt  # lazily: matplotlib is only a test/plot extra

    if spectrum is None:
        spectrum = profile.spectra
    if spectrum is None:
        raise InputError("parameter 'spectrum' is required: the profile carries no target spectra")
    target = spectrum if isinstance(spectrum, Spectrum) else as_spectrum_set(spectrum)[component]
    omega, s_sample = welch_psd(profile, component, nperseg)
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.loglog(omega, s_sample, lw=0.8, label="sample (Welch)")
    if profile.band is not None:
        omega_l, omega_u = 2 * math.pi / profile.band[1], 2 * math.pi / profile.band[0]
    else:  # no band: the overlap of the estimate's range and the spectrum's validity
        lam_lo, lam_hi = target.validity
        omega_l = max(omega[0], 2 * math.pi / lam_hi if math.isfinite(lam_hi) else 0.0)
        omega_u = min(omega[-1], 2 * math.pi / lam_lo if lam_lo > 0 else math.inf)
    grid = np.geomspace(omega_l, omega_u, 400)
    s_target = target.psd(grid)
    ax.loglog(grid, s_target, "k--", lw=1.2, label=f"target {target.name} {target.component}")
    for edge in (omega_l, omega_u):
        ax.axvline(edge, color="0.6", lw=0.6)
    if np.any(s_target > 0):
        # keep the decades that matter in view; the estimate drops by many more outside the band
        positive = s_target[s_target > 0]
        ax.set_ylim(positive.min() * 1e-2, max(positive.max(), s_sample.max()) * 3)
    ax.set_xlabel("spatial circular frequency Ω [rad/m]")
    ax.set_ylabel("one-sided PSD [m²/(rad/m)]")
    ax.set_title(f"{component}: {profile.source}", fontsize=8)
    ax.legend(fontsize=8)
    return ax

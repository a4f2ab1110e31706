"""The one speed range and the one km/h <-> m/s conversion of the package.

The schema (``speed_kmh``, ``speeds_kmh``, ``speed_range_kmh``, ``speed`` with a unit, ...) and
the command line (``run --speed``, ``sweep --speeds``, ``--history-speeds``) take speeds in the
same range, (0, :data:`MAX_SPEED_KMH`] km/h, and convert them by the same function, so that
``speeds_kmh = [150]`` and ``--speeds 150`` give the same float (the same case, the same bits).
Imports nothing heavy: the command line uses it before numpy is loaded.
"""

from __future__ import annotations

import math

#: the fastest speed the package accepts [km/h]: above every train that runs on a bridge today
#: (the record is 574.8 km/h), low enough to catch a unit slip (m/s given as km/h is 3.6 x lower,
#: km/h given as m/s 3.6 x higher: 300 km/h as m/s is 1080 km/h)
MAX_SPEED_KMH = 720.0
#: the same in m/s (exactly 200.0)
MAX_SPEED = MAX_SPEED_KMH / 3.6


def kmh_to_ms(kmh: float) -> float:
    """A speed in km/h as m/s (``kmh / 3.6``, the one conversion used everywhere)."""
    return float(kmh) / 3.6


def ms_to_kmh(speed: float) -> float:
    """A speed in m/s as km/h (``speed * 3.6``)."""
    return float(speed) * 3.6


def speed_in_range_kmh(kmh: float) -> bool:
    """Whether ``kmh`` is a finite speed in (0, :data:`MAX_SPEED_KMH`]."""
    return math.isfinite(kmh) and 0.0 < kmh <= MAX_SPEED_KMH


RANGE_TEXT = f"(0, {MAX_SPEED_KMH:g}] km/h"

__all__ = ["MAX_SPEED_KMH", "MAX_SPEED", "RANGE_TEXT", "kmh_to_ms", "ms_to_kmh", "speed_in_range_kmh"]

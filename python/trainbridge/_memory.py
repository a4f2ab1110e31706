"""The memory guard: a case whose estimate exceeds the memory there is is refused before it runs.

The estimate is :meth:`trainbridge.scenario.Scenario.memory_estimate` (``peak``: the result and the
iteration's working set, as ``trainbridge info`` prints it); the limit is ``[analysis] max_memory``
when given, else the memory available now (``MemAvailable`` of ``/proc/meminfo``: free memory plus
what the kernel can reclaim, the figure ``free`` prints). ``--allow-large`` (``run``, ``sweep``)
skips the guard.
"""

from __future__ import annotations

import os
import re

_UNITS = {"": 1, "b": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "tb": 10**12,
          "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}
_SIZE = re.compile(r"\s*([0-9]+(?:\.[0-9]*)?(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*")


def parse_size(text) -> int:
    """Bytes of ``"64 GB"``, ``"500 MiB"``, ``"2e9"`` or a plain number (ValueError otherwise)."""
    if isinstance(text, bool):
        raise ValueError(f"got {text!r}; expected a size such as '64 GB' or '500 MiB'")
    if isinstance(text, (int, float)):
        value, unit = float(text), ""
    elif isinstance(text, str) and _SIZE.fullmatch(text):
        number, unit = _SIZE.fullmatch(text).groups()
        value = float(number)
    else:
        raise ValueError(f"got {text!r}; expected a size such as '64 GB' or '500 MiB'")
    if unit.lower() not in _UNITS:
        raise ValueError(f"unit {unit!r} unknown in {text!r}; expected one of B, kB, MB, GB, TB, KiB, MiB, GiB, TiB")
    size = value * _UNITS[unit.lower()]
    if not (0 < size < 2**62):
        raise ValueError(f"got {text!r}; expected a positive size below 4 EiB")
    return int(size)


def available_memory() -> int | None:
    """Bytes of memory available now (None when the system does not say)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def size_text(n: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 2**10:.3g} KiB"


__all__ = ["parse_size", "available_memory", "size_text"]

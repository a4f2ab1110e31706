"""Free space on the file system a file is written to: a check before writing and one error for a
full disk (:class:`trainbridge.errors.NoSpaceError`, exit 2 ``no space left on <dir>``), whichever
writer ran out (h5py, numpy, a plain write).

h5py reports a full disk as an ``OSError`` with ``errno`` 28 while it writes data, but as a
``RuntimeError`` whose text holds ``errno = 28`` when the failure comes at close (the metadata
flush); both are recognised here (:func:`is_no_space`).
"""

from __future__ import annotations

import errno
import shutil
from pathlib import Path

from trainbridge.errors import NoSpaceError

#: errno values that mean "the file system takes no more bytes" (EDQUOT: a quota).
_FULL = {errno.ENOSPC} | ({errno.EDQUOT} if hasattr(errno, "EDQUOT") else set())
_FULL_TEXT = ("errno = 28", "No space left on device", "Disk quota exceeded")

#: Bytes kept free beyond the data itself: the HDF5/zip metadata of a results file and the
#: manifest written after it (a few kB each).
MARGIN_BYTES = 1 << 20


def _mb(n: float) -> str:
    return f"{n / 1e6:.3g} MB"


def free_bytes(directory) -> int | None:
    """Bytes a writer may still use on the file system of ``directory`` (None: unknown)."""
    try:
        return shutil.disk_usage(directory).free
    except OSError:
        return None


def check_space(directory, need: int, what) -> None:
    """NoSpaceError naming ``directory`` unless its file system has ``need`` bytes (plus
    :data:`MARGIN_BYTES`) free for writing ``what`` (a path or a description)."""
    free = free_bytes(directory)
    if free is not None and need > 0 and free < need + MARGIN_BYTES:
        raise NoSpaceError(f"no space left on {directory}: writing {Path(str(what)).name} needs about "
                           f"{_mb(need)}, {_mb(free)} free", directory=str(directory))


def is_no_space(err: BaseException) -> bool:
    """True when ``err`` (or an exception it was raised from) is a full disk or quota."""
    seen = 0
    while err is not None and seen < 8:
        if isinstance(err, NoSpaceError):
            return True
        if isinstance(err, OSError) and err.errno in _FULL:
            return True
        if isinstance(err, (OSError, RuntimeError)) and any(t in str(err) for t in _FULL_TEXT):
            return True
        err = err.__cause__ or err.__context__
        seen += 1
    return False


def no_space(directory, what, err: BaseException | None = None) -> NoSpaceError:
    """The NoSpaceError of a write of ``what`` in ``directory`` that ran out of space."""
    free = free_bytes(directory)
    where = f"; {_mb(free)} free" if free is not None else ""
    quota = " (disk quota exceeded)" if isinstance(err, OSError) and err.errno == getattr(errno, "EDQUOT", -1) else ""
    return NoSpaceError(f"no space left on {directory}{quota}: writing {Path(str(what)).name} failed{where}; "
                        "free some space or write elsewhere", directory=str(directory))


def array_bytes(values) -> int:
    """Bytes of the numbers in ``values`` (arrays, scalars; anything else counts 0)."""
    total = 0
    for value in values:
        total += int(getattr(value, "nbytes", 0) or 0)
    return total


__all__ = ["MARGIN_BYTES", "array_bytes", "check_space", "free_bytes", "is_no_space", "no_space"]

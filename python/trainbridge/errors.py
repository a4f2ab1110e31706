"""Exception and warning types of trainbridge.

Every error the package raises on purpose is a :class:`TrainbridgeError`; input problems are also
``ValueError`` and numerical trouble is also ``RuntimeError``, so generic handlers keep working.
The compiled core raises the same classes.
"""

from __future__ import annotations


class TrainbridgeError(Exception):
    """Base class of all trainbridge errors."""


class InputError(TrainbridgeError, ValueError):
    """Bad input: a missing, mistyped, non-physical or inconsistent value.

    The message names the file (when there is one), the key or parameter, and what was expected.
    """


class NoSpaceError(InputError):
    """The file system a file is written to is full (or a quota is reached): the environment's
    fault, not the input's or the package's (exit 2). ``directory`` is where the write went."""

    def __init__(self, message: str, directory: str | None = None):
        super().__init__(message)
        self.directory = directory

    def __reduce__(self):  # crosses process boundaries (sweep workers) with its directory
        return (type(self), (str(self), self.directory))


class SolverError(TrainbridgeError, RuntimeError):
    """Numerical trouble: a singular matrix, a mechanism, NaN, or a diverging iteration."""


class ConvergenceError(SolverError):
    """An iteration did not converge; ``history`` holds what it did."""

    def __init__(self, message: str, history=None):
        super().__init__(message)
        self.history = history


class SubsystemError(SolverError):
    """A subsystem pass failed, or returned what the subsystem boundary refuses (a wrong shape, a
    short history, a non-finite value). ``subsystem`` and ``label`` name the subsystem and the pass
    (e.g. ``"ISI pass 3"``); ``cause`` is the exception raised inside the pass, if any."""

    def __init__(self, message: str, subsystem: str = "", label: str = "", cause: BaseException | None = None):
        super().__init__(message)
        self.subsystem = subsystem
        self.label = label
        self.cause = cause


class TrainbridgeWarning(UserWarning):
    """A non-fatal oddity the user should look at (e.g. a coarse time step)."""


def warn_caller(message: str, category: type[Warning] = TrainbridgeWarning) -> None:
    """Warn with ``message``, attributed to the first caller outside the package (the user's line,
    however deep in the package the warning arises)."""
    import os
    import sys
    import warnings

    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    level, frame = 2, sys._getframe(1)  # stacklevel 2: the caller of this function
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package):
        level, frame = level + 1, frame.f_back
    warnings.warn(message, category, stacklevel=level)


__all__ = ["TrainbridgeError", "InputError", "NoSpaceError", "SolverError", "ConvergenceError", "SubsystemError",
           "TrainbridgeWarning"]

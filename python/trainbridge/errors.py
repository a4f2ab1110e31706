"""Exception and warning types of trainbridge.

Every error the package raises on purpose is a :class:`TrainbridgeError`; input problems are also
``ValueError`` and numerical trouble is also ``RuntimeError``, so generic handlers keep working.
The compiled core raises the same classes.

Each error carries, besides its message, a :attr:`~TrainbridgeError.context` dict of what it is
about, given as keyword arguments where it is raised: ``file`` (a path), ``key`` (a scenario key
path or a parameter name), ``row`` (a table row, from 1), ``step`` (a time step, from 0 as the
arrays count), ``time`` [s], ``track_line`` (an index), ``node``, ``subject`` (what the input is:
``"track"`` an irregularity profile, ``"train"`` a train or train run) ... A handler reads these
instead of parsing the message, whose wording may change::

    try:
        scenario = load_scenario(path)
    except ScenarioError as err:
        print(err.context["key"])      # "bridge.spans[2]"
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator


class TrainbridgeError(Exception):
    """Base class of all trainbridge errors.

    ``TrainbridgeError(message, **context)``: :attr:`context` holds the keyword arguments (``file``,
    ``key``, ``row``, ``step``, ``time``, ``track_line`` ...; those that are None are left out), the
    structured facts of the message; the message itself is unchanged by them.
    """

    def __init__(self, *args, **context):
        super().__init__(*args)
        self.context: dict = {k: v for k, v in context.items() if v is not None}

    def with_context(self, **context) -> "TrainbridgeError":
        """This error, with ``context`` added (the facts a caller knows that the raiser did not,
        e.g. the file); returns the error itself, to ``raise err.with_context(file=path)``."""
        self.context.update({k: v for k, v in context.items() if v is not None})
        return self


class InputError(TrainbridgeError, ValueError):
    """Bad input: a missing, mistyped, non-physical or inconsistent value.

    The message names the file (when there is one), the key or parameter, and what was expected.
    """


class NoSpaceError(InputError):
    """The file system a file is written to is full (or a quota is reached): the environment's
    fault, not the input's or the package's (exit 2). ``directory`` is where the write went."""

    def __init__(self, message: str, directory: str | None = None, **context):
        super().__init__(message, **context)
        self.directory = directory

    def __reduce__(self):  # crosses process boundaries (sweep workers) with its directory and context
        return (type(self), (str(self), self.directory), self.__dict__)


class SolverError(TrainbridgeError, RuntimeError):
    """Numerical trouble: a singular matrix, a mechanism, NaN, or a diverging iteration."""


class ConvergenceError(SolverError):
    """An iteration did not converge; ``history`` holds what it did."""

    def __init__(self, message: str, history=None, **context):
        super().__init__(message, **context)
        self.history = history


class SubsystemError(SolverError):
    """A subsystem pass failed, or returned what the subsystem boundary refuses (a wrong shape, a
    short history, a non-finite value). ``subsystem`` and ``label`` name the subsystem and the pass
    (e.g. ``"ISI pass 3"``); ``cause`` is the exception raised inside the pass, if any."""

    def __init__(self, message: str, subsystem: str = "", label: str = "", cause: BaseException | None = None,
                 **context):
        if cause is not None:  # the facts of the error inside the pass (its step, time ...), then ours
            context = {**getattr(cause, "context", {}), **context}
        super().__init__(message, **context)
        self.subsystem = subsystem
        self.label = label
        self.cause = cause


@contextmanager
def error_context(**context) -> Iterator[None]:
    """``with error_context(file=path): ...``: a :class:`TrainbridgeError` that escapes gets
    ``context`` where it lacks those keys (those that are None are left out): the facts the caller
    knows that the raiser did not, e.g. the file a reader was reading while a helper it calls
    raised. The message is unchanged."""
    try:
        yield
    except TrainbridgeError as err:
        for key, value in context.items():
            if value is not None:
                err.context.setdefault(key, value)
        raise


def json_context(err: BaseException) -> dict:
    """The :attr:`~TrainbridgeError.context` of ``err`` (empty for other exceptions) as JSON values:
    numbers, strings and booleans (numpy scalars as numbers), anything else as its text."""
    import numbers

    out = {}
    for key, value in getattr(err, "context", {}).items():
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            value = int(value)
        elif isinstance(value, numbers.Real) and not isinstance(value, bool):
            value = float(value)
        out[str(key)] = value if isinstance(value, (str, int, float, bool)) else str(value)
    return out


class TrainbridgeWarning(UserWarning):
    """A non-fatal oddity the user should look at (e.g. a coarse time step)."""


def warn_caller(message: str, category: type[Warning] = TrainbridgeWarning) -> None:
    """Warn with ``message``, attributed to the first caller outside the package (the user's line,
    however deep in the package the warning arises)."""
    import os
    import sys
    import types
    import warnings

    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    level = 2  # stacklevel 2: the caller of this function
    frame: types.FrameType | None = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package):
        level, frame = level + 1, frame.f_back
    warnings.warn(message, category, stacklevel=level)


__all__ = ["TrainbridgeError", "InputError", "NoSpaceError", "SolverError", "ConvergenceError", "SubsystemError",
           "TrainbridgeWarning"]

"""The exit codes of the ``trainbridge`` command and the one-line message of an exception.

The table of what each code means is the command's (:mod:`trainbridge.cli`). The codes and
:func:`classify` live here, below the command line, because a sweep gives each failed case the code
and message the command would have given its run (:mod:`trainbridge.sweep.cases`).
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_INPUT = 2
EXIT_NUMERICAL = 3
EXIT_CASES_FAILED = 4
EXIT_CHECK_INCOMPLETE = 5
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130


def classify(err: BaseException) -> tuple[int, str]:
    """Exit code and one-line message of an exception."""
    from trainbridge.errors import InputError, SolverError

    text = str(err).strip() or type(err).__name__
    extra = _missing_extra(err)
    if extra is not None:  # an optional dependency the user has not installed: not a bug
        return EXIT_INPUT, extra
    if isinstance(err, InputError):
        return EXIT_INPUT, text
    if isinstance(err, SolverError):
        return EXIT_NUMERICAL, text
    if isinstance(err, (FileNotFoundError, IsADirectoryError, PermissionError)) and err.filename is None:
        return EXIT_INPUT, text  # e.g. h5py's, without the name: its own message says more than "None"
    if isinstance(err, FileNotFoundError):
        return EXIT_INPUT, f"{err.filename}: no such file"
    if isinstance(err, IsADirectoryError):
        return EXIT_INPUT, f"{err.filename}: is a directory"
    if isinstance(err, PermissionError):
        return EXIT_INPUT, f"{err.filename}: permission denied"
    if isinstance(err, OSError):
        return EXIT_INPUT, f"{getattr(err, 'filename', '') or ''} {err.strerror or text}".strip()
    if isinstance(err, MemoryError):
        return EXIT_NUMERICAL, "out of memory (reduce the model, the run length or the workers)"
    if len(text) > 400:  # e.g. a TypeError quoting whole arrays: the first line says enough
        text = text.splitlines()[0][:400] + " ..."
    return EXIT_INTERNAL, f"{type(err).__name__}: {text}"


# Optional dependencies (top-level module name -> the extra of pyproject.toml that installs it).
OPTIONAL_EXTRAS = {"matplotlib": "plot", "dask": "dask", "distributed": "dask", "openseespy": "opensees",
                   "openpyxl": "excel", "meshio": "vtk"}


def _missing_extra(err: BaseException) -> str | None:
    """The message for an optional dependency that is not installed, else None."""
    if not isinstance(err, ImportError) or not err.name:
        return None
    module = err.name.split(".")[0]
    extra = OPTIONAL_EXTRAS.get(module)
    if extra is None:
        return None
    return (f"this needs {module}, which is not installed; install the extra with "
            f"pip install 'trainbridge[{extra}]' (or .venv/bin/pip install -e '.[{extra}]' in a clone)")


__all__ = ["EXIT_OK", "EXIT_CHECK_FAILED", "EXIT_INPUT", "EXIT_NUMERICAL", "EXIT_CASES_FAILED", "EXIT_CHECK_INCOMPLETE",
           "EXIT_INTERNAL", "EXIT_INTERRUPTED", "OPTIONAL_EXTRAS", "classify"]

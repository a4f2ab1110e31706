"""The files the package is given: regular files only, read with a size cap, and what an error
message or the command line echoes of them quoted and stripped of control characters.

Every reader of an input file (scenario, bridge model and train TOML, profile CSV, sweep manifest,
results and sweep datasets) opens it through :func:`open_regular`, so that

- a FIFO, a device (``/dev/zero``), a socket or a directory is refused with what it is, before a
  byte is read (a FIFO is opened non-blocking: no wait for a writer);
- a file read whole is refused when it is larger than the cap of its kind (:data:`MAX_TEXT_BYTES`,
  :data:`MAX_TABLE_BYTES`), instead of reading until memory runs out;
- an HDF5/NetCDF4 file whose datasets live in other files (external storage, external links,
  virtual datasets) is refused (:func:`check_hdf5`): reading it would read those files; so is one
  whose datasets declare more bytes than the machine's memory (a compressed dataset of zeros).

Names that become file names follow one rule (:func:`name_problem`, :func:`safe_file_name`).
Every file the package writes is written by :func:`write_atomic`: complete under its final name
or not there at all.
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path
from typing import Any, Callable

from trainbridge.errors import InputError

#: Cap on a text file read whole: scenario, bridge model and train TOML files (the bundled ones are
#: under 20 kB; a model file of 100 000 elements is about 10 MB).
MAX_TEXT_BYTES = 64 * 1024 * 1024
#: Cap on a table read whole: a measured-profile CSV (100 km at 0.25 m is about 20 MB) or a sweep
#: manifest (about 1 kB per case).
MAX_TABLE_BYTES = 512 * 1024 * 1024
#: Longest name that becomes part of a file name, in bytes of UTF-8 (file systems allow 255; the
#: package adds suffixes such as ``-sweep``, ``.nc`` and the temporary ``.<pid>.<random>.partial``).
MAX_NAME_BYTES = 200

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    return next((word for test, word in _KINDS if test(mode)), "not a regular file")


def file_problem(path) -> str | None:
    """None when ``path`` is an existing regular file (after symbolic links), else what it is:
    ``"does not exist"``, ``"is a directory"``, ``"is a character device, not a regular file"`` ..."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "does not exist"
    except NotADirectoryError:
        return "does not exist (a part of the path is not a directory)"
    except PermissionError:
        return "cannot be read (permission denied)"
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory"
    return f"is {_kind(mode)}, not a regular file"


def open_regular(path, what: str = "file"):
    """The file ``path`` opened for reading in binary mode, if it is a regular file; else an
    InputError ``"<path>: the <what> is a FIFO (named pipe), not a regular file"`` (or does not
    exist, is a directory, cannot be read). The check is made on the opened descriptor."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what}") from None
    except IsADirectoryError:
        raise InputError(f"{path}: the {what} is a directory") from None
    except PermissionError:
        raise InputError(f"{path}: the {what} cannot be read (permission denied)") from None
    except OSError as err:
        raise InputError(f"{path}: the {what} cannot be read ({err.strerror or err})") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = _kind(mode)
            tail = "" if kind == "a directory" else ", not a regular file"
            raise InputError(f"{path}: the {what} is {kind}{tail}")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bytes(path, what: str = "file", limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, refused (InputError naming the cap) beyond ``limit``."""
    with open_regular(path, what) as handle:
        size = os.fstat(handle.fileno()).st_size
        if size > limit:
            raise InputError(f"{path}: the {what} is {size} bytes, more than the {limit // 2**20} MiB a {what} "
                             "may have")
        try:
            data = handle.read(limit + 1)
        except OSError as err:
            raise InputError(f"{path}: the {what} cannot be read ({err.strerror or err})") from None
    if len(data) > limit:  # it grew while read
        raise InputError(f"{path}: the {what} is more than the {limit // 2**20} MiB a {what} may have")
    return data


def read_text(path, what: str = "file", limit: int = MAX_TEXT_BYTES, encoding: str = "utf-8") -> str:
    """The text of the regular file ``path`` (UTF-8), refused beyond ``limit`` bytes or when it is
    binary or not UTF-8 (InputError with the line)."""
    raw = read_bytes(path, what, limit)
    if b"\x00" in raw:
        line = raw[: raw.index(b"\x00")].count(b"\n") + 1
        raise InputError(f"{path}: line {line}: the {what} holds binary data (a NUL byte); expected UTF-8 text")
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise InputError(f"{path}: line {line}: the {what} is not UTF-8 text; expected UTF-8 text") from None


def quote(value, limit: int = 60) -> str:
    """``repr`` of ``value`` (a str as it is, anything else as its str), control characters
    escaped, cut at ``limit`` characters: what an error message may echo of a file's content."""
    text = repr(value if isinstance(value, str) else str(value))
    return text if len(text) <= limit else text[: max(limit - 4, 1)] + "...'"


def terminal_text(text: str) -> str:
    """``text`` for a terminal: every control or other non-printable character but newline and tab
    escaped as Python writes it (``\\x1b``, ``\\u202e``), so that no file can move the cursor,
    clear the screen or set the title through what the command prints."""
    if not isinstance(text, str):
        text = str(text)
    if text.replace("\n", "").replace("\t", "").isprintable():
        return text
    return "".join(c if c in "\n\t" or c.isprintable() else repr(c)[1:-1] for c in text)


def name_problem(name: str) -> str | None:
    """None when ``name`` may become (part of) a file name, else why not: empty, more than
    :data:`MAX_NAME_BYTES` bytes of UTF-8, a control character, a path separator, a leading ``-``
    or ``.`` (options, hidden files, ``.`` and ``..``)."""
    if not isinstance(name, str) or not name:
        return "is empty"
    size = len(name.encode("utf-8", "surrogatepass"))
    if size > MAX_NAME_BYTES:
        return f"is {size} bytes long in UTF-8; at most {MAX_NAME_BYTES}"
    bad = next((c for c in name if not c.isprintable() and c != " " or c in "/\\"), None)
    if bad is not None:
        return f"holds the character {bad!r}; no control characters or path separators"
    if name[0] in "-.":
        return f"starts with {name[0]!r}"
    if name != name.strip():
        return "starts or ends with white space"
    return None


def safe_file_name(name: str) -> str:
    """``name`` as a file name: every character but letters, digits and ``-_.`` replaced by ``_``,
    a leading ``-`` or ``.`` too, cut to :data:`MAX_NAME_BYTES` bytes of UTF-8 (never empty)."""
    out = "".join(c if (c.isalnum() and c.isprintable()) or c in "-_." else "_" for c in str(name))
    if out[:1] in ("-", "."):
        out = "_" + out[1:]
    while len(out.encode("utf-8", "surrogatepass")) > MAX_NAME_BYTES:
        out = out[:-1]
    return out or "_"


def check_hdf5(handle, path) -> None:
    """Refuse (InputError naming ``path`` and the object) an open h5py File that reads other files:
    an external link, a dataset with external storage or a virtual dataset. Nothing is followed."""
    import h5py

    # the callbacks return the problem (a non-None value ends the visit): an exception raised inside
    # h5py's visit would come out as a SystemError
    def link(name, kind):
        if isinstance(kind, h5py.ExternalLink):
            return (f"{path}: {quote('/' + name)} is an external link to another file; results and datasets "
                    "must hold their data themselves")
        if not isinstance(kind, (h5py.HardLink, h5py.SoftLink)):
            return f"{path}: {quote('/' + name)} is a user-defined HDF5 link; refused"
        return None

    declared = [0]

    def item(name, obj):
        if isinstance(obj, h5py.Dataset):
            declared[0] += int(obj.size) * obj.dtype.itemsize
            if obj.is_virtual:
                return f"{path}: dataset {quote('/' + name)} is a virtual dataset (its data in other files); refused"
            if obj.external:
                return (f"{path}: dataset {quote('/' + name)} has external storage (its data in "
                        f"{quote(obj.external[0][0])}); refused")
        return None

    problem = handle.visititems_links(link) or handle.visititems(item)  # every link, not followed; every object
    if problem:
        raise InputError(problem)
    memory = _physical_memory()
    if memory and declared[0] > memory:  # e.g. a compressed dataset of zeros declared terabytes long
        raise InputError(f"{path}: its datasets hold {declared[0] / 1e9:.3g} GB, more than this machine's memory "
                         f"({memory / 1e9:.3g} GB), the cap of what is read whole; refused")


def _physical_memory() -> int:
    """Bytes of physical memory (0 where the platform does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 0


# ---------------------------------------------------------------------------------- writing
#: Called with the final path right before a file written by :func:`write_atomic` is renamed
#: to it (None: nothing): a sweep's worker process sets it to refuse writing once the sweep
#: that started it is gone (trainbridge.sweep.cases).
WRITE_GUARD: Callable[[Path], Any] | None = None


def write_atomic(path: Path, write: Callable[[Path], Any], need: int | None = 0) -> Path:
    """Call ``write(tmp)`` for a temporary path beside ``path``, fsync it and rename it to ``path``.

    The temporary name starts with a dot and ends in ``.partial``: no results suffix, so neither a
    glob for finished files nor :meth:`Result.load` by suffix mistakes a left-over for a result.
    On any error the temporary file is removed and ``path`` is untouched. ``need``: the bytes the
    file is expected to take; a file system with less free is refused before writing, and a write
    that runs out of space is a :class:`~trainbridge.errors.NoSpaceError` ("no space left on
    <directory>", exit 2).
    """
    from trainbridge import _space

    path = Path(path)
    directory = path.parent
    if not directory.is_dir():
        raise InputError(f"{path}: the directory {directory} does not exist")
    _space.check_space(directory, need or 0, path)
    tmp = directory / f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.partial"
    try:
        write(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)  # the data on disk before the rename makes it visible under the final name
        finally:
            os.close(fd)
        if WRITE_GUARD is not None:
            WRITE_GUARD(path)
        os.replace(tmp, path)
    except BaseException as err:
        tmp.unlink(missing_ok=True)
        if isinstance(err, (OSError, RuntimeError)) and _space.is_no_space(err):
            raise _space.no_space(directory, path, err) from None
        raise
    try:  # the rename itself durable: fsync the directory entry (not possible on every platform)
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError:
        pass
    return path


def open_text(path, what: str = "file", encoding: str = "utf-8", errors: str = "strict", newline: str | None = None):
    """:func:`open_regular` as a text stream (``encoding``, ``errors``, ``newline`` as for :func:`open`)."""
    import io

    return io.TextIOWrapper(open_regular(path, what), encoding=encoding, errors=errors, newline=newline)


__all__ = ["MAX_NAME_BYTES", "MAX_TABLE_BYTES", "MAX_TEXT_BYTES", "check_hdf5", "file_problem", "name_problem",
           "open_regular", "open_text", "quote", "read_bytes", "read_text", "safe_file_name", "terminal_text",
           "write_atomic"]

"""The scenario error and the translation of pydantic's errors into key paths."""

from __future__ import annotations

import re
import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from trainbridge.errors import InputError


class ScenarioError(InputError):
    """A scenario (or bridge model) file is wrong: ``"<file>: <key path>: <problem>; expected <what>"``.

    Attributes: ``file`` (str), ``key`` (the key path, e.g. ``bridge.spans[2]``; for a TOML syntax
    error ``line L, column C``), ``problem`` and ``expected`` (may be empty); :attr:`context` has
    ``file`` and ``key`` too, plus what the library error it translates carried (e.g. its ``row``).
    """

    def __init__(self, file, key: str, problem: str, expected: str = "", *, more: typing.Sequence[str] = (),
                 **context):
        self.file = str(file)
        self.key = key
        self.problem = problem
        self.expected = expected
        text = f"{self.file}: {key}: {problem}"
        if expected and "expected" not in problem:  # a library message may say what it expects already
            text += f"; expected {expected}"
        for line in more:
            text += f"\n  also {line}"
        super().__init__(text, **{**context, "file": self.file, "key": key})

    def __reduce__(self):  # crosses process boundaries (sweep workers) as it is: message, key, context
        return (_restored, (type(self), str(self)), self.__dict__)


def _restored(cls, text: str):
    """An error of class ``cls`` with message ``text``, its attributes restored by pickle after."""
    err = cls.__new__(cls)
    Exception.__init__(err, text)
    return err


def key_path(loc: typing.Sequence[Any]) -> str:
    """('bridge', 'spans', 2) -> 'bridge.spans[2]'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif re.fullmatch(r"[A-Za-z_][A-Za-z0-9_-]*", str(part)):
            out += ("." if out else "") + str(part)
        else:
            out += f"[{str(part)!r}]"
    return out or "(top level)"


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


_TYPE_WORDS = {
    "float_type": "a number", "float_parsing": "a number", "int_type": "an integer", "int_parsing": "an integer",
    "int_from_float": "an integer", "string_type": "a string", "bool_type": "true or false",
    "list_type": "a list", "dict_type": "a table", "model_type": "a table", "model_attributes_type": "a table",
    "none_required": "nothing",
}

_TOML_TYPES = {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
               dict: "a table"}


def _kind(value: Any) -> str:
    for t, word in _TOML_TYPES.items():
        if type(value) is t:
            return word
    return type(value).__name__


def _unwrap(annotation):
    """Strip Annotated and Optional from a type annotation."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(args) != 1:
                return annotation
            annotation = args[0]
        else:
            return annotation


def _walk(model: type[BaseModel], loc: typing.Sequence[Any]):
    """What the schema says at ``loc`` inside ``model``: (the model class there or None, the field
    info when ``loc`` ends at a model field or None, the annotation there or None)."""
    current: Any = model
    info = None
    for part in loc:
        current = _unwrap(current)
        info = None
        if isinstance(current, type) and issubclass(current, BaseModel):
            info = next((f for n, f in current.model_fields.items() if part in (n, f.alias)), None)
            if info is None:
                return None, None, None
            current = info.annotation
        elif typing.get_origin(current) is list and isinstance(part, int):
            current = typing.get_args(current)[0]
        elif typing.get_origin(current) is dict and isinstance(part, str):
            current = typing.get_args(current)[1]
        else:
            return None, None, None
    inner = _unwrap(current)
    return (inner if isinstance(inner, type) and issubclass(inner, BaseModel) else None), info, current


def unit_at(model: type[BaseModel], loc: typing.Sequence[Any]) -> str:
    """The SI unit marked on the quantity at ``loc`` ('' for plain numbers): pydantic keeps a
    field's markers in its metadata, a list item's in its Annotated type."""
    _, info, annotation = _walk(model, loc)
    marks = list(info.metadata) if info is not None else []
    while annotation is not None:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            marks += typing.get_args(annotation)[1:]
            annotation = typing.get_args(annotation)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if a is not type(None)]
            annotation = args[0] if len(args) == 1 else None
        else:
            annotation = None
    units = [m for m in marks if type(m).__name__ == "SIUnit"]
    return str(units[0]) if units else ""


def _keys_of(model: type[BaseModel]) -> str:
    return ", ".join(field.alias or name for name, field in model.model_fields.items())


def from_validation_error(file, error: ValidationError, root: type[BaseModel]) -> ScenarioError:
    """One ScenarioError for pydantic's errors: the first one in full, the others listed after it."""
    parts = []
    for item in error.errors(include_url=False):
        loc = tuple(item["loc"])
        kind = item["type"]
        value = item.get("input")
        ctx = item.get("ctx") or {}
        if kind == "extra_forbidden":
            parent, _, _ = _walk(root, loc[:-1])
            problem = "unknown key"
            expected = f"one of the keys {_keys_of(parent)}" if parent is not None else "no such key"
        elif kind == "missing":
            _, info, _ = _walk(root, loc)
            problem = "missing value"
            expected = (info.description if info is not None and info.description else "a value")
        elif kind == "value_error":
            text = str(ctx.get("error", item["msg"]))
            problem, _, expected = text.partition("; expected ")
        elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
            sign = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}[kind]
            bound = next(iter(ctx.values())) if ctx else "?"
            unit = unit_at(root, loc)
            problem = f"{_short(value)} is out of range"
            expected = f"a value {sign} {bound:g}" + (f" {unit}" if unit and unit != "1" else "") \
                if isinstance(bound, (int, float)) else f"a value {sign} {bound}"
            if unit == "m/s" and sign.startswith("<") and isinstance(value, (int, float)) \
                    and not isinstance(value, bool):
                # the usual slip: km/h given to a key in m/s
                expected += f" ({value:g} m/s is {3.6 * value:g} km/h; for km/h use '{value:g} km/h' or the _kmh key)"
        elif kind == "finite_number":
            problem, expected = f"{_short(value)} is not finite", "a finite number"
        elif kind in ("too_short", "too_long"):
            problem = f"{len(value) if hasattr(value, '__len__') else '?'} item(s)"
            expected = (f"at least {ctx.get('min_length')} item(s)" if kind == "too_short"
                        else f"at most {ctx.get('max_length')} item(s)")
        elif kind == "literal_error":
            problem, expected = f"got {_short(value)}", f"one of {ctx.get('expected', '')}"
        elif kind == "string_pattern_mismatch":
            _, info, _ = _walk(root, loc)
            problem = f"got {_short(value)}"
            expected = (info.description if info is not None and info.description
                        else f"text matching {ctx.get('pattern')}")
        elif kind in _TYPE_WORDS:
            problem, expected = f"got {_kind(value)} {_short(value)}", _TYPE_WORDS[kind]
        else:
            problem, expected = f"{item['msg']} (got {_short(value)})", ""
        parts.append((key_path(loc), problem, expected))
    key, problem, expected = parts[0]
    more = [f"{k}: {p}" + (f"; expected {e}" if e else "") for k, p, e in parts[1:6]]
    if len(parts) > 6:
        more.append(f"... {len(parts) - 6} more")
    return ScenarioError(file, key, problem, expected, more=more)


def toml_syntax_error(file, err) -> ScenarioError:
    """A ScenarioError for a tomllib.TOMLDecodeError, with its line and column."""
    text = str(err)
    match = re.search(r"\(at line (\d+), column (\d+)\)", text)
    if match:
        where = f"line {match.group(1)}, column {match.group(2)}"
        text = text[: match.start()].strip()
    elif "end of document" in text:
        where = "end of file"
    else:
        where = "(TOML syntax)"
    return ScenarioError(file, where, f"not valid TOML: {text}", "TOML syntax (https://toml.io)")


def read_toml(path: Path, what: str):
    """(text, document) of a TOML file; every failure is a ScenarioError."""
    import tomllib

    from trainbridge._files import MAX_TEXT_BYTES, file_problem, read_bytes

    problem = file_problem(path)
    if problem == "does not exist":
        raise ScenarioError(path, "(file)", f"{what} does not exist", "an existing TOML file")
    if problem == "is a directory":
        raise ScenarioError(path, "(file)", f"{what} is a directory", "a TOML file")
    if problem is not None:  # a FIFO would block, a device (/dev/zero) read until memory runs out
        raise ScenarioError(path, "(file)", f"the {what} {problem}", "a regular TOML file")
    try:
        raw = read_bytes(path, what, MAX_TEXT_BYTES)  # a regular file, at most MAX_TEXT_BYTES
    except InputError as err:
        raise ScenarioError(path, "(file)", str(err).removeprefix(f"{path}: "), "a regular, readable TOML file "
                            f"of at most {MAX_TEXT_BYTES // 2**20} MiB") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise ScenarioError(path, f"line {line}", "not UTF-8 text", "a TOML file in UTF-8") from None
    try:
        document = tomllib.loads(text)
    except ValueError as err:  # TOMLDecodeError, or an integer of more digits than Python converts
        raise toml_syntax_error(path, err) from None
    return text, document


__all__ = ["ScenarioError", "from_validation_error", "key_path", "read_toml", "toml_syntax_error"]

"""Code checks of a :class:`trainbridge.Result`: each index against its limit, by code.

``check_result(result, code=None, limits=None)`` evaluates the checks of a threshold set
(``"EN"``: EN 1990 Annex A2, EN 14363, Prud'homme; ``"TB10621"``: the Chinese high-speed design
code TB 10621-2014 with GB 5599-85), with any limit overridden by name. The indices, their
limits and standards are those of the registry (:mod:`trainbridge.indices.registry`).
Arguments override ``result.metadata["checks"]`` (``code``, ``limits``, ``line_speed``). Each
:class:`Check` row gives value, limit, unit, utilisation = value/limit,
pass/fail, the standard and where the governing value occurs; :meth:`CheckReport.table` prints
them aligned.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import asdict, dataclass, field
from typing import Any

from trainbridge.errors import InputError
from trainbridge.indices.registry import (BY_NAME, CODES, INDICES, MOVING_FORCES_REASON, Evaluation, Index,
                                          is_moving_force_run, parse_limit)

#: Overridable limit names: (quantity, unit, meaning of the value), from the index registry.
LIMIT_NAMES: dict[str, tuple[str, str, str]] = {
    i.limit_name: (i.quantity, i.unit, i.limit_meaning) for i in INDICES if i.limit_name}

#: Default threshold sets, from the index registry; None marks a limit that depends on the result
#: (track type, span, speed) and is computed by its check. Names absent from a set are checked
#: only when given.
THRESHOLDS: dict[str, dict[str, float | None]] = {
    code: {i.limit_name: i.defaults[code] for i in INDICES if i.limit_name and code in i.defaults} for code in CODES}

_PROCESSING = ("raw", "EN14363")

#: Former row names -> today's (the old names still find their row in a report).
ROW_ALIASES = {alias: i.name for i in INDICES for alias in i.aliases}
#: Row name of the checks whose limit name differs (the others use their limit name).
ROW_NAMES = {i.limit_name: i.name for i in INDICES if i.limit_name and i.limit_name != i.name}

#: Width of the check table [characters].
TABLE_WIDTH = 100


@dataclass
class Check:
    """One index against its limit: ``passed`` when ``value <= limit`` (``value < limit`` for
    contact loss, where the limit 1 of dP/P is the loss itself); ``utilisation = value/limit``."""

    name: str
    quantity: str
    value: float
    limit: float
    unit: str
    utilisation: float
    passed: bool
    standard: str
    where: str
    #: an informative row (EN 1991-2 6.4.6.5(3): which analysis governs the design), shown with
    #: its value against the reference but never failing the report
    advisory: bool = False

    @property
    def result(self) -> str:
        """PASS, FAIL, or INFO for an advisory row."""
        return "INFO" if self.advisory else ("PASS" if self.passed else "FAIL")


@dataclass
class CheckReport:
    """The rows of a :func:`check_result` call. ``passed`` is True only when every row passed and
    no check of the set was left unevaluated (``skipped`` gives each such check with its reason)."""

    rows: list[Check]
    code: str
    limits: dict[str, float] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    not_applicable: dict[str, str] = field(default_factory=dict)

    @property
    def failed(self) -> bool:
        """True when a row failed (as against a report that is only incomplete)."""
        return any(not r.passed and not r.advisory for r in self.rows)

    @property
    def passed(self) -> bool:
        return bool(self.rows) and not self.skipped and all(r.passed or r.advisory for r in self.rows)

    def __getitem__(self, name: str) -> Check:
        if name in ROW_ALIASES:  # e.g. deck_deflection, the former name of deck_displacement
            import warnings

            warnings.warn(f"check {name!r} is now called {ROW_ALIASES[name]!r} (the name of the peaks and "
                          "envelopes); the former name will go", DeprecationWarning, stacklevel=2)
            name = ROW_ALIASES[name]
        for row in self.rows:
            if row.name == name:
                return row
        raise KeyError(f"no check {name!r} in the report; rows: {[r.name for r in self.rows]}")

    @property
    def verdict(self) -> str:
        """PASS, FAIL, or INCOMPLETE (no row failed but a check was not evaluated)."""
        if self.passed:
            return "PASS"
        return "INCOMPLETE" if self.skipped and not self.failed else "FAIL"

    def table(self, width: int = TABLE_WIDTH) -> str:
        """A text table of at most ``width`` characters a line: check, value, limit, unit,
        utilisation, PASS / FAIL / N/A, each row followed by where its value occurs and the
        standard; then the checks not evaluated and the overall verdict. Deflections and twists
        are shown in mm (the rows and the JSON keep SI)."""
        head = ("check", "value", "limit", "unit", "util.", "result")
        entries = []  # (registry position, line, notes): rows and not-applicable indices in one order
        for r in self.rows:
            unit, factor = display_unit(r.name, r.unit)
            entries.append((_position(r.name), (r.name, f"{r.value * factor:.4g}", f"{r.limit * factor:.4g}", unit,
                                                f"{r.utilisation:.3f}", r.result),
                            [f"where: {r.where}", f"standard: {r.standard}"]))
        for name, reason in self.not_applicable.items():
            idx = BY_NAME.get(name)
            unit = display_unit(name, idx.unit if idx else "")[0]
            entries.append((_position(name), (name, "-", "-", unit, "-", "N/A"), []))
        entries.sort(key=lambda e: e[0])
        lines, notes = [e[1] for e in entries], [e[2] for e in entries]
        widths = [max(len(str(row[k])) for row in [head] + lines) for k in range(len(head))]
        right = {1, 2, 4}

        def fmt(row):
            cells = [str(c).rjust(w) if k in right else str(c).ljust(w) for k, (c, w) in enumerate(zip(row, widths))]
            return "  ".join(cells).rstrip()

        out = [f"checks: code {self.code}", fmt(head), fmt(tuple("-" * w for w in widths))]
        for row, texts in zip(lines, notes):
            out.append(fmt(row))
            for text in texts:
                out += textwrap.wrap(text, width=width, initial_indent="    ", subsequent_indent="      ",
                                     break_on_hyphens=False)
        by_reason: dict[str, list[str]] = {}
        for name, reason in self.not_applicable.items():
            by_reason.setdefault(reason, []).append(name)
        for reason, names in by_reason.items():
            out += textwrap.wrap(f"N/A, not applicable: {', '.join(names)} ({reason})", width=width,
                                 subsequent_indent="    ", break_on_hyphens=False)
        for name, reason in self.skipped.items():
            out += textwrap.wrap(f"{name}: NOT EVALUATED ({reason})", width=width, subsequent_indent="    ",
                                 break_on_hyphens=False)
        n_fail = sum(r.result == "FAIL" for r in self.rows)
        na = f", {len(self.not_applicable)} not applicable" if self.not_applicable else ""
        out.append(f"overall: {self.verdict} ({len(self.rows)} checks, {n_fail} failed, {len(self.skipped)} not "
                   f"evaluated{na})")
        return "\n".join(out)

    def __str__(self) -> str:
        return self.table()

    def to_dataframe(self):
        """The report as a :class:`pandas.DataFrame`, one row per check, then the checks not
        applicable and not evaluated (:func:`trainbridge.tables.checks_frame`; values in SI, the
        unit in column ``unit``; ``attrs``: code and verdict)."""
        from trainbridge.tables import checks_frame

        return checks_frame(self)

    def as_dict(self) -> dict[str, Any]:
        """JSON-able: code, passed, verdict (PASS / FAIL / INCOMPLETE), limits, rows (dicts; values
        in SI; non-finite numbers as None), skipped (not evaluated, with the reason) and
        not_applicable (with the reason)."""
        def clean(value):
            if isinstance(value, float) and not math.isfinite(value):
                return None
            return value
        rows = [{**{k: clean(v) for k, v in asdict(r).items()}, "result": r.result} for r in self.rows]
        return {"code": self.code, "passed": self.passed, "verdict": self.verdict,
                "limits": {k: clean(float(v)) for k, v in self.limits.items()},
                "rows": rows, "skipped": dict(self.skipped), "not_applicable": dict(self.not_applicable)}


def _position(name: str) -> int:
    idx = BY_NAME.get(name)
    return INDICES.index(idx) if idx is not None else len(INDICES)


def display_unit(name: str, unit: str) -> tuple[str, float]:
    """The unit a person reads ``name`` in, and the factor from SI (deflections in mm)."""
    idx = BY_NAME.get(name)
    if idx is not None and idx.display is not None and unit == idx.unit:
        return idx.display
    return unit, 1.0


# ---------------------------------------------------------------------- evaluation helpers
def check_row(name, quantity, value, limit, unit, standard, where, strict=False, advisory=False) -> Check:
    value, limit = float(value), float(limit)
    util = value / limit if limit != 0 else (math.inf if value > 0 else 0.0)
    passed = bool(value < limit) if strict else bool(value <= limit)
    return Check(name, quantity, value, limit, unit, util, passed, standard, where, advisory=advisory)


def row_of(index: Index, evaluation: Evaluation, standard: str) -> Check:
    """The check row of ``index`` evaluated as ``evaluation`` (the one row maker of case and sweep
    checks)."""
    return check_row(index.name, index.quantity, evaluation.value, evaluation.limit, index.unit, standard,
                evaluation.where, strict=index.strict, advisory=index.advisory)


def thresholds(code: str = "EN", limits: dict | None = None) -> dict[str, float | None]:
    """The limit set of ``code`` updated by ``limits`` (None: computed from the result by its check).

    A limit is a number in SI or a string with a unit (``"3.5 m/s2"``, ``"1.5 mm"``). Unknown codes
    or limit names, and non-positive or non-numeric limits, give an InputError that names them
    and the valid ones.
    """
    if code not in THRESHOLDS:
        raise InputError(f"checks code: unknown code {code!r}; expected one of {list(CODES)}")
    out = dict(THRESHOLDS[code])
    for name, value in (limits or {}).items():
        out[name] = parse_limit(name, value)
    return out


def check_result(result, code: str | None = None, limits: dict | None = None, *, line_speed: float | None = None,
                 safety_processing: str | None = None) -> CheckReport:
    """Evaluate the checks of ``code`` ("EN" or "TB10621") on ``result``.

    ``code``, ``limits`` (overrides by name, see :data:`LIMIT_NAMES`; numbers in SI or strings
    with a unit) and ``line_speed`` [m/s] default to ``result.metadata["checks"]``; the code to
    "EN". ``line_speed`` sets the twist limit's speed class (default: the highest speed a train
    of the run reaches, :func:`~trainbridge.indices.deck.highest_train_speed`).
    ``safety_processing``: ``"raw"`` (default; the wheel forces as computed, conservative) or
    ``"EN14363"`` (20 Hz low-pass, 2 m sliding means of Y/Q and ΣY; see
    :mod:`trainbridge.indices.safety`). Safety indices are evaluated while each wheelset is on
    the bridge, comfort indices while the vehicle is. A check whose input the result lacks (no
    record nodes, no floor points, no static pass, no deck description) is listed in ``skipped``
    with the reason, and the report does not pass; so is a result whose coupling iteration did
    not converge (``skipped["iteration"]``). An index the model cannot produce (vehicle indices
    of moving forces, lateral indices of planar vehicles) is listed in ``not_applicable``: it
    neither passes nor blocks. Every row is made by the index registry
    (:mod:`trainbridge.indices.registry`), as the peaks and the sweep check are.
    """
    settings = run_settings(result, code, limits, line_speed, safety_processing)
    rows, skipped, not_applicable = [], {}, {}
    it = result.iteration
    if it is not None and not it.converged:  # e.g. on_failure = "flag": the histories are not a solution
        last = f", last force residual {it.force_residual[-1]:.3g}" if it.force_residual else ""
        skipped["iteration"] = (f"the {it.method} iteration did not converge ({it.passes} passes{last}, tolerance "
                                f"{it.tolerance:g}): the values below are not a solution")
    for idx in checked_indices(settings["code"], settings["limits"]):
        reason = idx.applicable(result)
        if reason is not None:
            not_applicable[idx.name] = reason
            continue
        missing = _missing_history(result, idx)
        if missing is not None:  # a results file written without the histories this check reads
            skipped[idx.name] = missing
            continue
        try:
            evaluation = evaluate(idx, result, settings)
        except InputError as err:
            skipped[idx.name] = str(err)
            continue
        rows.append(row_of(idx, evaluation, idx.standard(settings["code"], settings["processing"])))
    limit_set = settings["limits"]
    return CheckReport(rows=rows, code=settings["code"], limits={k: v for k, v in limit_set.items() if v is not None},
                       skipped=skipped, not_applicable=not_applicable)


#: The history group of a results file (trainbridge.results.HISTORY_GROUPS) each kind of check
#: reads, by the first word of Index.evaluated_on.
_HISTORY_READ = {"deck": "deck", "wheels,": "wheel_forces", "wheelsets,": "wheel_forces", "car-body": "vehicles"}


def _missing_history(result, idx: Index) -> str | None:
    """Why ``idx`` cannot be evaluated on ``result`` read from a file without its history group."""
    group = _HISTORY_READ.get(idx.evaluated_on.split(" ", 1)[0])
    missing = getattr(result, "missing_history", None)
    return None if group is None or missing is None else missing(group)


def run_settings(result, code=None, limits=None, line_speed=None, safety_processing=None) -> dict[str, Any]:
    """The code, limit set, line speed and safety processing of a check of ``result``: the
    arguments, else the result's ``metadata["checks"]``, else EN / raw."""
    meta = (getattr(result, "metadata", None) or {}).get("checks") or {}
    if not isinstance(meta, dict):
        raise InputError(f"result metadata: checks must be a dict, got {type(meta).__name__}")
    code = code if code is not None else meta.get("code", "EN")
    merged = dict(meta.get("limits") or {})
    merged.update(limits or {})
    processing = safety_processing if safety_processing is not None else meta.get("safety_processing", "raw")
    if processing not in _PROCESSING:
        raise InputError(f"safety_processing: expected one of {list(_PROCESSING)}, got {processing!r}")
    return {"code": code, "limits": thresholds(code, merged), "overrides": merged,
            "line_speed": line_speed if line_speed is not None else meta.get("line_speed"), "processing": processing}


def checked_indices(code: str, limit_set: dict) -> list[Index]:
    """The indices a limit set checks, in the registry's order."""
    return [i for i in INDICES if (i.limit_name in limit_set if i.limit_name else code in i.defaults)]


def evaluate(idx: Index, result, settings: dict) -> Evaluation:
    """``idx`` on ``result`` under ``settings`` (:func:`run_settings`)."""
    parameter = settings["limits"].get(idx.limit_name) if idx.limit_name else None
    return idx.evaluate(result, settings["code"], parameter, line_speed=settings["line_speed"],
                        processing=settings["processing"])


#: Checks of the vehicles (running safety, comfort): limit names of :data:`LIMIT_NAMES`, and
#: "contact_loss".
VEHICLE_CHECKS = tuple(i.limit_name or i.name for i in INDICES if "vehicle" in i.needs and (i.limit_name or i.defaults))


__all__ = ["CODES", "Check", "CheckReport", "LIMIT_NAMES", "MOVING_FORCES_REASON", "THRESHOLDS", "VEHICLE_CHECKS",
           "check_result", "is_moving_force_run", "thresholds"]

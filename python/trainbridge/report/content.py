"""What a report states, gathered from a results file or a sweep directory (no HTML here).

The checks are those of ``trainbridge check`` made by the same functions: one result,
:func:`trainbridge.indices.check_result` with the settings its metadata records; a sweep,
:func:`trainbridge.sweep.check.check_sweep` of the directory. The numbers of the checks table
are the rows of that report; every figure is drawn with it.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from trainbridge.errors import InputError
from trainbridge.report.figures import FigureImage, envelope_figure, result_figures
from trainbridge.report.model import load_recorded_scenario, mode_rows, model_facts


@dataclass
class Cell:
    """A table cell: its text and HTML data attributes (e.g. ``data-value``, the number in SI)."""

    text: str
    data: dict[str, str] = field(default_factory=dict)


@dataclass
class Table:
    id: str
    caption: str
    header: list[str]
    rows: list[list[Cell]]
    note: str = ""


@dataclass
class Section:
    id: str
    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[FigureImage] = field(default_factory=list)
    preformatted: str | None = None


@dataclass
class ReportContent:
    """A report: ``kind`` "result" or "sweep", the source path, the :class:`CheckReport` of its
    checks table, and its sections in order."""

    kind: str
    source: Path
    title: str
    version: str
    date: str
    check: Any
    sections: list[Section]

    @property
    def verdict(self) -> str:
        return self.check.verdict


# ------------------------------------------------------------------------------ formatting
def number(value, digits: int = 4) -> str:
    """A number as a person reads it (``digits`` significant), '–' when not a finite number."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    return f"{value:.{digits}g}" if math.isfinite(value) else "–"


def _cells(*texts) -> list[Cell]:
    return [t if isinstance(t, Cell) else Cell(str(t)) for t in texts]


def _sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


# ------------------------------------------------------------------------------ checks table
def checks_table(report) -> Table:
    """The rows of ``report`` (a CheckReport) with value, limit, utilisation and verdict in the
    units of ``trainbridge check``'s table; each number cell carries the SI value it shows in
    ``data-value`` (the number of ``trainbridge check --json``)."""
    from trainbridge.indices.checks import display_unit

    rows = []
    for r in report.rows:
        unit, factor = display_unit(r.name, r.unit)
        rows.append([Cell(r.name, {"name": r.name}), Cell(r.quantity),
                     Cell(number(r.value * factor), {"value": repr(float(r.value)), "field": "value"}),
                     Cell(number(r.limit * factor), {"value": repr(float(r.limit)), "field": "limit"}),
                     Cell(unit),
                     Cell(f"{r.utilisation:.3f}", {"value": repr(float(r.utilisation)), "field": "utilisation"}),
                     Cell(r.result, {"verdict": r.result.lower()}),
                     Cell(r.where), Cell(r.standard)])
    first_with: dict[str, str] = {}  # a reason said once, the rows after it refer to it
    for name, reason in report.not_applicable.items():
        said = first_with.setdefault(reason, name)
        rows.append([Cell(name, {"name": name}), Cell("–"), Cell("–"), Cell("–"), Cell("–"), Cell("–"),
                     Cell("N/A", {"verdict": "na"}), Cell(reason if said == name else f"not applicable: as {said}"),
                     Cell("–")])
    for name, reason in report.skipped.items():
        rows.append([Cell(name, {"name": name}), Cell("–"), Cell("–"), Cell("–"), Cell("–"), Cell("–"),
                     Cell("NOT EVALUATED", {"verdict": "not-evaluated"}), Cell(reason), Cell("–")])
    n_fail = sum(r.result == "FAIL" for r in report.rows)
    note = (f"code {report.code}; overall {report.verdict}: {len(report.rows)} checks, {n_fail} failed, "
            f"{len(report.skipped)} not evaluated, {len(report.not_applicable)} not applicable. "
            "Utilisation = value / limit.")
    return Table("checks", "Checks against their limits", ["check", "quantity", "value", "limit", "unit",
                                                           "utilisation", "result", "where", "standard"], rows, note)


# ------------------------------------------------------------------------------ common sections
def _model_section(scenario, metadata: dict, why_not: str | None) -> Section:
    facts = Table("model", "Model", ["", ""], [_cells(k, v) for k, v in model_facts(scenario, metadata)])
    rows, source = mode_rows(scenario, metadata)
    modes = Table("modes", "Lowest modes and their damping",
                  ["mode", "frequency [Hz]", "type", "damping ratio [%]"],
                  [[Cell(str(m)), Cell(number(f), {"value": repr(float(f))}), Cell(kind),
                    Cell(number(z, 3), {"value": repr(float(z / 100.0))})] for m, f, kind, z in rows],
                  note=f"damping: {source}")
    paragraphs = [] if why_not is None else [f"Model facts from the run's metadata: {why_not}."]
    return Section("model-summary", "Model", paragraphs=paragraphs, tables=[facts, modes])


def _inputs_section(text: str | None, metadata: dict, hashes: list[tuple[str, str]], made: list[tuple[str, str]]):
    rows = [_cells(k, v) for k, v in made] + [[Cell(k), Cell(v, {"hash": k})] for k, v in hashes]
    table = Table("inputs", "Inputs and their hashes (SHA-256)", ["", ""], rows)
    if text:
        return Section("inputs-section", "Inputs", tables=[table], preformatted=text)
    summary = {k: metadata[k] for k in ("case", "bridge_info", "train_info", "checks", "method") if k in metadata}
    return Section("inputs-section", "Inputs",
                   paragraphs=["Made through the Python API: no scenario file; the run's metadata below."],
                   tables=[table], preformatted=json.dumps(summary, indent=2, default=str))


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _version() -> str:
    from trainbridge import __version__

    return str(__version__)


# ------------------------------------------------------------------------------ one result
def _result_report(path: Path) -> ReportContent:
    from trainbridge.indices import check_result
    from trainbridge.results import Result

    result = Result.load(path)
    metadata = dict(result.metadata or {})
    report = check_result(result)  # what `trainbridge check RESULTS` evaluates, settings from the metadata
    text = metadata.get("scenario") or None
    scenario, why_not = load_recorded_scenario(text, metadata.get("scenario_path"))
    hashes = []
    if text:
        hashes.append(("scenario text", _sha256_text(text)))
        if scenario is not None:
            from trainbridge.sweep.manifest import content_hash, input_hashes

            hashes.append(("scenario content (without the speed keys)", content_hash(scenario)))
            try:
                hashes += [(f"file {key} ({entry['path']})", entry["sha256"])
                           for key, entry in input_hashes(scenario).items()]
            except OSError as err:
                why_not = f"the input files cannot be read here ({err})"
    else:
        canonical = json.dumps({k: v for k, v in metadata.items() if k != "scenario"}, sort_keys=True, default=str)
        hashes.append(("run metadata (canonical JSON)", _sha256_text(canonical)))
    case = metadata.get("case") or {}
    speed_kmh = 3.6 * float(result.speed)
    train = case.get("train") or (metadata.get("train_info") or {}).get("name") or ""
    made = [("results file", str(path)), ("scenario file", str(metadata.get("scenario_path") or "–")),
            ("case", f"{train} {speed_kmh:.5g} km/h".strip() + (f", seed {case['seed']}" if case.get("seed")
                                                                  is not None else "")),
            ("package version", _version()), ("report made", _now())]
    sections = [_model_section(scenario, metadata, why_not), _inputs_section(text, metadata, hashes, made),
                Section("checks-section", "Checks", tables=[checks_table(report)])]
    figures = result_figures(result, report)
    sections.append(Section("histories", "Histories the checks read", figures=figures,
                            paragraphs=["Each figure draws the quantity its check evaluates, with the check's "
                                        "limit and its peak (the values of the checks table)."]))
    bridge = (metadata.get("bridge_info") or {}).get("name") or ""
    title = f"{train} at {speed_kmh:.5g} km/h" + (f" on {bridge}" if bridge else "")
    return ReportContent("result", path, title, _version(), _now(), report, sections)


# ------------------------------------------------------------------------------ a sweep
def _sweep_scenario(directory: Path, manifest: dict):
    """(text, scenario, why not) of the sweep: the scenario file when it still has the text the
    manifest hashed, else the text a governing case's results file records."""
    path = Path(str(manifest.get("scenario", "")))
    text = None
    try:
        candidate = path.read_text()
        if _sha256_text(candidate) == manifest.get("scenario_sha256"):
            text = candidate
    except OSError:
        pass
    if text is None:
        from trainbridge.results import Result

        for stem in manifest.get("cases", {}):
            file = _case_file(directory, stem)
            if file is not None:
                recorded = (Result.load(file).metadata or {}).get("scenario")
                if recorded and _sha256_text(recorded) == manifest.get("scenario_sha256"):
                    text = recorded
                    break
    if text is None:
        return None, None, f"{path} has changed since the sweep and no case file records its text"
    scenario, why_not = load_recorded_scenario(text, str(path))
    return text, scenario, why_not


def _case_file(directory: Path, stem: str) -> Path | None:
    from trainbridge.results import RESULT_SUFFIXES

    for suffix in RESULT_SUFFIXES:
        file = directory / f"{stem}{suffix}"
        if file.is_file():
            return file
    return None


def _governing_stems(manifest: dict, names, line_speed) -> dict[str, str]:
    """index -> the case (file stem) of its largest peak over the finished cases, at the speeds up
    to 1.2 x the line speed when it is known (EN 1991-2 6.4.6.2(1)): the cases whose histories a
    sweep keeps with ``histories = "governing"``."""
    top = 1.2 * float(line_speed) * (1 + 1e-9) if line_speed else math.inf
    entries = [(stem, e) for stem, e in manifest.get("cases", {}).items()
               if e.get("status") == "done" and e.get("peaks") and float(e.get("speed", math.inf)) <= top]
    out = {}
    for name in names:
        values = np.array([float(e["peaks"].get(name, math.nan) if e["peaks"].get(name) is not None else math.nan)
                           for _, e in entries])
        if values.size and np.isfinite(values).any() and np.nanmax(values) != 0.0:
            out[name] = entries[int(np.nanargmax(values))][0]
    return out


def _statistics_tables(envelope) -> list[Table]:
    """Per checked index: the value at each speed with its statistics over the samples, its limit
    and the governing train (the envelope's variables, units of the checks table)."""
    from trainbridge.sweep.summary import summary_display, governing_trains, envelope_limits, summary_columns

    kmh = 3.6 * np.asarray(envelope["speed"].values, dtype=float)
    order = np.argsort(kmh)
    tables = []
    for name in summary_columns(envelope):
        unit, factor = summary_display(name, str(envelope[name].attrs.get("unit", "")))

        def column(suffix):
            key = f"{name}{suffix}"
            if key not in envelope.data_vars:
                return np.full(kmh.size, math.nan)
            return factor * np.asarray(envelope[key].values, dtype=float)

        value, mean, std, characteristic = column(""), column("_mean"), column("_std"), column("_characteristic")
        limit = factor * envelope_limits(envelope, name)
        governing = governing_trains(envelope, name)
        rows = [[Cell(number(kmh[k])), Cell(number(value[k]), {"value": repr(float(value[k] / factor))}),
                 Cell(number(mean[k])), Cell(number(std[k])), Cell(number(characteristic[k])), Cell(number(limit[k])),
                 Cell(governing[k])] for k in order]
        rule = envelope.attrs.get("characteristic_rule", "")
        tables.append(Table(f"statistics-{name}", f"{name} over speed",
                            ["speed [km/h]", f"value [{unit}]", f"mean [{unit}]", f"std [{unit}]",
                             f"characteristic [{unit}]", f"limit [{unit}]", "governing train"], rows,
                            note=f"over {int(envelope.attrs.get('samples', 1) or 1)} sample(s) per speed and train; "
                                 f"characteristic value: {rule}"))
    return tables


def _resonance_table(envelope) -> Table:
    speeds = np.atleast_1d(envelope.attrs.get("resonance_speeds", []))
    orders = np.atleast_1d(envelope.attrs.get("resonance_orders", range(1, len(speeds) + 1)))
    if len(orders) != len(speeds):
        orders = np.arange(1, len(speeds) + 1)
    f0 = envelope.attrs.get("resonance_frequency")
    rows = sorted(([Cell(str(int(i))), Cell(number(3.6 * float(v)), {"value": repr(float(v))})]
                   for v, i in zip(speeds, orders) if math.isfinite(float(v))), key=lambda r: float(r[1].data["value"]))
    note = (f"v_i = f0 d / i (EN 1991-2 6.4.6.2), f0 = {number(f0)} Hz, d the regular spacing of the train's "
            "coaches" if f0 is not None else "v_i = f0 d / i (EN 1991-2 6.4.6.2)")
    return Table("resonance-speeds", "Resonance speeds", ["order i", "speed [km/h]"], rows, note=note)


def _sweep_report(directory: Path) -> ReportContent:
    from trainbridge.indices import check_result
    from trainbridge.results import Result
    from trainbridge.sweep.check import check_sweep
    from trainbridge.sweep.envelope import load_envelope
    from trainbridge.sweep.manifest import MANIFEST, read_manifest
    from trainbridge.sweep.summary import summary_rows

    if not (directory / MANIFEST).is_file():
        raise InputError(f"{directory}: no {MANIFEST}: not a sweep directory")
    manifest = read_manifest(directory / MANIFEST)
    envelope = load_envelope(directory)
    report = check_sweep(directory)  # what `trainbridge check SWEEP_DIR` evaluates
    text, scenario, why_not = _sweep_scenario(directory, manifest)
    cases = manifest.get("cases", {})
    done = sum(1 for e in cases.values() if e.get("status") == "done")
    failed = sum(1 for e in cases.values() if e.get("status") == "failed")
    hashes = [("scenario text", str(manifest.get("scenario_sha256", "–"))),
              ("scenario content (without the speed keys)", str(manifest.get("content_sha256", "–")))]
    hashes += [(f"file {key} ({entry.get('path')})", str(entry.get("sha256")))
               for key, entry in (manifest.get("input_files") or {}).items()]
    made = [("sweep directory", str(directory)), ("scenario file", str(manifest.get("scenario", "–"))),
            ("cases", f"{done} done, {failed} failed"),
            ("solver", str(envelope.attrs.get("solver", "–"))),
            ("computed with version", str(envelope.attrs.get("trainbridge_version", "–"))),
            ("package version", _version()), ("report made", _now())]
    metadata = {}
    governing = _governing_stems(manifest, [r.name for r in report.rows], envelope.attrs.get("line_speed"))
    loaded: dict[str, Any] = {}
    for stem in dict.fromkeys(governing.values()):
        file = _case_file(directory, stem)
        if file is not None:
            loaded[stem] = (file, Result.load(file))
    if loaded:
        metadata = dict(next(iter(loaded.values()))[1].metadata or {})
    sections = [_model_section(scenario, metadata, why_not), _inputs_section(text, metadata, hashes, made),
                Section("checks-section", "Checks", tables=[checks_table(report)],
                        paragraphs=["The governing case of each check over the speeds (up to 1.2 x the line "
                                    "speed when it is known, EN 1991-2 6.4.6.2(1)) and the trains."])]
    header, rows = summary_rows(envelope)
    summary = Table("summary", "Per-speed summary (summary.csv)", header,
                    [[Cell(number(x) if isinstance(x, (float, np.floating, int)) else str(x)) for x in row]
                     for row in rows], note="at each speed the governing value over trains and samples, its limit "
                                            "and the train that governs")
    sections.append(Section("envelopes", "Envelopes over speed", figures=[envelope_figure(envelope)],
                            tables=[_resonance_table(envelope), summary]))
    sections.append(Section("statistics", "Statistics over samples and governing trains",
                            tables=_statistics_tables(envelope)))
    governing_rows, figures = [], []
    for name, stem in governing.items():
        entry = cases[stem]
        file = loaded.get(stem, (None, None))[0]
        governing_rows.append(_cells(name, entry.get("label", stem), number(entry["peaks"].get(name)),
                                     file.name if file is not None else "no results file kept"))
    for k, (stem, (file, result)) in enumerate(loaded.items(), start=1):
        names = ", ".join(n for n, s in governing.items() if s == stem)
        label = cases[stem].get("label", stem)
        figures += result_figures(result, check_result(result), prefix=f"case{k}-",
                                  what=f"{label} (governs {names}): ")
    sections.append(Section("governing-cases", "Histories of the governing cases", figures=figures,
                            tables=[Table("governing", "Governing cases",
                                          ["check", "case", "peak (SI)", "results file"], governing_rows)],
                            paragraphs=[] if figures else ["The sweep kept no results file of its governing cases "
                                                           "(histories = \"none\")."]))
    bridge = str(envelope.attrs.get("bridge") or "")
    kmh = 3.6 * np.asarray(envelope["speed"].values, dtype=float)
    title = (f"Speed sweep {number(kmh.min())}–{number(kmh.max())} km/h" + (f" on {bridge}" if bridge else ""))
    return ReportContent("sweep", directory, title, _version(), _now(), report, sections)


def build_report(path) -> ReportContent:
    """The content of the report of ``path``: a results file of one run, or a sweep directory."""
    path = Path(path)
    if path.is_dir():
        return _sweep_report(path)
    if not path.exists():
        raise InputError(f"{path}: no such results file or sweep directory")
    from trainbridge.sweep.manifest import MANIFEST

    if path.name in (MANIFEST, "sweep.nc", "summary.csv") or path.name.startswith("envelope"):
        if (path.parent / MANIFEST).is_file():  # a file of a sweep: its report is the directory's
            raise InputError(f"{path}: a file of the sweep in {path.parent}; give the sweep directory "
                             f"(trainbridge report {path.parent})")
    return _result_report(path)


__all__ = ["Cell", "ReportContent", "Section", "Table", "build_report", "checks_table", "number"]

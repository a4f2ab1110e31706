"""The sub-commands of ``trainbridge`` (argument objects in, exit code out)."""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from pathlib import Path

from trainbridge._files import terminal_text  # every text printed from a file: no control characters
from trainbridge.cli import EXIT_CASES_FAILED, EXIT_CHECK_FAILED, EXIT_CHECK_INCOMPLETE, EXIT_OK
from trainbridge.errors import InputError, SolverError
from trainbridge.sweep.envelope import is_envelope  # (also importable from here, its former home)



# ---------------------------------------------------------------------------------------- run
def command_run(args) -> int:
    from trainbridge.cli import progress as _progress
    from trainbridge.cli.sweep import run_one, select_case
    from trainbridge.scenario import load_scenario

    started = time.perf_counter()
    scenario = load_scenario(args.scenario)
    case = select_case(scenario, args.speed, args.train)
    if not getattr(args, "allow_large", False):  # refused before anything is allocated
        scenario.check_memory([case.speed], [case.train] if case.train is not None else None)
    output = args.output or _results_directory(scenario) / f"{_file_name(scenario.name)}.{_default_suffix(scenario)}"
    _check_result_suffix(output)
    wall = {"set-up": time.perf_counter() - started}
    with _progress.ISIProgress(f"{case.label}", quiet=args.quiet) as bar:
        try:
            started = time.perf_counter()
            result = run_one(scenario, case, progress=bar.update)
            wall["simulation"] = time.perf_counter() - started
        except SolverError as err:  # say which case: a sweep's failures are read case by case
            raise type(err)(f"{scenario.path.name} at {case.label}: {err}") from None
    started = time.perf_counter()
    report = _check_one(result, None, {}) if args.check else None
    if report is not None:
        wall["checks"] = time.perf_counter() - started
    started = time.perf_counter()
    written = Path(result.save(output, **scenario.output.save_options)).resolve()
    wall["file"] = time.perf_counter() - started
    it = result.iteration
    if it is not None:
        if it.method == "coupled":
            state = "coupled solution (every step, no iteration)"
        else:
            state = f"{it.method} {'converged' if it.converged else 'NOT converged'} in {it.passes} passes"
        print(terminal_text(f"{case.label}: {state}, {it.wall_time_total:.2f} s"), file=sys.stderr)
    # where the wall time went (process start and imports before the scenario was read not included)
    size = written.stat().st_size / 1e6
    print(terminal_text(f"{case.label}: wall time " + ", ".join(f"{k} {v:.2f} s" for k, v in wall.items())
                        + f" ({size:.1f} MB written)"), file=sys.stderr)
    subsystem = (result.metadata or {}).get("bridge_subsystem")
    if subsystem:  # a bridge of another program: say which, and what the run could not do
        print(terminal_text(f"{case.label}: bridge {subsystem['name']!r}: {subsystem['description']}; "
                            f"{result.metadata.get('static_pass', '')}"), file=sys.stderr)
    print(terminal_text(str(written)))
    if report is not None:
        return _print_report(report, as_json=False)
    return EXIT_OK


# -------------------------------------------------------------------------------------- sweep
def command_sweep(args) -> int:
    from trainbridge.scenario import load_scenario
    from trainbridge.sweep import run_sweep
    from trainbridge.sweep.summary import summary_table

    scenario = load_scenario(args.scenario)
    speeds = parse_speeds(args.speeds) if args.speeds else None
    output = args.output or _results_directory(scenario) / f"{_file_name(scenario.name)}-sweep"
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: expected a positive number of processes, got {args.workers}")
    history_speeds = parse_speeds(args.history_speeds) if getattr(args, "history_speeds", None) else None
    trains = [t.strip() for t in args.trains.split(",") if t.strip()] if getattr(args, "trains", None) else None
    summary = run_sweep(scenario, output, speeds=speeds, workers=args.workers, scheduler=args.scheduler,
                        allow_large=bool(getattr(args, "allow_large", False)),
                        quiet=args.quiet, retry_failed=args.retry_failed, trains=trains,
                        samples=getattr(args, "samples", None), histories=getattr(args, "histories", None),
                        history_speeds=history_speeds, solver=getattr(args, "solver", None),
                        characteristic=getattr(args, "characteristic", None), security=_tls_security(args))
    print(terminal_text(f"{output}: {summary.done} cases done ({summary.computed} computed now, {summary.skipped} "
                        f"kept from before), {len(summary.failed)} failed; solver {summary.solver}, "
                        f"{summary.seconds:.2f} s"), file=sys.stderr)
    for label, message in summary.failed.items():
        print(terminal_text(f"  FAILED {label}: {message}"), file=sys.stderr)
    if summary.envelope is not None:
        print(terminal_text(summary_table(summary.envelope)))
        if summary.report is not None:
            verdict = "PASS" if summary.report.passed else "FAIL" if summary.report.failed else "INCOMPLETE"
            print(terminal_text(f"check of the sweep: {verdict} (details: trainbridge check {output})"))
    if summary.summary_path is not None:
        if getattr(args, "summary_csv", None) is not None:
            import shutil

            shutil.copyfile(summary.summary_path, args.summary_csv)
        print(terminal_text(str(summary.dataset_path)))
    if summary.envelope_path is not None:
        print(terminal_text(str(summary.envelope_path)))
    return EXIT_CASES_FAILED if summary.failed else EXIT_OK


def _tls_security(args):
    """The Dask security of ``--tls-ca-file/--tls-cert/--tls-key`` (None: none given)."""
    from trainbridge.sweep.cases import tls_security

    return tls_security(getattr(args, "tls_ca_file", None), getattr(args, "tls_cert", None),
                        getattr(args, "tls_key", None))


def parse_speeds(text: str) -> list[float]:
    """``"160:420:10"`` (km/h: START, START + STEP, ... up to STOP, and STOP itself when it is off
    the grid) or ``"160,200,250"`` -> distinct speeds in m/s."""
    what = "START:STOP:STEP in km/h (e.g. 160:420:10) or a comma list (e.g. 160,250,300)"
    try:
        if ":" in text:
            start, stop, step = (float(p) for p in text.split(":"))  # ValueError unless three numbers
        else:
            values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise InputError(f"--speeds {text!r}: expected {what}") from None
    if ":" in text:
        if not all(math.isfinite(v) for v in (start, stop, step)):
            raise InputError(f"--speeds {text!r}: expected finite numbers in {what}")
        if not (0 < start <= stop and step > 0):
            raise InputError(f"--speeds {text!r}: expected 0 < START <= STOP and STEP > 0")
        n = int(math.floor((stop - start) / step * (1 + 1e-12) + 1e-9))  # grid points after START, none past STOP
        if n >= 100000:
            raise InputError(f"--speeds {text!r}: {n + 1} speeds is more than 100000")
        values = [start + k * step for k in range(n + 1)]
        if values[-1] < stop * (1 - 1e-9):
            values.append(stop)
    from trainbridge._speed import RANGE_TEXT, kmh_to_ms, speed_in_range_kmh

    if not values or not all(speed_in_range_kmh(v) for v in values):  # the schema's range
        raise InputError(f"--speeds {text!r}: expected speeds in {RANGE_TEXT}")
    stems = [f"{v:07.2f}" for v in values]  # the resolution of the case file names
    twice = sorted({f"{v:g}" for v, s in zip(values, stems) if stems.count(s) > 1})
    if twice:
        raise InputError(f"--speeds {text!r}: {', '.join(twice)} km/h given twice (to 0.01 km/h, the resolution "
                         "of the case file names); expected distinct speeds")
    return [kmh_to_ms(v) for v in values]  # the scenario's conversion: the same floats


# -------------------------------------------------------------------------------------- check
def command_check(args) -> int:
    limits = _parse_limits(args.limit)
    path = args.results
    if path.is_dir() or is_envelope(path):
        from trainbridge.cli.sweep import check_sweep

        report = check_sweep(path, code=args.code, limits=limits)
    else:
        report = _check_one(_load_result(path), args.code, limits)
    return _print_report(report, as_json=args.json)


def _check_one(result, code, limits):
    from trainbridge.indices import check_result

    return check_result(result, code=code, limits=limits or None)


def _print_report(report, as_json: bool) -> int:
    if as_json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print(terminal_text(report.table()))
    if report.passed:
        return EXIT_OK
    return EXIT_CHECK_FAILED if report.failed else EXIT_CHECK_INCOMPLETE


def _parse_limits(items: list[str]) -> dict[str, float]:
    from trainbridge.indices.registry import parse_limit_option  # NAME=VALUE, the value in SI or with a unit

    return dict(parse_limit_option(item) for item in items)


# --------------------------------------------------------------------------------------- plot
def command_plot(args) -> int:
    from trainbridge import plots

    formats = tuple(f.strip().lower() for f in args.format.split(",") if f.strip())
    bad = [f for f in formats if f not in ("png", "pdf", "svg")]
    if bad or not formats:
        raise InputError(f"--format {args.format!r}: expected a comma list of png, pdf, svg")
    import matplotlib  # noqa: F401 - before any work: a missing [plot] extra is reported (exit 2) by main
    path = args.results
    if path.is_dir() or is_envelope(path):
        from trainbridge.cli.sweep import load_envelope

        obj = load_envelope(path)
        directory = args.output or (path if path.is_dir() else path.parent) / "figures"
    else:
        obj = _load_result(path)
        directory = args.output or path.with_name(path.stem + "-figures")
    for written in plots.save_figures(obj, directory, formats=formats):
        print(terminal_text(str(written)))
    return EXIT_OK


# --------------------------------------------------------------------------------------- info
def command_info(args) -> int:
    from trainbridge.cli.estimate import estimate, estimate_lines
    from trainbridge.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    summary = scenario.summary()
    estimates = estimate(scenario)
    if args.json:
        from trainbridge.results import json_default

        print(json.dumps({**summary, "estimates": estimates}, indent=2, default=json_default))
    else:
        print(terminal_text("\n".join([scenario.summary_text(), *estimate_lines(estimates)])))
    return EXIT_OK


# ------------------------------------------------------------------------------------- report
def command_report(args) -> int:
    from trainbridge.report import write_report

    import matplotlib  # noqa: F401 - before any work: a missing [plot] extra is reported (exit 2) by main
    for written in write_report(args.results, args.output, pdf=args.pdf):
        print(terminal_text(str(written)))
    return EXIT_OK


# ------------------------------------------------------------------------------------- export
def command_export(args) -> int:
    from trainbridge.export import export

    for written in export(args.results, args.format, args.output, what=args.what, every=args.every):
        print(terminal_text(str(written)))
    return EXIT_OK


# --------------------------------------------------------------------------------------- list
def command_list(args) -> int:
    from trainbridge.cli.listing import listing, listing_text

    data = listing(list(dict.fromkeys(args.what)))
    print(json.dumps(data, indent=2) if args.json else terminal_text(listing_text(data)))
    return EXIT_OK


# ------------------------------------------------------------------------------------ helpers
def _results_directory(scenario) -> Path:
    """[output] directory (resolved against the scenario's folder), else the working directory."""
    directory = getattr(getattr(scenario, "output", None), "directory", None)
    if directory is None:
        return Path.cwd()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    return directory


def _file_name(name: str) -> str:
    """A scenario's name (the file's stem when it gives none) as a file name: the one safe-name rule."""
    from trainbridge._files import safe_file_name

    return safe_file_name(name)


def _default_suffix(scenario) -> str:
    fmt = getattr(getattr(scenario, "output", None), "format", "netcdf")
    return "npz" if fmt == "npz" else "nc"


def _check_result_suffix(path: Path) -> None:
    """Refuse, before a run, an output it could not write (the run's work would be lost)."""
    from trainbridge.results import RESULT_SUFFIXES  # here: `list` and `--help` need no numpy

    if path.is_dir():
        raise InputError(f"-o {path}: is a directory; expected a results file name ({', '.join(RESULT_SUFFIXES)})")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"-o {path}: the directory {parent} does not exist")
    try:  # a real write: permissions, read-only or special file systems (as root os.access says yes)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as err:
        raise InputError(f"-o {path}: cannot write in the directory {parent} ({err.strerror or err})") from None
    if path.suffix.lower() not in RESULT_SUFFIXES:
        raise InputError(f"{path}: results file suffix {path.suffix!r} unknown; expected one of {RESULT_SUFFIXES}")


def _load_result(path: Path):
    from trainbridge.results import Result

    if not path.exists():
        raise InputError(f"{path}: no such results file")
    return Result.load(path)


__all__ = ["command_run", "command_sweep", "command_check", "command_plot", "command_info", "command_list",
           "command_report", "command_export",
           "parse_speeds"]

"""The ``trainbridge`` command: run, sweep, check, plot and describe scenario files.

Exit codes (scripts may rely on them):

====  =====================================================================
0     success; for ``check``: every check passed
1     ``check``: at least one check failed (the table says which)
2     bad input: command line, scenario file, results file (message names file and key)
3     numerical trouble: singular or mechanism bridge, NaN, non-converged iteration
4     ``sweep``: some cases failed (the others finished and are kept)
5     ``check``: no check failed, but some could not be evaluated (the table says why)
70    an internal error (a bug: please report it with the ``--debug`` traceback)
130   interrupted (Ctrl-C); finished cases of a sweep are kept
====  =====================================================================

Errors are printed as one line ``trainbridge: error: ...``; ``--debug`` shows the traceback.
Numbers a person reads count from 1 (span 1, vehicle 1, case 1), as ``docs/conventions.md`` says.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

# The codes and the classification of an exception live below the command line (a sweep's failed
# case gets them too); they stay importable from here.
from trainbridge._exit_codes import (EXIT_CASES_FAILED, EXIT_CHECK_FAILED, EXIT_CHECK_INCOMPLETE, EXIT_INPUT,
                                     EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_NUMERICAL, EXIT_OK, OPTIONAL_EXTRAS,
                                     classify)


class _Parser(argparse.ArgumentParser):
    """argparse with our exit code for usage errors (argparse's own is also 2)."""

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(EXIT_INPUT, f"trainbridge: error: {message}\n")


def _library_part(text: str) -> str:
    """One argument of ``list`` (argparse's choices reject the empty default of nargs='*')."""
    if text not in ("trains", "vehicles", "spectra"):
        raise argparse.ArgumentTypeError(f"{text!r}: expected trains, vehicles or spectra")
    return text


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="trainbridge", description="Dynamic analysis of coupled train-bridge systems.",
                     epilog="Exit codes: 0 ok, 1 a check failed, 2 bad input, 3 numerical trouble, "
                            "4 some sweep cases failed, 5 checks incomplete, 70 internal error, 130 interrupted.")
    parser.add_argument("--version", action="store_true", help="print the package version and exit")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", help="show the full traceback of an error")
    common.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("run", parents=[common], help="run one case of a scenario",
                       description="Run one crossing (one train, one speed) of SCENARIO and write the results file.")
    p.add_argument("scenario", type=Path, metavar="SCENARIO")
    p.add_argument("-o", "--output", type=Path, metavar="RESULTS",
                   help="results file (.nc/.h5: NetCDF4/HDF5, .npz); default <scenario name>.nc here")
    p.add_argument("--speed", metavar="KMH", type=float,
                   help="the speed [km/h] when the scenario lists several")
    p.add_argument("--train", metavar="NAME", help="the train when the scenario lists several")
    p.add_argument("--check", action="store_true", help="print the checks of the result after the run")
    p.add_argument("--allow-large", action="store_true",
                   help="run even if the case's memory estimate (info) exceeds the memory available")

    p = sub.add_parser("sweep", parents=[common], help="run a scenario over speeds (and trains), resumable",
                       description="Run every case of SCENARIO (each train, speed and irregularity sample) into "
                                   "a directory. Each finished case is kept in sweep.json, so a re-run skips "
                                   "finished cases; a failed case is reported and the others go on. At the end "
                                   "the sweep dataset (sweep.nc: every case's peaks, where and when, statistics "
                                   "over samples), the envelope over speeds (envelope.nc) and a per-speed "
                                   "summary (summary.csv) are written, and the envelope is checked.")
    p.add_argument("scenario", type=Path, metavar="SCENARIO")
    p.add_argument("--speeds", metavar="START:STOP:STEP",
                   help="speeds in km/h, STOP included (e.g. 160:420:10) or a comma list; default: the scenario's")
    p.add_argument("-o", "--output", type=Path, metavar="DIR", help="output directory; default <scenario name>-sweep")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed cluster (e.g. tcp://host:8786); the output directory must "
                        "be on a file system the workers share")
    p.add_argument("--tls-ca-file", type=Path, metavar="PEM",
                   help="a TLS scheduler (tls://): the certificate authority of the cluster's certificates "
                        "(default: Dask's configuration, distributed.comm.tls)")
    p.add_argument("--tls-cert", type=Path, metavar="PEM", help="a TLS scheduler: this client's certificate")
    p.add_argument("--tls-key", type=Path, metavar="PEM",
                   help="a TLS scheduler: this client's private key (default: in the --tls-cert file)")
    p.add_argument("--retry-failed", action="store_true", help="run again the cases that failed before")
    p.add_argument("--trains", metavar="NAMES", help="comma list of the scenario's trains to run (default: all)")
    p.add_argument("--samples", type=int, metavar="N", help="the first N irregularity samples (default: all)")
    p.add_argument("--histories", choices=("governing", "all", "none"),
                   help="results files (histories) written: the governing case of each check (default), "
                        "every case, or none; the sweep dataset sweep.nc holds every case's peaks")
    p.add_argument("--history-speeds", metavar="KMH",
                   help="speeds whose cases get their results files too (as --speeds)")
    p.add_argument("--solver", choices=("auto", "modal", "fe"),
                   help="moving forces on our own bridge: the modal kernel (auto, when available) or the "
                        "time-stepping FE path")
    p.add_argument("--characteristic", metavar="RULE",
                   help="characteristic value over samples: 'en1990' (default, mean + k_n std, EN 1990 D.7.2), "
                        "'mean + K std' or 'quantile Q'")
    p.add_argument("--allow-large", action="store_true",
                   help="run even if a case's memory estimate (info) exceeds the memory available")
    p.add_argument("--summary-csv", type=Path, metavar="PATH",
                   help="also copy the per-speed summary (summary.csv in the sweep directory) to PATH")

    p = sub.add_parser("check", parents=[common], help="indices against their limits: a pass/fail table",
                       description="Check a results file (one case) or a sweep directory / envelope file.")
    p.add_argument("results", type=Path, metavar="RESULTS")
    p.add_argument("--code", choices=("EN", "TB10621"), help="limit set (default: the scenario's, else EN)")
    p.add_argument("--limit", action="append", default=[], metavar="NAME=VALUE",
                   help="override one limit (SI units); may be repeated")
    p.add_argument("--json", action="store_true", help="print the report as JSON")

    p = sub.add_parser("plot", parents=[common], help="figures of a results file or a sweep",
                       description="Write the figures of a results file (histories, forces, car body, "
                                   "residuals) or of a sweep (envelopes with limits).")
    p.add_argument("results", type=Path, metavar="RESULTS")
    p.add_argument("-o", "--output", type=Path, metavar="DIR",
                   help="directory for the figures (default: beside RESULTS)")
    p.add_argument("--format", default="png", metavar="FMT", help="comma list of png, pdf, svg (default png)")

    p = sub.add_parser("info", parents=[common], help="model summary of a scenario",
                       description="DOFs, masses, the first frequencies with their mode type, time step and "
                                   "memory estimate of SCENARIO.")
    p.add_argument("scenario", type=Path, metavar="SCENARIO")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")

    p = sub.add_parser("report", parents=[common], help="a report to hand in: one HTML file (and a PDF)",
                       description="Write one self-contained HTML file of a results file or a sweep directory: "
                                   "the model (spans, masses, modes, damping), the inputs and their hashes, the "
                                   "checks table (as trainbridge check), the envelopes or histories with limits; "
                                   "--pdf also prints it to PDF with a headless Chromium (docs/report.md).")
    p.add_argument("results", type=Path, metavar="RESULTS|SWEEP_DIR")
    p.add_argument("-o", "--output", type=Path, metavar="REPORT.html",
                   help="the HTML file (default: report.html in a sweep directory, <results>-report.html beside "
                        "a results file); the PDF is written beside it")
    p.add_argument("--pdf", action="store_true", help="also print the report to PDF (needs Debian's chromium)")

    p = sub.add_parser("export", parents=[common], help="tables as CSV or Excel, the deck's motion for ParaView",
                       description="Export a results file (histories, peaks, checks) or a sweep directory "
                                   "(envelope, peaks, checks) as CSV files or one Excel workbook, headers with "
                                   "units; or a results file's deck motion as a VTK (.vtu + .pvd) or XDMF time "
                                   "series for ParaView (docs/export.md).")
    p.add_argument("results", type=Path, metavar="RESULT|SWEEP_DIR")
    p.add_argument("--format", required=True, choices=("csv", "xlsx", "vtk", "xdmf"),
                   help="csv: a directory of <table>.csv; xlsx: one workbook, a sheet per table; vtk/xdmf: "
                        "the deck's motion over time")
    p.add_argument("-o", "--output", type=Path, metavar="OUT",
                   help="directory (csv, vtk), .xlsx or .xdmf file; default beside RESULT (in SWEEP_DIR)")
    p.add_argument("--what", action="append", choices=("histories", "peaks", "checks", "envelope"),
                   help="a table to export (may be repeated; default: all the input has)")
    p.add_argument("--every", type=int, default=1, metavar="N",
                   help="every N-th time step of the histories and the deck's motion (default 1: all)")

    p = sub.add_parser("list", parents=[common], help="the bundled trains, vehicles and track spectra",
                       description="The library shipped with the package, each entry with its sources and the "
                                   "scenario key that names it.")
    p.add_argument("what", nargs="*", type=_library_part, metavar="WHAT",
                   help="trains, vehicles and/or spectra (default: all three)")
    p.add_argument("--json", action="store_true", help="print the entries as JSON")
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version:
        from trainbridge import __version__

        print(__version__)
        return EXIT_OK
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    debug = getattr(args, "debug", False)
    _escape_warnings()
    try:
        from trainbridge.cli import commands

        return getattr(commands, f"command_{args.command}")(args)
    except KeyboardInterrupt:
        print("trainbridge: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as err:  # one clear line unless --debug
        if debug:
            raise
        code, message = classify(err)
        from trainbridge._files import terminal_text  # a message may quote a file: no control characters

        print(terminal_text(f"trainbridge: error: {message}"), file=sys.stderr)
        if code == EXIT_INTERNAL:
            print("trainbridge: this is a bug; run again with --debug and report the traceback", file=sys.stderr)
        return code


def _escape_warnings() -> None:
    """Warnings printed with their control characters escaped: a warning may quote a name from a
    file (a bridge, a section), which must not move the cursor or retitle the terminal."""
    import warnings

    from trainbridge._files import terminal_text

    show = warnings.showwarning

    def escaped(message, category, filename, lineno, file=None, line=None):
        show(terminal_text(str(message)), category, filename, lineno, file, line)

    warnings.showwarning = escaped


__all__ = ["main", "build_parser", "classify", "OPTIONAL_EXTRAS", "EXIT_OK", "EXIT_CHECK_FAILED", "EXIT_INPUT",
           "EXIT_NUMERICAL", "EXIT_CASES_FAILED", "EXIT_CHECK_INCOMPLETE", "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

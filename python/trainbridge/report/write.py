"""Write a report: the HTML file, and its PDF when asked."""

from __future__ import annotations

from pathlib import Path

from trainbridge.errors import InputError

REPORT_NAME = "report.html"


def default_output(path: Path) -> Path:
    """``<sweep dir>/report.html``, or ``<results stem>-report.html`` beside a results file."""
    return path / REPORT_NAME if path.is_dir() else path.with_name(f"{path.stem}-report.html")


def write_report(path, output=None, pdf: bool = False) -> list[Path]:
    """Write the report of ``path`` (a results file or a sweep directory) to ``output`` (default
    :func:`default_output`) and, with ``pdf``, the PDF beside it (same name, ``.pdf``), printed by
    a headless browser (:func:`trainbridge.report.pdf.print_pdf`; without one an InputError names
    what to install, before any work). Returns the paths written."""
    from trainbridge.report.content import build_report
    from trainbridge.report.html import render_html
    from trainbridge.report.pdf import print_pdf, require_browser
    from trainbridge._files import write_atomic

    path = Path(path)
    output = Path(output) if output is not None else default_output(path)
    if output.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"-o {output}: expected an .html file name")
    if output.is_dir():
        raise InputError(f"-o {output}: is a directory; expected an .html file name")
    if not output.parent.is_dir():
        raise InputError(f"-o {output}: the directory {output.parent} does not exist")
    browser = require_browser() if pdf else None
    text = render_html(build_report(path)).encode("utf-8")
    written = [write_atomic(output, lambda tmp: Path(tmp).write_bytes(text), need=len(text))]
    if pdf:
        written.append(print_pdf(output, output.with_suffix(".pdf"), browser=browser))
    return written


__all__ = ["REPORT_NAME", "default_output", "write_report"]

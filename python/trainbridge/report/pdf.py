"""The PDF of a report: the HTML file printed by a real headless browser (Chromium's
``--headless --print-to-pdf``), so that the PDF is the page a person sees, figures and tables
included. Debian: ``apt-get install chromium``; another browser by ``TRAINBRIDGE_BROWSER``."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from trainbridge.errors import InputError, SolverError

#: The executables tried, in order (Debian's chromium first), after ``$TRAINBRIDGE_BROWSER``.
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: What to install when none is found.
INSTALL_HINT = ("a headless Chromium: on Debian/Ubuntu apt-get install chromium (the Makefile's APT_PACKAGES "
                "have it), or set TRAINBRIDGE_BROWSER to a Chromium or Chrome executable")
#: Seconds a print may take: a report of a few MB prints in a few seconds; a hung browser is stopped.
TIMEOUT = 180.0


def find_browser() -> str | None:
    """The path of the headless browser the PDF is printed with, None when there is none."""
    given = os.environ.get("TRAINBRIDGE_BROWSER")
    if given:
        found = shutil.which(given)
        return found
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    return None


def require_browser() -> str:
    """:func:`find_browser`, or an InputError (exit 2) naming what to install."""
    browser = find_browser()
    if browser is None:
        given = os.environ.get("TRAINBRIDGE_BROWSER")
        where = f"TRAINBRIDGE_BROWSER={given!r} is not an executable; " if given else "no browser found; "
        raise InputError(f"--pdf: {where}the PDF is printed by {INSTALL_HINT}")
    return browser


def browser_command(browser: str, html: Path, pdf: Path, profile: Path) -> list[str]:
    """The command line that prints ``html`` to ``pdf`` (a fresh profile directory: concurrent
    prints do not share a browser's lock; no sandbox as root, where Chromium refuses it)."""
    command = [browser, "--headless", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
               "--disable-extensions", f"--user-data-dir={profile}", "--no-pdf-header-footer",
               f"--print-to-pdf={pdf}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        command.append("--no-sandbox")
    return command + [html.resolve().as_uri()]


def print_pdf(html, pdf, browser: str | None = None, timeout: float = TIMEOUT) -> Path:
    """Print the HTML file ``html`` to ``pdf`` with the headless browser; the file is written under
    a temporary name and renamed when complete (a failed print leaves no partial PDF)."""
    browser = browser or require_browser()
    html, pdf = Path(html), Path(pdf)
    with tempfile.TemporaryDirectory(prefix="trainbridge-print-") as tmp:
        out = Path(tmp) / "report.pdf"
        try:
            done = subprocess.run(browser_command(browser, html, out, Path(tmp) / "profile"), capture_output=True,
                                  text=True, timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise SolverError(f"{browser}: printing {html} to PDF took more than {timeout:g} s") from None
        if done.returncode != 0 or not out.is_file() or out.read_bytes()[:5] != b"%PDF-":
            tail = " ".join((done.stderr or "").strip().splitlines()[-3:])
            raise SolverError(f"{browser} did not print {html} to a PDF (exit {done.returncode}): {tail}")
        pdf.parent.mkdir(parents=True, exist_ok=True)
        partial = pdf.with_name(f".{pdf.name}.{os.getpid()}.partial")
        shutil.copyfile(out, partial)
        os.replace(partial, pdf)
    return pdf


__all__ = ["BROWSERS", "INSTALL_HINT", "browser_command", "find_browser", "print_pdf", "require_browser"]

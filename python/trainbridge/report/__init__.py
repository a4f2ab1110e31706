"""A report to hand in: one self-contained HTML file (and a PDF printed from it by a headless
browser) of a results file or a sweep directory.

``write_report(path, output=None, pdf=False)`` writes it; ``build_report(path)`` gives the
:class:`ReportContent` (what the report states) and :func:`render_html` its HTML. The report holds:

- the model: spans, masses (total, per length), the lowest frequencies with their mode type and
  the damping ratio the model gives each mode (:func:`trainbridge.report.model.damping_rows`);
- the inputs: the scenario text (or, for a result of the Python API, its metadata) with its
  SHA-256 hashes (those the sweep's manifest records), the package version and the date;
- the checks table, made by the same code as ``trainbridge check`` (one result:
  :func:`trainbridge.indices.check_result`; a sweep: :func:`trainbridge.sweep.check.check_sweep`);
- for a sweep: the envelopes with limits and resonance speeds, the statistics over samples, the
  governing train per speed and the histories of the governing cases; for one result: the deck and
  vehicle histories the checks read. Every figure is made by :mod:`trainbridge.plots` and embedded
  as a base64 PNG: the file needs no network and no other file (docs/report.md).
"""

from __future__ import annotations

from trainbridge.report.content import ReportContent, build_report
from trainbridge.report.html import render_html
from trainbridge.report.pdf import find_browser, print_pdf
from trainbridge.report.write import write_report

__all__ = ["ReportContent", "build_report", "render_html", "write_report", "find_browser", "print_pdf"]

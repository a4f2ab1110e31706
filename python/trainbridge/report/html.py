"""The HTML of a report: one file, its style inline, every figure a base64 PNG (``data:`` URL), no
script and no reference to another file or the network. Every text from a file is escaped."""

from __future__ import annotations

import base64
from html import escape
from string import Template

from trainbridge.report.content import ReportContent, Section, Table

#: The page: A4 for printing, tables and figures kept whole on a page where they fit.
STYLE = """
@page { size: A4; margin: 14mm 12mm; }
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; font-size: 10pt; color: #111; margin: 1.5em auto;
       max-width: 62em; line-height: 1.35; }
h1 { font-size: 16pt; margin-bottom: 0.2em; }
h2 { font-size: 13pt; border-bottom: 1px solid #999; margin-top: 1.4em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 8.5pt; page-break-inside: auto; width: 100%; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.2em; }
th, td { border: 1px solid #bbb; padding: 2px 5px; vertical-align: top; text-align: left; }
th { background: #eee; overflow-wrap: anywhere; }
tr { page-break-inside: avoid; }
td.number { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td[data-verdict="pass"], .verdict.PASS { color: #075e07; font-weight: bold; }
td[data-verdict="fail"], .verdict.FAIL { color: #a00; font-weight: bold; }
td[data-verdict="not-evaluated"], .verdict.INCOMPLETE { color: #8a5a00; font-weight: bold; }
td[data-verdict="info"] { color: #1f4e8a; font-weight: bold; }
p.note { font-size: 8pt; color: #444; margin-top: 0; }
p.verdict { font-size: 13pt; }
figure { margin: 0.8em 0; page-break-inside: avoid; }
figure img { max-width: 100%; height: auto; }
figcaption { font-size: 8.5pt; color: #333; }
pre { font-size: 7.5pt; background: #f6f6f6; padding: 0.5em; white-space: pre-wrap; word-break: break-all; }
"""

PAGE = Template("""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="trainbridge $version">
<title>$title</title>
<style>$style</style>
</head>
<body data-report-kind="$kind">
<h1>$title</h1>
<p>trainbridge $version, report made $date from <code>$source</code></p>
<p class="verdict $verdict" id="verdict">Verdict: <strong>$verdict</strong></p>
$sections
</body>
</html>
""")


def _attributes(data: dict[str, str]) -> str:
    return "".join(f' data-{escape(k)}="{escape(str(v))}"' for k, v in data.items())


def _table(table: Table) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in table.header)
    body = []
    for row in table.rows:
        cells = []
        for cell in row:
            css = ' class="number"' if "value" in cell.data else ""
            cells.append(f"<td{css}{_attributes(cell.data)}>{escape(cell.text)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    note = f'<p class="note">{escape(table.note)}</p>' if table.note else ""
    head_row = f"<thead><tr>{head}</tr></thead>" if any(table.header) else ""
    return (f'<table id="{escape(table.id)}"><caption>{escape(table.caption)}</caption>{head_row}'
            f"<tbody>{''.join(body)}</tbody></table>{note}")


def _section(section: Section) -> str:
    out = [f'<section id="{escape(section.id)}">', f"<h2>{escape(section.title)}</h2>"]
    out += [f"<p>{escape(p)}</p>" for p in section.paragraphs]
    out += [_table(t) for t in section.tables]
    for fig in section.figures:
        data = base64.b64encode(fig.png).decode("ascii")
        out.append(f'<figure id="{escape(fig.id)}"><img alt="{escape(fig.caption)}" src="data:image/png;base64,{data}">'
                   f"<figcaption>{escape(fig.caption)}</figcaption></figure>")
    if section.preformatted is not None:
        out.append(f'<pre id="{escape(section.id)}-text">{escape(section.preformatted)}</pre>')
    out.append("</section>")
    return "\n".join(out)


def render_html(content: ReportContent) -> str:
    """The report as one self-contained HTML document."""
    return PAGE.substitute(version=escape(content.version), title=escape(content.title), style=STYLE,
                           kind=escape(content.kind), date=escape(content.date), source=escape(str(content.source)),
                           verdict=escape(content.verdict), sections="\n".join(_section(s) for s in content.sections))


__all__ = ["render_html", "STYLE"]

"""The HTML around the figures: one self-contained page (inline CSS, no script, no font or
image fetched from anywhere), tables, status badges; ``<details>`` to fold tables away.

The one line of a page that may change between two reports of the same inputs is the
``generated`` line (wall-clock date and duration); everything else is a function of the inputs.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

__all__ = ["GENERATED_CLASS", "badge", "esc", "page", "plural", "section", "table"]

GENERATED_CLASS = "generated"

# Status colours are darker shades than the trajectory colours of the plots, so a screenshot's
# red and green pixels come from the trajectories, not from the badges.
_CSS = """
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif;
  margin: 0; color: #1d1d1f; background: #fafafa; line-height: 1.45; }
header { background: #24292f; color: #f6f8fa; padding: 14px 28px; }
header h1 { margin: 0; font-size: 1.35rem; font-weight: 600; }
header a { color: #c9d1d9; }
header .crumbs { font-size: 0.85rem; margin-bottom: 2px; }
main { max-width: 1180px; margin: 0 auto; padding: 10px 28px 40px; }
section { background: #fff; border: 1px solid #e1e4e8; border-radius: 8px; padding: 6px 18px 14px;
  margin: 18px 0; }
h2 { font-size: 1.1rem; margin: 12px 0 8px; }
h3 { font-size: 0.98rem; margin: 12px 0 6px; }
table { border-collapse: collapse; font-size: 0.88rem; margin: 6px 0; }
th, td { border-bottom: 1px solid #eaecef; padding: 4px 10px; text-align: left;
  vertical-align: top; }
th { background: #f3f4f6; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace;
  font-size: 0.82rem; }
pre { background: #f6f8fa; border: 1px solid #eaecef; border-radius: 6px; padding: 8px 10px;
  overflow-x: auto; white-space: pre-wrap; }
.badge { display: inline-block; min-width: 3.6em; text-align: center; border-radius: 4px;
  padding: 0 6px; font-weight: 600; font-size: 0.8rem; }
.PASS { background: #dcf5e3; color: #0b5323; }
.FAIL { background: #fde2e1; color: #8a1512; }
.ERROR { background: #efe2f7; color: #5b1f7d; }
.INVALID { background: #ececec; color: #444; }
.NONE { color: #888; }
.figure svg { max-width: 100%; height: auto; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(260px, 1fr)); gap: 12px; }
.grid a { text-decoration: none; color: inherit; }
.grid .cell { border: 1px solid #eaecef; border-radius: 6px; padding: 4px; background: #fff; }
.grid .cell:hover { border-color: #8b949e; }
.grid .caption { font-size: 0.82rem; padding: 2px 6px; }
.files a { margin-right: 12px; }
.thumbs { grid-template-columns: repeat(auto-fill, minmax(200px, 1fr)); }
.thumb svg { display: block; margin: 0 auto; max-width: 100%; height: auto; }
details.status { margin: 6px 0; }
details.status summary { cursor: pointer; font-size: 0.9rem; padding: 2px 0; }
.key span { display: inline-block; width: 22px; height: 4px; margin: 0 4px 2px 10px;
  vertical-align: middle; }
p.generated { color: #57606a; font-size: 0.8rem; }
"""


def esc(value: object) -> str:
    return html.escape(str(value), quote=True)


def plural(count: float, noun: str, many: str | None = None) -> str:
    """``1 turn``, ``2 turns``, ``0 turns`` (``many``: an irregular plural)."""
    word = noun if count == 1 else (many or f"{noun}s")
    return f"{count:g} {word}"


def badge(status: str) -> str:
    known = status if status in ("PASS", "FAIL", "ERROR", "INVALID") else "NONE"
    return f'<span class="badge {known}">{esc(status)}</span>'


def table(
    headers: Sequence[str], rows: Iterable[Sequence[str]], *, numeric: Sequence[int] = ()
) -> str:
    """A table; cells are HTML already (escape text with :func:`esc`); ``numeric`` columns
    align right."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    head = f"<tr>{head}</tr>\n" if any(headers) else ""
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{cell}</td>' if i in numeric else f"<td>{cell}</td>"
            for i, cell in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return "<table>\n" + head + "\n".join(body) + "\n</table>"


def section(title: str, *parts: str, anchor: str | None = None) -> str:
    ident = f' id="{esc(anchor)}"' if anchor else ""
    return f"<section{ident}>\n<h2>{esc(title)}</h2>\n" + "\n".join(parts) + "\n</section>"


def page(
    title: str,
    body: str,
    *,
    generated: str | None = None,
    crumbs: Sequence[tuple[str, str]] = (),
) -> str:
    """A whole page.  ``crumbs``: (link, text) pairs shown above the title; ``generated``: the
    metadata line that may differ between two identical reports (kept on its own line)."""
    links = " / ".join(f'<a href="{esc(href)}">{esc(text)}</a>' for href, text in crumbs)
    lines = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{esc(title)}</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        "<body>",
        "<header>",
        f'<div class="crumbs">{links}</div>' if links else "",
        f"<h1>{esc(title)}</h1>",
        "</header>",
        "<main>",
    ]
    if generated is not None:
        lines.append(f'<p class="{GENERATED_CLASS}">{esc(generated)}</p>')
    lines += [body, "</main>", "</body>", "</html>", ""]
    return "\n".join(line for line in lines if line)

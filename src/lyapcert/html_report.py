"""A proof report as one self-contained HTML page: the verdict table, each obligation's evidence, the figures.

The page has no network access and no external assets: the style is inline, and each figure is a PNG in a
data: URI. Every text from the report is escaped. A reviewer opens the file in a browser.
"""

from __future__ import annotations

import base64
import json
import tempfile
from html import escape as _html_escape
from pathlib import Path

from lyapcert.core.results import jsonable
from lyapcert.core.text import visible
from lyapcert.report import format_margin, witness_text

__all__ = ["report_html", "index_html", "report_figures"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 75em; color: #1b1b1b; line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; margin-top: 2em; }
table { border-collapse: collapse; width: 100%; font-size: 0.92em; }
th, td { border-bottom: 1px solid #ddd; padding: 0.35em 0.5em; text-align: left; vertical-align: top; }
th { background: #f4f4f4; }
.verdict { font-weight: 600; padding: 0.1em 0.45em; border-radius: 0.3em; white-space: nowrap; }
.proved { background: #d5f0dc; color: #17602c; } .holds-numerically { background: #e3ecfa; color: #1f4f91; }
.refuted { background: #f8d7d5; color: #8a1c14; } .inconclusive { background: #fbefd0; color: #7a5a00; }
.mismatch { outline: 2px solid #c0392b; }
.meta { color: #555; font-size: 0.9em; } pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
figure { margin: 1.5em 0; } figcaption { color: #555; font-size: 0.9em; } img { max-width: 100%; }
section.obligation { border-left: 4px solid #ddd; padding-left: 1em; margin: 1.2em 0; }
"""


def escape(text) -> str:
    """Text for the page: HTML's special characters escaped, and every control character written visibly (HTML
    forbids most of them, and a name read from a gain file may hold any)."""
    return _html_escape(visible(text, keep_layout=True))


def _badge(verdict: str) -> str:
    return f'<span class="verdict {escape(verdict)}">{escape(verdict)}</span>'


def _row(o: dict) -> str:
    expected = o.get("expected") or f">= {o.get('required')}"
    as_expected = o.get("expected") is None or o.get("expected") == o.get("verdict")
    cls = "" if as_expected else ' class="mismatch"'
    return (f"<tr{cls}><td><a href=\"#{escape(o['id'])}\">{escape(o['id'])}</a></td><td>{escape(o['label'])}</td>"
            f"<td>{_badge(o['verdict'])}</td><td>{escape(str(expected))}</td>"
            f"<td>{escape(format_margin(o.get('margin')))}</td><td>{escape(o.get('method') or '')}</td>"
            f"<td>{float(o.get('seconds') or 0):.2f} s</td></tr>")


def _evidence(o: dict) -> str:
    parts = [f'<section class="obligation" id="{escape(o["id"])}"><h3>{escape(o["id"])} — {escape(o["label"])} '
             f"{_badge(o['verdict'])}</h3>",
             f"<p>{escape(o.get('statement') or '')}</p>",
             f"<p class=\"meta\">claim: <code>{escape(o.get('math') or '')}</code> · kind {escape(o.get('kind') or '')}"
             f" · method {escape(o.get('method') or '')} · required {escape(str(o.get('required')))}"
             f" · expected {escape(str(o.get('expected')))}</p>",
             f"<p>{escape(o.get('message') or '')}</p>"]
    if o.get("margin") is not None:
        parts.append(f"<p>margin: {escape(format_margin(o['margin']))} {escape(o.get('margin_units') or '')}</p>")
    if o.get("witness"):
        parts.append(f"<p>witness: <code>{escape(witness_text(o['witness']))}</code></p>")
    if o.get("consequence") and o["verdict"] == "refuted":
        parts.append(f"<p>consequence: {escape(o['consequence'])}</p>")
    if o.get("caused_by"):
        parts.append(f"<p>caused by: {escape(', '.join(map(str, o['caused_by'])))}</p>")
    certificates = o.get("certificates") or []
    if certificates:
        labels = ", ".join(str(c.get("label") or c.get("type")) for c in certificates[:12] if isinstance(c, dict))
        more = f" and {len(certificates) - 12} more" if len(certificates) > 12 else ""
        parts.append(f"<p>{len(certificates)} exact certificate(s): {escape(labels)}{escape(more)}</p>")
    if o.get("solver"):
        parts.append(f"<p>solver: <code>{escape(json.dumps(jsonable(o['solver'])))}</code></p>")
    if o.get("details"):
        parts.append("<details><summary>details</summary><pre>"
                     f"{escape(json.dumps(jsonable(o['details']), indent=2, ensure_ascii=False))}</pre></details>")
    parts.append("</section>")
    return "\n".join(parts)


def _figure(caption: str, png: bytes) -> str:
    data = base64.b64encode(png).decode("ascii")
    return (f'<figure><img alt="{escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{escape(caption)}</figcaption></figure>")


def report_html(body: dict, figures=(), figure_note: str = "") -> str:
    """The page of one report (``ProofReport.to_dict()``); ``figures`` is a list of (caption, PNG bytes)."""
    gain_set = body.get("gain_set") or {}
    obligations = body.get("obligations") or []
    mismatches = sum(1 for o in obligations if o.get("expected") not in (None, o.get("verdict")))
    versions = ", ".join(f"{k} {v}" for k, v in (body.get("versions") or {}).items())
    summary = body.get("summary") or {}
    summary_rows = "".join(f"<li>{escape(k.replace('_', ' '))}: {escape(', '.join(map(str, v)))}</li>"
                           for k, v in summary.items() if v)
    figure_html = "".join(_figure(c, p) for c, p in figures)
    if not figures:
        figure_html = f"<p class=\"meta\">{escape(figure_note or 'this proof declares no simulation')}</p>"
    elif figure_note:
        figure_html += f"<p class=\"meta\">{escape(figure_note)}</p>"
    title = f"{body.get('proof', '')} · {gain_set.get('name', '')}"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{escape(title)}</title><style>{_STYLE}</style></head>
<body>
<h1>{escape(body.get('proof', ''))}: {escape(body.get('title', ''))}</h1>
<p class="meta">{escape(body.get('paper', ''))}</p>
<p>gain set <b>{escape(gain_set.get('name', ''))}</b> ({escape(str(gain_set.get('path', '')))}, sha256
<code>{escape(str(gain_set.get('sha256', ''))[:16])}…</code>): {_badge(body.get('verdict', 'inconclusive'))}
· {len(obligations)} obligations, {mismatches} not as expected · {float(body.get('seconds') or 0):.1f} s</p>
<ul>{summary_rows}</ul>
<h2>Verdicts</h2>
<table><thead><tr><th>id</th><th>label</th><th>verdict</th><th>expected</th><th>margin</th><th>method</th>
<th>time</th></tr></thead><tbody>
{''.join(_row(o) for o in obligations)}
</tbody></table>
<h2>Figures</h2>
{figure_html}
<h2>Evidence</h2>
{''.join(_evidence(o) for o in obligations)}
<p class="meta">versions: {escape(versions)}</p>
</body></html>
"""


def index_html(entries) -> str:
    """The index page of ``check --html DIR``: one row per gain set, linking to its page.
    ``entries`` is a list of (page file name, proof id, gain set, verdict, obligations, not as expected)."""
    rows = "".join(f"<tr><td><a href=\"{escape(page)}\">{escape(proof)}.{escape(name)}</a></td>"
                   f"<td>{_badge(verdict)}</td><td>{count}</td><td>{bad}</td></tr>"
                   for page, proof, name, verdict, count, bad in entries)
    failed = sum(1 for e in entries if e[5])
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>lyapcert check</title><style>{_STYLE}</style></head>
<body><h1>lyapcert check</h1><p>{len(entries)} gain set(s), {failed} with obligations not as expected</p>
<table><thead><tr><th>gain set</th><th>verdict</th><th>obligations</th><th>not as expected</th></tr></thead>
<tbody>{rows}</tbody></table></body></html>
"""


def report_figures(proof, gains, results: dict, progress=None):
    """(figures, note): the PNGs of the proof's simulation hook, drawn in a context that already holds the
    report's results (so the hook re-checks nothing), from the runs the SIM obligation made in this process
    where the proof's plan runs are kept (engine.confirmation.runs_of)."""
    if proof.simulation is None:
        return [], "this proof declares no simulation"
    from lyapcert.engine.runner import build_context

    ctx = build_context(proof, gains, progress=progress)
    ctx.results.update(results)
    hook = proof.simulation.report(ctx)
    with tempfile.TemporaryDirectory(prefix="lyapcert-figures-") as directory:
        target = Path(directory) / ("figure.png" if proof.simulation.figures == "file" else "figures")
        paths = hook["plot"](target, visible(f"{proof.id} — {gains.name}"))  # a figure's title holds no control
        figures = [(Path(p).stem.replace("_", " ").replace("-", " "), Path(p).read_bytes()) for p in paths]
    note = "simulation: " + ("every run confirms the claim" if hook["ok"] else "; ".join(hook.get("why") or []))
    return figures, note

"""The report: Markdown and standalone HTML from one list of blocks, and numbers.json.

The report is a list of (kind, content) blocks (headings, paragraphs,
figures, tables), rendered once to Markdown and once to HTML with the
figures embedded.
"""

from __future__ import annotations

import base64
import html
import json
import os
import platform
import time
from pathlib import Path

from poromech._files import replacing_all
from poromech.reproduce.captions import Facts
from poromech.reproduce.comparisons import numbers
from poromech.reproduce.compute import Reproduction
from poromech.reproduce.figures import FIGURES
from poromech.reproduce.settings import PHI0


def _table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    head = ["Fig.", "quantity", "paper", "accepted", "ours", "agrees"]
    body = []
    for r in rows:
        lo = "-inf" if r["lo"] is None else f"{r['lo']:.6g}"
        hi = "inf" if r["hi"] is None else f"{r['hi']:.6g}"
        body.append(
            [
                str(r["figure"]),
                r["quantity"],
                r["paper"],
                f"[{lo}, {hi}] ({r['precision']})",
                r["ours_text"],
                "yes" if r["agrees"] else "NO",
            ]
        )
    return head, body


_GROUPS = (
    ("headline", "Headline numbers"),
    ("timescales", "Relaxation times at the figures' load levels"),
    ("claims", "The figures' statements, checked over the computed loads"),
    ("checks", "Consistency checks of the computation"),
)


def _sections(rep: Reproduction, nums: dict, files: dict) -> list[tuple]:
    """The report as (kind, content) blocks, rendered to Markdown and to HTML."""
    facts = Facts.of(rep, nums)
    rows = nums["rows"]
    n_ok = sum(r["agrees"] for r in rows)
    blocks: list[tuple] = [
        (
            "h1",
            "Reproduction of MacMinn, Dufresne & Wettlaufer, "
            '"Large deformations of a soft porous material"',
        ),
        (
            "p",
            f"Every figure of the paper, recomputed by poromech {_version()} for phi0 = {PHI0} "
            "in the paper's dimensionless groups (lengths over L, stresses over M, times over "
            "T_pe). Profiles are drawn against the Lagrangian coordinate X; the linear model "
            "in blue, nonlinear-k0 red, nonlinear-kKC green, intermediate models dashed. "
            f"{n_ok} of the {len(rows)} comparisons below agree with the paper within its "
            "stated precision."
            + (" This is the coarse (--fast) version." if rep.settings.fast else ""),
        ),
    ]
    for group, title in _GROUPS[:1]:
        blocks.append(("h2", title))
        blocks.append(("table", _table([r for r in rows if r["group"] == group])))
    for spec in FIGURES:
        blocks.append(("h2", f"Fig. {spec.number}: {spec.title}"))
        blocks.append(("p", spec.caption(facts)))
        png = [p for p in files.get(spec.number, []) if p.endswith(".png")]
        if png:
            blocks.append(("img", (png[0], f"Fig. {spec.number}")))
        if spec.remarks is not None:
            blocks.extend(spec.remarks(facts))
    for group, title in _GROUPS[1:]:
        blocks.append(("h2", title))
        blocks.append(("table", _table([r for r in rows if r["group"] == group])))
    s = rep.settings
    blocks.append(("h2", "How this was computed"))
    blocks.append(
        (
            "p",
            f"Steady states exact (closed forms, App. F). Sweeps through poromech.sweep on "
            f"the local cores: Fig. 3 {len(s.consolidation_loads)}, Fig. 8 "
            f"{len(s.pressure_drops)}, Figs. 6 and 11 {len(s.tau_loads)} loads per model, "
            "five models each. Relaxation times from the slowest mode of the problem "
            "linearised about its exact steady state (a Sturm-Liouville problem in the "
            "material coordinate, by Chebyshev collocation). "
            f"Time integrations on {s.cells} moving cells (BDF, rtol 1e-6). "
            f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}.",
        )
    )
    blocks.append(
        ("table", (["part", "wall time [s]"], [[k, f"{v:.1f}"] for k, v in rep.timings.items()]))
    )
    return blocks


def _version() -> str:
    from poromech import __version__

    return __version__


def _markdown(blocks, out: Path) -> str:
    lines = []
    for kind, content in blocks:
        if kind == "h1":
            lines += [f"# {content}", ""]
        elif kind == "h2":
            lines += [f"## {content}", ""]
        elif kind == "h3":
            lines += [f"### {content}", ""]
        elif kind == "p":
            lines += [content, ""]
        elif kind == "img":
            path, alt = content
            lines += [f"![{alt}]({Path(path).relative_to(out).as_posix()})", ""]
        elif kind == "table":
            head, body = content
            lines.append("| " + " | ".join(head) + " |")
            lines.append("|" + "|".join("---" for _ in head) + "|")
            for row in body:
                lines.append("| " + " | ".join(c.replace("|", "\\|") for c in row) + " |")
            lines.append("")
    return "\n".join(lines)


_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.45;
       color: #222; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 1em 0; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.no { color: #b00; font-weight: bold; }
img { max-width: 100%; }
"""


def _html(blocks) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>poromech: reproduction of the paper</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    for kind, content in blocks:
        if kind in ("h1", "h2", "h3"):
            parts.append(f"<{kind}>{html.escape(content)}</{kind}>")
        elif kind == "p":
            parts.append(f"<p>{html.escape(content)}</p>")
        elif kind == "img":
            path, alt = content
            data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
            parts.append(f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">')
        elif kind == "table":
            head, body = content
            parts.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head))
            for row in body:
                cells = "".join(
                    f'<td class="no">{html.escape(c)}</td>'
                    if c == "NO"
                    else f"<td>{html.escape(c)}</td>"
                    for c in row
                )
                parts.append(f"<tr>{cells}</tr>")
            parts.append("</table>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(rep: Reproduction, out: Path, files: dict) -> dict:
    """Write report.md, report.html and numbers.json into ``out``; returns their paths."""
    t0 = time.perf_counter()
    nums = numbers(rep)
    rep.timings["numbers and report"] = time.perf_counter() - t0
    nums["timings"] = dict(rep.timings)
    nums["figures"] = {str(k): v for k, v in files.items()}
    blocks = _sections(rep, nums, files)
    paths = {
        "markdown": out / "report.md",
        "html": out / "report.html",
        "numbers": out / "numbers.json",
    }
    texts = [_markdown(blocks, out), _html(blocks), json.dumps(nums, indent=1, allow_nan=True)]
    with replacing_all(list(paths.values())) as temps:
        for temp, text in zip(temps, texts, strict=True):
            temp.write_text(text, encoding="utf-8")
    return paths

"""Render the reStructuredText markup of poromech's docstrings as Markdown.

The docstrings are numpydoc with a few reStructuredText constructs, written so
that they read well in ``help()``: math roles and directives, cross-reference
roles and literal blocks introduced by ``::``. mkdocstrings renders docstrings
as Markdown, so this griffe extension rewrites those constructs before the
docstrings are parsed:

* ``:math:`x``` becomes ``\\(x\\)`` and a ``.. math::`` directive (with its
  indented continuation lines) becomes a ``$$ ... $$`` block, both typeset by
  pymdownx.arithmatex;
* ``:class:`~poromech.laws.Elasticity``` and the other Python roles become
  code spans (``Elasticity``; the ``~`` keeps only the last name);
* a paragraph ending in ``::`` ends in ``:`` (its indented block is already
  a Markdown code block);
* two bracketed groups in a row, such as ``[0, L] [m]`` (an interval and its
  units), are kept as text instead of becoming a Markdown reference link;
* in a module docstring, an underlined heading (``Tasks`` over ``-----``)
  becomes a bold line, so that it is not taken for a numpydoc section.

Used by the mkdocstrings handler in mkdocs.yml.
"""

from __future__ import annotations

import re

import griffe

_MATH_ROLE = re.compile(r":math:`([^`]+)`")
_PY_ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|data|attr|obj|exc|const):`(~?)([^`]+)`")
_CODE_OR_MATH = re.compile(r"(`+[^`]*`+|\\\(.*?\\\)|\$\$.*?\$\$)", re.S)
_HEADING = re.compile(r"^([ \t]*)(\S[^\n]*)\n[ \t]*-{3,}[ \t]*\n", re.M)
_DIRECTIVE = re.compile(r"^(?P<indent>[ \t]*)\.\. math::[ \t]*(?P<first>.*)$")


def _role(match: re.Match) -> str:
    short, target = match.group(1), match.group(2).strip()
    if short:
        target = target.rsplit(".", 1)[-1]
    return f"`{target}`"


def _math_blocks(text: str) -> str:
    """Turn each ``.. math::`` directive into a ``$$`` block at the directive's indent."""
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        match = _DIRECTIVE.match(lines[i])
        if not match:
            out.append(lines[i])
            i += 1
            continue
        indent = match.group("indent")
        body = [match.group("first").strip()] if match.group("first").strip() else []
        i += 1
        while i < len(lines) and (
            not lines[i].strip() or len(lines[i]) - len(lines[i].lstrip()) > len(indent)
        ):
            if lines[i].strip():
                body.append(lines[i].strip())
            elif body and i + 1 < len(lines) and lines[i + 1].strip():
                # a blank line followed by less-indented text ends the directive
                nxt = lines[i + 1]
                if len(nxt) - len(nxt.lstrip()) <= len(indent):
                    break
            i += 1
        if out and out[-1].strip():
            out.append("")
        out.extend([f"{indent}$$", *(f"{indent}{b}" for b in body), f"{indent}$$", ""])
    return "\n".join(out)


def _unlinked_brackets(text: str) -> str:
    """Keep ``[a] [b]`` as text: the second bracket as an entity, outside code and math."""
    parts = _CODE_OR_MATH.split(text)
    for i in range(0, len(parts), 2):  # even parts lie outside code spans and math
        parts[i] = re.sub(r"\][ \t]?\[", lambda m: m.group(0)[:-1] + "&#91;", parts[i])
    return "".join(parts)


def _headings(text: str) -> str:
    """Underlined headings as bold lines (for module docstrings)."""
    return _HEADING.sub(lambda m: f"{m.group(1)}**{m.group(2).strip()}**\n", text)


def to_markdown(text: str, module: bool = False) -> str:
    """The Markdown rendering of a docstring's reStructuredText constructs."""
    if module:
        text = _headings(text)
    text = _math_blocks(text)
    text = _MATH_ROLE.sub(lambda m: f"\\({m.group(1)}\\)", text)
    text = _PY_ROLE.sub(_role, text)
    text = re.sub(r"(\S)::[ \t]*$", r"\1:", text, flags=re.M)
    return _unlinked_brackets(text)


class RstMarkup(griffe.Extension):
    """Rewrite each docstring's reStructuredText constructs as Markdown."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = to_markdown(obj.docstring.value, module=obj.is_module)

"""MkDocs hook: Sphinx cross-reference roles in docstrings (``:func:`x```) as code and, where they name a
full dotted path, links.

The docstrings are numpy style with Sphinx roles (read well in ``help()``); mkdocstrings renders them as
Markdown, so a role arrives in the page as ``:func:<code>~leggedhybrid.a.b</code>``. Each becomes the code
span alone (``~`` keeps the last component, as in Sphinx) and, for a full path, an optional autorefs
reference that mkdocs-autorefs resolves to the object's entry in the API reference (a plain span where it
has none). Relative names (``solve_periodic``, ``.optimize.GaitProblem``) stay code: the page does not
know the module they are relative to.
"""
from __future__ import annotations

import re

ROLE = re.compile(r":(?:func|class|meth|attr|data|mod|obj|exc):<code>(?P<target>[^<]+)</code>")


def _replace(match: re.Match) -> str:
    target = match["target"].strip()
    short = target.startswith("~")
    path = target.lstrip("~")
    title = path.rsplit(".", 1)[-1] if short else path.lstrip(".")
    if path.startswith("leggedhybrid."):
        return f'<autoref identifier="{path}" optional><code>{title}</code></autoref>'
    return f"<code>{title}</code>"


def on_page_content(html, page, config, files):
    return ROLE.sub(_replace, html)

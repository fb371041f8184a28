"""Markdown for the panel's status lines and tables, boxed so the panel never jumps or clips.

viser renders a markdown element's raw HTML, so a ``<div>`` with a style can hold markdown
(blank lines around it, so the inner text is still parsed as markdown).
"""

from __future__ import annotations

#: the panel's line height in em (viser's markdown at its default font size)
LINE_EM = 1.55


def boxed(
    markdown: str, *, lines: int | None = None, scroll: bool = False, small: bool = False
) -> str:
    """``markdown`` in a box: ``lines`` fixes its height (a status that wraps or grows never
    moves the controls below it; the rest scrolls inside), ``scroll`` lets a wide table scroll
    sideways instead of being clipped, ``small`` draws it at a smaller font."""
    if lines is not None and lines < 1:
        raise ValueError(f"lines must be >= 1 (or None), got {lines!r}")
    style = []
    if lines is not None:
        style.append(f"height:{lines * LINE_EM:.2f}em;overflow-y:auto")
    if scroll:
        style.append("overflow-x:auto;max-width:100%")
    if small:
        style.append("font-size:0.8em")
    return f'<div style="{";".join(style)}">\n\n{markdown}\n\n</div>'

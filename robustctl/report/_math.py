"""Inline math of section texts without a network: sub- and superscripts as HTML or Unicode.

Summaries write math the way one types it in plain text: ``σ_{k+1}``, ``μ_RP``, ``J_L1``,
``R^-1``, ``e^(−4t)``, ``x^{2}``. In HTML these become ``<sub>``/``<sup>``; in Markdown (which
has no math without a script from the network) the braced forms become Unicode sub/superscript
characters where every character has one, and ``<sub>``/``<sup>`` otherwise.

In figures, matplotlib's own mathtext renders them (``θ_L`` → ``θ$_{L}$``), also offline.

An unbraced subscript is recognised only after a single-letter base that does not continue a
word (``μ_RP``, ``K_D``, ``e_p``), so identifiers such as ``robust_hinf`` or ``fig4_16`` are
left alone.
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["figure_math", "math_to_html", "math_to_mathtext", "math_to_unicode", "plain_again"]

# base: one letter not preceded by a letter, digit or "_" (combining marks such as σ̄'s allowed)
_BASE = r"(?<![\w])([^\W\d_]\u0304?)"
_SUB_BRACED = re.compile(_BASE + r"_\{([^{}]+)\}")
_SUB_PLAIN = re.compile(_BASE + r"_([A-Za-z0-9Δα-ωΑ-Ω]{1,4})(?![\w{])")
_SUP_BRACED = re.compile(r"(?<=[\w)])\^\{([^{}]+)\}")
_SUP_PAREN = re.compile(r"(?<=[\w)])\^\(([^()]+)\)")
_SUP_PLAIN = re.compile(r"(?<=[\w)])\^([-−+]?[A-Za-z0-9]{1,3})(?![\w(])")

_SUBSCRIPTS = dict(zip("0123456789+-−=()aehijklmnoprstuvx",
                       "₀₁₂₃₄₅₆₇₈₉₊₋₋₌₍₎ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ", strict=True))
_SUPERSCRIPTS = dict(zip("0123456789+-−=()in", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁻⁼⁽⁾ⁱⁿ", strict=True))


def math_to_html(text: str) -> str:
    """Render the sub- and superscripts of already HTML-escaped ``text`` as ``<sub>``/``<sup>``.

    Examples
    --------
    >>> math_to_html("σ_{k+1} ≤ ‖K − K_r‖∞, μ_RP, R^-1, e^(−4t), robust_hinf")
    'σ<sub>k+1</sub> ≤ ‖K − K<sub>r</sub>‖∞, μ<sub>RP</sub>, R<sup>-1</sup>, e<sup>−4t</sup>, \
robust_hinf'
    """
    text = _SUB_BRACED.sub(r"\1<sub>\2</sub>", text)
    text = _SUB_PLAIN.sub(r"\1<sub>\2</sub>", text)
    text = _SUP_BRACED.sub(r"<sup>\1</sup>", text)
    text = _SUP_PAREN.sub(r"<sup>\1</sup>", text)
    return _SUP_PLAIN.sub(r"<sup>\1</sup>", text)


def _unicode(script: str, table: dict[str, str], tag: str) -> str:
    compact = script.replace(" ", "")
    if all(ch in table for ch in compact):
        return "".join(table[ch] for ch in compact)
    return f"<{tag}>{script}</{tag}>"


def math_to_unicode(text: str) -> str:
    """Rewrite the braced sub/superscripts of Markdown ``text`` (``σ_{k+1}`` → ``σₖ₊₁``).

    A script with a character that has no Unicode sub/superscript becomes ``<sub>``/``<sup>``,
    which Markdown renderers pass through. Unbraced forms (``μ_RP``) read well as they are.

    Examples
    --------
    >>> math_to_unicode("σ_{k+1} and σ_{i + 1}, x^{2}, W_{perf}")
    'σₖ₊₁ and σᵢ₊₁, x², W<sub>perf</sub>'
    """
    text = _SUB_BRACED.sub(lambda m: m[1] + _unicode(m[2], _SUBSCRIPTS, "sub"), text)
    return _SUP_BRACED.sub(lambda m: _unicode(m[1], _SUPERSCRIPTS, "sup"), text)


def math_to_mathtext(text: str) -> str:
    """Rewrite the sub/superscripts of figure text as matplotlib mathtext.

    Text that already holds a ``$`` is mathtext (or a currency) and is left alone.

    Examples
    --------
    >>> math_to_mathtext("θ_L [rad], K_s → ∞, σ_{k+1}, R^-1, robust_hinf")
    'θ$_{L}$ [rad], K$_{s}$ → ∞, σ$_{k+1}$, R$^{-1}$, robust_hinf'
    """
    if "$" in text:
        return text
    text = _SUB_BRACED.sub(r"\1$_{\2}$", text)
    text = _SUB_PLAIN.sub(r"\1$_{\2}$", text)
    text = _SUP_BRACED.sub(r"$^{\1}$", text)
    text = _SUP_PAREN.sub(r"$^{\1}$", text)
    return _SUP_PLAIN.sub(r"$^{\1}$", text)


def figure_math(fig) -> list[tuple[Any, str]]:
    """Render the plain-text sub/superscripts of every text of a matplotlib Figure (in place).

    Returns the changed texts with their plain form, so that a caller can put them back
    (:func:`plain_again`) should mathtext fail to parse one when the figure is drawn.
    """
    changed = []
    for artist in _texts(fig):
        plain = artist.get_text()
        rendered = math_to_mathtext(plain)
        if rendered != plain:
            artist.set_text(rendered)
            changed.append((artist, plain))
    return changed


def _texts(fig):
    """The Text artists of ``fig`` that are not tick labels, found without making ticks.

    ``Figure.findobj`` asks every axis for its ticks, which places and formats them (most of the
    time this function took); tick labels are rewritten from the axis's formatter whenever the
    figure is drawn, so a change to them would not be kept anyway.
    """
    from matplotlib.axis import Axis
    from matplotlib.text import Text

    stack = [fig]
    while stack:
        artist = stack.pop()
        if isinstance(artist, Text):
            yield artist
        if isinstance(artist, Axis):
            stack += [artist.label, artist.offsetText]
        else:
            stack += artist.get_children()


def plain_again(changed: list[tuple[Any, str]]) -> None:
    """Undo :func:`figure_math`."""
    for artist, plain in changed:
        artist.set_text(plain)

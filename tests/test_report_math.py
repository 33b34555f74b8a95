"""Plain-text math of section texts rendered without a network (HTML sub/sup, Unicode)."""

from __future__ import annotations

import pytest

from robustctl.report._markup import inline, markdown_to_html
from robustctl.report._math import math_to_html, math_to_unicode


@pytest.mark.parametrize(
    ("text", "html"),
    [
        ("σ_{k+1}", "σ<sub>k+1</sub>"),  # the raw LaTeX
        ("μ_RP", "μ<sub>RP</sub>"),
        ("σ̄_NP", "σ̄<sub>NP</sub>"),  # a combining macron on the base
        ("J_L1 ≈ 10.9", "J<sub>L1</sub> ≈ 10.9"),
        ("(θ_L)", "(θ<sub>L</sub>)"),
        ("R^-1", "R<sup>-1</sup>"),
        ("e^(−4t)", "e<sup>−4t</sup>"),
        ("x^{2}", "x<sup>2</sup>"),
        # identifiers and paths are not math
        ("robust_hinf", "robust_hinf"),
        ("fig4_16", "fig4_16"),
        ("plants/bosch_scara", "plants/bosch_scara"),
        ("a_b_c", "a_b_c"),
    ],
)
def test_sub_and_superscripts_as_html(text, html):
    assert math_to_html(text) == html


def test_unicode_for_markdown_where_every_character_has_one():
    assert math_to_unicode("σ_{k+1}") == "σₖ₊₁"
    assert math_to_unicode("N_{22}, x^{-1}") == "N₂₂, x⁻¹"
    assert math_to_unicode("W_{perf}") == "W<sub>perf</sub>"  # no Unicode subscript "f"
    assert math_to_unicode("μ_RP") == "μ_RP"  # unbraced forms read well as they are


def test_markup_renders_math_but_not_in_code_or_urls():
    out = inline("bounds σ_{k+1} in `K_mu` of [the μ_RP page](docs/a_b.html)")
    assert out == ('bounds σ<sub>k+1</sub> in <code>K_mu</code> of '
                   '<a href="docs/a_b.html">the μ<sub>RP</sub> page</a>')
    html = markdown_to_html("```\nsigma_{k+1}\n```\n\n| q |\n|---|\n| μ_RS |")
    assert "<pre><code>sigma_{k+1}</code></pre>" in html
    assert "<td>μ<sub>RS</sub></td>" in html
    assert "_{" not in markdown_to_html("σ_{k+1} ≤ ‖K − K_r‖∞ ≤ Σ σ_i")

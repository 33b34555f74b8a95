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


def test_figure_texts_are_drawn_with_mathtext_and_fall_back_to_plain(tmp_path):
    from matplotlib.figure import Figure

    from robustctl.report import SectionResult
    from robustctl.report._common import save_figures
    from robustctl.report._math import figure_math, math_to_mathtext, plain_again

    assert math_to_mathtext("θ_L [rad], σ_{k+1}, fig4_16") == "θ$_{L}$ [rad], σ$_{k+1}$, fig4_16"
    assert math_to_mathtext("$x_1$ already mathtext") == "$x_1$ already mathtext"

    def figure(title):
        fig = Figure(figsize=(3, 2))
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1], label="K_s → ∞")
        ax.set(title=title, ylabel="plain")
        ax.legend()
        return fig

    good = figure("θ_L [rad]")
    changed = figure_math(good)
    assert sorted(plain for _, plain in changed) == ["K_s → ∞", "θ_L [rad]"]
    assert good.axes[0].get_title() == "θ$_{L}$ [rad]"
    plain_again(changed)
    assert good.axes[0].get_title() == "θ_L [rad]"
    # a rewrite mathtext cannot parse (an unknown command) must not break the figure
    bad = figure(r"x_{\nosuchsymbol}")
    result = SectionResult("t", "", figures={"good": figure("θ_L"), "bad": bad})
    assert save_figures(result, tmp_path) == ["good.png", "bad.png"]
    assert bad.axes[0].get_title() == r"x_{\nosuchsymbol}"
    assert (tmp_path / "bad.png").stat().st_size > 500

"""robustctl.plotting: the plotted data is checked against independent computations."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from types import SimpleNamespace as NS

import control
import numpy as np
import pytest
from matplotlib.figure import Figure

from robustctl import plotting
from robustctl.errors import DimensionError

S = control.tf("s")


def _png_ok(fig: Figure) -> bool:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue().startswith(b"\x89PNG") and len(buf.getvalue()) > 2000


def test_bode_first_order_closed_form():
    # 1/(s + 1) at ω = 1: |G| = 1/√2 → −3.0103 dB, phase −45°.
    w = np.array([0.1, 1.0, 10.0])
    fig = plotting.bode({"lag": 1 / (S + 1)}, w)
    mag, phase = fig.axes[0].get_lines()[0], fig.axes[1].get_lines()[0]
    np.testing.assert_allclose(mag.get_ydata()[1], -10 * np.log10(2), atol=1e-9)
    np.testing.assert_allclose(phase.get_ydata()[1], -45.0, atol=1e-9)
    assert fig.axes[0].get_xscale() == "log"
    assert fig.axes[1].get_xlabel() == "Frequency ω [rad/s]"
    assert fig.axes[0].get_legend().get_texts()[0].get_text() == "lag"
    assert _png_ok(fig)
    assert fig.get_gid() == "robustctl.plotting.bode"  # the figure kind a report records


def test_bode_mimo_grid_and_channel_titles():
    G = control.ss(np.diag([-1.0, -2.0]), np.eye(2), np.ones((3, 2)), np.zeros((3, 2)))
    fig = plotting.bode(G, np.logspace(-1, 1, 20), input_names=["u", "d"])
    assert len(fig.axes) == 2 * 3 * 2  # (mag + phase) × 3 outputs × 2 inputs
    assert fig.axes[0].get_title() == "u → out1"
    with pytest.raises(DimensionError, match="same channels"):
        plotting.bode([G, 1 / (S + 1)])


def test_bode_accepts_data_pairs_and_rejects_unknown_objects():
    w = np.logspace(0, 1, 5)
    fig = plotting.bode((w, 2.0 * np.ones(5, dtype=complex)), labels=["const"])
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), 20 * np.log10(2.0))
    with pytest.raises(DimensionError, match="cannot read a frequency response"):
        plotting.bode("not a system")
    with pytest.raises(DimensionError, match="one label per item"):
        plotting.bode([1 / (S + 1), 1 / (S + 2)], labels=["only one"])


def test_sigma_of_a_diagonal_system_is_the_sorted_gains():
    # diag(1/(s+1), 10/(s+10)): at ω = 0 both gains are 1; at ω = 10 they are 1/√101 and 1/√2.
    G = control.ss(np.diag([-1.0, -10.0]), np.diag([1.0, 10.0]), np.eye(2), np.zeros((2, 2)))
    fig = plotting.sigma(G, np.array([1e-6, 10.0]))
    top, second = fig.axes[0].get_lines()
    np.testing.assert_allclose(top.get_ydata()[1], 20 * np.log10(1 / np.sqrt(2)), atol=1e-9)
    np.testing.assert_allclose(second.get_ydata()[1], 20 * np.log10(1 / np.sqrt(101)), atol=1e-9)
    assert second.get_linestyle() == "--"


def _mu(w, peak, at):
    upper = peak / (1 + np.log10(w / at) ** 2)
    return NS(omega=w, upper=upper, lower=0.95 * upper, peak_upper=upper.max(),
              omega_peak=w[np.argmax(upper)])


def test_mu_plot_marks_unit_line_and_peaks():
    w = np.logspace(-1, 2, 61)
    np_ = NS(omega=w, upper=0.9 / (1 + w / 10), lower=0.9 / (1 + w / 10))
    analysis = NS(rs=_mu(w, 0.5, 1.0), np=np_, rp=_mu(w, 1.7584, 3.1623))
    fig = plotting.mu_plot(analysis, design="H∞")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    # the curve and the bound are named apart; the peaks are in the legend, not on the curves
    assert labels == ["RS H∞: μ upper bound (peak 0.5 at 1 rad/s)",
                      "NP H∞: σ̄ (peak 0.8911 at 0.1 rad/s)",
                      "RP H∞: μ upper bound (peak 1.758 at 3.16 rad/s)",
                      "dashed: μ lower bound", "1 (limit)"]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--" and len(ln.get_xdata())]
    assert len(dashed) == 2  # RS and RP lower bounds; NP's σ̄ is exact
    assert len(ax.texts) == 0
    unit = next(ln for ln in ax.get_lines() if ln.get_label() == "1 (limit)")
    np.testing.assert_allclose(unit.get_ydata(), 1.0)


def test_mu_plot_compares_designs_per_kind():
    w = np.logspace(-1, 2, 31)
    designs = {"H∞": NS(rs=_mu(w, 0.9, 1), np=_mu(w, 0.95, 1), rp=_mu(w, 1.76, 3)),
               "μ": NS(rs=_mu(w, 0.5, 1), np=_mu(w, 0.8, 1), rp=_mu(w, 0.98, 3))}
    fig = plotting.mu_plot(designs, which=("rs", "rp"))
    assert len(fig.axes) == 2
    assert fig.axes[1].get_title() == r"robust performance $\mu_{\Delta_e}(N)$"
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert labels == ["H∞: μ upper bound (peak 1.759 at 3.16 rad/s)",
                      "μ: μ upper bound (peak 0.9795 at 3.16 rad/s)", "dashed: μ lower bound",
                      "1 (limit)"]
    one = plotting.mu_plot(designs, which=("rp",), title="RP of both designs")
    assert [ax.get_title() for ax in one.axes] == ["RP of both designs"]
    with pytest.raises(DimensionError, match="unknown kinds"):
        plotting.mu_plot(designs, which=("xx",))
    with pytest.raises(DimensionError, match="no omega/upper"):
        plotting.mu_plot(NS(foo=1))


def test_family_bode_draws_every_member_and_the_nominal():
    members = [({"a": a}, 1 / (S + a)) for a in (0.5, 1.0, 2.0, 4.0)]
    fig = plotting.family_bode(members, np.logspace(-2, 2, 40), nominal=1 / (S + 1))
    mag_lines = fig.axes[0].get_lines()
    assert len(mag_lines) == 5
    np.testing.assert_allclose(mag_lines[-1].get_ydata()[0], 0.0, atol=1e-3)  # DC gain 1
    assert mag_lines[-1].get_linewidth() > mag_lines[0].get_linewidth()
    two = plotting.family_bode({"open loop": members[:2], "closed loop": members[2:]})
    texts = [t.get_text() for t in two.axes[0].get_legend().get_texts()]
    assert texts == ["open loop (2 members)", "closed loop (2 members)"]


def test_weight_vs_sensitivity_plots_the_inverse_weight():
    wp = 0.95 * (S**2 + 1.8 * S + 10) / (S**2 + 8 * S + 0.01)  # thesis §4.6.2 robust-design weight
    w = np.logspace(-2, 2, 30)
    fig = plotting.weight_vs_sensitivity(S / (S + 5), wp, w, complementary=5 / (S + 5))
    bound = next(ln for ln in fig.axes[0].get_lines() if ln.get_label() == "1/|Wp|")
    expected = -20 * np.log10(np.abs(wp(1j * w)))
    np.testing.assert_allclose(bound.get_ydata(), expected, rtol=1e-12)
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["|S|", "|T|", "1/|Wp|"]


def test_step_family_final_values_and_common_time_grid():
    loops = [control.tf([k], [1, 3, k]) for k in (2.0, 4.0, 8.0)]
    fig = plotting.step_family(loops, nominal=loops[1], reference=1.0, ylabel="θ_L [rad]")
    lines = fig.axes[0].get_lines()
    for ln in lines[:4]:
        assert ln.get_ydata()[-1] == pytest.approx(1.0, abs=2e-2)  # unit DC gain
        np.testing.assert_array_equal(ln.get_xdata(), lines[0].get_xdata())
    dist = plotting.step_family([(np.array([0.0, 1.0]), np.array([0.0, 0.1]))], kind="disturbance")
    assert dist.axes[0].get_title() == "Disturbance step response"
    assert dist.get_gid() == "robustctl.plotting.step_family.disturbance"
    assert fig.get_gid() == "robustctl.plotting.step_family.step"
    with pytest.raises(DimensionError, match="cannot read a time response"):
        plotting.step_family([object()])


def test_dk_history_and_hsv_plot():
    its = [NS(index=i, gamma=2.0 / i, peak_mu_upper=1.9 / i, peak_mu_lower=1.8 / i,
              controller_order=5 + 2 * i, dscale_order=2 * i) for i in (1, 2, 3)]
    fig = plotting.dk_history(NS(iterations=its))
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), [2.0, 1.0, 2 / 3])
    np.testing.assert_allclose(fig.axes[1].get_lines()[0].get_ydata(), [7, 9, 11])
    assert fig.axes[0].get_yscale() == "linear"  # γ from 2 to 2/3: one decade is not spanned
    its[0] = NS(**{**vars(its[0]), "gamma": 48.0})
    assert plotting.dk_history(its).axes[0].get_yscale() == "log"
    with pytest.raises(DimensionError, match="no D-K iterations"):
        plotting.dk_history([])
    hsv = np.array([2.8699, 0.2860, 0.1735, 0.1193, 0.0061])  # thesis §4.6.5
    fig = plotting.hsv_plot(NS(hsv=hsv, order=4))
    heights = [p.get_height() for p in fig.axes[0].patches]
    np.testing.assert_allclose(heights, hsv)
    assert fig.axes[0].patches[4].get_facecolor() != fig.axes[0].patches[0].get_facecolor()
    assert fig.get_gid() == "robustctl.plotting.hsv_plot"


def test_lpv_trajectory_panels_and_shape_check():
    t = np.linspace(0, 1, 101)
    decay = 0.5 * np.exp(-4 * t)
    p = np.c_[1 + decay * np.cos(100 * t), 2 + decay * np.sin(100 * t)]
    fig = plotting.lpv_trajectory(t, p, y=np.tanh(t), r=np.ones_like(t), u=0 * t,
                                  box=[[0.5, 1.5], [1.5, 2.5]], vertices=[[0.5, 1.5], [1.5, 2.5]])
    plane = fig.axes[0]
    np.testing.assert_allclose(plane.get_lines()[0].get_xdata(), p[:, 0])
    outline = next(ln for ln in plane.get_lines() if ln.get_label() == "parameter box")
    assert outline.get_xdata().min() == 0.5 and outline.get_ydata().max() == 2.5
    # plane; p1 and p2 on their own y axes; y and r, and u on its own axis
    assert len(fig.axes) == 5
    np.testing.assert_allclose(fig.axes[2].get_lines()[0].get_ydata(), p[:, 1])
    with pytest.raises(DimensionError, match="expected shape"):
        plotting.lpv_trajectory(t, p[:50])


class _PlanarArm:
    """Two-link planar arm (a1 = a2 = 1) in closed form: w = |sin q2|, M from textbook formulas."""

    n = 2

    def fkine(self, q):
        q = np.atleast_2d(q)
        T = np.tile(np.eye(4), (q.shape[0], 1, 1))
        T[:, 0, 3] = np.cos(q[:, 0]) + np.cos(q[:, 0] + q[:, 1])
        T[:, 1, 3] = np.sin(q[:, 0]) + np.sin(q[:, 0] + q[:, 1])
        return T

    def manipulability(self, q, axes="trans"):
        return abs(np.sin(q[1]))

    def inertia(self, q):
        c = np.cos(q[1])
        return np.array([[3 + 2 * c, 1 + c], [1 + c, 1.0]])


def test_robot_figures_from_a_duck_typed_arm():
    arm = _PlanarArm()
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (200, 2))
    fig = plotting.workspace_plot(arm, q, values=[arm.manipulability(qi) for qi in q])
    radius = np.hypot(*fig.axes[0].collections[0].get_offsets().T)
    assert radius.max() <= 2.0 + 1e-12  # reach a1 + a2
    with pytest.raises(DimensionError, match="joint samples"):
        plotting.workspace_plot(arm)
    xs, ys = np.linspace(-np.pi, np.pi, 9), np.linspace(0, np.pi, 5)
    grid = plotting.manipulability_grid(arm, xs, ys)
    np.testing.assert_allclose(grid, np.abs(np.sin(ys))[:, None] * np.ones((5, 9)), atol=1e-12)
    assert len(plotting.manipulability_map(xs, ys, grid).axes) == 2
    with pytest.raises(DimensionError, match="expected shape"):
        plotting.manipulability_map(xs, ys, grid.T)
    q2 = np.linspace(0, np.pi, 7)
    M = plotting.inertia_along(arm, 1, q2)
    fig = plotting.inertia_variation(q2, M)
    m11 = fig.axes[0].get_lines()[0]
    np.testing.assert_allclose(m11.get_ydata(), 3 + 2 * np.cos(q2))


def test_plotting_imports_no_other_helper_module_and_opens_no_pyplot_figure():
    code = (
        "import io, sys\n"
        "from robustctl import plotting\n"
        "heavy = ('control', 'robustctl.mu', 'robustctl.dk', 'robustctl.hinf', 'robustctl.lpv',"
        " 'robustctl.robot', 'robustctl_plants')\n"
        "print([m for m in heavy if m in sys.modules])\n"
        "import control, matplotlib.pyplot as plt\n"
        "plotting.bode(control.tf([1], [1, 1])).savefig(io.BytesIO(), format='png')\n"
        "plotting.step_family([control.tf([1], [1, 1])])\n"
        "print(plt.get_fignums())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"})
    assert out.stdout.split() == ["[]", "[]"]


def test_db_limits_cut_the_axis_a_dynamic_range_below_the_top():
    from robustctl.plotting._style import DB_RANGE, db_limits

    # curves from +35 to −90 dB plus round-off noise at −280…−350 dB: the noise is cut
    lo, hi = db_limits([[35.0, 0.0, -90.0], [-350.0, -280.0, -np.inf]], pad=0.0)
    assert (lo, hi) == (35.0 - DB_RANGE, 35.0)
    # within the range the data's own extent is kept, padded by 5 % of the span at both ends
    lo, hi = db_limits([[10.0, -20.0]])
    assert (lo, hi) == pytest.approx((-21.5, 11.5))
    assert db_limits([[np.nan, -np.inf]]) is None
    assert db_limits([[3.0, 3.0]], pad=0.0) == (3.0, 3.0)


def test_sigma_of_a_rank_one_system_keeps_the_round_off_singular_value_off_the_axis():
    # [[G, G], [G, G]] with G = 1/(s+1) has σ̄ = 2|G| and σ₂ = 0 exactly: numerically round-off
    G = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    w = np.logspace(-2, 3, 60)
    fig = plotting.sigma(G, w)
    ax = fig.axes[0]
    top, second = ax.get_lines()
    lo, hi = ax.get_ylim()
    assert second.get_label() == f"σ₂: below −{-lo:.0f} dB"
    peak = 20 * np.log10(2.0 / np.abs(1j * w + 1)).max()
    np.testing.assert_allclose(top.get_ydata().max(), peak, atol=1e-9)
    assert hi >= peak and lo > peak - 200.0  # the autoscale would have followed σ₂ to ≲ −300
    assert np.all(second.get_ydata() < lo)


def test_the_lower_bound_of_a_purely_real_mu_is_drawn_only_where_positive():
    from robustctl.uncertain import BlockStructure

    w = np.logspace(-1, 1, 5)
    lower = np.array([0.0, 0.2, 0.0, 0.3, 0.0])
    real = NS(omega=w, upper=np.full(5, 0.5), lower=lower,
              blocks=BlockStructure([("real", 1), ("real", 1)]))
    lower[2] = 1e-4 * 0.5  # below 0.1 % of the peak: indistinguishable from 0, counted as 0

    def dashed_and_legend(analysis):
        ax = plotting.mu_plot(analysis, design="H∞").axes[0]
        drawn = next(ln for ln in ax.get_lines() if ln.get_linestyle() == "--"
                     and len(ln.get_xdata()))
        return drawn.get_ydata(), [t.get_text() for t in ax.get_legend().get_texts()]

    ydata, labels = dashed_and_legend(real)
    np.testing.assert_array_equal(np.isnan(ydata), [True, False, True, False, True])
    assert "dashed: μ lower bound (0 off the critical ω: real Δ)" in labels
    mixed = NS(**{**vars(real), "blocks": BlockStructure([("real", 1), ("complex", 1)])})
    ydata, labels = dashed_and_legend(mixed)
    np.testing.assert_array_equal(ydata, lower)  # a mixed problem's zeros are shown
    assert "dashed: μ lower bound" in labels

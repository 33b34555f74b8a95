"""Result summaries (robustctl._summary): short, with the key numbers, without array dumps.

Every result is computed on a small problem (no hand-built instances), then its ``str``,
``repr`` and ``_repr_html_`` are checked for the numbers a user looks for first, printed from the
result's own fields in the format the summary promises (``.5g`` unless stated).
"""

from __future__ import annotations

import html
import re
from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import pytest

import robustctl as rc
from robustctl._summary import Summarized, Summary, num, structure, system, values
from robustctl.lpv import PolytopicSystem, lpv_hinfsyn
from robustctl.nonlinear import PDGravity, constant
from robustctl.robot import presets
from robustctl.selection import Task, dh_candidates, select_configuration, select_control
from robustctl.sweep import sweep

MAX_LINES = 15


def _check(result, *numbers: str) -> str:
    """The common contract; returns ``str(result)`` for type-specific checks."""
    text, line, page = str(result), repr(result), result._repr_html_()
    lines = text.splitlines()
    assert 2 <= len(lines) <= MAX_LINES, text
    for s in (text, line, page):
        # numpy's array repr/str: "array(", nested brackets, or its "..." elision
        assert "array(" not in s and "[[" not in s and "..." not in s, s
    assert "\n" not in line and len(line) < 250, line
    assert max(map(len, lines)) < 130, text
    assert page.startswith("<table>") and page.endswith("</table>") and "\n" not in page
    shown = html.unescape(re.sub(r"<[^>]+>", "", page))
    for x in numbers:
        assert x in text, (x, text)
        assert x in shown, (x, page)
    assert lines[0] in text and type(result).__name__ in line
    return text


@pytest.fixture(scope="module")
def dk():
    # x' = x + 0.5 u_Δ + w + u, y_Δ = z = x + 0.1 u, y = x + 0.1 w: one state, one complex block
    P = ct.ss([[1.0]], [[0.5, 1.0, 1.0]], [[1.0], [1.0], [1.0]],
              [[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.0, 0.1, 0.0]])
    return rc.musyn(P, [("complex", 1)], 1, 1, omega=np.logspace(-2, 2, 10), max_iter=1,
                    verbose=False)


def test_hinf_and_h2():
    # python-control's SB10AD test plant, a regular one for H2 (D11 = 0)
    P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])
    r = rc.hinfsyn(P, 1, 1)
    text = _check(r, f"γ = {r.gamma:.5g}", f"{r.verified_norm:.5g}", f"{r.iterations} γ",
                  "controller order 1", "closed loop stable", "A1–A4 hold")
    assert "data fields  " in text and "K, CL, P" in text
    P2 = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1.0], [1.0, 0]])
    h2 = rc.h2syn(P2, 1, 1)
    _check(h2, f"‖F_l(P,K)‖₂ = {h2.norm:.5g}", "closed loop stable")


def test_loop_shaping():
    G = ct.tf([1.0], [1.0, 1.0])
    n = rc.ncfsyn(G)
    _check(n, f"b = {n.b:.4g}", f"b_max = {n.b_max:.4g}", f"γ_min = {n.gamma_min:.5g}")
    ls = rc.loopsyn(G, ct.tf([2.0], [1.0, 0.0]))
    _check(ls, f"γ = {ls.gamma:.5g}", f"controller of order {ls.K.nstates}")


def test_mu_bounds_and_branch_and_bound():
    M = np.array([[1.0, 2.0], [3.0, 4.0]])
    b = rc.mu_bounds(M, [("real", 1), ("complex", 1)])
    _check(b, f"μ ∈ [{b.lower:.5g}, {b.upper:.5g}]", "1 real, 1 complex", "residual")
    rng = np.random.default_rng(3)
    M3 = rng.normal(size=(3, 3))
    bb = rc.mu_branch_and_bound(M3, [("real", 1)] * 3, tol=0.05, max_boxes=200)
    _check(bb, f"μ ∈ [{bb.lower:.5g}, {bb.upper:.5g}]", f"stopped: {bb.stop_reason}",
           f"{bb.boxes} boxes")


def test_mu_sweep_and_its_table():
    G = ct.ss(ct.tf([1.0], [1.0, 1.0, 1.0]))
    r = rc.mussv(G, [("complex", 1)], np.logspace(-1, 1, 30))
    # |G(jω)| peaks at 2/√3 at ω = 1/√2 (ζ = 1/2): the refined peak is in the headline
    assert r.peak_upper == pytest.approx(2 / np.sqrt(3), rel=1e-6)
    _check(r, f"[{r.peak_lower:.5g}, {r.peak_upper:.5g}] at {r.omega_peak:.4g} rad/s",
           "30 frequencies", f"{r.margin:.5g}")
    t = r.table()
    assert t.dtype.names == ("omega", "upper", "lower")
    np.testing.assert_array_equal(t["upper"], r.upper)
    assert set(r.to_dict()) == {f for f in r.__dataclass_fields__}


def test_dk_iteration_robust_analysis_and_worst_case(dk):
    best = dk.best
    _check(dk, f"[{best.peak_mu_lower:.4g}, {best.peak_mu_upper:.4g}]",
           f"stopped: {dk.stop_reason}", f"{len(dk.iterations)} iterations",
           f"controller order {dk.K.nstates}", f"/ {dk.analysis.rp.peak_upper:.4g}")
    for it in dk.iterations:
        _check(it, f"D-K iteration {it.index}", f"γ {it.gamma:.4g}")
    a = dk.analysis
    _check(a, f"RS peak μ {a.rs.peak_upper:.5g}", f"NP {a.np.peak_upper:.5g}",
           a.statements[0][:60])
    _check(a.worst_case, f"{a.worst_case.mu_lower:.5g}", f"{a.worst_case.omega:.4g} rad/s")


def test_robustness_margins_keep_their_one_line_form():
    k = rc.UReal("k", 0.8, percent=20)
    T = (k * ct.tf([1.0], [1.0, 1.0, 0.0])).feedback(ct.tf([2.0], [1.0, 1.0]))
    m = rc.robstab(T, omega=[0.0, 0.5, 2.0])
    # s³ + 2s² + s + 2k is stable iff k < 1 (Routh): margin 1.25 with k = 1 at ω = 1
    text = _check(m, "robust stability margin ∈ [1.25, 1.25] at 1 rad/s", "k = 1")
    assert text.startswith("robust stability margin ∈")  # no "title: " before it
    w = np.logspace(-1, 1, 4)
    g = rc.wcgain(T, w)
    _check(g, f"worst-case peak gain ∈ [{g.lower:.5g}, {g.upper:.5g}]",
           f"nominal {g.nominal:.5g}")
    p = rc.robgain(T, 3.0, w)
    # on this grid the worst-case gain is below 3 (wcgain's guaranteed bound): margin ≥ 1
    assert g.upper < 3.0 <= p.level and p.lower >= 1.0
    _check(p, f"robust performance margin for gain 3 ∈ [{p.lower:.5g}, {p.upper:.5g}]")


def test_reduction_lpv_sweep_simulation_metrics():
    red = rc.balanced_truncation(ct.ss(ct.tf([1.0, 2.0], [1.0, 3.0, 3.0, 1.0])), 1)
    _check(red, "order 3 -> 1", f"{red.error_hinf:.4g}", f"{red.error_upper_bound:.4g}")
    assert repr(red).startswith("Reduction(method='balanced_truncation'")  # its own repr kept
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1.0], [1.0, 0]])
    lpv = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1)
    _check(lpv, f"γ = {lpv.gamma:.5g}", "1 vertex", lpv.solver)
    res = sweep(lambda a, rng: {"y": 1.0 / a}, rc.parameter_grid(a=[1.0, 0.0, 2.0]),
                         seed=1, executor=ThreadPoolExecutor(1), verbose=False)
    text = _check(res, "3 tasks, 1 failed", "ZeroDivisionError")
    assert "table" in text
    rr = presets.planar("RR")
    sim = rc.simulate(rr, PDGravity(rr, kp=[20.0, 10.0], kd=[2.0, 1.0]), constant([0.5, 0.2]),
                      (0.0, 0.2), n_points=21)
    _check(sim, "2 joints", "21 samples", f"{np.max(np.abs(sim.error)):.3g}")
    G = ct.tf([1.0], [1.0, 1.0, 1.0])
    lm = rc.loop_metrics(G, ct.tf([1.0], [1.0]))
    _check(lm, f"Ms = {lm.ms:.4g}", f"PM = {lm.pm:.4g}°")
    assert repr(lm).startswith("LoopMetrics(ms=")  # the scalar dataclass repr stays
    sm = rc.step_metrics(ct.feedback(G, 1))
    _check(sm, f"overshoot {sm.overshoot:.3g} %", f"{sm.peak:.5g}")


def test_selection_results():
    task = Task("box", [[0.3, 0.2, 0.3], [0.35, 0.25, 0.35]], space="joint", samples=5)
    ranking = select_configuration(task, dh_candidates(["TTT", "RRR"], scales=[1.0]))
    top = ranking.scores[0]
    _check(ranking, f"{top.name} selected for 'box'", "2 of 2 feasible",
           f"mean cond {top.condition_mean:.4g}")
    ttt = presets.structure("TTT")
    q = np.linspace([0.1, 0.1, 0.1], [0.3, 0.2, 0.4], 6)
    choice = select_control(ttt, q)
    _check(choice, "linear control, pid", choice.reasons[0].text)
    check = rc.verify_control(ttt, q, choice)
    _check(check, "verification: passed", "fixed_gain_min_damping = 0.7",
           "fixed_gain_stable = True")


def test_every_summarised_public_result_is_covered():
    # the public result types with arrays or systems inside: each derives from Summarized
    names = ["HinfResult", "H2Result", "NCFResult", "LoopShapeResult", "MuBounds",
             "MuBranchBound", "MuResult", "RobustAnalysis", "WorstCase", "WorstCaseGainCurve",
             "StabilityMargin", "WorstCaseGain", "PerformanceMargin", "DKResult", "DKIteration",
             "Reduction", "SweepResult", "SimulationResult", "LoopMetrics", "StepMetrics",
             "ConfigurationRanking", "ControlChoice", "Verification"]
    for name in names:
        assert issubclass(getattr(rc, name), Summarized), name
    assert issubclass(rc.lpv.LPVResult, Summarized)


def test_worst_case_gain_curve():
    N = ct.ss([[-1.0]], [[1.0, 1.0]], [[0.5], [0.2]], np.zeros((2, 2)))
    c = rc.worst_case_gain_curve(N, [("complex", 1)], (1, 1), np.logspace(-1, 1, 8),
                                 levels=[0.5, 1.0], verbose=False)
    i = 1
    _check(c, f"[{c.lower[i]:.5g}, {c.upper[i]:.5g}]", f"RS limit {c.rs_limit:.5g}")


def test_helpers():
    assert num(float("inf")) == "inf" and num(float("nan")) == "nan" and num(-np.inf) == "-inf"
    assert num(1 + 2j, 3) == "1+2j" and num(2.0 + 0j) == "2" and num(np.float32(0.5)) == "0.5"
    assert system(ct.ss([[-1.0]], [[1.0, 2.0]], [[1.0]], [[0.0, 0.0]])) == \
        "order 1, 1 output × 2 inputs"
    assert system(None) == "none"
    assert structure(rc.BlockStructure([("real", 1), ("real", 1), ("full", 2, 3)])) == \
        "3 blocks (2 real, 1 full), Δ 4×5"
    v = values({"k": 1.5, "M": np.ones((3, 3)), "G": ct.ss(-1, 1, 1, 0), "z": 1j}, limit=3)
    assert v == "k = 1.5, M = <3×3 array>, G = <system order 1, 1 output × 1 input>, … (1 more)"
    assert values({}) == "none"
    s = Summary("t <x>", "h & co", (("a", "1"),), ("D",))
    assert s.text() == "t <x>: h & co\n  a            1\n  data fields  D"
    assert "<b>t &lt;x&gt;</b>: h &amp; co" in s.html()

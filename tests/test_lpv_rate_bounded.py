"""Parameter-dependent Lyapunov (rate-bounded) LPV synthesis and analysis (issue 14, part 2)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import DimensionError, InvalidOptionError, UncertaintyError
from robustctl.hinf import hinfsyn
from robustctl.lpv import (
    PolytopicSystem,
    lpv_gamma_opt,
    lpv_hinfsyn,
    quadratic_hinf,
    simulate_lpv,
)
from robustctl.lpv.rate_result import RateBoundedResult
from robustctl.norms import hinf_norm

# (w, u) -> (z1, z2, y): z2 = u and y = C2 x + w make D12, D21 full rank (regular problem).
D_REG = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])


def _gen(a: float) -> ct.StateSpace:
    """x' = -a x + w + u, z = (x, u), y = x + w."""
    return ct.ss([[-a]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)


def _scheduled(lo=0.5, hi=2.0) -> PolytopicSystem:
    return PolytopicSystem.from_box(lambda q: _gen(q[0]), [lo], [hi])


def _oscillator(q) -> ct.StateSpace:
    """x'' + x' + q x = w, z = x, q in [1, 2]: frozen H∞ norms 2/sqrt(3) .. 1/sqrt(1.75)."""
    return ct.ss([[0.0, 1.0], [-q[0], -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])


def test_constant_parameter_equals_hinfsyn():
    # a box whose vertices are one plant: every form is the LTI problem (SB10AD: 1/sqrt 2)
    psys = PolytopicSystem.from_box(lambda q: _gen(1.0), [0.0], [1.0])
    ref = hinfsyn(_gen(1.0), 1, 1).gamma
    for lyap in ("quadratic", "affine"):
        res = lpv_hinfsyn(psys, 1, 1, lyapunov=lyap, rate_bounds=[3.0])
        assert res.gamma_opt == pytest.approx(ref, rel=1e-3)
    basis = lpv_hinfsyn(psys, 1, 1, lyapunov="basis", rate_bounds=[3.0],
                        basis=[lambda p: 1.0, lambda p: p[0] ** 2])
    assert basis.gamma_opt == pytest.approx(ref, rel=1e-3)


def test_vertex_grid_without_rate_is_the_worst_vertex():
    # one parameter, LMIs at the two corners only, nu = 0: R(-1) and R(+1) of an affine R(θ)
    # are free, so γ* is exactly the larger of the two vertex H∞ optima
    psys = _scheduled()
    ref = max(hinfsyn(_gen(a), 1, 1).gamma for a in (0.5, 2.0))
    res = lpv_hinfsyn(psys, 1, 1, lyapunov="affine", rate_bounds=[0.0], grid=2)
    assert res.gamma_opt == pytest.approx(ref, rel=1e-3)
    # and a rate-bounded design is never worse than the quadratic one (constant R_0, S_0 only)
    assert res.gamma_opt <= lpv_gamma_opt(psys, 1, 1) * (1 + 1e-6)


def test_frozen_loops_stable_within_gamma():
    psys = _scheduled()
    res = lpv_hinfsyn(psys, 1, 1, lyapunov="affine", rate_bounds=[0.5])
    assert isinstance(res, RateBoundedResult)
    assert res.gamma_opt <= res.gamma <= res.gamma_opt * (1 + res.backoff) * (1 + 1e-3)
    for a in np.linspace(0.5, 2.0, 6):
        norm = hinf_norm(res.closed_loop_at([a]))
        assert norm.stable and norm.value <= res.gamma * (1 + 1e-6)
    # the frozen optimum anywhere is a lower bound on any scheduled design
    assert res.gamma_opt >= max(hinfsyn(_gen(a), 1, 1).gamma for a in (0.5, 2.0)) * (1 - 1e-4)


def test_rate_bound_orders_the_forms():
    # 0 <= nu1 < nu2: the affine feasible sets shrink, and the quadratic one is the limit
    osc = PolytopicSystem.from_box(_oscillator, [1.0], [2.0])
    frozen = max(hinf_norm(osc.at([q])).value for q in (1.0, 1.5, 2.0))
    g0 = quadratic_hinf(osc, lyapunov="affine", rate_bounds=[0.0])[0]
    g1 = quadratic_hinf(osc, lyapunov="affine", rate_bounds=[1.0])[0]
    gq = quadratic_hinf(osc)[0]
    ginf = quadratic_hinf(osc, lyapunov="affine", rate_bounds=[1e3])[0]
    assert frozen == pytest.approx(2 / np.sqrt(3), rel=1e-6)  # the peak at q = 1 (ζ = 1/2)
    assert frozen * (1 - 1e-6) <= g0 <= g1 * (1 + 1e-6) <= gq * (1 + 1e-6)
    assert gq > 1.2 * g0  # the rate bound matters on this polytope
    # with a fast rate the X_1 term must vanish (|Ẋ| ~ nu |X_1|): back to quadratic
    assert ginf == pytest.approx(gq, rel=1e-3)


def test_scalar_closed_form_any_rate():
    # x' = -(1 + p) x + w, z = x: the L2 gain is 1/min(1 + p) = 1 whatever the rate
    psys = PolytopicSystem.from_box(lambda q: ct.ss(-(1 + q[0]), 1.0, 1.0, 0.0), [0.0], [1.0])
    assert quadratic_hinf(psys, lyapunov="affine", rate_bounds=[5.0])[0] == pytest.approx(
        1.0, rel=1e-4)


def test_basis_contains_affine():
    osc = PolytopicSystem.from_box(_oscillator, [1.0], [2.0])
    ga = quadratic_hinf(osc, lyapunov="affine", rate_bounds=[1.0])[0]
    gb, Xk = quadratic_hinf(osc, lyapunov="basis", rate_bounds=[1.0],
                            basis=[lambda p: 1.0, lambda p: p[0], lambda p: p[0] ** 2])
    assert Xk.shape == (3, 2, 2)
    assert gb <= ga * (1 + 1e-5)


def test_simulate_with_rate():
    # error feedback as simulate_lpv closes it: z = (r - x, 0.1 u), y = r - x
    plant = PolytopicSystem.from_box(lambda q: ct.ss(-q[0], 1.0, 1.0, 0.0), [0.5], [2.0])
    gen = PolytopicSystem([ct.ss(v.A, [[0, 1]], [[-1], [0], [-1]], [[1, 0], [0, 0.1], [1, 0]])
                           for v in plant.vertices], plant.params)
    res = lpv_hinfsyn(gen, 1, 1, lyapunov="affine", rate_bounds=[1.0])
    t = np.linspace(0.0, 4.0, 41)
    out = simulate_lpv(plant, res, lambda tt: [1.25 + 0.75 * np.sin(tt)], t, lambda tt: 1.0)
    assert np.all(np.isfinite(out["y"]))
    assert np.max(np.abs(out["pdot"])) == pytest.approx(0.75, rel=1e-3)
    # at a constant p the scheduled loop is the LTI loop of K(p, 0): its step response
    const = simulate_lpv(plant, res, lambda tt: [1.25], t, lambda tt: 1.0, rtol=1e-9,
                         atol=1e-12)
    K = res.controller_at([1.25])
    ref = ct.step_response(ct.feedback(plant.at([1.25]) * K, 1), T=t).outputs.ravel()
    assert np.max(np.abs(const["y"][:, 0] - ref)) < 1e-6
    assert np.all(const["pdot"] == 0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"lyapunov": "affine"}, DimensionError, "needs rate_bounds"),
        ({"lyapunov": "affine", "rate_bounds": [1.0, 2.0]}, DimensionError, "shape"),
        ({"lyapunov": "affine", "rate_bounds": [-1.0]}, DimensionError, ">= 0"),
        ({"lyapunov": "affine", "rate_bounds": [1.0], "grid": [[5.0]]}, UncertaintyError,
         "outside the box"),
        ({"lyapunov": "affine", "rate_bounds": [1.0], "grid": 1}, DimensionError, ">= 2"),
        ({"lyapunov": "basis", "rate_bounds": [1.0], "basis": [1.0]}, InvalidOptionError,
         "not callable"),
        ({"lyapunov": "basis", "rate_bounds": [1.0], "basis": [lambda p: "x"]},
         InvalidOptionError, "real number"),
        ({"lyapunov": "affine", "rate_bounds": [1.0], "basis": [lambda p: 1.0]},
         InvalidOptionError, "lyapunov='basis'"),
        ({"lyapunov": "cubic"}, InvalidOptionError, "not one of"),
        ({"grid": 3}, InvalidOptionError, "grid= is used only"),
    ],
)
def test_bad_options(kwargs, error, match):
    with pytest.raises(error, match=match):
        lpv_hinfsyn(_scheduled(), 1, 1, **kwargs)


def test_affine_needs_a_box():
    hull = PolytopicSystem([ct.ss(-1.0, 1, 1, 0)] * 3, [[0.0], [1.0], [3.0]])
    with pytest.raises(DimensionError, match="axis-aligned box"):
        quadratic_hinf(hull, lyapunov="affine", rate_bounds=[1.0])


def _rate_design():
    plant = PolytopicSystem.from_box(lambda q: ct.ss(-q[0], 1.0, 1.0, 0.0), [0.5], [2.0])
    gen = PolytopicSystem([ct.ss(v.A, [[0, 1]], [[-1], [0], [-1]], [[1, 0], [0, 0.1], [1, 0]])
                           for v in plant.vertices], plant.params)
    return plant, lpv_hinfsyn(gen, 1, 1, lyapunov="affine", rate_bounds=[1.0])


def test_controllers_along_are_the_row_by_row_controllers():
    # the stacked rebuild must give controller_matrices' K(p, ṗ) to the bit, including the
    # sequence of ρ hints (its first point has none: the scan), and ṗ beyond ν saturated
    _, res = _rate_design()
    t = np.linspace(0.0, 6.0, 700)
    P = (1.25 + 0.75 * np.sin(t))[:, None]
    Pd = (1.5 * np.cos(t))[:, None]
    res._rho.pop("hint", None)
    ref = [res.controller_matrices(p, pd) for p, pd in zip(P, Pd, strict=True)]
    hint = res._rho["hint"]
    res._rho.pop("hint")
    got = res.controllers_along(P, Pd)
    assert res._rho["hint"] == hint
    for k in range(4):
        np.testing.assert_array_equal(got[k], np.stack([m[k] for m in ref]))


def test_controllers_along_scans_where_the_hint_fails():
    # a ρ hint far too small for Φ > 0 fails at every point: each one then scans ρ alone, as
    # controller_matrices does, and the stack still equals the row-by-row controllers
    _, res = _rate_design()
    P, Pd = np.array([[0.7], [1.1], [1.9]]), np.array([[0.3], [-0.2], [0.9]])
    res._rho["hint"] = 1e-30
    ref = [res.controller_matrices(p, pd) for p, pd in zip(P, Pd, strict=True)]
    res._rho["hint"] = 1e-30
    got = res.controllers_along(P, Pd)
    for k in range(4):
        np.testing.assert_array_equal(got[k], np.stack([m[k] for m in ref]))


def test_controllers_along_bad_input():
    _, res = _rate_design()
    with pytest.raises(DimensionError, match=r"\(N, 1\)"):
        res.controllers_along([[1.0]], [[0.0], [0.0]])
    with pytest.raises(DimensionError, match=r"\(N, 1\)"):
        res.controllers_along([1.0, 1.5], [0.0, 0.0])
    with pytest.raises(UncertaintyError, match="outside"):
        res.controllers_along([[1.0], [5.0]], [[0.0], [0.0]])

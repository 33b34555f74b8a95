"""LPV models known on a tensor grid: GriddedSystem, and the LPV synthesis/analysis on it."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError, DimensionError, UncertaintyError
from robustctl.hinf import hinfsyn
from robustctl.lpv import (
    GriddedSystem,
    LPVResult,
    PolytopicSystem,
    lpv_hinfsyn,
    quadratic_hinf,
    simulate_lpv,
)
from robustctl.lpv.polytope import system_matrix
from robustctl.norms import hinf_norm

# (w, u) -> (z1, z2, y): z2 = u and y = C2 x + w make D12, D21 full rank (regular problem).
D_REG = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
QUADRATIC_BASIS = (lambda p: 1.0, lambda p: p[0], lambda p: p[0] ** 2)


def _gen(a: float) -> ct.StateSpace:
    """x' = -a x + w + u, z = (x, u), y = x + w."""
    return ct.ss([[-a]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)


def _affine2(p) -> ct.StateSpace:
    """A 2-state plant affine in (p1, p2) with B2, C2, D12, D21 constant."""
    A = np.array([[-1.0 - 0.5 * p[0], 0.4 + 0.3 * p[1]], [-0.3 * p[0], -2.0 + 0.3 * p[1]]])
    return ct.ss(A, [[1.0, 0.0], [0.5, 1.0]], [[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]], D_REG)


def _spring(p) -> ct.StateSpace:
    """Mass-spring-damper, stiffness k(p) = 1/(1 + p) (not affine in p); z = (x, u), y = x + w."""
    k = 1.0 / (1.0 + p[0])
    return ct.ss([[0.0, 1.0], [-k, -0.2]], [[0.0, 0.0], [1.0, 1.0]],
                 [[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]], D_REG)


# ---- the model ---------------------------------------------------------------------------------


def test_interpolation_exact_at_grid_points_and_on_affine_models():
    axes = {"p1": [-1.0, 0.0, 0.5, 1.0], "p2": [0.0, 2.0, 3.0]}
    g = GriddedSystem(axes, _affine2)
    assert g.shape == (4, 3) and g.names == ("p1", "p2")
    assert g.points.shape == (12, 2)
    assert g.box[0].tolist() == [-1.0, 0.0] and g.box[1].tolist() == [1.0, 3.0]
    for q in g.points:  # exact where the model is known (weights: one 1, all else 0)
        assert np.array_equal(system_matrix(g.at(q)), system_matrix(_affine2(q)))
    rng = np.random.default_rng(3)
    for q in g.sample(20, rng=rng):  # multilinear interpolation of an affine model is exact
        np.testing.assert_allclose(system_matrix(g.at(q)), system_matrix(_affine2(q)),
                                   rtol=0, atol=1e-14)
        alpha = g.coordinates(q)
        assert alpha.min() >= 0 and alpha.sum() == pytest.approx(1.0, abs=1e-14)
        assert np.count_nonzero(alpha) <= 4  # the corners of one cell
        np.testing.assert_allclose(alpha @ g.points, q, atol=1e-14)


def test_interpolation_is_piecewise_linear_between_grid_points():
    # a(p) = -1 - p^2 on p = 0, 1, 2: the chord between neighbouring grid points, not the curve
    g = GriddedSystem({"a": [0.0, 1.0, 2.0]}, lambda p: ct.ss(-1 - p[0] ** 2, 1, 1, 0))
    assert float(g.at([0.25]).A[0, 0]) == pytest.approx(-1.25, abs=1e-15)
    assert float(g.at([1.5]).A[0, 0]) == pytest.approx(-3.5, abs=1e-15)
    # the same systems as an object ndarray give the same model
    h = GriddedSystem({"a": [0.0, 1.0, 2.0]}, g.systems)
    assert float(h.at([1.5]).A[0, 0]) == -3.5
    mid = g.midpoints()
    assert mid.ravel().tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]


@pytest.mark.parametrize(
    ("axes", "systems", "error", "match"),
    [
        ({"a": [0.0, 2.0, 1.0]}, None, UncertaintyError, r"axes\['a'\] is unsorted"),
        ({"a": [0.0, 1.0, 1.0]}, None, UncertaintyError, r"axes\['a'\] is repeated"),
        ({"a": [0.0]}, None, DimensionError, "at least 2 values"),
        ({"a": [0.0, np.nan]}, None, DimensionError, "non-finite"),
        ([0.0, 1.0], None, DimensionError, "mapping"),
        ({"a": [0.0, 1.0]}, [ct.ss(-1.0, 1, 1, 0)] * 3, DimensionError, r"shape \(3,\)"),
        ({"a": [0.0, 1.0], "b": [0.0, 1.0]}, [ct.ss(-1.0, 1, 1, 0)] * 2, DimensionError,
         r"grid of shape \(2, 2\)"),
        ({"a": [0.0, 1.0]}, np.empty((2, 1), dtype=object), DimensionError,
         r"systems has shape \(2, 1\)"),
        ({"a": [0.0, 1.0]}, [ct.ss(-1.0, 1, 1, 0), ct.ss(-np.eye(2), np.ones((2, 1)),
                                                          np.ones((1, 2)), 0)],
         DimensionError, r"\(states, inputs, outputs\) = \(2, 1, 1\)"),
        ({"a": [0.0, 1.0]}, [ct.ss(-1.0, 1, 1, 0), ct.ss(np.nan, 1, 1, 0)], DimensionError,
         r"systems\[1\] \(p = \[1.0\]\) has non-finite"),
        ({"a": [0.0, 1.0]}, [ct.ss(-1.0, 1, 1, 0), ct.ss(0.5, 1, 1, 0, 0.1)], DimensionError,
         "discrete-time"),
        ({"a": [0.0, 1.0]}, [ct.tf(1, [1, 1])] * 2, DimensionError, "TransferFunction"),
    ],
)
def test_bad_grids(axes, systems, error, match):
    if systems is None:
        systems = [ct.ss(-1.0, 1, 1, 0)] * 3
    with pytest.raises(error, match=match):
        GriddedSystem(axes, systems)


def test_outside_the_box_and_bad_points():
    g = GriddedSystem({"a": [0.0, 1.0], "b": [1.0, 2.0]}, lambda p: ct.ss(-1 - p[0], 1, p[1], 0))
    with pytest.raises(UncertaintyError, match=r"p = \[0.5, 2.5\] lies outside the grid box"):
        g.at([0.5, 2.5])
    with pytest.raises(DimensionError, match="p must have 2 entries"):
        g.at([0.5])
    with pytest.raises(DimensionError, match="non-finite"):
        g.coordinates([np.inf, 1.0])
    with pytest.raises(UncertaintyError, match=r"b = 1\.5 is not one of"):
        g.grid_index([[0.0, 1.5]])


# ---- synthesis and analysis on a grid -------------------------------------------------------


def test_sampled_polytope_gives_the_polytopic_gamma():
    # an affine model sampled on a 3 x 3 grid is the same model; with the same basis and the
    # LMIs at the same points the SDP is the same problem, so γ* agrees to solver tolerance
    # (ν = 0 here keeps the test fast; the rate terms are compared in the 1-parameter case)
    psys = PolytopicSystem.from_box(_affine2, [-1.0, 0.0], [1.0, 3.0])
    g = GriddedSystem({"p1": [-1.0, 0.0, 1.0], "p2": [0.0, 1.5, 3.0]}, psys.at)
    basis = (lambda p: 1.0, lambda p: p[0], lambda p: p[1], lambda p: p[0] * p[1])
    kw = {"lyapunov": "basis", "rate_bounds": [0.0, 0.0], "basis": basis}
    rp = lpv_hinfsyn(psys, 1, 1, grid=3, **kw)
    rg = lpv_hinfsyn(g, 1, 1, **kw)
    np.testing.assert_allclose(np.unique(rg.grid, axis=0), np.unique(rp.grid, axis=0))
    assert rg.gamma_opt == pytest.approx(rp.gamma_opt, rel=1e-6)


def test_sampled_polytope_gives_the_polytopic_analysis_bound():
    psys = PolytopicSystem.from_box(_affine2, [-1.0, 0.0], [1.0, 3.0])
    g = GriddedSystem({"p1": [-1.0, 0.0, 1.0], "p2": [0.0, 1.5, 3.0]}, psys.at)
    kw = {"lyapunov": "basis", "rate_bounds": [0.0, 0.0],
          "basis": (lambda p: 1.0, lambda p: p[0], lambda p: p[1])}
    assert quadratic_hinf(g, **kw)[0] == pytest.approx(quadratic_hinf(psys, grid=3, **kw)[0],
                                                       rel=1e-6)


def test_sampled_polytope_with_a_rate_bound():
    psys = PolytopicSystem.from_box(lambda q: _gen(q[0]), [0.5], [2.0])
    g = GriddedSystem({"a": [0.5, 1.0, 1.5, 2.0]}, psys.at)
    kw = {"lyapunov": "basis", "rate_bounds": [0.5], "basis": QUADRATIC_BASIS}
    rp = lpv_hinfsyn(psys, 1, 1, grid=g.points, **kw)
    rg = lpv_hinfsyn(g, 1, 1, **kw)
    assert rg.gamma_opt == pytest.approx(rp.gamma_opt, rel=1e-6)
    assert rg.gamma <= rg.gamma_opt * (1 + rg.backoff) * (1 + 1e-3)


def test_non_affine_grid_model():
    # k(p) = 1/(1 + p) known on p = 0, 1, 2, 3 with R(p), S(p) in (1, p, p^2)
    g = GriddedSystem({"p": [0.0, 1.0, 2.0, 3.0]}, _spring)
    res = lpv_hinfsyn(g, 1, 1, lyapunov="basis", rate_bounds=[0.5], basis=QUADRATIC_BASIS)
    assert res.plant is g
    # the worst frozen H∞ optimum on the grid bounds any scheduled controller from below
    # (hinfsyn bisects to rtol 1e-6 from above)
    frozen = max(hinfsyn(_spring(q), 1, 1, rtol=1e-6).gamma for q in g.points)
    assert res.gamma_opt >= frozen * (1 - 2e-6)
    # the check ran at the grid points and the cell midpoints (interpolated model there)
    assert res.check_points.ravel().tolist() == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    for q in res.check_points:
        norm = hinf_norm(res.closed_loop_at(q))
        assert norm.stable and norm.value <= res.gamma * (1 + 1e-6)


def test_endpoints_without_rate_give_the_worse_endpoint():
    # one parameter, the grid = the two endpoints, nu = 0: R(lo), R(hi) of R = R_0 + p R_1 are
    # free, so γ* is the larger of the two endpoint H∞ optima
    g = GriddedSystem({"a": [0.5, 2.0]}, lambda q: _gen(q[0]))
    ref = max(hinfsyn(_gen(a), 1, 1, rtol=1e-7).gamma for a in (0.5, 2.0))
    res = lpv_hinfsyn(g, 1, 1, lyapunov="basis", rate_bounds=[0.0],
                      basis=[lambda p: 1.0, lambda p: p[0]])
    assert res.gamma_opt == pytest.approx(ref, rel=1e-5)


def test_quadratic_and_affine_forms_on_a_grid():
    g = GriddedSystem({"a": [0.5, 1.0, 2.0]}, lambda q: _gen(q[0]))
    quad = lpv_hinfsyn(g, 1, 1)
    assert isinstance(quad, LPVResult) and len(quad.vertex_controllers) == 3
    # convex interpolation weights: the closed loop anywhere in the box keeps the bound
    for a in (0.5, 0.75, 1.6, 2.0):
        norm = hinf_norm(quad.closed_loop_at([a]))
        assert norm.stable and norm.value <= quad.gamma * (1 + 1e-6)
    aff = lpv_hinfsyn(g, 1, 1, lyapunov="affine", rate_bounds=[0.5])
    assert aff.gamma_opt <= quad.gamma_opt * (1 + 1e-6)


def test_analysis_on_a_grid():
    # x'' + x' + q x = w, z = x: the worst frozen norm is at q = 1 (2/sqrt 3, ζ = 1/2)
    g = GriddedSystem({"q": [1.0, 1.5, 2.0]},
                      lambda q: ct.ss([[0.0, 1.0], [-q[0], -1.0]], [[0.0], [1.0]],
                                      [[1.0, 0.0]], [[0.0]]))
    g0 = quadratic_hinf(g, lyapunov="basis", rate_bounds=[0.0], basis=QUADRATIC_BASIS)[0]
    g1, Xk = quadratic_hinf(g, lyapunov="basis", rate_bounds=[1.0], basis=QUADRATIC_BASIS)
    gq = quadratic_hinf(g)[0]
    assert Xk.shape == (3, 2, 2)
    assert 2 / np.sqrt(3) * (1 - 1e-6) <= g0 <= g1 * (1 + 1e-6) <= gq * (1 + 1e-6)


def test_simulate_on_a_grid():
    # error feedback as simulate_lpv closes it: z = (r - x, 0.1 u), y = r - x, a = 1 + p^2
    axes = {"p": [0.0, 0.5, 1.0]}
    plant = GriddedSystem(axes, lambda q: ct.ss(-1 - q[0] ** 2, 1.0, 1.0, 0.0))
    gen = plant.with_systems([ct.ss(v.A, [[0, 1]], [[-1], [0], [-1]], [[1, 0], [0, 0.1], [1, 0]])
                              for v in plant.vertices])
    res = lpv_hinfsyn(gen, 1, 1, lyapunov="basis", rate_bounds=[1.0], basis=QUADRATIC_BASIS)
    t = np.linspace(0.0, 3.0, 31)
    out = simulate_lpv(plant, res, lambda tt: [0.5 + 0.5 * np.sin(tt)], t, lambda tt: 1.0)
    assert np.all(np.isfinite(out["y"]))
    assert np.max(np.abs(out["pdot"])) == pytest.approx(0.5, rel=1e-3)
    # at a constant p between grid points: the LTI loop of K(p, 0) on the interpolated plant
    const = simulate_lpv(plant, res, lambda tt: [0.25], t, lambda tt: 1.0, rtol=1e-9,
                         atol=1e-12)
    ref = ct.step_response(ct.feedback(plant.at([0.25]) * res.controller_at([0.25]), 1),
                           T=t).outputs.ravel()
    assert np.max(np.abs(const["y"][:, 0] - ref)) < 1e-6


def test_synthesis_errors_on_a_grid():
    g = GriddedSystem({"a": [0.5, 1.0, 2.0]}, lambda q: _gen(q[0]))
    kw = {"lyapunov": "basis", "rate_bounds": [1.0], "basis": QUADRATIC_BASIS}
    with pytest.raises(UncertaintyError, match=r"a = 0\.75 is not one of"):
        lpv_hinfsyn(g, 1, 1, grid=[[0.75]], **kw)
    with pytest.raises(DimensionError, match="imposed at its grid points"):
        lpv_hinfsyn(g, 1, 1, grid=3, **kw)
    # B2 that changes across the grid: named, with the grid point and the remedy
    bad = GriddedSystem({"a": [0.0, 1.0]},
                        lambda q: ct.ss([[-1.0]], [[1.0, 1.0 + q[0]]], [[1.0], [0.0], [1.0]],
                                        D_REG))
    with pytest.raises(AssumptionError, match=r"B2 depends on the parameters: grid point 1"):
        lpv_hinfsyn(bad, 1, 1, **kw)

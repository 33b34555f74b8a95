"""lpv_hinfsyn: one vertex = LTI H∞ optimum; scheduled closed loops keep γ; bad inputs."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl.errors import AssumptionError, DimensionError, InfeasibleError, InvalidOptionError
from robustctl.hinf import hinfsyn
from robustctl.lft import lft_lower
from robustctl.lpv import PolytopicSystem, lpv_hinfsyn, quadratic_hinf, system_matrix
from robustctl.norms import hinf_norm

# (w, u) -> (z1, z2, y): z2 = u and y = C2 x + w make D12, D21 full rank (regular problem).
D_REG = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])


def _random_plant(rng, n):
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, 2))
    C = np.vstack([rng.standard_normal((1, n)), np.zeros((1, n)), rng.standard_normal((1, n))])
    return ct.ss(A, B, C, D_REG)


def test_doc_example_closed_form():
    # x' = -x + w + u, z = (x, u), y = x + w: SB10AD (control.hinfsyn) gives gamma = 1/sqrt(2).
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)
    res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1)
    assert res.gamma_opt == pytest.approx(1 / np.sqrt(2), rel=1e-4)


@pytest.mark.parametrize("seed", [0, 1])
def test_one_vertex_matches_hinfsyn(seed):
    P = _random_plant(np.random.default_rng(seed), 3)
    res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1)
    ref = hinfsyn(P, 1, 1).gamma  # Riccati (DGKF) bisection, rtol 1e-4
    assert res.gamma_opt == pytest.approx(ref, rel=1e-3)
    # the achieved γ is within 1e-3 of the designed level (1 + backoff)γ*: with the Haswell
    # kernel to 1e-6, with the Nehalem one 7e-4 above it (the vertex controller SDP's accuracy)
    assert res.gamma <= res.gamma_opt * (1 + res.backoff) * (1 + 1e-3)
    cl = lft_lower(P, res.controller_at([0.0]))
    assert np.all(np.linalg.eigvals(cl.A).real < 0)
    assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3)


def _family(seed, n=3, k=2, spread=0.3):
    """Affine family in p in [-1, 1]^k: A(p), B1(p), C1(p), D11(p) vary; B2, C2, D12, D21 fixed."""
    rng = np.random.default_rng(seed)
    A0 = rng.standard_normal((n, n))
    A0 -= (np.max(np.linalg.eigvals(A0).real) + 0.5) * np.eye(n)
    B, C = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
    C[1] = 0.0
    dA = [spread * rng.standard_normal((n, n)) for _ in range(k)]
    dB1 = [spread * rng.standard_normal((n, 1)) for _ in range(k)]
    dC1 = [spread * rng.standard_normal((1, n)) for _ in range(k)]

    def model(p):
        Bp, Cp = B.copy(), C.copy()
        Bp[:, :1] += sum(pj * d for pj, d in zip(p, dB1, strict=True))
        Cp[:1] += sum(pj * d for pj, d in zip(p, dC1, strict=True))
        Ap = A0 + sum(pj * d for pj, d in zip(p, dA, strict=True))
        return ct.ss(Ap, Bp, Cp, D_REG + np.array([[0.1 * p[0], 0], [0, 0], [0, 0]]))

    return PolytopicSystem.from_box(model, -np.ones(k), np.ones(k)), model


@pytest.mark.parametrize("seed, k", [(0, 2), (2, 1)])
def test_scheduled_closed_loop_keeps_gamma(seed, k):
    psys, model = _family(seed, k=k)
    res = lpv_hinfsyn(psys, 1, 1)
    assert len(res.vertex_controllers) == psys.nvertices
    # LPV cannot beat the LTI optimum of its hardest vertex (each vertex is a frozen plant)
    worst_vertex = max(hinfsyn(v, 1, 1).gamma for v in psys.vertices)
    assert res.gamma_opt >= worst_vertex * (1 - 1e-3)
    rng = np.random.default_rng(100 + seed)
    points = np.vstack([psys.params, psys.sample(50, rng=rng)])
    for p in points:
        # independent route: the true model at p closed with K(p) by the LFT of robustctl.lft
        cl = lft_lower(model(p), res.controller_at(p))
        assert np.all(np.linalg.eigvals(cl.A).real < 0), p
        assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3), p
    gq, _ = quadratic_hinf(res.closed_loop_polytope())  # a-posteriori certificate
    assert gq <= res.gamma * (1 + 1e-3)
    p = points[-1]
    np.testing.assert_allclose(system_matrix(res.closed_loop_polytope().at(p)),
                               system_matrix(res.closed_loop_at(p)), atol=1e-9)


def test_constant_d22_is_handled_by_the_loop_shift():
    psys0, _ = _family(5, k=1)
    verts = []
    for v in psys0.vertices:
        D = np.array(v.D)
        D[2, 1] = 0.5  # y = C2 x + w + 0.5 u
        verts.append(ct.ss(v.A, v.B, v.C, D))
    psys = PolytopicSystem(verts, psys0.params)
    res = lpv_hinfsyn(psys, 1, 1)
    for p in [[-1.0], [0.3], [1.0]]:
        cl = lft_lower(psys.at(p), res.controller_at(p))
        assert np.all(np.linalg.eigvals(cl.A).real < 0)
        assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3)


def _b2_dependent_family():
    def model(p):
        A = np.array([[-1.0, 1.0], [0.0, -2.0]])
        B = np.array([[0.0, 0.0], [1.0, 1.0 + 0.5 * p[0]]])  # B2 depends on p
        C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
        return ct.ss(A, B, C, D_REG)

    return PolytopicSystem.from_box(model, [-1.0], [1.0])


def test_parameter_dependent_b2_raises_with_remedy():
    with pytest.raises(AssumptionError, match=r"B2 depends on the parameters.*prefilter") as info:
        lpv_hinfsyn(_b2_dependent_family(), 1, 1)
    assert info.value.assumption == "B2 parameter independent"


def test_strictly_proper_prefilter_makes_b2_constant():
    psys = _b2_dependent_family()
    Wf = ct.tf([50.0], [1.0, 50.0])
    res = lpv_hinfsyn(psys, 1, 1, prefilter=Wf)
    assert res.plant.nstates == psys.nstates + 1 and res.order == 3 + 1
    for p in [[-1.0], [0.0], [0.7]]:
        K = res.controller_at(p)  # includes W_f: maps y to the original plant's u
        cl = lft_lower(psys.at(p), K)
        assert np.all(np.linalg.eigvals(cl.A).real < 0)
        assert hinf_norm(cl).value == pytest.approx(hinf_norm(res.closed_loop_at(p)).value,
                                                    rel=1e-6)
        assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3)


def test_c2_dependence_and_bad_arguments():
    def model(p):
        return ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0 + p[0]]], D_REG)

    psys = PolytopicSystem.from_box(model, [0.0], [1.0])
    with pytest.raises(AssumptionError, match=r"C2 depends.*vertex 1.*measurement"):
        lpv_hinfsyn(psys, 1, 1)
    one = PolytopicSystem([model([0.0])], [[0.0]])
    with pytest.raises(DimensionError, match="nmeas=3"):
        lpv_hinfsyn(one, 3, 1)
    with pytest.raises(DimensionError, match="ncon=0"):
        lpv_hinfsyn(one, 1, 0)
    with pytest.raises(DimensionError, match=r"backoff=-0\.1"):
        lpv_hinfsyn(one, 1, 1, backoff=-0.1)
    with pytest.raises(DimensionError, match="PolytopicSystem"):
        lpv_hinfsyn(model([0.0]), 1, 1)
    with pytest.raises(InvalidOptionError, match="not_a_solver"):
        lpv_hinfsyn(one, 1, 1, solver="not_a_solver")


def test_gamma_below_optimum_names_the_vertex():
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)  # optimum 1/sqrt(2)
    with pytest.raises(InfeasibleError, match=r"gamma=0.6.*vertex 0") as info:
        lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1, gamma=0.6)
    assert "vertex 0" in info.value.status and "infeasible" in info.value.status
    res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1, gamma=0.8)
    assert res.gamma <= 0.8 * (1 + 1e-6) and "given gamma" in res.conditioning


def test_unstabilisable_vertex_is_named():
    # A(p) = diag(p, -1), B2 = e2: the first mode is unreachable from u; unstable at p = 1.
    def model(p):
        A = np.diag([p[0], -1.0])
        B = np.array([[1.0, 0.0], [1.0, 1.0]])
        C = np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 1.0]])
        return ct.ss(A, B, C, D_REG)

    with pytest.raises(InfeasibleError, match=r"vertex 1 .*R LMI.*stabilisable") as info:
        lpv_hinfsyn(PolytopicSystem.from_box(model, [-1.0], [1.0]), 1, 1)
    assert info.value.status.endswith("vertex 1; block R")


def test_vertices_without_common_stabilising_r():
    # (A1, B2), (A2, B2) are controllable, but at the midpoint A = diag(1, 0) the unstable mode
    # x1 is unreachable: N_x = e1 needs R11 + R21 < 0 and R11 - R21 < 0, i.e. R11 < 0.
    def vertex(a12):
        A = np.array([[1.0, a12], [0.0, 0.0]])
        B = np.array([[1.0, 0.0], [1.0, 1.0]])
        C = np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 0.0]])  # (C2, A_i) observable
        return ct.ss(A, B, C, D_REG)

    psys = PolytopicSystem([vertex(1.0), vertex(-1.0)], [[0.0], [1.0]])
    with pytest.raises(InfeasibleError, match="no common R serves all vertices") as info:
        lpv_hinfsyn(psys, 1, 1)
    assert "all vertices jointly; block R" in info.value.status


@pytest.mark.backend("scs")
def test_scs_agrees_with_clarabel_on_a_small_problem():
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)
    res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1, solver="SCS")
    assert res.solver == "SCS"
    assert res.gamma_opt == pytest.approx(1 / np.sqrt(2), rel=1e-4)  # SB10AD value, see above
    g = ct.ss([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    gq, _ = quadratic_hinf(PolytopicSystem([g], [[0.0]]), solver="SCS")
    assert gq == pytest.approx(hinf_norm(g).value, rel=1e-4)


def test_back_off_point_is_feasible_by_convexity():
    # The synthesis LMIs are jointly affine in (R, S, γ): at the point interpolated between the
    # γ-optimal (R*, S*, γ*) and the central (R_c, S_c, 2γ*), each LMI is the same mix of the
    # two ends' LMIs, so (concavity of λ_min) its margin is at least the mix of theirs. The
    # γ-optimal end meets the LMIs only to the solver's accuracy (its coupling margin came out
    # -1.8e-5 under the Nehalem and Sandybridge kernels), so strict feasibility of the mix is
    # not guaranteed at small λ; lpv_hinfsyn's a-posteriori certificate decides that.
    from types import SimpleNamespace

    import cvxpy as cp

    from robustctl.lpv import synthesis as sy
    from robustctl.plant import partition

    rng = np.random.default_rng(3)
    P0 = _random_plant(rng, 3)
    dA = 0.2 * rng.standard_normal((3, 3))
    verts = [partition(ct.ss(P0.A + s * dA, P0.B, P0.C, P0.D), 1, 1) for s in (-1, 1)]
    params = np.array([[-1.0], [1.0]])
    R0, S0, gopt, _ = sy._optimal_rs(cp, "CLARABEL", verts, params, False)
    centre, _ = sy._central_point(cp, "CLARABEL", verts, params, gopt, False)
    assert centre is not None and centre[2] == pytest.approx(2 * gopt)
    gamma1 = (1 + 1e-3) * gopt
    R, S, lam = sy._interpolated((R0, S0, gopt), centre, gamma1)
    assert lam == pytest.approx(1e-3)
    NR, NS = sy._bases(verts[0])
    num = SimpleNamespace(bmat=np.block)  # the LMI builders evaluated on numbers
    Rc, Sc, gc = centre[:3]
    tol = 1e-9 * gopt

    def top(F):
        return np.linalg.eigvalsh(F)[-1]

    for v in verts:
        for lmi, X, Xc, X0, N in ((sy._r_lmi, R, Rc, R0, NR), (sy._s_lmi, S, Sc, S0, NS)):
            mixed = lam * top(lmi(num, v, Xc, gc, N)) + (1 - lam) * top(lmi(num, v, X0, gopt, N))
            assert top(lmi(num, v, X, gamma1, N)) <= mixed + tol

    n = R.shape[0]

    def coupling(R_, S_):
        return np.linalg.eigvalsh(np.block([[R_, np.eye(n)], [np.eye(n), S_]]))[0]

    central = coupling(Rc, Sc)
    assert central > 0  # the central point is strictly feasible, with margin
    assert coupling(R, S) >= lam * central + (1 - lam) * coupling(R0, S0) - tol


def test_design_from_a_given_optimum_is_the_design():
    # lpv_optimum's coordinates and (R, S) are what lpv_hinfsyn solves for first: starting from
    # them gives the same design to the bit (and gamma_opt is lpv_gamma_opt)
    from robustctl.lpv import lpv_gamma_opt, lpv_optimum

    rng = np.random.default_rng(4)
    P0 = _random_plant(rng, 2)
    verts = [ct.ss(np.asarray(P0.A) + d * np.eye(2), P0.B, P0.C, P0.D) for d in (-0.3, 0.3)]
    psys = PolytopicSystem(verts, [[0.0], [1.0]])
    opt = lpv_optimum(psys, 1, 1)
    assert opt.gamma == lpv_gamma_opt(psys, 1, 1)
    ref, got = lpv_hinfsyn(psys, 1, 1), lpv_hinfsyn(psys, 1, 1, optimum=opt)
    assert (got.gamma, got.gamma_opt) == (ref.gamma, ref.gamma_opt)
    for a, b in zip(ref.vertex_controllers, got.vertex_controllers, strict=True):
        np.testing.assert_array_equal(system_matrix(a), system_matrix(b))


def test_optimum_of_another_problem_is_refused():
    from robustctl.lpv import lpv_optimum

    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], D_REG)
    psys = PolytopicSystem([P], [[0.0]])
    opt = lpv_optimum(psys, 1, 1)
    twin = PolytopicSystem([P], [[0.0]])  # equal data, another object: not checked, refused
    for kwargs in ({"optimum": opt.gamma}, {"optimum": opt, "prefilter": ct.tf([1], [0.01, 1])},
                   {"optimum": opt, "lyapunov": "affine", "rate_bounds": [1.0]}):
        with pytest.raises(InvalidOptionError, match="optimum"):
            lpv_hinfsyn(psys, 1, 1, **kwargs)
    with pytest.raises(InvalidOptionError, match="another problem"):
        lpv_hinfsyn(twin, 1, 1, optimum=opt)

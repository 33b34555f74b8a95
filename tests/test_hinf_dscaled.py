"""hinfsyn on D-scaled SCARA plants with very slow dynamics (wrong answers reported by D-K).

The plants in ``tests/data/hinf_dscaled_scara.npz`` are the K-step plants ``D_L P D_R⁻¹`` that
``musyn`` built for ``robust_problem(1)`` of the Bosch SCARA study on the grid
``np.logspace(-3, 4, 60)`` (D-scale poles near 1e-3 rad/s, states spanning 1e-4..2e3 rad/s):

* ``slow_pole``: integrator shifted to -1e-4, order-1 fits. hinfsyn said "no internally
  stabilising controller achieves gamma <= 1e12" (‖H∞‖ = 1.1e6 made the absolute axis tolerance
  swallow the D-scale pole at -1e-3).
* ``integrator``: the true integrator, automatic fit orders. hinfsyn said A1 fails (the
  integrator "not stabilisable"), then A4 fails.
* ``riccati_no``: as ``integrator``, 20 states; with A1 fixed the Riccati test still said
  "infeasible" up to γ = 7e9 although the central controller achieves 2.31.

Inputs ``(u_Δ1, u_Δ2, w1, w2, u)``, outputs ``(y_Δ1, y_Δ2, z1, z2, y)``: ``nmeas = ncon = 1``.
The reference is SLICOT's own search (SB10AD via ``control.hinfsyn``): its reported γ is wrong on
these plants (about 1.0), but the closed-loop norm of its controller, measured by AB13DD, is a
γ that is certainly achievable.
"""

from __future__ import annotations

from pathlib import Path

import control as ct
import numpy as np
import pytest
import slycot

from robustctl.errors import AssumptionError, InfeasibleError
from robustctl.hinf import hinfsyn
from robustctl.hinf.assumptions import check_assumptions
from robustctl.hinf.feasibility import RiccatiTest, gamma_feasible, normalize
from robustctl.lft import lft_lower
from robustctl.norms import hinf_norm
from robustctl.plant import partition

_DATA = Path(__file__).parent / "data" / "hinf_dscaled_scara.npz"
_RTOL = 2e-3  # the γ tolerance musyn's K steps use


@pytest.fixture(scope="module")
def plants() -> dict[str, ct.StateSpace]:
    data = np.load(_DATA)
    return {k: ct.ss(*(data[f"{k}_{m}"] for m in "ABCD"))
            for k in ("slow_pole", "integrator", "riccati_no")}


@pytest.fixture(scope="module")
def slicot_search(plants) -> dict[str, float]:
    """Closed-loop norm achieved by SLICOT SB10AD's own γ search (control.hinfsyn)."""
    out = {}
    for name, P in plants.items():
        _, CL, _, _ = ct.hinfsyn(P, 1, 1)
        assert np.max(np.linalg.eigvals(CL.A).real) < 0
        out[name] = hinf_norm(CL).value
    return out


def _check_result(res, reference: float) -> None:
    assert res.stable and res.max_pole_real < 0
    assert res.verified_norm <= res.gamma * (1 + 1e-6)
    # independent re-measurement of the returned controller on the plant
    assert hinf_norm(lft_lower(res.P, res.K)).value <= res.gamma * (1 + 1e-6)
    # at least as good as SLICOT's own search (up to the bisection tolerance) ...
    assert res.gamma <= reference * (1 + _RTOL)
    # ... and bracketed: gamma_lower < gamma within rtol
    assert res.gamma_lower < res.gamma <= res.gamma_lower * (1 + _RTOL) * (1 + 1e-12)


@pytest.mark.parametrize("name", ["slow_pole", "integrator", "riccati_no"])
def test_near_optimal_gamma_gives_a_verified_controller(plants, slicot_search, name):
    res = hinfsyn(plants[name], 1, 1, rtol=_RTOL)
    _check_result(res, slicot_search[name])


def test_slow_dscale_pole_is_not_an_imaginary_axis_eigenvalue(plants, slicot_search):
    P = plants["slow_pole"]
    poles = np.linalg.eigvals(P.A)
    assert np.min(np.abs(poles)) < 2e-4 and np.max(np.abs(poles)) > 1e3  # the spread at stake
    plant = RiccatiTest.build(normalize(partition(P, 1, 1)))
    # SLICOT's search achieves 2.64: every γ above it is feasible, and the Riccati test says so
    for gamma in (1.01 * slicot_search["slow_pole"], 3.0, 10.0, 1e3):
        assert gamma_feasible(plant, gamma)
    # below: SB10FD either refuses γ = 2.5 (INFO = 8 with OpenBLAS's generic and Sandy Bridge
    # kernels) or returns a central controller that does not achieve it (Haswell): both are
    # consistent with "no"
    try:
        Ak, Bk, Ck, Dk, _ = slycot.sb10fd(P.nstates, 5, 5, 1, 1, 2.5, P.A, P.B, P.C, P.D)
    except slycot.exceptions.SlycotArithmeticError as exc:
        assert exc.info == 8
    else:
        assert hinf_norm(lft_lower(P, ct.ss(Ak, Bk, Ck, Dk))).value > 2.5
    assert not gamma_feasible(plant, 2.5)


def test_integrator_beside_slow_dscale_poles_is_stabilisable(plants):
    P = plants["integrator"]
    assert np.min(np.abs(np.linalg.eigvals(P.A))) < 1e-12  # the plant integrator
    a = check_assumptions(partition(P, 1, 1))
    assert a.holds, a
    # independent proof of A1: a stabilising controller exists (the one hinfsyn returns)
    res = hinfsyn(P, 1, 1, rtol=0.1)
    assert np.max(np.linalg.eigvals(lft_lower(P, res.K).A).real) < 0


def _with_extra_integrator(P: ct.StateSpace, *, driven_by_u: bool) -> ct.StateSpace:
    """P plus an integrator state: seen by z1 and not driven by u (unstabilisable), or driven
    by u and seen by neither z nor y (undetectable)."""
    n = P.nstates
    A = np.block([[P.A, np.zeros((n, 1))], [np.zeros((1, n)), np.zeros((1, 1))]])
    b = np.zeros((1, 5))
    c = np.zeros((5, 1))
    if driven_by_u:
        b[0, 4] = 1.0
    else:
        b[0, 2], c[2, 0] = 1.0, 1.0  # driven by w1, seen by z1
    return ct.ss(A, np.vstack([P.B, b]), np.hstack([P.C, c]), P.D)


@pytest.mark.parametrize("driven_by_u", [False, True])
def test_truly_unstabilisable_integrator_is_still_caught(plants, driven_by_u):
    P = _with_extra_integrator(plants["integrator"], driven_by_u=driven_by_u)
    a = check_assumptions(partition(P, 1, 1))
    assert not a.a1
    modes = a.undetectable_modes if driven_by_u else a.unstabilisable_modes
    # the eigenvalue 0 is now double (plant and added integrator): the pencil at s = 0 loses
    # rank, reported once per occurrence
    assert modes and all(abs(m) < 1e-9 for m in modes)
    with pytest.raises(AssumptionError) as info:
        hinfsyn(P, 1, 1)
    assert info.value.assumption == "A1"


def test_fixed_gamma_below_the_optimum_is_still_infeasible(plants):
    # the closed-loop cross-check must not turn an unachievable γ into a feasible one
    with pytest.raises(InfeasibleError) as info:
        hinfsyn(plants["riccati_no"], 1, 1, gamma_range=(2.0, 2.0), rtol=_RTOL)
    assert 2.0 < info.value.best < 2.32


def test_musyn_k_steps_keep_their_dscales_on_a_grid_from_1e_3():
    # D-K reported these K steps failing (hinfsyn said infeasible or A1), so its retry with
    # constant scalings ran instead: iterates with D-scale orders (0, 0) and μ 1.84, 1.52
    from robustctl.dk import musyn
    from robustctl_plants.bosch_scara.problems import robust_problem

    prob = robust_problem(1)
    res = musyn(prob.P, prob.blocks, 1, 1, omega=np.logspace(-3, 4, 30), fit_order=1,
                max_iter=2, method="dk", verbose=False)
    steps = res.iterations[1:]
    assert len(steps) == 2 and all(it.dscale_orders == (1, 1) and it.stable for it in steps)
    assert all(it.peak_mu_upper < res.iterations[0].peak_mu_upper for it in steps)
    assert res.best.peak_mu_upper < 1.4  # 1.33 measured; the constant-scaling retry gave 1.52

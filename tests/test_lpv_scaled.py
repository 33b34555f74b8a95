"""lpv_hinfsyn on badly scaled plants: one vertex reproduces hinfsyn's γ (issue 14, part 1).

The family (``bench/lpv.py``, :func:`scaled_case`): mixed-sensitivity plants with weight poles
at 1e-5 .. 1e-3 rad/s, actuator poles at 1e3 .. 1e4 rad/s, SISO and 2x2, states scaled by
1e±4. The reference is ``hinfsyn`` (Riccati bisection, rtol 1e-6) on the realization before
the state scaling: a similarity leaves the H∞ optimum unchanged, and hinfsyn itself is not
scaling invariant (on the scaled realizations of seeds 4 and 7 it returns γ 1 % and 10 % above
the optimum that the LMI controller is verified to reach).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from bench.lpv import scaled_case
from robustctl.hinf import augw, hinfsyn
from robustctl.lft import lft_lower
from robustctl.lpv import PolytopicSystem, lpv_hinfsyn
from robustctl.norms import hinf_norm


def _check(P: ct.StateSpace, ref: float, channels: int):
    res = lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), channels, channels)
    assert res.gamma_opt == pytest.approx(ref, rel=1e-3)
    # the achieved closed loop, by an independent route (LFT of the given plant, H∞ norm)
    cl = lft_lower(P, res.controller_at([0.0]))
    assert np.all(np.linalg.eigvals(cl.A).real < 0)
    assert hinf_norm(cl).value <= res.gamma * (1 + 1e-3)
    return res


@pytest.mark.parametrize("seed", range(8))
def test_one_vertex_gamma_matches_hinfsyn_on_the_scaled_family(seed):
    c = scaled_case(seed)
    ref = hinfsyn(c.unscaled, c.channels, c.channels, rtol=1e-6).gamma
    _check(c.plant, ref, c.channels)


@pytest.mark.parametrize("pole", [1e-3, 1e-4, 1e-5])
def test_mixed_sensitivity_with_a_slow_weight_pole(pole):
    # the issue's case: before, the controller reconstruction failed ("no well-posed controller
    # could be rebuilt up to backoff = 0.128") at a weight pole of 1e-4 rad/s here
    P = augw(ct.tf([1.0], [1.0, 2.0, 1.0]), ct.tf([0.5, 1.0], [1.0, pole]), ct.tf([0.1], [1.0]))
    res = _check(P, hinfsyn(P, 1, 1, rtol=1e-6).gamma, 1)
    # The back-off ε this needs is NOT the same on every BLAS kernel: the γ-optimal S of this
    # plant is ~1e5 against ~4e2 at the central point, and ε came out 5e-4, 2e-3 or 8e-3
    # (Haswell, Prescott, Sandybridge; `make portability`). What holds everywhere: γ* matches
    # hinfsyn and the rebuilt loop is stable within γ (_check); γ is (1+ε)γ* unless the result
    # says the a-posteriori check raised it.
    assert res.gamma <= res.gamma_opt * (1 + res.backoff) * (1 + 1e-9) or (
        "a-posteriori check raised gamma" in res.conditioning)
    assert "explicit formulas" in res.conditioning


@pytest.mark.parametrize("pole", [1.0, 1e-2, 1e-3])
def test_a_balancing_pass_that_ends_higher_is_not_kept(pole):
    # 1/(s+1) with W_p = 1/(s + pole), W_u = 0.1: the γ-optimal S is unbounded along the weight
    # state, and the first balancing pass ended the solver at γ* 0.3166 against 0.2759 (pole 1)
    # before; the design failed outright on two such vertices
    P = augw(ct.ss(-1.0, 1.0, 1.0, 0.0), ct.tf([1.0], [1.0, pole]), ct.tf([0.1], [1.0]))
    _check(P, hinfsyn(P, 1, 1, rtol=1e-6).gamma, 1)


def test_two_vertices_of_that_plant_give_a_certified_design():
    def plant(a):
        return augw(ct.ss(-a, 1.0, 1.0, 0.0), ct.tf([1.0], [1.0, 1e-2]), ct.tf([0.1], [1.0]))

    res = lpv_hinfsyn(PolytopicSystem([plant(1.0), plant(2.0)], [[1.0], [2.0]]), 1, 1)
    worst = max(hinfsyn(plant(a), 1, 1, rtol=1e-6).gamma for a in (1.0, 2.0))
    assert worst * (1 - 1e-6) <= res.gamma_opt <= res.gamma
    for a in (1.0, 1.5, 2.0):
        cl = lft_lower(plant(a), res.controller_at([a]))
        assert np.all(np.linalg.eigvals(cl.A).real < 0)
        assert hinf_norm(cl).value <= res.gamma * (1 + 1e-6)

"""The SCARA μ-margin sweep: pose-and-payload inertia, the frozen-δ_J plant, one task's margins."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robustctl.errors import RobotModelError
from robustctl.norms import hinf_norm
from robustctl_plants.bosch_scara import joint_model
from robustctl_plants.bosch_scara.problems import robust_hinf_design
from robustctl_plants.bosch_scara.sweeps import (
    MU_MARGINS,
    frozen_inertia_plant,
    joint1_margins,
    margin_grid,
    payload_inertia,
)


@pytest.mark.parametrize("theta2", [0.0, 0.7, math.pi / 2, 2.5])
@pytest.mark.parametrize("payload", [0.0, 1.5, 4.0])
def test_payload_adds_m_r_squared(theta2, payload):
    # a point mass m at the end of link 2 adds m r² to M11, r² = a1² + a2² + 2 a1 a2 cos θ2
    # (Table A.1 lengths a1 = 0.445 m, a2 = 0.355 m)
    a1, a2 = 0.445, 0.355
    r2 = a1**2 + a2**2 + 2 * a1 * a2 * math.cos(theta2)
    assert payload_inertia(theta2, payload) == pytest.approx(
        payload_inertia(theta2, 0.0) + payload * r2, rel=1e-12)


def test_payload_inertia_rejects_bad_input():
    with pytest.raises(RobotModelError, match="payload must be a non-negative"):
        payload_inertia(0.0, -1.0)
    with pytest.raises(RobotModelError, match="theta2 must be a finite"):
        payload_inertia(math.nan)


@pytest.mark.parametrize("JL", [7.46, 9.3, 13.5])
def test_frozen_plant_is_the_joint_model_at_that_inertia(JL):
    # second route: the servo model evaluated with J_L given directly (no LFT)
    P = frozen_inertia_plant(JL).P
    w = np.logspace(-1, 3, 9)
    via_lft = P[P.noutputs - 1, P.ninputs - 1](1j * w)  # u -> y = r - θ_L
    direct = -joint_model(1, JL=JL)[0, 0](1j * w)
    np.testing.assert_allclose(via_lft, direct, rtol=1e-8)
    assert [blk.spec() for blk in frozen_inertia_plant(JL).blocks] == [("real", 1)]


def test_one_task_margins_are_consistent():
    K = robust_hinf_design(1).K
    arrays = tuple(np.asarray(x, dtype=float) for x in (K.A, K.B, K.C, K.D))
    omega = np.logspace(-2, 4, 25)
    out = joint1_margins(0.0, 0.0, controllers={"hinf": arrays}, omega=omega)
    assert out["JL"] == pytest.approx(10.9, rel=1e-12) and out["delta_J"] == pytest.approx(1.0)
    assert out["hinf_stable"]
    # μ with the performance block is at least σ̄ of the performance channel (Δ = 0 is allowed),
    # and the peak of σ̄ on a grid cannot exceed the H∞ norm (computed by Hamiltonian bisection)
    N = frozen_inertia_plant(out["JL"]).close(K).P
    assert out["hinf_rp"] >= out["hinf_np"] * (1 - 1e-9)
    assert out["hinf_np"] <= hinf_norm(N[1:, 1:]).value * (1 + 1e-9)


def test_definition_grid():
    assert MU_MARGINS.name == "scara-mu-margins"
    assert len(margin_grid(quick=True)) == 12 and len(margin_grid(quick=False)) == 45

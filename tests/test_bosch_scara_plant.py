"""The Bosch SCARA joint servo models: nominal, uncertain (LFT) and polytopic LPV (docs/models)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from robustctl.errors import RobotModelError, UncertaintyError
from robustctl_plants import bosch_scara

# 200 points from 0.01 rad/s to 1000 rad/s (one decade beyond the torsional mode and the current
# loop's -85 rad/s pole). Far above that |G| falls below 1e-10 and evaluating C (jωI − A)⁻¹ B is
# itself ill conditioned: a 1-ulp change of A moves it by 1.5e-8 relative at 2.5e3 rad/s (measured),
# so 1e-9 agreement there would test rounding, not the model; the system matrices are compared
# entry by entry instead (test_substitute_equals_the_directly_built_plant).
OMEGA = np.logspace(-2, 3, 200)


def _fr(sys):
    return sys(1j * OMEGA, squeeze=False)


def _assert_same(sys, ref, rtol=1e-9):
    a, b = _fr(sys), _fr(ref)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=0)


def _assert_same_poles(sys, ref, rtol=1e-9):
    np.testing.assert_allclose(
        np.sort_complex(control.poles(sys)),
        np.sort_complex(control.poles(ref)),
        rtol=rtol,
        atol=1e-9,
    )


def _resonance(sys):
    """(frequency [rad/s], damping) of the lightly damped complex pair."""
    p = control.poles(sys)
    pair = p[np.argmax(p.imag)]
    return abs(pair), -pair.real / abs(pair)


def test_parameters_have_units_and_sources():
    for joint in (1, 2):
        params = bosch_scara.parameters(joint)
        assert set(params) == {
            "Fv",
            "FvL",
            "Km",
            "Rm",
            "Jm",
            "Lm",
            "N",
            "Kp2",
            "Ki2",
            "Ks",
            "Ds",
            "JL",
        }
        for p in params.values():
            assert p.unit and p.source and math.isfinite(p.value)
    p1 = bosch_scara.parameters(1)
    assert p1["Km"].value == 0.24 and p1["N"].value == 1 / 129 and p1["FvL"].range == (45.0, 135.0)
    # J_L1 range from the robot core equals Table A.3 (M11(0) = 10.9, M11(π/2) = 7.46 kg m²)
    np.testing.assert_allclose(p1["JL"].range, (7.46, 10.9), rtol=1e-12)
    with pytest.raises(RobotModelError, match="joint must be 1 or 2"):
        bosch_scara.parameters(3)


def test_link_inertia_from_the_robot_core():
    from robustctl.robot import presets

    robot = presets.bosch_scara()
    for t in (0.0, 0.7, math.pi / 2):
        M = robot.inertia([0.0, t, 0.0])
        assert bosch_scara.link_inertia(1, t) == pytest.approx(M[0, 0], rel=1e-14)
        assert bosch_scara.link_inertia(2, t) == pytest.approx(M[1, 1], rel=1e-14)
    jl0 = robot.inertia([0.0, 0.0, 0.0])[0, 0]
    _assert_same(bosch_scara.joint_model(1, theta2=0.0), bosch_scara.joint_model(1, JL=jl0))


def test_link_inertias_are_the_pointwise_link_inertias():
    # one batched robot-core call per trajectory: the same numbers as pose by pose, to the bit
    th = np.linspace(-0.3, 2.0, 37)
    for joint in (1, 2):
        np.testing.assert_array_equal(bosch_scara.link_inertias(joint, th),
                                      [bosch_scara.link_inertia(joint, x) for x in th])
    p = bosch_scara.lpv_theta2_trajectory(np.linspace(0.0, 6.0, 25))
    one = [bosch_scara.lpv_theta2_trajectory([x])[0] for x in np.linspace(0.0, 6.0, 25)]
    np.testing.assert_array_equal(p, one)
    with pytest.raises(RobotModelError, match="finite angles"):
        bosch_scara.link_inertias(1, [0.0, math.nan])
    with pytest.raises(RobotModelError, match="1-D"):
        bosch_scara.link_inertias(1, [[0.0]])
    with pytest.raises(RobotModelError, match="joint must be 1 or 2"):
        bosch_scara.link_inertias(3, [0.0])


def test_spec_check_poles():
    """Joint-1 poles at J_L = 9.18: 0, −0.555, −4.70 ± 96.75j, −84.7, −1829 (docs/models §Checks).

    Those digits are reproduced with Ks = 8.2e4 N m/rad (Table A.3, θ2 = 0); with the tabulated
    nominal Ks1 = 7.9e4 the torsional pair moves to −4.70 ± 94.96j and the rest is unchanged.
    """
    quoted = np.array([0.0, -0.555, -4.70 + 96.75j, -4.70 - 96.75j, -84.7, -1829.0])
    ours = control.poles(bosch_scara.joint_model(1, JL=9.18, Ks=8.2e4))
    for q in quoted:
        k = np.argmin(abs(ours - q))
        assert abs(ours[k] - q) <= 5e-3 * max(1.0, abs(q)), (q, ours[k])
    freq, zeta = _resonance(bosch_scara.joint_model(1, JL=9.18, Ks=8.2e4))
    assert freq / (2 * np.pi) == pytest.approx(15.4, abs=0.05) and zeta == pytest.approx(
        0.05, abs=0.005
    )
    nominal_ks = control.poles(bosch_scara.joint_model(1, JL=9.18))
    assert np.max(nominal_ks.imag) == pytest.approx(94.96, abs=0.01)


@pytest.mark.parametrize("joint", [1, 2])
def test_physical_sanity(joint):
    p = bosch_scara.parameters(joint)
    lo, hi = p["JL"].range
    N, Jm, Ks = p["N"].value, p["Jm"].value, p["Ks"].value
    for jl in (lo, p["JL"].value, hi):
        G = bosch_scara.joint_model(joint, JL=jl)
        poles = control.poles(G)
        assert np.sum(abs(poles) < 1e-9) == 1  # one integrator (θ_L from θ̇_L)
        assert np.all(np.delete(poles.real, np.argmin(abs(poles))) < 0)
        freq, zeta = _resonance(G)
        # undamped two-inertia torsion mode: ω² = Ks (1/J_L + N²/J_m) (reflected motor inertia)
        assert freq == pytest.approx(math.sqrt(Ks * (1 / jl + N**2 / Jm)), rel=0.01)
        assert 0.0 < zeta < 0.1
        if joint == 1:
            assert 13.5 <= freq / (2 * np.pi) <= 17.0
        # current-loop DC gain: u -> i, with the θ_L integrator (it drives nothing) removed
        A, B = G.A[1:, 1:], G.B[1:, :1]
        i_dc = -np.eye(5)[3] @ np.linalg.solve(A, B)
        assert i_dc[0] == pytest.approx(1.0, abs=1e-12)


def test_energy_is_conserved_without_damping():
    """With Fv = FvL = Ds = 0, ½(J_L θ̇_L² + Ks x3² + J_m θ̇_m²) is constant: Q A_mech is skew."""
    undamped = {"Fv": 0.0, "Ds": 0.0}
    p = bosch_scara.parameters(1, overrides=undamped)
    jl, ks = 9.0, p["Ks"].value
    A_mech = bosch_scara.joint_model(1, JL=jl, FvL=0.0, overrides=undamped).A[:4, :4]
    Q = np.diag([0.0, jl, ks, p["Jm"].value])
    np.testing.assert_allclose(Q @ A_mech + A_mech.T @ Q, 0.0, atol=1e-9)


def test_uncertain_model_structure():
    G = bosch_scara.uncertain_joint_model(1)
    assert G.names == ("JL1", "FvL1")
    assert [b.spec() for b in G.blocks] == [("real", 1), ("real", 1)]
    assert (G.M.ninputs, G.M.noutputs, G.M.nstates) == (4, 3, 6)
    _assert_same(G.nominal, bosch_scara.joint_model(1))
    # 1/J_L is affine in δ_J (docs/models/uncertainty_lpv.md): no δ_J self-feedback (M11 entry 0)
    assert abs(G.M.D[0, 0]) < 1e-12
    G2 = bosch_scara.uncertain_joint_model(2, stiffness=True)
    assert G2.names == ("JL2", "FvL2", "Ks2") and G2.blocks.delta_shape == (3, 3)


def _corner_centre_random(joint, rng, n_random=3):
    p = bosch_scara.parameters(joint)
    jl, fv = p["JL"], p["FvL"]
    points = [(a, b) for a in jl.range for b in fv.range] + [(jl.value, fv.value)]
    points += [(rng.uniform(*jl.range), rng.uniform(*fv.range)) for _ in range(n_random)]
    return points


@pytest.mark.parametrize("joint", [1, 2])
def test_substitute_equals_the_directly_built_plant(joint):
    G = bosch_scara.uncertain_joint_model(joint)
    rng = np.random.default_rng(3)
    for jl, fv in _corner_centre_random(joint, rng):
        sys = G.substitute({f"JL{joint}": jl, f"FvL{joint}": fv})
        ref = bosch_scara.joint_model(joint, JL=jl, FvL=fv)
        _assert_same(sys, ref)
        _assert_same_poles(sys, ref)
        for X, Y in ((sys.A, ref.A), (sys.B, ref.B), (sys.C, ref.C), (sys.D, ref.D)):
            np.testing.assert_allclose(X, Y, rtol=1e-13, atol=1e-13 * np.max(np.abs(Y)))


def test_substitute_with_stiffness_and_normalised_values():
    G = bosch_scara.uncertain_joint_model(1, stiffness=True)
    e = bosch_scara.uncertain_elements(1)
    sys = G.substitute({"JL1": 1.0, "FvL1": -1.0, "Ks1": 0.5}, normalized=True)
    ref = bosch_scara.joint_model(
        1, JL=e["JL"].denormalize(1.0), FvL=e["FvL"].denormalize(-1.0), Ks=e["Ks"].denormalize(0.5)
    )
    _assert_same(sys, ref)
    assert e["JL"].denormalize(1.0) == pytest.approx(10.9) and e["FvL"].denormalize(-1.0) == 45.0


def test_lpv_polytope():
    psys = bosch_scara.lpv_joint_model(1)
    lo, hi = bosch_scara.lpv_box(1)
    np.testing.assert_allclose(lo, [1 / 10.9, 45 / 10.9], rtol=1e-12)
    np.testing.assert_allclose(hi, [1 / 7.46, 135 / 7.46], rtol=1e-12)
    assert len(psys.vertices) == 4
    for vertex, (p1, p2) in zip(psys.vertices, psys.params, strict=True):
        _assert_same(vertex, bosch_scara.joint_model(1, JL=1 / p1, FvL=p2 / p1))
        np.testing.assert_allclose(psys.at([p1, p2]).A, vertex.A, rtol=1e-12, atol=1e-9)
    rng = np.random.default_rng(11)
    for _ in range(5):
        p = lo + rng.uniform(size=2) * (hi - lo)
        c = psys.coordinates(p)
        assert np.all(c >= -1e-12) and c.sum() == pytest.approx(1.0, abs=1e-12)
        # (A, B) affine in (p1, p2): the interpolation is the model at J_L = 1/p1, F_vL = p2/p1
        direct = bosch_scara.joint_model(1, JL=1 / p[0], FvL=p[1] / p[0])
        interp = psys.at(p)
        for X, Y in ((interp.A, direct.A), (interp.B, direct.B), (interp.C, direct.C)):
            np.testing.assert_allclose(X, Y, rtol=1e-10, atol=1e-9)


def test_bad_input():
    with pytest.raises(RobotModelError, match="theta2 or JL"):
        bosch_scara.joint_model(1, theta2=0.0, JL=9.0)
    with pytest.raises(RobotModelError, match="JL must be a positive"):
        bosch_scara.joint_model(1, JL=-1.0)
    with pytest.raises(RobotModelError, match="theta2"):
        bosch_scara.joint_model(1, theta2=float("nan"))
    with pytest.raises(UncertaintyError, match="no uncertain element"):
        bosch_scara.uncertain_joint_model(1).substitute({"JL2": 1.0})


def test_plant_family_section_quick():
    from robustctl_plants.bosch_scara.sections import plant_family

    result = plant_family.run(quick=True, verbose=False)
    numbers = result.numbers
    assert len(numbers["members"]) == 9 and numbers["all_members_one_integrator"]
    assert numbers["max_current_loop_dc_gain_error"] < 1e-12
    lo, hi = numbers["resonance_hz_range"]
    assert 13.5 < lo < hi < 17.0
    assert set(result.figures) == set(plant_family.CAPTIONS)
    # the grid's corner members are the plants at the range ends
    corner = numbers["members"][0]
    assert (corner["J_L"], corner["F_vL"]) == pytest.approx((7.46, 45.0))


def test_lpv_prefilter_and_trajectory():
    """W_f = (s + 2π·40)/(s/2000 + 2π·100): DC gain 0.4, HF gain 2000 (thesis §4.6.6)."""
    Wf = bosch_scara.lpv_prefilter()
    assert control.dcgain(Wf) == pytest.approx(0.4, rel=1e-12)
    assert abs(Wf(1e9j)) == pytest.approx(2000.0, rel=1e-6)
    lo, hi = bosch_scara.lpv_box(1)
    t = np.linspace(0.0, 2.0, 401)
    p = bosch_scara.lpv_parameter_trajectory(t)
    assert p.shape == (401, 2)
    assert np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12)
    np.testing.assert_allclose(p[0], [hi[0], (lo[1] + hi[1]) / 2], rtol=1e-12)
    np.testing.assert_allclose(p[-1], (lo + hi) / 2, rtol=1e-3)


def _gain(D):
    D = np.atleast_2d(np.asarray(D, dtype=float))
    return control.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D)


def test_generalized_plant_by_composition():
    """Fig. 4.17 built with UncertainSystem operations: inputs (u_Δ, r, d, u), outputs
    (y_Δ, e_p, e_u, y); at any δ it equals the plant built with python-control from joint_model."""
    from robustctl import vstack

    wu = 1e-2  # thesis §4.6.2: Wp = 0.95 (s² + 1.8 s + 10)/(s² + 8 s + 0.01), Wu = 1e-2
    weights = control.tf(  # (err, u) -> (e_p, e_u, y) = (Wp err, Wu u, err)
        [[[0.95, 0.95 * 1.8, 9.5], [0.0]], [[0.0], [wu]], [[1.0], [0.0]]],
        [[[1.0, 8.0, 0.01], [1.0]], [[1.0], [1.0]], [[1.0], [1.0]]],
    )
    pick_ud, pick_r, pick_u = _gain([[0, 0, 1], [0, 1, 0]]), _gain([[1, 0, 0]]), _gain([[0, 0, 1]])
    G = bosch_scara.uncertain_joint_model(1)
    P = weights * vstack(pick_r - G * pick_ud, pick_u)  # the plant is read once: r − θ_L
    assert P.names == ("JL1", "FvL1") and P.blocks.delta_shape == (2, 2)
    assert (P.M.ninputs, P.M.noutputs) == (5, 5)
    for jl, fv in ((7.46, 45.0), (10.9, 135.0), (9.3, 70.0)):
        Gv = bosch_scara.joint_model(1, JL=jl, FvL=fv)
        q = _gain([[1.0], [0.0]]) * (pick_r - Gv * pick_ud) + _gain([[0.0], [1.0]]) * pick_u
        _assert_same(P.substitute({"JL1": jl, "FvL1": fv}), control.ss(weights) * q)

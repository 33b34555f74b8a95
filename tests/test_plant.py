"""GeneralizedPlant and Partition: signal groups, the one split, closing and scaling, and the
routines that accept a GeneralizedPlant instead of channel counts."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl import GeneralizedPlant, Partition, hinfsyn, musyn, robust_analysis
from robustctl.dk.examples import distillation_problem
from robustctl.errors import DimensionError
from robustctl.lft import lft_lower, lft_upper
from robustctl.mu import worst_case_gain_curve
from robustctl.plant import partition
from robustctl.uncertain import BlockStructure

# G = 1/(s + 1), complex input uncertainty of weight 0.5, z = 0.5 (G (u + u_Δ) + w), y = −(…):
# inputs (u_Δ, w, u), outputs (y_Δ, z, y) (the musyn docstring's example)
_P = ct.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[0.0], [0.5], [-1.0]],
           [[0.0, 0.0, 0.5], [0.0, 0.5, 0.0], [0.0, -1.0, 0.0]])


def _random_plant(rng, n=3, groups_in=(2, 1, 1), groups_out=(2, 1, 1)):
    return ct.ss(rng.normal(size=(n, n)) - 3 * np.eye(n), rng.normal(size=(n, sum(groups_in))),
                 rng.normal(size=(sum(groups_out), n)),
                 rng.normal(size=(sum(groups_out), sum(groups_in))))


def test_signal_groups_and_shapes():
    gp = GeneralizedPlant(_P, nmeas=1, ncon=1, blocks=[("complex", 1)], name="demo")
    assert gp.inputs == {"u_delta": slice(0, 1), "w": slice(1, 2), "u": slice(2, 3)}
    assert gp.outputs == {"y_delta": slice(0, 1), "z": slice(1, 2), "y": slice(2, 3)}
    assert gp.blocks.m_shape == (1, 1) and gp.perf_shape == (1, 1)
    assert gp.blocks == BlockStructure([("complex", 1)])
    assert gp.rp_blocks == gp.blocks.with_performance(1, 1)
    plain = GeneralizedPlant(_P, nmeas=1, ncon=1)
    assert plain.blocks is None and plain.inputs["u_delta"] == slice(0, 0)
    assert plain.outputs["y_delta"] == slice(0, 0) and plain.perf_shape == (2, 2)
    # a full 2 × 1 block takes 1 output (y_Δ) and 2 inputs (u_Δ)
    P = _random_plant(np.random.default_rng(0), groups_in=(2, 1, 1), groups_out=(1, 2, 1))
    full = GeneralizedPlant(P, nmeas=1, ncon=1, blocks=[("full", 2, 1)])
    assert full.blocks.m_shape == (1, 2) and full.perf_shape == (1, 2)
    assert full.inputs["u_delta"] == slice(0, 2) and full.outputs["y_delta"] == slice(0, 1)


def test_partition_is_the_nine_matrix_split():
    rng = np.random.default_rng(1)
    P = _random_plant(rng)
    part = GeneralizedPlant(P, nmeas=1, ncon=1).partition()
    A, B, C, D = P.A, P.B, P.C, P.D
    np.testing.assert_array_equal(np.block([[part.A, part.B1, part.B2],
                                            [part.C1, part.D11, part.D12],
                                            [part.C2, part.D21, part.D22]]),
                                  np.block([[A, B], [C, D]]))
    assert part.B2.shape == (3, 1) and part.C2.shape == (1, 3) and part.D11.shape == (3, 3)
    assert part.channels("u") == f"u = ({P.input_labels[-1]})"
    np.testing.assert_array_equal(partition(P, 1, 1).D21, part.D21)


def test_partition_scaled_is_a_state_similarity():
    rng = np.random.default_rng(2)
    P = _random_plant(rng)
    part, t = partition(P, 1, 1), np.array([1e-3, 1.0, 1e3])
    s = part.scaled(t)
    # the transfer function is unchanged; the D blocks are untouched
    for w in (0.1, 10.0):
        ref = part.C1 @ np.linalg.solve(1j * w * np.eye(3) - part.A, part.B1) + part.D11
        got = s.C1 @ np.linalg.solve(1j * w * np.eye(3) - s.A, s.B1) + s.D11
        np.testing.assert_allclose(got, ref, rtol=1e-10)
    assert s.D12 is part.D12 and s.input_labels == part.input_labels


def test_partition_combine_is_matrixwise_convex_combination():
    rng = np.random.default_rng(3)
    a, b = partition(_random_plant(rng), 1, 1), partition(_random_plant(rng), 1, 1)
    mix = Partition.combine([a, b], np.array([0.25, 0.75]))
    for name in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"):
        np.testing.assert_allclose(getattr(mix, name),
                                   0.25 * getattr(a, name) + 0.75 * getattr(b, name))


def test_close_is_the_lower_lft_and_keeps_the_blocks():
    gp = GeneralizedPlant(_P, nmeas=1, ncon=1, blocks=[("complex", 1)], name="demo")
    K = ct.ss([[-2.0]], [[1.0]], [[3.0]], [[0.5]])
    N = gp.close(K)
    assert (N.nmeas, N.ncon, N.blocks, N.perf_shape, N.name) == (0, 0, gp.blocks, (1, 1), "demo")
    ref = lft_lower(_P, K)
    for w in (0.0, 1.0, 30.0):
        np.testing.assert_allclose(N.P(1j * w), ref(1j * w), rtol=1e-12)
    with pytest.raises(DimensionError, match="closed loop already"):
        N.close(K)


def test_scale_uncertainty_leaves_every_perturbed_plant_unchanged():
    # a repeated real scalar (2 channels) and a full 1 × 2 block: D = diag(d1 I2, d2)
    rng = np.random.default_rng(4)
    P = _random_plant(rng, groups_in=(3, 1, 1), groups_out=(4, 1, 1))
    gp = GeneralizedPlant(P, nmeas=1, ncon=1, blocks=[("real", 2), ("full", 1, 2)])
    scaled = gp.scale_uncertainty([3.0, 0.1])
    assert scaled.blocks == gp.blocks and scaled.nmeas == 1
    delta = np.zeros((3, 4))
    delta[:2, :2] = 0.7 * np.eye(2)
    delta[2:, 2:] = [[0.3, -0.5]]
    a, b = lft_upper(P, delta), lft_upper(scaled.P, delta)
    for w in (0.3, 5.0):
        np.testing.assert_allclose(b(1j * w), a(1j * w), rtol=1e-10)
    with pytest.raises(DimensionError, match="2 positive scalings"):
        gp.scale_uncertainty([1.0])
    with pytest.raises(DimensionError, match="no uncertainty blocks"):
        GeneralizedPlant(P, nmeas=1, ncon=1).scale_uncertainty([1.0])


@pytest.mark.parametrize("kwargs, match", [
    ({"nmeas": -1, "ncon": 1}, "nmeas must be an integer >= 0"),
    ({"nmeas": 1, "ncon": 1.5}, "ncon must be an integer >= 0"),
    ({"nmeas": 2, "ncon": 2, "blocks": [("real", 2)]}, "check the blocks and counts"),
])
def test_bad_counts_and_blocks_are_refused(kwargs, match):
    with pytest.raises(DimensionError, match=match):
        GeneralizedPlant(_P, **kwargs)


def test_bad_plants_are_refused():
    with pytest.raises(DimensionError, match=r"must be a control\.StateSpace"):
        GeneralizedPlant(np.eye(2), nmeas=1, ncon=1)
    with pytest.raises(DimensionError, match="non-finite"):
        GeneralizedPlant(ct.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]]))


def test_hinfsyn_accepts_a_generalized_plant():
    P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])  # python-control's SB10AD test plant
    a, b = hinfsyn(P, 1, 1), hinfsyn(GeneralizedPlant(P, nmeas=1, ncon=1))
    assert a.gamma == b.gamma
    np.testing.assert_array_equal(a.K.A, b.K.A)
    with pytest.raises(DimensionError, match="contradicts"):
        hinfsyn(GeneralizedPlant(P, nmeas=1, ncon=1), 1, 2)
    with pytest.raises(DimensionError, match=r"nmeas = 0 must be in 1\.\.1"):
        hinfsyn(GeneralizedPlant(P))


def test_musyn_accepts_a_generalized_plant():
    gp = GeneralizedPlant(_P, nmeas=1, ncon=1, blocks=[("complex", 1)])
    w = np.logspace(-2, 2, 20)
    a = musyn(_P, [("complex", 1)], 1, 1, omega=w, max_iter=1, verbose=False)
    b = musyn(gp, omega=w, max_iter=1, verbose=False)
    assert [it.peak_mu_upper for it in a.iterations] == [it.peak_mu_upper for it in b.iterations]
    with pytest.raises(DimensionError, match="blocks missing"):
        musyn(_P, None, 1, 1, omega=w)
    with pytest.raises(DimensionError, match="no uncertainty blocks"):
        musyn(GeneralizedPlant(_P, nmeas=1, ncon=1), omega=w)
    with pytest.raises(DimensionError, match="contradict"):
        musyn(gp, [("real", 1)], omega=w)


def test_distillation_problem_is_a_generalized_plant():
    prob = distillation_problem()
    assert isinstance(prob, GeneralizedPlant)
    assert (prob.nmeas, prob.ncon, prob.perf_shape, prob.blocks.m_shape) == (2, 2, (2, 2), (2, 2))


def test_robust_analysis_and_gain_curve_accept_the_closed_loop():
    gp = GeneralizedPlant(_P, nmeas=1, ncon=1, blocks=[("complex", 1)])
    K = [[-0.5]]  # a static gain
    w = [0.0, 1.0, 10.0]
    a = robust_analysis(lft_lower(_P, K), [("complex", 1)], (1, 1), w)
    b = robust_analysis(gp.close(K), omega=w)
    assert a.rp.peak_upper == b.rp.peak_upper and a.rs.peak_upper == b.rs.peak_upper
    with pytest.raises(DimensionError, match="still has control channels"):
        robust_analysis(gp, omega=w)
    with pytest.raises(DimensionError, match="blocks and perf_shape are needed"):
        robust_analysis(lft_lower(_P, K), omega=w)
    with pytest.raises(DimensionError, match="contradicts"):
        robust_analysis(gp.close(K), None, (2, 1), w)
    c = worst_case_gain_curve(gp.close(K), omega=w, levels=[0.0, 0.5], verbose=False)
    d = worst_case_gain_curve(lft_lower(_P, K), [("complex", 1)], (1, 1), w, levels=[0.0, 0.5],
                              verbose=False)
    np.testing.assert_array_equal(c.upper, d.upper)

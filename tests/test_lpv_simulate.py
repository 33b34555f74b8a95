"""simulate_lpv / frozen_step_responses / tracking_metrics against independent routes."""

from __future__ import annotations

import itertools

import control as ct
import numpy as np
import pytest

from robustctl.errors import DimensionError
from robustctl.lpv import (
    PolytopicSystem,
    frozen_step_responses,
    lpv_hinfsyn,
    simulate_lpv,
    tracking_metrics,
)


def _plant(q):
    """Damped mass with inputs (u, d) and output position; stiffness and damping follow q."""
    return ct.ss([[0.0, 1.0], [-q[0], -1.0 - q[0]]], [[0.0, 0.0], [1.0, 1.0]], [[1.0, 0.0]],
                 [[0.0, 0.0]])


def _generalized(G):
    """Inputs (r, u), outputs (e = r - y, 0.1 u, y_meas = r - y): a small S/KS problem."""
    A, B, C = (np.asarray(x) for x in (G.A, G.B, G.C))
    return ct.ss(A, np.hstack([np.zeros((2, 1)), B[:, :1]]), np.vstack([-C, np.zeros((1, 2)), -C]),
                 [[1.0, 0.0], [0.0, 0.1], [1.0, 0.0]])


@pytest.fixture(scope="module")
def design():
    plant = PolytopicSystem.from_box(_plant, [1.0], [3.0], ["k"])
    gen = PolytopicSystem([_generalized(v) for v in plant.vertices], plant.params, plant.names)
    return plant, lpv_hinfsyn(gen, 1, 1)


def test_frozen_parameter_equals_lti_step_response(design):
    plant, res = design
    p = np.array([2.0])
    t = np.linspace(0.0, 8.0, 401)
    sim = simulate_lpv(plant, res, lambda _t: p, t, lambda _t: 1.0)
    # independent route: python-control's loop algebra on the frozen LTI plant and controller
    G, K = plant.at(p)[0, 0], res.controller_at(p)
    T = ct.feedback(G * K, 1)
    ref = ct.step_response(T, T=t).outputs.ravel()
    np.testing.assert_allclose(sim["y"][:, 0], ref, atol=2e-5)
    KS = ct.feedback(K, G)
    np.testing.assert_allclose(sim["u"][:, 0], ct.step_response(KS, T=t).outputs.ravel(),
                               atol=2e-4 * np.max(np.abs(sim["u"])))
    np.testing.assert_allclose(sim["e"][:, 0], 1.0 - sim["y"][:, 0], atol=1e-12)
    frozen = frozen_step_responses(plant, res, [p], t)
    np.testing.assert_allclose(frozen["y"][0], ref, atol=1e-6)
    assert frozen["stable"].all()


def _rk4_reference(plant, res, p_of_t, t, substeps=25):
    """Fixed-step RK4 of the scheduled loop, written from the block diagram (u = K(p) (r - y))."""
    n = plant.nstates
    z = np.zeros(n + res.controller_matrices(p_of_t(0.0))[0].shape[0])

    def f(tt, z):
        G = plant.at(p_of_t(tt))
        Ak, Bk, Ck, Dk = res.controller_matrices(p_of_t(tt))
        x, xk = z[:n], z[n:]
        e = 1.0 - (G.C @ x)  # the plant has no feedthrough from u
        u = Ck @ xk + Dk @ e
        return np.concatenate([G.A @ x + G.B[:, :1] @ u, Ak @ xk + Bk @ e])

    ys = [0.0]
    for t0, t1 in itertools.pairwise(t):
        h = (t1 - t0) / substeps
        for k in range(substeps):
            s = t0 + k * h
            k1 = f(s, z)
            k2 = f(s + h / 2, z + h / 2 * k1)
            k3 = f(s + h / 2, z + h / 2 * k2)
            k4 = f(s + h, z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ys.append((plant.at(p_of_t(t1)).C @ z[:n])[0])
    return np.array(ys)


def test_time_varying_parameter_matches_rk4(design):
    plant, res = design
    p_of_t = lambda tt: np.array([2.0 + np.exp(-tt) * np.sin(5 * tt)])  # noqa: E731
    t = np.linspace(0.0, 3.0, 16)
    sim = simulate_lpv(plant, res, p_of_t, t, lambda _t: 1.0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sim["y"][:, 0], _rk4_reference(plant, res, p_of_t, t), atol=1e-6)
    np.testing.assert_allclose(sim["p"][:, 0], [p_of_t(tt)[0] for tt in t])


def test_tracking_metrics_closed_form():
    # y = 1 - exp(-t): rise 10 -> 90 % = ln 9, 2 % settling = ln 50, no overshoot
    t = np.linspace(0.0, 10.0, 20_001)
    m = tracking_metrics(t, 1.0 - np.exp(-t), 1.0, u=np.exp(-t))
    assert m.rise_time == pytest.approx(np.log(9.0), abs=6e-4)
    assert m.settling_time == pytest.approx(np.log(50.0), abs=6e-4)
    assert m.overshoot == 0.0 and m.peak_control == 1.0
    # a second-order underdamped response: overshoot exp(-pi zeta / sqrt(1 - zeta^2))
    zeta = 0.3
    y = ct.step_response(ct.tf([1.0], [1.0, 2 * zeta, 1.0]), T=t).outputs.ravel()
    expect = 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    assert tracking_metrics(t, y, 1.0).overshoot == pytest.approx(expect, rel=1e-4)


def test_bad_inputs(design):
    plant, res = design
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(DimensionError, match="control_inputs"):
        simulate_lpv(plant, res, lambda _t: [2.0], t, lambda _t: 1.0, control_inputs=[5])
    with pytest.raises(DimensionError, match="increasing"):
        simulate_lpv(plant, res, lambda _t: [2.0], t[::-1], lambda _t: 1.0)
    with pytest.raises(DimensionError, match="LPVResult"):
        simulate_lpv(plant, "K", lambda _t: [2.0], t, lambda _t: 1.0)
    with pytest.raises(DimensionError, match="r != 0"):
        tracking_metrics(t, t, 0.0)


def _loops(plant, res, **channels):
    from robustctl.lpv.simulate import _FrozenLoops, _loop

    return _FrozenLoops(plant, res, _loop(plant, res, channels.get("u"), channels.get("y")))


def test_fast_loop_is_the_general_loop(design):
    # the right-hand side's loop (shared weights, Du = 0 written out) against _closed_loop,
    # the general algebra with (I + Dk Du)^-1: the same numbers to the bit
    from robustctl.lpv.simulate import _closed_loop

    plant, res = design
    loops = _loops(plant, res)
    assert loops.shared and loops.proper
    for p in ([1.0], [1.7], [3.0]):
        A, B = loops.state_matrices(p)
        Ar, Br, Cr, Dr = _closed_loop(plant, res, loops.loop, p)
        np.testing.assert_array_equal(A, Ar)
        np.testing.assert_array_equal(B, Br)
    P = np.array([[1.0], [1.7], [3.0]])
    C, D = loops.output_matrices(P)
    for j, p in enumerate(P):
        _, _, Cr, Dr = _closed_loop(plant, res, loops.loop, p)
        np.testing.assert_allclose(C[j], Cr, rtol=1e-15, atol=0)
        np.testing.assert_allclose(D[j], Dr, rtol=1e-15, atol=0)


def test_loop_with_feedthrough_and_scattered_channels():
    # Du != 0 (the general path, I + Dk Du inverted) and channels that are not one run of
    # indices (fancy indexing instead of slices): the state and output matrices of the batched
    # and the per-point forms agree, and the simulation runs
    from robustctl.lpv.simulate import _closed_loop

    def plant_at(q):
        return ct.ss([[-q[0]]], [[1.0, 0.5, 1.0]], [[1.0], [2.0]],
                     [[0.0, 0.0, 0.2], [0.0, 0.0, 0.0]])

    plant = PolytopicSystem.from_box(plant_at, [1.0], [2.0])
    gen = PolytopicSystem([ct.ss(v.A, [[0.0, 1.0]], [[-1.0], [0.0], [-1.0]],
                                 [[1.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
                           for v in plant.vertices], plant.params)
    res = lpv_hinfsyn(gen, 1, 1)
    loops = _loops(plant, res, u=[2], y=[0])
    assert not loops.proper and loops._cuts is not None
    scattered = _loops(plant, res, u=[1], y=[1])
    assert scattered.proper and scattered._cuts is None
    for lp in (loops, scattered):
        for p in ([1.2], [1.9]):
            Ar, Br, Cr, Dr = _closed_loop(plant, res, lp.loop, p)
            A, B = lp.state_matrices(p)
            np.testing.assert_array_equal(A, Ar)
            np.testing.assert_array_equal(B, Br)
            C, D = lp.output_matrices(np.array([p]))
            np.testing.assert_allclose(C[0], Cr, rtol=1e-14, atol=1e-15)
            np.testing.assert_allclose(D[0], Dr, rtol=1e-14, atol=1e-15)
    out = simulate_lpv(plant, res, lambda tt: [1.5 + 0.4 * np.sin(tt)], np.linspace(0, 2, 21),
                       lambda tt: 1.0, control_inputs=[2], measured_outputs=[0])
    assert np.all(np.isfinite(out["y"]))


def test_bad_trajectory_shape(design):
    plant, res = design
    with pytest.raises(DimensionError, match="p_of_t"):
        simulate_lpv(plant, res, lambda _t: [2.0, 1.0], np.linspace(0.0, 1.0, 5), lambda _t: 1.0)

"""Chapter-5 laws in closed loop: checks that fail when a law or the simulator is wrong."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from robustctl.errors import DimensionError, InvalidOptionError
from robustctl.nonlinear import (
    ComputedTorque,
    PDGravity,
    Reference,
    RefPoint,
    Regressor,
    SlidingMode,
    SlidingModeCT,
    SlotineLi,
    constant,
    simulate,
    sinusoid,
    switch,
)
from robustctl.robot import Joint, Link, Robot, presets


def test_computed_torque_is_the_model_inverse_dynamics():
    rr = presets.planar("RR")
    ct = ComputedTorque(rr, kp=[4.0, 9.0], kd=[1.0, 2.0])
    q, qd = np.array([0.3, -0.2]), np.array([0.1, 0.4])
    ref = RefPoint(np.array([0.5, 0.1]), np.array([0.0, 0.2]), np.array([1.0, -1.0]))
    v = ref.qdd + ct.kd * (ref.qd - qd) + ct.kp * (ref.q - q)
    expect = rr.inertia(q) @ v + rr.coriolis(q, qd) @ qd + rr.gravity_torque(q)
    np.testing.assert_allclose(ct.torque(0.0, q, qd, ref), expect, rtol=1e-12)


@pytest.mark.parametrize("robot", [presets.planar("RR"), presets.scara()], ids=lambda r: r.name)
def test_computed_torque_on_the_exact_model_tracks_to_integration_tolerance(robot):
    ref = sinusoid(amplitude=np.full(robot.n, 0.3), frequency=1.0, offset=np.full(robot.n, 0.2))
    res = simulate(robot, ComputedTorque(robot, kp=25.0, kd=10.0), ref, (0.0, 0.5),
                   rtol=1e-10, atol=1e-12, n_points=51)
    # e(0) = ė(0) = 0 and ë + K_d ė + K_p e = 0 exactly: only integration error remains.
    assert res.peak_error().max() < 1e-7


def test_pd_gravity_lyapunov_function_decreases():
    rr = presets.planar("RR")
    pd = PDGravity(rr, kp=[80.0, 310.0], kd=[50.0, 30.0])  # thesis §5.1.3 gains
    target = np.array([0.8, -0.4])
    res = simulate(rr, pd, constant(target), (0.0, 0.7), q0=[0.0, 0.0], qd0=[0.0, 0.0],
                   rtol=1e-9, atol=1e-11, n_points=2801)
    V = pd.lyapunov(res.q, res.qd, target)
    # dV/dt = −q̇ᵀ L q̇ <= 0 (thesis Eq. 153): V never increases beyond integration error
    assert np.all(np.diff(V) <= 1e-9 * V[0])
    assert V[-1] < 0.1 * V[0]
    # and its decrease is the dissipated power ∫ q̇ᵀ L q̇ dt
    from scipy.integrate import trapezoid
    diss = trapezoid(np.sum(pd.kd * res.qd**2, axis=1), res.t)
    # (trapezoidal rule on a 0.25 ms grid: relative quadrature error well below 1e-3)
    assert V[0] - V[-1] == pytest.approx(diss, rel=1e-3)


def test_sliding_surface_reached_in_time_and_error_within_boundary_layer():
    rr = presets.planar("RR")
    lam, rho, phi = 5.0, 4.0, 0.05  # reach times (|s(0)| − Φ)/ρ ≈ 0.26 s and 0.48 s
    ctl = SlidingModeCT(rr, lam=lam, rho=rho, switching="sat", phi=phi)
    ref = sinusoid(amplitude=[0.5, 0.5], frequency=0.5)
    q0 = np.array([0.1, -0.08])
    res = simulate(rr, ctl, ref, (0.0, 0.8), q0=q0, qd0=[0.0, 0.0], rtol=1e-9, atol=1e-11,
                   n_points=161)
    e, ed = res.error, res.qd_ref - res.qd
    s = ed + lam * e
    # exact model: ṡ = −ρ sat(s/Φ), so |s| falls at rate ρ until |s| = Φ
    t_reach = (np.abs(s[0]) - phi) / rho
    for j in range(2):
        after = res.t >= t_reach[j] + 1e-3
        assert np.abs(s[after, j]).max() <= phi * (1 + 1e-6)
        before = res.t < t_reach[j] - 1e-3
        np.testing.assert_allclose(np.abs(s[before, j]), np.abs(s[0, j]) - rho * res.t[before],
                                   atol=1e-6)
        # inside the layer ė = −λ e + s, |s| <= Φ: |e| <= Φ/λ + |e(t_r)| e^{−λ (t − t_r)}
        tr = res.t[after][0]
        e_r = abs(e[after, j][0])
        bound = phi / lam + e_r * np.exp(-lam * (res.t[after] - tr))
        assert np.all(np.abs(e[after, j]) <= bound + 1e-7)


def test_sliding_mode_with_model_error_stays_in_layer():
    rr = presets.planar("RR")
    from robustctl.nonlinear import ModelError
    ctl = SlidingMode(rr, lam=5.0, k=2.0, kd=1.0, switching="sat", phi=0.05)
    ref = sinusoid(amplitude=[0.5, 0.5], frequency=0.5)
    res = simulate(rr, ctl, ref, (0.0, 1.0), model_error=ModelError(mass=1.1), n_points=101)
    assert res.peak_error(t_from=0.5).max() < 0.05 / 5.0


def test_adaptive_law_lyapunov_decreases_and_estimates_approach_the_truth():
    # One revolute link in a vertical plane: base parameters ZZ, MX, MY (columns q̈_r,
    # g cos q, −g sin q); two incommensurate sines excite all three.
    pend = Robot([Joint.revolute(a=0.5)], [Link(2.0, com=(-0.2, 0.05, 0.0),
                                                inertia=np.diag([0.0, 0.01, 0.02]))],
                 gravity=(0.0, -9.81, 0.0))
    reg = Regressor(pend)
    assert reg.size == 3
    true = reg.base_parameters()
    a, b = sinusoid(amplitude=[1.0], frequency=[0.7]), sinusoid(amplitude=[0.6], frequency=[1.9])
    both = Reference(lambda t: tuple(x + y for x, y in zip(a.fn(t), b.fn(t), strict=True)),
                     1, "two sines")
    gamma = 0.5
    ctl = SlotineLi(reg, lam=5.0, kd=5.0, gamma=gamma)
    # 0.4 s only: the regressor pass costs milliseconds per call; the report runs longer
    res = simulate(pend, ctl, both, (0.0, 0.4), rtol=1e-7, atol=1e-9, n_points=21)
    s = (res.qd_ref - res.qd) + 5.0 * res.error
    M = pend.inertia(res.q)[:, 0, 0]
    err = res.estimate - true
    # V = ½ s M s + ½ φ̃ᵀ Γ φ̃ (thesis Eq. 227) with dV/dt = −K_D s² <= 0
    V = 0.5 * M * s[:, 0] ** 2 + 0.5 * gamma * np.sum(err**2, axis=1)
    assert np.all(np.diff(V) <= 1e-7 * V[0])
    rel = np.linalg.norm(err, axis=1) / np.linalg.norm(true)
    assert rel[0] == pytest.approx(1.0)
    # the estimate error need not fall monotonically (only V must); over 0.4 s it falls ~15 %
    assert rel[-1] < 0.9 * rel[0]


def test_adaptive_estimate_converges_at_the_floquet_rate():
    """φ̂ → φ under a persistently exciting sine, at a rate derived independently.

    One link about a vertical axis (no gravity): M = ZZ, one base parameter β with
    Y(q̈_r) = c q̈_r (c from the regressor). The Slotine–Li loop is exactly
    M ṡ + K_D s = −Y φ̃, dφ̃/dt = Γ⁻¹ Y s; as e → 0, Y → c q̈_d(t) and (s, φ̃) obey a linear
    1-periodic system whose slowest Floquet multiplier μ gives the rate −ln μ (here 2.97/s).
    First-order averaging would give c² ⟨q̈_d²⟩ K_D / (Γ (K_D² + M² ω²)) = 2.2/s: the gain is
    not small enough for it, so the monodromy matrix is computed by brute force instead.
    """
    zz, kd, gamma, w = 0.5, 5.0, 100.0, 2 * np.pi
    rob = Robot([Joint.revolute()], [Link(1.0, com=(0.0, 0.0, 0.0),
                                          inertia=np.diag([0.0, 0.0, zz]))],
                gravity=(0.0, 0.0, -9.81))
    reg = Regressor(rob)
    assert reg.size == 1
    beta = reg.base_parameters()
    one = np.ones((1, 1))
    c = reg(0 * one, 0 * one, 0 * one, one)[0, 0, 0]
    assert c * beta[0] == pytest.approx(zz, rel=1e-12)  # Y β = M q̈_r

    def reduced(t, x):
        y = -c * w**2 * np.sin(w * t)  # c q̈_d for q_d = sin(ωt)
        return [(-kd * x[0] - y * x[1]) / zz, y * x[0] / gamma]

    mono = np.column_stack([solve_ivp(reduced, (0.0, 1.0), e, rtol=1e-11, atol=1e-13).y[:, -1]
                            for e in np.eye(2)])
    rate = -np.log(np.abs(np.linalg.eigvals(mono)).max())
    ctl = SlotineLi(reg, lam=5.0, kd=kd, gamma=gamma, phi0=0.5 * beta)
    res = simulate(rob, ctl, sinusoid(amplitude=[1.0], frequency=[1.0]), (0.0, 3.0), rtol=1e-6,
                   atol=1e-9, n_points=61)
    err = np.abs(res.estimate[:, 0] - beta[0])
    late = res.t >= 1.0  # two whole periods, after the tracking transient
    fitted = -np.polyfit(res.t[late], np.log(err[late]), 1)[0]
    # measured 3.01 against 2.97: the fit spans two periods of a periodic decay, and e, Λ ė
    # (second order in φ̃) are still present at t = 1 s
    assert fitted == pytest.approx(rate, rel=0.05)
    assert err[-1] < 1e-3 * err[0]


def test_switch_and_bad_options():
    s = np.array([-1.0, -0.01, 0.0, 0.02, 3.0])
    np.testing.assert_array_equal(switch(s, "sgn", np.array(0.05)), [-1, -1, 0, 1, 1])
    np.testing.assert_allclose(switch(s, "sat", np.array(0.05)), [-1, -0.2, 0, 0.4, 1])
    rr = presets.planar("RR")
    with pytest.raises(InvalidOptionError, match="switching"):
        SlidingMode(rr, switching="tanh")
    with pytest.raises(DimensionError, match="kp"):
        PDGravity(rr, kp=[1.0, -2.0], kd=1.0)
    with pytest.raises(DimensionError, match="phi0"):
        SlotineLi(Regressor(rr), phi0=np.zeros(3))

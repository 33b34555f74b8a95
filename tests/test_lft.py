"""Lower/upper LFTs and the Redheffer star product, checked against independent routes."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustctl.errors import DimensionError
from robustctl.lft import (
    append,
    as_statespace,
    close_loop_matrix,
    close_static_loop,
    common_timebase,
    lft_lower,
    lft_upper,
    loop_singularity,
    star,
)

OMEGA = np.array([0.0, 0.3, 1.0, 3.7, 20.0])
SEEDS = st.integers(0, 2**32 - 1)


def _random_ss(rng, n, p, m, *, d_scale=0.3):
    """A random real system; A shifted so that its poles are off the imaginary axis."""
    A = rng.standard_normal((n, n)) - (2.0 + np.abs(rng.standard_normal())) * np.eye(n)
    return control.ss(
        A,
        rng.standard_normal((n, m)),
        rng.standard_normal((p, n)),
        d_scale * rng.standard_normal((p, m)),
    )


def _fr(sys, omega=OMEGA):
    return np.moveaxis(sys(1j * omega, squeeze=False), -1, 0)  # (nω, p, m)


def _close(a, b, rtol=1e-8):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * max(1.0, np.max(np.abs(b))))


@settings(max_examples=25, deadline=None)
@given(SEEDS)
def test_lft_lower_equals_control_feedback(seed):
    """F_l(P, K) = P11 + P12 · feedback(K, P22, +1) · P21, the loop built with python-control."""
    rng = np.random.default_rng(seed)
    nw, nu, nz, ny = (int(x) for x in rng.integers(1, 3, size=4))
    P = _random_ss(rng, int(rng.integers(1, 4)), nz + ny, nw + nu)
    K = _random_ss(rng, int(rng.integers(0, 3)), nu, ny)
    P11, P12 = P[:nz, :nw], P[:nz, nw:]
    P21, P22 = P[nz:, :nw], P[nz:, nw:]
    reference = P11 + P12 * control.feedback(K, P22, sign=1) * P21
    ours = lft_lower(P, K)
    assert ours.nstates == P.nstates + K.nstates
    _close(_fr(ours), _fr(reference))


@settings(max_examples=25, deadline=None)
@given(SEEDS)
def test_lft_upper_equals_direct_substitution(seed):
    """F_u(M, Δ) for a sampled constant Δ: as a system, and point-wise on the frequency response."""
    rng = np.random.default_rng(seed)
    r, c, p, m = (int(x) for x in rng.integers(1, 3, size=4))
    M = _random_ss(rng, int(rng.integers(1, 4)), c + p, r + m)
    Delta = 0.5 * rng.uniform(-1, 1, size=(r, c))
    Mjw = _fr(M)
    M11, M12, M21, M22 = Mjw[:, :c, :r], Mjw[:, :c, r:], Mjw[:, c:, :r], Mjw[:, c:, r:]
    direct = M22 + M21 @ Delta @ np.linalg.inv(np.eye(c) - M11 @ Delta) @ M12
    _close(_fr(lft_upper(M, Delta)), direct)
    _close(lft_upper(Mjw, Delta), direct, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(SEEDS)
def test_star_is_associative(seed):
    """(P ⋆ Q) ⋆ R = P ⋆ (Q ⋆ R) for a chain P -a,b- Q -c,d- R."""
    rng = np.random.default_rng(seed)
    wP, a, zP, b, c, d, wR, zR = (int(x) for x in rng.integers(1, 3, size=8))
    P = _random_ss(rng, 2, zP + b, wP + a)
    Q = _random_ss(rng, 2, a + d, b + c)
    R = _random_ss(rng, 1, c + zR, d + wR)
    left = star(star(P, Q, a, b), R, c, d)
    right = star(P, star(Q, R, c, d), a, b)
    assert (left.ninputs, left.noutputs) == (wP + wR, zP + zR)
    _close(_fr(left), _fr(right))


def test_upper_lft_of_a_scalar_parameter_closed_form():
    """M = [[0, 1], [2, 3]] with δ is 3 + 2δ; a dynamic Δ = 1/(s+1) gives 3 + 2/(s+1)."""
    M = np.array([[0.0, 1.0], [2.0, 3.0]])
    assert lft_upper(M, [[0.5]])[0, 0] == pytest.approx(4.0)
    sys = lft_upper(as_statespace(M), control.tf([1], [1, 1]))
    assert control.dcgain(sys) == pytest.approx(5.0)


def test_lower_lft_closed_form_pole_placement():
    """P = 1/(s+1) with y = x, u = -k y: the pole moves to -(1 + k)."""
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], np.zeros((2, 2)))
    cl = lft_lower(P, [[-2.5]])
    np.testing.assert_allclose(control.poles(cl), [-3.5])


def test_ill_posed_loop_is_refused():
    P = control.ss([[-1.0]], [[1.0, 0.0]], [[1.0], [0.0]], [[0.0, 0.0], [0.0, 1.0]])  # D22 = 1
    with pytest.raises(DimensionError, match="not well posed"):
        lft_lower(P, [[1.0]])
    with pytest.raises(DimensionError, match="not well posed"):
        lft_upper(np.array([[1.0, 1.0], [1.0, 0.0]]), [[1.0]])


def test_mismatched_sizes_are_refused():
    M = as_statespace(np.ones((2, 2)))
    with pytest.raises(DimensionError, match="Δ is 3×1"):
        lft_upper(M, np.zeros((3, 1)))
    with pytest.raises(DimensionError, match="Δ is 1×3"):
        lft_upper(np.ones((2, 2)), np.zeros((1, 3)))
    with pytest.raises(DimensionError, match="nu = 3"):
        star(M, M, 3, 1)
    with pytest.raises(DimensionError, match="K is 1×2"):
        lft_lower(M, np.ones((1, 2)), nu=1, ny=1)
    with pytest.raises(DimensionError, match="NaN"):
        lft_upper(np.ones((2, 2)), [[np.nan]])
    with pytest.raises(DimensionError, match="complex"):
        lft_upper(M, [[1j]])


def test_close_static_loop_checks_shapes():
    with pytest.raises(DimensionError, match="K1 has shape"):
        close_static_loop([[1.0]], np.zeros((2, 2)), [[1.0]], [[1.0]], [[0.0]])


def test_append_rejects_mixed_time_bases():
    with pytest.raises(DimensionError, match="time bases"):
        append(control.ss(-1, 1, 1, 0), control.ss(0.5, 1, 1, 0, 0.1))
    assert common_timebase([as_statespace(1.0), control.ss(0.5, 1, 1, 0, 0.1)]) == 0.1
    with pytest.raises(DimensionError, match="time bases"):
        common_timebase([control.ss(-1, 1, 1, 0), control.ss(0.5, 1, 1, 0, 0.1)])


@settings(max_examples=10, deadline=None)
@given(SEEDS)
def test_close_loop_matrix_is_close_static_loop_on_the_packed_matrix(seed):
    """The packed form runs the same formula: the same numbers, to the last bit, and an A that
    is not square (an LFT's Δ channels and states) passes through the same way."""
    rng = np.random.default_rng(seed)
    G = _random_ss(rng, 3, 2, 2)
    K1, K2 = 0.3 * rng.standard_normal((2, 2)), rng.standard_normal((2, 1))
    K3, K4 = rng.standard_normal((1, 2)), rng.standard_normal((1, 1))
    cl = close_static_loop(G, K1, K2, K3, K4)
    packed = close_loop_matrix(np.block([[G.A, G.B], [G.C, G.D]]), (3, 3), K1, K2, K3, K4)
    np.testing.assert_array_equal(packed, np.block([[cl.A, cl.B], [cl.C, cl.D]]))
    wide = np.hstack(
        [
            np.block([[G.A, G.B], [G.C, G.D]])[:, :3],
            rng.standard_normal((5, 1)),
            np.block([[G.B], [G.D]]),
        ]
    )
    closed = close_loop_matrix(wide, (3, 4), K1, K2, K3, K4)
    np.testing.assert_array_equal(closed[:3, :3], cl.A)
    np.testing.assert_array_equal(closed[3:, 4:], cl.D)


# -- well-posedness: scale invariant, still refusing singular loops -------------------------------
def _fr_balanced(sys, omega=OMEGA):
    """Frequency response on a diagonally balanced realization (the same system).

    High-gain loops have A entries of 1e11 next to O(1) ones; evaluating (jωI − A)⁻¹ on the raw
    realization then loses digits that the balanced one keeps.
    """
    import scipy.linalg

    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    if A.size:
        sc = scipy.linalg.matrix_balance(A, permute=False, separate=True)[1][0]
        A, B, C = A * sc[None, :] / sc[:, None], B / sc[:, None], C * sc[None, :]
    return C @ np.linalg.solve(1j * omega[:, None, None] * np.eye(len(A)) - A, B) + D


def _tracking_plant(G):
    """Inputs (r, u), outputs (z, y): z = G u, y = r − G u, so F_l(·, C) = feedback(G C, 1)."""
    G = control.ss(G)
    B = np.hstack([np.zeros((G.nstates, 1)), G.B])
    D = np.array([[0.0, G.D[0, 0]], [1.0, -G.D[0, 0]]])
    return control.ss(G.A, B, np.vstack([G.C, -G.C]), D)


def test_loop_singularity_is_invariant_under_channel_scaling():
    """ρ(|L⁻¹|E) is unchanged by L → S L T (E → S E T), while cond(L) changes by orders."""
    rng = np.random.default_rng(3)
    L = np.eye(3) - 0.4 * rng.standard_normal((3, 3))
    E = np.eye(3) + np.abs(np.eye(3) - L)
    S, T = np.diag([1e-6, 1.0, 1e5]), np.diag([1e4, 1e-3, 1.0])
    assert np.linalg.cond(S @ L @ T) > 1e6 * np.linalg.cond(L)
    assert loop_singularity(S @ L @ T, S @ E @ T) == pytest.approx(loop_singularity(L, E), rel=1e-9)


@pytest.mark.parametrize("gain", [1e5, 1e11, 1e14])
def test_large_gains_are_well_posed(gain):
    """A gain in series makes a unit-triangular loop matrix (det 1) however large the gain, and
    negative feedback through a feed-through makes 1 + 0.5·gain: both well posed (before, both
    were refused once cond(I − K·D) ≈ gain² passed 1e10). The reference is the closed form
    T = L/(1 + L), L = gain·G(jω); python-control's own feedback is not one (its T(0) is off by
    6e-6 at gain 1e11 with this feed-through)."""
    strictly_proper = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    with_feedthrough = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.5]])
    for G in (strictly_proper, with_feedthrough):
        cl = star(_tracking_plant(G), [[gain]], 1, 1)
        loop = gain * _fr(G)
        _close(_fr_balanced(cl), loop / (1 + loop), rtol=1e-9)
    chain = star(np.array([[0.0, 1.0], [1.0, 0.0]]), [[gain]], 1, 1)  # z = u = gain·y, y = w
    assert chain.D[0, 0] == gain


def test_high_gain_lead_controller_in_lft_lower_and_star():
    """F_l(P, C) for C(∞) = 1e6 equals python-control's feedback(G C, 1) to 1e-9 (the lead's
    DC gain is 1e4, so its realization cancels only 2 of 16 digits)."""
    s = control.tf("s")
    G = control.ss(control.tf([50.0], [1.0, 3.0, 0.0]))
    C = control.ss(1e4 * (s + 1) / (0.01 * s + 1))
    ref = control.feedback(G * C, 1)
    for cl in (lft_lower(_tracking_plant(G), C), star(_tracking_plant(G), C, 1, 1)):
        _close(_fr_balanced(cl), _fr_balanced(ref), rtol=1e-9)


def test_scara_cascade_controller_in_lft_lower():
    """MATLAB's feedback(G*C, 1) with C = 100((s+1)/(0.001 s+1))³ on the SCARA joint: C(∞) = 1e11
    against C(0) = 100, so any realization of C cancels 9 of 16 digits and two exact routes agree
    to ~1e-16·1e9 = 1e-7 (python-control's own feedback is 2e-7 from L/(1+L) evaluated on the same
    realization); hence 1e-6 here, and 1e-9 on the well-conditioned loops above."""
    from robustctl_plants.bosch_scara import uncertain_joint_model

    s = control.tf("s")
    G = uncertain_joint_model(1)[0, 0].nominal
    C = control.ss(100 * ((s + 1) / (0.001 * s + 1)) ** 3)
    omega = np.logspace(-2, 5, 60)
    loop = _fr_balanced(G, omega) * _fr_balanced(C, omega)
    for cl in (lft_lower(_tracking_plant(G), C), control.feedback(G * C, 1)):
        _close(_fr_balanced(cl, omega), loop / (1 + loop), rtol=1e-6)


def test_ill_posed_loops_are_still_refused():
    """Singular (P22 = K = 1), singular to rounding, and a rank-one-deficient 2 × 2 loop."""
    P = control.ss([[-1.0]], [[1.0, 0.0]], [[1.0], [0.0]], [[0.0, 0.0], [0.0, 1.0]])
    for k in (1.0, 1.0 + 4e-16, 1.0 - 2e-16):
        with pytest.raises(DimensionError, match="not well posed"):
            lft_lower(P, [[k]])
    Q = np.linalg.qr(np.random.default_rng(1).standard_normal((2, 2)))[0]
    D22 = Q @ np.diag([1.0, 0.3]) @ Q.T  # I − D22 is singular up to rounding
    P2 = as_statespace(np.block([[np.zeros((1, 1)), np.ones((1, 2))], [np.ones((2, 1)), D22]]))
    with pytest.raises(DimensionError, match="not well posed"):
        lft_lower(P2, np.eye(2))
    with pytest.raises(DimensionError, match="not well posed"):
        lft_upper(np.array([[1.0 + 1e-15, 1.0], [1.0, 0.0]]), [[1.0]])


@pytest.mark.parametrize(
    "eps, well_posed",
    [(1e-6, True), (1e-9, True), (1e-11, False)],
)
def test_threshold_of_ill_posedness(eps, well_posed):
    """Positive feedback 1 − k d with k d = 1 − eps: ρ = (1 + k d)/eps ≈ 2/eps against the
    threshold 1e10 (a relative change of 1e-10 of the loop gain would make it singular)."""
    P = control.ss([[-1.0]], [[1.0, 0.0]], [[1.0], [0.0]], [[0.0, 0.0], [0.0, 1.0]])
    if not well_posed:
        with pytest.raises(DimensionError, match="not well posed"):
            lft_lower(P, [[1.0 - eps]])
        return
    cl = lft_lower(P, [[1.0 - eps]])
    # u = k y, y = u + 0·x: the gain loop is u = k·u, so the input does not reach u and
    # F_l = P11 = 1/(s + 1) exactly
    _close(_fr(cl), _fr(control.ss(-1.0, 1.0, 1.0, 0.0)), rtol=1e-12)


# -- shapes at the boundary -----------------------------------------------------------------------
_P22 = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], np.zeros((2, 2)))  # 2 × 2, w/u and z/y


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: lft_lower(_P22, np.ones((2, 2))),
            r"K is 2×2 .* P is 2×2; expected K of at most 1×1",
        ),
        (
            lambda: lft_lower(_P22, control.tf([[[1]], [[1]]], [[[1, 1]], [[1, 1]]])),
            r"K is 2×1 .*expected K of at most 1×1",
        ),
        (lambda: lft_lower(_P22, np.ones(3)), r"K is 1×3 .*expected K of at most 1×1"),
        (lambda: lft_lower(_P22, [[1.0, 2.0], [3.0]]), "K must be a rectangular matrix"),
        (lambda: lft_lower(_P22, []), r"K is an empty matrix \(shape \(1, 0\)\)"),
        (lambda: lft_lower(_P22, [[1.0]], nu=1.5), "nu must be a non-negative integer, got 1.5"),
        (lambda: lft_lower(_P22, [[1.0]], nu=2, ny=1), r"K is 1×1 .*expected K of shape 2×1"),
        (lambda: lft_upper(_P22, np.ones((2, 2))), r"Δ is 2×2 .*expected Δ of at most 1×1"),
        (lambda: lft_upper(_P22, [[1.0, 2.0], [3.0]]), "Delta must be a rectangular matrix"),
        (
            lambda: lft_upper(np.ones((5, 3, 3)), np.ones((4, 1, 1))),
            r"stacks of M \(shape \(5, 3, 3\)\) and Delta \(shape \(4, 1, 1\)\)",
        ),
        (lambda: star(_P22, [[1.0]], 2, 1), r"nu = 2 .*expected nu ≤ 1"),
        (lambda: star(_P22, [[1.0]], 1, 2), r"ny = 2 .*expected ny ≤ 1"),
        (lambda: star([[1.0]], [[1.0]], 1, 1), "has 0 inputs and 0 outputs"),
        (lambda: star(_P22, [[1.0, 2.0], [3.0]], 1, 1), "Q must be a rectangular matrix"),
    ],
)
def test_wrong_shapes_raise_dimension_error(call, match):
    """Every wrong shape is a DimensionError naming the argument, the expected and found shape
    (before: control.ControlDimension or numpy's ValueError leaked for several of these)."""
    with pytest.raises(DimensionError, match=match):
        call()

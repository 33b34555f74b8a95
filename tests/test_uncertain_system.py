"""Uncertain systems: substitution, sampling, gridding and interconnection."""

from __future__ import annotations

import control
import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robustctl import UComplex, ULTIDyn, UncertainSystem, UReal, lft_lower
from robustctl.errors import DimensionError, UncertainSystemError, UncertaintyError
from robustctl.uncertain import append, hstack, umat, vstack

OMEGA = np.logspace(-2, 3, 200)
MASS = UReal("m", 3.0, range=(2.0, 5.0))  # asymmetric: bilinear normalisation
DAMP = UReal("c", 1.0, percent=20)
STIFF = UReal("k", 2.0, plusminus=0.5)


def _msd(m, c, k):
    """Mass-spring-damper m ẍ + c ẋ + k x = u, y = x, as uncertain (A, B, C, D)."""
    return umat([[0.0, 1.0], [-k / m, -c / m]]), umat([[0.0], [1 / m]]), np.array([[1.0, 0.0]]), 0.0


def _uncertain_msd():
    return UncertainSystem.from_matrices(*_msd(MASS, DAMP, STIFF))


def _direct_msd(m, c, k):
    return control.ss([[0.0, 1.0], [-k / m, -c / m]], [[0.0], [1 / m]], [[1.0, 0.0]], 0.0)


def _fr(sys, omega=OMEGA):
    return sys(1j * omega, squeeze=False)


def _assert_same(sys, ref, rtol=1e-9):
    a, b = _fr(sys), _fr(ref)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.max(np.abs(b)))


def _assert_same_poles(sys, ref):
    np.testing.assert_allclose(
        np.sort_complex(control.poles(sys)), np.sort_complex(control.poles(ref)), rtol=1e-9
    )


def test_channels_and_blocks():
    G = _uncertain_msd()
    assert sorted(G.names) == ["c", "k", "m"]
    nu, ny = G.blocks.delta_shape
    assert (G.M.ninputs, G.M.noutputs) == (nu + 1, ny + 1)
    assert G.shape == (1, 1) and G.nstates == 2
    _assert_same(G.nominal, _direct_msd(3.0, 1.0, 2.0))
    _assert_same(G.substitute({}), G.nominal)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_substitute_equals_the_directly_built_plant(deltas):
    G = _uncertain_msd()
    values = {e.name: e.denormalize(d) for e, d in zip((MASS, DAMP, STIFF), deltas, strict=True)}
    sys = G.substitute(values)
    ref = _direct_msd(values["m"], values["c"], values["k"])
    _assert_same(sys, ref)
    _assert_same_poles(sys, ref)
    _assert_same(G.substitute(dict(zip("mck", deltas, strict=True)), normalized=True), ref)


def test_corners_and_partial_substitution():
    G = _uncertain_msd()
    for m in MASS.range:
        for k in STIFF.range:
            _assert_same(G.substitute({"m": m, "k": k}), _direct_msd(m, 1.0, k))


def test_composition_with_ordinary_systems():
    G = _uncertain_msd()
    W = control.tf([1.0, 2.0], [1.0, 20.0])
    K = control.tf([5.0, 1.0], [0.1, 1.0])
    vals = {"m": 4.1, "c": 0.85, "k": 1.6}
    Gv = _direct_msd(4.1, 0.85, 1.6)
    _assert_same((W * G).substitute(vals), W * Gv)
    _assert_same((G * W).substitute(vals), Gv * W)
    _assert_same((G + W).substitute(vals), Gv + W)
    _assert_same((W - G).substitute(vals), W - Gv)
    _assert_same((-G).substitute(vals), -Gv)
    _assert_same((2.0 * G).substitute(vals), 2.0 * Gv)
    _assert_same((G * K).feedback().substitute(vals), control.feedback(Gv * K))
    _assert_same(G.feedback(K, sign=1).substitute(vals), control.feedback(Gv, K, sign=1))
    _assert_same(append(G, W).substitute(vals), control.append(Gv, control.ss(W)))
    _assert_same(hstack(G, W).substitute(vals), _hstack(Gv, W))
    _assert_same(vstack(G, W).substitute(vals), _vstack(Gv, W))


def _gain(D):
    D = np.asarray(D, dtype=float)
    return control.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D)


def _hstack(a, b):
    """[a, b] built with python-control's own series and parallel."""
    return control.ss(a) * _gain([[1.0, 0.0]]) + control.ss(b) * _gain([[0.0, 1.0]])


def _vstack(a, b):
    return _gain([[1.0], [0.0]]) * control.ss(a) + _gain([[0.0], [1.0]]) * control.ss(b)


def test_lower_lft_keeps_the_uncertainty():
    """A generalized plant P = [[G, G], [-G, -G]] closed by K: F_l(P, K) at δ = F_l(P at δ, K)."""
    G = _uncertain_msd()
    P = vstack(hstack(G, G), hstack(-G, -G))
    K = control.tf([3.0, 1.0], [0.2, 1.0])
    vals = {"m": 2.3, "c": 1.15}
    cl = P.lower_lft(K)
    assert set(cl.names) == {"m", "c", "k"}
    _assert_same(cl.substitute(vals), lft_lower(P.substitute(vals), control.ss(K)))


def test_shared_parameter_stays_one_block():
    G1 = UncertainSystem.from_matrices(-1 / MASS, 1.0, 1.0, 0.0)
    G2 = UncertainSystem.from_matrices(-2.0, MASS, 1.0, 0.0)
    S = G1 * G2
    assert S.names == ("m",) and S.blocks[0].rows == 2
    direct = control.ss(-1 / 4.2, 1, 1, 0) * control.ss(-2.0, 4.2, 1, 0)
    _assert_same(S.substitute({"m": 4.2}), direct)


def test_sample_and_grid():
    G = _uncertain_msd()
    values = G.sample_values(20, rng=np.random.default_rng(7))
    for v in values:
        for e in (MASS, DAMP, STIFF):
            assert e.range[0] <= v[e.name] <= e.range[1]
    assert G.sample_values(3, rng=1) == G.sample_values(3, rng=1)
    systems = G.sample(2, rng=np.random.default_rng(7))
    _assert_same(systems[0], _direct_msd(values[0]["m"], values[0]["c"], values[0]["k"]))
    grid = G.grid({"m": 3, "k": 2})
    assert len(grid) == 6
    assert {(v["m"], v["k"]) for v, _ in grid} == {
        (m, k) for m in (2.0, 3.0, 5.0) for k in (1.5, 2.5)
    }
    for v, sys in grid:
        assert v["c"] == 1.0
        _assert_same(sys, _direct_msd(v["m"], v["c"], v["k"]))
    assert len(G.grid(2)) == 8


def test_dynamic_and_complex_blocks():
    G = control.tf([1.0], [1.0, 1.0])
    W = control.tf([0.5, 0.1], [0.01, 1.0])
    dyn = ULTIDyn("unmod", shape=(1, 1), bound=1.0)
    Gp = G * (1 + W * dyn)  # multiplicative uncertainty
    assert [b.spec() for b in Gp.blocks] == [("full", 1, 1)]
    Delta = control.tf([0.7], [0.2, 1.0])
    _assert_same(Gp.substitute({"unmod": Delta}), G * (1 + W * Delta))
    fr = Gp.freqresp(OMEGA, {"unmod": np.array([[0.3 - 0.4j]])})
    np.testing.assert_allclose(fr, _fr(G) * (1 + _fr(W) * (0.3 - 0.4j)), rtol=1e-9)
    c = UComplex("c", 2.0, 0.5)
    Gc = c * G
    np.testing.assert_allclose(
        Gc.freqresp(OMEGA, {"c": 2.0 + 0.5j}), (2.0 + 0.5j) * _fr(G), rtol=1e-12
    )
    np.testing.assert_allclose(Gc.freqresp(OMEGA), _fr(Gc.nominal), rtol=1e-12)
    with pytest.raises(UncertaintyError, match="complex"):
        Gc.substitute({"c": 2.0 + 0.5j})


def test_constructor_from_blocks_and_names():
    M = _gain([[0.0, 1.0], [2.0, 3.0]])  # F_u = 3 + 2 δ
    U = UncertainSystem(M, [("real", 1)], ["d"])
    assert control.dcgain(U.substitute({"d": 0.5})) == pytest.approx(4.0)
    V = UncertainSystem(M, [("real", 1)], ["p"], elements={"p": UReal("p", 3.0, range=(1.0, 5.0))})
    assert control.dcgain(V.substitute({"p": 4.0})) == pytest.approx(4.0)  # δ = 0.5


def test_bad_input_is_refused():
    G = _uncertain_msd()
    with pytest.raises(UncertaintyError, match="no uncertain element"):
        G.substitute({"mass": 3.0})
    with pytest.raises(UncertaintyError, match="finite"):
        G.substitute({"m": np.nan})
    with pytest.raises(DimensionError, match="blocks need"):
        UncertainSystem(_gain(np.ones((1, 1))), [("real", 2)])
    with pytest.raises(UncertaintyError, match="unique"):
        UncertainSystem(_gain(np.ones((3, 3))), [("real", 1), ("real", 1)], ["a", "a"])
    with pytest.raises(DimensionError, match="not well posed"):
        (MASS * _gain(np.ones((1, 1)))).feedback(1.0 / MASS, sign=1)
    with pytest.raises(DimensionError, match="series"):
        G * _gain(np.ones((2, 1)))
    with pytest.raises(UncertaintyError, match="points_per_parameter"):
        G.grid(0)
    with pytest.raises(UncertaintyError, match="rng"):
        G.sample(2, rng="seed")


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 3), st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_simplify_is_exact_and_removes_duplicates(k, deltas):
    G = _uncertain_msd()
    W = control.tf([1.0, 2.0], [1.0, 20.0])
    duplicated = [vstack(G, G), hstack(G, -G) * vstack(W, 1.0), G + G, append(G * W, G)][k]
    small = duplicated.simplify()
    assert small.nstates <= duplicated.nstates
    assert small.blocks.delta_shape[0] <= duplicated.blocks.delta_shape[0]
    values = dict(zip("mck", deltas, strict=True))
    # orthonormal changes of basis cost a few ulps on this well-conditioned 2-state model
    _assert_same(
        small.substitute(values, normalized=True), duplicated.substitute(values, normalized=True)
    )


def test_simplify_of_two_copies_of_the_plant():
    G = _uncertain_msd()
    both = vstack(G, G).simplify()
    assert both.nstates == 2 and [b.rows for b in both.blocks] == [b.rows for b in G.blocks]
    assert (G + G).simplify().nstates == 2
    assert G.simplify().nstates == 2


def test_scalars_broadcast_like_python_control():
    G = _uncertain_msd()
    V = vstack(G, G)
    vals = {"m": 2.5, "c": 1.1, "k": 2.4}
    Gv = _direct_msd(2.5, 1.1, 2.4)
    Vv = _vstack(Gv, Gv)
    _assert_same((2.0 * V).substitute(vals), 2.0 * Vv)
    _assert_same((-V).substitute(vals), -Vv)
    _assert_same((V + 1.0).substitute(vals), Vv + _gain([[1.0], [1.0]]))
    _assert_same((MASS * V).substitute(vals), 2.5 * Vv)
    _assert_same((V * MASS).substitute(vals), Vv * 2.5)
    zero = (V - V).simplify()
    assert isinstance(zero, control.StateSpace) and np.allclose(zero.D, 0.0)


# -- high-gain interconnections (well-posedness is scale invariant) -----------------------------
def _fr_balanced(sys, omega=OMEGA):
    """Frequency response on a diagonally balanced realization of ``sys`` (the same system):
    a high-gain loop has A entries of 1e11 next to O(1) ones, which the raw evaluation of
    (jωI − A)⁻¹ does not survive (python-control's is off by 2e-3 at 1e5 rad/s on the SCARA
    loop below)."""
    import scipy.linalg

    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    if A.size:
        sc = scipy.linalg.matrix_balance(A, permute=False, separate=True)[1][0]
        A, B, C = A * sc[None, :] / sc[:, None], B / sc[:, None], C * sc[None, :]
    return C @ np.linalg.solve(1j * omega[:, None, None] * np.eye(len(A)) - A, B) + D


def _assert_close_fr(sys, ref, rtol, omega=OMEGA):
    a, b = _fr_balanced(sys, omega), _fr_balanced(ref, omega)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.max(np.abs(b)))


def test_large_static_gain_in_series_and_feedback():
    """P·1e5 and P.feedback(1e5) were refused as "not well posed" (cond(I − K·D) = 1e10 for a
    unit-triangular loop); they equal python-control's series and feedback (same arithmetic
    on the nominal and on a sample: 1e-9)."""
    G = _uncertain_msd()
    gain = control.ss([], [], [], [[1e5]])
    for vals in ({}, {"m": 4.1, "c": 0.85, "k": 1.6}):
        Gv = G.substitute(vals)
        _assert_close_fr((G * gain).substitute(vals), Gv * gain, rtol=1e-9)
        _assert_close_fr((gain * G).substitute(vals), gain * Gv, rtol=1e-9)
        _assert_close_fr(G.feedback(gain).substitute(vals), control.feedback(Gv, gain), 1e-9)
        _assert_close_fr(G.feedback(1e5).substitute(vals), control.feedback(Gv, gain), 1e-9)


def test_high_gain_lead_loop_on_an_ureal_system():
    """(G·C).feedback(1) with C(∞) = 1e6 (its DC gain 1e4, so C's realization cancels 2 of 16
    digits): equal to python-control's feedback(G_v·C, 1) at the nominal and a sample, 1e-9."""
    s = control.tf("s")
    k = UReal("k", 50.0, percent=20)
    G = k * control.tf([1.0], [1.0, 3.0, 0.0])
    C = control.ss(1e4 * (s + 1) / (0.01 * s + 1))
    T = (G * C).feedback(1)
    for vals in ({}, {"k": 58.0}):
        _assert_close_fr(T.substitute(vals), control.feedback(G.substitute(vals) * C, 1), 1e-9)


def test_scara_cascade_loop_as_in_matlab():
    """(P * C).feedback(1), C = 100((s+1)/(0.001 s+1))³, on the SCARA joint model: the loop
    MATLAB closes. C(∞) = 1e11 against C(0) = 100, so every realization of C cancels 9 of 16
    digits and two exact routes agree to ~1e-16·1e9 = 1e-7 (python-control's own feedback is
    2e-7 from L/(1+L) on the same realization): checked against python-control's feedback at
    the nominal and at samples, 1e-6; the 1e-9 checks are the well-conditioned loops above."""
    from robustctl_plants.bosch_scara import uncertain_joint_model

    s = control.tf("s")
    P = uncertain_joint_model(1)[0, 0]
    C = control.ss(100 * ((s + 1) / (0.001 * s + 1)) ** 3)
    T = (P * C).feedback(1)
    assert T.names == P.names and T.nstates == P.nstates + C.nstates
    omega = np.logspace(-2, 5, 60)
    for vals in [{}, *P.sample_values(2, rng=3)]:
        ref = control.feedback(P.substitute(vals) * C, 1)
        _assert_close_fr(T.substitute(vals), ref, rtol=1e-6, omega=omega)


def test_ill_posed_uncertain_loops_are_still_refused():
    """Positive feedback of k·g through 1/k, g = 1 (exactly, and to rounding): 1 − g = 0."""
    k = UReal("k", 2.0, percent=20)
    G = k * control.tf([1.0], [1.0, 1.0])
    for gain in (1.0, 1.0 + 4e-16):
        with pytest.raises(DimensionError, match="feedback is not well posed"):
            (G + k * _gain([[gain]])).feedback(1 / k, sign=1)


# -- shapes at the boundary of lower_lft / feedback ------------------------------------------
@pytest.mark.parametrize(
    "K, match",
    [
        (np.ones((2, 2)), r"K is 2×2 \(outputs × inputs\) but the system is 2×2; expected K of at"),
        (control.tf([[[1]], [[1]]], [[[1, 1]], [[1, 1]]]), r"K is 2×1 .*at most 1×1"),
        ([[1.0, 2.0], [3.0]], "K must be a rectangular matrix"),
        ([], r"K is an empty matrix"),
        ("gain", "K must be a StateSpace, TransferFunction or numeric matrix"),
    ],
)
def test_lower_lft_with_a_wrong_shaped_k(K, match):
    G = _uncertain_msd()
    P = vstack(hstack(G, G), hstack(-G, -G))
    with pytest.raises(DimensionError, match=match):
        P.lower_lft(K)


def test_feedback_with_a_wrong_shaped_path():
    G = _uncertain_msd()
    with pytest.raises(DimensionError, match=r"needs a 1×1 feedback path; got 2×2"):
        G.feedback(np.ones((2, 2)))
    with pytest.raises(DimensionError, match="other must be a rectangular matrix"):
        G.feedback([[1.0, 2.0], [3.0]])
    with pytest.raises(DimensionError, match="right operand is an empty matrix"):
        G * []


@pytest.mark.parametrize("plot", [control.bode_plot, control.frequency_response,
                                  control.nyquist_plot, control.singular_values_plot])
def test_python_control_functions_refuse_the_family_with_the_remedy(plot):
    G = _uncertain_msd()
    with pytest.raises(UncertainSystemError, match=r"T\.nominal.*T\.sample\(20\)") as err:
        plot(G)
    assert isinstance(err.value, AttributeError | UncertaintyError)


def test_the_remedy_draws_the_nominal_and_samples_and_hasattr_stays_false():
    G = _uncertain_msd()
    assert not hasattr(G, "frdata") and getattr(G, "poles", None) is None
    with pytest.raises(AttributeError) as err:  # a typo is a plain AttributeError
        _ = G.nominall
    assert not isinstance(err.value, UncertaintyError)
    values = G.sample_values(3, rng=0)
    members = [G.nominal, *(G.substitute(v) for v in values)]
    resp = control.frequency_response(members, OMEGA[::20])
    for r, v in zip(resp[1:], values, strict=True):  # the members are the family's, at v
        np.testing.assert_allclose(r.frdata, G.freqresp(OMEGA[::20], v), rtol=1e-12)
        direct = _direct_msd(v["m"], v["c"], v["k"])
        np.testing.assert_allclose(r.frdata, _fr(direct, OMEGA[::20]), rtol=1e-10)
    out = control.bode_plot(members, OMEGA[::20])
    assert len(out.lines[0, 0]) == 4  # nominal and three samples on the magnitude axes
    plt.close("all")

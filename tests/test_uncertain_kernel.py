"""The one LFT kernel: a static uncertain matrix is the ``nstates = 0`` case of a system.

UMatrix and UncertainSystem are read off the same array, so the same interconnection of static
quantities gives the same numbers, to the last bit, whichever wrapper it goes through.
"""

from __future__ import annotations

import control
import numpy as np

from robustctl import ULTIDyn, UncertainSystem, UReal
from robustctl.uncertain import hstack, umat, vstack

K = UReal("k", 1.0, range=(0.5, 2.0))
J = UReal("j", 3.0, percent=10)


def test_a_static_system_and_a_umatrix_are_the_same_lft():
    """``umat`` (hstack of each row, then vstack) and the system functions run the same kernel
    interconnections: bit-identical matrices and blocks (k appears in three entries, reduced)."""
    X = umat([[K, 2.0 * K], [1.0 / J, K * J]])
    S = vstack(hstack(K, 2.0 * K), hstack(1.0 / J, K * J))
    assert isinstance(S, UncertainSystem) and S.nstates == 0
    assert S.blocks == X.blocks
    np.testing.assert_array_equal(S.M.D, X.M)


def test_the_states_are_one_more_block_of_the_same_array():
    """from_system_matrix reads H's array as a system: A, B, C, D are slices of H.M (exact)."""
    H = umat([[-K, 1.0, 0.0], [0.0, -J, 1.0], [1.0, 0.0, 0.0]])
    G = UncertainSystem.from_system_matrix(H, 2)
    ny, nu = H.blocks.m_shape  # Σ cols (y_Δ) × Σ rows (u_Δ)
    M = H.M
    np.testing.assert_array_equal(G.M.A, M[ny : ny + 2, nu : nu + 2])
    np.testing.assert_array_equal(G.M.B, np.hstack([M[ny : ny + 2, :nu], M[ny : ny + 2, nu + 2 :]]))
    np.testing.assert_array_equal(G.M.C, np.vstack([M[:ny, nu : nu + 2], M[ny + 2 :, nu : nu + 2]]))
    assert G.names == H.names


def test_states_follow_the_blocks_and_merge_in_operand_order():
    """In a series a·b the states are (x_a, x_b), after all Δ channels; both operands' blocks
    are merged by name (k from both: one block, repeated, as the system keeps its copies)."""
    Ga = K * control.tf([1.0], [1.0, 1.0])
    Gb = K * control.tf([1.0], [1.0, 5.0])
    S = Ga * Gb
    assert S.nstates == 2 and [b.rows for b in S.blocks] == [2]
    np.testing.assert_allclose(np.sort(np.diag(S.M.A)), [-5.0, -1.0])
    assert S.M.A[0, 0] == Ga.M.A[0, 0] and S.M.A[1, 1] == Gb.M.A[0, 0]


def test_a_full_block_passes_through_every_interconnection():
    d = ULTIDyn("d", shape=(1, 2), bound=0.5)
    G = control.tf([1.0], [1.0, 2.0])
    X = (G * d) * np.array([[1.0], [1.0]])  # the same input on both columns of Δ
    assert [b.spec() for b in X.blocks] == [("full", 1, 2)]
    value = np.array([[0.2, -0.1]])
    fr = X.freqresp([0.0, 1.0], {"d": value})
    expected = value @ np.ones((2, 1)) * np.array([0.5, 1 / (1j + 2.0)])
    np.testing.assert_allclose(fr[0, 0], expected[0], rtol=1e-12)

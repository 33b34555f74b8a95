"""Newton polish of the fast μ upper bound (robustctl.mu.upper_newton).

Independent checks: the analytic gradient and Hessian of the soft maximum against central finite
differences of the soft maximum itself (robustctl.mu.upper's own objective); the polished bound
never above the unpolished one; its scalings certify it through an eigenvalue computation of the
unscaled LMI ``Mᴴ D M + j(G M − Mᴴ Gᴴ) − β² D_r ≼ 0``.
"""

from __future__ import annotations

import numpy as np
import pytest

from robustctl.mu._smooth import _objective
from robustctl.mu.bounds import scalings
from robustctl.mu.layout import layout_of
from robustctl.mu.upper import polish_upper, upper_bound
from robustctl.mu.upper_newton import _to_theta, second_order
from robustctl.uncertain import BlockStructure

STRUCTURES = [
    [("real", 1), ("real", 1), ("real", 1)],
    [("real", 1), ("full", 2, 2), ("complex", 1), ("real", 1)],
    [("full", 1, 2), ("full", 2, 1)],
]


def _stack(bs, n, seed):
    rng = np.random.default_rng(seed)
    shape = (n, *bs.m_shape)
    return rng.normal(size=shape) + 1j * rng.normal(size=shape)


@pytest.mark.parametrize("spec", STRUCTURES)
def test_gradient_and_hessian_match_finite_differences(spec):
    bs = BlockStructure(spec)
    layout = layout_of(bs)
    M = _stack(bs, 2, 0)
    rng = np.random.default_rng(1)
    y = 0.3 * rng.normal(size=(2, layout.n_params))
    temp, scale, ones = np.full(2, 0.3), np.full(2, 2.0), np.ones(2)

    def f(yy):
        return _objective(layout, M, _to_theta(layout, yy), ones, temp, scale)[0]

    _, g, h = second_order(layout, M, _to_theta(layout, y), temp, scale)
    eps = 1e-4
    eye = np.eye(layout.n_params) * eps
    g_fd = np.stack([(f(y + e) - f(y - e)) / (2 * eps) for e in eye], axis=1)
    h_fd = np.stack(
        [
            np.stack(
                [(f(y + a + b) - f(y + a - b) - f(y - a + b) + f(y - a - b)) / (4 * eps**2)
                 for b in eye],
                axis=1,
            )
            for a in eye
        ],
        axis=1,
    )
    # central differences: error O(eps²·f''') ≈ 1e-7 of the entries here, far below 1e-4
    np.testing.assert_allclose(g, g_fd, atol=1e-6 * np.abs(g).max())
    np.testing.assert_allclose(h, h_fd, atol=1e-4 * np.abs(h).max())


def _lmi_top(bs, M, sol, n):
    """Relative λ_max of the LMI at β = sol.upper[n] from the returned D_c, D_r and G.

    The LMI is congruence-scaled by D_r^{-1/2} (which keeps its inertia) so that ill-conditioned
    scalings do not drown it in rounding.
    """
    layout = layout_of(bs)
    d_c, d_r, g, _, _ = scalings(layout, sol, n)
    w, v = np.linalg.eigh(d_r)
    s = (v / np.sqrt(w)) @ v.conj().T
    m = M[n]
    h = s @ (m.conj().T @ d_c @ m + 1j * (g @ m - m.conj().T @ g.conj().T)) @ s
    h = 0.5 * (h + h.conj().T)
    top = np.max(np.linalg.eigvalsh(h - sol.upper[n] ** 2 * np.eye(h.shape[0])))
    return top / np.linalg.norm(h, 2)


@pytest.mark.parametrize("spec", STRUCTURES[:2])
def test_polish_never_raises_the_bound_and_is_certified(spec):
    bs = BlockStructure(spec)
    layout = layout_of(bs)
    M = _stack(bs, 24, 5)
    raw = upper_bound(layout, M, polish=False)
    pol = polish_upper(layout, M, raw)
    assert np.all(pol.upper <= raw.upper)
    assert np.all(upper_bound(layout, M).upper <= raw.upper)
    for n in range(M.shape[0]):
        # the returned scalings satisfy the LMI at the returned β (up to rounding, ~n·eps)
        assert _lmi_top(bs, M, pol, n) <= 1e-13


def test_polish_is_the_identity_for_repeated_scalars():
    # repeated scalar blocks have full D factors: no Newton route there, BFGS alone
    bs = BlockStructure([("real", 1), ("repeated", 2), ("full", 1, 1)])
    layout = layout_of(bs)
    M = _stack(bs, 4, 2)
    raw = upper_bound(layout, M, polish=False)
    assert polish_upper(layout, M, raw) is raw
    np.testing.assert_array_equal(upper_bound(layout, M).upper, raw.upper)

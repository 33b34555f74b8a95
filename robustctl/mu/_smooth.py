"""The smoothed objective of the fast μ upper bound (shared by :mod:`.upper` and
:mod:`.upper_newton`): the scaled matrix ``M̃ = L_c^H M L_r^{-H}``, the Hermitian
``H = M̃^H M̃ + j(G̃ M̃ − M̃^H G̃)``, the soft maximum of its eigenvalues with its gradient, and
the step tiers of the batched line searches.
"""

from __future__ import annotations

import numpy as np

from .layout import Layout


def _g_linear(layout: Layout, theta):
    # G̃ entries are sinh(θ): optimal G can lie at infinity (a decoupled real block), and the bound
    # then improves like 1/|G|; in the sinh coordinates BFGS reaches that regime in a few steps.
    if not layout.has_g:
        return theta, None
    cols = layout.g_columns
    lin = theta.copy()
    lin[:, cols] = np.sinh(theta[:, cols])
    return lin, np.cosh(theta[:, cols])


def _scaled(layout: Layout, M, theta, g_scale):
    theta, _ = _g_linear(layout, theta)
    lc, lr = layout.unpack_l(theta)
    if layout.low_r is None:
        lr_inv_h = np.conj(1.0 / np.diagonal(lr, axis1=-2, axis2=-1))[:, None, :] * np.eye(
            layout.nr
        )
    else:
        lr_inv_h = np.conj(np.swapaxes(np.linalg.inv(lr), -1, -2))
    mt = np.conj(np.swapaxes(lc, -1, -2)) @ M @ lr_inv_h
    gt = layout.unpack_g(theta) * g_scale[:, None, None] if layout.has_g else None
    return lc, lr, lr_inv_h, mt, gt


def _hermitian(mt, gt):
    h = np.conj(np.swapaxes(mt, -1, -2)) @ mt
    if gt is not None:
        gm = gt @ mt
        h = h + 1j * (gm - np.conj(np.swapaxes(gm, -1, -2)))
    return 0.5 * (h + np.conj(np.swapaxes(h, -1, -2)))


def _softmax(mt, gt, temp, scale):
    """f = soft max of eig(H)/scale, W = ∂f/∂H, λ_max(H) and its eigenvector."""
    lam, vec = np.linalg.eigh(_hermitian(mt, gt))
    lam_s = lam / scale[:, None]
    top = lam_s[:, -1]
    w = np.exp((lam_s - top[:, None]) / temp[:, None])
    tot = np.sum(w, axis=1)
    f = top + temp * np.log(tot)
    pi = w / tot[:, None]
    wmat = (vec * pi[:, None, :]) @ np.conj(np.swapaxes(vec, -1, -2)) / scale[:, None, None]
    return f, wmat, lam[:, -1], vec[:, :, -1]


def _objective(layout, M, theta, g_scale, temp, scale):
    """Soft-max of eig(H)/scale, its gradient, λ_max(H) and the top eigenvector."""
    lin, dsinh = _g_linear(layout, theta)
    if layout.low_c is None:
        return _objective_diagonal(layout, M, theta, lin, dsinh, g_scale, temp, scale)
    lc, _, lr_inv_h, mt, gt = _scaled(layout, M, theta, g_scale)
    f, wmat, lam, top = _softmax(mt, gt, temp, scale)
    k = mt if gt is None else mt - 1j * np.conj(np.swapaxes(gt, -1, -2))
    q = 2.0 * k @ wmat
    qh = np.conj(np.swapaxes(q, -1, -2))
    lc_inv_h = np.conj(np.swapaxes(np.linalg.inv(lc), -1, -2))
    grad_lc = lc_inv_h @ mt @ qh
    grad_lr = -lr_inv_h @ qh @ mt
    grad_g = None
    if gt is not None:
        grad_g = -2j * wmat @ np.conj(np.swapaxes(mt, -1, -2)) * g_scale[:, None, None]
    grad = layout.pull_back(lin, grad_lc, grad_lr, grad_g)
    if dsinh is not None:
        grad[:, layout.g_columns] *= dsinh
    return f, grad, lam, top


def _value(layout, M, theta, g_scale, temp, scale):
    """The soft maximum alone, from the eigenvalues only (line-search trials need no gradient)."""
    if layout.low_c is None:
        mt, gt = _scaled_diagonal(layout, M, _g_linear(layout, theta)[0], g_scale)
    else:
        _, _, _, mt, gt = _scaled(layout, M, theta, g_scale)
    lam = np.linalg.eigvalsh(_hermitian(mt, gt)) / scale[:, None]
    top = lam[:, -1]
    return top + temp * np.log(np.sum(np.exp((lam - top[:, None]) / temp[:, None]), axis=1))


def _scaled_diagonal(layout, M, lin, g_scale):
    """M̃ and G̃ for diagonal L (no repeated scalar block), from the linear parameters."""
    ec = np.exp(lin @ layout.log_c.T)
    er = np.exp(lin @ layout.log_r.T)
    mt = ec[:, :, None] * M / er[:, None, :]
    gt = layout.unpack_g(lin) * g_scale[:, None, None] if layout.has_g else None
    return mt, gt


def _objective_diagonal(layout, M, theta, lin, dsinh, g_scale, temp, scale):
    """The same for diagonal L (no repeated scalar block): scalings act elementwise."""
    mt, gt = _scaled_diagonal(layout, M, lin, g_scale)
    f, wmat, lam, top = _softmax(mt, gt, temp, scale)
    k = mt if gt is None else mt - 1j * np.conj(np.swapaxes(gt, -1, -2))
    q = 2.0 * k @ wmat
    prod = np.real(mt * np.conj(q))  # d f/d log L_c,i = Σ_j Re(M̃_ij conj Q_ij); L_r: minus Σ_i
    grad = prod.sum(axis=2) @ layout.log_c - prod.sum(axis=1) @ layout.log_r
    if gt is not None:
        grad_g = -2j * wmat @ np.conj(np.swapaxes(mt, -1, -2)) * g_scale[:, None, None]
        grad += np.real(grad_g.reshape(grad_g.shape[0], -1) @ layout.g.conj())
        grad[:, layout.g_columns] *= dsinh
    return f, grad, lam, top


# Trial steps of the backtracking line search, tried as whole batches (one objective call per tier):
# calls, not matrices, dominate the cost for small matrices.
_STEP_TIERS = (
    np.ones(1),
    0.5 ** np.arange(1, 5),
    0.5 ** np.arange(5, 21, 2),
    0.5 ** np.arange(22, 41, 3),
)

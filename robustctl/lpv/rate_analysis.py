"""Rate-bounded H∞ performance of a polytopic system with a parameter-dependent Lyapunov X(p).

``X(p) = Σ f_k(p) X_k > 0`` and, for every p in the box and every corner ṗ of the rate box,

    [A(p)ᵀX + XA(p) + Ẋ   XB(p)   C(p)ᵀ]
    [B(p)ᵀX               -γI     D(p)ᵀ]  ≤ 0,      Ẋ = Σ (∇f_k(p) · ṗ) X_k,
    [C(p)                 D(p)    -γI  ]

bound the L2 gain along every trajectory with ``|ṗ_i| ≤ ν_i`` (Wu 1995, Thm 3.3.1). As in
:mod:`.rate_bounded` the conditions are imposed on a grid containing the box corners and
checked on a denser one; failing points are added (cutting planes). A
:class:`~robustctl.lpv.GriddedSystem` has them imposed at its grid points and checked on its
grid refined by the cell midpoints (the interpolated model there).
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ._lmi import brl_residual, solve, sym
from ._pdl import check_grid, model_grid, rate_vertices

__all__ = ["rate_bounded_hinf"]

_VERIFY_RTOL = 1e-6
_ROUNDS = 3


def _at(psys, mats, p):
    alpha = psys.coordinates(p)
    return [np.tensordot(alpha, np.stack([m[k] for m in mats]), axes=1) for k in range(4)]


def _solve(cp, name, psys, mats, form, pdots, pts):
    n, m, q = mats[0][0].shape[0], mats[0][1].shape[1], mats[0][2].shape[0]
    Xk = [cp.Variable((n, n), symmetric=True) for _ in range(form.nbasis)]
    g = cp.Variable()
    cons = []
    for p in pts:
        A, B, C, D = _at(psys, mats, p)
        X = sum(f * Y for f, Y in zip(form.values(p), Xk, strict=True) if f != 0.0)
        cons.append(X >> 0)
        for r in form.rates(p, pdots):
            dX = sum(c * Y for c, Y in zip(r, Xk, strict=True) if c != 0.0) if np.any(r) else 0
            M = cp.bmat([[A.T @ X + X @ A + dX, X @ B, C.T],
                         [B.T @ X, -g * np.eye(m), D.T],
                         [C, D, -g * np.eye(q)]])
            cons.append(sym(M) << 0)
    solve(cp.Problem(cp.Minimize(g), cons), name, "rate-bounded H-infinity performance")
    return np.stack([np.asarray(Y.value) for Y in Xk]), float(g.value)


def _worst(psys, mats, form, pdots, Xk, g, pts):
    worst, where = -np.inf, pts[0]
    for p in pts:
        A, B, C, D = _at(psys, mats, p)
        X = np.tensordot(form.values(p), Xk, axes=1)
        for r in form.rates(p, pdots):
            res = brl_residual(A, B, C, D, X, g, np.tensordot(r, Xk, axes=1))
            if res > worst:
                worst, where = res, p
    return worst, where


def rate_bounded_hinf(cp, name, psys, mats, form, nu, grid) -> tuple[float, np.ndarray]:
    """γ and the coefficients ``X_k`` (in the coordinates of ``mats``), checked on a grid."""
    pdots = rate_vertices(nu)
    pts = model_grid(psys, form, grid)
    check = check_grid(psys, form)
    for _ in range(_ROUNDS + 1):
        Xk, g = _solve(cp, name, psys, mats, form, pdots, pts)
        worst, where = _worst(psys, mats, form, pdots, Xk, g, check)
        if worst <= _VERIFY_RTOL:
            return g, Xk
        lo, hi = g, 2 * g
        if _worst(psys, mats, form, pdots, Xk, hi, check)[0] <= _VERIFY_RTOL and \
                worst < 1e-3:  # a solver-accuracy miss: raise γ by bisection
            for _ in range(40):
                mid = (lo + hi) / 2
                ok = _worst(psys, mats, form, pdots, Xk, mid, check)[0] <= _VERIFY_RTOL
                lo, hi = (lo, mid) if ok else (mid, hi)
            return hi, Xk
        pts = np.vstack([pts, where[None, :]])
    raise SolverError(
        f"{name}: the rate-bounded Lyapunov function fails the check on the {len(check)}-point "
        f"grid (worst residual {worst:.3g} at p = {where.tolist()}) after {_ROUNDS} cutting "
        "planes; give a finer grid"
    )

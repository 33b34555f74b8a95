"""Parameter-dependent Lyapunov forms: basis functions, design grid and rate vertices.

A form is ``X(p) = Σ_k f_k(p) X_k`` with ``Ẋ = Σ_k (∇f_k(p) · ṗ) X_k``:

- ``"quadratic"``: ``f = (1,)`` (one X for every rate, the Apkarian–Gahinet case);
- ``"affine"``: ``f = (1, θ_1, ..., θ_k)`` in the box-normalised parameter
  ``θ = (p − c) / h ∈ [−1, 1]^k`` (Wu 1995; Apkarian & Adams 1998), exact gradients;
- ``"basis"``: user functions ``f_k(p)`` (Wu 1995), gradients by central differences.

The LMIs are affine in ṗ, so the ``2^k`` corners of the rate box ``|ṗ_i| ≤ ν_i`` are exact;
in p they are imposed on a grid (:func:`design_grid`). For a
:class:`~robustctl.lpv.GriddedSystem` the model is known only at its grid points, so
:func:`model_grid` imposes them there (or on a chosen subset) and :func:`check_grid` checks them
on the grid refined by its cell midpoints, where the scheduled controller meets the
interpolated model.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError, InvalidOptionError, UncertaintyError
from .gridded import GriddedSystem
from .polytope import PolytopicSystem

__all__ = ["LyapunovForm", "check_grid", "design_grid", "lyapunov_form", "model_grid",
           "rate_vertices"]

FORMS = ("quadratic", "affine", "basis")
# Central-difference step of the basis gradients, relative to the box width.
_FD_STEP = 1e-6
# Points per axis of the default design grid, and of the denser a-posteriori check grid.
DEFAULT_GRID = 3
CHECK_GRID = 7


@dataclass(frozen=True)
class LyapunovForm:
    """``X(p) = Σ_k f_k(p) X_k``: the basis values and gradients at a point."""

    kind: str
    funcs: Callable[[np.ndarray], np.ndarray]
    lower: np.ndarray
    upper: np.ndarray
    nbasis: int

    def values(self, p: np.ndarray) -> np.ndarray:
        """``(f_1(p), ..., f_K(p))``."""
        return np.asarray(self.funcs(np.asarray(p, dtype=float)), dtype=float).reshape(-1)

    def gradient(self, p: np.ndarray) -> np.ndarray:
        """``(K, k)`` matrix of ``∂f_k/∂p_j``."""
        p = np.asarray(p, dtype=float)
        if self.kind == "quadratic":
            return np.zeros((1, p.size))
        if self.kind == "affine":
            h = (self.upper - self.lower) / 2
            return np.vstack([np.zeros((1, p.size)), np.diag(1 / h)])
        step = _FD_STEP * (self.upper - self.lower)
        cols = []
        for j in range(p.size):
            e = np.zeros(p.size)
            e[j] = step[j]
            cols.append((self.values(p + e) - self.values(p - e)) / (2 * step[j]))
        return np.column_stack(cols)

    def rates(self, p: np.ndarray, pdots: np.ndarray) -> np.ndarray:
        """``(q, K)`` coefficients ``∇f_k(p) · ṗ`` for each row ṗ of ``pdots``."""
        return np.atleast_2d(pdots) @ self.gradient(p).T


def _box(psys: PolytopicSystem | GriddedSystem, lyapunov: str) -> tuple[np.ndarray, np.ndarray]:
    if not psys.is_box:
        raise DimensionError(
            f"lyapunov={lyapunov!r} needs a PolytopicSystem on an axis-aligned box (its 2**k "
            f"corners, PolytopicSystem.from_box); got {psys.nvertices} vertices that are not a "
            "box: use lyapunov='quadratic'"
        )
    return psys.lower, psys.upper


def lyapunov_form(psys: PolytopicSystem | GriddedSystem, lyapunov: str, basis) -> LyapunovForm:
    """The checked form ``lyapunov`` (with ``basis`` callables for ``"basis"``)."""
    if lyapunov not in FORMS:
        raise InvalidOptionError(f"lyapunov={lyapunov!r} is not one of {FORMS}")
    if lyapunov != "basis" and basis is not None:
        raise InvalidOptionError(
            f"basis is given but lyapunov={lyapunov!r}; pass lyapunov='basis' to use it"
        )
    k = psys.nparams
    if lyapunov == "quadratic":
        lo, hi = (psys.lower, psys.upper) if psys.is_box else (psys.params.min(0),
                                                               psys.params.max(0))
        return LyapunovForm("quadratic", lambda p: np.ones(1), lo, hi, 1)
    lo, hi = _box(psys, lyapunov)
    if lyapunov == "affine":
        c, h = (lo + hi) / 2, (hi - lo) / 2
        return LyapunovForm("affine", lambda p: np.concatenate([[1.0], (p - c) / h]), lo, hi,
                            k + 1)
    return LyapunovForm("basis", _basis_funcs(basis, (lo + hi) / 2), lo, hi, len(basis))


def _basis_funcs(basis, centre: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    if (basis is None or isinstance(basis, str | bytes) or not isinstance(basis, Sequence)
            or len(basis) == 0):
        raise InvalidOptionError(
            f"basis={basis!r}: lyapunov='basis' needs a non-empty sequence of callables "
            "f_k(p) -> float, e.g. [lambda p: 1.0, lambda p: p[0], lambda p: p[0] ** 2]"
        )
    for i, f in enumerate(basis):
        if not callable(f):
            raise InvalidOptionError(f"basis[{i}]={f!r} is not callable; give f_k(p) -> float")
        try:
            val = float(np.asarray(f(centre.copy()), dtype=float))
        except (TypeError, ValueError) as exc:
            raise InvalidOptionError(
                f"basis[{i}] at the box centre p = {centre.tolist()} does not return one real "
                f"number ({exc}); each f_k must map a parameter vector to a float"
            ) from exc
        if not np.isfinite(val):
            raise InvalidOptionError(f"basis[{i}] is not finite at the box centre ({val})")
    funcs = tuple(basis)
    return lambda p: np.array([float(np.asarray(f(p), dtype=float)) for f in funcs])


def check_rate_bounds(rate_bounds, k: int, lyapunov: str) -> np.ndarray:
    """``ν`` as a length-k array of finite non-negative rate bounds (zeros when None)."""
    if rate_bounds is None:
        if lyapunov == "quadratic":
            return np.zeros(k)
        raise DimensionError(
            f"lyapunov={lyapunov!r} needs rate_bounds (|dp_i/dt| <= nu_i, {k} values); without "
            "a bound on the rate use lyapunov='quadratic'"
        )
    nu = np.atleast_1d(np.asarray(rate_bounds, dtype=float))
    if nu.shape != (k,):
        raise DimensionError(
            f"rate_bounds has shape {np.shape(rate_bounds)} but the system has k = {k} "
            f"parameters; give one bound per parameter"
        )
    if not np.all(np.isfinite(nu)) or np.any(nu < 0):
        raise DimensionError(
            f"rate_bounds={nu.tolist()} must be finite and >= 0 (|dp_i/dt| <= nu_i); for "
            "arbitrarily fast variation use lyapunov='quadratic'"
        )
    return nu


def rate_vertices(nu: np.ndarray) -> np.ndarray:
    """Corners of the rate box ``|ṗ_i| ≤ ν_i`` (duplicates of zero bounds removed)."""
    corners = {tuple(s * n for s, n in zip(signs, nu, strict=True))
               for signs in itertools.product((-1.0, 1.0), repeat=nu.size)}
    return np.array(sorted(corners))


def design_grid(form: LyapunovForm, grid) -> np.ndarray:
    """Points of p where the LMIs are imposed: ``grid`` per axis (int) or given rows."""
    lo, hi = form.lower, form.upper
    if grid is None:
        grid = 1 if form.kind == "quadratic" else DEFAULT_GRID
    if isinstance(grid, int | np.integer) and not isinstance(grid, bool):
        if grid < 1 or (grid == 1 and form.kind != "quadratic"):
            raise DimensionError(
                f"grid={grid!r} points per axis: give an integer >= 2 (the box corners are "
                "always included), or an (m, k) array of points in the box"
            )
        return grid_points(lo, hi, int(grid))
    pts = np.atleast_2d(np.asarray(grid, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != lo.size or not np.all(np.isfinite(pts)):
        raise DimensionError(
            f"grid has shape {np.shape(grid)}; give an integer or an (m, {lo.size}) array of "
            "finite parameter points"
        )
    tol = 1e-9 * np.maximum(1.0, np.maximum(np.abs(lo), np.abs(hi)))
    bad = np.any((pts < lo - tol) | (pts > hi + tol), axis=1)
    if np.any(bad):
        raise UncertaintyError(
            f"grid point {pts[np.argmax(bad)].tolist()} is outside the box {lo.tolist()} .. "
            f"{hi.tolist()}; give points inside the parameter box"
        )
    corners = grid_points(lo, hi, 2)
    return np.unique(np.vstack([corners, pts]), axis=0)


def grid_points(lo: np.ndarray, hi: np.ndarray, m: int) -> np.ndarray:
    """The ``m^k`` points of a regular grid over the box (m = 1: the centre)."""
    if m == 1:
        return ((lo + hi) / 2)[None, :]
    axes = [np.linspace(a, b, m) for a, b in zip(lo, hi, strict=True)]
    return np.array(list(itertools.product(*axes)))


def model_grid(psys: PolytopicSystem | GriddedSystem, form: LyapunovForm, grid) -> np.ndarray:
    """:func:`design_grid`, or for a GriddedSystem its grid points (``grid``: a subset of them).

    The box corners are always included (they are grid points of a GriddedSystem).
    """
    if not isinstance(psys, GriddedSystem):
        return design_grid(form, grid)
    if grid is None:
        return psys.points.copy()
    if isinstance(grid, int | np.integer | float) or np.ndim(grid) == 0:
        raise DimensionError(
            f"grid={grid!r}: a GriddedSystem's LMIs are imposed at its grid points; leave grid "
            "None (all of them) or give an (m, k) array of rows of GriddedSystem.points"
        )
    pts = np.atleast_2d(np.asarray(grid, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != psys.nparams:
        raise DimensionError(
            f"grid has shape {np.shape(grid)}; give an (m, {psys.nparams}) array of rows of "
            "GriddedSystem.points"
        )
    corners = grid_points(form.lower, form.upper, 2)
    idx = np.unique(psys.grid_index(np.vstack([corners, pts])))
    return psys.points[idx].copy()


def check_grid(psys: PolytopicSystem | GriddedSystem, form: LyapunovForm) -> np.ndarray:
    """Points of the a-posteriori check: ``CHECK_GRID`` per axis, or a GriddedSystem's grid
    refined by its cell midpoints (:meth:`GriddedSystem.midpoints`)."""
    if isinstance(psys, GriddedSystem):
        return psys.midpoints()
    return grid_points(form.lower, form.upper, CHECK_GRID)

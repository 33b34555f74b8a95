"""Polytopic LPV systems: vertex systems, convex coordinates and interpolation (thesis Eq. 97-98).

A polytopic system is the convex hull ``Co{S_1, ..., S_r}`` of ``r`` vertex systems
``S_i = [A_i B_i; C_i D_i]`` that share one state, input and output coordinate system. Each vertex
sits at a point ``params[i]`` of parameter space. For a parameter ``p`` in the hull of those points,
``coordinates(p)`` returns convex weights ``alpha`` (``alpha >= 0``, ``sum(alpha) = 1``,
``sum(alpha_i params[i]) = p``) and ``at(p)`` the interpolated system ``sum(alpha_i S_i)``. When the
model is affine in ``p`` the interpolation is exact; :meth:`PolytopicSystem.affine_deviation`
measures how far a parameter-dependent model is from that.

Boxes (the ``2**k`` corners of an axis-aligned box, Eq. 134) get closed-form multilinear
coordinates; any other vertex set is treated as a general convex hull and its coordinates come
from a linear program.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import linprog

from ..errors import DimensionError, SolverError, UncertaintyError

__all__ = ["AffineCheck", "PolytopicSystem", "box_corners", "system_matrix"]

# Relative tolerance for "this parameter lies in the polytope" and "these corners form a box".
_GEOM_TOL = 1e-9


def system_matrix(sys: ct.StateSpace) -> np.ndarray:
    """The system matrix ``[[A, B], [C, D]]`` of a state-space system (thesis Eq. 97)."""
    return np.block([[sys.A, sys.B], [sys.C, sys.D]])


@dataclass(frozen=True)
class AffineCheck:
    """How far the polytopic interpolation is from a parameter-dependent model.

    Attributes
    ----------
    max_deviation : float
        Largest entrywise ``max|S_interp(p) - S_true(p)|`` of the system matrix over the points.
    max_relative : float
        Largest deviation divided by ``max|S_true(p)|`` at the same point.
    worst_point : ndarray
        The parameter where the relative deviation is largest.
    points : ndarray
        The ``(q, k)`` parameters tested (random interior points, vertices excluded).
    """

    max_deviation: float
    max_relative: float
    worst_point: np.ndarray
    points: np.ndarray

    def is_affine(self, rtol: float = 1e-9) -> bool:
        """Whether the model is affine over the polytope to relative tolerance ``rtol``."""
        return self.max_relative <= rtol


def _check_vertices(vertices: Sequence[ct.StateSpace]) -> list[ct.StateSpace]:
    verts = list(vertices)
    if not verts:
        raise DimensionError("vertices is empty; give at least one control.StateSpace vertex")
    out = []
    for i, v in enumerate(verts):
        if isinstance(v, ct.TransferFunction):
            v = ct.tf2ss(v)
        if not isinstance(v, ct.StateSpace):
            raise DimensionError(
                f"vertices[{i}] must be a control.StateSpace, got {type(v).__name__}"
            )
        if not ct.isctime(v, strict=False):
            raise DimensionError(
                f"vertices[{i}] is discrete-time (dt={v.dt}); give continuous-time vertices"
            )
        if not np.all(np.isfinite(system_matrix(v))):
            raise DimensionError(f"vertices[{i}] has non-finite entries in its system matrix")
        out.append(v)
    shape0 = (out[0].nstates, out[0].ninputs, out[0].noutputs)
    for i, v in enumerate(out[1:], start=1):
        shape = (v.nstates, v.ninputs, v.noutputs)
        if shape != shape0:
            raise DimensionError(
                f"vertices[{i}] has (states, inputs, outputs) = {shape} but vertices[0] has "
                f"{shape0}; all vertex systems must share one realisation (same dimensions and "
                "state coordinates)"
            )
    return out


def _check_params(params, r: int) -> np.ndarray:
    if params is None:
        # No physical parameters: the vertices' own barycentric coordinates parametrise the hull.
        return np.eye(r)
    P = np.asarray(params, dtype=float)
    if P.ndim == 1 and r == 1:
        P = P[None, :]
    elif P.ndim == 1:
        P = P[:, None]
    if P.ndim != 2 or P.shape[0] != r:
        raise DimensionError(
            f"params must be an (r, k) array with r = {r} rows (one per vertex); got shape "
            f"{np.shape(params)}"
        )
    if P.shape[1] == 0:
        raise DimensionError("params has zero columns; give at least one parameter per vertex")
    if not np.all(np.isfinite(P)):
        raise DimensionError("params has non-finite entries")
    scale = max(1.0, float(np.max(np.abs(P))))
    for i, j in itertools.combinations(range(r), 2):
        if np.max(np.abs(P[i] - P[j])) <= _GEOM_TOL * scale:
            raise UncertaintyError(
                f"vertices {i} and {j} have the same parameter value {P[i].tolist()}; "
                "each vertex needs a distinct point of parameter space"
            )
    return P


def _box_bits(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """If the rows of ``P`` are exactly the corners of an axis-aligned box, return its data.

    Returns ``(lower, upper, bits)`` with ``bits[i, j] = 1`` when vertex ``i`` sits at ``upper[j]``.
    """
    r, k = P.shape
    if r != 2**k:
        return None
    lo, hi = P.min(axis=0), P.max(axis=0)
    width = hi - lo
    scale = np.maximum(np.abs(lo), np.abs(hi)) + width
    if np.any(width <= _GEOM_TOL * np.maximum(scale, 1e-300)):
        return None
    at_lo = np.abs(P - lo) <= _GEOM_TOL * scale
    at_hi = np.abs(P - hi) <= _GEOM_TOL * scale
    if not np.all(at_lo | at_hi):
        return None
    bits = at_hi.astype(int)
    if len({tuple(b) for b in bits}) != r:
        return None
    return lo, hi, bits


class _SystemStack:
    """What :class:`PolytopicSystem` and :class:`~.gridded.GriddedSystem` share.

    A stack of systems of equal dimensions, one per parameter point: ``_vertices`` (the
    systems), ``_params`` (``(r, k)``, read-only), ``_names`` and ``_S`` (their system matrices,
    read-only), set by the subclass. ``_POINT`` names a point in messages.
    """

    _POINT = "vertex"

    @property
    def vertices(self) -> tuple[ct.StateSpace, ...]:
        """The systems, in the order of :attr:`params`."""
        return self._vertices

    @property
    def params(self) -> np.ndarray:
        """``(r, k)`` parameter values of the systems (read-only)."""
        return self._params

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names."""
        return self._names

    @property
    def system_matrices(self) -> np.ndarray:
        """``(r, n + p, n + m)`` stack of the systems' matrices (read-only)."""
        return self._S

    @property
    def nvertices(self) -> int:
        return len(self._vertices)

    @property
    def nparams(self) -> int:
        return self._params.shape[1]

    @property
    def nstates(self) -> int:
        return self._vertices[0].nstates

    @property
    def ninputs(self) -> int:
        return self._vertices[0].ninputs

    @property
    def noutputs(self) -> int:
        return self._vertices[0].noutputs

    def _finite_param(self, p) -> np.ndarray:
        """``p`` as a 1-D array of ``nparams`` finite values (``DimensionError`` otherwise)."""
        q = np.atleast_1d(np.asarray(p, dtype=float)).ravel()
        if q.shape != (self.nparams,):
            raise DimensionError(
                f"p must have {self.nparams} entries ({', '.join(self._names)}); "
                f"got shape {np.shape(p)}"
            )
        if not np.all(np.isfinite(q)):
            raise DimensionError(f"p has non-finite entries: {q.tolist()}")
        return q

    def at_coordinates(self, alpha) -> ct.StateSpace:
        """The system ``Σ alpha_i S_i`` for convex weights ``alpha`` (one per system)."""
        what = "" if self._POINT == "vertex" else f" (one per {self._POINT})"
        return convex_combination(alpha, self._S, self._vertices[0], what=what)

    def at(self, p) -> ct.StateSpace:
        """The interpolated system at parameter ``p`` (``sum(alpha_i(p) S_i)``)."""
        return self.at_coordinates(self.coordinates(p))

    def system_matrix_at(self, p) -> np.ndarray:
        """``[[A, B], [C, D]]`` of :meth:`at` as one array (fast: for simulation loops)."""
        return weighted_matrix(self.coordinates(p), self._S)


class PolytopicSystem(_SystemStack):
    """A polytopic LPV system: vertex systems and the parameter values at which they sit.

    Parameters
    ----------
    vertices : list of control.StateSpace
        The ``r`` vertex systems; equal dimensions and a common state basis.
    params : array_like, shape (r, k), optional
        ``params[i]`` is the parameter vector of vertex ``i``. If the rows are the ``2**k`` corners
        of an axis-aligned box, coordinates are the closed-form multilinear ones; otherwise they
        come from an LP over the convex hull. ``None`` uses the barycentric coordinates of the
        vertices themselves as parameters (``params = eye(r)``).
    names : sequence of str, optional
        Parameter names (``k`` of them); default ``p1, ..., pk``.

    Raises
    ------
    DimensionError
        Vertices of different dimensions or discrete time, non-finite data, wrong ``params`` shape.
    UncertaintyError
        Two vertices at the same parameter value.

    Examples
    --------
    >>> import control as ct
    >>> psys = PolytopicSystem([ct.ss(-1.0, 1, 1, 0), ct.ss(-3.0, 1, 1, 0)], [[0.0], [1.0]], ["a"])
    >>> psys.coordinates([0.25]).tolist()
    [0.75, 0.25]
    >>> float(psys.at([0.25]).A[0, 0])
    -1.5
    """

    def __init__(
        self,
        vertices: Sequence[ct.StateSpace],
        params=None,
        names: Sequence[str] | None = None,
    ) -> None:
        self._vertices = tuple(_check_vertices(vertices))
        self._params = _check_params(params, len(self._vertices))
        self._params.setflags(write=False)
        k = self._params.shape[1]
        if names is None:
            names = [f"p{j + 1}" for j in range(k)]
        names = tuple(str(n) for n in names)
        if len(names) != k:
            raise DimensionError(f"names has {len(names)} entries but params has k = {k} columns")
        if len(set(names)) != k:
            raise DimensionError(
                f"names has duplicates: {list(names)}; give one distinct name per parameter"
            )
        self._names = names
        self._box = _box_bits(self._params)
        self._S = np.stack([system_matrix(v) for v in self._vertices])
        self._S.setflags(write=False)

    # construction -----------------------------------------------------------------------------
    @classmethod
    def from_box(
        cls,
        model: Callable[[np.ndarray], ct.StateSpace],
        lower,
        upper,
        names: Sequence[str] | None = None,
    ) -> PolytopicSystem:
        """Evaluate ``model(p)`` at the ``2**k`` corners of the box ``[lower, upper]``.

        Corner ``i`` has parameter ``j`` at ``upper[j]`` when bit ``j`` of ``i`` is set (parameter
        1 varies fastest).

        Raises
        ------
        UncertaintyError
            If the box is empty or degenerate (``lower[j] >= upper[j]`` for some ``j``).

        Examples
        --------
        >>> import control as ct
        >>> psys = PolytopicSystem.from_box(lambda p: ct.ss(-p[0], 1, 1, 0), [1.0], [2.0], ["a"])
        >>> psys.params.ravel().tolist(), psys.is_box
        ([1.0, 2.0], True)
        """
        lo, hi = cls._check_box(lower, upper)
        corners = box_corners(lo, hi)
        return cls([model(c.copy()) for c in corners], corners, names)

    @staticmethod
    def _check_box(lower, upper) -> tuple[np.ndarray, np.ndarray]:
        lo = np.atleast_1d(np.asarray(lower, dtype=float))
        hi = np.atleast_1d(np.asarray(upper, dtype=float))
        if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
            raise DimensionError(
                "lower and upper must be 1-D of equal, non-zero length; got shapes "
                f"{lo.shape}, {hi.shape}"
            )
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise UncertaintyError(
                f"box bounds must be finite; got lower={lo.tolist()}, upper={hi.tolist()}"
            )
        bad = np.flatnonzero(~(hi > lo))
        if bad.size:
            j = int(bad[0])
            kind = "empty" if hi[j] < lo[j] else "degenerate (zero width)"
            raise UncertaintyError(
                f"the parameter box is {kind} in parameter {j}: lower={lo[j]!r}, upper={hi[j]!r}; "
                "give lower < upper in every parameter (drop a parameter that does not vary)"
            )
        return lo, hi

    # properties --------------------------------------------------------------------------------
    @property
    def is_box(self) -> bool:
        """Whether the vertex parameters are the corners of an axis-aligned box."""
        return self._box is not None

    @functools.cached_property
    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        # the vertex parameters are read-only, so their box is computed once (simulations ask
        # for coordinates at every step)
        return self._params.min(axis=0), self._params.max(axis=0)

    @property
    def lower(self) -> np.ndarray:
        """Lower corner of the parameters' bounding box."""
        return self._bounds[0].copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper corner of the parameters' bounding box."""
        return self._bounds[1].copy()

    @property
    def centre(self) -> np.ndarray:
        """Centroid of the vertex parameters (the box centre for a box)."""
        return self._params.mean(axis=0)

    @property
    def halfwidth(self) -> np.ndarray:
        """Half the width of the parameters' bounding box."""
        return (self.upper - self.lower) / 2

    def __repr__(self) -> str:
        kind = "box" if self.is_box else "hull"
        return (
            f"PolytopicSystem({self.nvertices} vertices, {kind} in ({', '.join(self._names)}), "
            f"states={self.nstates}, inputs={self.ninputs}, outputs={self.noutputs})"
        )

    # coordinates and interpolation -------------------------------------------------------------
    def _as_param(self, p) -> np.ndarray:
        return self._finite_param(p)

    def _outside(self, q: np.ndarray) -> UncertaintyError:
        return UncertaintyError(
            f"p = {q.tolist()} lies outside the parameter polytope (bounding box "
            f"{self.lower.tolist()} .. {self.upper.tolist()}); give a parameter inside the hull "
            "of the vertices"
        )

    def coordinates(self, p) -> np.ndarray:
        """Convex coordinates ``alpha`` of parameter ``p`` (``alpha >= 0``, ``sum(alpha) == 1``).

        ``sum(alpha_i * params[i]) == p``. Closed-form multilinear coordinates for a box; for a
        general hull an LP picks one of the (possibly many) valid weight vectors.

        Raises
        ------
        UncertaintyError
            If ``p`` lies outside the polytope.
        """
        q = self._as_param(p)
        scale, below, above = self._limits
        if (q < below).any() or (q > above).any():
            raise self._outside(q)
        if self._box is not None:
            lo, width, upper_bit = self._box_weights
            t = np.minimum(np.maximum((q - lo) / width, 0.0), 1.0)
            return np.where(upper_bit, t, 1.0 - t).prod(axis=1)
        if self.nvertices == 1:
            return np.ones(1)
        return self._lp_coordinates(q, scale)

    @functools.cached_property
    def _limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # per-parameter scale and the tolerant bounds of the "inside" test, fixed by the
        # read-only vertex parameters (coordinates runs at every integrator step)
        lower, upper = self._bounds
        scale = np.maximum(np.abs(lower), np.abs(upper)) + (upper - lower)
        return scale, lower - _GEOM_TOL * scale, upper + _GEOM_TOL * scale

    @functools.cached_property
    def _box_weights(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lo, hi, bits = self._box
        return lo, hi - lo, bits == 1

    def _lp_coordinates(self, q: np.ndarray, scale: np.ndarray) -> np.ndarray:
        r, k = self._params.shape
        A_eq = np.vstack([self._params.T, np.ones((1, r))])
        b_eq = np.concatenate([q, [1.0]])
        # Feasibility LP with slack to tolerate round-off at the boundary: min sum |slack|.
        A = np.hstack([A_eq, -np.eye(k + 1), np.eye(k + 1)])
        c = np.concatenate([np.zeros(r), np.ones(2 * (k + 1))])
        res = linprog(c, A_eq=A, b_eq=b_eq, bounds=[(0, None)] * (r + 2 * (k + 1)), method="highs")
        if res.status != 0:
            raise SolverError(
                f"the coordinates LP failed (HiGHS status {res.status}: {res.message})"
            )
        resid = np.abs(A_eq @ res.x[:r] - b_eq)
        if np.any(resid[:k] > 1e2 * _GEOM_TOL * np.maximum(scale, 1.0)) or resid[k] > 1e-8:
            raise self._outside(q)
        alpha = np.clip(res.x[:r], 0.0, None)
        return alpha / alpha.sum()

    def sample(self, n: int, *, rng: np.random.Generator) -> np.ndarray:
        """``(n, k)`` random parameters in the polytope (Dirichlet-uniform vertex weights).

        For a box the points are uniform in the box.
        """
        if self._box is not None:
            lo, hi, _ = self._box
            return lo + (hi - lo) * rng.random((n, self.nparams))
        alpha = rng.dirichlet(np.ones(self.nvertices), size=n)
        return alpha @ self._params

    def affine_deviation(
        self,
        model: Callable[[np.ndarray], ct.StateSpace],
        *,
        n_points: int = 20,
        rng: np.random.Generator | None = None,
    ) -> AffineCheck:
        """Compare :meth:`at` with the true model at random interior points.

        Parameters
        ----------
        model : callable
            ``model(p) -> StateSpace`` in the vertices' state coordinates.
        n_points : int
            Number of random interior points.
        rng : numpy.random.Generator, optional
            Source of the points (default ``default_rng(0)``, so the check is reproducible).

        Returns
        -------
        AffineCheck
            The largest absolute and relative deviation and where it occurs.

        Examples
        --------
        >>> import control as ct
        >>> m = lambda p: ct.ss(-p[0] ** 2, 1, 1, 0)
        >>> psys = PolytopicSystem.from_box(m, [1.0], [2.0])
        >>> round(psys.affine_deviation(m, n_points=200).max_deviation, 2)  # worst near p = 1.5
        0.25
        """
        rng = np.random.default_rng(0) if rng is None else rng
        pts = self.sample(int(n_points), rng=rng)
        worst_abs, worst_rel, worst_p = 0.0, 0.0, self.centre
        for q in pts:
            true = model(q.copy())
            St = system_matrix(true)
            Si = system_matrix(self.at(q))
            if St.shape != Si.shape:
                raise DimensionError(
                    f"model(p) has system-matrix shape {St.shape}, the vertices have {Si.shape}"
                )
            dev = float(np.max(np.abs(Si - St))) if St.size else 0.0
            rel = dev / max(float(np.max(np.abs(St))) if St.size else 0.0, 1e-300)
            worst_abs = max(worst_abs, dev)
            if rel > worst_rel:
                worst_rel, worst_p = rel, q
        return AffineCheck(worst_abs, worst_rel, np.array(worst_p), pts)


def weighted_matrix(alpha: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``Σ alpha_i S[i]`` (``np.tensordot(alpha, S, axes=1)`` as one ``np.dot``)."""
    return np.dot(alpha, S.reshape(S.shape[0], -1)).reshape(S.shape[1:])


def convex_combination(alpha, S: np.ndarray, template: ct.StateSpace, *,
                       what: str = "") -> ct.StateSpace:
    """The system ``Σ alpha_i S_i`` of the system matrices ``S`` (r, n+p, n+m).

    ``alpha`` must be convex weights (``alpha ≥ 0``, ``Σ alpha = 1``), one per matrix (``what``
    says what they are for the message); signal names are ``template``'s.
    """
    a = np.asarray(alpha, dtype=float).ravel()
    if a.shape != (S.shape[0],):
        raise DimensionError(
            f"alpha must have {S.shape[0]} entries{what}; got shape {np.shape(alpha)}"
        )
    if np.any(a < -1e-12) or abs(a.sum() - 1.0) > 1e-9:
        raise UncertaintyError(
            f"alpha = {a.tolist()} is not a convex weight vector (needs alpha >= 0, sum 1)"
        )
    M = np.tensordot(a, S, axes=1)
    n = template.nstates
    return ct.ss(
        M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:],
        inputs=template.input_labels, outputs=template.output_labels,
        states=template.state_labels,
    )


def box_corners(lower, upper) -> np.ndarray:
    """``(2**k, k)`` box corners; corner ``i`` has ``upper[j]`` where bit ``j`` of ``i`` is set."""
    lo = np.atleast_1d(np.asarray(lower, dtype=float))
    hi = np.atleast_1d(np.asarray(upper, dtype=float))
    k = lo.size
    bits = (np.arange(2**k)[:, None] >> np.arange(k)[None, :]) & 1
    return np.where(bits == 1, hi, lo)

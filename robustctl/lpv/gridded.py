"""Parameter-dependent models known on a tensor grid (LPVTools' ``pss`` on an ``rgrid``; Wu 1995).

A gridded LPV model is a state-space system ``S(p) = [A(p) B(p); C(p) D(p)]`` given only at the
points of a tensor grid ``axes[0] × ... × axes[k-1]`` of the parameter box (from measurements,
or from a model that is not affine in p). Between grid points :meth:`GriddedSystem.at`
interpolates the system matrices multilinearly in the grid cell that contains p, as LPVTools'
``lpvinterp`` does. That assumes **one state basis across the grid**: the states mean the same
thing at every point (a physical or otherwise consistently chosen realisation). Realisations
obtained point by point (``tf2ss``, a balanced or modal form per point) do not share one, and
interpolating them is meaningless; give such data in one common realisation.

The multilinear weights of a point are convex (non-negative, sum 1) and non-zero only at the
``2**k`` corners of its cell, so the interpolated model is a point of the polytope of its cell's
corner systems: :meth:`GriddedSystem.coordinates` returns them as weights over all grid points,
which is the form the LPV synthesis and analysis code uses for a
:class:`~robustctl.lpv.PolytopicSystem`.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np

from ..errors import DimensionError, UncertaintyError
from .polytope import PolytopicSystem, _SystemStack, system_matrix

__all__ = ["GriddedSystem", "on_same_points"]

# Relative tolerance for "this parameter lies in the grid box" and "this is a grid point".
_GEOM_TOL = 1e-9


def _check_axes(axes) -> tuple[tuple[str, ...], tuple[np.ndarray, ...]]:
    if not isinstance(axes, Mapping) or len(axes) == 0:
        raise DimensionError(
            f"axes={axes!r} must be a non-empty mapping name -> 1-D array of parameter values, "
            "e.g. {'p1': [0.0, 0.5, 1.0]}"
        )
    names, values = [], []
    for name, vals in axes.items():
        if not isinstance(name, str) or not name:
            raise DimensionError(f"axes key {name!r} must be a non-empty str (the parameter name)")
        a = np.asarray(vals, dtype=float)
        if a.ndim != 1 or a.size < 2:
            raise DimensionError(
                f"axes[{name!r}] has shape {a.shape}; give a 1-D array of at least 2 values "
                "(drop a parameter that does not vary)"
            )
        if not np.all(np.isfinite(a)):
            raise DimensionError(f"axes[{name!r}] = {a.tolist()} has non-finite values")
        steps = np.diff(a)
        if np.any(steps <= 0):
            j = int(np.flatnonzero(steps <= 0)[0])
            kind = "repeated" if steps[j] == 0 else "unsorted"
            raise UncertaintyError(
                f"axes[{name!r}] is {kind} at index {j + 1} ({a[j]!r} then {a[j + 1]!r}); give "
                "strictly increasing values (np.unique sorts and removes repeats)"
            )
        a.setflags(write=False)
        names.append(name)
        values.append(a)
    return tuple(names), tuple(values)


def _item(systems, idx: tuple[int, ...]):
    """``systems[i0][i1]...`` for an object ndarray or nested sequences."""
    if isinstance(systems, np.ndarray):
        return systems[idx]
    out = systems
    for i in idx:
        out = out[i]
    return out


def _nested_shape(systems, depth: int) -> tuple[int, ...]:
    if isinstance(systems, np.ndarray):
        return systems.shape
    shape, level = [], systems
    for _ in range(depth):
        if isinstance(level, ct.StateSpace) or not isinstance(level, Sequence):
            break
        shape.append(len(level))
        if len(level) == 0:
            break
        level = level[0]
    return tuple(shape)


def _check_system(v, where: str) -> ct.StateSpace:
    if isinstance(v, ct.TransferFunction):
        raise DimensionError(
            f"systems{where} is a TransferFunction; give control.StateSpace systems in one "
            "common realisation (a tf2ss per grid point need not share a state basis, and "
            "interpolating across bases is meaningless)"
        )
    if not isinstance(v, ct.StateSpace):
        raise DimensionError(f"systems{where} must be a control.StateSpace, got {type(v).__name__}")
    if not ct.isctime(v, strict=False):
        raise DimensionError(
            f"systems{where} is discrete-time (dt={v.dt}); the LPV code is continuous-time: give "
            "continuous-time systems (dt=0)"
        )
    if not np.all(np.isfinite(system_matrix(v))):
        raise DimensionError(
            f"systems{where} has non-finite (NaN or inf) entries in its system matrix; check the "
            "model at that grid point"
        )
    return v


def _grid_systems(systems, names, values) -> np.ndarray:
    shape = tuple(a.size for a in values)
    points = [[float(x) for x in p] for p in itertools.product(*values)]
    if callable(systems) and not isinstance(systems, ct.StateSpace):
        flat = [systems(np.array(p)) for p in points]
    else:
        found = _nested_shape(systems, len(shape))
        if found != shape:
            raise DimensionError(
                f"systems has shape {found} but the axes {list(names)} give a grid of shape "
                f"{shape}; give one StateSpace per grid point (an object ndarray or nested "
                "lists indexed [i_1]...[i_k]), or a callable p -> StateSpace"
            )
        flat = [_item(systems, idx) for idx in itertools.product(*(range(s) for s in shape))]
    out = np.empty(len(flat), dtype=object)
    for i, (v, p) in enumerate(zip(flat, points, strict=True)):
        idx = np.unravel_index(i, shape)
        where = "[" + "][".join(str(int(j)) for j in idx) + f"] (p = {list(p)})"
        out[i] = _check_system(v, where)
    dims0 = (out[0].nstates, out[0].ninputs, out[0].noutputs)
    for i, v in enumerate(out):
        dims = (v.nstates, v.ninputs, v.noutputs)
        if dims != dims0:
            raise DimensionError(
                f"the system at p = {points[i]} has (states, inputs, outputs) = {dims} but "
                f"the one at p = {points[0]} has {dims0}; every grid point needs the same "
                "dimensions (and one state basis)"
            )
    return out


class GriddedSystem(_SystemStack):
    """A parameter-dependent state-space model known at the points of a tensor grid.

    Parameters
    ----------
    axes : mapping of str to array_like
        Parameter name -> strictly increasing 1-D array of at least 2 values; the grid is their
        tensor product and the parameter box is ``[axes[j][0], axes[j][-1]]``.
    systems : object ndarray, nested sequences or callable
        One ``control.StateSpace`` per grid point, indexed ``[i_1]...[i_k]`` (shape
        :attr:`shape`), or a callable ``p -> StateSpace`` evaluated at every grid point. All
        continuous-time, with equal dimensions and **one state basis across the grid** (the
        interpolation of :meth:`at` assumes it, as LPVTools' does).

    Raises
    ------
    DimensionError
        ``axes`` not a mapping of 1-D arrays (≥ 2 finite values), ``systems`` of the wrong
        shape, a non-StateSpace or discrete-time or non-finite system, differing dimensions.
    UncertaintyError
        Unsorted or repeated values in an axis.

    Examples
    --------
    >>> import control as ct
    >>> g = GriddedSystem({"a": [0.0, 1.0, 2.0]}, lambda p: ct.ss(-1 - p[0] ** 2, 1, 1, 0))
    >>> g.shape, g.box[0].tolist(), g.box[1].tolist()
    ((3,), [0.0], [2.0])
    >>> float(g.at([1.5]).A[0, 0])  # halfway between -2 (a = 1) and -5 (a = 2)
    -3.5
    """

    _POINT = "grid point"

    def __init__(self, axes: Mapping[str, Sequence[float]], systems) -> None:
        self._names, self._axes = _check_axes(axes)
        self._shape = tuple(a.size for a in self._axes)
        self._systems = _grid_systems(systems, self._names, self._axes)
        self._points = np.array(list(itertools.product(*self._axes)), dtype=float)
        self._points.setflags(write=False)
        # the polytope view of _SystemStack: the grid points are its vertices
        self._vertices, self._params = tuple(self._systems), self._points
        self._S = np.stack([system_matrix(v) for v in self._systems])
        self._S.setflags(write=False)
        self._lower = np.array([a[0] for a in self._axes])
        self._upper = np.array([a[-1] for a in self._axes])
        self._strides = np.array([int(np.prod(self._shape[j + 1:])) for j in
                                  range(len(self._shape))])
        self._corner_bits = np.array(list(itertools.product((0, 1), repeat=len(self._shape))))

    # grid --------------------------------------------------------------------------------------
    @property
    def axes(self) -> dict[str, np.ndarray]:
        """Parameter name -> its grid values (read-only arrays)."""
        return dict(zip(self._names, self._axes, strict=True))

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names."""
        return self._names

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per axis."""
        return self._shape

    @property
    def points(self) -> np.ndarray:
        """``(N, k)`` grid points, the last parameter varying fastest (read-only)."""
        return self._points

    @property
    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` corners of the parameter box the grid spans."""
        return self._lower.copy(), self._upper.copy()

    @property
    def systems(self) -> np.ndarray:
        """Object ndarray of shape :attr:`shape` holding the grid systems (a copy)."""
        return self._systems.reshape(self._shape).copy()

    def midpoints(self) -> np.ndarray:
        """The grid refined by every cell's midpoints: each axis gets its interval midpoints.

        Holds the grid points, the edge and face midpoints and the cell centres
        (``(2 n_j − 1)`` values per axis); where a scheduled controller meets the interpolated
        model between grid points.
        """
        axes = []
        for a in self._axes:
            fine = np.empty(2 * a.size - 1)
            fine[0::2], fine[1::2] = a, (a[:-1] + a[1:]) / 2
            axes.append(fine)
        return np.array(list(itertools.product(*axes)), dtype=float)

    def grid_index(self, pts) -> np.ndarray:
        """Flat indices into :attr:`points` of ``pts`` (rows), which must be grid points.

        Raises
        ------
        UncertaintyError
            A row that is not a grid point (names the row and the nearest grid values).
        """
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        out = []
        for q in pts:
            idx = 0
            for j, a in enumerate(self._axes):
                tol = _GEOM_TOL * max(1.0, float(np.max(np.abs(a))))
                hit = np.flatnonzero(np.abs(a - q[j]) <= tol)
                if hit.size == 0:
                    raise UncertaintyError(
                        f"grid point {q.tolist()} is not on the grid: {self._names[j]} = "
                        f"{float(q[j])!r} is not one of {a.tolist()}; a GriddedSystem imposes "
                        "its LMIs only where the model is known (give rows of "
                        "GriddedSystem.points)"
                    )
                idx += int(hit[0]) * int(self._strides[j])
            out.append(idx)
        return np.array(out, dtype=int)

    # the PolytopicSystem-like view used by the LPV code (with _SystemStack's) -----------------
    @property
    def is_box(self) -> bool:
        """Always true: the grid spans an axis-aligned box."""
        return True

    @property
    def lower(self) -> np.ndarray:
        return self._lower.copy()

    @property
    def upper(self) -> np.ndarray:
        return self._upper.copy()

    @property
    def centre(self) -> np.ndarray:
        return (self._lower + self._upper) / 2

    @property
    def halfwidth(self) -> np.ndarray:
        return (self._upper - self._lower) / 2

    def __repr__(self) -> str:
        grid = " x ".join(str(s) for s in self._shape)
        return (f"GriddedSystem({grid} grid in ({', '.join(self._names)}), "
                f"states={self.nstates}, inputs={self.ninputs}, outputs={self.noutputs})")

    # interpolation -----------------------------------------------------------------------------
    def _as_param(self, p) -> np.ndarray:
        q = self._finite_param(p)
        scale = np.maximum(np.abs(self._lower), np.abs(self._upper)) + (self._upper - self._lower)
        if np.any(q < self._lower - _GEOM_TOL * scale) or np.any(q > self._upper
                                                                  + _GEOM_TOL * scale):
            raise UncertaintyError(
                f"p = {q.tolist()} lies outside the grid box {self._lower.tolist()} .. "
                f"{self._upper.tolist()}; the model is known (and interpolated) only inside "
                "it: give p in the box or extend the grid"
            )
        return np.clip(q, self._lower, self._upper)

    def coordinates(self, p) -> np.ndarray:
        """Multilinear interpolation weights of ``p`` over all grid points (``(N,)``, convex).

        Non-zero only at the ``2**k`` corners of the cell that contains ``p``.

        Raises
        ------
        UncertaintyError
            If ``p`` lies outside the grid box.
        """
        q = self._as_param(p)
        cell = np.empty(self.nparams, dtype=int)
        t = np.empty(self.nparams)
        for j, a in enumerate(self._axes):
            i = int(np.clip(np.searchsorted(a, q[j], side="right") - 1, 0, a.size - 2))
            cell[j], t[j] = i, (q[j] - a[i]) / (a[i + 1] - a[i])
        bits = self._corner_bits
        w = np.prod(np.where(bits == 1, t, 1.0 - t), axis=1)
        alpha = np.zeros(self.nvertices)
        alpha[(cell + bits) @ self._strides] = w
        return alpha

    def at(self, p) -> ct.StateSpace:
        """The model at ``p``: exact at grid points, multilinearly interpolated in between.

        Raises
        ------
        UncertaintyError
            If ``p`` lies outside the grid box.

        Examples
        --------
        >>> import control as ct
        >>> g = GriddedSystem({"a": [0.0, 1.0], "b": [0.0, 2.0]},
        ...                   lambda p: ct.ss(-1 - p[0] - p[1], 1, 1, 0))
        >>> float(g.at([0.5, 1.0]).A[0, 0])  # multilinear, hence exact on an affine model
        -2.5
        """
        return self.at_coordinates(self.coordinates(p))

    def sample(self, n: int, *, rng: np.random.Generator) -> np.ndarray:
        """``(n, k)`` uniform random parameters in the grid box."""
        return self._lower + (self._upper - self._lower) * rng.random((n, self.nparams))

    def with_systems(self, systems: Sequence[ct.StateSpace]) -> GriddedSystem:
        """The same grid with other systems, given in the order of :attr:`points`."""
        arr = np.empty(len(systems), dtype=object)
        arr[:] = list(systems)
        if arr.size != self.nvertices:
            raise DimensionError(
                f"systems has {arr.size} entries; the grid has {self.nvertices} points"
            )
        return GriddedSystem(self.axes, arr.reshape(self._shape))


def on_same_points(model, systems: Sequence[ct.StateSpace]):
    """``systems`` (one per vertex / grid point of ``model``) as a model of ``model``'s kind."""
    if isinstance(model, GriddedSystem):
        return model.with_systems(systems)
    return PolytopicSystem(list(systems), model.params, model.names)

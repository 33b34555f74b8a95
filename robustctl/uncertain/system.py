"""Uncertain systems ``y = F_u(M, Δ) u`` (MATLAB's ``uss``): a thin wrapper of the kernel.

``M`` is a :class:`control.StateSpace` whose *first* inputs and outputs are the Δ channels:
inputs ``(u_Δ, u)``, outputs ``(y_Δ, y)``, ``u_Δ = Δ y_Δ`` with ``Δ = diag(Δ_1, …, Δ_k)`` in the
order of :attr:`UncertainSystem.blocks` (conventions of :mod:`robustctl.uncertain.blocks`: block
``i`` has ``rows`` u_Δ and ``cols`` y_Δ channels). Each block is a normalised uncertain element
(``δ ∈ [−1, 1]`` for :class:`~robustctl.uncertain.UReal`, ``|δ| ≤ 1``, ``‖Δ_n‖∞ ≤ 1``), so
``M`` with the blocks is exactly what μ-analysis and D-K iteration take.

Composition (``*`` series as in python-control, ``+``/``-`` parallel, :meth:`feedback`,
:func:`append`/:func:`hstack`/:func:`vstack`, :meth:`lower_lft`) with ordinary systems, matrices,
uncertain elements and other uncertain systems gives again an :class:`UncertainSystem` whose
Δ channels come first, ordered by first appearance of each block; a block (by name) that occurs
in both operands stays one block, repeated (a real scalar used twice becomes ``δ I_2``). An
uncertain system (or plant, or any operand) that enters a sum or stack several times enters
the result once, as in MATLAB's product form: ``vstack(G, G)`` is ``[1; 1] · G``. A duplicate
inside a product or loop (``vstack(G, W * G)``) stays; :meth:`UncertainSystem.simplify` removes
it exactly.

A generalized plant for H∞/μ design, e.g. inputs ``(u_Δ, r, u)`` and outputs
``(y_Δ, e_p, e_u, y)`` with ``e_p = Wp (r − G u)``, ``e_u = Wu u``, ``y = r − G u``:

>>> import control
>>> k = UReal("k", 2.0, percent=20)
>>> G = k * control.tf([1], [1, 1])
>>> sel_r, sel_u = np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]])
>>> num = [[[1], [0]], [[0], [0.1]], [[1], [0]]]       # (err, u) -> (Wp err, Wu u, err)
>>> W = control.tf(num, [[[1, 0.1], [1]], [[1], [1]], [[1], [1]]])
>>> P = W * vstack(sel_r - G * sel_u, sel_u)
>>> P.blocks, (P.M.ninputs, P.M.noutputs)
(BlockStructure([('real', 1)]), (3, 4))
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import cache

import control
import numpy as np

from ..errors import DimensionError, UncertainSystemError, UncertaintyError
from ..frequency import system_response
from ..lft import append as ss_append
from ..lft import as_statespace, lft_upper
from ._algebra import Operand, as_lft
from ._kernel import (
    Lft,
    delta_size,
    element_block_structure,
    make,
    merge_elements,
    normalized_deltas,
    of_statespace,
    to_statespace,
)
from ._kernel import feedback as kernel_feedback
from ._kernel import lower as kernel_lower
from ._kernel import reorder as kernel_reorder
from ._kernel import simplify as kernel_simplify
from ._structured import append as append_lfts
from ._structured import index as index_lft
from ._structured import stack as stack_lfts
from .blocks import Block, BlockStructure
from .elements import UComplex, ULTIDyn, UReal
from .matrix import UMatrix, umat

__all__ = ["UncertainSystem", "append", "hstack", "vstack"]

_ELEMENT_TYPES = (UReal, UComplex, ULTIDyn)


class UncertainSystem(Operand, wraps="dynamic"):
    """An uncertain LTI system ``y = F_u(M, Δ) u`` (MATLAB's ``uss``).

    Parameters
    ----------
    M : StateSpace or TransferFunction
        Inputs ``(u_Δ, u)`` and outputs ``(y_Δ, y)``, Δ channels first.
    blocks : BlockStructure or sequence
        The blocks of Δ, in order: block specs (``("real", n)``, ``("full", p, m)``, …),
        :class:`~robustctl.uncertain.Block` objects, uncertain elements (``UReal``,
        ``UComplex``, ``ULTIDyn``), or ``(element, repeats)`` pairs.
    names : sequence of str, optional
        Block names, when ``blocks`` does not carry them (default ``"delta0"``, ``"delta1"``, …).
    elements : mapping of str to element, optional
        The uncertain element behind a named block, so that :meth:`substitute` takes physical
        values; a block without one is a normalised element (physical value = δ).

    Examples
    --------
    >>> import control
    >>> k = UReal("k", 2.0, range=(1.0, 3.0))
    >>> G = k * control.tf([1], [1, 1])            # k/(s + 1)
    >>> G.blocks
    BlockStructure([('real', 1)])
    >>> float(control.dcgain(G.substitute({"k": 3.0})))
    3.0
    """

    __slots__ = ("_lft", "_ss")

    def __init__(
        self, M, blocks, names: Iterable[str] | None = None, *, elements: Mapping | None = None
    ) -> None:
        M = as_statespace(M, "M")
        parsed = _parse_blocks(blocks, names, elements or {})
        merged, _, _ = merge_elements(parsed)
        if len(merged) != len(parsed):
            raise UncertaintyError(f"block names must be unique; got {[e.name for e, _ in parsed]}")
        nu, ny = delta_size(parsed)
        if M.ninputs < nu or M.noutputs < ny:
            raise DimensionError(
                f"M has {M.ninputs} inputs and {M.noutputs} outputs but the blocks need "
                f"{nu} u_Δ inputs "
                f"and {ny} y_Δ outputs (Δ channels first); check M or the block sizes"
            )
        object.__setattr__(self, "_lft", of_statespace(M, tuple(parsed)))
        object.__setattr__(self, "_ss", M)

    def __setattr__(self, key, value):
        raise AttributeError("UncertainSystem is immutable")

    @classmethod
    def _from_lft(cls, lft: Lft) -> UncertainSystem | control.StateSpace:
        """The system around a kernel LFT; a plain StateSpace when no block is left."""
        ss = to_statespace(lft)
        if not lft.elements:
            return ss
        obj = object.__new__(cls)
        object.__setattr__(obj, "_lft", lft)
        object.__setattr__(obj, "_ss", ss)
        return obj

    def _as_lft(self) -> Lft:
        return self._lft

    @classmethod
    def from_matrices(cls, A, B, C, D, *, dt=0) -> UncertainSystem:
        """``ẋ = A x + B u``, ``y = C x + D u`` with uncertain matrices (MATLAB ``uss``).

        Each argument may be a number array, an uncertain element or a :class:`UMatrix`.

        Examples
        --------
        >>> a = UReal("a", -1.0, range=(-2.0, -0.5))
        >>> G = UncertainSystem.from_matrices(a, 1.0, 1.0, 0.0)
        >>> round(float(G.substitute({"a": -2.0}).A[0, 0]), 12)
        -2.0
        """
        H = umat([[A, B], [C, D]])
        n, m = as_lft(A, "A", dynamic=False).shape
        if n != m:
            raise DimensionError(f"A must be square (n × n); got shape {(n, m)}")
        return cls.from_system_matrix(H, n, dt=dt)

    @classmethod
    def from_system_matrix(cls, H: UMatrix, nstates: int, *, dt=0) -> UncertainSystem:
        """Close ``nstates`` integrators around ``[ẋ; y] = H [x; u]`` (H: an uncertain matrix).

        Examples
        --------
        >>> k = UReal("k", 2.0, percent=10)
        >>> G = UncertainSystem.from_system_matrix(umat([[-k, 1.0], [1.0, 0.0]]), 1)
        >>> round(float(control.dcgain(G.substitute({"k": 2.2}))), 12)
        0.454545454545
        """
        static, n = as_lft(umat(H), "H", dynamic=False), int(nstates)
        p, m = static.shape[0] - n, static.shape[1] - n
        if p < 0 or m < 0:
            raise DimensionError(
                f"the uncertain matrices do not fit {n} states (H is {static.shape})"
            )
        # the first n external channels of H become the states: the same array, read as a system
        return cls._from_lft(make(static.M, static.elements, n, dt))

    # -- the parts ---------------------------------------------------------------------------
    @property
    def M(self) -> control.StateSpace:
        """The system Δ is closed around: inputs ``(u_Δ, u)``, outputs ``(y_Δ, y)``."""
        return self._ss

    @property
    def blocks(self) -> BlockStructure:
        """The Δ blocks, in channel order, named."""
        return element_block_structure(self._lft.elements)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e, _ in self._lft.elements)

    @property
    def elements(self) -> dict:
        """Block name -> uncertain element (UReal, UComplex or ULTIDyn)."""
        return {e.name: e for e, _ in self._lft.elements}

    @property
    def shape(self) -> tuple[int, int]:
        """(outputs, inputs) of the uncertain system (without the Δ channels)."""
        return self._lft.shape

    @property
    def noutputs(self) -> int:
        return self.shape[0]

    @property
    def ninputs(self) -> int:
        return self.shape[1]

    @property
    def nstates(self) -> int:
        return self._lft.nstates

    @property
    def nominal(self) -> control.StateSpace:
        """The system at Δ = 0 (every element at its nominal value)."""
        nu, ny = self._lft.n_delta
        M = self.M
        return control.StateSpace(M.A, M.B[:, nu:], M.C[ny:, :], M.D[ny:, nu:], M.dt)

    def __getattr__(self, name: str):
        # reached only when the normal lookup fails: a python-control function treating the
        # family as one system (ct.bode_plot reads .plot_phase, ct.frequency_response .isctime)
        if name in _lti_attributes():
            raise UncertainSystemError(
                f"UncertainSystem has no attribute {name!r}: it is a family of systems, and "
                "python-control's functions (bode_plot, frequency_response, nyquist_plot, …) "
                "take one system. Pass T.nominal for the nominal system, or a list such as "
                "[T.nominal, *T.sample(20)] for the nominal and 20 random members (what "
                "MATLAB's bode of a uss draws), or use T.freqresp(omega, values) at given "
                "values of the uncertain elements.")
        raise AttributeError(f"'UncertainSystem' object has no attribute {name!r}",
                             name=name, obj=self)

    def __repr__(self) -> str:
        blocks = ", ".join(
            f"{e.name}:{b.spec()}"
            for (e, _), b in zip(self._lft.elements, self.blocks, strict=True)
        )
        size = f"{self.noutputs}×{self.ninputs}, {self.nstates} states"
        return f"UncertainSystem({size}, blocks [{blocks}])"

    # -- substitution --------------------------------------------------------------------------
    def _delta_system(self, values: Mapping, normalized: bool) -> control.StateSpace:
        deltas = normalized_deltas(self._lft.elements, values, normalized=normalized)
        parts = []
        for (elem, n), d in zip(self._lft.elements, deltas, strict=True):
            if elem.kind == "full":
                parts.append(as_statespace(d, f"value of {elem.name!r}"))
                if parts[-1].shape != elem.shape:
                    raise DimensionError(
                        f"{elem.name!r} is {elem.shape}; got a value of shape {parts[-1].shape}"
                    )
                continue
            if complex(d).imag != 0:
                raise UncertaintyError(
                    f"{elem.name!r} = δ {d} is complex: a state-space system is real; use "
                    "freqresp(omega, values) to evaluate complex perturbations"
                )
            parts.append(as_statespace(np.eye(n) * complex(d).real))
        return ss_append(*parts)

    def substitute(
        self, values: Mapping | None = None, *, normalized: bool = False
    ) -> control.StateSpace:
        """The system with the named elements at ``values``; the others stay nominal.

        Parameters
        ----------
        values : mapping
            Block name -> physical value (a float for UReal, a matrix or stable system of shape
            p × m for ULTIDyn). With ``normalized=True``: name -> δ (or Δ_n).

        Returns
        -------
        StateSpace
            ``F_u(M, Δ)`` (same states as ``M`` plus those of dynamic Δ values).

        Raises
        ------
        UncertaintyError
            For unknown names, NaN values or complex values.

        Examples
        --------
        >>> k = UReal("k", 2.0, range=(1.0, 4.0))
        >>> G = k * control.tf([1], [1, 1])
        >>> [round(float(control.dcgain(G.substitute(v, normalized=n))), 12)
        ...  for v, n in (({"k": 4.0}, False), ({"k": -1.0}, True), ({}, False))]
        [4.0, 1.0, 2.0]
        """
        return lft_upper(self.M, self._delta_system(values or {}, normalized))

    def freqresp(
        self, omega, values: Mapping | None = None, *, normalized: bool = False
    ) -> np.ndarray:
        """Frequency response ``(p, m, len(omega))`` at ``values`` (default: the nominal).

        Complex (UComplex) and matrix-valued (ULTIDyn) perturbations are allowed here.

        Examples
        --------
        >>> c = UComplex("c", 1.0, 0.5)
        >>> G = c * control.tf([1], [1, 1])
        >>> complex(G.freqresp([0.0], {"c": 1.0 + 0.5j})[0, 0, 0])
        (1+0.5j)
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        Mjw = system_response(self.M, omega, method="control")
        deltas = normalized_deltas(self._lft.elements, values or {}, normalized=normalized)
        parts = []
        for (elem, _), d in zip(self._lft.elements, deltas, strict=True):
            if elem.kind == "full" and isinstance(d, control.InputOutputSystem):
                d = system_response(as_statespace(d), omega, method="control")
            parts.append(d)
        Delta = np.stack(
            [self.blocks.assemble([_at(p, k) for p in parts]) for k in range(len(omega))]
        )
        return np.moveaxis(lft_upper(Mjw, Delta), 0, -1)

    def sample_values(self, n: int, rng=None) -> list[dict]:
        """``n`` random perturbations (name -> physical value), uniformly in the normalised set.

        Reals: δ uniform in [−1, 1]. Complex: δ uniform in the unit disc. ULTIDyn: a first-order
        stable system ``ρ·bound·X·a/(s + a)`` with σ̄(X) = 1, ρ uniform in [0, 1] and the pole
        ``a`` log-uniform in [0.1, 1000] rad/s. ``rng``: a Generator or a seed (None: seed 0).

        Examples
        --------
        >>> G = UReal("k", 2.0, range=(1.0, 3.0)) * control.tf([1], [1, 1])
        >>> all(1.0 <= v["k"] <= 3.0 for v in G.sample_values(5, rng=1))
        True
        """
        rng = _rng(rng)
        if not isinstance(n, int | np.integer) or n < 1:
            raise UncertaintyError(f"n must be a positive integer; got {n!r}")
        out = []
        for _ in range(int(n)):
            values = {}
            for elem, _ in self._lft.elements:
                values[elem.name] = _sample_element(elem, rng)
            out.append(values)
        return out

    def sample(self, n: int, rng=None) -> list[control.StateSpace]:
        """``n`` random systems of the family (see :meth:`sample_values` for the distribution).

        Examples
        --------
        >>> G = UReal("k", 2.0, range=(1.0, 3.0)) * control.tf([1], [1, 1])
        >>> len(G.sample(3, rng=np.random.default_rng(0)))
        3
        """
        return [self.substitute(v) for v in self.sample_values(n, rng)]

    def grid(self, points_per_parameter) -> list[tuple[dict, control.StateSpace]]:
        """The family on a grid of the real parameters: ``[(values, system), …]``.

        Parameters
        ----------
        points_per_parameter : int or mapping of name to int
            Grid points per real block, evenly spaced in δ ∈ [−1, 1] (ends included). Complex
            and dynamic blocks stay at their nominal.

        Examples
        --------
        >>> G = UReal("k", 2.0, range=(1.0, 3.0)) * control.tf([1], [1, 1])
        >>> [v["k"] for v, _ in G.grid(3)]
        [1.0, 2.0, 3.0]
        """
        reals = [e for e, _ in self._lft.elements if e.kind == "real"]
        if not reals:
            raise UncertaintyError("grid needs at least one real parameter; this system has none")
        counts = {}
        for e in reals:
            k = (
                points_per_parameter.get(e.name, 1)
                if isinstance(points_per_parameter, Mapping)
                else points_per_parameter
            )
            if not isinstance(k, int | np.integer) or isinstance(k, bool) or k < 1:
                raise UncertaintyError(
                    f"points_per_parameter for {e.name!r} must be a positive integer; got {k!r}"
                )
            counts[e.name] = int(k)
        axes = [
            np.linspace(-1.0, 1.0, counts[e.name]) if counts[e.name] > 1 else np.zeros(1)
            for e in reals
        ]
        out = []
        for combo in np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(reals)):
            values = {e.name: e.denormalize(d) for e, d in zip(reals, combo, strict=True)}
            out.append((values, self.substitute(values)))
        return out

    # -- composition beyond the operators ------------------------------------------------------
    def feedback(self, other=1, sign: int = -1) -> UncertainSystem:
        """Closed loop ``y = self (u + sign · other y)`` (as ``control.feedback``).

        Examples
        --------
        >>> k = UReal("k", 2.0, percent=50)
        >>> T = (k * control.tf([1], [1, 0])).feedback()      # k/(s + k)
        >>> round(float(control.poles(T.substitute({"k": 3.0}))[0].real), 12)
        -3.0
        """
        if sign not in (-1, 1):
            raise UncertaintyError(f"sign must be -1 or +1; got {sign!r}")
        path = as_lft(other, "other", dynamic=True)
        return UncertainSystem._from_lft(kernel_feedback(self._lft, path, sign))

    def lower_lft(self, K) -> UncertainSystem:
        """``F_l(self, K)``: ``K`` reads the last ``K.ninputs`` outputs, drives the last inputs.

        Examples
        --------
        >>> k = UReal("k", 2.0, percent=50)
        >>> G = k * control.tf([1], [1, 1])
        >>> P = vstack(hstack(G, G), hstack(-G, -G))    # z = G(w + u), y = −G(w + u)
        >>> N = P.lower_lft(1.0)                        # u = y: z = G/(1 + G) w
        >>> N.names, round(float(control.dcgain(N.substitute({"k": 3.0}))), 12)
        (('k',), 0.75)
        """
        return UncertainSystem._from_lft(kernel_lower(self._lft, as_lft(K, "K", dynamic=True)))

    def append(self, *others) -> UncertainSystem:
        """Block-diagonal concatenation with ``others`` (inputs and outputs stacked)."""
        return append(self, *others)

    def simplify(self) -> UncertainSystem:
        """An exact, smaller realisation: redundant states and repeated δ copies removed.

        The system is the LFT of a constant matrix over ``diag(Δ, s⁻¹ I_n)``; the structured
        reduction of :func:`~robustctl.uncertain.reduce_lft` treats the integrators as one more
        repeated scalar block, so it removes uncontrollable/unobservable states and the δ copies
        that an interconnection duplicated (e.g. the same uncertain plant read through two
        different paths) together, without changing ``F_u(M, Δ)`` for any Δ. Full (ULTIDyn)
        blocks are kept whole. The states of the result are an orthonormal change of basis of
        the kept ones; when no uncertainty is left (e.g. ``G − G``) the result is a plain
        ``StateSpace``.

        Examples
        --------
        >>> k = UReal("k", 2.0, percent=10)
        >>> G = k * control.tf([1], [1, 1])
        >>> W = control.tf([1], [1, 2])
        >>> both = vstack(G, W * G)             # the plant read directly and through W
        >>> small = both.simplify()
        >>> both.nstates, both.blocks[0].rows, small.nstates, small.blocks[0].rows
        (3, 2, 2, 1)
        """
        return UncertainSystem._from_lft(kernel_simplify(self._lft))

    def reorder(self, names: Sequence[str]) -> UncertainSystem:
        """The same system with its blocks (and Δ channels) in the order ``names``.

        Examples
        --------
        >>> a, b = UReal("a", 1.0, percent=10), UReal("b", 2.0, percent=10)
        >>> G = UncertainSystem.from_matrices(-a, b, 1.0, 0.0)
        >>> G.reorder(["b", "a"]).names
        ('b', 'a')
        """
        names = list(names)
        if sorted(names) != sorted(self.names):
            raise UncertaintyError(
                f"reorder needs each block name once: {sorted(self.names)}; got {names}"
            )
        index = {nm: k for k, nm in enumerate(self.names)}
        return UncertainSystem._from_lft(kernel_reorder(self._lft, [index[nm] for nm in names]))

    def __getitem__(self, key) -> UncertainSystem:
        """Subsystem ``G[rows, cols]`` of the external channels (the Δ channels are kept)."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise DimensionError("index an uncertain system with two indices, e.g. G[0, 1:3]")
        p, m = self.shape
        rows = np.arange(p)[key[0]].reshape(-1)
        cols = np.arange(m)[key[1]].reshape(-1)
        return UncertainSystem._from_lft(index_lft(self._lft, rows, cols))


# -- helpers -------------------------------------------------------------------------------------
@cache
def _lti_attributes() -> frozenset[str]:
    """Public attribute names of python-control's LTI systems and frequency responses."""
    examples = (control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), control.tf([1.0], [1.0, 1.0]),
                control.frd([1.0], [1.0]))
    names = {n for x in examples for n in (*dir(type(x)), *vars(x))}
    return frozenset(n for n in names if not n.startswith("_"))


def _at(part, k: int):
    arr = np.asarray(part)
    return arr[k] if arr.ndim == 3 else part


def _rng(rng) -> np.random.Generator:
    if rng is None:
        return np.random.default_rng(0)
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, int | np.integer):
        return np.random.default_rng(int(rng))
    raise UncertaintyError(
        f"rng must be a numpy Generator, an integer seed or None; got {type(rng).__name__}"
    )


def _sample_element(elem, rng: np.random.Generator):
    if elem.kind == "real":
        return elem.denormalize(rng.uniform(-1.0, 1.0))
    if elem.kind == "complex":
        return elem.denormalize(np.sqrt(rng.uniform()) * np.exp(2j * np.pi * rng.uniform()))
    X = rng.standard_normal(elem.shape)
    X /= np.linalg.norm(X, 2)
    a = 10.0 ** rng.uniform(-1.0, 3.0)
    gain = rng.uniform() * elem.bound
    p, m = elem.shape
    return control.StateSpace(-a * np.eye(m), np.eye(m), a * gain * X, np.zeros((p, m)))


def _parse_blocks(blocks, names, elements: Mapping) -> list:
    if isinstance(blocks, BlockStructure):
        items = list(blocks)
    elif isinstance(blocks, Sequence) and not isinstance(blocks, str):
        items = list(blocks)
    else:
        raise UncertaintyError(
            f"blocks must be a BlockStructure or a sequence of blocks; got {blocks!r}"
        )
    names = list(names) if names is not None else None
    if names is not None and len(names) != len(items):
        raise UncertaintyError(f"names has {len(names)} entries for {len(items)} blocks")
    out = []
    for i, item in enumerate(items):
        if isinstance(item, _ELEMENT_TYPES):
            out.append((item, 1))
            continue
        if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], _ELEMENT_TYPES):
            out.append(_check_repeats(item))
            continue
        block = item if isinstance(item, Block) else BlockStructure([item])[0]
        name = names[i] if names is not None else (block.name or f"delta{i}")
        out.append(_element_for(block, name, elements.get(name)))
    return out


def _check_repeats(item) -> tuple:
    elem, n = item
    if not isinstance(n, int | np.integer) or isinstance(n, bool) or n < 1:
        raise UncertaintyError(
            f"the repeat count of {elem.name!r} must be a positive integer; got {n!r}"
        )
    if elem.kind == "full" and n != 1:
        raise UncertaintyError(f"a ULTIDyn ({elem.name!r}) cannot be repeated; got {n} repeats")
    return (elem, int(n))


def _element_for(block: Block, name: str, elem) -> tuple:
    if elem is None:
        if block.kind == "real":
            return (UReal(name, 0.0, range=(-1.0, 1.0)), block.rows)
        if block.kind == "complex":
            return (UComplex(name, 0.0, 1.0), block.rows)
        return (ULTIDyn(name, shape=(block.rows, block.cols)), 1)
    if elem.kind != block.kind or (elem.kind == "full" and elem.shape != (block.rows, block.cols)):
        raise UncertaintyError(f"block {name!r} is {block.spec()} but its element is {elem!r}")
    return (elem, block.repeats)


def _fold(systems, connection, what: str):
    if not systems:
        raise DimensionError(f"{what} needs at least one system")
    out = as_lft(systems[0], "systems[0]", dynamic=True)
    for i, s in enumerate(systems[1:], start=1):
        out = connection(out, as_lft(s, f"systems[{i}]", dynamic=True))
    return UncertainSystem._from_lft(out)


def append(*systems):
    """Block-diagonal concatenation of (uncertain) systems: inputs and outputs stacked.

    Plain LTI systems, matrices and numbers give a plain ``StateSpace``; a system that occurs
    twice keeps its own copy per block (``diag(G, G)`` needs both).

    Examples
    --------
    >>> k = UReal("k", 1.0, percent=10)
    >>> append(k, 2.0, k).blocks                 # k used twice: one block, repeated
    BlockStructure([('real', 2)])
    """
    return _fold(list(systems), append_lfts, "append")


def hstack(*systems):
    """``[G1, G2, …]``: inputs stacked, outputs summed (an operand that recurs enters once).

    Examples
    --------
    >>> G = UReal("k", 1.0, percent=10) * control.tf([1], [1, 1])
    >>> both = hstack(G, -G)                     # G · [1, −1]: G once
    >>> both.nstates, both.blocks
    (1, BlockStructure([('real', 1)]))
    """
    return _fold(list(systems), lambda a, b: stack_lfts(a, b, 1), "hstack")


def vstack(*systems):
    """``[G1; G2; …]``: the same input to each, outputs stacked (a recurring operand enters once).

    Examples
    --------
    >>> vstack(control.tf([1], [1, 1]), 2.0).D.tolist()
    [[0.0], [2.0]]
    """
    return _fold(list(systems), lambda a, b: stack_lfts(a, b, 0), "vstack")

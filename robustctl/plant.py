"""The generalized plant: ``P`` with its named signal groups, its uncertainty blocks, one partition.

A generalized plant has inputs ``(u_Δ, w, u)`` and outputs ``(y_Δ, z, y)``, in that order:

* ``u_Δ``, ``y_Δ``: the uncertainty channels, ``u_Δ = Δ y_Δ`` with ``Δ`` of the block structure
  ``blocks`` (absent when ``blocks`` is ``None``);
* ``w``, ``z``: the performance channels (exogenous inputs, errors);
* ``u``, ``y``: the ``ncon`` controls and ``nmeas`` measurements, the last inputs and outputs; a
  closed loop ``N = F_l(P, K)`` is the plant with ``ncon = nmeas = 0``
  (:meth:`GeneralizedPlant.close`).

Every synthesis and analysis routine that splits a plant does it through :func:`partition`: the
nine matrices of ``P = [A, [B1 B2]; [C1; C2], [[D11, D12], [D21, D22]]]`` with ``(u_Δ, w)`` in
``B1`` and ``(y_Δ, z)`` in ``C1`` (H∞ synthesis treats the uncertainty channels as performance
channels), as one :class:`Partition`.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, replace

import control as ct
import numpy as np

from ._validate import finite_lti
from .errors import DimensionError
from .lft import lft_lower
from .uncertain.blocks import BlockStructure

__all__ = ["GeneralizedPlant", "Partition", "as_generalized_plant", "partition"]

_GROUPS_IN = ("u_delta", "w", "u")
_GROUPS_OUT = ("y_delta", "z", "y")


@dataclass(frozen=True)
class Partition:
    """The blocks of a generalized plant split into ``(w, u)`` inputs and ``(z, y)`` outputs.

    ``w`` and ``z`` here are every input and output but the controls and measurements: with
    uncertainty channels, ``w = (u_Δ, w)`` and ``z = (y_Δ, z)``.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray
    input_labels: tuple[str, ...] = ()
    output_labels: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        return self.A.shape[0]

    def channels(self, which: str) -> str:
        """Human-readable channel list: ``"w"``, ``"u"``, ``"z"`` or ``"y"``."""
        m1, p1 = self.B1.shape[1], self.C1.shape[0]
        ins = self.input_labels or tuple(f"in[{i}]" for i in range(m1 + self.B2.shape[1]))
        outs = self.output_labels or tuple(f"out[{i}]" for i in range(p1 + self.C2.shape[0]))
        labels = {"w": ins[:m1], "u": ins[m1:], "z": outs[:p1], "y": outs[p1:]}[which]
        return f"{which} = ({', '.join(labels)})"

    def scaled(self, t: np.ndarray) -> Partition:
        """The same plant in scaled states ``x = diag(t) x_s``."""
        return replace(
            self, A=(self.A * t[None, :]) / t[:, None], B1=self.B1 / t[:, None],
            B2=self.B2 / t[:, None], C1=self.C1 * t[None, :], C2=self.C2 * t[None, :])

    @classmethod
    def combine(cls, parts: list[Partition], alpha: np.ndarray) -> Partition:
        """``Σ alpha_i parts[i]`` matrix by matrix (a point of a polytope of plants)."""
        mats = {name: np.tensordot(alpha, np.stack([getattr(p, name) for p in parts]), axes=1)
                for name in _MATRICES}
        return cls(**mats, input_labels=parts[0].input_labels,
                   output_labels=parts[0].output_labels)


_MATRICES = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")


def partition(P, nmeas: int, ncon: int) -> Partition:
    """Split ``P`` (anything with ``A, B, C, D``): the last ``nmeas`` outputs, ``ncon`` inputs.

    Examples
    --------
    >>> import control as ct
    >>> part = partition(ct.ss(-1, [[1, 2]], [[3], [4]], [[0, 1], [1, 0]]), 1, 1)
    >>> part.B2.tolist(), part.C2.tolist(), part.D12.tolist()
    ([[2.0]], [[4.0]], [[1.0]])
    """
    A, B, C, D = (np.asarray(x, dtype=float) for x in (P.A, P.B, P.C, P.D))
    m1, p1 = B.shape[1] - ncon, C.shape[0] - nmeas
    return Partition(A, B[:, :m1], B[:, m1:], C[:p1], C[p1:], D[:p1, :m1], D[:p1, m1:],
                     D[p1:, :m1], D[p1:, m1:], tuple(getattr(P, "input_labels", ())),
                     tuple(getattr(P, "output_labels", ())))


def _count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise DimensionError(f"GeneralizedPlant: {name} must be an integer >= 0, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class GeneralizedPlant:
    """A state-space generalized plant with its signal groups and uncertainty blocks.

    Parameters
    ----------
    P : control.StateSpace or control.TransferFunction
        Inputs ``(u_Δ, w, u)``, outputs ``(y_Δ, z, y)`` (see the module docstring).
    nmeas, ncon : int
        Number of measurements ``y`` (the last outputs) and controls ``u`` (the last inputs);
        0 for a closed loop.
    blocks : BlockStructure or sequence of block tuples, optional
        The uncertainty blocks, in the order of the ``u_Δ`` channels; their sizes fix how many
        of the first inputs and outputs are uncertainty channels. ``None``: none.
    name : str
        What the plant is, for messages and reports.

    Raises
    ------
    DimensionError
        ``P`` is not an LTI system or has NaN/inf coefficients; a count is not a non-negative
        integer; the blocks and counts need more channels than ``P`` has.

    Examples
    --------
    >>> import control as ct
    >>> P = ct.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[0.0], [0.5], [-1.0]],
    ...           [[0.0, 0.0, 0.5], [0.0, 0.5, 0.0], [0.0, -1.0, 0.0]])
    >>> gp = GeneralizedPlant(P, nmeas=1, ncon=1, blocks=[("complex", 1)])
    >>> gp.inputs, gp.outputs, gp.perf_shape
    ({'u_delta': slice(0, 1, None), 'w': slice(1, 2, None), 'u': slice(2, 3, None)}, \
{'y_delta': slice(0, 1, None), 'z': slice(1, 2, None), 'y': slice(2, 3, None)}, (1, 1))
    >>> N = gp.close([[-0.5]])  # u = -0.5 y
    >>> N.nmeas, N.ncon, N.blocks
    (0, 0, BlockStructure([('complex', 1)]))
    """

    P: ct.StateSpace
    nmeas: int = 0
    ncon: int = 0
    blocks: BlockStructure | None = None
    name: str = ""
    _sizes: tuple[tuple[int, int, int], tuple[int, int, int]] = field(
        init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        P = self.P
        if not isinstance(P, ct.StateSpace | ct.TransferFunction):
            raise DimensionError(
                f"GeneralizedPlant: P must be a control.StateSpace or TransferFunction, got "
                f"{type(P).__name__}")
        finite_lti("P", P)  # before tf2ss: a tf with NaN coefficients hangs SLICOT TD04AD
        if isinstance(P, ct.TransferFunction):
            object.__setattr__(self, "P", ct.tf2ss(P))
        nmeas, ncon = _count("nmeas", self.nmeas), _count("ncon", self.ncon)
        blocks = self.blocks
        if blocks is not None and not isinstance(blocks, BlockStructure):
            blocks = BlockStructure(blocks)
        n_y, n_u = blocks.m_shape if blocks is not None else (0, 0)
        nz, nw = self.P.noutputs - n_y - nmeas, self.P.ninputs - n_u - ncon
        if nz < 0 or nw < 0:
            raise DimensionError(
                f"GeneralizedPlant: P has {self.P.noutputs} outputs and {self.P.ninputs} inputs, "
                f"but the blocks {blocks!r} take {n_y} outputs (y_Δ) and {n_u} inputs (u_Δ) and "
                f"nmeas = {nmeas}, ncon = {ncon} the last ones; check the blocks and counts")
        object.__setattr__(self, "nmeas", nmeas)
        object.__setattr__(self, "ncon", ncon)
        object.__setattr__(self, "blocks", blocks)
        object.__setattr__(self, "_sizes", ((n_u, nw, ncon), (n_y, nz, nmeas)))

    # -- signal groups -------------------------------------------------------------------------
    @property
    def inputs(self) -> dict[str, slice]:
        """Input channel ranges by group: ``{"u_delta", "w", "u"}``."""
        return _groups(_GROUPS_IN, self._sizes[0])

    @property
    def outputs(self) -> dict[str, slice]:
        """Output channel ranges by group: ``{"y_delta", "z", "y"}``."""
        return _groups(_GROUPS_OUT, self._sizes[1])

    @property
    def perf_shape(self) -> tuple[int, int]:
        """``(dim w, dim z)``: the shape of the performance block (MATLAB ``mussv`` order)."""
        return self._sizes[0][1], self._sizes[1][1]

    @property
    def rp_blocks(self) -> BlockStructure:
        """The uncertainty blocks with the full complex performance block ``w ← z`` appended:
        the structure of robust-performance μ."""
        if self.blocks is None:
            raise DimensionError(
                f"rp_blocks: {self.name or 'this plant'} has no uncertainty blocks; give "
                "GeneralizedPlant(..., blocks=...)")
        return self.blocks.with_performance(*self.perf_shape)

    # -- views and operations ------------------------------------------------------------------
    def partition(self) -> Partition:
        """The nine-matrix split at the controls and measurements (``w`` includes ``u_Δ``)."""
        return partition(self.P, self.nmeas, self.ncon)

    def close(self, K) -> GeneralizedPlant:
        """``N = F_l(P, K)`` (positive feedback ``u = K y``): inputs ``(u_Δ, w)``, outputs
        ``(y_Δ, z)``, the same blocks."""
        if not (self.ncon and self.nmeas):
            raise DimensionError(
                f"GeneralizedPlant.close: {self.name or 'this plant'} has no control channels "
                f"(nmeas = {self.nmeas}, ncon = {self.ncon}): it is a closed loop already")
        return GeneralizedPlant(lft_lower(self.P, K), blocks=self.blocks, name=self.name)

    def scale_uncertainty(self, d) -> GeneralizedPlant:
        """``y_Δ -> D y_Δ``, ``u_Δ -> D⁻¹ u_Δ`` with ``D = diag(d_i I)``, one ``d_i`` per block.

        ``D`` commutes with every ``Δ`` of the structure, so ``F_u(P_D, Δ) = F_u(P, Δ)``:
        robust stability and performance (μ) are unchanged; the H∞ objective, which treats
        the Δ channels as one unstructured block, changes.
        """
        blocks = self.blocks
        if blocks is None:
            raise DimensionError(
                f"scale_uncertainty: {self.name or 'this plant'} has no uncertainty blocks; give "
                "GeneralizedPlant(..., blocks=...)")
        d = np.asarray(d, dtype=float).ravel()
        if d.size != len(blocks) or not np.all(d > 0):
            raise DimensionError(
                f"scale_uncertainty: d must hold {len(blocks)} positive scalings (one per "
                f"block of {blocks!r}), got {d!r}")
        n_y, n_u = blocks.m_shape
        P = self.P
        out_scale = np.concatenate(
            [np.repeat(d, [b.cols for b in blocks]), np.ones(P.noutputs - n_y)])
        in_scale = np.concatenate(
            [np.repeat(1.0 / d, [b.rows for b in blocks]), np.ones(P.ninputs - n_u)])
        scaled = ct.ss(P.A, P.B * in_scale, out_scale[:, None] * P.C,
                       out_scale[:, None] * P.D * in_scale, inputs=P.input_labels,
                       outputs=P.output_labels)
        return replace(self, P=scaled)


def _groups(names: tuple[str, ...], sizes: tuple[int, ...]) -> dict[str, slice]:
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return {name: slice(int(a), int(b)) for name, a, b in zip(names, edges[:-1], edges[1:],
                                                               strict=True)}


def as_generalized_plant(P, nmeas=None, ncon=None, blocks=None, *,
                         caller: str) -> GeneralizedPlant:
    """``P`` as a :class:`GeneralizedPlant`: given one, or built from the integer form.

    With a :class:`GeneralizedPlant` the counts and blocks come from it; any also passed must
    agree with it.
    """
    if isinstance(P, GeneralizedPlant):
        given = {"nmeas": (nmeas, P.nmeas), "ncon": (ncon, P.ncon)}
        for name, (value, own) in given.items():
            if value is not None and value != own:
                raise DimensionError(
                    f"{caller}: {name} = {value!r} contradicts the GeneralizedPlant's "
                    f"{name} = {own}; pass the plant alone")
        if blocks is not None and BlockStructure(blocks) != P.blocks:
            raise DimensionError(
                f"{caller}: blocks {blocks!r} contradict the GeneralizedPlant's {P.blocks!r}; "
                "pass the plant alone")
        return P
    missing = [n for n, v in (("nmeas", nmeas), ("ncon", ncon)) if v is None]
    if missing:
        raise DimensionError(
            f"{caller}: {' and '.join(missing)} missing: pass a GeneralizedPlant, or P with "
            "nmeas and ncon (the last outputs and inputs)")
    return GeneralizedPlant(P, nmeas=nmeas, ncon=ncon, blocks=blocks)

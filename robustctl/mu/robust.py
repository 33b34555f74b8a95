"""Robust stability, nominal and robust performance of ``N = F_l(P, K)``.

Channel convention (docs/conventions.md): N has inputs ``(u_Δ, w)`` and outputs ``(y_Δ, z)``;
``blocks`` are
the uncertainty blocks only (their sizes fix the Δ channels) and ``perf_shape = (rows, cols)`` is
the size of the full complex performance block Δp (``w ← z``: rows = dim w, cols = dim z).

- RS: ``μ_Δ(N11(jω)) < 1``; NP: ``σ̄(N22(jω)) < 1``; RP: ``μ_Δe(N(jω)) < 1``, ``Δe = diag(Δ, Δp)``.
- Margins are 1/peak μ: the uncertainty may grow to that fraction of its modelled size (upper
  bound: guaranteed; lower bound: a perturbation of that size destabilises / breaks performance).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .._summary import Summarized, Summary, num, values
from .._validate import finite_lti, frequencies
from ..errors import AssumptionError, DimensionError
from ..plant import GeneralizedPlant, as_generalized_plant
from ..stability import stability
from ..uncertain import BlockStructure
from .bounds import as_structure
from .sweep import MuResult, mussv

__all__ = [
    "RobustAnalysis",
    "WorstCase",
    "analysis_model",
    "check_stable",
    "closed_loop",
    "robust_analysis",
    "split_channels",
]


@dataclass(frozen=True, repr=False)
class WorstCase(Summarized):
    """A perturbation at the peak of a μ curve.

    Attributes
    ----------
    omega : float
        Frequency [rad/s] at which ``det(I − M(jω) delta) = 0``.
    delta : ndarray or None
        The uncertainty part (Σrows × Σcols), in normalised units (block norms ≤ 1 is the
        modelled set); ``σ̄ = 1/mu_lower``.
    delta_perf : ndarray or None
        The performance block part (RP only).
    values : dict
        Block name -> normalised value (float for real blocks, complex for complex scalars,
        matrix for full blocks); only for named blocks.
    physical : dict
        Block name -> physical parameter value, when the uncertain elements are known.
    mu_lower : float
        The μ lower bound this perturbation certifies.
    """

    omega: float
    delta: np.ndarray | None
    delta_perf: np.ndarray | None
    values: dict
    physical: dict
    mu_lower: float

    def _summary(self) -> Summary:
        size = "none" if self.mu_lower == 0 else num(1.0 / self.mu_lower)
        return Summary(
            "worst-case perturbation",
            f"μ lower bound {num(self.mu_lower)} at {num(self.omega, 4)} rad/s "
            f"(‖Δ‖ = {size})",
            (("normalised", values(self.values)), ("physical", values(self.physical))),
            ("delta", "delta_perf", "values", "physical"))


@dataclass(frozen=True, repr=False)
class RobustAnalysis(Summarized):
    """RS, NP and RP of a closed loop, with margins and worst-case perturbations.

    Attributes
    ----------
    rs, np, rp : MuResult
        μ_Δ(N11), σ̄(N22) (μ of one full block) and μ_Δe(N).
    margins : dict
        ``"rs"``/``"rp"``: 1/peak upper bound (guaranteed fraction of the modelled uncertainty);
        ``"rs_destabilising"``/``"rp_violating"``: 1/peak lower bound; ``"np"``: 1/peak σ̄(N22).
    worst_case : WorstCase
        The perturbation at the RP peak (lower bound).
    rs_worst_case : WorstCase
        The destabilising perturbation at the RS peak.
    statements : tuple of str
        Plain-language conclusions ("tolerates up to X % of the modelled uncertainty", …).
    """

    rs: MuResult
    np: MuResult
    rp: MuResult
    margins: dict
    worst_case: WorstCase
    rs_worst_case: WorstCase
    blocks: BlockStructure
    perf_shape: tuple[int, int]
    statements: tuple[str, ...]

    def summary(self) -> str:
        """The statements, one per line."""
        return "\n".join(self.statements)

    def _summary(self) -> Summary:
        def peak(r: MuResult) -> str:
            return (f"peak ∈ [{num(r.peak_lower)}, {num(r.peak_upper)}] at "
                    f"{num(r.omega_peak, 4)} rad/s")

        m = self.margins
        return Summary(
            "robust analysis",
            f"RS peak μ {num(self.rs.peak_upper)}, NP {num(self.np.peak_upper)}, "
            f"RP {num(self.rp.peak_upper)}",
            (("RS μ", f"{peak(self.rs)}, margin {num(m.get('rs', np.nan))}"),
             ("NP σ̄", f"{peak(self.np)}"),
             ("RP μ", f"{peak(self.rp)}, margin {num(m.get('rp', np.nan))}"),
             ("RP worst case", f"at {num(self.worst_case.omega, 4)} rad/s: "
                               f"{values(self.worst_case.physical or self.worst_case.values, 4)}"),
             *(("conclusion", s) for s in self.statements[:5])),
            ("rs", "np", "rp", "worst_case", "rs_worst_case", "margins"))


def split_channels(N, blocks: BlockStructure, perf_shape) -> tuple[int, int]:
    """(number of y_Δ outputs, number of u_Δ inputs) after checking N's size."""
    rows, cols = _perf(perf_shape)
    n_y, n_u = blocks.m_shape
    if N.noutputs != n_y + cols or N.ninputs != n_u + rows:
        raise DimensionError(
            f"N has {N.noutputs} outputs and {N.ninputs} inputs, but blocks {blocks!r} with "
            f"perf_shape={perf_shape} need outputs (y_Δ: {n_y}, z: {cols}) and inputs "
            f"(u_Δ: {n_u}, w: {rows}); perf_shape is (dim w, dim z)"
        )
    return n_y, n_u


def _perf(perf_shape) -> tuple[int, int]:
    try:
        rows, cols = (int(x) for x in perf_shape)
    except (TypeError, ValueError):
        raise DimensionError(
            f"perf_shape must be (rows, cols) = (dim w, dim z); got {perf_shape!r}"
        ) from None
    if rows < 1 or cols < 1:
        raise DimensionError(f"perf_shape must be positive; got {perf_shape!r}")
    return rows, cols


def _sub(N, rows: slice, cols: slice) -> control.StateSpace:
    return control.ss(N.A, N.B[:, cols], N.C[rows, :], N.D[rows, cols], N.dt)


def analysis_model(N, blocks, perf_shape, caller: str):
    """``(N, blocks, perf_shape)`` checked: N a StateSpace, blocks a BlockStructure.

    A :class:`~robustctl.plant.GeneralizedPlant` closed loop (no control channels) brings its
    blocks and performance shape; any also passed must agree with them.
    """
    if isinstance(N, GeneralizedPlant):
        N = as_generalized_plant(N, blocks=blocks, caller=caller)  # blocks must agree
        if N.nmeas or N.ncon:
            raise DimensionError(
                f"{caller}: N still has control channels (nmeas = {N.nmeas}, ncon = {N.ncon}); "
                "analyse the closed loop N.close(K)")
        if N.blocks is None:
            raise DimensionError(f"{caller}: the GeneralizedPlant N has no uncertainty blocks; "
                                 "give GeneralizedPlant(..., blocks=...)")
        if perf_shape is not None and _perf(perf_shape) != N.perf_shape:
            raise DimensionError(f"{caller}: perf_shape {perf_shape!r} contradicts N's "
                                 f"{N.perf_shape}; pass N alone")
        return closed_loop(N.P), N.blocks, N.perf_shape
    if blocks is None or perf_shape is None:
        raise DimensionError(f"{caller}: blocks and perf_shape are needed with a StateSpace N "
                             "(or pass a GeneralizedPlant closed loop, P.close(K))")
    return closed_loop(N), as_structure(blocks), perf_shape


def closed_loop(N) -> control.StateSpace:
    """``N`` as a StateSpace after the type and finiteness checks (before any conversion)."""
    if not isinstance(N, control.StateSpace | control.TransferFunction):
        raise DimensionError(
            f"N must be a control.StateSpace or TransferFunction (the closed loop F_l(P, K)), "
            f"got {type(N).__name__}"
        )
    finite_lti("N", N)  # before control.ss: tf -> ss of NaN data does not return (TD04AD)
    return control.ss(N)


def check_stable(N: control.StateSpace) -> None:
    """AssumptionError unless N's poles are all stable beyond rounding (robustctl.stability)."""
    verdict = stability(N)
    if verdict.stable:
        return
    remedy = (
        "a pole on the stability boundary is usually an integrator in a weight or an "
        "unstabilised plant mode: shift it to -eps in the design model, or close the loop on it"
        if verdict.n_unstable == 0
        else "stabilise the loop first (check the controller and the sign convention of F_l)"
    )
    raise AssumptionError(
        f"N = F_l(P, K) is not internally stable ({verdict.describe()}): μ-analysis of "
        f"RS/NP/RP presumes a nominally stable closed loop; {remedy}",
        assumption="nominal stability",
    )


def _worst(res: MuResult, blocks: BlockStructure, elements: dict | None, perf: bool) -> WorstCase:
    d = res.delta_peak
    if d is None:
        return WorstCase(res.omega_peak_lower, None, None, {}, {}, 0.0)
    nr, nc = blocks.delta_shape
    unc, dp = d[:nr, :nc], (d[nr:, nc:] if perf else None)
    values, physical = {}, {}
    for b, part in zip(blocks, blocks.split(unc), strict=True):
        if not b.name:
            continue
        value = part.real if b.kind == "real" else part
        values[b.name] = value
        if elements and b.name in elements:
            physical[b.name] = elements[b.name].denormalize(value)
    return WorstCase(res.omega_peak_lower, unc, dp, values, physical, res.peak_lower)


def _statements(rs: MuResult, nperf: MuResult, rp: MuResult) -> tuple[str, ...]:
    def pct(peak):
        return "any size" if peak == 0 else f"{100.0 / peak:.1f} %"

    out = [
        f"Robust stability: peak μ ∈ [{rs.peak_lower:.5g}, {rs.peak_upper:.5g}] at "
        f"{rs.omega_peak:.4g} rad/s; the loop tolerates up to {pct(rs.peak_upper)} of the "
        f"modelled uncertainty (guaranteed); a perturbation of {pct(rs.peak_lower)} destabilises "
        f"it at {rs.omega_peak_lower:.4g} rad/s.",
        f"Nominal performance: peak σ̄(N22) = {nperf.peak_upper:.5g} at {nperf.omega_peak:.4g} "
        f"rad/s ({'met' if nperf.peak_upper < 1 else 'not met'}).",
        f"Robust performance: peak μ ∈ [{rp.peak_lower:.5g}, {rp.peak_upper:.5g}] at "
        f"{rp.omega_peak:.4g} rad/s ({'met' if rp.peak_upper < 1 else 'not met'}); performance "
        f"is kept for up to {pct(rp.peak_upper)} of the modelled uncertainty.",
    ]
    return tuple(out)


def robust_analysis(
    N,
    blocks=None,
    perf_shape=None,
    omega=None,
    *,
    uncertain=None,
    refine: bool = True,
    seed: int = 0,
    verbose: bool = False,
) -> RobustAnalysis:
    """RS, NP and RP μ-analysis of ``N = F_l(P, K)``.

    Parameters
    ----------
    N : GeneralizedPlant or StateSpace
        Closed loop with inputs ``(u_Δ, w)`` and outputs ``(y_Δ, z)``; must be stable. A
        :class:`~robustctl.plant.GeneralizedPlant` (e.g. ``P.close(K)``) brings the blocks and
        the performance shape.
    blocks : BlockStructure or list of block tuples, optional
        The uncertainty blocks only; named blocks give named worst-case values. Needed with a
        StateSpace.
    perf_shape : (rows, cols), optional
        The performance block Δp: ``rows = dim w``, ``cols = dim z``. Needed with a StateSpace.
    omega : array_like, optional
        Frequency grid [rad/s]: a non-empty 1-D array of finite values ``>= 0`` (default: 200
        log-spaced points around N's poles). A discrete-time ``N`` is evaluated on the unit
        circle: frequencies in ``[0, π/dt]``, default grid ending at ``π/dt`` (see
        :func:`mussv`), and stability means poles inside the unit circle.
    uncertain : UncertainSystem, optional
        Where the blocks come from: its elements turn the worst case into physical values.
    refine, seed, verbose :
        Passed to :func:`mussv`.

    Returns
    -------
    RobustAnalysis

    Raises
    ------
    DimensionError
        N's channels do not match ``blocks`` and ``perf_shape``; N has NaN/inf coefficients;
        ``omega`` is empty, not 1-D, or has a negative, NaN or infinite frequency.
    AssumptionError
        N is not stable: an unstable pole, or a marginal one (on the stability boundary to
        working precision, :func:`robustctl.stability.stability`).

    Examples
    --------
    >>> import control
    >>> # inputs (u_Δ, w), outputs (y_Δ, z): N = [[0.5, 0.5], [0.2, 0.2]]/(s + 1)
    >>> N = control.ss([[-1.0]], [[1.0, 1.0]], [[0.5], [0.2]], [[0.0, 0.0], [0.0, 0.0]])
    >>> ra = robust_analysis(N, [("real", 1)], (1, 1), [0.0, 1.0, 10.0])
    >>> round(ra.rs.peak_upper, 6), round(ra.margins["rs"], 6), round(ra.np.peak_upper, 6)
    (0.5, 2.0, 0.2)
    >>> round(ra.rp.peak_upper, 4), round(ra.rp.peak_lower, 4)  # rank one: 0.5 + 0.2
    (0.7, 0.7)
    """
    N, bs, perf_shape = analysis_model(N, blocks, perf_shape, "robust_analysis")
    omega = None if omega is None else frequencies("omega", omega)
    n_y, n_u = split_channels(N, bs, perf_shape)
    rows, cols = _perf(perf_shape)
    check_stable(N)
    perf_block = BlockStructure([("full", rows, cols)])
    kw = {"refine": refine, "seed": seed, "verbose": verbose}
    rs = mussv(_sub(N, slice(0, n_y), slice(0, n_u)), bs, omega, **kw)
    w = rs.omega
    nperf = mussv(_sub(N, slice(n_y, None), slice(n_u, None)), perf_block, w, **kw)
    rp = mussv(N, bs.with_performance(rows, cols), w, **kw)
    elements = getattr(uncertain, "elements", None)
    margins = {
        "rs": _inv(rs.peak_upper),
        "rs_destabilising": _inv(rs.peak_lower),
        "np": _inv(nperf.peak_upper),
        "rp": _inv(rp.peak_upper),
        "rp_violating": _inv(rp.peak_lower),
    }
    return RobustAnalysis(
        rs=rs,
        np=nperf,
        rp=rp,
        margins=margins,
        worst_case=_worst(rp, bs, elements, perf=True),
        rs_worst_case=_worst(rs, bs, elements, perf=False),
        blocks=bs,
        perf_shape=(rows, cols),
        statements=_statements(rs, nperf, rp),
    )


def _inv(peak: float) -> float:
    return np.inf if peak == 0 else 1.0 / peak

"""Robustness-analysis figures: μ bounds (RS/NP/RP), D-K iteration history, Hankel SVs."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..errors import DimensionError
from ._style import FREQ_LABEL, ROLE_COLORS, figure_kind, finish, new_figure, subscript

__all__ = ["dk_history", "hsv_plot", "mu_plot"]

# mathtext (rendered by matplotlib itself): the subscripts have no Unicode characters
_KIND_TITLES = {"rs": r"robust stability $\mu_{\Delta}(N_{11})$",
                "np": r"nominal performance $\bar{\sigma}(N_{22})$",
                "rp": r"robust performance $\mu_{\Delta_e}(N)$"}
_KIND_SHORT = {"rs": "RS", "np": "NP", "rp": "RP"}


def _curve(result: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(omega, upper, lower or None) of a μ result (``omega``, ``upper``, ``lower`` attributes)."""
    try:
        w = np.asarray(result.omega, dtype=float)
        upper = np.asarray(result.upper, dtype=float)
    except AttributeError as exc:
        raise DimensionError(
            f"mu result: a {type(result).__name__} has no omega/upper arrays; pass a MuResult, a "
            "RobustAnalysis (rs, np, rp) or {design: analysis}"
        ) from exc
    lower = getattr(result, "lower", None)
    lower = None if lower is None else np.asarray(lower, dtype=float)
    if lower is not None and np.allclose(lower, upper, rtol=1e-9, atol=0.0):
        lower = None  # NP: σ̄ is exact, one curve
    return w, upper, lower


#: Legend note for the lower bound of a purely real μ problem, which is 0 at all but the critical
#: frequencies: a real Δ makes ``det(I − MΔ)`` vanish only where the phase of M allows it.
REAL_LOWER_NOTE = "0 off the critical ω: real Δ"
#: Fraction of a curve's peak upper bound below which its lower bound counts as 0.
REAL_LOWER_ZERO = 1e-3


def _purely_real(result: Any) -> bool:
    blocks = getattr(result, "blocks", None)
    try:
        kinds = [block.kind for block in blocks]
    except TypeError:  # no block structure recorded
        return False
    return bool(kinds) and all(kind == "real" for kind in kinds)


def _kinds(analysis: Any, which: Sequence[str]) -> list[tuple[str, Any]]:
    if all(hasattr(analysis, k) for k in ("rs", "np", "rp")):
        return [(k, getattr(analysis, k)) for k in which]
    return [("mu", analysis)]


def _draw_mu(ax, result: Any, *, name: str, color: str, mark_peak: bool,
             exact: str = "σ̄") -> str | None:
    """Upper bound solid, lower bound dashed; the peak marked, its value in the legend.

    The peak's value goes into the legend rather than beside the marker, where it would
    overlap the other curves of a panel. The lower bound gets no legend entry of its own (one
    entry per panel says what dashes mean, :func:`_lower_legend`). A purely real problem's
    lower bound is drawn only where it is positive (dashes with dots). Returns ``None`` when no
    lower bound was drawn, ``"real"`` when it was drawn that way, else ``"drawn"``.
    """
    w, upper, lower = _curve(result)
    prefix = f"{name}: " if name else ""
    label = f"{prefix}μ upper bound" if lower is not None else f"{prefix}{exact}"
    if mark_peak:
        k = int(np.nanargmax(upper))
        peak = float(getattr(result, "peak_upper", upper[k]))
        w_peak = float(getattr(result, "omega_peak", w[k]))
        label += f" (peak {peak:.4g} at {w_peak:.3g} rad/s)"
        ax.plot([w_peak], [peak], marker="o", color=color, linestyle="none")
    ax.semilogx(w, upper, color=color, lw=1.6, label=label)
    if lower is None:
        return None
    # below 0.1 % of the peak a value cannot be told from 0 on the linear μ axis
    zero = lower <= REAL_LOWER_ZERO * float(np.nanmax(upper))
    if _purely_real(result) and np.any(zero & (upper > 0.0)):
        ax.semilogx(w, np.where(zero, np.nan, lower), color=color, lw=1.0, linestyle="--",
                    marker=".", markersize=3.0)
        return "real"
    ax.semilogx(w, lower, color=color, lw=1.0, linestyle="--")
    return "drawn"


def _lower_legend(ax, drawn: Sequence[str | None]) -> None:
    """One legend entry for the dashed lower bounds of a panel (with the real-μ note)."""
    if not any(drawn):
        return
    note = f" ({REAL_LOWER_NOTE})" if "real" in drawn else ""
    ax.plot([], [], color="0.35", lw=1.0, linestyle="--", label=f"dashed: μ lower bound{note}")


def _unit_line(ax) -> None:
    ax.axhline(1.0, color=ROLE_COLORS["limit"], lw=1.0, linestyle=":", label="1 (limit)")


@figure_kind("mu_plot")
def mu_plot(
    analysis: Any,
    *,
    design: str = "",
    which: Sequence[str] = ("rs", "np", "rp"),
    title: str = "",
    mark_peaks: bool = True,
) -> Figure:
    """μ upper (solid) and lower (dashed) bounds against frequency, the unit line, peaks marked.

    Legends name the curve (``"RP H∞: μ upper bound"``, with a mapping of designs
    ``"<design>: μ upper bound"``) and carry each marked peak's value and frequency; one entry
    per panel explains the dashed lower bounds.

    Parameters
    ----------
    analysis : RobustAnalysis, MuResult or ``{design: analysis}``
        Read by attributes: a robust analysis has ``rs``, ``np``, ``rp`` (each with ``omega``,
        ``upper``, ``lower``, optionally ``peak_upper`` and ``omega_peak``); a single μ result has
        ``omega``, ``upper``, ``lower``. One analysis: one panel with RS, NP and RP. A mapping of
        designs: one panel per kind with the designs overlaid.
    design : str
        Design name for the legend (single analysis).
    which : sequence of {"rs", "np", "rp"}
        The kinds to draw.
    title : str
        Figure title.
    mark_peaks : bool
        Mark and label each curve's peak of the upper bound.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> import numpy as np
    >>> w = np.logspace(-1, 2, 50)
    >>> mu = NS(omega=w, upper=1 / (1 + w), lower=0.9 / (1 + w))
    >>> fig = mu_plot(NS(rs=mu, np=NS(omega=w, upper=0.5 + 0 * w, lower=0.5 + 0 * w), rp=mu))
    >>> fig.axes[0].get_ylabel()
    'μ, σ̄'
    """
    unknown = set(which) - set(_KIND_TITLES)
    if unknown:
        raise DimensionError(f"which: unknown kinds {sorted(unknown)}; use 'rs', 'np', 'rp'")
    if isinstance(analysis, Mapping):
        return _mu_designs(analysis, which, title, mark_peaks)
    fig, axes = new_figure()
    ax = axes[0, 0]
    drawn: list[str | None] = []
    for kind, result in _kinds(analysis, which):
        name = f"{_KIND_SHORT[kind]} {design}".strip() if kind in _KIND_SHORT else design
        drawn.append(_draw_mu(ax, result, name=name, color=ROLE_COLORS.get(kind, "C0"),
                              mark_peak=mark_peaks))
    _lower_legend(ax, drawn)
    _unit_line(ax)
    ax.margins(y=0.12)  # head room for the peak labels
    finish(ax, xlabel=FREQ_LABEL, ylabel="μ, σ̄", title=title, logx=True)
    return fig


def _mu_designs(analyses: Mapping[str, Any], which: Sequence[str], title: str,
                mark_peaks: bool) -> Figure:
    fig, axes = new_figure(len(which), 1, sharex=True)
    single = len(which) == 1  # one panel: the figure title (if any) replaces the kind's title
    for row, kind in enumerate(which):
        ax = axes[row, 0]
        drawn: list[str | None] = []
        for k, (design, analysis) in enumerate(analyses.items()):
            result = getattr(analysis, kind)
            drawn.append(_draw_mu(ax, result, name=str(design), color=f"C{k}",
                                  mark_peak=mark_peaks))
        _lower_legend(ax, drawn)
        _unit_line(ax)
        ax.margins(y=0.12)
        head = (title or _KIND_TITLES[kind]) if single else _KIND_TITLES[kind]
        finish(ax, ylabel="μ" if kind != "np" else "σ̄", title=head, logx=True)
    axes[-1, 0].set_xlabel(FREQ_LABEL)
    if title and not single:
        fig.suptitle(title)
    return fig


def _iterations(history: Any) -> list[Any]:
    items = list(getattr(history, "iterations", history))
    if not items:
        raise DimensionError("history: no D-K iterations to plot")
    return items


def _field(item: Any, name: str) -> float:
    value = item.get(name) if isinstance(item, Mapping) else getattr(item, name, None)
    return np.nan if value is None else float(value)


@figure_kind("dk_history")
def dk_history(history: Any, *, design: str = "μ-synthesis", title: str = "") -> Figure:
    """D-K iteration history: γ and peak μ bounds per iteration, and the orders.

    ``history`` is a DKResult (``iterations``) or a sequence of iteration records with
    ``index``, ``gamma``, ``peak_mu_upper``, ``peak_mu_lower``, ``controller_order``,
    ``dscale_order`` (attributes or dict keys).

    Examples
    --------
    >>> its = [dict(index=i, gamma=2 - 0.3 * i, peak_mu_upper=1.9 - 0.3 * i,
    ...             peak_mu_lower=1.7 - 0.3 * i, controller_order=5 + 2 * i, dscale_order=2 * i)
    ...        for i in range(1, 4)]
    >>> len(dk_history(its).axes)
    2
    """
    items = _iterations(history)
    index = [_field(it, "index") for it in items]
    fig, axes = new_figure(2, 1, sharex=True, figsize=(7.0, 5.6))
    ax = axes[0, 0]
    ax.plot(index, [_field(it, "gamma") for it in items], "s-", label=f"γ achieved ({design})")
    ax.plot(index, [_field(it, "peak_mu_upper") for it in items], "o-", color=ROLE_COLORS["rp"],
            label="peak μ upper")
    ax.plot(index, [_field(it, "peak_mu_lower") for it in items], "v--", color=ROLE_COLORS["rp"],
            label="peak μ lower")
    _unit_line(ax)
    values = np.array([_field(it, f) for it in items for f in ("gamma", "peak_mu_upper")])
    values = values[np.isfinite(values) & (values > 0)]
    if values.size and values.max() > 10.0 * values.min():  # e.g. a large first γ
        ax.set_yscale("log")
    finish(ax, ylabel="γ, peak μ", title=title or "D-K iteration")
    ax = axes[1, 0]
    ax.plot(index, [_field(it, "controller_order") for it in items], "s-", label="controller")
    ax.plot(index, [_field(it, "dscale_order") for it in items], "o--", label="D-scales (total)")
    finish(ax, xlabel="Iteration", ylabel="Order [states]")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.yaxis.get_major_locator().set_params(integer=True)
    return fig


@figure_kind("hsv_plot")
def hsv_plot(hsv: Any, *, kept: int | None = None, design: str = "", title: str = "") -> Figure:
    """Hankel singular values (log scale), with the retained order marked.

    ``hsv`` is an array or an object with ``hsv`` (and ``order``, used when ``kept`` is None),
    e.g. a Reduction.

    Examples
    --------
    >>> fig = hsv_plot([2.87, 0.286, 0.174, 0.119, 0.0061], kept=4)
    >>> fig.axes[0].get_yscale()
    'log'
    """
    values = np.asarray(getattr(hsv, "hsv", hsv), dtype=float).ravel()
    if kept is None:
        kept = getattr(hsv, "order", None)
    if values.size == 0:
        raise DimensionError("hsv: no Hankel singular values to plot")
    fig, axes = new_figure()
    ax = axes[0, 0]
    n = np.arange(1, values.size + 1)
    colors = ["tab:blue" if kept is None or i <= kept else "0.65" for i in n]
    ax.bar(n, np.maximum(values, np.finfo(float).tiny), color=colors,
           label=f"σ{subscript('i')} {design}".strip())
    ax.set_yscale("log")
    if kept is not None:
        ax.axvline(kept + 0.5, color=ROLE_COLORS["limit"], linestyle=":",
                   label=f"order {kept} kept")
    finish(ax, xlabel="State index i", ylabel=f"Hankel singular value σ{subscript('i')}",
           title=title)
    ax.xaxis.get_major_locator().set_params(integer=True)
    return fig

"""Frequency-domain figures: Bode (MIMO grid), singular values, families, |S| vs 1/|Wp|."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..errors import DimensionError
from ._style import (
    FREQ_LABEL,
    MAG_DB_LABEL,
    PHASE_LABEL,
    ROLE_COLORS,
    db,
    default_omega,
    figure_kind,
    finish,
    frequency_response,
    named,
    new_figure,
    set_db_limits,
    subscript,
)

__all__ = ["bode", "family_bode", "sigma", "weight_vs_sensitivity"]


def _omega_for(systems: Iterable[Any], omega: Any) -> np.ndarray:
    return default_omega(list(systems)) if omega is None else np.asarray(omega, dtype=float)


def _phase_deg(resp: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(resp), axis=-1))


def _channel_names(names: Sequence[str] | None, count: int, stem: str) -> list[str]:
    if names is None:
        return [f"{stem}{i + 1}" for i in range(count)]
    if len(names) != count:
        raise DimensionError(f"{stem}put names: got {len(names)} names for {count} channels")
    return list(names)


@figure_kind("bode")
def bode(
    systems: Any,
    omega: Any = None,
    *,
    labels: Iterable[str] | None = None,
    title: str = "",
    input_names: Sequence[str] | None = None,
    output_names: Sequence[str] | None = None,
    phase: bool = True,
) -> Figure:
    """Bode diagram: magnitude [dB] (and phase [deg]) against log frequency, one panel per channel.

    A MIMO system gets a grid: one column per input, a magnitude row (and a phase row) per output.

    Parameters
    ----------
    systems : system, sequence of systems or ``{design: system}``
        python-control LTI systems, FRDs or ``(omega, H)`` pairs (all with the same channels).
    omega : array_like, optional
        Frequencies [rad/s]; default: two decades around the poles.
    labels : iterable of str, optional
        Legend entries (default: the mapping's keys).
    title : str
        Figure title.
    input_names, output_names : sequence of str, optional
        Channel names used in the panel titles.
    phase : bool
        Draw the phase rows.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import control
    >>> fig = bode({"plant": control.tf([1], [1, 1])}, title="G")
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['Magnitude [dB]', 'Phase [deg]']
    """
    pairs = named(systems, labels)
    w = _omega_for((s for _, s in pairs), omega)
    responses = [(label, *frequency_response(s, w)) for label, s in pairs]
    p, m = responses[0][2].shape[:2]
    if any(r.shape[:2] != (p, m) for _, _, r in responses):
        raise DimensionError("systems: all systems in one Bode plot must have the same channels")
    outs = _channel_names(output_names, p, "out")
    ins = _channel_names(input_names, m, "in")
    rows = 2 * p if phase else p
    fig, axes = new_figure(rows, m, sharex=True)
    for label, wk, resp in responses:
        for i in range(p):
            for j in range(m):
                mag_ax = axes[2 * i if phase else i, j]
                line = mag_ax.semilogx(wk, db(resp[i, j]), label=label or None)[0]
                if phase:
                    axes[2 * i + 1, j].semilogx(wk, _phase_deg(resp[i, j]), color=line.get_color())
    for i in range(p):
        for j in range(m):
            r = 2 * i if phase else i
            head = f"{ins[j]} → {outs[i]}" if p * m > 1 else ""
            finish(axes[r, j], ylabel=MAG_DB_LABEL, title=head, logx=True, legend=(i, j) == (0, 0))
            set_db_limits(axes[r, j])
            if phase:
                finish(axes[r + 1, j], ylabel=PHASE_LABEL, logx=True, legend=False)
    for ax in axes[-1]:
        ax.set_xlabel(FREQ_LABEL)
    if title:
        fig.suptitle(title)
    return fig


@figure_kind("sigma")
def sigma(
    systems: Any,
    omega: Any = None,
    *,
    labels: Iterable[str] | None = None,
    title: str = "",
) -> Figure:
    """Singular values σᵢ(H(jω)) [dB] against log frequency; σ̄ solid, the others dashed.

    The y axis spans :data:`~robustctl.plotting._style.DB_RANGE` below the highest curve at
    most, so that singular values that are zero up to round-off do not set the scale.

    Examples
    --------
    >>> import control
    >>> fig = sigma(control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0]], [[0, 0], [0, 0]]))
    >>> len(fig.axes[0].get_lines())  # min(p, m) = 2 singular values
    2
    """
    pairs = named(systems, labels)
    w = _omega_for((s for _, s in pairs), omega)
    fig, axes = new_figure()
    ax = axes[0, 0]
    for label, s in pairs:
        wk, resp = frequency_response(s, w)
        sv = np.linalg.svd(np.moveaxis(resp, -1, 0), compute_uv=False)  # (N, min(p, m))
        name = f"σ̄ {label}".strip() if label else "σ̄"
        line = ax.semilogx(wk, db(sv[:, 0]), label=name)[0]
        for k in range(1, sv.shape[1]):
            ax.semilogx(wk, db(sv[:, k]), color=line.get_color(), linestyle="--",
                        label=f"σ{subscript(k + 1)} {label}".strip() if k == 1 else None)
    set_db_limits(ax)
    bottom = ax.get_ylim()[0]
    for line in ax.get_lines():  # say so in the legend when a named curve is all off the axis
        ydata = np.asarray(line.get_ydata(), dtype=float)
        if not line.get_label().startswith("_") and not np.any(ydata >= bottom):
            line.set_label(f"{line.get_label()}: below {bottom:.0f} dB".replace("-", "−"))
    finish(ax, xlabel=FREQ_LABEL, ylabel="Singular values [dB]", title=title, logx=True)
    return fig


def _members(family: Any) -> list[Any]:
    """Systems of a family: a sequence of systems or of ``(parameters, system)`` pairs."""
    members = list(family)
    return [m[1] if isinstance(m, tuple) and len(m) == 2 and isinstance(m[0], dict) else m
            for m in members]


@figure_kind("family_bode")
def family_bode(
    family: Any,
    omega: Any = None,
    *,
    nominal: Any = None,
    output: int = 0,
    input: int = 0,
    title: str = "",
    label: str = "perturbed",
    nominal_label: str = "nominal",
    phase: bool = True,
) -> Figure:
    """Bode diagram of a perturbed family (thin grey) with its nominal member (bold).

    ``family`` is a sequence of systems or of ``(parameters, system)`` pairs (as returned by
    ``UncertainSystem.grid``), or ``{design: family}`` to overlay several families in colour
    (e.g. the open loop and the closed loop of two designs). One channel (output, input) is drawn.

    Examples
    --------
    >>> import control
    >>> fam = [control.tf([1], [1, a]) for a in (0.5, 1.0, 2.0)]
    >>> fig = family_bode(fam, nominal=control.tf([1], [1, 1]), title="plant family")
    >>> fig.axes[0].get_legend().get_texts()[0].get_text()
    'perturbed (3 members)'
    """
    families = list(family.items()) if isinstance(family, dict) else [(label, family)]
    members = {name: _members(f) for name, f in families}
    w = _omega_for([s for ms in members.values() for s in ms] + [nominal] * (nominal is not None),
                   omega)
    fig, axes = new_figure(2 if phase else 1, 1, sharex=True)
    colored = len(families) > 1
    for k, (name, systems) in enumerate(members.items()):
        color = f"C{k}" if colored else ROLE_COLORS["member"]
        for n, s in enumerate(systems):
            wk, resp = frequency_response(s, w)
            text = f"{name} ({len(systems)} members)" if n == 0 else None
            axes[0, 0].semilogx(wk, db(resp[output, input]), color=color, lw=0.8, label=text)
            if phase:
                axes[1, 0].semilogx(wk, _phase_deg(resp[output, input]), color=color, lw=0.8)
    if nominal is not None:
        wk, resp = frequency_response(nominal, w)
        axes[0, 0].semilogx(wk, db(resp[output, input]), color=ROLE_COLORS["nominal"], lw=2.0,
                            label=nominal_label)
        if phase:
            axes[1, 0].semilogx(wk, _phase_deg(resp[output, input]), color="black", lw=2.0)
    finish(axes[0, 0], ylabel=MAG_DB_LABEL, title=title, logx=True)
    set_db_limits(axes[0, 0])
    if phase:
        finish(axes[1, 0], ylabel=PHASE_LABEL, logx=True, legend=False)
    axes[-1, 0].set_xlabel(FREQ_LABEL)
    return fig


@figure_kind("weight_vs_sensitivity")
def weight_vs_sensitivity(
    sensitivity: Any,
    weight: Any,
    omega: Any = None,
    *,
    labels: Iterable[str] | None = None,
    complementary: Any = None,
    title: str = "",
) -> Figure:
    """``|S(jω)|`` of one or several designs against the bound ``1/|Wp(jω)|`` (both in dB).

    ``complementary`` optionally adds ``|T(jω)|`` (single system or ``{design: T}``) dashed.
    Nominal performance holds where every ``|S|`` stays below ``1/|Wp|``.

    Examples
    --------
    >>> import control
    >>> s = control.tf("s")
    >>> fig = weight_vs_sensitivity({"design 1": s / (s + 10)}, (s / 1.5 + 10) / (s + 1e-3))
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['|S| design 1', '1/|Wp|']
    """
    pairs = named(sensitivity, labels)
    w = _omega_for([s for _, s in pairs] + [weight], omega)
    fig, axes = new_figure()
    ax = axes[0, 0]
    for label, s in pairs:
        wk, resp = frequency_response(s, w)
        ax.semilogx(wk, db(resp[0, 0]), label=f"|S| {label}".strip())
    if complementary is not None:
        for k, (label, t) in enumerate(named(complementary, default="")):
            wk, resp = frequency_response(t, w)
            ax.semilogx(wk, db(resp[0, 0]), linestyle="--", color=f"C{k}",
                        label=f"|T| {label}".strip())
    wk, resp = frequency_response(weight, w)
    with np.errstate(divide="ignore"):
        ax.semilogx(wk, -db(resp[0, 0]), color=ROLE_COLORS["bound"], lw=2.0, linestyle=":",
                    label="1/|Wp|")
    finish(ax, xlabel=FREQ_LABEL, ylabel=MAG_DB_LABEL, title=title, logx=True)
    set_db_limits(ax)
    return fig

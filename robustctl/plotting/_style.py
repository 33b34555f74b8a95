"""The one style of robustctl figures, and access to frequency responses.

Figures are built with matplotlib's object-oriented API (:class:`matplotlib.figure.Figure`, no
pyplot state), so they work under any backend, including Agg on a headless machine, and are never
shown. A response is read from a python-control StateSpace or TransferFunction (through
:func:`robustctl.frequency.system_response`), an object with ``omega`` and ``fresp`` (an FRD, duck
typed), or a plain ``(omega, H)`` pair with ``H`` of shape (N,) or (p, m, N).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..errors import DimensionError
from ..frequency import log_grid, system_response

__all__ = [
    "DB_RANGE",
    "FIGURE_KIND_PREFIX",
    "FREQ_LABEL",
    "TIME_LABEL",
    "db",
    "db_limits",
    "default_omega",
    "figure_kind",
    "finish",
    "frequency_response",
    "named",
    "new_figure",
    "set_db_limits",
    "subscript",
]

FREQ_LABEL = "Frequency ω [rad/s]"
TIME_LABEL = "Time t [s]"
MAG_DB_LABEL = "Magnitude [dB]"
PHASE_LABEL = "Phase [deg]"
FIGSIZE = (7.0, 4.4)
#: Colours by role, so that RS / NP / RP and nominal / perturbed look the same in every figure.
ROLE_COLORS = {"rs": "tab:blue", "np": "tab:green", "rp": "tab:red", "nominal": "black",
               "member": "0.6", "bound": "tab:purple", "limit": "0.25"}


#: Figures made here carry ``gid = FIGURE_KIND_PREFIX + <function name>`` (``Figure.get_gid()``),
#: so that a report can tell which kinds of figure it contains.
FIGURE_KIND_PREFIX = "robustctl.plotting."


def figure_kind(name: str) -> Callable[[Callable[..., Figure]], Callable[..., Figure]]:
    """Decorator: tag the returned Figure with its kind (unless the function tagged it itself)."""

    def decorate(function: Callable[..., Figure]) -> Callable[..., Figure]:
        @functools.wraps(function)
        def tagged(*args: Any, **kwargs: Any) -> Figure:
            fig = function(*args, **kwargs)
            if fig.get_gid() is None:
                fig.set_gid(FIGURE_KIND_PREFIX + name)
            return fig

        return tagged

    return decorate


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=None, sharex: bool | str = False,
               squeeze: bool = False) -> tuple[Figure, Any]:
    """A constrained-layout Figure and its axes (a 2-D array unless ``squeeze``)."""
    if figsize is None:
        figsize = (FIGSIZE[0] * max(1.0, 0.75 * ncols), FIGSIZE[1] * max(1.0, 0.6 * nrows))
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=squeeze)
    return fig, axes


def finish(ax, *, xlabel: str | None = None, ylabel: str | None = None, title: str = "",
           legend: bool = True, logx: bool = False) -> None:
    """Common axis style: grid, labels, optional log-x, and a legend if anything is named."""
    if logx:
        ax.set_xscale("log")
    ax.grid(True, which="major", alpha=0.45)
    ax.grid(True, which="minor", alpha=0.15)
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small", loc="best")


def db(values: np.ndarray) -> np.ndarray:
    """20·log10 of the magnitude; exact zeros map to −inf without a warning."""
    mag = np.abs(values)
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(mag)


#: Dynamic range [dB] of a magnitude axis below its highest curve: eight decades. Below that, a
#: response is zero for any reading of the figure, and the singular values or rolled-off gains of
#: badly conditioned realizations sink into round-off noise (seen at 250–350 dB below the peak).
DB_RANGE = 160.0


def db_limits(values: Iterable[Any], *, dynamic_range: float = DB_RANGE,
              pad: float = 0.05) -> tuple[float, float] | None:
    """y-limits [dB] for curves in dB: their finite range, cut ``dynamic_range`` below the top.

    ``pad`` adds that fraction of the span at both ends. ``None`` when no value is finite.

    Examples
    --------
    >>> db_limits([[35.0, 0.0, -90.0], [-350.0, -280.0]], pad=0.0)
    (-125.0, 35.0)
    >>> db_limits([[10.0, -20.0]], pad=0.0)
    (-20.0, 10.0)
    """
    finite = [np.asarray(v, dtype=float).ravel() for v in values]
    data = np.concatenate([v[np.isfinite(v)] for v in finite] + [np.zeros(0)])
    if data.size == 0:
        return None
    top = float(data.max())
    bottom = max(float(data.min()), top - float(dynamic_range))
    span = top - bottom if top > bottom else 1.0
    return bottom - pad * span, top + pad * span


def set_db_limits(ax, *, dynamic_range: float = DB_RANGE) -> None:
    """Set the y-limits of a dB axis from its lines with :func:`db_limits` (no-op if empty)."""
    limits = db_limits((line.get_ydata() for line in ax.get_lines()),
                       dynamic_range=dynamic_range)
    if limits is not None:
        ax.set_ylim(*limits)


_SUBSCRIPT_DIGITS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def subscript(index: int | str) -> str:
    """Unicode subscript of an index for figure text (``subscript(12)`` → ``'₁₂'``; ``i`` → ``ᵢ``).

    Examples
    --------
    >>> "σ" + subscript(2), "σ" + subscript("i")
    ('σ₂', 'σᵢ')
    """
    return str(index).translate(_SUBSCRIPT_DIGITS).replace("i", "ᵢ")


def _is_data_pair(obj: Any) -> bool:
    return (
        isinstance(obj, tuple)
        and len(obj) == 2
        and not hasattr(obj[0], "ninputs")
        and np.ndim(obj[0]) == 1
        and np.ndim(obj[1]) in (1, 3)
    )


def is_single_response(obj: Any) -> bool:
    """Whether ``obj`` is one system/response (as opposed to a collection of them)."""
    return _is_data_pair(obj) or hasattr(obj, "ninputs") or hasattr(obj, "fresp")


def named(
    items: Any, labels: Iterable[str] | None = None, *, default: str = ""
) -> list[tuple[str, Any]]:
    """Normalise one item, a sequence or a ``{label: item}`` mapping to ``[(label, item), ...]``."""
    if isinstance(items, Mapping):
        pairs = [(str(k), v) for k, v in items.items()]
    elif is_single_response(items) or not isinstance(items, list | tuple):
        pairs = [(default, items)]
    else:
        pairs = [(f"{default} {i + 1}".strip(), v) for i, v in enumerate(items)]
    if labels is not None:
        labels = list(labels)
        if len(labels) != len(pairs):
            raise DimensionError(
                f"labels: got {len(labels)} labels for {len(pairs)} items; give one label per item"
            )
        pairs = [(lab, v) for lab, (_, v) in zip(labels, pairs, strict=True)]
    return pairs


def _poles(sys: Any) -> np.ndarray:
    try:
        return np.atleast_1d(np.asarray(sys.poles(), dtype=complex))
    except (AttributeError, TypeError, ValueError):
        return np.zeros(0, dtype=complex)


def default_omega(systems: Iterable[Any]) -> np.ndarray:
    """400 points, whole decades two beyond the systems' nonzero poles, within 1e-4..1e7 rad/s."""
    mags = [np.abs(_poles(s)) for s in systems if hasattr(s, "ninputs")]
    return log_grid(np.concatenate([np.zeros(0), *mags]), margin=2, points=400,
                    whole_decades=True, clamp=(-4.0, 7.0), tiny=1e-8, default=(1.0, 10.0))


def frequency_response(sys: Any, omega: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """``(omega, H)`` with ``H`` of shape (p, m, N): the response of ``sys`` at ``j·omega``."""
    if _is_data_pair(sys):
        w, resp = np.asarray(sys[0], dtype=float), np.asarray(sys[1], dtype=complex)
        resp = resp.reshape(1, 1, -1) if resp.ndim == 1 else resp
    elif hasattr(sys, "fresp") and hasattr(sys, "omega"):
        w, resp = np.asarray(sys.omega, dtype=float), np.asarray(sys.fresp, dtype=complex)
        resp = resp.reshape(1, 1, -1) if resp.ndim == 1 else resp
    elif hasattr(sys, "ninputs") and callable(sys):
        w = default_omega([sys]) if omega is None else np.asarray(omega, dtype=float)
        # python-control's evaluation: it takes improper transfer functions too, and drawing
        # needs no more accuracy than it gives on badly conditioned realizations
        resp = np.moveaxis(system_response(sys, w, method="control"), 0, -1)
    else:
        raise DimensionError(
            f"system: cannot read a frequency response from a {type(sys).__name__}; pass a "
            "python-control LTI system, an FRD (omega, fresp) or a pair (omega, H)"
        )
    if resp.shape[-1] != w.size:
        raise DimensionError(
            f"system: response has {resp.shape[-1]} frequency points but omega has {w.size}"
        )
    return w, resp

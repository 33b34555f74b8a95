"""The design plant shared by :func:`~robustctl.hinf.hinfsyn` and :func:`~robustctl.hinf.h2syn`.

Both syntheses take the same generalized plant (``(w, u)`` inputs, ``(z, y)`` outputs, the last
``nmeas`` outputs and ``ncon`` inputs measured and controlled), need the same assumptions A1–A4
(:mod:`robustctl.hinf.assumptions`) and offer the same ``regularize=eps`` repair, so the checks
and the repair are written here once.
"""

from __future__ import annotations

import logging
import numbers
from dataclasses import dataclass

import control as ct
import numpy as np

from .._validate import finite_lti
from ..errors import DimensionError
from ..plant import Partition, partition
from ..progress import log_progress
from .assumptions import HinfAssumptions, check_assumptions, raise_for

_log = logging.getLogger("robustctl.hinf")

__all__ = ["DesignPlant", "as_state_space", "check_counts", "check_regularize", "design_plant"]


@dataclass(frozen=True)
class DesignPlant:
    """The plant a synthesis designs on, with its partition, A1–A4 and what was changed."""

    P: ct.StateSpace
    part: Partition
    assumptions: HinfAssumptions
    regularization: str


def as_state_space(P, caller: str, *, discrete_ok: bool = False) -> ct.StateSpace:
    """``P`` as a StateSpace with finite data, or :class:`DimensionError`; continuous time
    unless ``discrete_ok``."""
    if not isinstance(P, ct.StateSpace | ct.TransferFunction):
        raise DimensionError(f"{caller}: P must be a control.StateSpace, got {type(P).__name__}")
    finite_lti("P", P)  # before tf2ss: a tf with NaN coefficients hangs SLICOT TD04AD
    if not discrete_ok and not ct.isctime(P, strict=False):
        raise DimensionError(f"{caller}: P must be continuous time, got dt = {P.dt!r}; "
                             "convert with control.d2c (hinfsyn designs on discrete plants)")
    return ct.tf2ss(P) if isinstance(P, ct.TransferFunction) else P


def check_counts(P: ct.StateSpace, nmeas, ncon, caller: str) -> None:
    for name, value, total in (("nmeas", nmeas, P.noutputs), ("ncon", ncon, P.ninputs)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise DimensionError(f"{caller}: {name} must be an int, got {value!r}")
        if not 1 <= value < total:
            raise DimensionError(f"{caller}: {name} = {value} must be in 1..{total - 1} (P has "
                                 f"{total} {'outputs' if name == 'nmeas' else 'inputs'}; the "
                                 "last ones are the measured/control channels)")


def check_regularize(regularize, caller: str) -> None:
    if regularize is not None and not (isinstance(regularize, numbers.Real) and regularize > 0):
        raise DimensionError(f"{caller}: regularize must be None or a float eps > 0, got "
                             f"{regularize!r}")


def _regularized(P: ct.StateSpace, nmeas: int, ncon: int, eps: float, a: HinfAssumptions):
    """The design plant for ``regularize=eps`` and a sentence saying what changed."""
    A, B, C, D = (np.array(x, dtype=float) for x in (P.A, P.B, P.C, P.D))
    notes = []
    if not (a.a1 and a.a3 and a.a4):
        # P(s + eps): every pole and every invariant zero of P12, P21 moves left by eps
        A = A - eps * np.eye(A.shape[0])
        notes.append(f"designed on P(s + {eps:g}) (all poles and zeros shifted by -{eps:g})")
    m, p = B.shape[1], C.shape[0]
    if a.rank_d12 < ncon:  # extra error z_eps = eps * u, placed before the measurements
        C = np.vstack([C[: p - nmeas], np.zeros((ncon, A.shape[0])), C[p - nmeas:]])
        extra = np.hstack([np.zeros((ncon, m - ncon)), eps * np.eye(ncon)])
        D = np.vstack([D[: p - nmeas], extra, D[p - nmeas:]])
        notes.append(f"added the error channel {eps:g}·u (D12 was rank deficient)")
        p += ncon
    if a.rank_d21 < nmeas:  # extra disturbance w_eps entering the measurements as eps * w_eps
        B = np.hstack([B[:, : m - ncon], np.zeros((A.shape[0], nmeas)), B[:, m - ncon:]])
        extra = np.vstack([np.zeros((p - nmeas, nmeas)), eps * np.eye(nmeas)])
        D = np.hstack([D[:, : m - ncon], extra, D[:, m - ncon:]])
        notes.append(f"added the measurement noise {eps:g}·n (D21 was rank deficient)")
    return ct.ss(A, B, C, D), "; ".join(notes)


def design_plant(P: ct.StateSpace, nmeas: int, ncon: int, *, regularize: float | None,
                 verbose: bool, caller: str) -> DesignPlant:
    """Partition ``P``, compute A1–A4, regularize if asked, raise for what still fails."""
    part = partition(P, nmeas, ncon)
    assumptions = check_assumptions(part)
    notes: list[str] = []
    # two passes: A3/A4 are only evaluated once A2 holds, so fixing A2 can reveal them
    for _ in range(2):
        if regularize is None or assumptions.holds:
            break
        P, change = _regularized(P, nmeas, ncon, float(regularize), assumptions)
        part = partition(P, nmeas, ncon)
        assumptions = check_assumptions(part)
        notes.append(change)
        log_progress(_log, f"{caller}: regularized: {change}", verbose=verbose)
    raise_for(part, assumptions)
    return DesignPlant(P, part, assumptions, "; ".join(notes))

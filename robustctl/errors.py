"""Exception classes of robustctl (docs/conventions.md §Errors).

Every message says what was wrong, with which argument and value, and what to do about it.
"""

from __future__ import annotations

__all__ = [
    "AssumptionError",
    "BackendMissing",
    "DimensionError",
    "InfeasibleError",
    "InvalidOptionError",
    "RobotModelError",
    "RobustCtlError",
    "SolverError",
    "UncertainSystemError",
    "UncertaintyError",
]


class RobustCtlError(Exception):
    """Base class of every error raised by robustctl."""


class DimensionError(RobustCtlError, ValueError):
    """An argument has the wrong shape, size or channel count."""


class AssumptionError(RobustCtlError):
    """A standard H-infinity assumption (A1-A4) fails for the generalized plant.

    Attributes
    ----------
    assumption : str
        The failing assumption, e.g. ``"A3"``.
    """

    def __init__(self, message: str, *, assumption: str = "") -> None:
        super().__init__(message)
        self.assumption = assumption


class InfeasibleError(RobustCtlError):
    """A γ level or an LMI system is infeasible.

    Attributes
    ----------
    status : str
        The solver's status (or a description of the failing test).
    best : float | None
        The best value found before giving up, when there is one (e.g. the best γ).
    """

    def __init__(self, message: str, *, status: str = "", best: float | None = None) -> None:
        super().__init__(message)
        self.status = status
        self.best = best


class InvalidOptionError(RobustCtlError, ValueError):
    """An option has a value outside its documented choices."""


class SolverError(RobustCtlError):
    """A numerical routine (SLICOT, a Riccati or SDP solver) failed or returned garbage."""


class UncertaintyError(RobustCtlError, ValueError):
    """An uncertain element or block structure is invalid or used inconsistently."""


class UncertainSystemError(UncertaintyError, AttributeError):
    """A function for one LTI system (python-control's ``bode_plot``, ``frequency_response``, …)
    was given an uncertain system; an AttributeError too, so ``hasattr`` checks stay False."""


class BackendMissing(RobustCtlError, ImportError):
    """An optional backend (slycot, cvxpy, a solver) is not installed."""


class RobotModelError(RobustCtlError, ValueError):
    """A robot description (joint, link, pose) is invalid."""

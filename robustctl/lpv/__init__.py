"""Polytopic LPV analysis and gain-scheduled synthesis through cvxpy LMIs (thesis §4.5).

- :class:`PolytopicSystem`: vertex systems, their parameter values, convex coordinates, ``at(p)``.
- :class:`GriddedSystem`: a model known on a tensor grid of parameter values (LPVTools' ``pss``
  on an ``rgrid``), multilinearly interpolated in between; accepted wherever a PolytopicSystem is.
- :func:`quadratic_hinf`: quadratic H∞ performance (one Lyapunov matrix for all vertices).
- :func:`lpv_hinfsyn`: Apkarian-Gahinet polytopic gain-scheduled H∞ synthesis -> :class:`LPVResult`;
  with ``lyapunov="affine" | "basis"`` and ``rate_bounds`` the parameter-dependent Lyapunov
  (rate-bounded) design of Wu (1995), Apkarian & Adams (1998) -> :class:`RateBoundedResult`.
- :func:`lpv_gamma_opt`, :func:`lpv_optimum`: γ* of the synthesis LMIs alone (the latter
  kept as an :class:`LPVOptimum` that :func:`lpv_hinfsyn` can start from).
- :func:`simulate_lpv`, :func:`frozen_step_responses`: the scheduled loop along p(t) / frozen p.
"""

from __future__ import annotations

from ._plant import add_prefilter
from .analysis import quadratic_hinf
from .gridded import GriddedSystem
from .polytope import AffineCheck, PolytopicSystem, box_corners, system_matrix
from .rate_result import RateBoundedResult
from .result import LPVOptimum, LPVResult
from .simulate import TrackingMetrics, frozen_step_responses, simulate_lpv, tracking_metrics
from .synthesis import lpv_gamma_opt, lpv_hinfsyn, lpv_optimum

__all__ = [
    "AffineCheck",
    "GriddedSystem",
    "LPVOptimum",
    "LPVResult",
    "PolytopicSystem",
    "RateBoundedResult",
    "TrackingMetrics",
    "add_prefilter",
    "box_corners",
    "frozen_step_responses",
    "lpv_gamma_opt",
    "lpv_hinfsyn",
    "lpv_optimum",
    "quadratic_hinf",
    "simulate_lpv",
    "system_matrix",
    "tracking_metrics",
]

"""H-infinity synthesis: generalized plants (:func:`hinfsyn`), S/KS/T mixed sensitivity
(:func:`augw`, :func:`mixsyn`) and performance weights (:func:`performance_weight`).

See :mod:`robustctl.hinf.synthesis` for the algorithm and its verification, and
:mod:`robustctl.hinf.assumptions` for how A1–A4 are computed.
"""

from __future__ import annotations

from .assumptions import HinfAssumptions
from .mixsyn import augw, mixsyn
from .synthesis import HinfResult, hinfsyn
from .weights import makeweight, performance_weight

__all__ = ["HinfAssumptions", "HinfResult", "augw", "hinfsyn", "makeweight", "mixsyn",
           "performance_weight"]

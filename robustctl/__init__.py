"""robustctl: robust and LPV control design in Python.

LFT uncertainty modelling, H-infinity synthesis, mu-analysis with upper and lower bounds,
mu-synthesis by D-K iteration, Hankel-norm order reduction and polytopic LPV synthesis through
LMIs, on top of python-control, slycot and cvxpy.

The public names below are imported on first use (PEP 562), so ``import robustctl`` stays fast and
does not import cvxpy or sympy unless the code that needs them runs.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import errors
from ._version import __version__

# public name -> submodule that defines it
_EXPORTS: dict[str, str] = {
    # uncertainty and LFTs (docs/api.rst); interconnections of uncertain and plain LTI objects
    "BlockStructure": "uncertain",
    "Block": "uncertain",
    "UReal": "uncertain",
    "UComplex": "uncertain",
    "ULTIDyn": "uncertain",
    "UncertainSystem": "uncertain",
    "append": "uncertain",
    "hstack": "uncertain",
    "vstack": "uncertain",
    "lft_lower": "lft",
    "lft_upper": "lft",
    "star": "lft",
    # the generalized plant and its nine-matrix split
    "GeneralizedPlant": "plant",
    "Partition": "plant",
    # frequency grids and batched responses
    "log_grid": "frequency",
    "system_response": "frequency",
    # norms
    "hinf_norm": "norms",
    "linf_norm": "norms",
    # stability verdicts with rounding bands
    "pole_stability": "stability",
    "StabilityVerdict": "stability",
    "HinfNorm": "norms",
    # H-infinity synthesis and loop metrics (docs/api.rst §H-infinity synthesis)
    "hinfsyn": "hinf",
    "mixsyn": "hinf",
    "augw": "hinf",
    "HinfResult": "hinf",
    "HinfAssumptions": "hinf",
    "h2syn": "hinf",
    "H2Result": "hinf",
    "performance_weight": "hinf",
    "makeweight": "hinf",
    "ncfsyn": "hinf",
    "NCFResult": "hinf",
    "loopsyn": "hinf",
    "LoopShapeResult": "hinf",
    "loop_metrics": "metrics",
    "step_metrics": "metrics",
    "LoopMetrics": "metrics",
    "StepMetrics": "metrics",
    # mu-analysis (docs/api.rst §mu-analysis)
    "mu_bounds": "mu",
    "mu_branch_and_bound": "mu",
    "mussv": "mu",
    "robust_analysis": "mu",
    "worst_case_gain_curve": "mu",
    "MuBounds": "mu",
    "MuBranchBound": "mu",
    "MuResult": "mu",
    "RobustAnalysis": "mu",
    "WorstCase": "mu",
    "WorstCaseGainCurve": "mu",
    # robustness of uncertain closed loops (MATLAB robstab / wcgain / robgain)
    "robstab": "robustness",
    "wcgain": "robustness",
    "robgain": "robustness",
    "StabilityMargin": "robustness",
    "WorstCaseGain": "robustness",
    "PerformanceMargin": "robustness",
    # polytopic and gridded LPV models, analysis and gain-scheduled synthesis (robustctl.lpv)
    "GriddedSystem": "lpv",
    "PolytopicSystem": "lpv",
    "quadratic_hinf": "lpv",
    "lpv_hinfsyn": "lpv",
    "LPVResult": "lpv",
    "RateBoundedResult": "lpv",
    "simulate_lpv": "lpv",
    # D-K iteration and order reduction (docs/api.rst §D-K iteration and order reduction)
    "musyn": "dk",
    "DKResult": "dk",
    "DKIteration": "dk",
    "hankel_singular_values": "reduction",
    "hankel_norm_approx": "reduction",
    "balanced_truncation": "reduction",
    "Reduction": "reduction",
    # parameter sweeps on any concurrent.futures executor (robustctl.sweep.sweep runs one)
    "SweepDefinition": "sweep",
    "SweepResult": "sweep",
    "parameter_grid": "sweep",
    "task_rng": "sweep",
    # progress of long loops: the robustctl.* loggers and verbose (docs/conventions.md)
    "Progress": "progress",
    "log_progress": "progress",
    # configuration and control selection (thesis ch. 6)
    "Task": "selection",
    "Candidate": "selection",
    "ConfigurationRanking": "selection",
    "ConfigurationScore": "selection",
    "ControlChoice": "selection",
    "Criterion": "selection",
    "PathDynamics": "selection",
    "Verification": "selection",
    "Verifier": "selection",
    "circle_points": "selection",
    "dh_candidates": "selection",
    "linearised_verifier": "selection",
    "path_dynamics": "selection",
    "select_configuration": "selection",
    "select_control": "selection",
    "solve_path": "selection",
    "verify_control": "selection",
    "simulation_verifier": "path_simulation",
    "path_reference": "path_simulation",
    "FixedGainPD": "path_simulation",
    # nonlinear control of the robot (thesis chapter 5)
    "AdaptiveSlidingMode": "nonlinear",
    "BoundedSlidingMode": "nonlinear",
    "ComputedTorque": "nonlinear",
    "CurrentLoopServo": "nonlinear",
    "JointPD": "nonlinear",
    "JointServo": "nonlinear",
    "LinearJointController": "nonlinear",
    "ModelError": "nonlinear",
    "PDGravity": "nonlinear",
    "Regressor": "nonlinear",
    "ScheduledJointController": "nonlinear",
    "SimulationResult": "nonlinear",
    "SlidingMode": "nonlinear",
    "SlidingModeCT": "nonlinear",
    "SlotineLi": "nonlinear",
    "inertial_parameters": "nonlinear",
    "linear_prediction": "nonlinear",
    "simulate": "nonlinear",
}

__all__ = ["__version__", "errors", *sorted(_EXPORTS)]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'robustctl' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


if TYPE_CHECKING:  # pragma: no cover - static analysers see the eager imports
    from .dk import DKIteration, DKResult, musyn
    from .frequency import log_grid, system_response
    from .hinf import (
        H2Result,
        HinfAssumptions,
        HinfResult,
        LoopShapeResult,
        NCFResult,
        augw,
        h2syn,
        hinfsyn,
        loopsyn,
        makeweight,
        mixsyn,
        ncfsyn,
        performance_weight,
    )
    from .lft import lft_lower, lft_upper, star
    from .lpv import (
        GriddedSystem,
        LPVResult,
        PolytopicSystem,
        RateBoundedResult,
        lpv_hinfsyn,
        quadratic_hinf,
        simulate_lpv,
    )
    from .metrics import LoopMetrics, StepMetrics, loop_metrics, step_metrics
    from .mu import (
        MuBounds,
        MuBranchBound,
        MuResult,
        RobustAnalysis,
        WorstCase,
        WorstCaseGainCurve,
        mu_bounds,
        mu_branch_and_bound,
        mussv,
        robust_analysis,
        worst_case_gain_curve,
    )
    from .nonlinear import (
        AdaptiveSlidingMode,
        BoundedSlidingMode,
        ComputedTorque,
        CurrentLoopServo,
        JointPD,
        JointServo,
        LinearJointController,
        ModelError,
        PDGravity,
        Regressor,
        ScheduledJointController,
        SimulationResult,
        SlidingMode,
        SlidingModeCT,
        SlotineLi,
        inertial_parameters,
        linear_prediction,
        simulate,
    )
    from .norms import HinfNorm, hinf_norm, linf_norm
    from .path_simulation import FixedGainPD, path_reference, simulation_verifier
    from .plant import GeneralizedPlant, Partition
    from .reduction import (
        Reduction,
        balanced_truncation,
        hankel_norm_approx,
        hankel_singular_values,
    )
    from .robustness import (
        PerformanceMargin,
        StabilityMargin,
        WorstCaseGain,
        robgain,
        robstab,
        wcgain,
    )
    from .selection import (
        Candidate,
        ConfigurationRanking,
        ConfigurationScore,
        ControlChoice,
        Criterion,
        PathDynamics,
        Task,
        Verification,
        Verifier,
        circle_points,
        dh_candidates,
        linearised_verifier,
        path_dynamics,
        select_configuration,
        select_control,
        solve_path,
        verify_control,
    )
    from .stability import StabilityVerdict, pole_stability
    from .sweep import SweepDefinition, SweepResult, parameter_grid, task_rng
    from .uncertain import (
        Block,
        BlockStructure,
        UComplex,
        ULTIDyn,
        UncertainSystem,
        UReal,
        append,
        hstack,
        vstack,
    )

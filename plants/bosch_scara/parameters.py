"""Every number of the Bosch SCARA joint servo models, with its unit and source.

The tables, sources and corrections are explained in docs/models/bosch_scara.md §Parameters.

The link inertias come from the robot core (``robustctl.robot.presets.bosch_scara``, whose link
masses are calibrated so that ``M11(0) = 10.9`` and ``M11(π/2) = 7.46`` kg m², thesis Table A.3):
joint 1 sees ``J_L1(θ2) = M11(0, θ2, 0)``, joint 2 sees the constant ``J_L2 = M22``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from robustctl.errors import RobotModelError

__all__ = ["OVERRIDABLE", "Parameter", "link_inertia", "link_inertias", "parameters"]


@dataclass(frozen=True)
class Parameter:
    """One model number: value, unit, where it comes from, and its range when uncertain."""

    value: float
    unit: str
    source: str
    range: tuple[float, float] | None = None


_TABLE_A1 = "thesis Table A.1"
_TABLE_A2 = "thesis Table A.2"
_TABLE_A3 = "thesis Table A.3"

_JOINT = {
    1: {
        "Fv": (0.001, "N m s/rad", _TABLE_A1),
        "FvL": (
            90.0,
            "N m s/rad",
            _TABLE_A1 + " (nominal); range [45, 135] assumed",
            (45.0, 135.0),
        ),
        "Km": (0.24, "N m/A", _TABLE_A1),
        "Rm": (1.45, "Ω", _TABLE_A1),
        "Jm": (1.075e-2, "kg m²", _TABLE_A1 + " (as printed; a possible misprint, see docs)"),
        "Lm": (1.5e-3, "H", _TABLE_A1 + " (printed as an upper bound)"),
        "N": (1 / 129, "1", _TABLE_A1),
        "Kp2": (1.42, "V/A", _TABLE_A2 + " (K_P12)"),
        "Ki2": (227.0, "V/(A s)", _TABLE_A2 + " (K_I12)"),
        "Ks": (
            7.9e4,
            "N m/rad",
            _TABLE_A3 + " (J_c, 7.6e4 … 8.2e4; nominal mid-range)",
            (7.6e4, 8.2e4),
        ),
        "Ds": (0.0, "N m s/rad", "assumed (not given)"),
    },
    2: {
        "Fv": (0.005, "N m s/rad", _TABLE_A1),
        "FvL": (10.0, "N m s/rad", "assumed (not given)", (5.0, 15.0)),
        "Km": (0.099, "N m/A", _TABLE_A1),
        "Rm": (1.87, "Ω", _TABLE_A1),
        "Jm": (4.2e-4, "kg m²", _TABLE_A1),
        "Lm": (1.0e-4, "H", _TABLE_A1 + " (printed as an upper bound)"),
        "N": (1 / 101, "1", _TABLE_A1),
        "Kp2": (2.67, "V/A", _TABLE_A2 + " (K_P22)"),
        "Ki2": (280.0, "V/(A s)", _TABLE_A2 + " (K_I22)"),
        "Ks": (
            1.0e4,
            "N m/rad",
            "assumed (not given); range ±10 % assumed",
            (0.9e4, 1.1e4),
        ),
        "Ds": (0.0, "N m s/rad", "assumed (not given)"),
    },
}

# Relative spread w_J of 1/J_L2 for the uncertain joint-2 model: M22 does not depend on the pose
# of a planar SCARA and the thesis gives no range for it, so 1/J_L2 = (1/M22)(1 ± 0.2) is assumed
# (e.g. payload changes). The ±10 % of Ks2 is assumed too.
_JL2_SPREAD = 0.20


#: Names :func:`parameters` accepts in ``overrides``: the fixed (range-less) numbers of the tables.
#: ``JL``, ``FvL`` and ``Ks`` are the uncertain ones: their nominal and range define the LFT and
#: LPV models, so a frozen value goes through ``joint_model(JL=..., FvL=..., Ks=...)`` instead.
OVERRIDABLE = ("Fv", "Km", "Rm", "Jm", "Lm", "N", "Kp2", "Ki2", "Ds")
# friction and damping may be switched off; every other number must stay positive
_MAY_BE_ZERO = frozenset({"Fv", "Ds"})


def _check_overrides(overrides: Mapping[str, float] | None) -> dict[str, float]:
    """Validated ``name -> value`` (empty for ``None``)."""
    if overrides is None:
        return {}
    if not isinstance(overrides, Mapping):
        raise RobotModelError(
            f"overrides must be a mapping of parameter name to value, e.g. {{'Jm': 1.075e-4}}; "
            f"got {type(overrides).__name__}"
        )
    out = {}
    for name, value in overrides.items():
        if name not in OVERRIDABLE:
            hint = (" (uncertain: pass JL=, FvL= or Ks= to joint_model for a frozen value)"
                    if name in ("JL", "FvL", "Ks") else "")
            raise RobotModelError(
                f"overrides: unknown or non-overridable parameter {name!r}{hint}; "
                f"valid names: {', '.join(OVERRIDABLE)}"
            )
        try:
            v = float(value)
        except (TypeError, ValueError):
            v = math.nan
        lowest_ok = v >= 0 if name in _MAY_BE_ZERO else v > 0
        if not (math.isfinite(v) and lowest_ok):
            kind = "non-negative" if name in _MAY_BE_ZERO else "positive"
            raise RobotModelError(
                f"overrides[{name!r}] must be a {kind}, finite number; got {value!r}"
            )
        out[name] = v
    return out


def _check_joint(joint) -> int:
    if joint not in (1, 2) or isinstance(joint, bool):
        raise RobotModelError(
            f"joint must be 1 or 2 (the Bosch SCARA joint servo models); got {joint!r}"
        )
    return int(joint)


@lru_cache(maxsize=1)
def _robot():
    from robustctl.robot import presets

    return presets.bosch_scara()


def link_inertia(joint: int = 1, theta2: float | None = None) -> float:
    """The link inertia seen by ``joint`` [kg m²] from the robot core.

    Joint 1: ``M11`` at ``q = (0, θ2, 0)``; joint 2: ``M22`` (the same for every θ2). With
    ``theta2=None`` the nominal value of :func:`parameters` is returned.

    Examples
    --------
    >>> round(link_inertia(1, 0.0), 9), round(link_inertia(1, math.pi / 2), 9)
    (10.9, 7.46)
    """
    joint = _check_joint(joint)
    if theta2 is None:
        return parameters(joint)["JL"].value
    t = float(theta2)
    if not math.isfinite(t):
        raise RobotModelError(f"theta2 must be a finite angle in rad; got {theta2!r}")
    return float(link_inertias(joint, [t])[0])


def link_inertias(joint: int, theta2) -> np.ndarray:
    """:func:`link_inertia` at every angle of ``theta2`` [rad], shape ``(N,)``, in one call.

    The robot core evaluates all poses as one batch: a trajectory of θ2 costs one RNE pass
    instead of one per pose.

    Examples
    --------
    >>> link_inertias(1, [0.0, math.pi / 2]).round(9).tolist()
    [10.9, 7.46]
    """
    joint = _check_joint(joint)
    t = np.asarray(theta2, dtype=float)
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise RobotModelError(f"theta2 must be a 1-D array of finite angles in rad; got {t!r}")
    q = np.zeros((t.size, 3))
    q[:, 1] = t
    return _robot().inertia(q)[:, joint - 1, joint - 1]


@lru_cache(maxsize=2)
def _jl_parameter(joint: int) -> Parameter:
    # cached: two robot-core evaluations per call made parameters() cost 2 ms, and the LPV
    # trajectories call it at every integrator step (Parameter is frozen, so sharing is safe)
    if joint == 1:
        hi, lo = link_inertia(1, 0.0), link_inertia(1, math.pi / 2)
        source = (
            "M11(θ2) of the robot core (masses calibrated to "
            + _TABLE_A3
            + "); nominal = harmonic "
            "mean of the ends, so that 1/J_L is mid-range (docs/models/bosch_scara.md)"
        )
    else:
        m22 = link_inertia(2, 0.0)
        lo, hi = m22 / (1 + _JL2_SPREAD), m22 / (1 - _JL2_SPREAD)
        source = "M22 of the robot core; range 1/J_L2 = (1/M22)(1 ± 0.2) assumed (not given)"
    nominal = 2.0 / (1.0 / lo + 1.0 / hi)
    return Parameter(nominal, "kg m²", source, (lo, hi))


def parameters(
    joint: int = 1, *, overrides: Mapping[str, float] | None = None
) -> dict[str, Parameter]:
    """Every number of the joint servo model, as ``name -> Parameter(value, unit, source, range)``.

    Names: ``Fv`` (motor viscous friction), ``FvL`` (link viscous friction), ``Km`` (torque
    constant), ``Rm``, ``Lm`` (armature), ``Jm`` (motor inertia), ``N`` (gear ratio), ``Kp2``,
    ``Ki2`` (PI current loop), ``Ks``, ``Ds`` (shaft torsion spring and damper), ``JL`` (link
    inertia from the robot core; range over θ2 ∈ [0, π/2] for joint 1).

    Parameters
    ----------
    joint : {1, 2}
    overrides : mapping of str to float, optional
        Replacement values for names in :data:`OVERRIDABLE` (for sensitivity studies, e.g.
        ``{"Jm": 1.075e-4}``); the source then records the override and the tabulated value.
        ``None`` (default): the tables as they are.

    Raises
    ------
    RobotModelError
        For an unknown or uncertain name (the message lists the valid ones), or a value that is
        not finite and positive (non-negative for ``Fv``, ``Ds``).

    Examples
    --------
    >>> p = parameters(1)
    >>> p["Km"]
    Parameter(value=0.24, unit='N m/A', source='thesis Table A.1', range=None)
    >>> [round(x, 2) for x in p["JL"].range]
    [7.46, 10.9]
    >>> parameters(1, overrides={"Jm": 1.075e-4})["Jm"].value
    0.0001075
    """
    joint = _check_joint(joint)
    changes = _check_overrides(overrides)
    out = {name: Parameter(*spec) for name, spec in _JOINT[joint].items()}
    for name, value in changes.items():
        old = out[name]
        out[name] = Parameter(value, old.unit, f"override (tabulated {old.value:g}: {old.source})")
    out["JL"] = _jl_parameter(joint)
    return out

"""Nonlinear control of the reconfigurable robot (thesis chapter 5) on the RNE core.

Controllers with one ``torque(t, q, qd, ref)`` interface (PD-gravity, computed torque, the
sliding-mode family, Slotine–Li adaptive and adaptive sliding mode), the linear-in-parameters
regressor derived from and checked against the core, joint references, flexible joint servos (with
and without the current loop), linear joint controllers wrapped as laws, and a closed-loop
simulator.

>>> from robustctl.nonlinear import Regressor
>>> from robustctl.robot import presets
>>> Regressor(presets.scara()).size
7
"""

from __future__ import annotations

from .actuator import CurrentLoopServo, JointServo
from .controllers import (
    AdaptiveSlidingMode,
    BoundedSlidingMode,
    ComputedTorque,
    Controller,
    JointPD,
    PDGravity,
    SlidingMode,
    SlidingModeCT,
    SlotineLi,
    ZeroTorque,
    switch,
)
from .linear_joint import (
    LinearJointController,
    LinearPrediction,
    ScheduledJointController,
    linear_prediction,
)
from .regressor import (
    PARAMETER_NAMES,
    Regressor,
    inertial_parameters,
    regressor,
    regressor_by_probing,
)
from .simulate import ModelError, SimulationResult, simulate
from .trajectories import (
    Reference,
    RefPoint,
    circle,
    constant,
    filtered_step,
    quintic,
    sinusoid,
    trapezoidal,
)

__all__ = [
    "PARAMETER_NAMES",
    "AdaptiveSlidingMode",
    "BoundedSlidingMode",
    "ComputedTorque",
    "Controller",
    "CurrentLoopServo",
    "JointPD",
    "JointServo",
    "LinearJointController",
    "LinearPrediction",
    "ModelError",
    "PDGravity",
    "RefPoint",
    "Reference",
    "Regressor",
    "ScheduledJointController",
    "SimulationResult",
    "SlidingMode",
    "SlidingModeCT",
    "SlotineLi",
    "ZeroTorque",
    "circle",
    "constant",
    "filtered_step",
    "inertial_parameters",
    "linear_prediction",
    "quintic",
    "regressor",
    "regressor_by_probing",
    "simulate",
    "sinusoid",
    "switch",
    "trapezoidal",
]

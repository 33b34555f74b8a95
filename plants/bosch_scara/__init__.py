"""The Bosch SCARA joint servo models (thesis §4.6, Appendix B), derived from the robot core.

- :func:`parameters`: every number of the model with unit and source;
- :func:`joint_model`: the 6-state servo model (inputs ``u``, ``tau_LD``; output ``theta_L``);
- :func:`uncertain_joint_model`: the LFT model with real blocks ``JL{j}``, ``FvL{j}`` (``Ks{j}``);
- :func:`torsional_mode`: frequency and damping of the shaft resonance of a joint model;
- :func:`lpv_joint_model`: the polytopic LPV form in ``(1/J_L, F_vL/J_L)``, with the thesis's
  input prefilter :func:`lpv_prefilter` and parameter trajectory :func:`lpv_parameter_trajectory`.
"""

from .model import (
    STATES,
    joint_model,
    lpv_box,
    lpv_joint_model,
    lpv_parameter_trajectory,
    lpv_prefilter,
    lpv_rate_bounds,
    lpv_theta2_trajectory,
    torsional_mode,
    uncertain_elements,
    uncertain_joint_model,
)
from .parameters import Parameter, link_inertia, link_inertias, parameters

__all__ = [
    "STATES",
    "Parameter",
    "joint_model",
    "link_inertia",
    "link_inertias",
    "lpv_box",
    "lpv_joint_model",
    "lpv_parameter_trajectory",
    "lpv_prefilter",
    "lpv_rate_bounds",
    "lpv_theta2_trajectory",
    "parameters",
    "torsional_mode",
    "uncertain_elements",
    "uncertain_joint_model",
]

"""Robust-analysis sweeps of the Bosch SCARA study, for :func:`robustctl.sweep.sweep`.

:data:`MU_MARGINS` (``robustctl sweep scara-mu-margins``): the μ margins of the joint-1 H∞
(§4.6.2) and μ (§4.6.3) controllers at every pose θ2 and payload. At a frozen pose and payload the
link inertia is known, ``J_L1 = M11(0, θ2, 0)`` of the robot core with the payload added to the
point mass at the end of link 2; the δ_J channel of the §4.6.2 generalized plant is closed with
the value that gives that inertia (:func:`inertia_delta`), and RS/NP/RP are analysed over the
remaining uncertainty (F_vL over its range) and the performance block. A payload that takes
J_L1 above the modelled 10.9 kg m² gives ``|δ_J| > 1``: the model still holds, only the design
did not plan for it. With δ_J frozen, RS is the μ of one real scalar, ``|M11(jω)|`` where
``M11(jω)`` is real and 0 elsewhere, so on a frequency grid the RS margin is usually ``inf``
(no destabilising F_vL found on the grid); RP and NP are the informative columns.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import replace

import control as ct
import numpy as np

from robustctl.errors import RobotModelError
from robustctl.lft import lft_upper
from robustctl.mu import robust_analysis
from robustctl.plant import GeneralizedPlant
from robustctl.robot import Robot, presets
from robustctl.stability import stability
from robustctl.sweep import SweepDefinition, parameter_grid

from .model import uncertain_elements
from .problems import robust_hinf_design, robust_problem

__all__ = [
    "MU_MARGINS",
    "frozen_inertia_plant",
    "inertia_delta",
    "joint1_margins",
    "margin_controllers",
    "payload_inertia",
]


@functools.lru_cache(maxsize=32)
def _with_payload(payload: float) -> Robot:
    base = presets.bosch_scara()
    end = base.links[2]
    links = (*base.links[:2], replace(end, mass=end.mass + payload))
    return Robot(base.joints, links, gravity=base.gravity, name=f"{base.name} + {payload:g} kg")


def payload_inertia(theta2: float, payload: float = 0.0) -> float:
    """J_L1 = M11 at ``q = (0, θ2, 0)`` [kg m²] with ``payload`` kg added at the end of link 2.

    Examples
    --------
    >>> round(payload_inertia(0.0), 9), round(payload_inertia(math.pi / 2), 9)  # Table A.3
    (10.9, 7.46)
    """
    t, m = float(theta2), float(payload)
    if not math.isfinite(t):
        raise RobotModelError(f"theta2 must be a finite angle in rad; got {theta2!r}")
    if not (math.isfinite(m) and m >= 0):
        raise RobotModelError(f"payload must be a non-negative mass in kg; got {payload!r}")
    return float(_with_payload(m).inertia([0.0, t, 0.0])[0, 0])


def inertia_delta(JL: float) -> float:
    """The normalised δ_J of the joint-1 model at link inertia ``JL`` [kg m²].

    ``1/J_L = (1/J_L0)(1 + w_J δ_J)`` with ``δ_J = +1`` at the largest modelled inertia, so
    ``δ_J = (J_L0/J_L − 1)/w_J``.

    Examples
    --------
    >>> lo, hi = uncertain_elements(1)["JL"].range
    >>> round(inertia_delta(hi), 12), round(inertia_delta(lo), 12)
    (1.0, -1.0)
    """
    e = uncertain_elements(1)["JL"]
    w = e.nominal / e.range[1] - 1.0
    return (e.nominal / float(JL) - 1.0) / w


def frozen_inertia_plant(JL: float) -> GeneralizedPlant:
    """The §4.6.2 generalized plant with δ_J closed at ``JL``; blocks ``(F_vL1)``, w, u kept."""
    prob = robust_problem(1)
    P = lft_upper(prob.P, np.array([[inertia_delta(JL)]]))
    return GeneralizedPlant(P, nmeas=1, ncon=1, blocks=[("real", 1)],
                            name=f"joint 1 at J_L = {JL:.3f} kg m²")


def joint1_margins(
    theta2: float,
    payload: float,
    *,
    controllers: Mapping[str, tuple[np.ndarray, ...]],
    omega: np.ndarray,
) -> dict[str, float | bool]:
    """RS/NP/RP of each controller at one pose and payload (one task of :data:`MU_MARGINS`).

    ``controllers`` maps a name to ``(A, B, C, D)`` (plain arrays travel to any worker).
    Returns ``JL``, ``delta_J`` and per controller ``<name>_stable``, ``<name>_rs_margin``
    (1/peak μ_RS upper bound, guaranteed multiple of the F_vL range), ``<name>_np`` (peak σ̄ of
    the performance channel) and ``<name>_rp`` (peak μ_RP upper bound; < 1: robust performance).
    """
    JL = payload_inertia(theta2, payload)
    plant = frozen_inertia_plant(JL)
    out: dict[str, float | bool] = {"JL": JL, "delta_J": inertia_delta(JL)}
    for name, (A, B, C, D) in controllers.items():
        N = plant.close(ct.ss(A, B, C, D))
        stable = stability(N.P).stable
        out[f"{name}_stable"] = bool(stable)
        if not stable:
            out.update({f"{name}_rs_margin": 0.0, f"{name}_np": math.inf,
                        f"{name}_rp": math.inf})
            continue
        ra = robust_analysis(N, omega=omega)
        out[f"{name}_rs_margin"] = float(ra.margins["rs"])
        out[f"{name}_np"] = float(ra.np.peak_upper)
        out[f"{name}_rp"] = float(ra.rp.peak_upper)
    return out


def _arrays(K: ct.StateSpace) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(x, dtype=float) for x in (K.A, K.B, K.C, K.D))


def margin_controllers(*, quick: bool, designs=None) -> dict[str, tuple[np.ndarray, ...]]:
    """``{"hinf": ..., "mu": ...}``: the §4.6.2 H∞ and §4.6.3 μ controllers as arrays.

    ``designs`` (a :class:`~robustctl_plants.bosch_scara.designs.Designs`) reuses a report build's μ
    controller; without it the controllers are designed here.
    """
    if designs is None:
        from .designs import mu_controller

        return {"hinf": _arrays(robust_hinf_design(1).K),
                "mu": _arrays(mu_controller(quick=quick).K)}
    return {"hinf": _arrays(designs.robust_hinf().K), "mu": _arrays(designs.mu(quick=quick).K)}


def margin_grid(*, quick: bool) -> list[dict]:
    """θ2 ∈ [0, π] (M11 is even in θ2 and 2π-periodic) × payload 0…4 kg."""
    if quick:
        return parameter_grid(theta2=np.linspace(0.0, math.pi, 4).tolist(),
                              payload=[0.0, 2.0, 4.0])
    return parameter_grid(theta2=np.linspace(0.0, math.pi, 9).tolist(),
                          payload=[0.0, 1.0, 2.0, 3.0, 4.0])


def margin_omega(*, quick: bool) -> np.ndarray:
    """The analysis grid: the μ design's band, 10 mrad/s to 10 krad/s."""
    return np.logspace(-2, 4, 30 if quick else 60)


def _prepare(quick: bool):
    fn = functools.partial(joint1_margins, controllers=margin_controllers(quick=quick),
                           omega=margin_omega(quick=quick))
    return fn, margin_grid(quick=quick)


#: ``robustctl sweep scara-mu-margins``
MU_MARGINS = SweepDefinition(
    name="scara-mu-margins",
    title="Joint-1 H∞ and μ controllers: μ margins over θ2 × payload",
    prepare=_prepare,
)

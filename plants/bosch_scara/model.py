"""Bosch SCARA joint servo models (thesis §4.6, App. B): nominal, uncertain (LFT), polytopic LPV.

Per joint (motor, gearbox ``N``, torsion spring ``Ks`` / damper ``Ds`` to the link, PI current
loop), with states ``x = (θ_L, θ̇_L, N θ_m − θ_L, θ̇_m, i, x6)``, inputs ``(u, τ_LD)`` and output
``θ_L``::

    J_L θ̈_L = Ks x3 + Ds (N θ̇_m − θ̇_L) − F_vL θ̇_L + τ_LD
    J_m θ̈_m = Km i − N [Ks x3 + Ds (N θ̇_m − θ̇_L)] − F_v θ̇_m
    L_m di/dt = −R_m i − Km θ̇_m + x6 + Kp2 (u − i),      ẋ6 = Ki2 (u − i)

One function, :func:`_system_matrix`, writes these equations; it is evaluated with numbers for
:func:`joint_model` and with uncertain parameters (``UReal``) for :func:`uncertain_joint_model`,
where the LFT is built by the arithmetic of :mod:`robustctl.uncertain` (no hand-written LFT).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import control
import numpy as np

from robustctl.errors import RobotModelError
from robustctl.uncertain import UMatrix, UncertainSystem, UReal, umat

from .parameters import link_inertia, link_inertias, parameters

if TYPE_CHECKING:
    from robustctl.lpv import PolytopicSystem

__all__ = [
    "STATES",
    "joint_model",
    "lpv_box",
    "lpv_joint_model",
    "lpv_parameter_trajectory",
    "lpv_prefilter",
    "lpv_rate_bounds",
    "lpv_theta2_trajectory",
    "torsional_mode",
    "uncertain_elements",
    "uncertain_joint_model",
]

STATES = ("theta_L", "dtheta_L", "twist", "dtheta_m", "current", "x_PI")
INPUTS = ("u", "tau_LD")
OUTPUTS = ("theta_L",)


def _system_matrix(p: dict, inv_jl, fvl, ks) -> UMatrix:
    """``[[A, B], [C, D]]`` (7 × 8) of the joint; ``inv_jl``, ``fvl``, ``ks``: numbers or UReal."""
    N, Ds, Jm, Lm = p["N"].value, p["Ds"].value, p["Jm"].value, p["Lm"].value
    Km, Rm, Fv = p["Km"].value, p["Rm"].value, p["Fv"].value
    Kp, Ki = p["Kp2"].value, p["Ki2"].value
    # torques on the link, per unit of (x, u, τ): the only row that 1/J_L multiplies
    link_torque = umat([[0.0, -(Ds + fvl), ks, Ds * N, 0.0, 0.0, 0.0, 1.0]])
    # torques on the motor: Km i minus N times the shaft torque, minus friction
    motor = umat([[0.0, N * Ds, -N * ks, -(N * N * Ds + Fv), Km, 0.0, 0.0, 0.0]])
    rows = [
        umat([[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]),
        inv_jl * link_torque,
        umat([[0.0, -1.0, 0.0, N, 0.0, 0.0, 0.0, 0.0]]),
        motor * (1.0 / Jm),
        umat([[0.0, 0.0, 0.0, -Km / Lm, -(Rm + Kp) / Lm, 1.0 / Lm, Kp / Lm, 0.0]]),
        umat([[0.0, 0.0, 0.0, 0.0, -Ki, 0.0, Ki, 0.0]]),
        umat([[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]),
    ]
    H = rows[0]
    for r in rows[1:]:
        H = H.vstack(r)
    return H


def _label(sys: control.StateSpace, name: str) -> control.StateSpace:
    return control.ss(
        sys.A,
        sys.B,
        sys.C,
        sys.D,
        inputs=list(INPUTS),
        outputs=list(OUTPUTS),
        states=list(STATES),
        name=name,
    )


def _positive(label: str, value) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise RobotModelError(f"{label} must be a positive, finite number; got {value!r}")
    return v


def _nonnegative(label: str, value) -> float:
    v = float(value)
    if not (math.isfinite(v) and v >= 0):
        raise RobotModelError(f"{label} must be a non-negative, finite number; got {value!r}")
    return v


def joint_model(
    joint: int = 1,
    *,
    theta2: float | None = None,
    JL: float | None = None,
    FvL: float | None = None,
    Ks: float | None = None,
    overrides: Mapping[str, float] | None = None,
) -> control.StateSpace:
    """The 6-state servo model of a Bosch SCARA joint (thesis §4.6, Appendix B).

    Parameters
    ----------
    joint : {1, 2}
    theta2 : float, optional
        Pose of joint 2 [rad]: J_L from the robot core (joint 1: M11(θ2); joint 2: M22).
    JL : float, optional
        Link inertia [kg m²], instead of ``theta2``. Neither: the nominal (1/J_L mid-range).
    FvL, Ks : float, optional
        Link viscous friction [N m s/rad] and shaft stiffness [N m/rad]; default nominal.
    overrides : mapping of str to float, optional
        Other model numbers replaced, e.g. ``{"Jm": 1.075e-4}`` (see
        :func:`~robustctl_plants.bosch_scara.parameters.parameters`); default: the tables.

    Returns
    -------
    StateSpace
        Inputs ``(u [A], tau_LD [N m])``, output ``theta_L [rad]``, states :data:`STATES`.

    Examples
    --------
    >>> G = joint_model(1, JL=9.18)
    >>> G.nstates, G.ninputs, G.noutputs
    (6, 2, 1)
    >>> light = joint_model(1, overrides={"Jm": 1.075e-4})  # the suspected misprint of Jm1
    >>> [round(float(np.max(g.poles().imag))) for g in (joint_model(1), light)]  # rad/s
    [97, 178]
    """
    p = parameters(joint, overrides=overrides)
    if theta2 is not None and JL is not None:
        raise RobotModelError("give theta2 or JL, not both")
    jl = _positive("JL", JL) if JL is not None else link_inertia(joint, theta2)
    fvl = _nonnegative("FvL", FvL) if FvL is not None else p["FvL"].value
    ks = _positive("Ks", Ks) if Ks is not None else p["Ks"].value
    H = _system_matrix(p, 1.0 / jl, fvl, ks).nominal
    sys = control.ss(H[:6, :6], H[:6, 6:], H[6:, :6], H[6:, 6:])
    return _label(sys, f"bosch_scara_joint{joint}")


def uncertain_elements(joint: int = 1) -> dict[str, UReal]:
    """The uncertain parameters: ``JL{j}`` (range of J_L), ``FvL{j}``, ``Ks{j}`` as UReal.

    ``JL{j}`` has the harmonic mean of its range as nominal, so with MATLAB's normalisation
    ``1/J_L = (1/J_L0)(1 + w_J δ_J)`` exactly (docs/models/uncertainty_lpv.md); ``δ_J = +1`` is
    the largest inertia.
    """
    p = parameters(joint)
    j = int(joint)
    return {
        "JL": UReal(f"JL{j}", p["JL"].value, range=p["JL"].range),
        "FvL": UReal(f"FvL{j}", p["FvL"].value, range=p["FvL"].range),
        "Ks": UReal(f"Ks{j}", p["Ks"].value, range=p["Ks"].range),
    }


def uncertain_joint_model(
    joint: int = 1, *, stiffness: bool = False, overrides: Mapping[str, float] | None = None
) -> UncertainSystem:
    """The joint model with real uncertain J_L and F_vL (and optionally Ks) as an LFT.

    Δ = diag(δ_J, δ_F) (blocks ``"JL1"``, ``"FvL1"``; joint 2: ``"JL2"``, ``"FvL2"``), plus
    ``"Ks1"`` when ``stiffness=True``. :meth:`~robustctl.uncertain.UncertainSystem.substitute` takes
    physical values (J_L in kg m², F_vL in N m s/rad, Ks in N m/rad); ``δ_J = +1`` is the
    largest inertia, ``δ_F = +1`` the largest friction.

    ``G.M`` has inputs ``(u_Δ, u, τ_LD)`` and outputs ``(y_Δ, θ_L)``. As in the thesis (Eq.
    122–124) and Gu, Petkov & Konstantinov's mass–damper–spring example, the δ_J channel reads the
    nominal link acceleration ``y_ΔJ = (link torque)/J_L0`` and feeds ``w_J u_ΔJ`` back into
    θ̈_L (``w_J = −0.187`` for joint 1); the δ_F channel reads ``y_ΔF = θ̇_L`` and feeds the
    friction deviation ``−(F_vL,0 w_F / J_L) u_ΔF``. ``1/J_L`` is affine in δ_J, so the δ_J loop
    has no self-coupling (M11 = 0). ``overrides`` replaces fixed model numbers (e.g.
    ``{"Jm": 1.075e-4}``), as in :func:`joint_model`; the uncertain ones keep their ranges.

    Examples
    --------
    >>> G = uncertain_joint_model(1)
    >>> [b.spec() for b in G.blocks], G.names
    ([('real', 1), ('real', 1)], ('JL1', 'FvL1'))
    >>> G.M.ninputs, G.M.noutputs           # (u_Δ, u, τ_LD) and (y_Δ, θ_L)
    (4, 3)
    """
    e = uncertain_elements(joint)
    p = parameters(joint, overrides=overrides)
    H = _system_matrix(p, 1 / e["JL"], e["FvL"], e["Ks"] if stiffness else p["Ks"].value)
    usys = UncertainSystem.from_system_matrix(H, 6)
    order = [f"JL{joint}", f"FvL{joint}"] + ([f"Ks{joint}"] if stiffness else [])
    return usys.reorder(order)


def lpv_box(joint: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of ``(p1, p2) = (1/J_L, F_vL/J_L)`` over the parameter ranges (thesis Eq. 134)."""
    p = parameters(joint)
    jl_lo, jl_hi = p["JL"].range
    f_lo, f_hi = p["FvL"].range
    return np.array([1 / jl_hi, f_lo / jl_hi]), np.array([1 / jl_lo, f_hi / jl_lo])


def lpv_joint_model(
    joint: int = 1, *, overrides: Mapping[str, float] | None = None
) -> PolytopicSystem:
    """The affine LPV form in ``p1 = 1/J_L``, ``p2 = F_vL/J_L`` as a polytope of 4 vertices.

    ``A`` and the τ_LD column of ``B`` are affine in ``(p1, p2)``; the control column of ``B``
    and ``C`` do not depend on them (so no input prefilter is needed for parameter-independent
    B2). Vertex ``i`` is :func:`joint_model` with ``J_L = 1/p1``, ``F_vL = p2/p1`` (and
    ``overrides``, e.g. ``{"Jm": 1.075e-4}``, replacing fixed model numbers).

    Examples
    --------
    >>> psys = lpv_joint_model(1)
    >>> len(psys.vertices), psys.names
    (4, ('p1', 'p2'))
    """
    from robustctl.lpv import PolytopicSystem  # imports cvxpy: only when an LPV model is asked for

    lo, hi = lpv_box(joint)
    parameters(joint, overrides=overrides)  # bad overrides fail here, before any vertex is built
    return PolytopicSystem.from_box(
        lambda q: joint_model(joint, JL=1 / q[0], FvL=q[1] / q[0], overrides=overrides),
        lo,
        hi,
        ["p1", "p2"],
    )


def lpv_prefilter() -> control.TransferFunction:
    """The control-input prefilter ``W_f = (s + 2π·100·0.4)/(s/2000 + 2π·100)`` (thesis §4.6.6).

    Examples
    --------
    >>> round(float(control.dcgain(lpv_prefilter())), 12)
    0.4
    """
    w = 2 * math.pi * 100
    return control.tf([1.0, 0.4 * w], [1 / 2000, w])


def lpv_parameter_trajectory(t, joint: int = 1) -> np.ndarray:
    """``p(t) = p_centre + p_halfwidth ⊙ e^(−4t)·(cos 100t, sin 100t)`` in the box (thesis Eq. 137).

    Returns an array of shape ``(len(t), 2)`` of ``(p1, p2) = (1/J_L, F_vL/J_L)``; it starts on
    the box's right edge and spirals into the centre, staying inside the box.

    Examples
    --------
    >>> p = lpv_parameter_trajectory([0.0, 10.0])
    >>> bool(np.allclose(p[1], lpv_box(1)[0] / 2 + lpv_box(1)[1] / 2, atol=1e-12))
    True
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise RobotModelError(f"t must be a finite 1-D array of times in s; got shape {t.shape}")
    lo, hi = lpv_box(joint)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    spiral = np.exp(-4 * t)[:, None] * np.column_stack([np.cos(100 * t), np.sin(100 * t)])
    return centre + half * spiral


def torsional_mode(sys: control.StateSpace) -> tuple[float, float]:
    """(frequency [rad/s], damping ratio) of the complex pole pair with the largest imaginary part.

    For the joint models this is the lightly damped torsional resonance of the shaft.

    Examples
    --------
    >>> freq, zeta = torsional_mode(joint_model(1))
    >>> 80 < freq < 110 and 0 < zeta < 0.1
    True
    """
    poles = control.poles(sys)
    pair = poles[np.argmax(poles.imag)]
    return float(abs(pair)), float(-pair.real / abs(pair))


#: Joint-2 speed limit [rad/s] used for the rate bound of 1/J_L: an assumption (360 °/s; the
#: thesis gives no speed limit), see docs/models/uncertainty_lpv.md.
JOINT2_SPEED_LIMIT = 2 * math.pi


def _theta2_range() -> np.ndarray:
    """θ2 over which the joint-1 box is built: J_L = M11(θ2) from 10.9 (θ2 = 0) to 7.46 (π/2)."""
    return np.linspace(0.0, math.pi / 2, 91)


def lpv_rate_bounds(speed: float = JOINT2_SPEED_LIMIT) -> np.ndarray:
    """``(ν1, ν2)`` with ``|ṗ1| ≤ ν1``, ``|ṗ2| ≤ ν2`` for joint 1 when ``|θ̇2| ≤ speed``.

    ``ṗ1 = d(1/J_L)/dθ2 · θ̇2`` with ``J_L(θ2) = M11(0, θ2, 0)`` of the robot core
    (:func:`~robustctl_plants.bosch_scara.parameters.link_inertia`), differentiated by central
    differences
    over θ2 ∈ [0, π/2]; ``p2 = F_vL/J_L`` with F_vL constant during a motion, so
    ``|ṗ2| ≤ max F_vL · ν1``.

    Examples
    --------
    >>> nu = lpv_rate_bounds()
    >>> round(float(nu[0]), 3), round(float(nu[1]), 1)
    (0.388, 52.4)
    """
    speed = _positive("speed", speed)
    th = _theta2_range()
    h = 1e-6
    slope = (1 / link_inertias(1, th + h) - 1 / link_inertias(1, th - h)) / (2 * h)
    nu1 = float(np.max(np.abs(slope))) * speed
    return np.array([nu1, parameters(1)["FvL"].range[1] * nu1])


def lpv_theta2_trajectory(t, *, speed: float = JOINT2_SPEED_LIMIT / 2) -> np.ndarray:
    """(p1, p2) along ``θ2(t) = (π/4)(1 − cos(ω t))``, ``ω = 4·speed/π`` (peak ``|θ̇2|`` = speed).

    Joint 2 swings between 0 and π/2 and back, so J_L = M11(θ2) sweeps its whole range, with
    the nominal link friction F_vL (p2 = F_vL/J_L). Returns an array of shape ``(len(t), 2)``.

    Examples
    --------
    >>> p = lpv_theta2_trajectory([0.0])
    >>> round(float(1 / p[0, 0]), 6)  # θ2 = 0: the largest inertia
    10.9
    """
    speed = _positive("speed", speed)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise RobotModelError(f"t must be a finite 1-D array of times in s; got shape {t.shape}")
    w = 4 * speed / math.pi
    th = (math.pi / 4) * (1 - np.cos(w * t))
    inv = 1 / link_inertias(1, th)
    return np.column_stack([inv, parameters(1)["FvL"].value * inv])

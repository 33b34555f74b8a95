"""Discrete-time H-infinity synthesis through the bilinear (Tustin) map, verified in discrete time.

The substitution ``s = a (z − 1)/(z + 1)``, ``a = 2/dt`` (:mod:`robustctl._bilinear`) maps the
unit disk onto the open left half-plane and the unit circle onto the imaginary axis, and it
commutes with the lower LFT (it only renames the frequency variable). So for the continuous
image ``P_c`` of the discrete plant ``P`` and any ``K_c``:

    F_l(P, K) = F_l(P_c, K_c) ∘ (z ↦ s),   K = K_c ∘ (z ↦ s),

with the same internal stability and the same peak gain (Zhou, Doyle & Glover 1996, §21.2). The
γ-optimal search runs on ``P_c`` with :func:`~robustctl.hinf.synthesis.hinfsyn` (its Riccati test,
SLICOT controller and checks); the controller is mapped back, and the discrete closed loop
``F_l(P, K)`` is verified on its own: poles inside the unit circle beyond their rounding bands
(:func:`robustctl.stability.pole_stability`) and ``‖F_l(P, K)‖∞ <= γ`` on the unit circle
(SLICOT AB13DD, ``DICO = 'D'``).

Assumptions, in discrete terms (what the continuous A1–A4 of ``P_c`` say about ``P``): A1 the
modes on or outside the unit circle stabilisable from ``u`` and detectable from ``y``; A3 / A4 no
invariant zero of ``P12`` / ``P21`` on the unit circle. The point ``z = −1`` goes to ``s = ∞``,
where a zero shows as a rank-deficient ``D12`` / ``D21`` of ``P_c``: such a failure is reported as
a unit-circle zero at ``z = −1``. Unlike SLICOT SB10DD, ``D12`` / ``D21`` of ``P`` need not have
full rank (their rank deficiency is a zero of ``P12`` / ``P21`` at ``z = ∞``, which is no
obstacle).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np

from .._bilinear import to_continuous, to_discrete
from ..errors import AssumptionError, SolverError
from ..lft import lft_lower
from ..norms import hinf_norm
from ..plant import partition
from ..stability import pole_stability
from .assumptions import HinfAssumptions, check_assumptions

__all__ = ["discrete_hinfsyn", "tustin_image"]

_NORM_SLACK = 1e-6  # as hinfsyn's: AB13DD's accuracy, relative


def tustin_image(P: ct.StateSpace, T: float) -> ct.StateSpace:
    """The continuous ``P_c`` with ``P_c(a (z − 1)/(z + 1)) = P(z)``, ``a = 2/T``."""
    try:
        return ct.ss(*to_continuous(P.A, P.B, P.C, P.D, T))
    except SolverError as exc:
        raise SolverError(f"hinfsyn: the discrete plant cannot be mapped to continuous time: "
                          f"{exc}") from exc


def _to_z(values, a: float) -> tuple[complex, ...]:
    """``z = (a + s)/(a − s)`` for each ``s`` (``inf`` for ``s = a``)."""
    return tuple(complex((a + s) / (a - s)) if s != a else complex(math.inf)
                 for s in np.asarray(values, dtype=complex))


def _fmt(values) -> str:
    return ", ".join(f"{v.real:.4g}{v.imag:+.4g}j" for v in values)


def _message(a: HinfAssumptions, name: str, scale: float, channels) -> str:
    u, y = channels("u"), channels("y")
    if name == "A1" and not a.stabilisable:
        return (f"A1 fails: the mode(s) z = {_fmt(_to_z(a.unstabilisable_modes, scale))} are on "
                f"or outside the unit circle and cannot be moved by the controls {u}. Remedy: "
                "move an integrating weight's pole inside the circle (z = 1 - eps), or pass "
                "regularize=eps.")
    if name == "A1":
        return (f"A1 fails: the mode(s) z = {_fmt(_to_z(a.undetectable_modes, scale))} are on or "
                f"outside the unit circle and not seen by the measurements {y}. Remedy: measure "
                "the mode, remove it, or move it inside the circle (regularize=eps).")
    # A2 of the image (D12 or D21 of P_c rank deficient) is a rank drop of P12 or P21 at z = -1
    p12 = name == "A3" or (name == "A2" and a.rank_d12 < a.ncon)
    if name == "A2":
        zeros: tuple[complex, ...] = (complex(-1.0),)
    else:
        zeros = _to_z(a.p12_axis_zeros if p12 else a.p21_axis_zeros, scale)
    what = (("A3", "P12", f"controls {u}", f"errors {channels('z')}") if p12 else
            ("A4", "P21", f"disturbances {channels('w')}", f"measurements {y}"))
    return (f"{what[0]} fails: {what[1]} (from the {what[2]} to the {what[3]}) has invariant "
            f"zero(s) on the unit circle at z = {_fmt(zeros)}. Remedy: move the plant's or "
            "weight's unit-circle pole or zero inside the circle in the design model "
            "(regularize=eps moves all of the plant's Tustin image), and analyse the "
            "controller on the true plant.")


def _check(P_c: ct.StateSpace, nmeas: int, ncon: int, T: float) -> None:
    part = partition(P_c, nmeas, ncon)
    a = check_assumptions(part)
    failing = a.failures()
    if failing:
        name = failing[0]
        label = name if name != "A2" else ("A3" if a.rank_d12 < a.ncon else "A4")
        raise AssumptionError(_message(a, name, 2.0 / T, part.channels), assumption=label)


def discrete_hinfsyn(P: ct.StateSpace, nmeas: int, ncon: int, T: float, *, gamma_range,
                     rtol: float, regularize: float | None, verbose: bool):
    """:func:`~robustctl.hinf.synthesis.hinfsyn` for a discrete ``P`` (sampling time ``T``)."""
    from .synthesis import HinfResult, hinfsyn

    P_c = tustin_image(P, T)
    if regularize is None:
        _check(P_c, nmeas, ncon, T)
    cont = hinfsyn(P_c, nmeas, ncon, gamma_range=gamma_range, rtol=rtol,
                   regularize=regularize, verbose=verbose)
    Kc = cont.K
    try:
        K = ct.ss(*to_discrete(Kc.A, Kc.B, Kc.C, Kc.D, T), P.dt)
        design = P if not cont.regularization else ct.ss(
            *to_discrete(cont.P.A, cont.P.B, cont.P.C, cont.P.D, T), P.dt)
    except SolverError as exc:
        raise SolverError(f"hinfsyn: the continuous controller cannot be mapped back to discrete "
                          f"time ({exc}); try another sampling time") from exc
    cl = lft_lower(design, K)
    verdict = pole_stability(np.asarray(cl.A, dtype=float), discrete=True)
    norm = hinf_norm(cl)
    if not verdict.stable or norm.value > cont.gamma * (1.0 + _NORM_SLACK) + 1e-12:
        raise SolverError(
            f"hinfsyn: the discrete closed loop does not verify ({verdict.describe() or 'stable'}"
            f", ‖F_l(P, K)‖∞ = {norm.value:.8g} against gamma = {cont.gamma:.8g}) although its "
            "Tustin image does: the map lost accuracy; rescale the plant's channels or change "
            "the sampling time")
    note = f"on the Tustin image: {cont.regularization}" if cont.regularization else ""
    return HinfResult(K=K, CL=cl, gamma=cont.gamma, P=design, assumptions=cont.assumptions,
                      iterations=cont.iterations, verified_norm=norm.value,
                      peak_frequency=norm.omega, stable=True,
                      max_pole_real=float(verdict.abscissa) - 1.0,
                      gamma_lower=cont.gamma_lower, rcond=cont.rcond, regularization=note)


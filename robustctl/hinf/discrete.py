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
a unit-circle zero at ``z = −1``. A2 is required of ``P`` itself, as SLICOT SB10DD does:
``D12`` full column rank, ``D21`` full row rank. (A rank drop there is a zero of ``P12`` /
``P21`` at ``z = ∞``, a right half-plane zero ``s = 2/dt`` of the image; the continuous problem
is then regular in theory, but its central controllers come out too ill-conditioned to verify,
as measured on an S-only mixed-sensitivity plant.) ``regularize=eps`` adds the ``eps·u`` error
and ``eps·n`` noise channels to ``P`` for A2, and moves the image's poles and zeros for A1, A3,
A4 (``P_c(s + eps)``).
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
from .assumptions import HinfAssumptions, check_assumptions, matrix_rank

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


def _a2(P: ct.StateSpace, nmeas: int, ncon: int, regularize: float | None
        ) -> tuple[ct.StateSpace, str]:
    """A2 of the discrete plant, or the ``eps``-channels that restore it (and a note)."""
    part = partition(P, nmeas, ncon)
    r12, r21 = matrix_rank(part.D12), matrix_rank(part.D21)
    if r12 == ncon and r21 == nmeas:
        return P, ""
    if regularize is None:
        if r12 < ncon:
            raise AssumptionError(
                f"A2 fails: D12 (from the controls {part.channels('u')} to the errors "
                f"{part.channels('z')}) has rank {r12} < ncon = {ncon}: the controls are not "
                "penalised directly (a singular discrete problem). Remedy: add a small "
                "constant control weight (W2 = 1e-3 in mixsyn), or pass regularize=eps.",
                assumption="A2")
        raise AssumptionError(
            f"A2 fails: D21 (from the disturbances {part.channels('w')} to the measurements "
            f"{part.channels('y')}) has rank {r21} < nmeas = {nmeas}: the measurements are "
            "noise free (a singular discrete problem). Remedy: add a small measurement-noise "
            "input (y += eps*n), or pass regularize=eps.", assumption="A2")
    eps = float(regularize)
    A, B, C, D = (np.array(x, dtype=float) for x in (P.A, P.B, P.C, P.D))
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    notes = []
    if r12 < ncon:  # extra error eps·u, placed before the measurements
        C = np.vstack([C[: p - nmeas], np.zeros((ncon, n)), C[p - nmeas:]])
        D = np.vstack([D[: p - nmeas], np.hstack([np.zeros((ncon, m - ncon)),
                                                  eps * np.eye(ncon)]), D[p - nmeas:]])
        notes.append(f"added the error channel {eps:g}·u (D12 was rank deficient)")
        p += ncon
    if r21 < nmeas:  # extra disturbance entering the measurements as eps·n
        B = np.hstack([B[:, : m - ncon], np.zeros((n, nmeas)), B[:, m - ncon:]])
        D = np.hstack([D[:, : m - ncon], np.vstack([np.zeros((p - nmeas, nmeas)),
                                                    eps * np.eye(nmeas)]), D[:, m - ncon:]])
        notes.append(f"added the measurement noise {eps:g}·n (D21 was rank deficient)")
    return ct.ss(A, B, C, D, P.dt), "; ".join(notes)


def discrete_hinfsyn(P: ct.StateSpace, nmeas: int, ncon: int, T: float, *, gamma_range,
                     rtol: float, regularize: float | None, verbose: bool, hinfsyn, result):
    """:func:`~robustctl.hinf.synthesis.hinfsyn` for a discrete ``P`` (sampling time ``T``).

    ``hinfsyn`` and ``result`` are the continuous synthesis and its result type, passed in by
    :func:`~robustctl.hinf.synthesis.hinfsyn` (this module is below it, not beside it).
    """
    P, a2_note = _a2(P, nmeas, ncon, regularize)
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
    notes = [a2_note] if a2_note else []
    if cont.regularization:
        notes.append(f"on the Tustin image: {cont.regularization}")
    note = "; ".join(notes)
    return result(K=K, CL=cl, gamma=cont.gamma, P=design, assumptions=cont.assumptions,
                      iterations=cont.iterations, verified_norm=norm.value,
                      peak_frequency=norm.omega, stable=True,
                      max_pole_real=float(verdict.abscissa) - 1.0,
                      gamma_lower=cont.gamma_lower, rcond=cont.rcond, regularization=note)


"""The standard assumptions A1–A4 of H-infinity synthesis, computed for a generalized plant.

For ``P = [A, [B1 B2]; [C1; C2], [[D11, D12], [D21, D22]]]`` (w, u inputs; z, y outputs):

* A1: ``(A, B2)`` stabilisable and ``(C2, A)`` detectable (PBH rank test at every eigenvalue of
  ``A`` with ``Re λ >= -tol``, relative to the local scale ``σ_{n-m}(A - λI)``: see
  :func:`_pbh_fail`);
* A2: ``D12`` full column rank and ``D21`` full row rank (SVD, relative tolerance ``sqrt(eps)``
  as in SLICOT SB10AD);
* A3: ``P12 = (A, B2, C1, D12)`` has no invariant zero on the imaginary axis;
* A4: ``P21 = (A, B1, C2, D21)`` has no invariant zero on the imaginary axis.

The invariant zeros are the generalized eigenvalues of the system pencil. ``P12``'s pencil is tall
and ``P21``'s wide; they are squared up by compressing with ``D12ᵀ`` (``D21ᵀ``), whose generalized
eigenvalues contain every zero, and each candidate on the axis is confirmed by the rank of the full
(non-square) pencil at that point, so the compression cannot invent a zero. All rank decisions are
relative to the local scale of the dynamics (see :func:`_pbh_fail`), not to ``‖A‖``: plants with
poles from 1e-4 to 1e4 rad/s (D-scaled SCARA joints) are otherwise misjudged at their slow poles.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla

from .._balance import balance_matrices
from ..errors import AssumptionError
from ..plant import Partition

__all__ = ["HinfAssumptions", "check_assumptions", "matrix_rank", "raise_for"]

_RANK_TOL = float(np.sqrt(np.finfo(float).eps))  # SLICOT SB10AD's tolerance for D12, D21
_AXIS_TOL = 1e-9  # |Re λ| <= _AXIS_TOL * max(1, ||A||) counts as "on the imaginary axis"


@dataclass(frozen=True)
class HinfAssumptions:
    """Which of A1–A4 hold, with the evidence.

    Attributes
    ----------
    stabilisable, detectable : bool
        A1 halves.
    unstabilisable_modes, undetectable_modes : tuple of complex
        Eigenvalues of ``A`` (``Re >= -tol``) not reachable from ``u`` / not seen by ``y``.
    rank_d12, rank_d21 : int
        Numerical ranks (A2 needs ``ncon`` and ``nmeas``).
    ncon, nmeas : int
        Channel counts.
    p12_axis_zeros, p21_axis_zeros : tuple of complex
        Invariant zeros of ``P12`` and ``P21`` on the imaginary axis (A3, A4); evaluated only
        when A2 holds for that channel (the compressed pencil needs it), else empty.
    """

    stabilisable: bool
    detectable: bool
    unstabilisable_modes: tuple[complex, ...]
    undetectable_modes: tuple[complex, ...]
    rank_d12: int
    rank_d21: int
    ncon: int
    nmeas: int
    p12_axis_zeros: tuple[complex, ...]
    p21_axis_zeros: tuple[complex, ...]

    @property
    def a1(self) -> bool:
        return self.stabilisable and self.detectable

    @property
    def a2(self) -> bool:
        return self.rank_d12 == self.ncon and self.rank_d21 == self.nmeas

    @property
    def a3(self) -> bool:
        return not self.p12_axis_zeros

    @property
    def a4(self) -> bool:
        return not self.p21_axis_zeros

    @property
    def holds(self) -> bool:
        """True when A1–A4 all hold."""
        return self.a1 and self.a2 and self.a3 and self.a4

    def failures(self) -> tuple[str, ...]:
        """Names of the failing assumptions, e.g. ``("A3",)``."""
        flags = {"A1": self.a1, "A2": self.a2, "A3": self.a3, "A4": self.a4}
        return tuple(name for name, ok in flags.items() if not ok)


def _scale(*mats: np.ndarray) -> float:
    return max([1.0] + [float(np.linalg.norm(m, 1)) for m in mats if m.size])


def _pbh_fail(A: np.ndarray, B: np.ndarray, *, dual: bool) -> tuple[complex, ...]:
    """Eigenvalues with Re >= -tol at which [A - λI, B] (dual: [A - λI; C]) loses rank.

    ``σ_min([A - λI, B])`` can never exceed ``σ_{n-m}(A - λI)`` (interlacing, ``m`` columns of
    ``B``), which is about the distance from ``λ`` to its neighbouring eigenvalues: a plant with
    poles at 0, 1e-3 and 2e-3 rad/s and ``‖A‖ = 2e3`` has ``σ_min ~ 1e-6`` at its integrator,
    however well ``u`` drives it (a D-scaled SCARA plant; the former test against
    ``sqrt(eps) ‖A‖`` called it unstabilisable). So the rank is judged relative to that local
    scale, ``σ_min <= sqrt(eps) σ_{n-m}(A - λI)``, or when ``σ_min`` is at rounding level,
    ``<= 100 n eps ‖[A, B]‖`` (a repeated eigenvalue has no local scale).
    """
    n = A.shape[0]
    scale = _scale(A, B)
    m = B.shape[0] if dual else B.shape[1]
    bad = []
    for lam in np.linalg.eigvals(A):
        if lam.real < -_AXIS_TOL * scale:
            continue
        pencil = A - lam * np.eye(n)
        M = np.vstack([pencil, B]) if dual else np.hstack([pencil, B])
        smin = np.linalg.svd(M, compute_uv=False)[-1]
        local = np.linalg.svd(pencil, compute_uv=False)[n - m - 1] if m < n else scale
        if smin <= max(_RANK_TOL * local, 100.0 * n * np.finfo(float).eps * scale):
            bad.append(complex(lam))
    return tuple(bad)


def matrix_rank(D: np.ndarray) -> int:
    """Numerical rank of ``D`` at SLICOT SB10AD's relative tolerance ``sqrt(eps)`` (A2)."""
    if D.size == 0:
        return 0
    s = np.linalg.svd(D, compute_uv=False)
    return int(np.sum(s > _RANK_TOL * max(1.0, s[0])))



def _axis_zeros(A, B, C, D, *, tall: bool) -> tuple[complex, ...]:
    """Invariant zeros on the imaginary axis of the (tall or wide) system pencil."""
    n = A.shape[0]
    full = np.block([[A, B], [C, D]])
    if tall:  # square up from the left with diag(I, Dᵀ)
        sq = np.block([[A, B], [D.T @ C, D.T @ D]])
    else:  # from the right with diag(I, Dᵀ)
        sq = np.block([[A, B @ D.T], [C, D @ D.T]])
    E = np.zeros_like(sq)
    E[:n, :n] = np.eye(n)
    if n == 0:
        return ()
    alpha, beta = sla.eigvals(sq, E, homogeneous_eigvals=True)
    scale = _scale(full)
    zeros = []
    for a, b in zip(alpha, beta, strict=True):
        if abs(b) <= 1e-12 * max(1.0, abs(a)):
            continue  # infinite eigenvalue
        lam = a / b
        if abs(lam.real) > _AXIS_TOL * scale * max(1.0, abs(lam)):
            continue
        point = 1j * lam.imag
        if _pencil_drops(full, n, point, tall=tall, scale=scale):
            zeros.append(complex(point))
    return tuple(zeros)


def _pencil_drops(full: np.ndarray, n: int, point: complex, *, tall: bool, scale: float) -> bool:
    """True when the system pencil ``[A - sI, B; C, D]`` loses rank at ``s = point``.

    As in :func:`_pbh_fail`, relative to the local scale: a wide pencil's smallest singular
    value cannot exceed ``σ_n([A - sI, B])`` (adding the rows ``[C, D]``), a tall one's
    ``σ_n([A - sI; C])``; with slow neighbouring poles these are tiny whatever the zeros.
    """
    pencil = full.astype(complex)
    pencil[:n, :n] -= point * np.eye(n)
    smin = np.linalg.svd(pencil, compute_uv=False)[-1]
    part = pencil[:, :n] if tall else pencil[:n]
    local = np.linalg.svd(part, compute_uv=False)[n - 1]
    return bool(smin <= max(_RANK_TOL * local, 100.0 * sum(full.shape) * np.finfo(float).eps
                            * scale))


def check_assumptions(part: Partition) -> HinfAssumptions:
    """Compute A1–A4 for a partitioned plant (see the module docstring)."""
    ncon, nmeas = part.B2.shape[1], part.C2.shape[0]
    m1, p1 = part.B1.shape[1], part.C1.shape[0]
    # a diagonal state scaling changes none of A1-A4 but makes the rank tests meaningful when
    # the states have very different units (the SCARA joint)
    A, B, C = balance_matrices(part.A, np.hstack([part.B1, part.B2]),
                               np.vstack([part.C1, part.C2]))
    part = replace(part, A=A, B1=B[:, :m1], B2=B[:, m1:], C1=C[:p1], C2=C[p1:])
    r12, r21 = matrix_rank(part.D12), matrix_rank(part.D21)
    # the compressed pencils need A2; without it the zero test is meaningless, so report none
    z12 = _axis_zeros(part.A, part.B2, part.C1, part.D12, tall=True) if r12 == ncon else ()
    z21 = _axis_zeros(part.A, part.B1, part.C2, part.D21, tall=False) if r21 == nmeas else ()
    return HinfAssumptions(
        stabilisable=not (bad_s := _pbh_fail(part.A, part.B2, dual=False)),
        detectable=not (bad_d := _pbh_fail(part.A, part.C2, dual=True)),
        unstabilisable_modes=bad_s, undetectable_modes=bad_d,
        rank_d12=r12, rank_d21=r21, ncon=ncon, nmeas=nmeas,
        p12_axis_zeros=z12, p21_axis_zeros=z21)


def _fmt(values) -> str:
    return ", ".join(f"{complex(v).real:.4g}{complex(v).imag:+.4g}j" for v in values)


def _message(part: Partition, a: HinfAssumptions, name: str) -> str:
    w, u, z, y = (part.channels(c) for c in "wuzy")
    if name == "A1" and not a.stabilisable:
        return ("A1 fails: (A, B2) is not stabilisable: the mode(s) "
                f"{_fmt(a.unstabilisable_modes)} are not in the open left half-plane and cannot "
                f"be moved by the controls {u}. "
                "This is typical of an integrating weight (e.g. a performance weight with A = 0) "
                "outside the loop. Remedy: shift that weight's pole to -eps (A = 1e-4 in "
                "performance_weight) or pass regularize=eps to design on P(s + eps).")
    if name == "A1":
        return (f"A1 fails: (C2, A) is not detectable: the mode(s) {_fmt(a.undetectable_modes)} "
                f"are not in the open left half-plane and are not seen by the measurements {y}. "
                "Remedy: measure the mode, remove it from the generalized plant if it does not "
                "affect z, or shift its pole to -eps (regularize=eps).")
    if name == "A2" and a.rank_d12 < a.ncon:
        return (f"A2 fails: D12 (from the controls {u} to the errors {z}) has rank {a.rank_d12} "
                f"< ncon = {a.ncon}: the controls are not penalised at high frequency (a singular "
                "problem). Remedy: add a small constant control weight (e.g. W2 = 1e-3 in mixsyn, "
                "or an e_u = eps*u output), or pass regularize=eps.")
    if name == "A2":
        return (f"A2 fails: D21 (from the disturbances {w} to the measurements {y}) has rank "
                f"{a.rank_d21} < nmeas = {a.nmeas}: the measurements are noise free at high "
                "frequency (a singular problem). Remedy: add a small measurement-noise input "
                "(y += eps*n), or pass regularize=eps.")
    if name == "A3":
        return (f"A3 fails: P12 (from the controls {u} to the errors {z}) has invariant zero(s) "
                f"on the imaginary axis at s = {_fmt(a.p12_axis_zeros)}: usually a plant pole or "
                "zero on the axis (an integrator) that the error weights see. Remedy: shift the "
                "plant's or weight's imaginary-axis pole to -eps in the design model "
                "(regularize=eps shifts all of P) and analyse the controller on the true plant.")
    return (f"A4 fails: P21 (from the disturbances {w} to the measurements {y}) has invariant "
            f"zero(s) on the imaginary axis at s = {_fmt(a.p21_axis_zeros)}: usually an "
            "imaginary-axis plant pole (an integrator) that the disturbances do not excite. "
            "Remedy: let a disturbance act on that state (e.g. an input disturbance d), shift the "
            "pole to -eps in the design model (regularize=eps shifts all of P), and analyse the "
            "controller on the true plant.")


def raise_for(part: Partition, assumptions: HinfAssumptions) -> None:
    """Raise :class:`~robustctl.errors.AssumptionError` for the first failing assumption."""
    failing = assumptions.failures()
    if failing:
        raise AssumptionError(_message(part, assumptions, failing[0]), assumption=failing[0])

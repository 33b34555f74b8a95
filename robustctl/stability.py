"""Stability of a linear system decided from its poles, with a stated rounding band.

Whether ``Re λ < 0`` holds is not a question floating point can answer for a pole that sits on or
next to the imaginary axis: an integrator computes as ``±1e-17``, a D-scale pole at ``-1e-6`` next
to a ``-1e4`` actuator pole is only known to the accuracy of the eigensolver. Deciding such poles
by the sign bit gives answers that flip with the BLAS kernel. Here every computed pole ``λ``
(of ``A_b``, ``A`` after diagonal balancing, with unit left and right eigenvectors ``y``, ``x``)
is first corrected by its first-order residual term,

    λ_c = λ + c,   c = y*(A_b x − λ x) / (y*x),

which removes the eigensolver's own error to first order, and then gets a *band* of
uncertainty, the largest of three terms:

    band(λ) = max( rtol·|λ_c|,   |c|,   10·eps·κ_c(λ) ),   κ_c = |y|ᵀ|A_b||x| / |y*x|

- ``rtol·|λ_c|``: a damping-ratio floor (``rtol = 1e-9`` by default: a pole with damping below a
  billionth is called marginal, whatever its size);
- ``|c|``: the size of the correction itself; after it the error is of second order, so this is
  a margin on the first-order reasoning, not an estimate of what is left;
- ``10·eps·κ_c``: the first-order effect of an elementwise relative perturbation
  ``|E| ≤ eps·|A|`` of the data (what forming ``A`` as a closed loop ``A + B K C`` or a change
  of state leaves behind, and the rounding of the residual), with a factor 10 of margin. It is
  invariant under diagonal scaling, so a graded matrix keeps the accuracy of its slow poles.

``κ(λ) = 1/|y*x|`` is capped at ``1/√eps``: for a defective eigenvalue first-order theory does
not hold, and the cap makes ``κ_c`` (and so the band) large.

Measured on the SCARA S/KS closed loop near γ_opt (a fixed design pole at ``-1e-4`` beside a
controller pole at ``-1.2e5``): LAPACK returns ``-1.0199e-4``, the correction gives
``-1.0000001e-4`` (40-digit inverse iteration: ``-1e-4``). A normwise band
``eps·‖A_b‖·κ(λ)`` there is ``4e-3``, forty times the pole's distance to the axis, and refused a
correct controller on some kernels; the band above is ``2e-6``. A pole is

A system is stable only when every pole is stable; a borderline pole makes it not stable and the
verdict says ``borderline=True``, so that a caller can state the reason instead of picking a side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ._validate import finite_lti
from .errors import DimensionError

__all__ = ["StabilityVerdict", "pole_stability", "stability"]

DEFAULT_RTOL = 1e-9  # damping-ratio floor: below it a pole is on the boundary
_SAFETY = 10.0  # margin on the elementwise data-rounding term
_EPS = np.finfo(float).eps
_KAPPA_CAP = 1.0 / np.sqrt(_EPS)  # defective eigenvalues: first-order theory does not apply


@dataclass(frozen=True)
class StabilityVerdict:
    """Stability of a system from its poles.

    Attributes
    ----------
    stable : bool
        Every pole is stable beyond its band (and beyond ``margin``).
    borderline : bool
        Some pole lies within its rounding band of the stability boundary (or within ``margin``);
        the answer there depends on rounding, not on the system.
    n_unstable : int
        Poles that are unstable beyond their band.
    abscissa : float
        Spectral abscissa ``max Re λ`` (continuous) or spectral radius (discrete); ``-inf``
        (``0`` discrete) for a system without states.
    worst_pole : complex or None
        The pole that decides the verdict (largest ``Re λ + band`` or ``|λ| + band``).
    band : float
        The rounding band of ``worst_pole`` (``0`` without states).
    discrete : bool
        Whether the discrete-time (unit circle) criterion was used.
    """

    stable: bool
    borderline: bool
    n_unstable: int
    abscissa: float
    worst_pole: complex | None
    band: float
    discrete: bool = False

    def __bool__(self) -> bool:
        return self.stable

    def describe(self) -> str:
        """One line for a message or a log: the verdict and the deciding pole."""
        if self.worst_pole is None:
            return "stable (no states)"
        p = f"pole {self.worst_pole:.6g} (rounding band {self.band:.2g})"
        if self.stable:
            return f"stable; least stable {p}"
        if self.n_unstable:
            return f"unstable: {self.n_unstable} pole(s) beyond rounding, worst {p}"
        return f"marginal: {p} is on the stability boundary to working precision"


def _poles_and_bands(A: np.ndarray, rtol: float) -> tuple[np.ndarray, np.ndarray]:
    Ab, _ = scipy.linalg.matrix_balance(A, permute=False)
    w, vl, vr = scipy.linalg.eig(Ab, left=True, right=True)
    yx = np.einsum("ij,ij->j", vl.conj(), vr)  # y*x of unit vectors: small when ill-conditioned
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.minimum(np.where(np.abs(yx) > 0, 1.0 / np.abs(yx), np.inf), _KAPPA_CAP)
        # first-order correction of each computed eigenvalue from its residual
        corr = np.einsum("ij,ij->j", vl.conj(), Ab @ vr - vr * w) / yx
        # componentwise condition |y|ᵀ|A_b||x| / |y*x|: the same in A's and A_b's coordinates
        kappa_c = np.einsum("ij,ik,kj->j", np.abs(vl), np.abs(Ab), np.abs(vr)) * kappa
    # no correction where first-order theory fails (defective or near-multiple eigenvalues):
    # their band is the capped κ_c term, large by construction
    corr = np.where(np.isfinite(corr) & (np.abs(yx) * _KAPPA_CAP > 1.0), corr, 0.0)
    wc = w + corr
    data = _SAFETY * _EPS * kappa_c
    return wc, np.maximum(rtol * np.abs(wc), np.maximum(np.abs(corr), data))


def pole_stability(
    A, *, discrete: bool = False, rtol: float = DEFAULT_RTOL, margin: float = 0.0
) -> StabilityVerdict:
    """Stability verdict of the state matrix ``A`` (see the module docstring for the bands).

    Parameters
    ----------
    A : array_like, (n, n)
        State matrix with finite entries.
    discrete : bool
        Unit-circle criterion instead of the left half-plane.
    rtol : float
        Damping-ratio floor of the band (keyword-only).
    margin : float
        Extra absolute margin a stable pole must keep: ``Re λ < −band − margin`` (``|λ| < 1 −
        band − margin``). Poles inside it count as borderline.

    Examples
    --------
    >>> pole_stability([[-1.0, 0.0], [0.0, -1e-6]]).stable
    True
    >>> v = pole_stability([[0.0, 1.0], [0.0, -2.0]])  # an integrator
    >>> v.stable, v.borderline, v.n_unstable
    (False, True, 0)
    >>> pole_stability([[1e-3]]).n_unstable
    1
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise DimensionError(f"A must be a square matrix; got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise DimensionError("A has non-finite entries (nan or inf): no poles can be computed")
    if A.shape[0] == 0:
        return StabilityVerdict(True, False, 0, 0.0 if discrete else -np.inf, None, 0.0, discrete)
    w, band = _poles_and_bands(A, rtol)
    dist = (np.abs(w) - 1.0) if discrete else w.real  # signed distance past the boundary
    unstable = dist > band
    stable_p = dist < -(band + margin)
    score = dist + band
    k = int(np.argmax(score))
    return StabilityVerdict(
        stable=bool(np.all(stable_p)),
        borderline=bool(np.any(~stable_p & ~unstable)),
        n_unstable=int(np.count_nonzero(unstable)),
        abscissa=float(np.max(np.abs(w)) if discrete else np.max(w.real)),
        worst_pole=complex(w[k]),
        band=float(band[k]),
        discrete=discrete,
    )


def stability(sys, *, rtol: float = DEFAULT_RTOL, margin: float = 0.0) -> StabilityVerdict:
    """Stability verdict of a ``control`` system (its realization's poles).

    A state-space realization's poles include uncontrollable and unobservable modes: this is
    internal stability of the realization, as a closed loop ``F_l(P, K)`` needs.

    Examples
    --------
    >>> import control as ct
    >>> stability(ct.tf([1.0], [1.0, 1.0])).stable
    True
    >>> stability(ct.tf([1.0], [1.0, -1.0])).describe()
    'unstable: 1 pole(s) beyond rounding, worst pole 1+0j (rounding band 1e-09)'
    """
    import control as ct  # here: robustctl.stability is imported without python-control

    finite_lti("sys", sys)  # before ct.ss: a tf with NaN coefficients hangs SLICOT TD04AD
    ss = sys if isinstance(sys, ct.StateSpace) else ct.ss(sys)
    discrete = bool(ss.dt)  # 0 or None: continuous; True or a sampling time: discrete
    return pole_stability(np.asarray(ss.A), discrete=discrete, rtol=rtol, margin=margin)

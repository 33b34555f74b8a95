"""γ-optimal and fixed-γ H-infinity synthesis on a generalized plant, verified.

γ is decided by the exact Riccati test of :mod:`robustctl.hinf.feasibility` (scipy Schur
factorisations of the two Hamiltonians, Parrott bound, spectral-radius coupling): bracketed from the
Parrott lower bound by doubling, then bisected geometrically until ``γ_hi / γ_lo - 1 <= rtol``. A
"feasible" verdict of that test is a proof up to rounding, an "infeasible" one is not: on plants
whose poles span 1e-4..1e4 rad/s it said "infeasible" at every γ up to 7e9 although γ = 2.31 is
achieved. So "infeasible" verdicts are cross-checked by building SLICOT's controller at that γ and
measuring its closed loop (while bracketing, for the final lower bound, and at every step once the
test has been caught wrong on the plant; see ``_Search``). The
controller at the final γ is SLICOT SB10FD's (Glover–Doyle central controller with SLICOT's loop
shifting for ``D11``/``D22``; SB10AD ``job = 4`` as a fallback): one call, instead of
``control.hinfsyn``'s SB10AD search from γ = 1e100. It is then verified independently:
closed-loop poles (internal stability) and ``‖F_l(P, K)‖∞ <= γ`` by SLICOT AB13DD; both are
recorded in :class:`HinfResult`. Stability is decided by :func:`robustctl.stability.pole_stability`
(rounding bands), the verdict :func:`robustctl.norms.hinf_norm` applies too.

All the small dense kernels run with BLAS limited to one thread
(:func:`robustctl._threads.single_blas_thread`): with OpenBLAS's default two threads, these
problems ran 4–170x slower on the development machine (issue 4).
"""

from __future__ import annotations

import logging
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass

import control as ct
import numpy as np

from .._backends import require
from .._names import closed_loop_named, controller_named
from .._summary import Summarized, Summary, num, system
from .._threads import single_blas_thread
from ..errors import AssumptionError, DimensionError, InfeasibleError, SolverError
from ..lft import lft_lower
from ..norms import hinf_norm
from ..plant import GeneralizedPlant, Partition, as_generalized_plant
from ..progress import log_progress
from ..stability import pole_stability
from .assumptions import HinfAssumptions
from .design_plant import as_state_space, check_counts, check_regularize, design_plant
from .feasibility import RiccatiTest, gamma_feasible, normalize

_log = logging.getLogger("robustctl.hinf")

__all__ = ["HinfResult", "hinfsyn"]

_GAMMA_MAX = 1e12  # no stabilising controller below this: report infeasible
_NORM_SLACK = 1e-6  # relative slack when checking ‖F_l(P, K)‖∞ <= γ (AB13DD accuracy)
_BACKOFF_STEPS = 6  # controller tried at γ (1 + rtol)^k, k < 6, until it verifies ...
_COARSE_BACKOFF = (1.01, 1.03, 1.1, 1.3)  # ... then at these multiples of γ


@dataclass(frozen=True, repr=False)
class HinfResult(Summarized):
    """Outcome of an H-infinity synthesis.

    Attributes
    ----------
    K : control.StateSpace
        The controller, ``u = K y`` (positive feedback in the lower LFT, as in SLICOT).
    CL : control.StateSpace
        ``F_l(P, K)`` from the exogenous inputs ``w`` to the errors ``z``.
    gamma : float
        The γ the controller was computed for: the smallest feasible γ of the search, raised
        when SLICOT's central controller there is too ill-conditioned to verify (in ``rtol``
        steps, then by up to 30 %, or to the smallest γ whose controller the search verified);
        ``gamma / gamma_lower`` shows the gap to the lower bound.
    P : control.StateSpace
        The generalized plant the controller was designed on (``regularization`` says if it
        differs from the one passed in).
    assumptions : HinfAssumptions
        A1–A4 as computed for ``P`` (discrete time: for its Tustin image, where the
        imaginary axis stands for the unit circle).
    iterations : int
        Number of fixed-γ syntheses run.
    verified_norm : float
        ``‖F_l(P, K)‖∞`` computed independently (SLICOT AB13DD); ``<= gamma``. Discrete time:
        on the unit circle, for the discrete closed loop.
    peak_frequency : float
        Frequency [rad/s] of that peak (discrete time: in ``[0, π/dt]``).
    stable : bool
        Closed loop internally stable: every pole in the open left half-plane (inside the unit
        circle) beyond its rounding band (:func:`robustctl.stability.stability`); a controller
        is only accepted with such a loop.
    max_pole_real : float
        Largest real part of the closed-loop poles; discrete time: the spectral radius minus
        one (the distance past the unit circle), so ``stable`` means ``max_pole_real < 0``
        either way.
    gamma_lower : float
        Largest γ found infeasible: the Riccati test fails there and SLICOT's central controller
        there does not achieve it (or the Parrott bound, or, when the optimum is 0 to working
        precision, the first decade without a verified controller). ``gamma / gamma_lower - 1
        <= rtol`` for a γ-optimal search unless ``gamma`` was raised (see above). ``nan`` for a
        fixed-γ synthesis.
    rcond : tuple of float
        SLICOT's reciprocal condition estimates (control / measurement transformations, X and Y
        Riccati equations) at ``gamma``.
    regularization : str
        Empty, or what ``regularize=`` changed in the plant.
    """

    K: ct.StateSpace
    CL: ct.StateSpace
    gamma: float
    P: ct.StateSpace
    assumptions: HinfAssumptions
    iterations: int
    verified_norm: float
    peak_frequency: float
    stable: bool
    max_pole_real: float
    gamma_lower: float
    rcond: tuple[float, ...]
    regularization: str = ""

    def _summary(self) -> Summary:
        return hinf_summary("H∞ synthesis", self, f"γ = {num(self.gamma)}", [
            ("γ", f"{num(self.gamma)} (lower bound {num(self.gamma_lower)}, "
                  f"{self.iterations} γ iterations)"),
            ("verified ‖F_l(P,K)‖∞", f"{num(self.verified_norm)} at "
                                     f"{num(self.peak_frequency, 4)} rad/s"),
        ])


def hinf_summary(title: str, res, measure: str, first: list) -> Summary:
    """The summary shared by :class:`HinfResult` and :class:`~robustctl.hinf.H2Result`."""
    verdict = "stable" if res.stable else "NOT stable"
    failing = res.assumptions.failures()
    rows = [*first,
            ("controller K", system(res.K)),
            ("plant P", system(res.P)),
            ("closed loop", f"{verdict}, max Re(pole) = {num(res.max_pole_real, 4)}"),
            ("assumptions", "A1–A4 hold" if not failing else f"{', '.join(failing)} fail"),
            ("min rcond", num(min(res.rcond), 3) if res.rcond else "n.a.")]
    if res.regularization:
        rows.append(("regularization", res.regularization))
    return Summary(title, f"{measure}, controller order {res.K.nstates}, closed loop {verdict}",
                   tuple(rows), ("K", "CL", "P"))


@dataclass(frozen=True)
class _Controller:
    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    rcond: tuple[float, ...]
    cl: ct.StateSpace
    max_pole_real: float


# SLICOT INFO codes: 1-4 rank tests (A2-A4); the others at a γ mean "no controller here"
_RANK_INFO = {1: "A3", 2: "A4", 3: "A2", 4: "A2"}


def _slicot_call(routine: str, part: Partition, gamma: float, slycot):
    """Controller matrices from SB10FD or SB10AD (job 4) at γ, or ``None`` when SLICOT refuses."""
    A, B = part.A, np.hstack([part.B1, part.B2])
    C = np.vstack([part.C1, part.C2])
    D = np.block([[part.D11, part.D12], [part.D21, part.D22]])
    ncon, nmeas = part.B2.shape[1], part.C2.shape[0]
    args = (part.n, B.shape[1], C.shape[0], ncon, nmeas, gamma, A, B, C, D)
    try:
        if routine == "SB10FD":
            Ak, Bk, Ck, Dk, rcond = slycot.sb10fd(*args)
        else:
            out = slycot.sb10ad(*args, job=4)
            Ak, Bk, Ck, Dk, rcond = out[1], out[2], out[3], out[4], out[9]
    except Exception as exc:  # slycot's SlycotArithmeticError carries SLICOT's INFO
        info = getattr(exc, "info", None)
        if info in _RANK_INFO:
            name = _RANK_INFO[info]
            raise AssumptionError(f"{name} fails at SLICOT {routine}'s tolerance (INFO = {info}): "
                                  f"{str(exc).strip()} Remedy: see regularize=.",
                                  assumption=name) from exc
        if info == 5:
            raise SolverError(f"SLICOT {routine} failed at gamma = {gamma:.6g}: {exc}") from exc
        return None
    return Ak, Bk, Ck, Dk, tuple(float(r) for r in rcond)


def _slicot_controller(P: ct.StateSpace, part: Partition, gamma: float,
                       slycot) -> _Controller | None:
    """The central controller at γ with an internally stable closed loop, or ``None``.

    SB10FD (Glover–Doyle formulas at a given γ) first; SB10AD's ``job = 4`` as a fallback (it
    refused achievable γ values on random plants, INFO = 6, where SB10FD succeeded).
    """
    for routine in ("SB10FD", "SB10AD"):
        out = _slicot_call(routine, part, gamma, slycot)
        if out is None:
            continue
        Ak, Bk, Ck, Dk, rcond = out
        try:
            cl = lft_lower(P, ct.ss(Ak, Bk, Ck, Dk))
        except DimensionError:  # I - D22 Dk singular: an ill-posed loop
            continue
        if not np.all(np.isfinite(cl.A)):
            continue
        verdict = pole_stability(np.asarray(cl.A, dtype=float))
        if verdict.stable:  # beyond rounding: the same verdict as hinf_norm's below
            return _Controller(Ak, Bk, Ck, Dk, rcond, cl, verdict.abscissa)
    return None


@dataclass
class _Search:
    """γ search: the exact Riccati test, cross-checked by SLICOT's controller where it says no.

    The Riccati test proves feasibility up to rounding but not infeasibility: on plants with
    poles spread over 1e-4..1e4 rad/s (D-scaled SCARA joints, an integrator beside D-scale
    poles at 1e-3) the Hamiltonians' slow eigenvalues lose their digits and the test says
    "infeasible" at γ values that the central controller achieves. So a "no" is cross-checked
    (``check=True``) by building SLICOT's controller at γ and measuring its closed loop
    (:meth:`certified`): while bracketing always, in the bisection once the test has been
    caught wrong on this plant (``distrust``; the bisection's result is always checked).
    """

    plant: RiccatiTest
    verbose: bool
    certify: Callable[[float], bool] = lambda gamma: False
    iterations: int = 0
    distrust: bool = False

    def test(self, gamma: float, *, check: bool = False, confirm: bool = False) -> bool:
        """Riccati test at γ; ``check``: a "no" is cross-checked by the closed loop;
        ``confirm``: a "yes" counts only if the closed loop confirms it."""
        self.iterations += 1
        ok = gamma_feasible(self.plant, gamma)
        how = "Riccati"
        if not ok and (check or self.distrust) and self.certify(gamma):
            ok, how, self.distrust = True, "closed loop (Riccati test said no)", True
        elif ok and confirm and not self.certify(gamma):
            ok, how = False, "Riccati, but no controller achieves it"
        log_progress(_log, f"hinfsyn: iteration {self.iterations:2d}  gamma = {gamma:.6g}  "
                     f"{'feasible' if ok else 'infeasible'} ({how})", verbose=self.verbose)
        return ok

    def bracket_up(self, lo: float, start: float) -> tuple[float, float]:
        """Raise γ from ``start`` (x2, later x10) until feasible; ``lo``: a known lower bound."""
        gamma = start
        while not self.test(gamma, check=True):
            # doubling keeps the bisection bracket small; decades once γ is far off
            lo, gamma = gamma, gamma * (2.0 if gamma < 100.0 * start else 10.0)
            if gamma > _GAMMA_MAX:
                raise InfeasibleError(
                    "hinfsyn: no internally stabilising controller achieves gamma <= "
                    f"{_GAMMA_MAX:g}. Check that the plant is stabilisable from u and "
                    "detectable from y with the channel counts given.",
                    status="no admissible controller", best=None)
        return lo, gamma

    def bisect(self, lo: float, hi: float, rtol: float) -> tuple[float, float]:
        """Geometric bisection between an infeasible ``lo`` (> 0) and a feasible ``hi``.

        The final ``lo`` is cross-checked; if SLICOT's controller achieves it, the Riccati test
        was wrong below ``hi`` and the bisection restarts beneath ``lo`` cross-checking every
        step.
        """
        while True:
            while hi / lo - 1.0 > rtol:
                mid = math.sqrt(lo * hi)
                if self.test(mid):
                    hi = mid
                else:
                    lo = mid
            if self.distrust or not self.certify(lo):
                return lo, hi
            self.distrust, hi = True, lo
            log_progress(_log, f"hinfsyn: gamma = {lo:.6g} achieved by the controller although "
                         "the Riccati test said no: searching lower with closed-loop checks",
                         verbose=self.verbose)
            lo = self._below(lo)
            if lo <= 0.0:
                return 0.0, hi

    def _below(self, hi: float) -> float:
        """A γ below ``hi`` that is infeasible for both tests (halving), or 0."""
        floor = self.plant.parrott
        gamma = max(0.5 * hi, floor * (1.0 + 1e-9))
        while self.test(gamma, check=True):
            if gamma <= max(floor, 1e-12) * (1.0 + 1e-6):
                return 0.0 if floor <= 0.0 else floor
            gamma = max(0.5 * gamma, floor * (1.0 + 1e-9))
        return gamma

    def optimal(self, rtol: float) -> tuple[float, float]:
        """(largest infeasible γ, smallest feasible γ) of the γ-optimal search."""
        lower = self.plant.parrott
        lo, hi = self.bracket_up(lower, max(2.0 * lower, 1.0) if lower > 0 else 1.0)
        # no positive lower bound yet: come down by decades. As γ -> 0 the Hamiltonians' 1/γ²
        # terms swamp the data and the test says "yes" where no controller can be built (seen
        # at γ = 3e-9 on random plants with γ_opt = 0): each step down needs the closed loop
        while lo <= 0.0:
            if not self.test(hi / 10.0, check=True, confirm=True):
                lo = hi / 10.0
            else:
                hi /= 10.0
                if hi < 1e-12:  # the optimum is 0 to working precision
                    return 0.0, hi
        return self.bisect(lo, hi, rtol)


def _check_options(gamma_range, rtol, regularize):
    if not (isinstance(rtol, numbers.Real) and 0.0 < rtol < 1.0):
        raise DimensionError(f"hinfsyn: rtol must be a float in (0, 1), got {rtol!r}")
    if gamma_range is not None:
        try:
            lo, hi = (float(g) for g in gamma_range)
        except (TypeError, ValueError):
            raise DimensionError(f"hinfsyn: gamma_range must be a pair (lo, hi), got "
                                 f"{gamma_range!r}") from None
        if not (0.0 <= lo <= hi < math.inf) or hi == 0.0:
            raise DimensionError(f"hinfsyn: gamma_range must satisfy 0 <= lo <= hi < inf, hi > 0; "
                                 f"got {gamma_range!r}")
        gamma_range = (lo, hi)
    check_regularize(regularize, "hinfsyn")
    return gamma_range


def _run_search(search: _Search, gamma_range, rtol: float) -> tuple[float, float]:
    """Return (gamma, gamma_lower) honouring ``gamma_range``."""
    if gamma_range is None:
        lo, hi = search.optimal(rtol)
        return hi, lo
    lo, hi = gamma_range
    if not search.test(hi, check=True):
        _, best = search.optimal(rtol)
        raise InfeasibleError(
            f"hinfsyn: gamma_range = ({lo:g}, {hi:g}) is not achievable: the best gamma found is "
            f"{best:.6g} (relative tolerance {rtol:g}). Widen the range to include it, or relax "
            "the weights.", status="gamma_range infeasible", best=best)
    if lo == hi:
        return hi, math.nan
    if lo > 0 and search.test(lo, check=True):
        return lo, math.nan
    floor = max(lo, search.plant.parrott)
    if floor <= 0.0:
        lo, hi = search.optimal(rtol)
        return hi, lo
    lo, hi = search.bisect(floor, hi, rtol)
    return hi, lo


def _verified(P: ct.StateSpace, part: Partition, gamma: float, slycot):
    """SLICOT's controller at γ and its closed-loop norm if it achieves γ, else ``None``."""
    ctrl = _slicot_controller(P, part, gamma, slycot)
    if ctrl is None:
        return None
    norm = hinf_norm(ctrl.cl)
    return (ctrl, norm) if norm.value <= gamma * (1.0 + _NORM_SLACK) + 1e-12 else None


def _certifier(P: ct.StateSpace, part: Partition, slycot, verified: dict):
    """``γ -> bool``: SLICOT's controller at γ is stabilising and achieves γ (kept in
    ``verified``); SLICOT's refusals (rank tests at its own tolerances) count as "no"."""

    def certify(gamma: float) -> bool:
        try:
            out = _verified(P, part, gamma, slycot)
        except (AssumptionError, SolverError):
            return False
        if out is not None:
            verified[gamma] = out
        return out is not None

    return certify


def _controller(P: ct.StateSpace, part: Partition, gamma: float, rtol: float, slycot,
                verified: dict):
    """SLICOT's controller at the feasible γ, verified.

    Near γ_opt a Riccati solution blows up and the central controller can be too
    ill-conditioned to verify; γ is then raised, first in ``rtol`` steps, then by up to 30 %
    (seen on plants with a dozen unstable poles), and ``gamma_lower`` keeps the proven bound.
    """
    trials = [gamma * (1.0 + rtol) ** k for k in range(_BACKOFF_STEPS)]
    trials += [gamma * f for f in _COARSE_BACKOFF if gamma * f > trials[-1]]
    if gamma in verified:  # the search built and checked it already
        return (gamma, *verified[gamma])
    # the smallest γ above this one that the search built a verified controller for
    fallback = min((g for g in verified if g > gamma), default=None)
    worst = math.nan
    for trial in trials:
        ctrl = _slicot_controller(P, part, trial, slycot)
        if ctrl is None:
            continue
        norm = hinf_norm(ctrl.cl)
        if norm.value <= trial * (1.0 + _NORM_SLACK) + 1e-12:
            return trial, ctrl, norm
        worst = norm.value
        if fallback is not None and trial >= fallback:
            break
    if fallback is not None:
        return (fallback, *verified[fallback])
    raise SolverError(
        f"hinfsyn: gamma = {gamma:.8g} passes the Riccati test but SLICOT SB10FD/SB10AD gave no "
        f"verified stabilising controller up to gamma = {trials[-1]:.8g} (last closed-loop norm "
        f"{worst:.8g}); the problem is badly conditioned: rescale the plant's channels "
        "(units), or use a larger rtol.")


def hinfsyn(P, nmeas: int | None = None, ncon: int | None = None, *,
            gamma_range: tuple[float, float] | None = None, rtol: float = 1e-4,
            regularize: float | None = None, verbose: bool = False) -> HinfResult:
    """H-infinity synthesis on a generalized plant: γ-optimal (bisection) or at a fixed γ.

    ``P`` has inputs ``(w, u)`` and outputs ``(z, y)``; the controller ``u = K y`` (lower LFT)
    makes ``‖F_l(P, K)‖∞ < γ`` with ``F_l`` internally stable. Assumptions A1–A4 are computed
    first (see :mod:`robustctl.hinf.assumptions`); afterwards the closed-loop poles and the
    closed-loop norm are verified independently.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        Continuous- or discrete-time generalized plant (a
        :class:`~robustctl.plant.GeneralizedPlant` brings its channel counts; its uncertainty
        channels count as performance channels). A discrete plant is designed on its Tustin
        image and verified in discrete time (:mod:`robustctl.hinf.discrete`).
    nmeas, ncon : int, optional
        Number of measurements (the last outputs) and controls (the last inputs); needed for a
        bare StateSpace, implied by a GeneralizedPlant.
    gamma_range : (float, float), optional
        Search only in ``[lo, hi]``: the smallest achievable γ in the range is returned.
        ``(g, g)`` is a fixed-γ synthesis. Default: the γ-optimal search.
    rtol : float
        Relative tolerance of the γ bisection: ``gamma / gamma_lower - 1 <= rtol``.
    regularize : float, optional
        ``eps > 0``: when A1, A3 or A4 fail, design on ``P(s + eps)`` (every pole and zero moved
        left by ``eps``); when A2 fails, add ``eps``-weighted control / noise channels. The
        change is recorded in ``HinfResult.regularization`` and the result's ``P``. Default:
        failing assumptions raise.
    verbose : bool
        Print one line per fixed-γ test on stderr (logger ``robustctl.hinf``).

    Returns
    -------
    HinfResult

    Raises
    ------
    AssumptionError
        A1–A4 fail (``.assumption`` names which); the message names the channels and a remedy.
    InfeasibleError
        ``gamma_range`` contains no achievable γ (``.best`` is the best γ found), or no
        stabilising controller exists.
    DimensionError
        Bad arguments, or NaN/inf coefficients in ``P`` (checked before any SLICOT call).
    SolverError
        SLICOT fails, or the verification contradicts it.

    Examples
    --------
    python-control's SB10AD test plant:

    >>> import control as ct
    >>> P = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])
    >>> res = hinfsyn(P, 1, 1)
    >>> res.stable, res.verified_norm < 1e-12, round(float(res.K.A[0, 0]), 6)
    (True, True, -3.0)

    A discrete plant (sampling time 0.1 s) gets a discrete controller:

    >>> Pd = ct.ss(0.5, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]], dt=0.1)
    >>> rd = hinfsyn(Pd, 1, 1)
    >>> rd.K.dt, rd.stable, rd.verified_norm <= rd.gamma * (1 + 1e-6)
    (0.1, True, True)
    """
    if isinstance(P, GeneralizedPlant):
        gp = as_generalized_plant(P, nmeas, ncon, caller="hinfsyn")
        P, nmeas, ncon = gp.P, gp.nmeas, gp.ncon
    P = original = as_state_space(P, "hinfsyn", discrete_ok=True)
    check_counts(P, nmeas, ncon, "hinfsyn")
    gamma_range = _check_options(gamma_range, rtol, regularize)
    if P.dt:
        from .discrete import discrete_hinfsyn

        T = 1.0 if P.dt is True else float(P.dt)
        res = discrete_hinfsyn(P, nmeas, ncon, T, gamma_range=gamma_range, rtol=float(rtol),
                               regularize=regularize, verbose=verbose, hinfsyn=hinfsyn,
                               result=HinfResult)
        controller_named(res.K, original, nmeas, ncon)
        return res
    slycot = require("slycot", "H-infinity synthesis (SLICOT SB10AD)")
    with single_blas_thread():
        design = design_plant(P, nmeas, ncon, regularize=regularize, verbose=verbose,
                              caller="hinfsyn")
        P, part, assumptions, note = (design.P, design.part, design.assumptions,
                                      design.regularization)
        verified: dict[float, tuple[_Controller, object]] = {}
        test = RiccatiTest.build(normalize(part))
        search = _Search(test, verbose, _certifier(P, part, slycot, verified))
        gamma, lower = _run_search(search, gamma_range, float(rtol))
        gamma, ctrl, norm = _controller(P, part, gamma, float(rtol), slycot, verified)
        cl = closed_loop_named(ctrl.cl, original, nmeas, ncon)
    K = controller_named(ct.ss(ctrl.Ak, ctrl.Bk, ctrl.Ck, ctrl.Dk), original, nmeas,
                         ncon)
    return HinfResult(K=K, CL=cl, gamma=float(gamma), P=P, assumptions=assumptions,
                      iterations=search.iterations, verified_norm=norm.value,
                      peak_frequency=norm.omega, stable=ctrl.max_pole_real < 0.0,
                      max_pole_real=ctrl.max_pole_real, gamma_lower=float(lower),
                      rcond=ctrl.rcond, regularization=note)

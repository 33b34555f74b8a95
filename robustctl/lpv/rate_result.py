"""The result of a rate-bounded (parameter-dependent Lyapunov) synthesis: K(p, ṗ) per point."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import control as ct
import numpy as np

from ..errors import DimensionError, SolverError
from ..plant import Partition
from ._pdl import LyapunovForm
from ._plant import closed_loop, partition
from ._reconstruct import _stacked, _transformed, _transformed_hinted
from .gridded import GriddedSystem
from .polytope import PolytopicSystem
from .result import _undo_d22

__all__ = ["RateBoundedResult", "controller_data", "lyapunov_pair", "rate_residual"]

# Points whose basic LMIs controllers_along factorises as one stack: a bound on the work redone
# after a point where the previous ρ fails (none does along the SCARA trajectories).
_CHUNK = 512


def lyapunov_pair(form: LyapunovForm, Rk, Sk, p, pdot):
    """``R(p), S(p), Ṙ, Ṡ`` from the coefficients (in the design's scaled coordinates)."""
    f = form.values(p)
    q = form.rates(p, np.asarray(pdot, dtype=float))[0]
    R = np.tensordot(f, np.asarray(Rk), axes=1)
    S = np.tensordot(f, np.asarray(Sk), axes=1)
    dR = np.tensordot(q, np.asarray(Rk), axes=1)
    dS = np.tensordot(q, np.asarray(Sk), axes=1)
    return (R + R.T) / 2, (S + S.T) / 2, (dR + dR.T) / 2, (dS + dS.T) / 2


def controller_data(v: Partition, R, S, dR, dS, gamma: float, rho_hint=None):
    """Controller ``[[Ak, Bk], [Ck, Dk]]`` at one (p, ṗ) (module :mod:`.rate_bounded`), or None.

    With ``M = I`` and ``N = I − S R``, ``Π1 = [[R, I], [I, 0]]`` is constant up to R and
    ``Xcl Π1 = Π2 = [[I, S], [0, Nᵀ]]``, so ``Π1ᵀ Ẋcl Π1 = Π1ᵀ Π̇2 − Π2ᵀ Π̇1 =
    [[−Ṙ, −(S Ṙ)ᵀ], [−S Ṙ, Ṡ]]`` (using ``Ṅᵀ = −(Ṙ S + R Ṡ)``). The diagonal joins Ψ; the
    off-diagonal sits where Â does, so ``Â = Â' + S Ṙ`` where ``Â'`` solves the basic LMI with
    ``Ψ + diag(−Ṙ, Ṡ, 0, 0)``; then the change of variables of Gahinet & Apkarian (1994).
    """
    out = _transformed(v, R, S, gamma, (dR, dS), rho_hint)
    if out[0] is None:
        return None
    Oh, rho = out
    Om = _change_of_variables(v, R, S, dR, Oh)
    return Om if np.all(np.isfinite(Om)) else None, rho


def _change_of_variables(v: Partition, R, S, dR, Oh: np.ndarray) -> np.ndarray:
    """``[[Ak, Bk], [Ck, Dk]]`` from Ω̂ (:func:`controller_data`); leading (stack) axes allowed."""
    n = v.A.shape[-1]
    Ah, Bh, Ch, Dk = (Oh[..., :n, :n] + S @ dR, Oh[..., :n, n:], Oh[..., n:, :n],
                      Oh[..., n:, n:])
    N = np.eye(n) - S @ R
    Ck = Ch - Dk @ v.C2 @ R
    Bk = np.linalg.solve(N, Bh - S @ v.B2 @ Dk)
    Ak = np.linalg.solve(N, Ah - N @ Bk @ v.C2 @ R - S @ v.B2 @ Ck
                         - S @ (v.A + v.B2 @ Dk @ v.C2) @ R)
    return _stacked([[Ak, Bk], [Ck, Dk]])


def _lyapunov_stack(form: LyapunovForm, Rk, Sk, P: np.ndarray, Pd: np.ndarray):
    """:func:`lyapunov_pair` at the rows of ``P`` and ``Pd``, as ``(N, n, n)`` stacks.

    The sums over the basis are taken point by point, as :func:`lyapunov_pair` takes them: the
    controller rebuilt from R, S amplifies a rounding difference in them ~1e9-fold (a batched
    product sums in another order), and the stack is meant to give the row-by-row controllers.
    """
    out = [np.empty((P.shape[0], *np.shape(X)[1:])) for X in (Rk, Sk, Rk, Sk)]
    for i, (p, pd) in enumerate(zip(P, Pd, strict=True)):
        f, q = form.values(p), form.rates(p, pd[None, :])[0]
        for M, w, X in zip(out, (f, f, q, q), (Rk, Sk, Rk, Sk), strict=True):
            M[i] = np.tensordot(w, np.asarray(X), axes=1)
    return tuple((M + np.swapaxes(M, -1, -2)) / 2 for M in out)


def _combined(parts: list[Partition], alpha: np.ndarray) -> Partition:
    """:meth:`Partition.combine` at each row of ``alpha``, stacked (point by point, as above)."""
    mats = {}
    for name in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"):
        X = np.stack([getattr(v, name) for v in parts])
        mats[name] = np.stack([np.tensordot(a, X, axes=1) for a in alpha])
    return replace(parts[0], **mats)


def _rows(v: Partition, sl: slice) -> Partition:
    """The points ``sl`` of a stacked Partition."""
    mats = {f.name: getattr(v, f.name)[sl] for f in fields(v)
            if isinstance(getattr(v, f.name), np.ndarray)}
    return replace(v, **mats)


def closed_lyapunov(R, S, dR, dS):
    """``Xcl = [[S, I − SR], [I − RS, RSR − R]]`` and its time derivative."""
    n = R.shape[0]
    I = np.eye(n)
    X = np.block([[S, I - S @ R], [I - R @ S, R @ S @ R - R]])
    dX = np.block([[dS, -dS @ R - S @ dR],
                   [-dR @ S - R @ dS, dR @ S @ R + R @ dS @ R + R @ S @ dR - dR]])
    return (X + X.T) / 2, (dX + dX.T) / 2


def rate_residual(v: Partition, data, R, S, dR, dS, gamma: float) -> float:
    """Largest eigenvalue, relative to γ, of the closed-loop BRL with ``Ẋcl`` where Xcl = I.

    ``data`` is the output of :func:`controller_data`; ``inf`` when Xcl is not positive
    definite.
    """
    Om = data[0]
    A, B, C, D = closed_loop(v, Om, v.A.shape[0])
    X, dX = closed_lyapunov(R, S, dR, dS)
    try:
        L = np.linalg.cholesky(X)
    except np.linalg.LinAlgError:
        return np.inf
    Li = np.linalg.inv(L)
    At, Bt, Ct = L.T @ A @ Li.T, L.T @ B, C @ Li.T
    dXt = Li @ dX @ Li.T
    M = np.block([[At + At.T + dXt, Bt, Ct.T],
                  [Bt.T, -gamma * np.eye(B.shape[1]), D.T],
                  [Ct, D, -gamma * np.eye(C.shape[0])]])
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1]) / gamma


@dataclass(frozen=True)
class RateBoundedResult:
    """A scheduled H∞ controller ``K(p, ṗ)`` certified by ``Xcl(p)`` for ``|ṗ_i| ≤ ν_i``.

    Attributes
    ----------
    gamma : float
        L2-gain bound certified (a-posteriori, on ``check_points`` × the rate corners) for every
        trajectory in the box with ``|ṗ_i| ≤ rate_bounds[i]``.
    gamma_opt : float
        γ* of the (R, S) LMIs on ``grid``.
    lyapunov : str
        ``"quadratic"``, ``"affine"`` or ``"basis"``.
    form : LyapunovForm
        The basis functions ``f_k`` of ``R(p) = Σ f_k(p) R_k`` (likewise S).
    rate_bounds : ndarray
        ν (one per parameter).
    grid, check_points : ndarray
        Points of p where the LMIs were imposed, and where the controllers were checked (for a
        GriddedSystem plant: its grid points plus any cutting planes, and the grid refined by
        its cell midpoints, :meth:`GriddedSystem.midpoints`).
    R_coeffs, S_coeffs : ndarray
        ``(K, n, n)`` coefficients in the scaled state coordinates ``x = diag(scaling) x_s``.
    scaling : ndarray
        The diagonal state scaling of the design.
    backoff : float
        ε: (R, S) at ``(1 + ε/2)γ*``, controllers at ``(1 + ε)γ*``.
    conditioning : str
        What the back-off step did.
    plant : PolytopicSystem or GriddedSystem
        The generalized plant; K(p, ṗ) is rebuilt from ``plant.at(p)`` (interpolated between
        the grid points of a GriddedSystem).
    nmeas, ncon : int
        Measurements and controls (last outputs / inputs of ``plant``).
    D22 : ndarray
        The plant's D22 (a loop shift handles a nonzero one).
    solver : str
        cvxpy solver used.
    seconds : float
        Wall time of the synthesis.
    """

    gamma: float
    gamma_opt: float
    lyapunov: str
    form: LyapunovForm
    rate_bounds: np.ndarray
    grid: np.ndarray
    check_points: np.ndarray
    R_coeffs: np.ndarray
    S_coeffs: np.ndarray
    scaling: np.ndarray
    backoff: float
    conditioning: str
    plant: PolytopicSystem | GriddedSystem
    nmeas: int
    ncon: int
    D22: np.ndarray
    solver: str
    seconds: float
    _rho: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def order(self) -> int:
        """States of the scheduled controller (those of the generalized plant)."""
        return self.plant.nstates

    def _verts(self) -> list[Partition]:
        if "verts" not in self._rho:  # split once: simulation loops call this per step
            self._rho["verts"] = partition(self.plant, self.nmeas, self.ncon)
        return self._rho["verts"]

    def _part(self, p) -> Partition:
        return Partition.combine(self._verts(), self.plant.coordinates(p))

    def lyapunov_at(self, p) -> tuple[np.ndarray, np.ndarray]:
        """``(R(p), S(p))`` in the plant's state coordinates."""
        t = self.scaling
        R, S, _, _ = lyapunov_pair(self.form, self.R_coeffs, self.S_coeffs, p,
                                   np.zeros((1, self.plant.nparams)))
        return (R * t[:, None]) * t[None, :], (S / t[:, None]) / t[None, :]

    def _core(self, p, pdot) -> np.ndarray:
        p = np.asarray(p, dtype=float).reshape(-1)
        pdot = np.zeros(p.size) if pdot is None else np.asarray(pdot, dtype=float).reshape(-1)
        # beyond the rate box the basic LMI need not be solvable and no bound holds anyway:
        # the Ẋ-terms use the rate saturated to the design's bounds
        pdot = np.clip(pdot, -self.rate_bounds, self.rate_bounds)
        v = self._part(p).scaled(self.scaling)
        pair = lyapunov_pair(self.form, self.R_coeffs, self.S_coeffs, p, pdot[None, :])
        out = controller_data(v, *pair, (1 + self.backoff) * self.gamma_opt,
                              self._rho.get("hint"))
        if out is None or out[0] is None:
            raise SolverError(
                f"no controller could be rebuilt at p = {p.tolist()}, pdot = {pdot.tolist()} "
                "(outside the design's parameter or rate box?)"
            )
        self._rho["hint"] = out[1]
        return out[0]

    def controller_matrices(self, p, pdot=None):
        """``(Ak, Bk, Ck, Dk)`` of ``K(p, ṗ)`` (ṗ = 0 when not given: a frozen point).

        ṗ outside ``|ṗ_i| ≤ rate_bounds[i]`` is saturated to the bounds (the design says nothing
        about faster variation).
        """
        nk = self.plant.nstates
        return _undo_d22(self._core(p, pdot), self.D22, nk)

    def controllers_along(self, params, rates) -> tuple[np.ndarray, ...]:
        """``(Ak, Bk, Ck, Dk)`` of ``K(p_j, ṗ_j)`` for the rows of ``params`` and ``rates``.

        The controllers of :meth:`controller_matrices` called row by row, stacked ``(N, ., .)``:
        each point's ρ is the previous point's when that one works there (the hint of the
        row-by-row calls), and where it does not, that point alone scans ρ as
        :meth:`controller_matrices` does. The basic LMIs of the points sharing a ρ are factorised
        as stacks, which is what makes rebuilding K at every output time of a simulation cheap.

        Raises
        ------
        DimensionError
            ``params`` and ``rates`` not both ``(N, nparams)``.
        UncertaintyError
            A point outside the design's parameter box.
        SolverError
            A point where no controller can be rebuilt.
        """
        P = np.asarray(params, dtype=float)
        Pd = np.asarray(rates, dtype=float)
        k = self.plant.nparams
        if P.ndim != 2 or P.shape[1] != k or Pd.shape != P.shape:
            raise DimensionError(f"params and rates must both be (N, {k}) arrays; got shapes "
                                 f"{np.shape(params)} and {np.shape(rates)}")
        Pd = np.clip(Pd, -self.rate_bounds, self.rate_bounds)
        alpha = np.array([self.plant.coordinates(p) for p in P])
        v = _combined(self._verts(), alpha).scaled(self.scaling)
        R, S, dR, dS = _lyapunov_stack(self.form, self.R_coeffs, self.S_coeffs, P, Pd)
        g = (1 + self.backoff) * self.gamma_opt
        nk = self.plant.nstates
        Om = np.empty((P.shape[0], nk + self.ncon, nk + self.nmeas))
        j = 0
        while j < P.shape[0]:
            hint = self._rho.get("hint")
            if hint is not None:
                sl = slice(j, min(P.shape[0], j + _CHUNK))
                j += self._hinted(_rows(v, sl), R[sl], S[sl], dR[sl], dS[sl], g, hint, Om[sl])
                if j == sl.stop:
                    continue
            Om[j] = self._core(P[j], Pd[j])  # no ρ yet, or the previous one fails here
            j += 1
        return _undo_d22(Om, self.D22, nk)

    @staticmethod
    def _hinted(v: Partition, R, S, dR, dS, g: float, hint: float, out: np.ndarray) -> int:
        """Controllers at the hint ρ into ``out``, up to the first point where it fails."""
        Oh, ok = _transformed_hinted(v, R, S, g, (dR, dS), hint)
        if Oh is None:
            return 0
        Om = _change_of_variables(v, R, S, dR, Oh)
        ok &= np.all(np.isfinite(Om), axis=(-2, -1))
        m = int(np.argmin(ok)) if not np.all(ok) else ok.size
        out[:m] = Om[:m]
        return m

    def controller_at(self, p, pdot=None) -> ct.StateSpace:
        """The controller ``u = K(p, ṗ) y`` as a state-space system."""
        return ct.ss(*self.controller_matrices(p, pdot))

    def closed_loop_at(self, p, pdot=None) -> ct.StateSpace:
        """``F_l(P(p), K(p, ṗ))``: the frozen map w -> z (at ṗ = 0 unless given)."""
        v = self._part(p)
        Om = self._core(p, pdot)
        t = self.scaling
        # the controller was built on the scaled plant; its input-output map is coordinate free
        return ct.ss(*closed_loop(v.scaled(t), Om, t.size))

"""S/KS/T mixed-sensitivity H-infinity design: :func:`augw` and :func:`mixsyn`.

The generalized plant has inputs ``(w, u)`` and outputs ``(z1, z2, z3, v)`` with
``z1 = W1 (w - G u)``, ``z2 = W2 u``, ``z3 = W3 G u`` and the measured error ``v = w - G u``, so
with ``u = K v`` the closed loop ``w -> z`` is ``[W1 S; W2 K S; W3 T]`` (``S = (I + GK)^-1``,
``T = GK S``). This is python-control's ``augw`` convention (same states order: W1, W2, W3, G),
assembled here directly as matrices.
"""

from __future__ import annotations

import numbers

import control as ct
import numpy as np

from .._names import given
from .._validate import finite_lti, finite_real
from ..errors import AssumptionError, DimensionError
from ..stability import pole_stability
from .synthesis import HinfResult, hinfsyn

__all__ = ["augw", "mixsyn"]


def _proper(name: str, W) -> None:
    if isinstance(W, ct.TransferFunction):
        for i in range(W.noutputs):
            for j in range(W.ninputs):
                num = np.trim_zeros(np.atleast_1d(W.num[i][j]), "f")
                den = np.trim_zeros(np.atleast_1d(W.den[i][j]), "f")
                if num.size > den.size:
                    raise DimensionError(
                        f"mixsyn: weight {name}[{i}, {j}] is improper (numerator degree "
                        f"{num.size - 1} > denominator degree {den.size - 1}). Remedy: add fast "
                        f"poles beyond the bandwidth of interest, e.g. multiply by "
                        f"1/(s/1e3 + 1)^{num.size - den.size}.")


def _constant(name: str, W, size: int) -> ct.StateSpace:
    """A number or a constant matrix as a static weight (a number or 1x1 means ``c·I``)."""
    if isinstance(W, numbers.Real):
        c = finite_real(f"mixsyn: weight {name}", W, DimensionError)
        return ct.ss([], [], [], c * np.eye(size))
    M = np.asarray(W)
    if M.dtype == bool or not np.issubdtype(M.dtype, np.number) or M.ndim > 2:
        raise DimensionError(f"mixsyn: {name} must be None, a number, a constant matrix or an "
                             f"LTI system, got {type(W).__name__} of shape {M.shape}")
    if np.iscomplexobj(M):
        raise DimensionError(f"mixsyn: constant weight {name} must be real, got {W!r}")
    M = np.atleast_2d(M.astype(float))
    if not np.all(np.isfinite(M)):
        raise DimensionError(f"mixsyn: weight {name} has NaN/inf entries ({W!r}); give finite "
                             "numbers")
    if M.shape == (1, 1):
        M = M[0, 0] * np.eye(size)
    return ct.ss([], [], [], M)


def _diagonal(W: ct.StateSpace, size: int) -> ct.StateSpace:
    """``W·I_size`` for a SISO ``W`` (MATLAB's augw broadcasts a SISO weight this way)."""
    I = np.eye(size)
    return ct.ss(*(np.kron(I, np.asarray(x, float)) for x in (W.A, W.B, W.C, W.D)))


def _same_timebase(name: str, W: ct.StateSpace, dt) -> None:
    """A dynamic weight must share the plant's time base (``None``: unspecified, fits any)."""
    if W.nstates == 0 or W.dt is None or dt is None or W.dt == dt:
        return
    if not dt:
        raise DimensionError(f"mixsyn: {name} is discrete time (dt = {W.dt!r}) but G is "
                             "continuous time; give a continuous-time weight")
    raise DimensionError(f"mixsyn: {name} has dt = {W.dt!r} but G is discrete time with "
                         f"dt = {dt!r}; discretize the weight with the plant's sampling time, "
                         f"e.g. control.c2d(W, {dt!r}, 'tustin')")


def _dynamic(name: str, W, dt) -> ct.StateSpace:
    finite_lti(name, W)
    _proper(name, W)
    W = ct.ss(W)
    _same_timebase(name, W, dt)
    discrete = bool(dt)
    verdict = pole_stability(np.asarray(W.A, dtype=float), discrete=discrete)
    if not verdict.stable:
        where = ("on or outside the unit circle" if discrete
                 else "on the imaginary axis or in the right half-plane")
        raise AssumptionError(
            f"mixsyn: weight {name} is not stable ({verdict.describe()}): a pole {where}; no "
            "controller can stabilise a weight outside the loop (A1 fails). Remedy: move the "
            "pole to -eps (z = 1 - eps in discrete time), e.g. "
            "performance_weight(M, wB, A=1e-4) instead of an integrator.", assumption="A1")
    return W


def _weight(name: str, W, size: int, signal: str, dt=0) -> ct.StateSpace | None:
    """Validated state-space weight with ``size`` inputs (``None`` when absent).

    A SISO weight on a ``size > 1`` signal becomes ``W·I``; ``signal`` names the plant's
    channels the weight acts on, for the error message.
    """
    if W is None:
        return None
    if isinstance(W, ct.TransferFunction | ct.StateSpace):
        W = _dynamic(name, W, dt)
    elif isinstance(W, numbers.Real | np.ndarray | list | tuple) and not isinstance(W, bool):
        W = _constant(name, W, size)
    else:
        raise DimensionError(f"mixsyn: {name} must be None, a number, a constant matrix or an "
                             f"LTI system, got {type(W).__name__}")
    if W.ninputs == 1 and W.noutputs == 1 and size > 1:
        W = _diagonal(W, size)
    if W.ninputs != size:
        raise DimensionError(
            f"mixsyn: {name} must have {size} input(s) to match the plant's {size} {signal}, "
            f"got a {W.noutputs}x{W.ninputs} (outputs x inputs) weight. Remedy: give a weight "
            f"with {size} inputs, a SISO weight (used as {name}·I) or a number")
    return W


def _blocks(W: ct.StateSpace | None, nin: int):
    if W is None:
        return np.zeros((0, 0)), np.zeros((0, nin)), np.zeros((0, 0)), np.zeros((0, nin))
    return (np.asarray(W.A, float), np.asarray(W.B, float), np.asarray(W.C, float),
            np.asarray(W.D, float))


def augw(G, W1=None, W2=None, W3=None) -> ct.StateSpace:
    """Generalized plant of the S/KS/T mixed-sensitivity problem.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        Plant, ``ny x nu``.
    W1, W2, W3 : LTI, number, constant matrix or None
        Weights on ``S`` (``k1 x ny``), ``KS`` (``k2 x nu``) and ``T`` (``k3 x ny``). A number
        ``c`` means ``c·I``, a constant matrix (e.g. ``0.01 * np.eye(2)``) a static weight, and
        a SISO weight ``W`` on a MIMO signal the diagonal ``W·I`` (as MATLAB's ``augw``). At
        least one must be given. Weights must be proper and stable, and dynamic ones share
        ``G``'s time base (a discrete ``G`` needs discrete weights of its sampling time).

    Returns
    -------
    control.StateSpace
        Inputs ``(w, u)``, outputs ``(z1, z2, z3, v)``; states ``(W1, W2, W3, G)``; ``G``'s
        ``dt``.

    Raises
    ------
    DimensionError
        No weight, wrong sizes, an improper weight, or NaN/inf coefficients in ``G`` or a weight
        (checked before any conversion; the message suggests a fix).
    AssumptionError
        A weight with a pole on the imaginary axis or in the right half-plane (A1).

    Examples
    --------
    >>> import control as ct
    >>> P = augw(ct.tf([1], [1, 1]), W1=ct.tf([1], [1, 0.1]), W2=0.1)
    >>> P.ninputs, P.noutputs, P.nstates
    (2, 3, 2)

    A SISO weight on a 2x2 plant is used on both channels:

    >>> import numpy as np
    >>> G2 = ct.ss(-np.eye(2), np.eye(2), np.eye(2), 0)
    >>> P2 = augw(G2, W1=ct.tf([1], [1, 0.1]), W2=0.01 * np.eye(2))
    >>> P2.ninputs, P2.noutputs, P2.nstates
    (4, 6, 4)
    """
    if W1 is None and W2 is None and W3 is None:
        raise DimensionError("augw: give at least one of the weights W1 (on S), W2 (on KS), "
                             "W3 (on T)")
    if not isinstance(G, ct.TransferFunction | ct.StateSpace):
        raise DimensionError(f"augw: G must be an LTI system, got {type(G).__name__}")
    finite_lti("G", G)  # before ct.ss: tf -> ss of NaN data does not return (SLICOT TD04AD)
    G = ct.ss(G)
    ny, nu = G.noutputs, G.ninputs
    Ag, Bg, Cg, Dg = (np.asarray(x, float) for x in (G.A, G.B, G.C, G.D))
    (a1, b1, c1, d1) = _blocks(_weight("W1", W1, ny, "outputs", G.dt), ny)
    (a2, b2, c2, d2) = _blocks(_weight("W2", W2, nu, "inputs", G.dt), nu)
    (a3, b3, c3, d3) = _blocks(_weight("W3", W3, ny, "outputs", G.dt), ny)
    n1, n2, n3, ng = a1.shape[0], a2.shape[0], a3.shape[0], Ag.shape[0]
    k1, k2, k3 = d1.shape[0], d2.shape[0], d3.shape[0]
    Z = np.zeros
    A = np.block([
        [a1, Z((n1, n2)), Z((n1, n3)), -b1 @ Cg],
        [Z((n2, n1)), a2, Z((n2, n3)), Z((n2, ng))],
        [Z((n3, n1)), Z((n3, n2)), a3, b3 @ Cg],
        [Z((ng, n1)), Z((ng, n2)), Z((ng, n3)), Ag]])
    Bw = np.vstack([b1, Z((n2, ny)), Z((n3, ny)), Z((ng, ny))])
    Bu = np.vstack([-b1 @ Dg, b2, b3 @ Dg, Bg])
    C = np.block([
        [c1, Z((k1, n2)), Z((k1, n3)), -d1 @ Cg],
        [Z((k2, n1)), c2, Z((k2, n3)), Z((k2, ng))],
        [Z((k3, n1)), Z((k3, n2)), c3, d3 @ Cg],
        [Z((ny, n1)), Z((ny, n2)), Z((ny, n3)), -Cg]])
    D = np.block([[d1, -d1 @ Dg], [Z((k2, ny)), d2], [Z((k3, ny)), d3 @ Dg], [np.eye(ny), -Dg]])
    controls = list(G.input_labels) if given(G.input_labels) else [f"u[{i}]" for i in range(nu)]
    inputs = [f"w[{i}]" for i in range(ny)] + controls
    outputs = ([f"z1[{i}]" for i in range(k1)] + [f"z2[{i}]" for i in range(k2)]
               + [f"z3[{i}]" for i in range(k3)] + [f"v[{i}]" for i in range(ny)])
    return ct.ss(A, np.hstack([Bw, Bu]), C, D, G.dt, inputs=inputs, outputs=outputs)


def mixsyn(G, W1=None, W2=None, W3=None, *, gamma_range: tuple[float, float] | None = None,
           rtol: float = 1e-4, regularize: float | None = None,
           verbose: bool = False) -> HinfResult:
    """Mixed-sensitivity H-infinity design: minimise ``‖[W1 S; W2 KS; W3 T]‖∞``.

    Builds :func:`augw` and calls :func:`~robustctl.hinf.hinfsyn` with the plant's outputs as
    measurements and its inputs as controls; ``K`` acts on the error ``r - y`` (``u = K e``).

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        Plant.
    W1, W2, W3 : LTI, number, constant matrix or None
        Weights on ``S``, ``KS``, ``T`` (any subset; a SISO weight on a MIMO plant is
        ``W·I``; see :func:`augw`).
    gamma_range, rtol, regularize, verbose
        As in :func:`~robustctl.hinf.hinfsyn`.

    Returns
    -------
    HinfResult
        ``CL`` is ``[W1 S; W2 KS; W3 T]``.

    Examples
    --------
    Skogestad & Postlethwaite, Example 2.11 (γ = 1.37 printed):

    >>> import control as ct
    >>> from robustctl.hinf import performance_weight
    >>> s = ct.tf("s")
    >>> G = 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2)
    >>> res = mixsyn(G, performance_weight(1.5, 10, 1e-4), 1.0)
    >>> round(res.gamma, 2), res.stable
    (1.37, True)
    """
    P = augw(G, W1, W2, W3)
    return hinfsyn(P, G.noutputs, G.ninputs, gamma_range=gamma_range, rtol=rtol,
                   regularize=regularize, verbose=verbose)

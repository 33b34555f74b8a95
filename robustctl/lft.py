"""Linear fractional transformations on state-space systems: lower, upper and Redheffer star.

Every loop closed in robustctl (these LFTs, and the feedback and lower-LFT compositions of
uncertain systems, through :func:`close_loop_matrix`) is one operation, :func:`close_static_loop`:
a system ``G`` whose inputs ``v`` are a static combination of its own outputs ``e`` and of new
external inputs ``w``,

    v = K1 e + K2 w,        z = K3 e + K4 w,

closed algebraically. The loop is well posed iff ``I − K1 D`` is invertible (``D`` the
feed-through of ``G``); a loop that is singular, or singular to within a relative change of
``1e-10`` of its gains (see :func:`loop_singularity`), raises
:class:`~robustctl.errors.DimensionError`. The test is invariant under the scaling of channels,
so a series chain of large gains (a unit-triangular loop) is accepted, as in MATLAB.

Channel conventions are MATLAB's: in ``lft_lower(P, K)`` the controller reads the *last* outputs
of ``P`` and drives its *last* inputs; in ``lft_upper(M, Δ)`` the Δ channels are the *first*
inputs and outputs of ``M``; ``star(P, Q, nu, ny)`` connects the first ``nu`` outputs of ``Q`` to
the last ``nu`` inputs of ``P`` and the last ``ny`` outputs of ``P`` to the first ``ny`` inputs of
``Q``.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np

from ._names import closed_loop_named
from .errors import DimensionError

__all__ = [
    "ILL_POSED",
    "append",
    "as_statespace",
    "blkdiag",
    "close_loop_matrix",
    "close_static_loop",
    "common_timebase",
    "lft_lower",
    "lft_upper",
    "loop_singularity",
    "star",
]

# A loop matrix L = I − K·D is ill posed when ρ(|L⁻¹| E) > 1e10, E = I + |K||D| the entrywise
# size of what L is formed from (see loop_singularity). 1/ρ is, to within a factor
# (3 + 2√2)·n, the smallest relative entrywise change of I and K·D that makes L singular (Rump,
# "Ill-conditioned matrices are componentwise near to singularity", SIAM Rev. 41, 1999). 1e10:
# then a change of the loop gains by 1e-10 of their size, far below the accuracy of any model
# and only ~1e6 rounding errors, could make the loop singular, and the closed loop, whose
# sensitivity to those changes grows like ρ (in the best channel scaling), keeps fewer than 6 of
# the 16 significant digits of double precision.
ILL_POSED = 1e10


def as_statespace(sys, argname: str = "sys") -> control.StateSpace:
    """``sys`` as a real :class:`control.StateSpace` (a matrix or scalar becomes a static gain).

    Examples
    --------
    >>> as_statespace([[1.0, 2.0]]).D
    array([[1., 2.]])
    """
    if isinstance(sys, control.StateSpace):
        return sys
    if isinstance(sys, control.TransferFunction):
        return control.ss(sys)
    if isinstance(sys, control.InputOutputSystem):
        raise DimensionError(f"{argname} must be a linear system; got {type(sys).__name__}")
    try:
        D = np.asarray(sys)
    except ValueError:  # a ragged nested list
        raise DimensionError(
            f"{argname} must be a rectangular matrix (rows of equal length); got {sys!r}"
        ) from None
    if D.dtype == object or not np.issubdtype(D.dtype, np.number):
        raise DimensionError(
            f"{argname} must be a StateSpace, TransferFunction or numeric matrix; "
            f"got {type(sys).__name__}"
        )
    if np.iscomplexobj(D):
        raise DimensionError(
            f"{argname} is complex; state-space systems here are real (evaluate complex "
            "perturbations "
            "on frequency responses instead, e.g. lft_upper on arrays)"
        )
    D = np.atleast_2d(D.astype(float))
    if D.ndim != 2:
        raise DimensionError(f"{argname} must be a 2-D matrix; got shape {D.shape}")
    if not np.all(np.isfinite(D)):
        raise DimensionError(f"{argname} has NaN or infinite entries")
    if D.size == 0:
        # python-control 0.10 turns every empty D into a 0 × 0 system: refuse instead
        raise DimensionError(
            f"{argname} is an empty matrix (shape {D.shape}); a gain needs at least one input "
            "and one output"
        )
    return _static(D)


def _static(D: np.ndarray, dt=None) -> control.StateSpace:
    p, m = D.shape
    return control.StateSpace(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((p, 0)), D, dt)


def common_timebase(systems: Sequence) -> float | bool | None:
    """The time base shared by ``systems`` (anything with a ``dt``); ``dt = None`` fits any.

    Examples
    --------
    >>> common_timebase([as_statespace(1.0), control.ss(-1, 1, 1, 0)])
    0
    """
    dt = None
    for s in systems:
        if s.dt is None:
            continue
        if dt is None:
            dt = s.dt
        elif s.dt != dt:
            raise DimensionError(
                f"systems have different time bases (dt = {dt} and dt = {s.dt}); use one"
            )
    return dt


def append(*systems) -> control.StateSpace:
    """Block-diagonal concatenation: inputs and outputs of ``systems`` stacked in order.

    Examples
    --------
    >>> append([[1.0]], [[2.0]]).D
    array([[1., 0.],
           [0., 2.]])
    """
    sys = [as_statespace(s, f"systems[{i}]") for i, s in enumerate(systems)]
    dt = common_timebase(sys)

    def blkdiag(mats):
        rows = sum(m.shape[0] for m in mats)
        cols = sum(m.shape[1] for m in mats)
        out = np.zeros((rows, cols))
        r = c = 0
        for m in mats:
            out[r : r + m.shape[0], c : c + m.shape[1]] = m
            r, c = r + m.shape[0], c + m.shape[1]
        return out

    return control.StateSpace(
        blkdiag([s.A for s in sys]),
        blkdiag([s.B for s in sys]),
        blkdiag([s.C for s in sys]),
        blkdiag([s.D for s in sys]),
        dt,
    )


def loop_singularity(L, E) -> np.ndarray:
    """``ρ(|L⁻¹| E)``: how near ``L`` is to singular, relative to the entrywise sizes ``E ≥ 0``.

    ``L`` is singular after some change ``|ΔL| ≤ ε E`` with ``ε ≥ 1/ρ`` and with ``ε`` at most
    ``(3 + 2√2) n / ρ`` (Rump, SIAM Rev. 41, 1999); ``inf`` when ``L`` is singular in floating
    point. Unlike ``cond(L)`` it does not change when rows or columns of ``L`` (and ``E``) are
    scaled: ``|(S L T)⁻¹| S E T = T⁻¹ |L⁻¹| E T``. Works on stacks ``(..., n, n)``.

    Examples
    --------
    A unit-triangular loop (series gains, any size) is far from singular, ``1 − k`` with
    ``k = 1 + 1e-12`` is not:

    >>> float(loop_singularity([[1.0, -1e11], [0.0, 1.0]], [[1.0, 1e11], [0.0, 1.0]]))
    1.0
    >>> bool(loop_singularity([[1.0 - (1.0 + 1e-12)]], [[2.0]]) > 1e12)
    True
    """
    L, E = np.asarray(L), np.asarray(E, dtype=float)
    if L.shape[-1] == 0:
        return np.zeros(L.shape[:-2])
    try:
        Linv = np.linalg.inv(L)
    except np.linalg.LinAlgError:
        if L.ndim == 2:
            return np.asarray(np.inf)
        return np.stack([loop_singularity(Lk, Ek) for Lk, Ek in zip(L, E, strict=True)])
    with np.errstate(over="ignore", invalid="ignore"):
        G = np.abs(Linv) @ E
    bad = ~np.all(np.isfinite(G), axis=(-2, -1))
    G = np.where(bad[..., None, None], 0.0, G)
    rho = np.max(np.abs(np.linalg.eigvals(G)), axis=-1)
    return np.where(bad, np.inf, rho)


def close_static_loop(G, K1, K2, K3, K4, *, what: str = "interconnection") -> control.StateSpace:
    """Close ``v = K1 e + K2 w``, ``z = K3 e + K4 w`` around ``G: v -> e``; return ``w -> z``.

    Parameters
    ----------
    G : StateSpace
        The open interconnection, inputs ``v`` and outputs ``e``.
    K1, K2, K3, K4 : array_like
        Real matrices of shapes ``(nv, ne)``, ``(nv, nw)``, ``(nz, ne)``, ``(nz, nw)``.
    what : str
        Name of the operation, used in the ill-posedness message.

    Raises
    ------
    DimensionError
        When a shape does not fit, the result would have no inputs or no outputs, or
        ``I − K1 D`` is singular to within a relative change of 1e-10 of the loop gains
        (``loop_singularity(I − K1 D, I + |K1||D|) > 1e10``: the loop is not well posed).

    Examples
    --------
    Unity negative feedback around the gain 3: ``v = w − e``, ``z = e``.

    >>> cl = close_static_loop([[3.0]], [[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    >>> float(cl.D[0, 0])
    0.75
    """
    G = as_statespace(G, "G")
    A, B, C, D = _close_loop(G.A, G.B, G.C, G.D, (K1, K2, K3, K4), what)
    return control.StateSpace(A, B, C, D, G.dt)


def close_loop_matrix(H, internal, K1, K2, K3, K4, *, what: str = "interconnection") -> np.ndarray:
    """:func:`close_static_loop` on a packed ``H = [[A, B], [C, D]]``, ``A`` of shape ``internal``.

    ``A`` need not be square: for an LFT it is the part of ``M`` between its Δ channels and
    states (``u_Δ`` and ``x`` in, ``y_Δ`` and ``ẋ`` out), which the loop leaves untouched as it
    does a system's states. Returns the packed closed loop ``[[A', B'], [C', D']]``.

    Examples
    --------
    The loop of :func:`close_static_loop`'s example around ``F_u = 3 + 2δ``:

    >>> close_loop_matrix([[0.0, 1.0], [2.0, 3.0]], (1, 1), [[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    array([[-0.5 ,  0.25],
           [ 0.5 ,  0.75]])
    """
    H = np.asarray(H)
    r, c = internal
    A, B, C, D = _close_loop(H[:r, :c], H[:r, c:], H[r:, :c], H[r:, c:], (K1, K2, K3, K4), what)
    return np.block([[A, B], [C, D]])


def _close_loop(A, B, C, D, gains, what: str):
    """The closed loop's ``(A, B, C, D)`` (the one formula behind both public forms)."""
    nv, ne = B.shape[1], C.shape[0]
    K1, K2, K3, K4 = (np.atleast_2d(np.asarray(k, dtype=float)) for k in gains)
    nw, nz = K2.shape[1], K3.shape[0]
    for name, k, shape in (
        ("K1", K1, (nv, ne)),
        ("K2", K2, (nv, nw)),
        ("K3", K3, (nz, ne)),
        ("K4", K4, (nz, nw)),
    ):
        if k.shape != shape:
            raise DimensionError(f"{what}: {name} has shape {k.shape}, expected {shape}")
    if nw == 0 or nz == 0:
        raise DimensionError(
            f"{what}: the result would have {nw} inputs and {nz} outputs; python-control cannot "
            "hold a system without inputs or outputs — leave at least one of each external"
        )
    L = np.eye(nv) - K1 @ D
    rho = float(loop_singularity(L, np.eye(nv) + np.abs(K1) @ np.abs(D)))
    if rho > ILL_POSED:
        raise DimensionError(
            f"{what} is not well posed: the loop matrix I − K·D (K the connection, D the "
            f"feed-through) is singular to within a relative change of {1 / rho:.1e} of the loop "
            "gains; the algebraic loop has no unique solution — make one of the two systems "
            "strictly proper or change the loop gain"
        )
    E = np.linalg.solve(L, np.hstack([K1 @ C, K2]))
    EC, EW = E[:, : A.shape[1]], E[:, A.shape[1] :]
    return A + B @ EC, B @ EW, K3 @ (C + D @ EC), K3 @ D @ EW + K4


def _interconnect(sys1, sys2, out1_to_in2, out2_to_in1, what: str) -> control.StateSpace:
    """Connect outputs ``out1_to_in2`` of ``sys1`` to the inputs of ``sys2`` (and vice versa).

    Both index lists are pairs ``(output index, input index)``. The external inputs are the
    unconnected inputs of sys1 then sys2 (in order), likewise the external outputs.
    """
    G = append(sys1, sys2)
    n1i, n1o = sys1.ninputs, sys1.noutputs
    nv, ne = G.ninputs, G.noutputs
    K1 = np.zeros((nv, ne))
    for o, i in out1_to_in2:
        K1[n1i + i, o] = 1.0
    for o, i in out2_to_in1:
        K1[i, n1o + o] = 1.0
    fed_in = set(np.nonzero(K1.any(axis=1))[0].tolist())
    read_out = {o for o, _ in out1_to_in2} | {n1o + o for o, _ in out2_to_in1}
    ext_in = [i for i in range(nv) if i not in fed_in]
    ext_out = [o for o in range(ne) if o not in read_out]
    K2 = np.eye(nv)[:, ext_in]
    K3 = np.eye(ne)[ext_out, :]
    K4 = np.zeros((len(ext_out), len(ext_in)))
    return close_static_loop(G, K1, K2, K3, K4, what=what)


def star(P, Q, nu: int, ny: int) -> control.StateSpace:
    """Redheffer star product of ``P`` and ``Q`` (MATLAB ``lft(P, Q, nu, ny)``).

    The first ``nu`` outputs of ``Q`` drive the last ``nu`` inputs of ``P``; the last ``ny``
    outputs of ``P`` drive the first ``ny`` inputs of ``Q``. The result has inputs
    (remaining inputs of ``P``, remaining inputs of ``Q``) and outputs likewise.

    Parameters
    ----------
    P, Q : StateSpace, TransferFunction or matrix
    nu, ny : int
        Sizes of the two connections.

    Returns
    -------
    StateSpace

    Raises
    ------
    DimensionError
        When ``nu``/``ny`` exceed the channels available, no external input or output would be
        left, or the loop is ill posed.

    Examples
    --------
    >>> P = [[0.0, 1.0], [1.0, 0.0]]    # z = u, y = w: the star product with Q is Q itself
    >>> float(star(P, [[5.0]], 1, 1).D[0, 0])
    5.0
    """
    P, Q = as_statespace(P, "P"), as_statespace(Q, "Q")
    nu, ny = _channel_count("star", "nu", nu), _channel_count("star", "ny", ny)
    if nu > P.ninputs or nu > Q.noutputs:
        raise DimensionError(
            f"star: nu = {nu} but P has {P.ninputs} inputs and Q has {Q.noutputs} outputs; "
            f"expected nu ≤ {min(P.ninputs, Q.noutputs)} "
            "(nu counts P's last inputs driven by Q's first outputs)"
        )
    if ny > P.noutputs or ny > Q.ninputs:
        raise DimensionError(
            f"star: ny = {ny} but P has {P.noutputs} outputs and Q has {Q.ninputs} inputs; "
            f"expected ny ≤ {min(P.noutputs, Q.ninputs)} "
            "(ny counts P's last outputs read by Q's first inputs)"
        )
    n_in, n_out = P.ninputs - nu + Q.ninputs - ny, P.noutputs - ny + Q.noutputs - nu
    if n_in == 0 or n_out == 0:
        raise DimensionError(
            f"star: with nu = {nu} and ny = {ny} the product of P ({P.noutputs}×{P.ninputs}) "
            f"and Q ({Q.noutputs}×{Q.ninputs}) has {n_in} inputs and {n_out} outputs; "
            "python-control cannot hold such a system — leave at least one of each external"
        )
    p_u0, p_y0 = P.ninputs - nu, P.noutputs - ny
    p_to_q = [(p_y0 + k, k) for k in range(ny)]
    q_to_p = [(k, p_u0 + k) for k in range(nu)]
    return _interconnect(P, Q, p_to_q, q_to_p, "star product")


def _channel_count(func: str, name: str, value) -> int:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < 0:
        raise DimensionError(f"{func}: {name} must be a non-negative integer, got {value!r}")
    return int(value)


def lft_lower(P, K, *, nu: int | None = None, ny: int | None = None) -> control.StateSpace:
    """Lower LFT ``F_l(P, K) = P11 + P12 K (I − P22 K)⁻¹ P21``.

    ``K`` reads the last ``ny`` outputs of ``P`` (default ``K.ninputs``) and drives its last
    ``nu`` inputs (default ``K.noutputs``). ``K`` must use exactly those channels.

    Parameters
    ----------
    P : StateSpace
        Generalized plant, inputs ``(w, u)``, outputs ``(z, y)``.
    K : StateSpace, TransferFunction or matrix
        Controller ``u = K y``.

    Returns
    -------
    StateSpace
        The closed loop ``w -> z``; it keeps P's names of ``w`` and ``z`` where P has
        names of its own (not python-control's defaults).

    Raises
    ------
    DimensionError
        When ``K`` is not ``nu × ny``, uses all inputs or all outputs of ``P`` (none would be
        left for ``w`` or ``z``), or ``I − D22 DK`` is singular (see :func:`close_static_loop`).

    Examples
    --------
    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    >>> cl = lft_lower(P, [[-2.0]])          # u = -2 y: the pole moves from -1 to -3
    >>> float(cl.A[0, 0])
    -3.0
    """
    P, K = as_statespace(P, "P"), as_statespace(K, "K")
    nu = K.noutputs if nu is None else _channel_count("lft_lower", "nu", nu)
    ny = K.ninputs if ny is None else _channel_count("lft_lower", "ny", ny)
    if (K.noutputs, K.ninputs) != (nu, ny):
        raise DimensionError(
            f"lft_lower: K is {K.noutputs}×{K.ninputs} (outputs × inputs) but nu = {nu}, "
            f"ny = {ny}: expected K of shape {nu}×{ny} "
            "(K must map the ny measurements to the nu controls)"
        )
    if nu >= P.ninputs or ny >= P.noutputs:
        raise DimensionError(
            f"lft_lower: K is {nu}×{ny} (outputs × inputs) but P is {P.noutputs}×{P.ninputs}; "
            f"expected K of at most {P.ninputs - 1}×{P.noutputs - 1}: K drives P's last inputs "
            "and reads its last outputs, and at least one input w and one output z of P must "
            "stay external"
        )
    return closed_loop_named(star(P, K, nu, ny), P, ny, nu)


def lft_upper(M, Delta):
    """Upper LFT ``F_u(M, Δ) = M22 + M21 Δ (I − M11 Δ)⁻¹ M12``.

    ``Δ`` (``r × c``) closes ``u_Δ = Δ y_Δ`` around the first ``c`` outputs and first ``r``
    inputs of ``M``.

    Parameters
    ----------
    M : StateSpace or ndarray
        A system, or a (stack of) complex matrices of shape ``(..., p, m)`` (e.g. a frequency
        response), for which the LFT is taken point-wise.
    Delta : StateSpace, TransferFunction or ndarray
        The perturbation; with an array ``M`` it must be an array (``(r, c)`` or ``(..., r, c)``).

    Returns
    -------
    StateSpace or ndarray

    Raises
    ------
    DimensionError
        When Δ does not fit the channels of ``M`` (for a system ``M``: at least one input and one
        output must stay external), the batch shapes of arrays do not broadcast, or
        ``I − M11 Δ`` is singular (see :func:`close_static_loop`).

    Examples
    --------
    >>> import numpy as np
    >>> M = np.array([[0.0, 1.0], [2.0, 3.0]])     # F_u = 3 + 2 δ
    >>> lft_upper(M, [[0.5]])
    array([[4.+0.j]])
    """
    if isinstance(M, control.InputOutputSystem):
        M = as_statespace(M, "M")
        Delta = as_statespace(Delta, "Delta")
        r, c = Delta.noutputs, Delta.ninputs
        if r >= M.ninputs or c >= M.noutputs:
            raise DimensionError(
                f"lft_upper: Δ is {r}×{c} but M is {M.noutputs}×{M.ninputs} (outputs × inputs); "
                f"expected Δ of at most {M.ninputs - 1}×{M.noutputs - 1}: Δ closes M's first "
                "inputs and outputs, and at least one of each must stay external"
            )
        d_to_m = [(k, k) for k in range(r)]
        m_to_d = [(k, k) for k in range(c)]
        return _interconnect(Delta, M, d_to_m, m_to_d, "upper LFT (I − M11·Δ)")
    return _lft_upper_array(M, Delta)


def _check_delta_fits(m_in: int, m_out: int, r: int, c: int) -> None:
    if r > m_in or c > m_out:
        raise DimensionError(
            f"lft_upper: Δ is {r}×{c} but M has only {m_in} inputs and {m_out} outputs; "
            f"Δ (r × c) needs M with at least r = {r} inputs and c = {c} outputs (Δ channels first)"
        )


def _lft_upper_array(M, Delta) -> np.ndarray:
    M = np.asarray(M, dtype=complex)
    if isinstance(Delta, control.InputOutputSystem):
        raise DimensionError("lft_upper: with a matrix M, Delta must be a matrix too; got a system")
    Delta = np.asarray(Delta, dtype=complex)
    if M.ndim < 2 or Delta.ndim < 2:
        raise DimensionError(
            f"lft_upper: M and Delta must be matrices; got shapes {M.shape}, {Delta.shape}"
        )
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(Delta))):
        raise DimensionError("lft_upper: M or Delta has NaN or infinite entries")
    r, c = Delta.shape[-2:]
    _check_delta_fits(M.shape[-1], M.shape[-2], r, c)
    try:
        np.broadcast_shapes(M.shape[:-2], Delta.shape[:-2])
    except ValueError:
        raise DimensionError(
            f"lft_upper: the stacks of M (shape {M.shape}) and Delta (shape {Delta.shape}) do "
            "not broadcast; give one Δ per M (same leading shape) or a single (r, c) Δ"
        ) from None
    M11, M12 = M[..., :c, :r], M[..., :c, r:]
    M21, M22 = M[..., c:, :r], M[..., c:, r:]
    L = np.eye(c) - M11 @ Delta
    rho = loop_singularity(L, np.eye(c) + np.abs(M11) @ np.abs(Delta))
    if np.any(rho > ILL_POSED):
        raise DimensionError(
            "lft_upper is not well posed: I − M11·Δ is singular for this Δ (to within a relative "
            f"change of {1 / np.max(rho):.1e} of M11·Δ); choose a Δ inside the uncertainty set "
            "or check M"
        )
    return M22 + M21 @ Delta @ np.linalg.solve(L, M12)


def blkdiag(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Block-diagonal ``diag(X, Y)`` of two 2-D arrays (dtype promoted)."""
    out = np.zeros((X.shape[0] + Y.shape[0], X.shape[1] + Y.shape[1]), dtype=np.result_type(X, Y))
    out[: X.shape[0], : X.shape[1]] = X
    out[X.shape[0] :, X.shape[1] :] = Y
    return out

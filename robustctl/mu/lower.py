"""μ lower bound: power iteration, projection onto det(I − MΔ) = 0, and a local ascent.

Every lower bound returned comes with a perturbation Δ in the block structure that makes I − MΔ
singular (checked), so ``lower = 1/σ̄(Δ)`` is a certified value.

1. Power iteration (Packard & Doyle 1988 for complex blocks; the real-block step of Young & Doyle's
   mixed power iteration, 1990/1997). With vectors ``b, z`` on Δ's row side and ``a, w`` on its
   column side, ``β a = M b`` and ``β z = Mᴴ w``; each block re-aligns ``b_i`` with ``z_i`` and
   ``w_i`` with ``a_i`` (full block: rescaled copies; complex scalar: the best phase ``q``; real
   scalar: ``q`` moved along ``Re(a_iᴴ z_i)`` and saturated to [−1, 1]). Random starts (seeded)
   run as one batch; with real blocks, random structured starts are added (see step 2).
2. Extraction: with Q the structured contraction of the iterate and ``M Q x = λ x``:
   complex structures: Δ = (dyad through ``x`` and ``Q x``)/λ, exactly singular;
   with real blocks: the real entries must be real, so Q/λ (for every eigenvalue λ of the most
   promising starts) is projected onto the structure and moved to ``det(I − MΔ) = 0`` by
   minimum-norm Newton steps on the eigenvalue of MΔ closest to 1.
3. Local ascent (``polish``): SLSQP on ``min t`` s.t. every block norm ≤ t and λ(MΔ) = 1, from the
   best candidate; used by :func:`mu_bounds` and at the peak of :func:`mussv`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._threads import map_chunks, stack_chunks
from .layout import Layout

__all__ = ["LowerSolution", "lower_bound", "polish"]

_TINY = 1e-300
_REAL_STEP = 0.5  # step of the real-scalar update, in units of the normalised Re(a_iᴴ z_i)


@dataclass(frozen=True)
class LowerSolution:
    """Lower bounds of a stack with their singular perturbations (internal)."""

    lower: np.ndarray  # (N,)
    delta: np.ndarray  # (N, Σrows, Σcols); zeros where lower = 0
    pool_lower: np.ndarray  # (N, K): every certified candidate, best first
    pool_delta: np.ndarray  # (N, K, Σrows, Σcols)


def _unit(x):
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    return x / np.maximum(n, _TINY)


def _herm(x):
    return np.conj(np.swapaxes(x, -1, -2))


def _power(layout: Layout, M, b, w, iters):
    """Run the power iteration on the stack; returns (a, z, q) with q the scalar of each block."""
    S = M.shape[0]
    k = len(layout.blocks)
    q = np.ones((S, k), dtype=complex)
    z = _unit(np.einsum("sji,sj->si", M.conj(), w))
    mh = _herm(M)
    for _ in range(iters):
        a = _unit(np.einsum("sij,sj->si", M, b))
        w = np.empty_like(a)
        b = np.empty_like(z)
        for i, blk in enumerate(layout.blocks):
            cs, rs = layout.csl[i], layout.rsl[i]
            ai, zi = a[:, cs], z[:, rs]
            na = np.linalg.norm(ai, axis=1)
            nz = np.linalg.norm(zi, axis=1)
            if not blk.is_scalar:
                w[:, cs] = ai * (nz / np.maximum(na, _TINY))[:, None]
                b[:, rs] = zi * (na / np.maximum(nz, _TINY))[:, None]
                continue
            inner = np.sum(np.conj(ai) * zi, axis=1)
            if blk.kind == "complex":
                mag = np.abs(inner)
                q[:, i] = np.where(mag > _TINY, inner / np.maximum(mag, _TINY), q[:, i])
            else:
                step = _REAL_STEP * inner.real / np.maximum(na * nz, _TINY)
                q[:, i] = np.clip(q[:, i].real + step, -1.0, 1.0)
            b[:, rs] = q[:, i, None] * ai
            w[:, cs] = np.conj(q[:, i, None]) * zi
        z = _unit(np.einsum("sij,sj->si", mh, w))
    return a, z, q


def _contraction(layout: Layout, a, z, q):
    """Structured Q (S, nr, nc) from the iterate: dyads z_i a_iᴴ/(|z_i||a_i|) and q I."""
    S = a.shape[0]
    Q = np.zeros((S, layout.nr, layout.nc), dtype=complex)
    for i, blk in enumerate(layout.blocks):
        cs, rs = layout.csl[i], layout.rsl[i]
        if blk.is_scalar:
            Q[:, rs, cs] = q[:, i, None, None] * np.eye(blk.rows)
        else:
            Q[:, rs, cs] = _unit(z[:, rs])[:, :, None] * np.conj(_unit(a[:, cs]))[:, None, :]
    return Q


def block_norms(layout: Layout, delta) -> np.ndarray:
    """σ̄ of every block of a stack of Δ's, (S, k)."""
    out = np.empty((delta.shape[0], len(layout.blocks)))
    for i, blk in enumerate(layout.blocks):
        piece = delta[:, layout.rsl[i], layout.csl[i]]
        out[:, i] = (
            np.abs(piece[:, 0, 0]) if blk.is_scalar else np.linalg.norm(piece, ord=2, axis=(1, 2))
        )
    return out


def _complex_extract(layout: Layout, M, Q):
    """Exactly singular Δ from the dominant eigenvector of M Q (complex structures)."""
    lam, vec = np.linalg.eig(M @ Q)
    idx = np.argmax(np.abs(lam), axis=1)
    rows = np.arange(M.shape[0])
    lam1 = lam[rows, idx]
    x = vec[rows, :, idx]  # a' (Δ's column side)
    bx = np.einsum("sij,sj->si", Q, x)  # b' = Q a'
    delta = np.zeros_like(Q)
    safe = np.where(np.abs(lam1) > _TINY, lam1, 1.0)
    for i, blk in enumerate(layout.blocks):
        cs, rs = layout.csl[i], layout.rsl[i]
        if blk.is_scalar:
            delta[:, rs, cs] = Q[:, rs, cs] / safe[:, None, None]
        else:
            ai, bi = x[:, cs], bx[:, rs]
            na2 = np.maximum(np.sum(np.abs(ai) ** 2, axis=1), _TINY)
            delta[:, rs, cs] = (
                bi[:, :, None] * np.conj(ai)[:, None, :] / (safe * na2)[:, None, None]
            )
    delta[np.abs(lam1) <= _TINY] = 0.0
    return delta


def basis(layout: Layout) -> np.ndarray:
    """Real-coefficient basis (P, nr, nc) of the structure: Δ = Σ p_k E_k with p real."""
    out = []
    for i, blk in enumerate(layout.blocks):
        cs, rs = layout.csl[i], layout.rsl[i]
        units = (1.0,) if blk.kind == "real" else (1.0, 1j)
        if blk.is_scalar:
            for u in units:
                e = np.zeros((layout.nr, layout.nc), complex)
                e[rs, cs] = u * np.eye(blk.rows)
                out.append(e)
        else:
            for r in range(blk.rows):
                for c in range(blk.cols):
                    for u in units:
                        e = np.zeros((layout.nr, layout.nc), complex)
                        e[rs.start + r, cs.start + c] = u
                        out.append(e)
    return np.array(out)


def _eig_near_one(M, delta):
    """Eigenvalue μ of MΔ (or of ΔM, the smaller) closest to 1, with u, v, c: dμ = uᴴ dΔ v / c."""
    nc, nr = M.shape[1:]
    small_right = nr < nc  # ΔM is nr × nr
    lam, vec = np.linalg.eig(delta @ M if small_right else M @ delta)
    idx = np.argmin(np.abs(lam - 1.0), axis=1)
    rows = np.arange(M.shape[0])
    x = vec[rows, :, idx]
    y = np.conj(np.linalg.inv(vec)[rows, idx, :])
    c = np.sum(np.conj(y) * x, axis=1)
    if small_right:
        return lam[rows, idx], y, np.einsum("sij,sj->si", M, x), c
    return lam[rows, idx], np.einsum("sji,sj->si", M.conj(), y), x, c


def _singular_jacobian(M, E, delta):
    """F = μ − 1 (the eigenvalue of MΔ closest to 1) and its real Jacobian (S, 2, P) in basis E."""
    mu, u, v, c = _eig_near_one(M, delta)
    dmu = np.einsum("si,kij,sj->sk", np.conj(u), E, v) / c[:, None]
    return mu - 1.0, np.stack([dmu.real, dmu.imag], axis=1)


def project(layout: Layout, M, delta0, E, iters=40):
    """Δ on det(I − MΔ) = 0 near ``delta0`` (minimum-norm Newton steps in the structure's basis)."""
    gram = np.einsum("kij,kij->k", E.conj(), E).real
    p = np.einsum("kij,sij->sk", E.conj(), delta0).real / gram
    live = np.arange(M.shape[0])
    for it in range(iters):
        delta = np.einsum("sk,kij->sij", p[live], E)
        f, jac = _singular_jacobian(M[live], E, delta)
        fr = np.stack([f.real, f.imag], axis=1)
        reg = 1e-14 * (1 + np.abs(jac).max(axis=(1, 2))) ** 2
        jjt = jac @ np.swapaxes(jac, 1, 2) + reg[:, None, None] * np.eye(2)
        p[live] -= np.einsum("sik,si->sk", jac, np.linalg.solve(jjt, fr[..., None])[..., 0])
        keep = np.abs(f) > 1e-13  # quadratic convergence: the others are one step from exact
        if it >= 12:  # not (quadratically) converging by now: give up on those starts
            keep &= np.abs(f) < 1e-2 * 0.1 ** (it - 12)
        live = live[keep]
        if live.size == 0:
            break
    return np.einsum("sk,kij->sij", p, E)


def singular_residual(M, delta) -> np.ndarray:
    """σ_min(I − MΔ)/(1 + σ̄(M)σ̄(Δ)) for a stack (via the smaller of MΔ, ΔM): 0 when singular."""
    nc, nr = M.shape[1:]
    prod = delta @ M if nr < nc else M @ delta
    svals = np.linalg.svd(np.eye(min(nc, nr)) - prod, compute_uv=False)
    scale = 1.0 + np.linalg.norm(M, ord=2, axis=(1, 2)) * np.linalg.norm(delta, ord=2, axis=(1, 2))
    return svals[:, -1] / scale


def _certify(layout, M, delta, tol=1e-8):
    norms = block_norms(layout, delta).max(axis=1)
    ok = (norms > 0) & (singular_residual(M, delta) <= tol)
    lower = np.where(ok, 1.0 / np.where(norms > 0, norms, 1.0), 0.0)
    return lower, np.where(ok[:, None, None], delta, 0.0)


def _sampled_contractions(layout: Layout, N: int, K: int, rng: np.random.Generator) -> np.ndarray:
    """K random structured contractions per matrix, (N, K, nr, nc); real parts on the box boundary.

    With real blocks the power iteration can miss the isolated real solutions of det(I − MΔ) = 0
    (two real scalars: at most two points); these starts feed the Newton projection directly.
    """
    Q = np.zeros((N, K, layout.nr, layout.nc), dtype=complex)
    real = [i for i, b in enumerate(layout.blocks) if b.kind == "real"]
    v = rng.uniform(-1.0, 1.0, size=(N, K, max(len(real), 1)))
    edge = rng.integers(0, v.shape[-1], size=(N, K))
    np.put_along_axis(v, edge[..., None], np.sign(rng.uniform(-1, 1, size=(N, K, 1))), axis=-1)
    for i, blk in enumerate(layout.blocks):
        cs, rs = layout.csl[i], layout.rsl[i]
        if blk.kind == "real":
            Q[:, :, rs, cs] = v[:, :, real.index(i), None, None] * np.eye(blk.rows)
        elif blk.is_scalar:
            Q[:, :, rs, cs] = np.exp(2j * np.pi * rng.uniform(size=(N, K, 1, 1))) * np.eye(blk.rows)
        else:
            u = _unit(rng.normal(size=(N, K, blk.rows)) + 1j * rng.normal(size=(N, K, blk.rows)))
            w = _unit(rng.normal(size=(N, K, blk.cols)) + 1j * rng.normal(size=(N, K, blk.cols)))
            Q[:, :, rs, cs] = u[..., :, None] * np.conj(w)[..., None, :]
    return Q


def lower_bound(
    layout: Layout,
    M: np.ndarray,
    *,
    rng: np.random.Generator,
    starts: tuple[np.ndarray, np.ndarray] | None = None,
    restarts: int = 4,
    samples: int = 8,
    iters: int = 60,
    keep: int = 2,
    extra: int | None = None,
) -> LowerSolution:
    """Best certified lower bound over the power-iteration starts (``restarts`` random ones plus
    ``starts`` = (b, w)) and, with real blocks, ``samples`` random structured starts.

    Every random number is drawn first, for the whole stack; a long stack of large matrices is
    then bounded in chunks (:func:`robustctl._threads.stack_chunks`) on the threads of
    :func:`robustctl._threads.map_chunks`, with the numbers of one pass over the stack.
    """
    N = M.shape[0]
    unit = np.linalg.norm(M, ord=2, axis=(1, 2))
    unit = np.where(unit > 0, unit, 1.0)
    M = M / unit[:, None, None]  # scale-free: αM (α > 0) runs exactly as M
    b0 = rng.normal(size=(N, restarts, layout.nr)) + 1j * rng.normal(size=(N, restarts, layout.nr))
    w0 = rng.normal(size=(N, restarts, layout.nc)) + 1j * rng.normal(size=(N, restarts, layout.nc))
    if starts is not None:
        b0 = np.concatenate([starts[0][:, None, :], b0], axis=1)
        w0 = np.concatenate([starts[1][:, None, :], w0], axis=1)
    R = b0.shape[1]
    real = layout.blocks.has_real
    sampled = (_sampled_contractions(layout, N, samples, rng) if real and samples > 0
               else None)
    extra = keep if extra is None else extra
    pick = scale = None
    if real and extra:
        # random Q among every start (power iterates and samples) at log-uniform scales in
        # [0.1, 100]/σ̄(M) (M has σ̄ = 1 here), see _mixed_candidates
        total = R + (0 if sampled is None else samples)
        pick = rng.integers(0, total, size=(N, extra))
        scale = (10.0 ** rng.uniform(-1.0, 2.0, size=N * extra)).reshape(N, extra)

    def bound(c: slice) -> tuple[np.ndarray, np.ndarray]:
        Mc = M[c]
        n = Mc.shape[0]
        Ms = np.repeat(Mc, R, axis=0)
        a, z, q = _power(layout, Ms, b0[c].reshape(n * R, -1), w0[c].reshape(n * R, -1), iters)
        Q = _contraction(layout, a, z, q).reshape(n, R, layout.nr, layout.nc)
        if real:
            if sampled is not None:
                Q = np.concatenate([Q, sampled[c]], axis=1)
            draws = None if pick is None else (pick[c], scale[c])
            lower, delta = _mixed_candidates(layout, Mc, Q, keep, draws)
        else:
            flat = Q.reshape(n * R, layout.nr, layout.nc)
            lower, delta = _certify(layout, Ms, _complex_extract(layout, Ms, flat))
            lower, delta = lower.reshape(n, R), delta.reshape(n, R, layout.nr, layout.nc)
        order = np.argsort(-lower, axis=1)
        return (np.take_along_axis(lower, order, axis=1),
                np.take_along_axis(delta, order[:, :, None, None], axis=1))

    parts = map_chunks(bound, stack_chunks(N, max(M.shape[1:])))
    lower = np.concatenate([p[0] for p in parts]) * unit[:, None]
    delta = np.concatenate([p[1] for p in parts]) / unit[:, None, None, None]
    return LowerSolution(lower=lower[:, 0], delta=delta[:, 0], pool_lower=lower, pool_delta=delta)



def _mixed_candidates(layout, M, Q, keep, draws):
    """Project promising starts per matrix onto the singular set and certify them.

    Every eigenvalue λ of M Q gives a start Q/λ (each branch can lead to a different real
    solution). The real blocks need a real eigenvalue: ``keep`` starts are picked, half by
    |Re λ| − |Im λ| (small Δ), half by |Im λ|/|λ| alone (when μ is small the real solutions lie
    far out, behind small but real eigenvalues); ``draws = (pick, scale)``, each (N, extra), add
    ``extra`` random Q (start ``pick`` of the matrix) at the scales ``scale``/σ̄(M), log-uniform
    in [0.1, 100], which reach basins of the Newton projection the others miss (None: none).
    """
    N, R = Q.shape[:2]
    Ms = np.repeat(M, R, axis=0)
    flatq = Q.reshape(N * R, layout.nr, layout.nc)
    lam = np.linalg.eigvals(Ms @ flatq).reshape(N, -1)  # (N, R·nc): start r, branch j
    ne = lam.shape[1] // R
    keep = min(keep, lam.shape[1])
    big = np.argsort(-(np.abs(lam.real) - np.abs(lam.imag)), axis=1)
    real = np.argsort(np.abs(lam.imag) / np.maximum(np.abs(lam), _TINY), axis=1)
    chosen = np.concatenate([big[:, : keep - keep // 2], real[:, : keep // 2]], axis=1)
    lam1 = np.take_along_axis(lam, chosen, axis=1).reshape(-1)
    flat = (np.arange(N)[:, None] * R + chosen // ne).reshape(-1)
    lam1 = np.where(np.abs(lam1) > _TINY, lam1, 1.0)
    starts = flatq[flat] / lam1[:, None, None]
    extra = 0
    if draws is not None:
        pick, scale = draws
        extra = pick.shape[1]
        pick = pick + np.arange(N)[:, None] * R
        starts = np.concatenate(
            [
                starts.reshape(N, keep, *starts.shape[1:]),
                (flatq[pick.reshape(-1)] * scale.reshape(-1)[:, None, None]).reshape(
                    N, extra, *starts.shape[1:]
                ),
            ],
            axis=1,
        ).reshape(-1, *starts.shape[1:])
    total = keep + extra
    Mk = np.repeat(M, total, axis=0)
    delta = project(layout, Mk, starts, basis(layout))
    lower, delta = _certify(layout, Mk, delta)
    return lower.reshape(N, total), delta.reshape(N, total, layout.nr, layout.nc)


def polish(layout: Layout, M: np.ndarray, delta: np.ndarray) -> tuple[float, np.ndarray]:
    """Local ascent from a singular Δ of one matrix: SLSQP on min max‖Δ_i‖ s.t. λ(MΔ) = 1."""
    from scipy.optimize import minimize

    E = basis(layout)
    gram = np.einsum("kij,kij->k", E.conj(), E).real
    p0 = np.einsum("kij,ij->k", E.conj(), delta).real / gram
    M1 = M[None]
    norms0 = block_norms(layout, delta[None])[0]
    x0 = np.concatenate([p0, [norms0.max()]])

    def assemble(x):
        return np.einsum("k,kij->ij", x[:-1], E)

    def eq(x):
        f, _ = _singular_jacobian(M1, E, assemble(x)[None])
        return np.array([f[0].real, f[0].imag])

    def eq_jac(x):
        _, jac = _singular_jacobian(M1, E, assemble(x)[None])
        return np.hstack([jac[0], np.zeros((2, 1))])

    def ineq(x):
        return x[-1] ** 2 - block_norms(layout, assemble(x)[None])[0] ** 2

    res = minimize(
        lambda x: x[-1],
        x0,
        jac=lambda x: np.eye(x.size)[-1],
        method="SLSQP",
        constraints=[{"type": "eq", "fun": eq, "jac": eq_jac}, {"type": "ineq", "fun": ineq}],
        options={"maxiter": 200, "ftol": 1e-12},
    )
    cand = project(layout, M1, assemble(res.x)[None], E)
    lower, cand = _certify(layout, M1, cand)
    base, _ = _certify(layout, M1, delta[None])
    if lower[0] > base[0]:
        return float(lower[0]), cand[0]
    return float(base[0]), delta

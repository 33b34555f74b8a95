"""Interconnection of LFTs: the static connections behind series, parallel, feedback, stacking.

Internal to :mod:`robustctl.usys`. An LFT is held as :class:`Lft` ``(M, elements)``: ``M`` with
the Δ channels first and the ``(element, repeats)`` blocks in channel order (no blocks: an
ordinary system). Every composition is one :func:`connect`, i.e. one
:func:`robustctl.lft.close_static_loop` around the block-diagonal append of the two ``M``'s.
"""

from __future__ import annotations

from typing import NamedTuple

import control
import numpy as np

from ._umatrix import _block_size, merge_elements
from .errors import DimensionError
from .lft import append as ss_append
from .lft import as_statespace, close_static_loop

__all__ = [
    "Lft",
    "append_k",
    "connect",
    "constant",
    "feedback_k",
    "hstack_k",
    "lower_k",
    "parallel_k",
    "series_k",
    "vstack_k",
]


class Lft(NamedTuple):
    """An LFT in internal form; ``elements`` may be empty (an ordinary system)."""

    M: control.StateSpace
    elements: tuple

    @property
    def n_delta(self) -> tuple[int, int]:
        nu = sum(_block_size(e, n)[0] for e, n in self.elements)
        ny = sum(_block_size(e, n)[1] for e, n in self.elements)
        return nu, ny

    @property
    def shape(self) -> tuple[int, int]:
        nu, ny = self.n_delta
        return self.M.noutputs - ny, self.M.ninputs - nu


def is_static_scalar(lft: Lft) -> bool:
    return lft.shape == (1, 1) and lft.M.nstates == 0


def broadcast(la: Lft, lb: Lft, connection) -> tuple[Lft, Lft]:
    """A static 1 × 1 operand (number or uncertain scalar) acts as a scalar, as in python-control.

    In a product it becomes ``c I``; in a sum ``c·ones`` (written ``ones · c · ones`` so that an
    uncertain c enters once).
    """
    if connection is series_k:
        if is_static_scalar(la) and lb.shape[0] != 1:
            la = repeat(la, lb.shape[0])
        elif is_static_scalar(lb) and la.shape[1] != 1:
            lb = repeat(lb, la.shape[1])
    elif connection is parallel_k:
        if is_static_scalar(la) and lb.shape != (1, 1):
            la = spread(la, lb.shape)
        elif is_static_scalar(lb) and la.shape != (1, 1):
            lb = spread(lb, la.shape)
    return la, lb


def repeat(lft: Lft, n: int) -> Lft:
    """``diag(c, …, c)`` (``n`` copies; an uncertain c becomes one block repeated n times)."""
    out = lft
    for _ in range(n - 1):
        out = connect(out, lft, append_k)
    return out


def spread(lft: Lft, shape) -> Lft:
    """``ones(p, 1) · c · ones(1, m)``: the scalar c in every entry, with c entering once."""
    left = connect(constant(np.ones((shape[0], 1))), lft, series_k)
    return connect(left, constant(np.ones((1, shape[1]))), series_k)


def constant(D) -> Lft:
    """A constant matrix as an LFT without blocks."""
    return Lft(as_statespace(D, "constant"), ())


def series_k(pa, ma, pb, mb):
    """``a * b``: ``u_a = y_b``, ``u_b = w``, ``z = y_a``."""
    if ma != pb:
        raise DimensionError(f"series a*b needs a's inputs ({ma}) = b's outputs ({pb})")
    K1 = np.block([[np.zeros((ma, pa)), np.eye(ma)], [np.zeros((mb, pa + pb))]])
    K2 = np.vstack([np.zeros((ma, mb)), np.eye(mb)])
    K3 = np.hstack([np.eye(pa), np.zeros((pa, pb))])
    return K1, K2, K3, np.zeros((pa, mb))


def parallel_k(pa, ma, pb, mb):
    """``a + b``: ``u_a = u_b = w``, ``z = y_a + y_b``."""
    if (pa, ma) != (pb, mb):
        raise DimensionError(f"a + b needs equal shapes; got {pa}×{ma} and {pb}×{mb}")
    return (
        np.zeros((ma + mb, pa + pb)),
        np.vstack([np.eye(ma), np.eye(mb)]),
        np.hstack([np.eye(pa), np.eye(pb)]),
        np.zeros((pa, ma)),
    )


def feedback_k(pa, ma, pb, mb, sign):
    """``feedback(a, b, sign)``: ``u_a = w + sign y_b``, ``u_b = y_a``, ``z = y_a``."""
    if (mb, pb) != (pa, ma):
        raise DimensionError(
            f"feedback of a {pa}×{ma} system needs a {ma}×{pa} feedback path; got {pb}×{mb}"
        )
    K1 = np.block([[np.zeros((ma, pa)), sign * np.eye(ma)], [np.eye(pa), np.zeros((pa, pb))]])
    K2 = np.vstack([np.eye(ma), np.zeros((mb, ma))])
    K3 = np.hstack([np.eye(pa), np.zeros((pa, pb))])
    return K1, K2, K3, np.zeros((pa, ma))


def lower_k(pa, ma, pb, mb):
    """``F_l(a, b)``: b reads a's last ``mb`` outputs and drives a's last ``pb`` inputs."""
    if mb >= pa or pb >= ma:
        raise DimensionError(
            f"lower LFT: K is {pb}×{mb} (outputs × inputs) but the system is {pa}×{ma}; "
            f"expected K of at most {ma - 1}×{pa - 1}: K drives the last inputs and reads the "
            "last outputs, and at least one of each must stay external"
        )
    nw, nz = ma - pb, pa - mb
    K1 = np.zeros((ma + mb, pa + pb))
    K1[nw:ma, pa:] = np.eye(pb)
    K1[ma:, nz:pa] = np.eye(mb)
    K2 = np.vstack([np.eye(ma, nw), np.zeros((mb, nw))])
    K3 = np.hstack([np.eye(nz, pa), np.zeros((nz, pb))])
    return K1, K2, K3, np.zeros((nz, nw))


def hstack_k(pa, ma, pb, mb):
    if pa != pb:
        raise DimensionError(f"hstack needs equal output counts; got {pa} and {pb}")
    return (
        np.zeros((ma + mb, pa + pb)),
        np.eye(ma + mb),
        np.hstack([np.eye(pa), np.eye(pb)]),
        np.zeros((pa, ma + mb)),
    )


def vstack_k(pa, ma, pb, mb):
    if ma != mb:
        raise DimensionError(f"vstack needs equal input counts; got {ma} and {mb}")
    return (
        np.zeros((ma + mb, pa + pb)),
        np.vstack([np.eye(ma), np.eye(mb)]),
        np.eye(pa + pb),
        np.zeros((pa + pb, ma)),
    )


def append_k(pa, ma, pb, mb):
    return (
        np.zeros((ma + mb, pa + pb)),
        np.eye(ma + mb),
        np.eye(pa + pb),
        np.zeros((pa + pb, ma + mb)),
    )


def connect(la: Lft, lb: Lft, connection, *, what: str = "interconnection") -> Lft:
    """Connect the external channels of ``la`` and ``lb``; carry both Δ's; merge blocks by name.

    ``connection(pa, ma, pb, mb)`` returns the static connection ``(K1, K2, K3, K4)`` of the
    external channels (see :func:`robustctl.lft.close_static_loop`): ``v = (u_a, u_b)``,
    ``e = (y_a, y_b)``. The Δ channels of both pass through, ``la``'s first; then blocks that
    share a name are merged into one (their channels made adjacent).
    """
    la, lb = broadcast(la, lb, connection)
    (pa, ma), (pb, mb) = la.shape, lb.shape
    K1, K2, K3, K4 = connection(pa, ma, pb, mb)
    (ra, ca), (rb, cb) = la.n_delta, lb.n_delta
    G = ss_append(la.M, lb.M)
    # G: inputs (u_Δa, u_a, u_Δb, u_b), outputs (y_Δa, y_a, y_Δb, y_b)
    v_plain = np.r_[ra : ra + ma, ra + ma + rb : ra + ma + rb + mb].astype(int)
    e_plain = np.r_[ca : ca + pa, ca + pa + cb : ca + pa + cb + pb].astype(int)
    v_delta = np.r_[0:ra, ra + ma : ra + ma + rb].astype(int)
    e_delta = np.r_[0:ca, ca + pa : ca + pa + cb].astype(int)
    nd_in, nd_out, nw, nz = ra + rb, ca + cb, K2.shape[1], K3.shape[0]
    BK1 = np.zeros((G.ninputs, G.noutputs))
    BK1[np.ix_(v_plain, e_plain)] = K1
    BK2 = np.zeros((G.ninputs, nd_in + nw))
    BK2[v_delta, np.arange(nd_in)] = 1.0
    BK2[np.ix_(v_plain, nd_in + np.arange(nw))] = K2
    BK3 = np.zeros((nd_out + nz, G.noutputs))
    BK3[np.arange(nd_out), e_delta] = 1.0
    BK3[np.ix_(nd_out + np.arange(nz), e_plain)] = K3
    BK4 = np.zeros((nd_out + nz, nd_in + nw))
    BK4[nd_out:, nd_in:] = K4
    M = close_static_loop(G, BK1, BK2, BK3, BK4, what=what)
    merged, up, yp = merge_elements(la.elements + lb.elements)
    in_order = np.concatenate([up, nd_in + np.arange(nw)]).astype(int)
    out_order = np.concatenate([yp, nd_out + np.arange(nz)]).astype(int)
    M = control.StateSpace(
        M.A, M.B[:, in_order], M.C[out_order, :], M.D[np.ix_(out_order, in_order)], M.dt
    )
    return Lft(M, merged)

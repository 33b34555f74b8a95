"""Partitioned vertices (or grid points) of an LPV generalized plant, validated for synthesis."""

from __future__ import annotations

import control as ct
import numpy as np

from ..errors import AssumptionError, DimensionError
from ..plant import Partition
from ..plant import partition as split
from .gridded import GriddedSystem, on_same_points
from .polytope import PolytopicSystem

__all__ = ["add_prefilter", "closed_loop", "partition", "require_constant"]

# Relative tolerance for "this matrix is the same at every vertex".
_CONST_RTOL = 1e-9


def _check_counts(psys: PolytopicSystem | GriddedSystem, nmeas: int, ncon: int) -> None:
    for arg, val, total, what in (
        ("nmeas", nmeas, psys.noutputs, "outputs"), ("ncon", ncon, psys.ninputs, "inputs")
    ):
        if not isinstance(val, int | np.integer) or not 0 < val < total:
            raise DimensionError(
                f"{arg}={val!r} must be an integer with 0 < {arg} < {total} (the plant's {what}: "
                f"the last {arg} are the {'measurements' if arg == 'nmeas' else 'controls'} and "
                "at least one performance channel must remain)"
            )


def partition(psys: PolytopicSystem | GriddedSystem, nmeas: int, ncon: int) -> list[Partition]:
    """Split every vertex (grid point) into (w, u) inputs and (z, y) outputs (u, y last)."""
    _check_counts(psys, nmeas, ncon)
    return [split(v, nmeas, ncon) for v in psys.vertices]


_REMEDY = {
    "B2": "prefilter the control input through a strictly proper filter (prefilter=W_f), so the "
          "plant sees the filter state instead of u",
    "D12": "prefilter the control input through a strictly proper filter (prefilter=W_f)",
    "C2": "filter the measurement through a strictly proper LTI filter before it reaches the "
          "controller (append it to the plant), so y no longer depends on the parameters",
    "D21": "filter the measurement through a strictly proper LTI filter (append it to the plant)",
    "D22": "prefilter the control input through a strictly proper filter, which makes D22 = 0",
}


def require_constant(verts: list[Partition], psys: PolytopicSystem | GriddedSystem) -> None:
    """Raise ``AssumptionError`` unless B2, C2, D12, D21 and D22 are equal at every vertex
    (every grid point of a GriddedSystem)."""
    params = psys.params
    point = "grid point" if isinstance(psys, GriddedSystem) else "vertex"
    for name in ("B2", "C2", "D12", "D21", "D22"):
        ref = getattr(verts[0], name)
        scale = max(1.0, float(np.max(np.abs(ref)))) if ref.size else 1.0
        for i, v in enumerate(verts[1:], start=1):
            dev = float(np.max(np.abs(getattr(v, name) - ref))) if ref.size else 0.0
            if dev > _CONST_RTOL * scale:
                raise AssumptionError(
                    f"{name} depends on the parameters: {point} {i} (p = {params[i].tolist()}) "
                    f"differs from {point} 0 (p = {params[0].tolist()}) by {dev:.3g} (max "
                    f"entry); Apkarian-Gahinet polytopic and the rate-bounded LPV synthesis need "
                    f"B2, C2, D12, D21, D22 parameter independent. Remedy: "
                    f"{_REMEDY[name]}",
                    assumption=f"{name} parameter independent",
                )


def add_prefilter(psys: PolytopicSystem | GriddedSystem, W,
                  ncon: int) -> PolytopicSystem | GriddedSystem:
    """The plant with its control inputs driven through the LTI filter ``W`` (u_plant = W u).

    The new states ``(x, x_W)``; a strictly proper ``W`` makes the new B2 = [0; B_W] and D12 = 0
    parameter independent whatever the plant's B2(p), D12(p) are. A GriddedSystem stays one
    (on the same grid).
    """
    if isinstance(W, ct.TransferFunction):
        W = ct.tf2ss(W)
    if not isinstance(W, ct.StateSpace) or W.ninputs != ncon or W.noutputs != ncon:
        raise DimensionError(
            f"prefilter must be a {ncon}x{ncon} control.StateSpace/TransferFunction (one channel "
            f"per control input); got {W!r}"
        )
    Aw, Bw, Cw, Dw = (np.asarray(x, dtype=float) for x in (W.A, W.B, W.C, W.D))
    m1 = psys.ninputs - ncon
    out = []
    for v in psys.vertices:
        A, B, C, D = (np.asarray(x, dtype=float) for x in (v.A, v.B, v.C, v.D))
        B1, B2, D1, D2 = B[:, :m1], B[:, m1:], D[:, :m1], D[:, m1:]
        nw = Aw.shape[0]
        Aa = np.block([[A, B2 @ Cw], [np.zeros((nw, A.shape[0])), Aw]])
        Ba = np.block([[B1, B2 @ Dw], [np.zeros((nw, m1)), Bw]])
        Ca = np.hstack([C, D2 @ Cw])
        Da = np.hstack([D1, D2 @ Dw])
        out.append(ct.ss(Aa, Ba, Ca, Da))
    return on_same_points(psys, out)


def closed_loop(v: Partition, Om: np.ndarray, nk: int) -> tuple[np.ndarray, ...]:
    """``(A, B, C, D)`` of ``F_l(P, K)`` for ``K = [[Ak, Bk], [Ck, Dk]] = Om`` and D22 = 0."""
    Ak, Bk, Ck, Dk = Om[:nk, :nk], Om[:nk, nk:], Om[nk:, :nk], Om[nk:, nk:]
    A = np.block([[v.A + v.B2 @ Dk @ v.C2, v.B2 @ Ck], [Bk @ v.C2, Ak]])
    B = np.vstack([v.B1 + v.B2 @ Dk @ v.D21, Bk @ v.D21])
    C = np.hstack([v.C1 + v.D12 @ Dk @ v.C2, v.D12 @ Ck])
    D = v.D11 + v.D12 @ Dk @ v.D21
    return A, B, C, D

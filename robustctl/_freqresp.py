"""Frequency responses of a state-space quadruple by direct solves, batched over frequency."""

from __future__ import annotations

import numpy as np

__all__ = ["response_stack"]


def response_stack(A, B, C, D, w: np.ndarray) -> np.ndarray:
    """``C (jωI − A)⁻¹ B + D`` for every ``ω`` in ``w``: shape ``(len(w), p, m)``, complex.

    One LU solve per frequency (batched); on badly conditioned realizations this is far more
    accurate than a Hessenberg/Schur-based evaluation (see :mod:`robustctl.norms`).
    """
    A, B, C, D = (np.asarray(x, dtype=float) for x in (A, B, C, D))
    w = np.asarray(w, dtype=float)
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D.astype(complex), (w.size, *D.shape)).copy()
    M = 1j * w[:, None, None] * np.eye(n) - A
    return C @ np.linalg.solve(M, np.broadcast_to(B, (w.size, *B.shape))) + D

"""The Tustin map on state-space matrices against python-control's sample_system and the
frequency substitution it is."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from robustctl._bilinear import (
    to_continuous,
    to_continuous_frequency,
    to_discrete,
    to_discrete_frequency,
)
from robustctl.errors import SolverError
from robustctl.frequency import response_stack
from robustctl.testing import random_stable


def test_round_trip_and_frequency_substitution():
    import control as ct

    T = 0.2
    Gc = random_stable(np.random.default_rng(1), 5, 2, 3)
    Gd = ct.sample_system(Gc, T, method="tustin")  # the second route for the forward map
    A, B, C, D = to_discrete(Gc.A, Gc.B, Gc.C, Gc.D, T)
    w = np.array([0.0, 0.3, 2.0, 9.0, 15.0])
    ours = response_stack(A, B, C, D, w, dt=T)
    np.testing.assert_allclose(ours, response_stack(Gd.A, Gd.B, Gd.C, Gd.D, w, dt=T),
                               rtol=1e-10, atol=1e-12)
    wc = to_continuous_frequency(w, T)
    np.testing.assert_allclose(ours, response_stack(Gc.A, Gc.B, Gc.C, Gc.D, wc),
                               rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(to_discrete_frequency(wc, T), w, rtol=1e-14)
    back = to_continuous(A, B, C, D, T)
    for x, y in zip(back, (Gc.A, Gc.B, Gc.C, Gc.D), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(y).max())


def test_gramians_are_kept():
    # the √(2a) scaling makes the discrete Stein Gramians equal to the continuous ones
    T = 0.5
    Gc = random_stable(np.random.default_rng(2), 4, 1, 2)
    A, B, _, _ = to_discrete(Gc.A, Gc.B, Gc.C, Gc.D, T)
    Pd = sla.solve_discrete_lyapunov(A, B @ B.T)
    Pc = sla.solve_continuous_lyapunov(np.asarray(Gc.A), -np.asarray(Gc.B @ Gc.B.T))
    np.testing.assert_allclose(Pd, Pc, rtol=1e-8, atol=1e-10 * np.abs(Pc).max())


def test_pole_at_minus_one_is_refused():
    with pytest.raises(SolverError, match="pole at z = -1"):
        to_continuous([[-1.0]], [[1.0]], [[1.0]], [[0.0]], 0.1)
    with pytest.raises(SolverError, match="sampling time"):
        to_discrete([[-1.0]], [[1.0]], [[1.0]], [[0.0]], 0.0)

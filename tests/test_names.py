"""Signal names carried from P to the controller and the closed loop (robustctl._names)."""

from __future__ import annotations

import control as ct
import numpy as np

import robustctl as rc
from robustctl._names import controller_named, given

# python-control's SB10AD test plant, inputs (w, u), outputs (z, y)
ABCD = (-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])


def _same_matrices(a: ct.StateSpace, b: ct.StateSpace) -> None:
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_hinfsyn_names_k_and_the_closed_loop_and_changes_no_number():
    named = ct.ss(*ABCD, inputs=["d", "force"], outputs=["err", "pos"])
    r, r0 = rc.hinfsyn(named, 1, 1), rc.hinfsyn(ct.ss(*ABCD), 1, 1)
    assert (r.K.input_labels, r.K.output_labels) == (["pos"], ["force"])
    assert (r.CL.input_labels, r.CL.output_labels) == (["d"], ["err"])
    _same_matrices(r.K, r0.K)
    _same_matrices(r.CL, r0.CL)
    assert r.gamma == r0.gamma
    # an unnamed plant: the controller keeps python-control's defaults
    assert (r0.K.input_labels, r0.K.output_labels) == (["u[0]"], ["y[0]"])


def test_h2syn_and_generalized_plant_names():
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1.0], [1.0, 0]],
              inputs=["w", "u"], outputs=["x_err", "effort", "meas"])
    h = rc.h2syn(P, 1, 1)
    assert (h.K.input_labels, h.K.output_labels) == (["meas"], ["u"])
    assert (h.CL.input_labels, h.CL.output_labels) == (["w"], ["x_err", "effort"])
    gp = rc.GeneralizedPlant(P, nmeas=1, ncon=1)
    assert rc.hinfsyn(gp).K.input_labels == ["meas"]


def test_mixsyn_loop_shaping_and_musyn_name_the_controls():
    G = ct.tf([200.0], [10.0, 1.0], inputs="torque", outputs="angle")
    m = rc.mixsyn(G, rc.performance_weight(1.5, 10, 1e-4), 1.0)
    assert m.K.output_labels == ["torque"] and m.K.input_labels == ["v[0]"]  # augw's error v
    assert m.CL.input_labels == ["w[0]"] and m.CL.output_labels == ["z1[0]", "z2[0]"]
    n = rc.ncfsyn(G)  # positive feedback u = K y: K reads G's output
    assert (n.K.input_labels, n.K.output_labels) == (["angle"], ["torque"])
    ls = rc.loopsyn(G, ct.tf([2.0], [1.0, 0.0]))  # u = K (r − y): the input is an error
    assert ls.K.output_labels == ["torque"] and not given(ls.K.input_labels)
    P = ct.ss([[1.0]], [[0.5, 1.0, 1.0]], [[1.0], [1.0], [1.0]],
              [[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.0, 0.1, 0.0]],
              inputs=["u_d", "w", "u"], outputs=["y_d", "z", "y"])
    d = rc.musyn(P, [("complex", 1)], 1, 1, omega=np.logspace(-2, 2, 6), max_iter=0,
                 verbose=False)
    assert (d.K.input_labels, d.K.output_labels) == (["y"], ["u"])
    N = rc.lft_lower(P, d.K)
    assert (N.input_labels, N.output_labels) == (["u_d", "w"], ["y_d", "z"])


def test_lft_lower_keeps_only_user_names():
    P = ct.ss(*ABCD, inputs=["d", "u[0]"], outputs=["y[0]", "y[1]"])  # w named, z default
    cl = rc.lft_lower(P, [[-2.0]])
    assert cl.input_labels == ["d"] and cl.output_labels == ["y[0]"]
    assert float(cl.A[0, 0]) == -3.0  # u = -2 y: the pole moves from -1 to -3


def test_helpers():
    assert not given(["u[0]", "y[12]", "x[3]"]) and given(["u[0]", "force"])
    K = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    P = ct.ss(*ABCD)
    assert controller_named(K, P, 1, 1) is K  # nothing to name: the same object

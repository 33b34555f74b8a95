"""Bad input gets a clear error at the boundary, never a hang or a wrong answer.

Each case names the argument, the value found and a remedy. The NaN cases used to hang (> 60 s in
SLICOT TD04AD, reached by converting a transfer function to state space); they are checked before
any conversion now, so the tests simply call them.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from robustctl import hinf_norm, linf_norm
from robustctl.errors import BackendMissing, DimensionError, InvalidOptionError
from robustctl.hinf import augw, hinfsyn, mixsyn
from robustctl.metrics import loop_metrics, step_metrics
from robustctl.mu import mussv, robust_analysis, worst_case_gain_curve

NAN, INF = float("nan"), float("inf")
LAG = ct.tf([1.0], [1.0, 1.0])
W1 = ct.tf([1.0], [1.0, 0.1])
BAD_TF = ct.tf([NAN], [1.0, 1.0])
N_FIRST_ORDER = ct.ss([[-1.0]], [[1.0, 1.0]], [[0.5], [0.2]], np.zeros((2, 2)))


def _p_tf(bad):
    """A 2x2 transfer-function generalized plant with one bad coefficient."""
    den = [[[1.0, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, 2.0]]]
    return ct.tf([[[bad], [1.0]], [[1.0], [1.0]]], den)


NON_FINITE = {
    "mixsyn G tf nan": (lambda: mixsyn(BAD_TF, W1=W1), "G", "nan"),
    "mixsyn W1 tf inf": (lambda: mixsyn(LAG, W1=ct.tf([1.0], [1.0, INF])), "W1", "inf"),
    "mixsyn W2 number nan": (lambda: mixsyn(LAG, W1=W1, W2=NAN), "W2", "nan"),
    "augw W3 ss inf": (lambda: augw(LAG, W1, W3=ct.ss([[INF]], [[1.0]], [[1.0]], [[0.0]])),
                       "W3", "inf"),
    "augw G ss nan": (lambda: augw(ct.ss([[-1.0]], [[NAN]], [[1.0]], [[0.0]]), W1), "G", "nan"),
    "hinfsyn P tf nan": (lambda: hinfsyn(_p_tf(NAN), 1, 1), "P", "nan"),
    "hinfsyn P ss inf": (lambda: hinfsyn(ct.ss(-1, [[1, 1]], [[1], [1]], [[0, INF], [1, 0]]),
                                         1, 1), "P", "inf"),
    "hinf_norm tf nan": (lambda: hinf_norm(BAD_TF), "sys", "nan"),
    "linf_norm tf inf": (lambda: linf_norm(ct.tf([1.0, INF], [1.0, 1.0])), "sys", "inf"),
    "loop_metrics G tf nan": (lambda: loop_metrics(BAD_TF, LAG), "G", "nan"),
    "step_metrics tf nan": (lambda: step_metrics(BAD_TF), "sys", "nan"),
    "mussv tf nan": (lambda: mussv(BAD_TF, [("complex", 1)], [1.0]), "sys_or_frd", "nan"),
    "robust_analysis N tf nan": (
        lambda: robust_analysis(_p_tf(NAN), [("real", 1)], (1, 1), [1.0]), "N", "nan"),
    "worst_case_gain_curve N ss nan": (
        lambda: worst_case_gain_curve(ct.ss([[NAN]], [[1.0, 1.0]], [[0.5], [0.2]],
                                            np.zeros((2, 2))), [("real", 1)], (1, 1), [1.0],
                                      verbose=False), "N", "nan"),
}


@pytest.mark.parametrize("case", list(NON_FINITE), ids=list(NON_FINITE))
def test_non_finite_lti_data_is_refused_before_any_conversion(case):
    run, argument, value = NON_FINITE[case]
    with pytest.raises(DimensionError) as info:
        run()
    msg = str(info.value)
    assert argument in msg and value in msg and "finite" in msg
    assert "fix it" in msg or "give a finite number" in msg  # the remedy


BAD_OMEGA = {
    "negative": ([1.0, -2.0], r"omega\[1\] = -2\.0 is negative"),
    "nan": ([1.0, NAN], r"omega\[1\] = nan is not finite"),
    "inf": ([INF], r"omega\[0\] = inf is not finite"),
    "empty": ([], r"non-empty 1-D .*shape \(0,\)"),
    "2-D": ([[1.0, 2.0]], r"non-empty 1-D .*shape \(1, 2\)"),
}
MU_ENTRY_POINTS = {
    "mussv": lambda w: mussv(ct.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]]), [("complex", 1)], w),
    "robust_analysis": lambda w: robust_analysis(N_FIRST_ORDER, [("real", 1)], (1, 1), w),
    "worst_case_gain_curve": lambda w: worst_case_gain_curve(
        N_FIRST_ORDER, [("real", 1)], (1, 1), w, levels=[0.0, 1.0], verbose=False),
}


@pytest.mark.parametrize("entry", list(MU_ENTRY_POINTS))
@pytest.mark.parametrize("kind", list(BAD_OMEGA))
def test_bad_frequency_grid_is_a_dimension_error(entry, kind):
    # musyn already refused negative frequencies; robust_analysis used to analyse them
    omega, message = BAD_OMEGA[kind]
    with pytest.raises(DimensionError, match=message):
        MU_ENTRY_POINTS[entry](omega)


def test_zero_frequency_is_allowed():
    assert mussv(ct.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]]), [("complex", 1)],
                 [0.0]).peak_upper == pytest.approx(2.0, rel=1e-9)


@pytest.mark.backend("cvxpy")
def test_unknown_solver_name_lists_the_installed_solvers():
    import cvxpy

    from robustctl.lpv import PolytopicSystem, lpv_hinfsyn, quadratic_hinf

    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0, 0], [0, 1], [1, 0]])
    for run in (lambda: lpv_hinfsyn(PolytopicSystem([P], [[0.0]]), 1, 1, solver="NOSUCH"),
                lambda: quadratic_hinf(PolytopicSystem([ct.ss(-1.0, 1, 1, 0)], [[0.0]]),
                                       solver="NOSUCH")):
        with pytest.raises(InvalidOptionError, match="'NOSUCH' is not a cvxpy solver name") as e:
            run()
        assert isinstance(e.value, ValueError) and not isinstance(e.value, BackendMissing)
        assert all(name in str(e.value) for name in cvxpy.installed_solvers())
        assert "pip install" not in str(e.value)


@pytest.mark.backend("cvxpy")
def test_known_but_missing_solver_gets_the_pip_hint():
    import cvxpy

    from robustctl._backends import cvxpy_solver

    missing = [s for s in cvxpy.settings.SOLVERS if s not in cvxpy.installed_solvers()]
    if not missing:
        pytest.skip("every solver cvxpy knows is installed")
    with pytest.raises(BackendMissing, match=r"is a cvxpy solver but .*pip install") as info:
        cvxpy_solver(missing[0].lower())
    assert not isinstance(info.value, InvalidOptionError)


@pytest.mark.backend("cvxpy")
def test_non_string_solver_is_an_invalid_option():
    from robustctl._backends import cvxpy_solver

    with pytest.raises(InvalidOptionError, match="solver must be a cvxpy solver name"):
        cvxpy_solver(3)

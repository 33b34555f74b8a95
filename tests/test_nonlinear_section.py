"""The nonlinear_control section's helpers (the section itself runs in the report build)."""

from __future__ import annotations

import numpy as np

from robustctl.nonlinear import inertial_parameters, regressor, sinusoid
from robustctl.robot import presets
from robustctl_plants.bosch_scara.report import SECTION_IDS
from robustctl_plants.bosch_scara.sections import nonlinear_control as sec


def test_section_is_registered():
    assert "nonlinear_control" in SECTION_IDS


def test_switching_gain_bounds_the_model_torque_along_the_reference():
    rr = presets.planar("RR")
    ref = sinusoid(amplitude=[1.0, 1.0], frequency=1.0)
    kbar = sec._kbar(rr, ref, 1.0)
    # Eq. 218 bound against Y φ from the regressor at times the bound did not sample
    t = np.linspace(0.0013, 0.9987, 97)
    r = ref(t)
    tau = regressor(rr, r.q, r.qd, r.qd, r.qdd) @ inertial_parameters(rr)
    assert np.all(np.abs(tau).max(axis=0) * 1.1 < kbar)


def test_table_lists_every_run():
    nums = {"a": {"rms_error": [0.1, 0.2]}, "b": {"rms_error": [1e-3, 2e-3]}, "x": 0.5}
    table = sec._table(nums, keys=("rms_error",))
    assert table.count("\n") == 3 and "| b | 0.001, 0.002 |" in table


def test_quick_mode_does_not_start_a_dk_design():
    from robustctl_plants.bosch_scara.designs import Designs

    study = Designs()
    assert sec._cached_mu(study, quick=True) is None
    assert not study._kept  # nothing was designed to answer
    marker = object()
    study._kept[("mu", True)] = marker
    assert sec._cached_mu(study, quick=True) is marker


def test_chapter4_table_rows_and_stability_cells():
    row = {"rms_error": 0.5, "peak_error": 1.0, "final_error": 0.2, "peak_u": 4.0,
           "bounded_not_growing": True}
    nums = {"K": {"nonlinear": row, "linear θ2 = 0": row | {"poles_stable": False,
                                                              "bounded_not_growing": False}},
            "t_final": 1.0, "skipped": []}
    table = sec._chapter4_table(nums)
    assert table.count("\n") == 3
    assert "| K | nonlinear | 0.5 | 1 | 0.2 | 4 | yes |" in table
    assert "| no (poles unstable) |" in table

"""The design scripts of ``reports/`` compute what the report sections compute.

The cheap scripts run in quick mode (in this process, with ``runpy``) and their headline numbers
must equal the section's, bit for bit: both call the same builders of
:mod:`robustctl_plants.bosch_scara.problems` and :mod:`robustctl_plants.bosch_scara.designs`. For
the costly ones
(H∞ of Fig. 4.17, D-K, the μ-analyses, the LPV LMIs, the simulations, the configuration
ranking) the first costly call is intercepted: the script and the section must hand the same
plant (or task) and the same options to it.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import robustctl as rc
from robustctl_plants.bosch_scara import designs as study_designs
from robustctl_plants.bosch_scara import problems
from robustctl_plants.bosch_scara.report import SECTION_IDS

REPORTS = Path(__file__).resolve().parents[1] / "reports"


def _run_script(name: str, out: Path, monkeypatch) -> dict:
    """Run ``reports/<name>.py --quick --out out``; return its numbers.json.

    The figures are made but not rendered (``savefig`` records the file name instead): drawing
    them is most of the scripts' time, and the gallery build (``make docs``) renders them.
    """
    saved = []
    monkeypatch.setattr(Figure, "savefig", lambda fig, path, **kw: saved.append(Path(path)))
    monkeypatch.setattr(sys, "argv", [str(REPORTS / f"{name}.py"), "--quick", "--out", str(out)])
    runpy.run_path(str(REPORTS / f"{name}.py"), run_name="__main__")
    assert saved and all(p.parent == out and p.suffix == ".png" for p in saved), saved
    return json.loads((out / "numbers.json").read_text(encoding="utf-8"))


def _section(name: str):
    return importlib.import_module(f"robustctl_plants.bosch_scara.sections.{name}").run(
        quick=True, verbose=False)


def _reproduces(result, name: str) -> None:
    assert result.summary.rstrip().endswith(
        f"Reproduce: `python reports/{name}.py` (`--quick` for the coarse grids).")


def test_every_section_names_its_script():
    for sid in SECTION_IDS:
        assert (REPORTS / f"{sid}.py").is_file(), f"no design script for section {sid!r}"
        source = importlib.util.find_spec(f"robustctl_plants.bosch_scara.sections.{sid}").origin
        text = Path(source).read_text(encoding="utf-8")
        assert f'reproduce("{sid}")' in text or f"Reproduce: `python reports/{sid}.py`" in text


def test_every_script_is_written_out_design_code():
    for script in sorted(REPORTS.glob("*.py")):
        text = script.read_text(encoding="utf-8")
        lines = text.count("\n")
        assert 60 <= lines <= 150, f"{script.name}: {lines} lines"
        assert "run_section_script" not in text and "sections import run" not in text
        assert text.startswith('"""') and "Run: python reports/" in text  # the gallery title


def test_robot_core_script_matches_the_section(tmp_path, monkeypatch, capsys):
    ours = _run_script("robot_core", tmp_path, monkeypatch)
    res = _section("robot_core")
    _reproduces(res, "robot_core")
    n = res.numbers
    assert ours["abb_mu_max"] == n["manipulability"]["abb"]["mu_max"]
    assert ours["stanford_mu_max"] == n["manipulability"]["stanford"]["mu_max"]
    assert ours["puma_M11_ratio"] == n["puma560"]["M11_ratio"]
    assert ours["bosch_M11_theta2_0"] == n["bosch_scara"]["M11_theta2_0"]
    assert ours["bosch_M11_theta2_pi2"] == n["bosch_scara"]["M11_theta2_pi2"]
    assert ours["max_reach_m α2 = π/4"] == n["workspace_twist"]["α2 = π/4"]["max_reach_m"]


def test_plant_family_script_matches_the_section(tmp_path, monkeypatch, capsys):
    ours = _run_script("plant_family", tmp_path, monkeypatch)
    res = _section("plant_family")
    _reproduces(res, "plant_family")
    for key in ("grid_points_per_parameter", "resonance_hz_range", "damping_range",
                "all_members_one_integrator"):
        assert ours[key] == res.numbers[key], key


def test_nominal_mixsyn_script_matches_the_section(tmp_path, monkeypatch, capsys):
    ours = _run_script("nominal_mixsyn", tmp_path, monkeypatch)
    res = _section("nominal_mixsyn")
    _reproduces(res, "nominal_mixsyn")
    for n in (1, 2):
        for key in ("gamma", "ms", "mt", "wc", "pm_deg", "reference_overshoot_pct",
                    "disturbance_steady_state"):
            assert ours[f"design{n}"][key] == res.numbers[f"design{n}"][key], (n, key)


class _Called(Exception):
    """Raised by a recorder in place of a costly synthesis."""


def _recorder(calls: list):
    def record(plant, *args, **kwargs):
        calls.append((plant, args, kwargs))
        raise _Called

    return record


def _both_stop(name: str, section_run, tmp_path, monkeypatch) -> None:
    """Run script ``name`` in quick mode, then the section, each up to its first costly call."""
    monkeypatch.setattr(sys, "argv", [f"{name}.py", "--quick", "--out", str(tmp_path)])
    with pytest.raises(_Called):
        runpy.run_path(str(REPORTS / f"{name}.py"), run_name="__main__")
    with pytest.raises(_Called):
        section_run(quick=True, verbose=False)


def _same_plant(a, b) -> None:
    assert (a.nmeas, a.ncon, a.blocks, a.perf_shape) == (b.nmeas, b.ncon, b.blocks, b.perf_shape)
    for x, y in zip((a.P.A, a.P.B, a.P.C, a.P.D), (b.P.A, b.P.B, b.P.C, b.P.D), strict=True):
        np.testing.assert_array_equal(x, y)


def _same_options(a: dict, b: dict) -> None:
    a, b = dict(a), dict(b)
    a.pop("verbose", None), b.pop("verbose", None)
    assert set(a) == set(b)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_mu_synthesis_script_calls_musyn_as_the_design(tmp_path, monkeypatch, capsys):
    script, design = [], []
    monkeypatch.setattr(rc, "musyn", _recorder(script))
    monkeypatch.setattr(study_designs, "musyn", _recorder(design))
    monkeypatch.setattr(sys, "argv", ["mu_synthesis.py", "--quick", "--out", str(tmp_path)])
    with pytest.raises(_Called):
        runpy.run_path(str(REPORTS / "mu_synthesis.py"), run_name="__main__")
    with pytest.raises(_Called):
        study_designs.mu_controller(quick=True)
    (p_script, a_script, k_script), (p_design, a_design, k_design) = script[0], design[0]
    _same_plant(p_script, p_design)
    assert a_script == a_design == ()
    _same_options(k_script, k_design)
    assert k_script["method"] == "dk" and k_script["max_iter"] == 4  # the quick options


def test_robust_hinf_script_synthesises_the_design_problem(tmp_path, monkeypatch, capsys):
    script, design = [], []
    monkeypatch.setattr(rc, "hinfsyn", _recorder(script))  # the script's call, not the D search
    monkeypatch.setattr(sys, "argv", ["robust_hinf.py", "--quick", "--out", str(tmp_path)])
    with pytest.raises(_Called):
        runpy.run_path(str(REPORTS / "robust_hinf.py"), run_name="__main__")
    monkeypatch.setattr(problems, "hinfsyn", _recorder(design))
    with pytest.raises(_Called):
        problems.robust_hinf_design(1)  # the report's unscaled design (Designs.robust_hinf)
    (p_script, a_script, k_script), (p_design, a_design, k_design) = script[0], design[0]
    _same_plant(p_script, p_design)
    assert a_script == a_design == ()
    _same_options(k_script, k_design)


def test_robust_hinf_mu_script_analyses_the_section_loop(tmp_path, monkeypatch, capsys):
    from robustctl_plants.bosch_scara.sections import robust_hinf_mu

    script, section = [], []
    monkeypatch.setattr(rc, "robust_analysis", _recorder(script))
    monkeypatch.setattr(robust_hinf_mu, "robust_analysis", _recorder(section))
    _both_stop("robust_hinf_mu", robust_hinf_mu.run, tmp_path, monkeypatch)
    (n_script, a_script, k_script), (n_section, a_section, k_section) = script[0], section[0]
    _same_plant(n_script, n_section)  # N = F_l(P, K): same plant, same controller
    assert a_script == a_section == ()
    assert k_script.pop("uncertain").names == k_section.pop("uncertain").names
    _same_options(k_script, k_section)
    assert k_script["omega"].size == 150  # the quick grid


@pytest.mark.parametrize("name", ["order_reduction", "hinf_vs_mu"])
def test_scripts_on_the_mu_controller_take_the_sections_design(name, tmp_path, monkeypatch,
                                                                capsys):
    calls = []

    def mu_controller(**kwargs):
        calls.append(kwargs)
        raise _Called

    monkeypatch.setattr(study_designs, "mu_controller", mu_controller)
    monkeypatch.setattr(sys, "argv", [f"{name}.py", "--quick", "--out", str(tmp_path)])
    with pytest.raises(_Called):
        runpy.run_path(str(REPORTS / f"{name}.py"), run_name="__main__")
    section = importlib.import_module(f"robustctl_plants.bosch_scara.sections.{name}")
    with pytest.raises(_Called):
        section.run(quick=True, verbose=False)  # through Designs.mu
    assert [c["quick"] for c in calls] == [True, True]


def test_the_order_scan_and_analysis_options_are_shared():
    from robustctl_plants.bosch_scara.sections import order_reduction

    assert order_reduction.scan is study_designs.scan_orders
    omega = study_designs.mu_options(True)["omega"]
    quick = study_designs.degradation_options(omega, True)
    assert quick["omega"].size == 14 and quick["n_levels"] == 5


def test_jm_sensitivity_script_analyses_the_sections_loop(tmp_path, monkeypatch, capsys):
    from robustctl_plants.bosch_scara.sections import jm_sensitivity

    script, section = [], []
    monkeypatch.setattr(rc, "robust_analysis", _recorder(script))
    monkeypatch.setattr(jm_sensitivity, "robust_analysis", _recorder(section))
    _both_stop("jm_sensitivity", jm_sensitivity.run, tmp_path, monkeypatch)
    (n_script, _, k_script), (n_section, _, k_section) = script[0], section[0]
    _same_plant(n_script, n_section)  # the printed case's robust H∞ loop
    assert k_script.pop("uncertain").names == k_section.pop("uncertain").names
    _same_options(k_script, k_section)
    assert jm_sensitivity.CASES is study_designs.JM_CASES


def test_lpv_script_designs_on_the_sections_box(tmp_path, monkeypatch, capsys):
    # γ* is faked (1.0 everywhere: the first box of the scan qualifies) and the synthesis is
    # intercepted, so no LMI is solved; both must hand the same vertex plants to lpv_hinfsyn
    import robustctl.lpv as lpv
    from robustctl_plants.bosch_scara.sections import lpv as section

    script, design = [], []
    for module, calls in ((lpv, script), (section, design)):
        monkeypatch.setattr(module, "lpv_gamma_opt", lambda *a, **k: 1.0)
        monkeypatch.setattr(module, "lpv_hinfsyn", _recorder(calls))
    # the section keeps each box's γ* as an LPVOptimum (its designs start from it)
    monkeypatch.setattr(section, "lpv_optimum",
                        lambda psys, nmeas, ncon: lpv.LPVOptimum(1.0, psys, nmeas, ncon, "", ()))
    _both_stop("lpv", section.run, tmp_path, monkeypatch)
    (g_script, a_script, _), (g_section, a_section, _) = script[0], design[0]
    assert a_script == a_section == (1, 1)
    np.testing.assert_array_equal(g_script.params, g_section.params)
    for v, w in zip(g_script.vertices, g_section.vertices, strict=True):
        for x, y in zip((v.A, v.B, v.C, v.D), (w.A, w.B, w.C, w.D), strict=True):
            np.testing.assert_array_equal(x, y)


def test_nonlinear_script_simulates_as_the_section(tmp_path, monkeypatch, capsys):
    from robustctl_plants.bosch_scara.sections import nonlinear_control as section

    script, design = [], []
    monkeypatch.setattr(rc, "simulate", _recorder(script))
    monkeypatch.setattr(section, "simulate", _recorder(design))
    _both_stop("nonlinear_control", section.run, tmp_path, monkeypatch)
    (rob_s, a_s, k_s), (rob_d, a_d, k_d) = script[0], design[0]  # PD-gravity on the RR arm
    assert rob_s.name == rob_d.name and rob_s.n == rob_d.n == 2
    law_s, ref_s, span_s = a_s
    law_d, ref_d, span_d = a_d
    assert type(law_s) is type(law_d) and span_s == span_d == (0.0, 0.3)
    t = np.linspace(0.0, 0.3, 7)
    np.testing.assert_array_equal(ref_s(t).q, ref_d(t).q)
    q, qd = np.array([0.2, -0.1]), np.array([0.3, 0.4])  # same gains: same torque
    np.testing.assert_array_equal(law_s.torque(0.1, q, qd, ref_s(0.1)),
                                  law_d.torque(0.1, q, qd, ref_d(0.1)))
    assert k_s == k_d


def test_selection_script_ranks_the_sections_candidates(tmp_path, monkeypatch, capsys):
    from robustctl_plants.bosch_scara.sections import selection as section

    script, design = [], []
    monkeypatch.setattr(rc, "select_configuration", _recorder(script))
    monkeypatch.setattr(section, "select_configuration", _recorder(design))
    _both_stop("selection", section.run, tmp_path, monkeypatch)
    (task_s, (cands_s,), _), (task_d, (cands_d,), _) = script[0], design[0]
    assert task_s.name == task_d.name == "two_circles"
    np.testing.assert_array_equal(task_s.points, task_d.points)
    assert [c.name for c in cands_s] == [c.name for c in cands_d]
    assert len(cands_s) == 16  # quick: 8 structures × 1 scale × 2 base offsets

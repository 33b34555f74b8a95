"""The Bosch SCARA robust-design study (thesis chapters 2–6) as a robustctl report.

Registered as ``bosch-scara`` in the entry-point group ``robustctl.reports``; build it with
``robustctl report bosch-scara [--quick]``. Each section is a module of
:mod:`robustctl_plants.bosch_scara.sections` with ``run(*, quick=False, verbose=False) ->
SectionResult``;
the modules are imported only when the report is built. Each build makes one
:class:`robustctl_plants.bosch_scara.designs.Designs` and hands it to the sections that take a
``context``,
so a design several sections use (the μ controller, the §4.6.2 H∞ controller) is computed once.
"""

from __future__ import annotations

from robustctl.report.builder import Report

__all__ = ["GROUPS", "REPORT", "SECTION_IDS"]

#: Section ids in display order: the order of the study in the thesis, then the Jm1 sensitivity
#: check, which revisits the designs of the earlier sections with the suspected motor inertia,
#: then the nonlinear laws of chapter 5 on the RR, RT and SCARA arms, then the configuration and
#: control selection of chapter 6.
SECTION_IDS: tuple[str, ...] = (
    "robot_core",
    "plant_family",
    "nominal_mixsyn",
    "robust_hinf",
    "robust_hinf_mu",
    "mu_synthesis",
    "hinf_vs_mu",
    "order_reduction",
    "lpv",
    "jm_sensitivity",
    "nonlinear_control",
    "selection",
)

#: Sections that share designs run together (one :class:`~.designs.Designs` per group, in report
#: order); ``robustctl report`` runs the groups in parallel worker processes. The μ controller's
#: D-K iteration is analysed by four sections, which keep it in one group (quick mode's
#: nonlinear section uses it only once designed); the others are independent. Longest first:
#: a worker takes the next group when it is free. Sections named here in no group run alone.
GROUPS: tuple[tuple[str, ...], ...] = (
    ("mu_synthesis", "hinf_vs_mu", "order_reduction", "nonlinear_control"),
    ("lpv",),
    ("jm_sensitivity",),
    ("robust_hinf", "robust_hinf_mu"),
)

DESCRIPTION = """\
Robust control of the joints of a Bosch SCARA robot, after the 2015 thesis *Model based control
of a reconfigurable robot* (chapters 2–6), recomputed with robustctl: the robot model from the
Global Kinematic Model and recursive Newton–Euler dynamics, the uncertain joint servo models,
mixed-sensitivity and robust H∞ designs, μ-analysis, D-K and D,G-K μ-synthesis, controller order
reduction and a polytopic LPV design; then the nonlinear laws of chapter 5 (PD-gravity, computed
torque, sliding mode, adaptive control) on the nonlinear robot, and the configuration and control
selection of chapter 6. Each section lists our numbers beside those printed in the thesis; the
thesis's model is not fully stated, so differences are expected and explained.
"""

REPORT = Report(
    name="bosch-scara",
    title="Bosch SCARA: robust and LPV joint control",
    sections=[(sid, f"robustctl_plants.bosch_scara.sections.{sid}:run") for sid in SECTION_IDS],
    description=DESCRIPTION,
    context="robustctl_plants.bosch_scara.designs:Designs",
    groups=GROUPS,
)

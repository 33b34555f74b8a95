"""Study sections of the Bosch SCARA report.

Each module has ``run(*, quick=False, verbose=False) -> SectionResult``; those that use the
study's designs also take ``context``, the build's :class:`plants.bosch_scara.designs.Designs`
(a new one when not given). Sections import no other section: shared designs live in
:mod:`plants.bosch_scara.designs`.
"""

"""Study sections of the Bosch SCARA report.

Each module has ``run(*, quick=False, verbose=False) -> SectionResult``; those that use the
study's designs also take ``context``, the build's
:class:`robustctl_plants.bosch_scara.designs.Designs`
(a new one when not given). Sections import no other section: shared designs live in
:mod:`robustctl_plants.bosch_scara.designs`.
"""

__all__ = ["reproduce"]


def reproduce(section_id: str) -> str:
    """The closing paragraph of a section's summary: the design script that reproduces it.

    Examples
    --------
    >>> reproduce("robust_hinf").strip()
    'Reproduce: `python reports/robust_hinf.py` (`--quick` for the coarse grids).'
    """
    return f"\n\nReproduce: `python reports/{section_id}.py` (`--quick` for the coarse grids)."

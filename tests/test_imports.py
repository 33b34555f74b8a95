"""The import graph of the code: no cycles, no reach into another package's private names.

The graph is read from the source (tests/_import_graph.py): a function-level import that closes
a cycle only postpones it, so it counts.
"""

from __future__ import annotations

import pytest
from _import_graph import find_cycle, graph, private_owner, private_reaches


def test_the_graph_is_read():
    edges = graph()
    assert "robustctl.hinf" in edges["robustctl.dk.iteration"]
    assert "robustctl.plant" in edges["robustctl.hinf.synthesis"]


def test_no_import_cycle():
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_a_cycle_is_found():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_private_name_is_imported_across_packages():
    found = private_reaches()
    assert not found, "imports of another package's private names:\n" + "\n".join(found)


@pytest.mark.parametrize("target, names, owner", [
    ("robustctl.lpv._plant", ("add_prefilter",), "robustctl.lpv"),
    ("robustctl_plants.bosch_scara.sections.lpv", ("_box",),
     "robustctl_plants.bosch_scara.sections"),
    ("robustctl.mu", ("mussv",), None),
    ("robustctl._validate", ("finite_lti",), "robustctl"),
])
def test_private_owner(target, names, owner):
    assert private_owner(target, names) == owner

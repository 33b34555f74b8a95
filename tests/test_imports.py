"""The import graph of the code: no cycles, no reach into another package's private names.

Every ``import`` statement is read from the source (module level and inside functions alike; a
function-level import that closes a cycle only postpones it). Imports under
``if TYPE_CHECKING:`` are left out: they never run. Importing ``a.b.c`` runs the ``__init__`` of
``a.b`` too, so an edge to ``a.b.c`` is also an edge to each package on the way that does not
contain the importer.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Folders whose modules form the graph; tests are not in it (they test private modules).
PRODUCT = ("robustctl", "plants")
#: Folders whose imports of private names are checked too.
CHECKED = (*PRODUCT, "bench", "reports")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules(folders) -> dict[str, Path]:
    found = {}
    for folder in folders:
        for path in sorted((ROOT / folder).rglob("*.py")):
            found[_module_name(path)] = path
    return found


MODULES = _modules(PRODUCT)


def _is_package(name: str) -> bool:
    return name in MODULES and MODULES[name].name == "__init__.py"


def _type_checking_block(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"))


def _imports(tree: ast.AST):
    """Every Import/ImportFrom node outside ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if _type_checking_block(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _base(importer: str, node: ast.ImportFrom, path: Path) -> str:
    if not node.level:
        return node.module or ""
    package = importer if path.name == "__init__.py" else importer.rpartition(".")[0]
    parts = package.split(".")
    parts = parts[: len(parts) - node.level + 1]
    return ".".join(parts + ([node.module] if node.module else []))


def imported(importer: str, path: Path):
    """``(target, names)`` per import: the module named, and the names taken from it."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in _imports(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
            continue
        base = _base(importer, node, path)
        for alias in node.names:
            sub = f"{base}.{alias.name}"
            if sub in MODULES or (ROOT / Path(*sub.split("."))).with_suffix(".py").exists():
                yield sub, ()
            else:
                yield base, (alias.name,)


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def graph() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {name: set() for name in MODULES}
    for name, path in MODULES.items():
        own = set(_ancestors(name)) | ({name} if _is_package(name) else set())
        for target, _ in imported(name, path):
            for t in (*_ancestors(target), target):
                if t in MODULES and t not in own and t != name:
                    edges[name].add(t)
    return edges


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as a list of modules (first = last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt):], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def _private_owner(target: str, names: tuple[str, ...]) -> str | None:
    """The package whose private name the import reaches, or None for a public import."""
    parts = target.split(".")
    for i, part in enumerate(parts):
        if part.startswith("_") and not part.startswith("__"):
            return ".".join(parts[:i])
    if any(n.startswith("_") and not n.startswith("__") for n in names):
        return target if _is_package(target) else target.rpartition(".")[0]
    return None


def private_reaches() -> list[str]:
    found = []
    for name, path in _modules(CHECKED).items():
        for target, names in imported(name, path):
            owner = _private_owner(target, names)
            if owner is not None and not (name == owner or name.startswith(owner + ".")):
                found.append(f"{path.relative_to(ROOT)}: {target} {list(names)} (private to "
                             f"{owner or 'the top level'})")
    return found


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
    ("plants.bosch_scara.sections.lpv", ("_box",), "plants.bosch_scara.sections"),
    ("robustctl.mu", ("mussv",), None),
    ("robustctl._validate", ("finite_lti",), "robustctl"),
])
def test_private_owner(target, names, owner):
    assert _private_owner(target, names) == owner

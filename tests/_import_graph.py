"""The import graph of the code read from its source, for tests/test_imports.py and the layer
checks of single packages.

Every ``import`` statement counts, module level and inside functions alike; imports under
``if TYPE_CHECKING:`` are left out (they never run). Importing ``a.b.c`` runs the ``__init__`` of
``a.b`` too, so an edge to ``a.b.c`` is also an edge to each package on the way that does not
contain the importer.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Folders whose modules form the graph; tests are not in it (they test private modules).
PRODUCT = ("robustctl", "plants")
#: Folders whose imports of private names are checked too.
CHECKED = (*PRODUCT, "bench", "reports")


#: Folders that install under another name (pyproject.toml's package-dir).
INSTALLED_AS = {"plants": "robustctl_plants"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    parts[0] = INSTALLED_AS.get(parts[0], parts[0])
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


def private_owner(target: str, names: tuple[str, ...]) -> str | None:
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
            owner = private_owner(target, names)
            if owner is not None and not (name == owner or name.startswith(owner + ".")):
                found.append(f"{path.relative_to(ROOT)}: {target} {list(names)} (private to "
                             f"{owner or 'the top level'})")
    return found

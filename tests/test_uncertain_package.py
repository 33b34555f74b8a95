"""robustctl.uncertain as a package: its imports run one way and its internals stay inside.

The imports are read from the source (module level and inside functions alike), so an import
deferred into a function to dodge a cycle counts as the cycle it is.
"""

from __future__ import annotations

import ast
import pathlib

import control
import numpy as np

import robustctl
from robustctl import uncertain

ROOT = pathlib.Path(robustctl.__file__).parent.parent
# the documented order of the package: each module imports only modules before it
LAYERS = [
    "blocks",
    "reduce",
    "_singular",
    "_kernel",
    "_structured",
    "_algebra",
    "elements",
    "matrix",
    "system",
]


def _modules() -> dict[str, pathlib.Path]:
    mods = {}
    for pkg in ("robustctl", "plants"):
        for f in (ROOT / pkg).rglob("*.py"):
            parts = f.relative_to(ROOT).with_suffix("").parts
            mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return mods


def _imports(mods) -> dict[str, list[tuple[str, list[str]]]]:
    """Module -> [(imported module, names taken from it)], every import statement of its body."""
    out = {}
    for mod, path in mods.items():
        package = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        found = []
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found += [(a.name, []) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = package[: len(package) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                names = [a.name for a in node.names]
                subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in mods]
                # "from pkg import sub" imports the submodule; the package only for its own names
                found += [(s, []) for s in subs]
                if len(subs) < len(names):
                    found.append((target, names))
        out[mod] = found
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    comps: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return comps


def test_no_import_cycle_through_the_uncertain_package_or_lft():
    mods = _modules()
    imports = _imports(mods)
    graph = {m: {t for t, _ in imports[m] if t in mods and t != m} for m in mods}
    ours = [
        c
        for c in _cycles(graph)
        if any(m.startswith(("robustctl.uncertain", "robustctl.lft")) for m in c)
    ]
    assert ours == []


def test_the_package_modules_import_only_earlier_layers():
    mods = _modules()
    imports = _imports(mods)
    prefix = "robustctl.uncertain."
    for k, layer in enumerate(LAYERS):
        inside = {t[len(prefix) :] for t, _ in imports[prefix + layer] if t.startswith(prefix)}
        assert inside <= set(LAYERS[:k]), (layer, inside - set(LAYERS[:k]))


def test_nothing_outside_reaches_into_the_package_or_lft_privately():
    """No module outside robustctl.uncertain imports its private modules, and no module imports
    a private name of robustctl.lft or of the package from another package."""
    imports = _imports(_modules())
    for mod, found in imports.items():
        for target, names in found:
            if not mod.startswith("robustctl.uncertain"):
                assert not target.startswith("robustctl.uncertain._"), (mod, target)
            private = [n for n in names if n.startswith("_")]
            if target == "robustctl.lft" and mod != "robustctl.lft":
                assert not private, (mod, target, private)
            if target.startswith("robustctl.uncertain") and not mod.startswith(
                "robustctl.uncertain"
            ):
                assert not private, (mod, target, private)


def test_the_top_level_names_are_the_package_names():
    for name in ("Block", "BlockStructure", "UComplex", "ULTIDyn", "UReal", "UncertainSystem"):
        assert getattr(robustctl, name) is getattr(uncertain, name)
    for name in ("append", "hstack", "vstack"):
        assert getattr(robustctl, name) is getattr(uncertain, name)
    assert all(hasattr(uncertain, name) for name in uncertain.__all__)


def test_stacking_functions_work_on_plain_systems():
    lag = control.tf([1.0], [1.0, 1.0])
    both = robustctl.vstack(lag, 2.0)
    assert isinstance(both, control.StateSpace) and both.D.tolist() == [[0.0], [2.0]]
    side = robustctl.hstack(lag, lag)  # the same system twice: one copy, read by both inputs
    assert isinstance(side, control.StateSpace) and side.nstates == 1
    np.testing.assert_allclose(control.dcgain(side), [[1.0, 1.0]])
    diag = robustctl.append(lag, control.ss(lag))  # diag(G, G) needs both copies
    assert diag.nstates == 2

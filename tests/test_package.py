"""Package plumbing: lazy public API, error hierarchy, backend guards, BLAS thread control."""

from __future__ import annotations

import subprocess
import sys

import pytest

import robustctl
from robustctl import _backends, errors
from robustctl._threads import single_blas_thread


def test_version_and_cli_version():
    assert robustctl.__version__.count(".") == 2
    out = subprocess.run(
        [sys.executable, "-m", "robustctl.cli", "--version"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == f"robustctl {robustctl.__version__}"


def test_unknown_attribute():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        robustctl.nope  # noqa: B018


def test_error_hierarchy():
    for cls in (errors.DimensionError, errors.UncertaintyError, errors.RobotModelError):
        assert issubclass(cls, errors.RobustCtlError) and issubclass(cls, ValueError)
    assert issubclass(errors.BackendMissing, ImportError)
    e = errors.InfeasibleError("no", status="infeasible", best=2.5)
    assert (e.status, e.best) == ("infeasible", 2.5)
    assert errors.AssumptionError("x", assumption="A3").assumption == "A3"


def test_backend_guard_names_the_remedy():
    assert _backends.available("numpy")
    assert not _backends.available("a_backend_that_does_not_exist")
    with pytest.raises(errors.BackendMissing, match="pip install a_backend_that_does_not_exist"):
        _backends.require("a_backend_that_does_not_exist", "testing")
    with pytest.raises(errors.InvalidOptionError, match="not a cvxpy solver name"):
        _backends.cvxpy_solver("NO_SUCH_SOLVER")  # a typo, not a missing install


def test_single_blas_thread_limits_and_restores():
    from threadpoolctl import threadpool_info

    before = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    with single_blas_thread(), single_blas_thread():
        inside = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
        assert all(n == 1 for n in inside)
    after = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    assert after == before


def test_pyproject_lists_every_package_folder():
    """The wheel's package list (explicit, since plants/ installs as robustctl_plants) names
    every folder of robustctl/ and plants/ that holds an ``__init__.py``, and nothing else."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    config = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert config["package-dir"] == {"robustctl_plants": "plants"}
    found = set()
    for top, name in (("robustctl", "robustctl"), ("plants", "robustctl_plants")):
        for init in (root / top).rglob("__init__.py"):
            rel = init.parent.relative_to(root / top).parts
            found.add(".".join((name, *rel)))
    assert sorted(config["packages"]) == sorted(found)

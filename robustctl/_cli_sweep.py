"""``robustctl sweep NAME``: run a registered :class:`~robustctl.sweep.SweepDefinition`.

NAME is an entry point of the group ``robustctl.sweeps`` or a ``package.module:ATTRIBUTE``
target. The table goes to ``DIR/table.csv``; ``DIR/tasks`` is the resumable store, so a rerun
after an interrupt computes only what is missing.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

__all__ = ["SWEEP_GROUP", "add_parser", "available_sweeps", "run"]

SWEEP_GROUP = "robustctl.sweeps"
EXECUTORS = ("serial", "processes", "dask")


def available_sweeps() -> dict[str, metadata.EntryPoint]:
    """Sweep name -> entry point (group ``robustctl.sweeps``)."""
    return {ep.name: ep for ep in metadata.entry_points(group=SWEEP_GROUP)}


def add_parser(commands) -> None:
    """Add the ``sweep`` sub-command to the ``robustctl`` parser."""
    p = commands.add_parser(
        "sweep",
        help="run a parameter sweep on a serial, process-pool or Dask executor",
        description="Run a registered sweep; write DIR/table.csv and keep finished tasks in "
        "DIR/tasks so that an interrupted sweep resumes.",
    )
    p.set_defaults(subparser=p)
    p.add_argument("name", metavar="NAME",
                   help="sweep name (entry point of robustctl.sweeps) or package.module:ATTR")
    p.add_argument("--executor", choices=EXECUTORS, default="serial")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (default: a LocalCluster on this machine)")
    p.add_argument("--workers", type=int, default=2, metavar="N",
                   help="processes / local Dask workers (default 2)")
    p.add_argument("--chunksize", type=int, default=None, metavar="K",
                   help="tasks per submitted call (default: the sweep's own)")
    p.add_argument("--out", type=Path, metavar="DIR", help="output folder (default: "
                   "reports/out/sweeps/NAME)")
    p.add_argument("--quick", action="store_true", help="coarse grid and quick designs")


def _load(name: str, parser: argparse.ArgumentParser):
    from .errors import InvalidOptionError
    from .sweep import SweepDefinition

    known = available_sweeps()
    if name in known:
        definition = known[name].load()
    elif name.count(":") == 1 and all(name.split(":")):
        module, attr = name.split(":")
        definition = getattr(importlib.import_module(module), attr)
    else:
        listing = ", ".join(sorted(known)) or "none installed"
        parser.error(f"unknown sweep {name!r} (available: {listing}; or give "
                     "package.module:ATTRIBUTE)")
    if not isinstance(definition, SweepDefinition):
        raise InvalidOptionError(f"sweep {name!r} is a {type(definition).__name__}, expected a "
                                 "robustctl.sweep.SweepDefinition")
    return definition


@contextmanager
def _executor(args: argparse.Namespace) -> Iterator[object]:
    if args.executor == "serial":
        yield None
    elif args.executor == "processes":
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            yield pool
    else:
        from ._backends import require

        distributed = require("distributed", "robustctl sweep --executor dask")
        if args.scheduler:
            with distributed.Client(args.scheduler) as client:
                yield client
        else:
            with (
                distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1,
                                         dashboard_address=None) as cluster,
                distributed.Client(cluster) as client,
            ):
                yield client


def run(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; 0 when every task succeeded, 1 otherwise."""
    from .sweep import sweep

    if args.workers < 1:
        args.subparser.error(f"--workers must be >= 1, got {args.workers}")
    if args.scheduler and args.executor != "dask":
        args.subparser.error("--scheduler needs --executor dask")
    definition = _load(args.name, args.subparser)
    out = args.out if args.out is not None else Path("reports/out/sweeps") / definition.name
    fn, inputs = definition.prepare(args.quick)
    chunksize = args.chunksize if args.chunksize is not None else definition.chunksize
    with _executor(args) as executor:
        res = sweep(fn, inputs, executor=executor, chunksize=chunksize,
                    store=out / ("tasks-quick" if args.quick else "tasks"), verbose=True,
                    label=definition.name)
    table = res.to_csv(out / ("table-quick.csv" if args.quick else "table.csv"))
    failed = len(res.failed)
    print(f"{definition.name}: {len(res.table)} tasks ({res.computed} computed, {res.loaded} "
          f"resumed, {failed} failed) in {res.wall:.1f} s on {args.executor}; table: {table}")
    for row in res.failed:
        print(f"  task {row['index']}: {row['error']}", file=sys.stderr)
    return 0 if failed == 0 else 1

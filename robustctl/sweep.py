"""Map a function over a parameter grid or a sample set, on any ``concurrent.futures`` executor.

:func:`sweep` runs ``fn(**inputs)`` once per task and returns a :class:`SweepResult` whose
``table`` is a structured numpy array with the inputs beside the outputs (pandas is not needed;
:meth:`SweepResult.to_pandas` converts when it is installed). The executor is the caller's:

- ``None`` (default): serial, in this process;
- a :class:`concurrent.futures.ProcessPoolExecutor` (``fn`` must be picklable: a module-level
  function);
- a ``dask.distributed.Client`` (its :meth:`get_executor`), for a cluster.

Tasks are sent in chunks of ``chunksize``. With ``seed`` given, task ``i`` gets the generator
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))`` as ``rng=``: the same stream
whatever the executor and the chunking. A task that raises an ``Exception`` is recorded (``ok``
false, ``error`` its type and message) and the sweep goes on. With ``store=DIR`` every finished
task is written to ``DIR/task-<i>.json`` (a temporary file renamed into place, so a file is
either whole or absent); a rerun with the same inputs and seed loads them and computes only the
rest, so an interrupted sweep resumes. Failed tasks are not stored: a rerun retries them.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import logging
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._summary import Summarized, Summary, num
from .errors import DimensionError, InvalidOptionError
from .progress import Progress

__all__ = ["SweepDefinition", "SweepResult", "parameter_grid", "sweep", "task_rng"]

_log = logging.getLogger("robustctl.sweep")

_RESERVED = ("index", "ok", "error", "seconds")
Scalar = bool | int | float | str


def parameter_grid(**axes: Iterable[Scalar]) -> list[dict[str, Scalar]]:
    """The Cartesian product of named axes, as a list of input dicts (last axis fastest).

    Examples
    --------
    >>> parameter_grid(theta2=[0.0, 1.0], payload=[0, 2])  # doctest: +NORMALIZE_WHITESPACE
    [{'theta2': 0.0, 'payload': 0}, {'theta2': 0.0, 'payload': 2},
     {'theta2': 1.0, 'payload': 0}, {'theta2': 1.0, 'payload': 2}]
    """
    if not axes:
        raise DimensionError(
            "parameter_grid needs at least one named axis, e.g. parameter_grid(theta2=[0.0, 1.0])"
        )
    values = {}
    for name, axis in axes.items():
        items = [_scalar(f"grid axis {name!r}", v) for v in axis]
        if not items:
            raise DimensionError(f"grid axis {name!r} is empty; give it at least one value")
        values[name] = items
    names = list(values)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values.values())]


def task_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of task ``index`` of a sweep seeded with ``seed`` (independent streams).

    Examples
    --------
    >>> float(task_rng(7, 3).random()) == float(task_rng(7, 3).random())
    True
    """
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(int(index),)))


@dataclass(frozen=True, repr=False)
class SweepResult(Summarized):
    """The table of a sweep and how it was obtained.

    Attributes
    ----------
    table : numpy structured array
        One row per task in input order: ``index``, the input columns, the output columns,
        ``ok`` (bool), ``error`` (``""`` or ``"Type: message"``) and ``seconds`` (wall time of
        the call in its worker; 0 for a task loaded from the store). A failed task's outputs are
        NaN (float), 0 (int), False (bool) or ``""`` (str).
    inputs, outputs : tuple of str
        Column names of each kind.
    computed, loaded : int
        Tasks run in this call and tasks read from ``store``.
    wall : float
        Wall time of the call [s].
    """

    table: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    computed: int
    loaded: int
    wall: float

    def _summary(self) -> Summary:
        failed = self.failed
        rows = [("inputs", ", ".join(self.inputs) or "none"),
                ("outputs", ", ".join(self.outputs) or "none"),
                ("tasks", f"{self.computed} computed, {self.loaded} loaded, {failed.size} failed")]
        if failed.size:
            rows.append(("first failure", f"task {int(failed['index'][0])}: "
                                          f"{str(failed['error'][0])[:100]}"))
        return Summary("sweep", f"{self.table.size} tasks, {failed.size} failed, "
                                f"{num(self.wall, 3)} s", tuple(rows), ("table",))

    @property
    def failed(self) -> np.ndarray:
        """The rows of the tasks that raised."""
        return self.table[~self.table["ok"]]

    def column(self, name: str) -> np.ndarray:
        """One column as a plain array (``KeyError`` names the columns there are)."""
        if name not in self.table.dtype.names:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.table.dtype.names)}")
        return np.asarray(self.table[name])

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write the table as CSV (header row, floats by ``repr``: read back exactly)."""
        import csv

        out = Path(path)
        tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        with tmp.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.table.dtype.names)
            writer.writerows(row.tolist() for row in self.table)
        os.replace(tmp, out)
        return out

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (needs pandas: ``pip install pandas``)."""
        from . import _backends

        pd = _backends.require("pandas", "SweepResult.to_pandas")
        return pd.DataFrame({name: self.table[name] for name in self.table.dtype.names})


@dataclass(frozen=True)
class SweepDefinition:
    """A named sweep the command line can run (``robustctl sweep NAME``).

    Plant packages register these under the entry-point group ``robustctl.sweeps``.

    Attributes
    ----------
    name : str
        The command-line name.
    title : str
        One line saying what is swept.
    prepare : callable
        ``prepare(quick) -> (fn, inputs)``: the picklable task function and its input rows
        (``quick=True``: a coarse grid and quick designs).
    chunksize : int
        Tasks per submitted call (default 1: each task is costly).
    """

    name: str
    title: str
    prepare: Callable[[bool], tuple[Callable[..., Mapping[str, Scalar]], list[dict]]]
    chunksize: int = 1


def _scalar(label: str, value: Any) -> Scalar:
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool | int | float | str):
        return value
    raise DimensionError(
        f"{label} must be a scalar (bool, int, float or str), got {type(value).__name__} "
        f"{value!r}; a sweep table holds one scalar per cell"
    )


def _check_inputs(inputs: Sequence[Mapping[str, Any]]) -> list[dict[str, Scalar]]:
    if isinstance(inputs, Mapping) or not isinstance(inputs, Sequence):
        raise DimensionError(
            f"inputs must be a sequence of dicts (e.g. parameter_grid(theta2=[...])), got "
            f"{type(inputs).__name__}"
        )
    if len(inputs) == 0:
        raise DimensionError("inputs is empty: there is nothing to sweep")
    rows, names = [], None
    for i, row in enumerate(inputs):
        if not isinstance(row, Mapping):
            raise DimensionError(f"inputs[{i}] must be a dict, got {type(row).__name__}")
        keys = tuple(row)
        if names is None:
            names = keys
            clash = [k for k in keys if k in _RESERVED]
            if clash:
                raise InvalidOptionError(
                    f"inputs[0] uses the reserved column names {clash}; rename them "
                    f"(reserved: {', '.join(_RESERVED)})"
                )
        if set(keys) != set(names):
            raise DimensionError(f"inputs[{i}] has keys {keys}, inputs[0] has {names}: every "
                                 "task needs the same input names")
        rows.append({k: _scalar(f"inputs[{i}][{k!r}]", row[k]) for k in names})
    return rows


def _call(fn: Callable, params: dict[str, Scalar], index: int, seed: int | None) -> dict:
    t0 = time.perf_counter()
    try:
        extra = {} if seed is None else {"rng": task_rng(seed, index)}
        out = fn(**params, **extra)
        if not isinstance(out, Mapping):
            raise TypeError(f"the swept function must return a dict of scalars, got "
                            f"{type(out).__name__}")
        values = {str(k): _scalar(f"output {k!r}", v) for k, v in out.items()}
        return {"index": index, "ok": True, "out": values, "error": "",
                "seconds": time.perf_counter() - t0}
    except Exception as exc:  # recorded in the table instead of ending the sweep
        return {"index": index, "ok": False, "out": {}, "error": f"{type(exc).__name__}: {exc}",
                "seconds": time.perf_counter() - t0}


def _run_chunk(fn: Callable, chunk: list[tuple[int, dict]], seed: int | None) -> list[dict]:
    return [_call(fn, params, index, seed) for index, params in chunk]


def _executor(executor: Any) -> Executor | None:
    if executor is None:
        return None
    if hasattr(executor, "get_executor"):  # a dask.distributed Client
        return executor.get_executor()
    if isinstance(executor, Executor):
        return executor
    raise InvalidOptionError(
        f"executor must be None (serial), a concurrent.futures.Executor (e.g. "
        f"ProcessPoolExecutor()) or a dask.distributed Client, got {type(executor).__name__}"
    )


def _batches(pool: Executor | None, fn: Callable, chunks: list, seed: int | None):
    """Yield each chunk's records as it finishes (serial: one chunk after the other)."""
    if pool is None:
        for chunk in chunks:
            yield _run_chunk(fn, chunk, seed)
        return
    futures = {pool.submit(_run_chunk, fn, chunk, seed): chunk for chunk in chunks}
    try:
        for future in as_completed(futures):
            try:
                yield future.result()
            except Exception as exc:  # the worker or the transport failed, not fn
                yield [{"index": i, "ok": False, "out": {}, "seconds": 0.0,
                        "error": f"{type(exc).__name__}: {exc}"} for i, _ in futures[future]]
    finally:  # interrupted: drop what has not started
        for future in futures:
            future.cancel()


def _fingerprint(fn: Callable, rows: list[dict], seed: int | None) -> str:
    target = getattr(fn, "func", fn)  # a functools.partial: the function it wraps
    kind = target if hasattr(target, "__qualname__") else type(target)
    name = f"{kind.__module__}.{kind.__qualname__}"
    text = json.dumps({"fn": name, "inputs": rows, "seed": seed}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _atomic_write(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data))
    os.replace(tmp, path)


def _open_store(store: Path, fingerprint: str, n: int) -> dict[int, dict]:
    store.mkdir(parents=True, exist_ok=True)
    manifest = store / "manifest.json"
    if manifest.exists():
        found = json.loads(manifest.read_text()).get("fingerprint")
        if found != fingerprint:
            raise InvalidOptionError(
                f"store={str(store)!r} holds a sweep of another function, inputs or seed "
                f"(fingerprint {str(found)[:12]}…, this sweep {fingerprint[:12]}…); pass an empty "
                "or new folder, or delete it to start over"
            )
    else:
        _atomic_write(manifest, {"fingerprint": fingerprint, "tasks": n})
    done = {}
    for path in store.glob("task-*.json"):
        record = json.loads(path.read_text())
        done[int(record["index"])] = record
    return done


def _dtype(name: str, values: list[Scalar]) -> tuple[str, Any]:
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, str) for v in present):
        return name, f"U{max(1, *(len(v) for v in present))}"
    if present and all(isinstance(v, bool) for v in present):
        return name, np.bool_
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return name, np.int64
    if any(isinstance(v, str) for v in present):
        raise DimensionError(f"column {name!r} mixes strings and numbers; return one type")
    return name, np.float64


def _missing(dtype: np.dtype) -> Scalar:
    kind = dtype.kind
    return {"U": "", "b": False, "i": 0}.get(kind, math.nan)


def _table(rows: list[dict], records: dict[int, dict]) -> tuple[np.ndarray, tuple[str, ...]]:
    inputs = tuple(rows[0])
    outputs: list[str] = []
    for i in range(len(rows)):
        for k in records[i]["out"]:
            if k not in outputs:
                if k in inputs or k in _RESERVED:
                    raise InvalidOptionError(
                        f"output {k!r} has the name of an input or reserved column; rename it")
                outputs.append(k)
    fields = [("index", np.int64)]
    fields += [_dtype(k, [r[k] for r in rows]) for k in inputs]
    fields += [_dtype(k, [records[i]["out"].get(k) for i in range(len(rows))]) for k in outputs]
    errors = [records[i]["error"] for i in range(len(rows))]
    fields += [("ok", np.bool_), ("error", f"U{max(1, *map(len, errors))}"),
               ("seconds", np.float64)]
    table = np.zeros(len(rows), dtype=fields)
    table["index"] = np.arange(len(rows))
    for k in inputs:
        table[k] = [r[k] for r in rows]
    for k in outputs:
        fill = _missing(table.dtype[k])
        table[k] = [records[i]["out"].get(k, fill) for i in range(len(rows))]
    table["ok"] = [records[i]["ok"] for i in range(len(rows))]
    table["error"] = errors
    table["seconds"] = [records[i]["seconds"] for i in range(len(rows))]
    return table, tuple(outputs)


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InvalidOptionError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def sweep(
    fn: Callable[..., Mapping[str, Scalar]],
    inputs: Sequence[Mapping[str, Scalar]],
    *,
    executor: Any = None,
    chunksize: int = 1,
    seed: int | None = None,
    store: str | os.PathLike | None = None,
    verbose: bool = False,
    label: str = "sweep",
) -> SweepResult:
    """Run ``fn(**row)`` (and ``rng=`` when ``seed`` is given) for every ``row`` of ``inputs``.

    Parameters
    ----------
    fn : callable
        Returns a dict of scalar outputs (bool, int, float or str). For a process pool or a
        Dask cluster it must be picklable (a module-level function or a ``functools.partial``
        of one).
    inputs : sequence of dict
        One dict of scalar inputs per task, all with the same keys (:func:`parameter_grid`
        builds one).
    executor : None, concurrent.futures.Executor or dask.distributed.Client
        Where the chunks run; ``None`` is serial. The executor is not shut down here.
    chunksize : int
        Tasks per submitted call: larger chunks cut the per-task overhead of a pool.
    seed : int, optional
        Root seed; task ``i`` receives ``rng=task_rng(seed, i)``.
    store : path, optional
        Folder for resumable results (see the module docstring).
    verbose : bool
        Progress on stderr: a bar on a terminal, else a status line every tenth of the tasks
        (:class:`robustctl.progress.Progress`, logger ``robustctl.sweep``).
    label : str
        Name shown in the progress.

    Returns
    -------
    SweepResult

    Raises
    ------
    DimensionError
        ``inputs`` empty, rows with different keys, non-scalar values.
    InvalidOptionError
        Bad ``executor``, ``chunksize`` or ``seed``; ``store`` holding another sweep.

    Examples
    --------
    >>> res = sweep(lambda x, y: {"s": x + y}, parameter_grid(x=[1, 2], y=[10]),
    ...             verbose=False)
    >>> res.table["s"].tolist(), res.inputs, res.outputs
    ([11, 12], ('x', 'y'), ('s',))
    """
    t0 = time.perf_counter()
    if not callable(fn):
        raise InvalidOptionError(f"fn must be callable, got {type(fn).__name__}")
    rows = _check_inputs(inputs)
    chunksize = _positive_int("chunksize", chunksize)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int | np.integer)
                             or seed < 0):
        raise InvalidOptionError(f"seed must be a non-negative integer or None, got {seed!r}")
    seed = None if seed is None else int(seed)
    pool = _executor(executor)
    folder = None if store is None else Path(store)
    records = {} if folder is None else _open_store(folder, _fingerprint(fn, rows, seed),
                                                    len(rows))
    loaded = len(records)
    for record in records.values():
        record["seconds"] = 0.0
    todo = [(i, rows[i]) for i in range(len(rows)) if i not in records]
    chunks = [todo[k:k + chunksize] for k in range(0, len(todo), chunksize)]
    failed = 0
    with Progress(_log, len(rows), verbose=verbose, label=label, unit="tasks") as progress:
        progress.step(n=loaded, postfix="0 failed")
        for batch in _batches(pool, fn, chunks, seed):
            for record in batch:
                records[record["index"]] = record
                if folder is not None and record["ok"]:
                    _atomic_write(folder / f"task-{record['index']:06d}.json", record)
            failed += sum(not r["ok"] for r in batch)
            progress.step(n=len(batch), postfix=f"{failed} failed")
    table, outputs = _table(rows, records)
    return SweepResult(table, tuple(rows[0]), outputs, len(todo), loaded,
                       time.perf_counter() - t0)

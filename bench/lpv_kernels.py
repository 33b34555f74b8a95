"""The ``lpv`` report section under several OpenBLAS kernels: are its numbers kernel-independent?

Run: python bench/lpv_kernels.py [--jobs 2] [--kernels Haswell,Sandybridge,Nehalem,Prescott]

Runs only :func:`robustctl_plants.bosch_scara.sections.lpv.run` (quick mode) once per kernel, each
in a
subprocess with ``OPENBLAS_CORETYPE`` set and one BLAS thread (the kernel actually loaded is read
back with threadpoolctl, as in tests/portability.py), and prints one row per number of the
section: its value under each kernel and the largest relative spread. Numbers that differ by more
than 1e-6 relative (or strings that differ) are marked.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_CHILD = (
    "import json, sys, time; from threadpoolctl import threadpool_info; "
    "import numpy; numpy.linalg.svd(numpy.eye(8)); "
    "from robustctl_plants.bosch_scara.sections import lpv; t0 = time.perf_counter(); "
    "res = lpv.run(quick=True, verbose=False); "
    "arch = sorted({i.get('architecture') or '?' for i in threadpool_info() "
    "if i.get('internal_api') == 'openblas'}); "
    "print(json.dumps({'kernel': '+'.join(arch), 'seconds': time.perf_counter() - t0, "
    "'numbers': res.numbers}, default=str))"
)


def _run(kernel: str) -> dict:
    env = dict(os.environ, OPENBLAS_CORETYPE=kernel, OPENBLAS_NUM_THREADS="1",
               OMP_NUM_THREADS="1", MPLBACKEND="Agg", PYTHONHASHSEED="0",
               PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-c", _CHILD], cwd=ROOT, env=env, capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        return {"kernel": f"{kernel}: failed", "seconds": math.nan,
                "numbers": {"error": proc.stderr.strip().splitlines()[-1:]}}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _flat(prefix: str, value, out: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(value, list):
        for k, v in enumerate(value):
            _flat(f"{prefix}[{k}]", v, out)
    else:
        out[prefix] = value


def _spread(vals) -> float | str:
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        fl = [float(v) for v in vals]
        if all(math.isnan(v) for v in fl):
            return 0.0
        if any(math.isnan(v) for v in fl):
            return math.inf
        scale = max(abs(v) for v in fl) or 1.0
        return (max(fl) - min(fl)) / scale
    return 0.0 if len({str(v) for v in vals}) == 1 else "differs"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--kernels", default="Haswell,Sandybridge,Nehalem,Prescott")
    ap.add_argument("--json", type=Path, default=None, help="write all runs to this file")
    args = ap.parse_args()
    kernels = args.kernels.split(",")
    start = time.perf_counter()
    with ThreadPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(_run, kernels))
    if args.json is not None:
        args.json.write_text(json.dumps(runs, indent=1, default=str))
    flats = []
    for r in runs:
        f: dict = {}
        _flat("", r["numbers"], f)
        flats.append(f)
    print("kernel (loaded):", " | ".join(f"{k} ({r['kernel']}, {r['seconds']:.0f} s)"
                                         for k, r in zip(kernels, runs, strict=True)))
    keys = sorted(set().union(*flats))
    n_diff = 0
    for key in keys:
        vals = [f.get(key, "<missing>") for f in flats]
        sp = _spread(vals)
        bad = sp == "differs" or (isinstance(sp, float) and sp > 1e-6)
        n_diff += bad
        cells = " | ".join(f"{v:.6g}" if isinstance(v, float) else str(v)[:60] for v in vals)
        print(f"{'!!' if bad else '  '} {key}: {cells}"
              + (f"  (spread {sp:.2e})" if isinstance(sp, float) and sp > 0 else ""))
    print(f"{n_diff} of {len(keys)} numbers differ by more than 1e-6 relative across "
          f"{len(kernels)} kernels; wall {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()

"""``make portability``: the test suite and the quick-report regression under several BLAS set-ups.

The same code must give the same verdicts on every machine. Floating-point results of LAPACK and
SLICOT depend on the BLAS kernel (OpenBLAS picks one per CPU: generic, Sandy Bridge, Haswell, …),
on the number of BLAS threads (the order of reductions) and, through set and dict iteration of
strings, on ``PYTHONHASHSEED``. This script finds which OpenBLAS kernels this CPU can run
(``OPENBLAS_CORETYPE``, checked with threadpoolctl: a name the CPU cannot execute dies with an
illegal instruction, and several names map to one kernel), then runs ``pytest`` under each
configuration of the matrix below, keeping each run's quick report. It prints one table row per
configuration, and the spread of every regression quantity across the runs (how much it moves:
its conditioning), which ``tests/regression/make_reference.py --spread`` turns into the
reference's tolerances.

    python tests/portability.py [--jobs 2] [--out reports/out/portability] [--report-only]

Exit status 0 only if every configuration passed.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "regression"))

from regression_compare import _floats, reference_view, spread_of, tolerance_of  # noqa: E402

# OPENBLAS_CORETYPE names to try, generic first (Prescott selects OpenBLAS's generic x86-64
# kernel, reported as "Katmai"); ARM names are tried too so the script works on aarch64.
CANDIDATE_KERNELS = ("Prescott", "Nehalem", "Sandybridge", "Haswell", "SkylakeX", "Zen",
                     "ARMV8", "NEOVERSEN1")
SECOND_HASHSEED = "4242"

_PROBE = (
    "import numpy, scipy.linalg, slycot, json; from threadpoolctl import threadpool_info; "
    "numpy.linalg.svd(numpy.random.default_rng(0).random((64, 64))); "
    "print(json.dumps(sorted({i.get('architecture') or '?' for i in threadpool_info() "
    "if i.get('internal_api') == 'openblas'})))"
)


@dataclass(frozen=True)
class Config:
    name: str
    coretype: str | None  # None: OpenBLAS's own choice for this CPU
    kernel: str  # what threadpoolctl reports
    threads: int
    hashseed: str

    def env(self, out: Path) -> dict[str, str]:
        env = dict(os.environ)
        env.pop("OPENBLAS_CORETYPE", None)
        if self.coretype:
            env["OPENBLAS_CORETYPE"] = self.coretype
        # the μ sweeps' chunk threads follow the BLAS thread count: 1 and 2 are both checked
        env.update(OPENBLAS_NUM_THREADS=str(self.threads), OMP_NUM_THREADS=str(self.threads),
                   ROBUSTCTL_THREADS=str(self.threads),
                   PYTHONHASHSEED=self.hashseed, MPLBACKEND="Agg",
                   ROBUSTCTL_QUICK_REPORT_DIR=str(out / self.name))
        return env


def probe(coretype: str | None) -> str | None:
    """The kernel threadpoolctl reports under ``coretype``, or None if the CPU cannot run it."""
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    if coretype:
        env["OPENBLAS_CORETYPE"] = coretype
    proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                          text=True, timeout=120, check=False)
    if proc.returncode != 0:
        return None
    return "+".join(json.loads(proc.stdout.strip().splitlines()[-1]))


def matrix() -> list[Config]:
    """Every distinct runnable kernel with 1 thread; 2 threads and a second hash seed on top."""
    default = probe(None)
    if default is None:
        raise SystemExit("error: numpy/scipy/slycot do not import in this environment")
    kernels: dict[str, str | None] = {default: None}
    for name in CANDIDATE_KERNELS:
        kernel = probe(name)
        if kernel is not None and kernel not in kernels:
            kernels[kernel] = name
    out = [Config(f"{coretype or 'default'}-1t-h0", coretype, kernel, 1, "0")
           for kernel, coretype in kernels.items()]
    out.append(Config("default-2t-h0", None, default, 2, "0"))
    out.append(Config(f"default-1t-h{SECOND_HASHSEED}", None, default, 1, SECOND_HASHSEED))
    generic = next((c for c in out if c.coretype == "Prescott"), None)
    if generic is not None:
        out.append(Config(f"Prescott-2t-h{SECOND_HASHSEED}", "Prescott", generic.kernel, 2,
                          SECOND_HASHSEED))
    return out


# pytest -q ends with "764 passed in 315.2s (0:05:15)"; without -q the line is framed by "="
_SUMMARY = re.compile(r"^=*\s*(\d+ (?:passed|failed|error)[^=]*?) in ([\d.]+)s")


def run(config: Config, out: Path, report_only: bool) -> dict:
    (out / config.name).mkdir(parents=True, exist_ok=True)
    log = out / config.name / ("report.log" if report_only else "pytest.log")
    if report_only:
        cmd = [sys.executable, "-m", "robustctl.cli", "report", "bosch-scara", "--quick",
               "--force", "--out", str(out / config.name / "bosch-scara")]
    else:
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
    start = time.perf_counter()
    with log.open("w", encoding="utf-8") as fh:
        code = subprocess.run(cmd, cwd=ROOT, env=config.env(out), stdout=fh,
                              stderr=subprocess.STDOUT, check=False).returncode
    wall = time.perf_counter() - start
    text = log.read_text(encoding="utf-8", errors="replace")
    summary = next((m.group(1) for line in reversed(text.splitlines())
                    if (m := _SUMMARY.match(line))), "report written" if code == 0 else "")
    regression = "not run"
    if not report_only:
        if "test_quick_report_numbers_match_the_reference FAILED" in text or re.search(
                r"FAILED tests/regression/test_regression.py::test_quick_report_numbers", text):
            regression = "FAILED"
        elif (out / config.name / "bosch-scara" / "results.json").exists() and code == 0:
            regression = "passed"
        else:
            regression = "see log"
    return {"config": config.name, "kernel": config.kernel, "threads": config.threads,
            "hashseed": config.hashseed, "exit": code, "summary": summary or f"exit {code}",
            "regression": regression, "wall_s": round(wall, 1), "log": str(log)}


def views_of(out: Path, names: list[str]) -> dict[str, dict]:
    views = {}
    for name in names:
        path = out / name / "bosch-scara" / "results.json"
        if path.exists():
            views[name] = reference_view(json.loads(path.read_text(encoding="utf-8")))
    return views


def _write(path: Path, data) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    tmp.replace(path)


def _report_spread(views: list[dict], spread: dict[str, float]) -> None:
    first = dict(_floats(views[0])) if views else {}
    moved = sorted(((v / max(tolerance_of(p, first[p], None), 1e-300), p, v)
                    for p, v in spread.items() if v > 0 and p in first), reverse=True)
    print(f"\n{len(spread)} regression floats over {len(views)} reports; {len(moved)} moved. "
          "Largest spreads against their tolerance floor:")
    for ratio, path, v in moved[:20]:
        print(f"  {path}: spread {v:.3g} = {ratio:.3g} x floor")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2, help="configurations run at once")
    parser.add_argument("--out", type=Path, default=ROOT / "reports" / "out" / "portability")
    parser.add_argument("--report-only", action="store_true",
                        help="build only the quick report per configuration (no pytest)")
    parser.add_argument("--summarize", action="store_true",
                        help="run nothing: the table and spreads of an earlier run in --out")
    args = parser.parse_args(argv)
    configs = matrix()
    print(f"{len(configs)} configurations: " + ", ".join(f"{c.name} [{c.kernel}]"
                                                         for c in configs), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.summarize:
        rows = json.loads((args.out / "table.json").read_text(encoding="utf-8"))
        for r in rows:  # re-read the summary line (older runs parsed it less well)
            text = Path(r["log"]).read_text(encoding="utf-8", errors="replace")
            found = [m.group(1) for line in text.splitlines() if (m := _SUMMARY.match(line))]
            r["summary"] = found[-1] if found else r["summary"]
    else:
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            rows = list(pool.map(lambda c: run(c, args.out, args.report_only), configs))
    print("\n| configuration | BLAS kernel (threadpoolctl) | threads | PYTHONHASHSEED | result "
          "| regression | wall [s] |\n|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['config']} | {r['kernel']} | {r['threads']} | {r['hashseed']} | "
              f"{r['summary']} | {r['regression']} | {r['wall_s']} |")
    views = views_of(args.out, [c.name for c in configs])
    # the first configuration is OpenBLAS's own choice for this CPU, as CI runs it: the
    # reference is made from it, so spreads are measured against its discrete choices
    spread = spread_of(list(views.values()), ref=views.get(configs[0].name)) if len(views) > 1 \
        else {}
    _write(args.out / "spread.json", spread)
    _write(args.out / "table.json", rows)
    _report_spread(list(views.values()), spread)
    print(f"\nspread.json and table.json in {args.out}; logs per configuration beside them")
    return 0 if all(r["exit"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

"""Line coverage of the two test tiers, and the share of the full suite's lines the fast one covers.

Run by ``make coverage``: the fast tier (``-m "not slow"``) and the exhaustive tier
(``-m slow``) each run once under coverage.py (configured in ``pyproject.toml``: the
CLI subprocesses, the pytest-xdist workers and the sweep's Dask workers are measured
too); the full suite's lines are the union of the two. The fast tier must cover at
least ``REQUIRED`` of them; the script exits 1 when it does not.

Usage: ``python tests/coverage_tiers.py [pytest options]`` (from the repository root).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import coverage

ROOT = Path(__file__).resolve().parent.parent
REQUIRED = 0.90
TIERS = {"fast": "not slow", "exhaustive": "slow"}


def run_tier(name: str, marker: str, extra: list[str]) -> tuple[Path, float]:
    """Run one tier under coverage; returns its combined data file and its wall time (s)."""
    folder = ROOT / ".coverage-tiers" / name
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    data = folder / ".coverage"
    env = dict(os.environ, COVERAGE_FILE=str(data), MPLBACKEND="Agg",
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    start = time.perf_counter()
    code = subprocess.call([sys.executable, "-m", "coverage", "run", "-m", "pytest", "-q",
                            "-m", marker, "-p", "no:cacheprovider", *extra], cwd=ROOT, env=env)
    wall = time.perf_counter() - start
    if code not in (0, 5):
        sys.exit(f"the {name} tier failed (pytest exit {code}); its coverage is not measured")
    cov = coverage.Coverage(data_file=str(data))
    cov.combine([str(folder)], keep=False)
    cov.save()
    return data, wall


def lines(data_file: Path) -> dict[str, set[int]]:
    """The executed statements of each measured file of one data file.

    Executed lines are intersected with coverage.py's statements (the raw line numbers
    also hold lines that are not statements, such as a decorated definition's).
    """
    data = coverage.CoverageData(basename=str(data_file))
    data.read()
    analysis = coverage.Coverage()
    return {f: set(data.lines(f) or ()) & set(analysis.analysis2(f)[1])
            for f in data.measured_files()}


def statements() -> int:
    """The executable statements of every module of the package (coverage.py's analysis)."""
    cov = coverage.Coverage()
    return sum(len(cov.analysis2(str(f))[1]) for f in (ROOT / "src").rglob("*.py"))


def main(extra: list[str]) -> int:
    measured = {name: run_tier(name, marker, extra) for name, marker in TIERS.items()}
    covered = {name: lines(data) for name, (data, _wall) in measured.items()}
    files = set().union(*covered.values())
    union = {f: set().union(*(c.get(f, set()) for c in covered.values())) for f in files}
    total = statements()
    n_full = sum(len(v) for v in union.values())
    print(f"\n{'tier':<12} {'lines covered':>14} {'of statements':>14} {'wall (s)':>9}")
    for name, (_data, wall) in measured.items():
        n = sum(len(v) for v in covered[name].values())
        print(f"{name:<12} {n:>14d} {n / total:>14.1%} {wall:>9.0f}")
    print(f"{'full suite':<12} {n_full:>14d} {n_full / total:>14.1%}")
    share = sum(len(v) for v in covered["fast"].values()) / n_full
    print(f"\nthe fast tier covers {share:.1%} of the lines the full suite covers "
          f"(required: at least {REQUIRED:.0%})")
    return 0 if share >= REQUIRED else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

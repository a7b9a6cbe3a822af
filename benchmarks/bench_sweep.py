"""Benchmark: a 100-point stiffness sweep on Dask, 1 and 2 workers, cluster start included.

The grid is K_d = 0.1 ... 1.0 K_s in 100 steps at fixed bounds (gamma_e = 0.07, gamma_u = 50:
the paper's mixed H2/H-infinity design, no bisection), designed by ``run_sweep`` on a
LocalCluster of 1 and of 2 worker processes (127.0.0.1). Each run is timed from before the
cluster starts to the last file written. Two settings, each run in its own interpreter so
that no run inherits another's workers:

* **first sweep of a session** (cold): the interpreter has imported the sweep, and nothing
  else has run; the cluster start includes the forkserver's (or, without one, each
  worker's) import of python-control, scipy and cvxpy;
* **a later sweep in the same session** (warm): one 2-point sweep ran first, so the
  forkserver is up and a worker starts in a few hundredths of a second.

Prints each run's time, the time to its first row, the rate of rows after it, the medians
and the scaling from 1 to 2 workers (end to end, and in rows per second after the first
row), the serial time in one process, and whether every run gives the serial rows.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--points N] [--runs R]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _grid(points: int):
    from sea_impedance.sweep import SweepGrid

    return SweepGrid.from_dict({"kd_fraction": [round(float(v), 6) for v in
                                                np.linspace(0.1, 1.0, points)],
                                "gamma_e": 0.07, "gamma_u": 50.0})


def _timed(grid, out: Path, workers: int) -> dict:
    """One sweep: total time, time to the first row, rows/s after it, the rows' figures."""
    from sea_impedance.sweep import run_sweep

    arrived: list[float] = []
    t0 = time.perf_counter()
    result = run_sweep(grid, out, workers=workers, progress=False,
                       on_point=lambda _row: arrived.append(time.perf_counter()))
    total = time.perf_counter() - t0
    span = arrived[-1] - arrived[0] if len(arrived) > 1 else 0.0
    return {"workers": workers, "total": total, "first": arrived[0] - t0,
            "rate": (len(arrived) - 1) / span if span > 0 else float("nan"),
            "ok": sum(r["status"] == "ok" for r in result.rows),
            "rows": [{k: v for k, v in r.items() if k != "seconds"} for r in result.rows]}


def _child(points: int, plan: list[int], warm: bool) -> None:
    """Runs in a fresh interpreter: optionally a 2-point warm-up sweep, then ``plan``."""
    grid = _grid(points)
    with tempfile.TemporaryDirectory() as tmp:
        if warm:
            from sea_impedance.sweep import run_sweep

            run_sweep(_grid(2), Path(tmp) / "warm-up", workers=1, progress=False)
        for i, workers in enumerate(plan):
            print(json.dumps(_timed(grid, Path(tmp) / f"run{i}", workers)), flush=True)


def _spawn(points: int, plan: list[int], warm: bool) -> list[dict]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, __file__, "--points", str(points), "--child",
           ",".join(map(str, plan))] + (["--warm"] if warm else [])
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def _show(label: str, run: dict) -> None:
    print(f"  {label:<24} {run['total']:6.2f} s  ({run['ok']} designed, first row after "
          f"{run['first']:.2f} s, then {run['rate']:.1f} rows/s)", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--runs", type=int, default=3, help="runs of each setting (default 3)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--warm", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child is not None:
        _child(args.points, [int(w) for w in args.child.split(",")], args.warm)
        return

    with tempfile.TemporaryDirectory() as tmp:
        serial = _timed(_grid(args.points), Path(tmp) / "serial", 0)
    print(f"serial in this process: {serial['total']:.2f} s ({serial['ok']}/{args.points} "
          f"designed)", flush=True)
    same = True
    for warm in (False, True):
        print("a later sweep in the same session (after a 2-point sweep):" if warm else
              "the first sweep of a session (a fresh interpreter per run):", flush=True)
        runs: dict[int, list[dict]] = {1: [], 2: []}
        for i in range(args.runs):
            # cold: one interpreter per run; warm: one per pair, 1 and 2 workers alternating
            order = [1, 2] if i % 2 == 0 else [2, 1]
            done = (_spawn(args.points, order, True) if warm else
                    [r for w in order for r in _spawn(args.points, [w], False)])
            for run in done:
                runs[run["workers"]].append(run)
                same &= run["rows"] == serial["rows"]
                _show(f"{run['workers']} worker{'s' if run['workers'] > 1 else ''}, run {i + 1}",
                      run)
        med = {w: {k: statistics.median(r[k] for r in rs) for k in ("total", "first", "rate")}
               for w, rs in runs.items()}
        print(f"  medians: 1 worker {med[1]['total']:.2f} s, 2 workers {med[2]['total']:.2f} s"
              f" (first row after {med[1]['first']:.2f} / {med[2]['first']:.2f} s); scaling "
              f"1 -> 2 workers {med[1]['total'] / med[2]['total']:.2f}x end to end, "
              f"{med[2]['rate'] / med[1]['rate']:.2f}x in rows per second after the first",
              flush=True)
    print(f"every run gives the serial rows: {same}")


if __name__ == "__main__":
    main()

"""Benchmark: a 100-point stiffness sweep, serially and on Dask with 1 and 2 workers, cluster start included.

The grid is K_d = 0.1 ... 1.0 K_s in 100 steps at fixed bounds (gamma_e = 0.07, gamma_u = 50:
the paper's mixed H2/H-infinity design, no bisection), designed by ``run_sweep`` serially
(in the timing process), and on a LocalCluster of 1 and of 2 worker processes (127.0.0.1).
Each run is timed from the call (the cluster not yet started) to the last file written, in
an interpreter with one BLAS thread that has imported the sweep package and nothing else of
the design stack (the interpreter's own start is not counted). Two settings:

* **first sweep of a session** (cold): every run in a fresh interpreter; the cluster start
  includes the forkserver's (or, without one, each worker's) import of python-control,
  scipy and cvxpy, and the serial run the same imports in the timing process;
* **a later sweep in the same session** (warm): one interpreter per round, where 2-point
  sweeps ran first (serial and on one worker), so the design stack is loaded here and the
  forkserver is up.

The order of serial, 1 and 2 workers rotates from round to round. Prints each run's time,
the time to its first row, the rate of rows after it, the medians, the scaling from 1 to 2
workers (end to end, and in rows per second after the first row), and whether every run
gives the same rows as the first serial one.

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
    from sea_impedance.workflows.sweep import SweepGrid

    return SweepGrid.from_dict({"kd_fraction": [round(float(v), 6) for v in
                                                np.linspace(0.1, 1.0, points)],
                                "gamma_e": 0.07, "gamma_u": 50.0})


def _timed(grid, out: Path, workers: int) -> dict:
    """One sweep: total time, time to the first row, rows/s after it, the rows' figures."""
    from sea_impedance.workflows.sweep import run_sweep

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
    """Runs in a fresh interpreter: optionally 2-point warm-up sweeps (serial and on one
    worker), then ``plan``."""
    grid = _grid(points)
    with tempfile.TemporaryDirectory() as tmp:
        if warm:
            from sea_impedance.workflows.sweep import run_sweep

            for workers in (0, 1):       # this process's design stack, and the forkserver
                run_sweep(_grid(2), Path(tmp) / f"warm-up{workers}", workers=workers,
                          progress=False)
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


_NAMES = {0: "serial", 1: "1 worker", 2: "2 workers"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--runs", type=int, default=3, help="rounds of each setting (default 3)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--warm", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child is not None:
        _child(args.points, [int(w) for w in args.child.split(",")], args.warm)
        return

    reference: list | None = None
    same = True
    for warm in (False, True):
        print("a later sweep in the same session (after 2-point sweeps):" if warm else
              "the first sweep of a session (a fresh interpreter per run):", flush=True)
        runs: dict[int, list[dict]] = {0: [], 1: [], 2: []}
        for i in range(args.runs):
            order = [(0, 1, 2), (2, 0, 1), (1, 2, 0)][i % 3]
            done = (_spawn(args.points, list(order), True) if warm else
                    [r for w in order for r in _spawn(args.points, [w], False)])
            for run in done:
                runs[run["workers"]].append(run)
                reference = run["rows"] if reference is None and run["workers"] == 0 \
                    else reference
                _show(f"{_NAMES[run['workers']]}, round {i + 1}", run)
            same &= all(r["rows"] == reference for r in done if reference is not None)
        med = {w: {k: statistics.median(r[k] for r in rs) for k in ("total", "first", "rate")}
               for w, rs in runs.items()}
        print(f"  medians: serial {med[0]['total']:.2f} s, 1 worker {med[1]['total']:.2f} s, "
              f"2 workers {med[2]['total']:.2f} s (first row after {med[1]['first']:.2f} / "
              f"{med[2]['first']:.2f} s); scaling 1 -> 2 workers "
              f"{med[1]['total'] / med[2]['total']:.2f}x end to end, "
              f"{med[2]['rate'] / med[1]['rate']:.2f}x in rows per second after the first",
              flush=True)
    print(f"every run gives the rows of the first serial run: {same}")


if __name__ == "__main__":
    main()

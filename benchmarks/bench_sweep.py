"""Benchmark: a 100-point stiffness sweep on Dask, 1 and 2 workers, cluster start included.

The grid is K_d = 0.1 ... 1.0 K_s in 100 steps at fixed bounds (gamma_e = 0.07, gamma_u = 50:
the paper's mixed H2/H-infinity design, no bisection), designed by ``run_sweep`` on a
LocalCluster of 1 and then 2 worker processes (127.0.0.1), each run timed from before the
cluster starts to the last file written, and once serially in this process. Prints the
times, the time to the first row (cluster and worker start: a new interpreter per worker,
which imports python-control, scipy and cvxpy), the rate at which rows arrive after it, the
scaling from 1 to 2 workers of both, and checks that every run gives the same rows.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--points N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from sea_impedance.sweep import SweepGrid, run_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100)
    args = ap.parse_args()
    grid = SweepGrid.from_dict({"kd_fraction": [round(float(v), 6) for v in
                                                np.linspace(0.1, 1.0, args.points)],
                                "gamma_e": 0.07, "gamma_u": 50.0})
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, workers in (("serial", 0), ("1 worker", 1), ("2 workers", 2)):
            arrived: list[float] = []
            t0 = time.perf_counter()
            result = run_sweep(grid, Path(tmp) / label, workers=workers, progress=False,
                               on_point=lambda _row, arrived=arrived:
                               arrived.append(time.perf_counter()))
            total = time.perf_counter() - t0
            span = arrived[-1] - arrived[0] if len(arrived) > 1 else 0.0
            rate = (len(arrived) - 1) / span if span > 0 else float("nan")
            runs[label] = (total, result.rows, rate)
            ok = sum(r["status"] == "ok" for r in result.rows)
            print(f"{label:<10} {total:7.1f} s  ({ok}/{len(result.rows)} designed, first row "
                  f"after {arrived[0] - t0:.1f} s, then {rate:.1f} rows/s; median design "
                  f"{np.median([r['seconds'] for r in result.rows]):.2f} s)", flush=True)

    def figures(rows):
        return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]
    same = all(figures(rows) == figures(runs["serial"][1]) for _, rows, _ in runs.values())
    print(f"scaling 1 -> 2 workers: {runs['1 worker'][0] / runs['2 workers'][0]:.2f}x end to "
          f"end, {runs['2 workers'][2] / runs['1 worker'][2]:.2f}x in rows per second after "
          f"the first; every run gives the serial rows: {same}")


if __name__ == "__main__":
    main()

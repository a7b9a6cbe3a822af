"""Benchmark: reading a rig log, ``read_log`` against numpy's CSV readers in the same run.

A 60 s log at 1 kHz with six columns (what ``sea-impedance experiment`` writes), read
by :func:`sea_impedance.identify.read_log` (which checks every column, the sample
times and the units) and by ``numpy.loadtxt`` and ``numpy.genfromtxt`` (which only
parse). Medians over ``--repeat`` runs, with the ratios to ``numpy.loadtxt``.

Run: ``.venv/bin/python benchmarks/bench_rig_log.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from _timing import median_time

from sea_impedance.identify import RigLog, read_log


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    n, rate = 60_000, 1000.0
    rng = np.random.default_rng(0)
    t = np.arange(n) / rate
    omega_d = 5.0 * np.sin(2 * np.pi * (0.1 + 2.0 * t / t[-1]) * t)
    phi_A = np.cumsum(omega_d) / rate
    phi_L = 0.05 * np.sin(2 * np.pi * 0.3 * t)
    with tempfile.TemporaryDirectory() as tmp:
        path = RigLog.from_arrays(t=t, omega_d=omega_d, tau_L=0.0484 * (phi_A - phi_L),
                                  phi_L=phi_L, phi_A=phi_A,
                                  omega_A=omega_d + 0.01 * rng.standard_normal(n)
                                  ).to_csv(Path(tmp) / "log.csv")
        times = {
            "read_log": median_time(lambda: read_log(path), args.repeat),
            "numpy.loadtxt": median_time(
                lambda: np.loadtxt(path, delimiter=",", skiprows=1), args.repeat),
            "numpy.genfromtxt": median_time(
                lambda: np.genfromtxt(path, delimiter=",", skip_header=1), args.repeat),
        }
    base = times["numpy.loadtxt"]
    print(f"60 s at 1 kHz, 6 columns; median of {args.repeat}")
    for name, sec in times.items():
        print(f"  {name:18s} {1e3 * sec:8.1f} ms   {sec / base:5.2f} x numpy.loadtxt")


if __name__ == "__main__":
    main()

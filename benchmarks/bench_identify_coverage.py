"""Benchmark: do the identification's 95 % intervals cover the truth 95 % of the time? (issue 12)

Repeated noisy logs of one identification run on the hardware stand-in (each with
its own sensor noise and encoder zeros), fitted by ``identify``; for each estimated
parameter the share of runs whose 95 % interval holds the stand-in's true value,
the median relative error, the median half-width and the fit time. Three settings:

* the stand-in without friction (the model class holds it): the intervals'
  statistics alone;
* the stand-in as it is (Coulomb friction smoothed by tanh, which the fit
  models as a sign law), drive gains known, link clamped, tau_L only;
* the same with phi_A logged and all five dynamic parameters estimated.

Run: ``.venv/bin/python benchmarks/bench_identify_coverage.py [--runs N] [--duration S]``.
Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from sea_impedance import SEAParameters
from sea_impedance.deploy import HardwareConfig, simulate_open_loop
from sea_impedance.identify import RigLog, excitation, identify

TRUE = SEAParameters.paper().replace(J_A=1.1e-3, b_f=0.01, K_s=0.08)
STATIC = {"r": TRUE.r, "K_g": TRUE.K_g, "velocity_limit": TRUE.velocity_limit}
DRIVE = {"K_pv": TRUE.K_pv, "K_iv": TRUE.K_iv, **STATIC}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20, help="noisy logs per setting (default 20)")
    ap.add_argument("--duration", type=float, default=20.0, help="log length, s (default 20)")
    args = ap.parse_args()
    ex = excitation(duration=args.duration, band_hz=(0.2, 40.0), params=TRUE)
    settings = [
        ("no friction, tau_L, drive known", HardwareConfig().with_changes(coulomb_friction=0.0),
         ("t", "omega_d", "tau_L"), DRIVE),
        ("stand-in, tau_L, drive known", HardwareConfig(), ("t", "omega_d", "tau_L"), DRIVE),
        ("stand-in, tau_L + phi_A, all five", HardwareConfig(), ("t", "omega_d", "tau_L", "phi_A"),
         STATIC),
    ]
    print(f"{args.runs} noisy logs of {args.duration:g} s per setting; truth {TRUE}\n")
    print("| setting | parameter | covered | median error | median half-width | fit time (s) |")
    print("|---|---|---|---|---|---|")
    for name, config, columns, known in settings:
        run = simulate_open_loop(TRUE, ex.omega_d, ex.rate_hz, config=config)
        hits: dict[str, list[bool]] = {}
        errors: dict[str, list[float]] = {}
        widths: dict[str, list[float]] = {}
        times = []
        for seed in range(args.runs):
            m = run.measured(seed=seed)
            log = RigLog.from_arrays(**{c: m[c] for c in columns})
            t0 = time.perf_counter()
            result = identify(log, known, validation=0.0)
            times.append(time.perf_counter() - t0)
            for p in result.estimated:
                err = getattr(result.params, p) / getattr(TRUE, p) - 1
                hits.setdefault(p, []).append(abs(err) <= result.half_width[p])
                errors.setdefault(p, []).append(err)
                widths.setdefault(p, []).append(result.half_width[p])
            print(f"  {name}: run {seed + 1}/{args.runs}", end="\r", file=sys.stderr,
                  flush=True)
        print(" " * 60, end="\r", file=sys.stderr)
        for p in hits:
            print(f"| {name} | {p} | {sum(hits[p])}/{len(hits[p])} | "
                  f"{100 * np.median(errors[p]):+.4f} % | {100 * np.median(widths[p]):.4f} % | "
                  f"{np.median(times):.1f} |")


if __name__ == "__main__":
    main()

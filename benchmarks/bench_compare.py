"""Benchmark: every controller side by side on the paper's cases (issue 10).

On ``comparison_cases``: the paper's three stiffness cases (velocity capped at the paper's
simulated maximum) and two damping targets (B_d = b_f at 0.6 K_s; the general case 0.9 K_s,
0.5 b_f, 0.1 J_A), with +-10 % on J_A, b_f, K_s, K_pv, K_iv at 1 kHz with one sample of delay,
runs
``compare_controllers``: the paper's mixed H2/H-infinity design, the three baselines with the
practitioner's and with tuned gains, the specification design and the best-feedforward limit,
all judged by ``robust_analysis`` on the same models. Prints one Markdown table (every figure
the README's comparison quotes) and writes each case's
``compare.csv``, ``compare.html`` and ``impedance.png`` (the rendered impedance of every
controller) under ``--out`` (default ``results/compare``).

Run: ``.venv/bin/python benchmarks/bench_compare.py [--samples N] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import sea_impedance as si
from sea_impedance.workflows.compare import compare_controllers, comparison_cases

P = si.PAPER_PLATFORM


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=8, help="random models beside the vertices")
    ap.add_argument("--out", type=Path, default=Path("results/compare"))
    args = ap.parse_args()
    table = []
    for case in comparison_cases(P, samples=args.samples):
        print(f"== {case.name}", flush=True)
        t0 = time.perf_counter()
        rows = compare_controllers(P, case.target, case.spec, out_dir=args.out / case.name,
                                   progress=lambda m: print(f"  {m}", flush=True))
        print(f"  {time.perf_counter() - t0:.0f} s", flush=True)
        table += [(case.name, r) for r in rows]

    def num(x: float | None, spec: str = ".3g") -> str:
        if x is None or (isinstance(x, float) and math.isnan(x)):
            return "–"
        return "> 20000" if x == math.inf else format(x, spec)
    print("\n| case | controller | kind | 2 Hz nominal (Nm) | worst model | 0-5 Hz nominal | "
          "0-5 Hz worst model | peak ω_d (rad/s) | worst passivity margin (deg) | passive on "
          "every model | order | loop rate needed (Hz) | design time (s) |")
    print("|" + "---|" * 13)
    for name, r in table:
        passive = "–" if r.all_passive is None else ("yes" if r.all_passive else "no")
        print(f"| {name} | {r.controller} | {r.kind} | {num(r.tracking_error_Nm)} | "
              f"{num(r.worst_model_error_Nm)} | {num(r.worst_band_error_Nm)} | "
              f"{num(r.worst_model_band_error_Nm)} | {num(r.peak_velocity_rad_s)} | "
              f"{num(r.worst_passivity_margin_deg, '.2f')} | {passive} | {r.order or '–'} | "
              f"{num(r.loop_rate_hz, 'g')} | {num(r.design_time_s, '.1f')} |")


if __name__ == "__main__":
    main()

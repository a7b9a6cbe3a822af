"""Benchmark: is the baselines' tuning fair? Local search against a global one (issue 10).

``tune_baseline`` tunes each baseline's gains by Nelder-Mead from the practitioner's gains
and two scaled copies. Here the same objective and constraints are searched globally
(``method="global"``: differential evolution over the whole search box, then a Nelder-Mead
polish) on every case of ``comparison_cases``, and the two results are printed side by side:
the worst 2 Hz error over the design models and whether the constraints held. A global
result clearly better than the local one would mean the comparison is unfair to the
baseline.

Run: ``.venv/bin/python benchmarks/bench_tuning_fairness.py [--generations N]``.
"""

from __future__ import annotations

import argparse
import time

import sea_impedance as si
from sea_impedance.design.tuning import tune_baseline
from sea_impedance.workflows.compare import comparison_cases

P = si.PAPER_PLATFORM


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=30, help="differential-evolution "
                    "generations")
    args = ap.parse_args()
    print("| case | baseline | local: worst 2 Hz (Nm) | held | s | global: worst 2 Hz (Nm) "
          "| held | s | global / local |")
    print("|" + "---|" * 9)
    for case in comparison_cases(P):
        stiffness = case.target.B_d == 0.0 and case.target.M_d == 0.0
        for kind in ("cascade", "passivity-rule", "dob"):
            if kind == "passivity-rule" and not stiffness:
                continue
            t0 = time.perf_counter()
            local = tune_baseline(kind, P, case.target, case.spec)
            t1 = time.perf_counter()
            glob = tune_baseline(kind, P, case.target, case.spec, method="global",
                                 max_evaluations=args.generations)
            t2 = time.perf_counter()
            print(f"| {case.name} | {kind} | {local.worst_error_Nm:.4g} | "
                  f"{'yes' if local.feasible else 'no'} | {t1 - t0:.0f} | "
                  f"{glob.worst_error_Nm:.4g} | {'yes' if glob.feasible else 'no'} | "
                  f"{t2 - t1:.0f} | {glob.worst_error_Nm / local.worst_error_Nm:.3f} |",
                  flush=True)


if __name__ == "__main__":
    main()

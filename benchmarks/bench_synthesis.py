"""Benchmark: one full design of each paper stiffness case (build, solve, verify).

Two problems per case: the H2 norm minimized under the paper's gamma_e (an optimization:
the result must be confirmed, else the regularized plants are solved too), and both of the
paper's bounds given (eq. 15-16: a feasibility problem, what a sweep at fixed bounds does).
Each row also gives the routes the synthesis ran and its LMI solves (its trace).

Reported as the median over several runs, next to python-control's ``hinfsyn``
(SLICOT sb10ad) on the same generalized plant in the same run, as a ratio.
``hinfsyn`` solves a different (pure H-infinity, Riccati) problem and does not
verify its result; it is the closest peer available in Python.

Run: ``.venv/bin/python benchmarks/bench_synthesis.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import time

import control
from _timing import median_time

import sea_impedance as si


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    params = si.PAPER_PLATFORM
    # The first design in a process also compiles the parametrized LMI problems
    # (cached per problem structure); reported apart from the medians.
    first = si.PAPER_CASES[1]
    t0 = time.perf_counter()
    si.mixed_synthesis(si.build_impedance_plant(params, first.target(params)),
                       gamma_inf=first.gamma_e)
    print(f"first design in this process (compiles the LMI templates): "
          f"{(time.perf_counter() - t0) * 1e3:.1f} ms")
    print(f"{'case':<16}{'problem':<22}{'design (ms)':>12}{'hinfsyn (ms)':>14}{'ratio':>8}"
          f"{'routes':>8}{'solves':>8}")
    jobs = []
    for case in si.PAPER_CASES:
        if case.gamma_e is None:
            continue
        jobs.append((case, "min H2 | gamma_e", {"gamma_inf": case.gamma_e}))
        jobs.append((case, "gamma_e and gamma_u", {"gamma_inf": case.gamma_e,
                                                    "gamma_2": case.gamma_u}))
    for case, label, bounds in jobs:
        target = case.target(params)

        def design(target=target, bounds=bounds):
            plant = si.build_impedance_plant(params, target)
            return si.mixed_synthesis(plant, **bounds)

        plant = si.build_impedance_plant(params, target)

        def peer(plant=plant):
            return control.hinfsyn(plant.sys, 2, 1)

        t_design = median_time(design, args.repeat)
        try:
            t_peer = median_time(peer, args.repeat)
            ratio = f"{t_design / t_peer:8.1f}"
            peer_text = f"{t_peer * 1e3:14.2f}"
        except Exception as exc:  # noqa: BLE001 - report the peer's failure, keep going
            peer_text, ratio = f"{'failed':>14}", f"{'-':>8}"
            print(f"  hinfsyn failed: {exc}")
        trace = design().trace
        print(f"{case.name:<16}{label:<22}{t_design * 1e3:12.1f}{peer_text}{ratio}"
              f"{len(trace):8d}{sum(r.solves for r in trace):8d}")


if __name__ == "__main__":
    main()

"""Benchmark: default designs on random actuators and targets (the issue-25 fuzz).

80 actuators drawn around the paper's Table 1 over five decades of J_A (the velocity
loop's gains, the friction and the spring scaled with it, each with its own spread), each
with a stiffness, damping or inertia target; ``design_impedance_controller`` with no
bounds given (the default bounds derived for the actuator, the loop-rate fit, the
independent verification), as a user would call it. Reported: the wall time of the whole
fuzz and the median per design, how many designed and why the others did not, the
synthesis routes and LMI solves, next to python-control's ``hinfsyn`` (SLICOT SB10AD) on
the same generalized plants in the same run (a pure H-infinity Riccati solve without
verification: the closest peer in Python), as a ratio.

Run: ``.venv/bin/python benchmarks/bench_fuzz.py [--designs N] [--seed S]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings
from collections import Counter

import control
import numpy as np

import sea_impedance as si
from sea_impedance.synthesis import api


def actuators(n: int, seed: int) -> list[tuple[si.SEAParameters, si.ImpedanceTarget, str]]:
    """``n`` (actuator, target, label) triples, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    base = si.PAPER_PLATFORM
    out = []
    for _ in range(n):
        scale = 10.0 ** rng.uniform(-2.5, 2.5)          # five decades of inertia

        def spread(width: float) -> float:
            return float(10.0 ** rng.uniform(-width, width))

        K_pv = base.K_pv * scale * spread(0.3)
        p = base.replace(J_A=base.J_A * scale, K_pv=K_pv,
                         K_iv=K_pv * (base.K_iv / base.K_pv) * spread(0.3),
                         b_f=base.b_f * scale * spread(0.5), K_s=base.K_s * scale * spread(0.5))
        kind = ("stiffness", "damping", "inertia")[int(rng.integers(3))]
        if kind == "stiffness":
            k = float(rng.uniform(0.2, 0.9))
            target, label = si.ImpedanceTarget.stiffness(k, p), f"stiffness {k:.2f} K_s"
        elif kind == "damping":
            b = float(rng.uniform(0.5, 2.0))
            target = si.ImpedanceTarget(K_d=0.5 * p.K_s, B_d=b * p.b_f)
            label = f"0.5 K_s, {b:.2f} b_f"
        else:
            target = si.ImpedanceTarget(K_d=0.5 * p.K_s, M_d=0.1 * p.J_A)
            label = "0.5 K_s, 0.1 J_A"
        out.append((p, target, label))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=80)
    parser.add_argument("--seed", type=int, default=25)
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    cases = actuators(args.designs, args.seed)
    # The first design in a process compiles the LMI templates; done before the clock.
    si.design_impedance_controller(si.PAPER_PLATFORM,
                                   si.ImpedanceTarget.stiffness(0.6, si.PAPER_PLATFORM))
    times, peer_times, outcomes, routes = [], [], Counter(), Counter()
    solves = []
    synthesize = api._synthesize

    def counting(*a, **kw):    # the routes and solves of every synthesis the design made
        res = synthesize(*a, **kw)
        trace = getattr(res, "trace", ())     # (absent before the strategy's trace)
        solves.append(sum(r.solves for r in trace))
        routes.update(r.route.split(": ")[-1].split(",")[0] for r in trace)
        return res

    api._synthesize = counting
    t_all = time.perf_counter()
    for i, (p, target, label) in enumerate(cases, 1):
        t0 = time.perf_counter()
        try:
            si.design_impedance_controller(p, target)
            outcome = "designed"
        except si.SeaImpedanceError as exc:
            outcome = f"{type(exc).__name__}"
        times.append(time.perf_counter() - t0)
        outcomes[outcome] += 1
        plant = si.build_impedance_plant(p, target)
        t0 = time.perf_counter()
        try:
            control.hinfsyn(plant.sys, plant.n_y, plant.n_u)
        except Exception:  # noqa: BLE001 - the peer's failure is counted, not fatal
            outcomes["hinfsyn failed"] += 1
        peer_times.append(time.perf_counter() - t0)
        print(f"[{i:3d}/{len(cases)}] J_A={p.J_A:9.3g} K_s={p.K_s:9.3g}  {label:<20} "
              f"{outcome:<30} {times[-1]:6.2f} s", flush=True)
    total = time.perf_counter() - t_all
    api._synthesize = synthesize
    print(f"\n{len(cases)} designs in {total:.1f} s (hinfsyn on the same plants "
          f"{sum(peer_times):.2f} s); median {statistics.median(times):.2f} s a design, "
          f"hinfsyn {statistics.median(peer_times) * 1e3:.1f} ms, median ratio "
          f"{statistics.median(t / q for t, q in zip(times, peer_times, strict=True)):.0f}")
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in outcomes.most_common()))
    print(f"syntheses {len(solves)}, LMI solves median {statistics.median(solves):.0f}, "
          f"max {max(solves)}; routes run: "
          + ", ".join(f"{k} {v}" for k, v in routes.most_common()))


if __name__ == "__main__":
    main()

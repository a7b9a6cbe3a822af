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
import multiprocessing as mp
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


def _peer_worker(conn) -> None:  # type: ignore[no-untyped-def]
    """Time ``hinfsyn`` on each plant sent (in its own process: SB10AD can hang)."""
    while True:
        job = conn.recv()
        if job is None:
            return
        A, B, C, D, ny, nu = job
        t0 = time.perf_counter()
        try:
            control.hinfsyn(control.ss(A, B, C, D), ny, nu)
            conn.send(("solved", time.perf_counter() - t0))
        except Exception as exc:  # noqa: BLE001 - the peer's failure is counted
            conn.send((type(exc).__name__, time.perf_counter() - t0))


class Peer:
    """python-control's ``hinfsyn`` in a worker process, given ``limit`` seconds a plant."""

    def __init__(self, limit: float) -> None:
        self.limit = limit
        self._start()

    def _start(self) -> None:
        self.conn, child = mp.Pipe()
        self.proc = mp.get_context("fork").Process(target=_peer_worker, args=(child,),
                                                   daemon=True)
        self.proc.start()

    def time(self, plant: si.GeneralizedPlant) -> tuple[str, float]:
        sys = plant.sys
        self.conn.send((sys.A, sys.B, sys.C, sys.D, plant.n_y, plant.n_u))
        if self.conn.poll(self.limit):
            return self.conn.recv()
        self.proc.kill()             # hung: a new worker for the next plant
        self.proc.join()
        self._start()
        return "hung", self.limit

    def close(self) -> None:
        self.conn.send(None)
        self.proc.join(timeout=5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--designs", type=int, default=80)
    parser.add_argument("--seed", type=int, default=25)
    parser.add_argument("--peer-limit", type=float, default=20.0,
                        help="seconds hinfsyn is given a plant before it counts as hung")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    cases = actuators(args.designs, args.seed)
    # The first design in a process compiles the LMI templates; done before the clock.
    si.design_impedance_controller(si.PAPER_PLATFORM,
                                   si.ImpedanceTarget.stiffness(0.6, si.PAPER_PLATFORM))
    times: list[float] = []
    peer_times: list[float] = []
    outcomes: Counter[str] = Counter()
    routes: Counter[str] = Counter()
    peer_status: Counter[str] = Counter()
    peer = Peer(args.peer_limit)
    solves: list[int] = []
    gains: list[float | None] = []   # what the regularized plants gained over the plant as given
    synthesize = api._synthesize

    def counting(*a, **kw):    # the routes and solves of every synthesis the design made
        res = synthesize(*a, **kw)
        trace = getattr(res, "trace", ())     # (absent before the strategy's trace)
        solves.append(sum(r.solves for r in trace))
        routes.update(", ".join(r.route.split(": ")[-1].split(", ")[:2]) for r in trace)
        given = [r for r in trace if r.route.endswith("LMIs, plant as given")]
        if given and len(trace) > trace.index(given[0]) + 1:     # the ladder ran after it
            kept = next((r.value for r in trace if r.kept), None)
            first = given[0].value
            gains.append(None if first is None or kept is None else 1.0 - kept / first)
        return res

    api._synthesize = counting
    for i, (p, target, label) in enumerate(cases, 1):
        t0 = time.perf_counter()
        try:
            si.design_impedance_controller(p, target)
            outcome = "designed"
        except si.SeaImpedanceError as exc:
            outcome = f"{type(exc).__name__}"
        times.append(time.perf_counter() - t0)
        outcomes[outcome] += 1
        status, seconds = peer.time(si.build_impedance_plant(p, target))
        if status != "solved":
            peer_status[status] += 1
        else:
            peer_times.append(seconds)
        print(f"[{i:3d}/{len(cases)}] J_A={p.J_A:9.3g} K_s={p.K_s:9.3g}  {label:<20} "
              f"{outcome:<30} {times[-1]:6.2f} s", flush=True)
    total = sum(times)     # the designs' own time (the peer's is apart)
    api._synthesize = synthesize
    peer.close()
    median_peer = statistics.median(peer_times) if peer_times else float("nan")
    print(f"\n{len(cases)} designs in {total:.1f} s, median {statistics.median(times):.2f} s "
          f"a design; hinfsyn on the same plants: median {median_peer * 1e3:.1f} ms over the "
          f"{len(peer_times)} it solved (ratio of the medians {statistics.median(times) / median_peer:.0f})"
          + ("" if not peer_status else "; " + ", ".join(
              f"{k} on {v}" for k, v in peer_status.most_common())
             + f" (limit {args.peer_limit:g} s)"))
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in outcomes.most_common()))
    if solves:
        print(f"syntheses {len(solves)}, LMI solves median {statistics.median(solves):.0f}, "
              f"max {max(solves)}; routes run: "
              + ", ".join(f"{k} {v}" for k, v in routes.most_common()))
        known = [g for g in gains if g is not None]
        print(f"the regularized plants were solved after the plant as given in {len(gains)} "
              f"syntheses ({len(gains) - len(known)} where the plant as given gave no verified "
              "controller)" + ("" if not known else
                              f"; they lowered the verified value by more than 0.5 % in "
                              f"{sum(g > 0.005 for g in known)}, at most {100 * max(known):.2f} %"))


if __name__ == "__main__":
    main()

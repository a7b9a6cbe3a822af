"""Benchmark: generic H-infinity synthesis on the COMPleib plants, against SLICOT SB10AD.

For each plant of ``tests/data/compleib-cases.json`` (a copy of the shared benchmark set),
``hinf_synthesis`` (default route: Riccati gamma-iteration for regular plants, the LMIs
otherwise; build, solve and the independent verification included) is timed next to
python-control's ``hinfsyn`` (SLICOT SB10AD, its own gamma-iteration, no verification)
in the same run. SB10AD needs a full-rank ``D12`` and ``D21``; on the singular plants only
our time is reported (``--all``), since the peer does not solve them.

Run: ``.venv/bin/python benchmarks/bench_compleib.py [--repeat N] [--all]``.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import control
import numpy as np
from _timing import median_time

import sea_impedance as si

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "compleib-cases.json"


def blocks(case: dict) -> tuple[control.StateSpace, int, int, bool]:
    m = {key: np.array(value, dtype=float) for key, value in case["matrices"].items()}
    nu, ny = m["B"].shape[1], m["C"].shape[0]
    P = control.ss(m["A"], np.hstack([m["B1"], m["B"]]), np.vstack([m["C1"], m["C"]]),
                   np.block([[m["D11"], m["D12"]], [m["D21"], np.zeros((ny, nu))]]))
    regular = (np.linalg.matrix_rank(m["D12"]) == nu and np.linalg.matrix_rank(m["D21"]) == ny)
    return P, ny, nu, regular


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--all", action="store_true",
                        help="also time the singular plants (LMI route, no peer), 8-12 states")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    plants = json.loads(DATA.read_text())["plants"]
    print(f"{'plant':<6}{'n':>3}  {'route':<9}{'ours (ms)':>11}{'SB10AD (ms)':>13}{'ratio':>7}"
          f"{'ours':>10}{'reference':>11}")
    ratios = []
    for name, case in plants.items():
        P, ny, nu, regular = blocks(case)
        n = P.nstates
        if not (8 <= n <= 12) or not (regular or args.all):
            continue
        res = si.hinf_synthesis(P, n_meas=ny, n_ctrl=nu)
        ours = median_time(lambda P=P, ny=ny, nu=nu: si.hinf_synthesis(P, n_meas=ny, n_ctrl=nu),
                           args.repeat if regular else 1, warmup=False)
        if regular:
            peer = median_time(lambda P=P, ny=ny, nu=nu: control.hinfsyn(P, ny, nu), args.repeat)
            ratios.append(ours / peer)
            peer_text, ratio_text = f"{peer * 1e3:13.1f}", f"{ours / peer:7.2f}"
        else:
            peer_text, ratio_text = f"{'-':>13}", f"{'-':>7}"
        print(f"{name:<6}{n:>3}  {res.solver_info.name.lower():<9}{ours * 1e3:11.1f}{peer_text}"
              f"{ratio_text}{res.hinf_norm:10.5g}{case['hinf_ref']:11.5g}", flush=True)
    if ratios:
        print(f"ratio to SB10AD on the plants it solves: median {np.median(ratios):.2f}, "
              f"range {min(ratios):.2f}-{max(ratios):.2f}")


if __name__ == "__main__":
    main()

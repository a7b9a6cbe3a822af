"""Benchmark: the whole ``reproduce`` job (four designs, simulations, analysis, figures, report).

Reported as the median wall time of ``--repeat`` runs of ``reproduce_paper``
into a temporary folder, next to a peer measured in the same run: for the
three stiffness cases, python-control's ``hinfsyn`` (SLICOT) on the same
generalized plant plus ``control.forced_response`` of its closed loop over the
same 40 s of the paper's hand motion. The peer does less (no mixed problem,
no verification, no general-case sweep, no figures); it is the closest
off-the-shelf pipeline.

Run: ``.venv/bin/python benchmarks/bench_reproduce.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import tempfile

import control
import numpy as np
from _timing import median_time

import sea_impedance as si
from sea_impedance.workflows.reproduce import SIM_DURATION_S, reproduce_paper


def peer() -> None:
    p = si.PAPER_PLATFORM
    t = np.arange(0.0, SIM_DURATION_S + 1e-9, 1e-3)
    w = np.vstack([2.0 * np.sin(2 * np.pi * 2.0 * t), np.zeros_like(t), np.zeros_like(t)])
    for case in si.PAPER_CASES[:3]:
        plant = si.build_impedance_plant(p, case.target(p))
        K, _cl, _gamma, _rcond = control.hinfsyn(plant.sys, 2, 1)
        loop = plant.sys.lft(K, nu=1, ny=2)
        control.forced_response(loop, t, w)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    def ours() -> None:
        with tempfile.TemporaryDirectory() as out:
            reproduce_paper(out, progress=False)

    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        t_ours = median_time(ours, args.repeat, warmup=False)
    t_peer = median_time(peer, args.repeat, warmup=False)
    print(f"reproduce (4 cases, figures, report), median of {args.repeat}: {t_ours:7.2f} s "
          f"(budget 30 s)")
    print(f"peer: hinfsyn + forced_response, 3 cases:          {t_peer:7.2f} s "
          f"(ratio {t_ours / t_peer:.1f})")


if __name__ == "__main__":
    main()

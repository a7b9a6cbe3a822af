"""Benchmark: closed-loop simulation, real-time factor and ratio to peers.

For the paper's K_d = 0.6 K_s design and the paper's hand motion
(2 rad at 2 Hz), 10 s at 1 kHz, measured in the same run:

* ``sea_impedance.simulate`` (the whole call: building the physical loop,
  exact FOH discretization, block propagation, result assembly);
* ``control.forced_response`` on the same closed loop (python-control's
  exact linear-interpolation simulation, the peer of record);
* ``scipy.signal.lsim`` on the same closed loop (FOH as well);
* ``simulate(..., nonlinear=True)`` on an 8 Hz motion of the 0.3 K_s design,
  which saturates the velocity command about half of the time (stepped
  sample by sample).

Each figure is the median over ``--repeat`` runs (wall time, s), shown as the
real-time factor (simulated time / wall time) and as the peers' time over
``simulate``'s. The outputs of the linear runs are compared as well. This is a
benchmark, not a timed test.

Run: ``.venv/bin/python benchmarks/bench_simulation.py [--repeat N] [--duration S] [--dt S]``.
"""

from __future__ import annotations

import argparse

import control
import numpy as np
from _timing import median_time
from scipy import signal

import sea_impedance as si
from sea_impedance.analysis.simulation import simulate
from sea_impedance.loop import closed_loop_physical
from sea_impedance.model.motion import Sinusoid


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs per figure (median)")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    parser.add_argument("--dt", type=float, default=1e-3, help="sample time, s")
    args = parser.parse_args()

    p = si.PAPER_PLATFORM
    case = si.paper_case("stiffness-0.6")
    target = case.target(p)
    weights = si.Weights.paper(p, target)
    result = si.design_impedance_controller(p, target, gamma_e=case.gamma_e,
                                            gamma_u=case.gamma_u)
    scenario = Sinusoid()
    n = int(round(args.duration / args.dt)) + 1

    def ours():
        return simulate(result, scenario, params=p, target=target, weights=weights, duration=args.duration,
                        dt=args.dt)

    res = ours()
    loop = closed_loop_physical(result, params=p, target=target, weights=weights)
    u = np.vstack([res.phi_L, res.d, res.n])
    lti = signal.StateSpace(*(np.asarray(m, dtype=float) for m in (loop.A, loop.B, loop.C,
                                                                    loop.D)))

    def peer_control():
        return control.forced_response(loop, res.t, u)

    def peer_scipy():
        return signal.lsim(lti, u.T, res.t, interp=True)

    y_control = peer_control().outputs
    y_scipy = peer_scipy()[1].T
    ours_y = np.vstack([res.tau_L, res.tau_d, res.e, res.omega_d, res.omega_A])
    scale = np.abs(y_control).max(axis=1, keepdims=True)
    diff_control = float(np.max(np.abs(ours_y - y_control) / scale))
    diff_scipy = float(np.max(np.abs(ours_y - y_scipy) / scale))

    t_ours = median_time(ours, args.repeat)
    t_control = median_time(peer_control, max(3, args.repeat // 3))
    t_scipy = median_time(peer_scipy, max(3, args.repeat // 3))

    soft = si.paper_case("stiffness-0.3")
    soft_target = soft.target(p)
    soft_result = si.design_impedance_controller(p, soft_target, gamma_e=soft.gamma_e,
                                                 gamma_u=soft.gamma_u)
    fast = Sinusoid(frequency_hz=8.0)

    def ours_nonlinear():
        return simulate(soft_result, fast, params=p, target=soft_target, weights=None, duration=args.duration,
                        dt=args.dt, nonlinear=True)

    saturated = float(ours_nonlinear().saturated.mean())
    t_nonlinear = median_time(ours_nonlinear, max(3, args.repeat // 3))

    sim_time = args.duration
    print(f"closed-loop simulation, {sim_time:g} s at {1 / args.dt:g} Hz ({n} samples, "
          f"{loop.nstates} states), median of {args.repeat} runs")
    print(f"{'method':<44}{'wall (ms)':>11}{'real-time x':>14}{'vs simulate':>13}")
    rows = [
        ("sea_impedance.simulate (linear, FOH)", t_ours),
        ("control.forced_response (same loop)", t_control),
        ("scipy.signal.lsim (same loop, FOH)", t_scipy),
        (f"simulate nonlinear ({saturated:.0%} saturated)", t_nonlinear),
    ]
    for name, t in rows:
        print(f"{name:<44}{t * 1e3:>11.2f}{sim_time / t:>14.0f}{t / t_ours:>12.1f}x")
    print(f"max relative output difference: vs forced_response {diff_control:.1e}, "
          f"vs scipy lsim {diff_scipy:.1e}")


if __name__ == "__main__":
    main()

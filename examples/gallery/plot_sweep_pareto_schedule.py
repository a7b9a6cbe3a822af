"""
Sweeps on Dask: a Pareto front, a Z-width map and a gain schedule
=================================================================

One design answers one question; a sweep answers "what if". A sweep is a
grid of ``sea-impedance design`` options (each a value or a list, the points
their Cartesian product), designed point by point on a Dask cluster, each
point exactly as the ``design`` command would. This example runs three small
sweeps of the paper's platform on a ``LocalCluster`` of two worker processes
listening on 127.0.0.1, closed when they are done:

* the paper's trade-off at K_d = 0.6 K_s: ``gamma_e`` against ``gamma_u``,
  read in physical units (a Pareto front of accuracy against motor effort);
* a Z-width map: which stiffness and damping targets the specification
  design can render, passive, within the motor's velocity limit, at 1 kHz
  with one sample of delay;
* a family of stiffness designs over K_d, run as one gain-scheduled
  controller whose stiffness is commanded while the hand moves.

It takes about a minute on two cores; the four Z-width points
(specification designs, about 15 s each) dominate.
"""

# %%
# The grids
# ---------
# A grid is what a TOML grid file holds (``examples/pareto.toml`` and
# ``examples/zwidth.toml`` are two), here built from dictionaries. The
# Pareto grid fixes both of the paper's bounds at each point (a feasibility
# problem, tens of milliseconds each). The Z-width grid asks for the
# specification mode (``passivity_margin`` is one of its options: passive
# over 0.1-5 Hz at 1 kHz with one sample of delay, nominal actuator, no
# further verification models) on the corners of a coarse grid of
# K_d / K_s and B_d / b_f: a soft and a stiff spring (0.3 and 1.5 K_s), each
# with once and twice the motor's damping. The family fixes the bounds over
# four stiffnesses.
#
# The workers of the cluster are started by :mod:`multiprocessing`, which
# imports the running script again in each of them; as in every script that
# starts processes, the work below runs only ``if __name__ == "__main__"``
# (a notebook or the ``sea-impedance sweep`` command need no such guard).
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import cont2discrete

import sea_impedance as si
from sea_impedance.workflows.sweep import SweepGrid, run_sweep, schedule_from_sweep
from sea_impedance.workflows.sweep.outputs import pareto_front
from sea_impedance.workflows.sweep.runner import local_cluster

# sphx_glr_thumbnail_number = 3
grids = {
    "pareto": SweepGrid.from_dict({"kd_fraction": 0.6, "gamma_e": [0.03, 0.04, 0.06, 0.1],
                                   "gamma_u": [20.0, 35.0, 50.0]}),
    "zwidth": SweepGrid.from_dict({"kd_fraction": [0.3, 1.5], "bd_fraction": [1.0, 2.0],
                                   "passivity_margin": 0.0, "verify_samples": 0}),
    "family": SweepGrid.from_dict({"kd_fraction": [0.5, 0.6, 0.7, 0.8], "gamma_e": 0.05,
                                   "gamma_u": 30.0}),
}
if __name__ == "__main__":
    for name, grid in grids.items():
        print(f"{name}: {len(grid.points())} points over {', '.join(grid.swept)}; the first is "
              f"`sea-impedance {' '.join(grid.points()[0].argv())}`")


def show_png(path):
    """Show a PNG the package wrote (the sweep's own figures) as a figure of this page."""
    image = plt.imread(path)
    fig = plt.figure(figsize=(image.shape[1] / 100, image.shape[0] / 100))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(image)
    ax.set_axis_off()


# %%
# Run the sweeps
# --------------
# :func:`~sea_impedance.workflows.sweep.runner.local_cluster` starts the
# package's cluster (one thread per worker, single-threaded BLAS, 127.0.0.1
# only, no dashboard); :func:`~sea_impedance.workflows.sweep.run_sweep` sends
# each grid to it, appends every finished point to ``results.csv`` at once,
# saves each design's JSON, and writes ``results.parquet``, ``pareto.png``,
# ``zwidth.png`` and ``report.html`` at the end. The ``with`` block closes the
# cluster. (The command line draws a progress bar; it is off here.)
if __name__ == "__main__":
    workdir = tempfile.TemporaryDirectory()
    root = Path(workdir.name)
    with local_cluster(2) as cluster:
        print(f"scheduler at {cluster.scheduler_address}, {len(cluster.workers)} workers")
        sweeps = {name: run_sweep(grid, root / name, scheduler=cluster.scheduler_address,
                                  progress=False) for name, grid in grids.items()}
    for name, result in sweeps.items():
        print(f"{name}: {result.designed} designed, {len(result.failed)} failed; wrote "
              + ", ".join(p.name for p in result.files))

# %%
# The paper's bounds in physical units
# ------------------------------------
# Every point is a verified design. Read through the bounds (right panel of
# the package's figure), ``gamma_e`` and ``gamma_u`` trade against each other;
# read in physical units (left panel: the 2 Hz tracking error against the
# peak velocity command on the paper's hand motion), tightening ``gamma_e``
# buys accuracy at almost no cost in motor velocity.
if __name__ == "__main__":
    rows = sweeps["pareto"].rows
    velocity = np.array([r["peak_velocity_rad_s"] for r in rows])
    error = np.array([r["tracking_error_Nm"] for r in rows])
    print(f"{'gamma_e':>8}{'gamma_u':>9}{'verified Hinf':>15}{'verified H2':>13}"
          f"{'2 Hz error (Nm)':>17}{'peak ω_d (rad/s)':>18}")
    for i in pareto_front(velocity, error):
        r = rows[i]
        print(f"{r['gamma_e']:>8g}{r['gamma_u']:>9g}{r['hinf_norm']:>15.4g}{r['h2_norm']:>13.4g}"
              f"{r['tracking_error_Nm']:>17.4g}{r['peak_velocity_rad_s']:>18.4g}")
    spread = (velocity.max() - velocity.min()) / velocity.min()
    print(f"over the whole grid the error spans {error.min():.4g}-{error.max():.4g} Nm, the peak "
          f"velocity only {100 * spread:.1f} %")
    show_png(sweeps["pareto"].out_dir / "pareto.png")

# %%
# The Z-width map
# ---------------
# Each point of the map is a specification design for that target; the
# package's figure labels each with its 2 Hz error, or with the constraint
# that made it fail. Damping costs velocity: ``B_d s phi_L`` on the paper's
# 2 rad, 2 Hz hand motion asks more than the motor's 44 rad/s once B_d
# is between one and two times the motor's own damping b_f (the failed
# points name the velocity command as their binding constraint), at either
# stiffness; the pure springs of the other examples design at both.
if __name__ == "__main__":
    for r in sweeps["zwidth"].rows:
        what = (f"2 Hz error {r['tracking_error_Nm']:.3g} Nm, peak velocity "
                f"{r['peak_velocity_rad_s']:.3g} rad/s, passivity margin "
                f"{r['passivity_margin_deg']:.3g} deg" if r["status"] == "ok"
                else f"{r['status']}: {r['error'].split('. ')[0]}")
        print(f"K_d {r['kd_fraction']:g} K_s, B_d {r['bd_fraction']:g} b_f: {what}")
    show_png(sweeps["zwidth"].out_dir / "zwidth.png")

# %%
# A gain schedule across stiffness targets
# ----------------------------------------
# The family's designs, discretized at 1 kHz, run as one controller
# (:func:`~sea_impedance.workflows.sweep.schedule_from_sweep`): each sample
# takes the commanded K_d with the measurements, the nearest design is active
# (with hysteresis), every design runs each sample, and a switch moves the new
# design's state so that the velocity command does not jump. What is checked
# for each design on its own is stability in the sampled-data loop at the
# rate with one sample of delay:
if __name__ == "__main__":
    schedule = schedule_from_sweep(sweeps["family"].out_dir, 1000.0)
    frozen = schedule.check()
    for c in frozen:
        print(f"K_d {c['K_d']:.5f} Nm/rad: stable {c['stable']}, spectral radius "
              f"{c['spectral_radius']:.6f}, 2 Hz error {c['max_error_Nm']:.4g} Nm")

# %%
# What is not guaranteed is stability while the command moves. To see it,
# close the loop around the SEA: :func:`~sea_impedance.sea_state_space` is
# the actuator (inputs: velocity command and handle position; outputs:
# ``tau_L``, ``omega_A``, ``phi_A``), sampled here with a zero-order hold on
# both inputs. The hand moves as in the paper, ``2 sin(2 pi 2 t)`` rad, the
# command is applied one sample late and clipped at the velocity limit, and
# the commanded stiffness ramps from 0.5 to 0.8 K_s between 1 and 3 s. (The
# package simulates a single controller, with :func:`~sea_impedance.simulate`
# or the stand-in, not a schedule: this loop is written here.)
if __name__ == "__main__":
    p = schedule.params
    sea = si.sea_state_space(p)
    Ad, Bd, Cd, Dd, _ = cont2discrete((sea.A, sea.B, sea.C, sea.D), schedule.dt, method="zoh")
    lo, hi = 0.5 * p.K_s, 0.8 * p.K_s
    t = np.arange(0.0, 4.5, schedule.dt)
    commanded = lo + (hi - lo) * np.clip((t - 1.0) / 2.0, 0.0, 1.0)
    hand = 2.0 * np.sin(2 * np.pi * 2.0 * t)
    x, pending = np.zeros(Ad.shape[0]), 0.0
    tau_L, error, omega_d, active = (np.zeros(t.size) for _ in range(4))
    schedule.reset(lo)
    for k in range(t.size):
        tau_L[k] = (Cd @ x)[0] + Dd[0, 1] * hand[k]
        error[k] = -commanded[k] * hand[k] - tau_L[k]          # e = tau_d - tau_L
        omega_d[k] = schedule.step(commanded[k], tau_L[k], error[k])
        active[k] = schedule.active
        applied, pending = np.clip(pending, -p.velocity_limit, p.velocity_limit), omega_d[k]
        x = Ad @ x + Bd @ np.array([applied, hand[k]])
    switched = np.flatnonzero(np.diff(active)) + 1
    jump = max(np.max(np.abs(np.diff(tau_L[max(i - 5, 1):i + 5]))) for i in switched)
    motion = np.max(np.abs(np.diff(tau_L)))
    print(f"{schedule.switches} switches at t = {', '.join(f'{t[i]:.3f}' for i in switched)} s; "
          f"largest torque change per sample near a switch {jump:.3g} Nm (the motion alone: up to "
          f"{motion:.3g} Nm); steady error after the ramp {np.max(np.abs(error[t > 3.5])):.3g} Nm")

    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True, layout="constrained")
    axes[0].plot(t, commanded / p.K_s, color="k", label="commanded $K_d / K_s$")
    axes[0].step(t, schedule.K_d[active.astype(int)] / p.K_s, where="post", color="tab:red",
                 label="active design")
    axes[0].set_ylabel("stiffness / $K_s$")
    axes[1].plot(t, -commanded * hand, "--", color="tab:blue", label=r"desired $\tau_d$")
    axes[1].plot(t, tau_L, color="tab:orange", lw=1.0, label=r"$\tau_L$")
    axes[1].plot(t, error, color="0.4", lw=0.8, label="error")
    axes[1].set_ylabel("torque (Nm)")
    axes[2].plot(t, omega_d, color="tab:green", lw=1.0, label=r"command $\omega_d$")
    axes[2].set_ylabel("velocity (rad/s)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        for i in switched:
            ax.axvline(t[i], color="tab:red", ls=":", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)

# %%
# What must hold
# --------------
# Every Pareto and family point designed (their bounds are feasible), each
# point of the map either designed or refused with its reason, every design
# of the schedule stable in the sampled loop, the schedule switched through
# the family, and the loop stayed bounded with the command inside the limit.
if __name__ == "__main__":
    assert not sweeps["pareto"].failed and not sweeps["family"].failed
    assert all(r["status"] == "ok" or r["error"] for r in sweeps["zwidth"].rows)
    assert all(c["stable"] for c in frozen)
    assert schedule.switches == len(schedule.K_d) - 1 and not schedule.fault
    assert np.all(np.isfinite(tau_L)) and np.max(np.abs(omega_d)) < p.velocity_limit
    workdir.cleanup()

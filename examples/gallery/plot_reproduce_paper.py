"""
Reproduce the paper: three stiffness cases by mixed H2/H∞ synthesis
====================================================================

Yu & Zou (2017) design an impedance controller for a cable-driven series
elastic actuator (SEA) by mixed H2/H∞ synthesis: the H∞ norm of the weighted
torque error ``W_e e`` is bounded by ``gamma_e`` (eq. 13) and the H2 norm of
the weighted motor effort ``W_u u`` by ``gamma_u`` (eq. 14). This example
rebuilds their platform (Table 1), designs their three stiffness cases
(K_d = 0.3, 0.6 and 0.9 K_s) at their bounds, and checks what they claim:

* each controller stabilizes the loop and meets both bounds, checked
  independently of the LMI solver;
* the rendered impedance follows the target in the hand's band;
* the torque tracks the desired torque on the paper's hand motion
  ``phi_L = 2 sin(2 pi 2 t)`` rad without exceeding the motor's velocity;
* the rendered impedance is passive below 5 Hz (the paper's *relaxed*
  passivity, Section 4.2).

It runs in a few seconds: each design is one LMI feasibility problem.
"""

# %%
# The platform of Table 1
# -----------------------
# :class:`~sea_impedance.SEAParameters` holds the velocity-sourced SEA of the
# paper's Fig. 3: the motor side (inertia ``J_A``, damping ``b_f``) under a PI
# velocity loop (``K_pv``, ``K_iv``), and the spring ``K_s`` to the handle.
# ``SEAParameters.paper()`` is Table 1.
import matplotlib.pyplot as plt
import numpy as np

import sea_impedance as si

params = si.SEAParameters.paper()
units = {"J_A": "kg m^2", "b_f": "Nm s/rad", "K_s": "Nm/rad", "K_pv": "Nm s/rad",
         "K_iv": "Nm/rad", "r": "m", "K_g": "", "velocity_limit": "rad/s"}
for name, value in params.to_dict().items():
    print(f"{name:>15} = {value:<8g} {units[name]}")

# %%
# The three stiffness cases and their designs
# -------------------------------------------
# ``si.PAPER_CASES`` holds the paper's cases with the numbers it reports. For
# each stiffness case the target is ``P_d = K_d`` (a pure spring), the weights
# are Table 1's (``si.Weights.paper``) and the bounds are the paper's. The
# paper's problem is *suboptimal*: any stabilizing controller that meets both
# bounds is a solution, which is what
# :func:`~sea_impedance.design_impedance_controller` returns when both bounds
# are given. The "verified" norms are recomputed from the closed loop
# (Hamiltonian iteration for H∞, a Gramian for H2), not read from the solver.
cases = [c for c in si.PAPER_CASES if c.is_stiffness]
designs = {}
for case in cases:
    target = case.target(params)
    weights = si.Weights.paper(params, target)
    design = si.design_impedance_controller(params, target, weights=weights,
                                            gamma_e=case.gamma_e, gamma_u=case.gamma_u)
    designs[case.name] = design
    print(f"{case.name}: K_d = {target.K_d:.5g} Nm/rad; gamma_e asked {case.gamma_e:g}, "
          f"verified {design.hinf_norm:.4g}; gamma_u asked {case.gamma_u:g}, verified "
          f"{design.h2_norm:.4g}; stable {design.stable}; controller order "
          f"{design.controller.nstates}")

# %%
# One design in full: what was asked, what the solver certified, what the
# independent check found, and its quality in physical units on the hand
# motion (the tracking error, the worst error over 0-5 Hz, the peak velocity
# command and the passivity margin).
print(designs["stiffness-0.6"].summary())

# %%
# Rendered impedance against the target
# -------------------------------------
# The impedance the hand feels is ``Z_a = tau_L / (-s phi_L)`` of the physical
# closed loop (paper eq. 4); the target is ``Z_d = K_d / s`` (eq. 7), a line
# of -20 dB/decade at -90 degrees. :func:`~sea_impedance.plot_impedance` draws
# each case, the 0-5 Hz band shaded and the +-90 degree passivity limits
# dotted. The paper's bounds buy a rough match only: inside the band the
# rendered impedance of the softest target is off by more than its own size
# (the paper's Fig. 6 shows the same error in time), the stiffest one is
# within some 15 %. The specification design of the next examples closes
# that gap.
fig, axes = plt.subplots(2, 3, figsize=(14, 7), sharex=True, layout="constrained")
for column, (name, design) in enumerate(designs.items()):
    response = si.impedance_response(design)
    si.plot_impedance(response, axes=(axes[0, column], axes[1, column]), title=name)
    in_band = response.frequency_hz <= 5.0
    at_2hz = np.argmin(np.abs(response.frequency_hz - 2.0))
    print(f"{name}: |Z_a - Z_d| / |Z_d| at 2 Hz {response.relative_error[at_2hz]:.3f}, "
          f"largest below 5 Hz {np.max(response.relative_error[in_band]):.3f}")
fig.suptitle("Rendered impedance $Z_a$ against the desired $Z_d$ (paper Fig. 7a)")

# %%
# The sensitivity against the performance weight (the paper's Fig. 5): the
# H∞ bound keeps the sensitivity ``S = e / e_open`` below
# ``gamma_e / |W_e e_open|``; :func:`~sea_impedance.plot_sensitivity` draws
# both, and ``1/|W_e|`` for the shape the weight asks for.
fig, axes = plt.subplots(1, 3, figsize=(14, 4), sharey=True, layout="constrained")
for ax, (name, design) in zip(axes, designs.items(), strict=True):
    si.plot_sensitivity(si.sensitivity_response(design), gamma_e=design.gamma_e, ax=ax,
                        title=name)

# %%
# Tracking on the paper's hand motion
# -----------------------------------
# :func:`~sea_impedance.simulate` runs the physical loop from rest for 40 s of
# ``phi_L = 2 sin(2 pi 2 t)`` rad (``si.Sinusoid()``, the paper's motion);
# its metrics are taken in steady state. The paper reports its own simulated
# worst error and peak velocity command (Section 4.1): ours are the same
# order and slightly smaller, since a suboptimal problem has many solutions
# and the LMI solver returns one of them.
simulations = {}
print(f"{'case':<15}{'max error (Nm) ours / paper':>30}{'max omega_d (rad/s) ours / paper':>36}"
      f"{'limit':>8}")
for case in cases:
    sim = si.simulate(designs[case.name], si.Sinusoid(), duration=40.0)
    simulations[case.name] = sim
    m = sim.metrics()
    print(f"{case.name:<15}{m.max_tracking_error:>16.4f} / {case.sim_max_error:<11.4f}"
          f"{m.max_velocity_command:>20.3f} / {case.sim_max_velocity:<13.4g}"
          f"{m.velocity_limit:>8g}")

# %%
# The last second of each run (the paper's Fig. 6), drawn by
# :func:`~sea_impedance.plot_simulation`: desired and actual torque with their
# difference, and the velocity command with the motor's velocity.
fig, axes = plt.subplots(3, 2, figsize=(13, 9), sharex=True, layout="constrained")
for row, (name, sim) in enumerate(simulations.items()):
    si.plot_simulation(sim, window_s=(39.0, 40.0), axes=(axes[row, 0], axes[row, 1]),
                       title=name, legend=row == 0)

# %%
# Band-limited passivity
# ----------------------
# A human can destabilize a non-passive device. The paper asks only for
# *relaxed* passivity: the phase of ``Z_a`` within +-90 degrees below 5 Hz,
# where a hand interacts. :func:`~sea_impedance.passivity` checks the whole
# grid and the band; the failing bands show where the full condition breaks.
# For the softer targets it fails above about 25 Hz, outside the band; that
# is what the relaxation buys, and why the specification design of the next
# examples makes passivity over a band an explicit requirement on every
# model of the actuator.
reports = {}
for name, design in designs.items():
    reports[name] = si.passivity(si.closed_loop_physical(design), f_max_hz=5.0)
    print(f"--- {name}\n{reports[name].summary()}")

# %%
# What must hold
# --------------
# Every design is stable, meets the paper's two bounds when verified
# independently of the solver, keeps the velocity command within the motor's
# limit on the paper's motion, and is passive below 5 Hz.
for case in cases:
    design, m = designs[case.name], simulations[case.name].metrics()
    assert design.stable and simulations[case.name].stable
    assert design.hinf_norm <= case.gamma_e and design.h2_norm <= case.gamma_u
    assert not m.velocity_limit_reached
    assert reports[case.name].relaxed_passive

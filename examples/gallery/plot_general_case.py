"""
The paper's general case: why it is ill posed, and what is done instead
=======================================================================

The paper's last case asks for stiffness, damping and inertia at once:
K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A. Its desired torque
``-P_d phi_L = -(M_d s^2 + B_d s + K_d) phi_L`` is improper, so the paper
shapes the hand motion with ``W_phi = (500 / (s + 500))^2`` and builds the
same generalized plant as for the stiffness cases (eq. 10). With its Table 1
weights that plant is ill posed: no controller can bring the weighted
error's H∞ norm below 17.25, whatever ``gamma_e`` is asked. This example
builds the plant, lets the package's diagnostics say which assumption fails
and why, and follows what the package does instead: roll ``W_e`` off above
the interaction band, which removes the floor, then design, simulate and
check passivity as for the other cases. The paper did not simulate this
case; it reports an experiment (worst error 0.0727 Nm, peak velocity
13.03 rad/s).
"""

# %%
# The full generalized plant
# --------------------------
# :func:`~sea_impedance.build_impedance_plant` builds eq. (10) in the
# ``[w; u] -> [z_inf; z_2; y]`` convention: the exogenous inputs are the hand
# motion ``phi_L``, a velocity disturbance ``d`` and a position noise ``n``;
# the H∞ output is the weighted torque error ``W_e e``, the H2 output the
# weighted motor effort ``W_u u``; the controller measures ``tau_L`` and ``e``
# and commands the motor velocity ``u = omega_d``.
import matplotlib.pyplot as plt
import numpy as np

import sea_impedance as si
from sea_impedance.report.figures import plot_weight_influence
from sea_impedance.synthesis.assumptions import check_stabilizable_detectable, hinf_floor
from sea_impedance.workflows.reproduce import GENERAL_CASE_GAMMA_U, design_general_case

params = si.PAPER_PLATFORM
case = si.paper_case("general")
target = case.target(params)
paper_weights = si.Weights.paper(params, target)
plant = si.build_impedance_plant(params, target, paper_weights)
blocks = plant.blocks()
print(f"target: K_d {target.K_d:.5g} Nm/rad, B_d {target.B_d:.4g} Nm s/rad, "
      f"M_d {target.M_d:.4g} kg m^2")
print(f"plant: {plant.sys.nstates} states; w: {plant.n_w}, u: {plant.n_u}, z_inf: {plant.n_zinf}, "
      f"z_2: {plant.n_z2}, y: {plant.n_y}")
np.set_printoptions(precision=5, suppress=False)
print("D (z_inf <- w)  =", blocks.Dinf_w)
print("D (z_inf <- u)  =", blocks.Dinf_u)
print("D (y <- w)      =", blocks.Dyw)

# %%
# Which assumption fails
# ----------------------
# The textbook assumptions of H∞ synthesis, checked one by one:
#
# * stabilizable from ``u`` and detectable from ``y``: it is (the check
#   raises :class:`~sea_impedance.AssumptionError` otherwise);
# * ``D (y <- w)`` of full row rank (every measurement is noisy): it is;
# * ``D (z_inf <- u)`` of full column rank (the control reaches the error
#   directly): it is zero, as in every SEA plant, since the motor reaches the
#   torque only through the strictly proper G1. The package handles such
#   singular plants (regularization), but it means the controller cannot
#   touch the error at infinite frequency;
# * so the closed loop's H∞ norm is at least ``|D (z_inf <- w)|`` (Parrott's
#   theorem): the *feedthrough floor*. Any ``gamma_e`` below it is infeasible
#   for every controller.
check_stabilizable_detectable(blocks)
print("stabilizable and detectable: yes")
print(f"rank D(y <- w) = {np.linalg.matrix_rank(blocks.Dyw)} of {plant.n_y}; "
      f"rank D(z_inf <- u) = {np.linalg.matrix_rank(blocks.Dinf_u)} of {plant.n_u}")
floor_any = hinf_floor(blocks.Dinf_w, blocks.Dinf_u, blocks.Dyw)
print(f"H-infinity floor from the feedthrough: {floor_any:.4g} (any controller)")

# %%
# :func:`~sea_impedance.feedthrough_floor` says where the floor comes from:
# the inertia term ``M_d s^2`` filtered by ``W_phi`` tends to
# ``M_d 500^2 = 17.25`` Nm/rad at high frequency, far above the hand's band,
# and ``W_e(inf) = 1/M = 1`` carries all of it to the error output.
floor = si.feedthrough_floor(params, target, paper_weights)
print(floor.explain())
print(f"M_d x 500^2 = {target.M_d * 500.0 ** 2:.4g} Nm/rad")

# %%
# The design asks the impossible, and says so: at the paper's
# ``gamma_u = 43.4`` and any ``gamma_e`` below the floor, the error names the
# floor and the fix. Pure H∞ synthesis (``gamma_e`` minimized, motor effort
# free) reaches the floor and no lower.
try:
    si.design_impedance_controller(params, target, weights=paper_weights, gamma_e=1.0,
                                   gamma_u=GENERAL_CASE_GAMMA_U)
except si.InfeasibleSpecificationError as error:
    refusal = error
    print(f"InfeasibleSpecificationError: {error}")
best = si.hinf_synthesis(plant)
print(f"pure H-infinity synthesis: verified norm {best.hinf_norm:.5g} >= floor {floor.floor:.5g}")

# %%
# Where the floor lives in frequency: the desired torque per radian of hand
# motion ``|P_d W_phi|`` against the paper's ``|W_e|`` and the rolled-off one,
# and their product, the weighted error of an actuator that does nothing
# (``tau_L = 0``). Only the band below about 5 Hz matters to the hand; the
# paper's weight keeps counting the error up to 500 rad/s and beyond.
frequency_hz = np.logspace(-2, 4, 600)
s = 2j * np.pi * frequency_hz
desired = np.abs(si.desired_torque_filter(target, paper_weights)(s))
rolled = si.roll_off_error_weight(paper_weights, cutoff_hz=2.0, order=2)
fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
ax.loglog(frequency_hz, desired, color="tab:blue", label=r"$|P_d W_\varphi|$ (Nm/rad)")
for weights, name, color in ((paper_weights, "paper's", "tab:red"),
                             (rolled, "rolled off at 2 Hz", "tab:green")):
    W_e = np.abs(weights.W_e(s))
    ax.loglog(frequency_hz, W_e, ls=":", color=color, label=fr"$|W_e|$, {name}")
    ax.loglog(frequency_hz, W_e * desired, color=color, label=fr"$|W_e P_d W_\varphi|$, {name}")
ax.axhline(floor.floor, color="0.4", ls="--", lw=0.8, label=f"floor {floor.floor:.4g}")
ax.axvspan(frequency_hz[0], 5.0, color="tab:green", alpha=0.08)
ax.set_xlabel("frequency (Hz)")
ax.set_ylim(1e-6, 1e3)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8, loc="lower left")

# %%
# The paper's Fig. 7b, drawn by the package: what ``W_phi`` does to the
# target. Below 5 Hz the filtered ``Z_2 = W_phi Z_d`` is the target; above,
# it bends down, and its phase leaves the passive +-90 degrees.
fig, (ax_mag, ax_ph) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, layout="constrained")
plot_weight_influence(target, paper_weights.W_phi, axes=(ax_mag, ax_ph),
                      title=r"influence of $W_\varphi$ on $Z_d$ (paper Fig. 7b)")

# %%
# What the package does instead
# -----------------------------
# :func:`~sea_impedance.workflows.reproduce.design_general_case` multiplies
# ``W_e`` by a second-order low-pass (:func:`~sea_impedance.roll_off_error_weight`),
# which makes it strictly proper: the floor is gone and the H∞ norm measures
# the error where the hand is. With ``gamma_u`` the paper's most permissive
# (43.4), it minimizes the H∞ norm, simulates the paper's hand motion and
# keeps the cutoff with the smallest error within the velocity limit.
# ``make reproduce`` sweeps 2, 3, 5 and 8 Hz and keeps 2 Hz; each cutoff
# costs a singular LMI design of about 40 s, so this example designs that
# cutoff alone.
print(f"floor with W_e rolled off at 2 Hz: {si.feedthrough_floor(params, target, rolled).floor:g}")
general = design_general_case(params, cutoffs_hz=(2.0,), progress=print)
design = general.result
print(design.summary())

# %%
# The design on the paper's hand motion
# -------------------------------------
# 40 s of ``2 sin(2 pi 2 t)`` rad, and relaxed passivity below 5 Hz, as for
# the stiffness cases; the paper reports its experiment for this case. The
# design's own metrics come from the loop's frequency response; a time
# simulation agrees once its step resolves ``W_phi``'s 500 rad/s poles: at
# the default 1 ms it reads the peak error about 1 % low, at 0.1 ms it
# agrees to 0.01 %.
sim = si.simulate(design, si.Sinusoid(), duration=40.0, dt=1e-4)
m = sim.metrics()
coarse = si.simulate(design, si.Sinusoid(), duration=40.0).metrics()
report = si.passivity(si.closed_loop_physical(design), f_max_hz=5.0)
print(f"max |e|: metrics {design.metrics.tracking_error_Nm:.5f} Nm, simulated at 0.1 ms "
      f"{m.max_tracking_error:.5f} Nm, at 1 ms {coarse.max_tracking_error:.5f} Nm "
      f"(paper, experiment: {case.exp_max_error} Nm)")
print(f"max |omega_d| {m.max_velocity_command:.3f} rad/s (paper, experiment: "
      f"{case.exp_max_velocity} rad/s; limit {params.velocity_limit:g} rad/s)")
print(report.summary())
fig, axes = plt.subplots(2, 2, figsize=(13, 7), layout="constrained")
si.plot_impedance(si.impedance_response(design), axes=(axes[0, 0], axes[1, 0]),
                  title="rendered $Z_a$ against $Z_d$, general case")
si.plot_simulation(sim, window_s=(38.0, 40.0), axes=(axes[0, 1], axes[1, 1]),
                   title="the last 2 s of the paper's hand motion")

# %%
# What must hold
# --------------
# With the paper's weights the floor is the inertia term's feedthrough and
# the design is refused for naming it; rolled off, the floor is zero and the
# design is stable, within the velocity limit and passive below 5 Hz.
assert floor.floor == floor_any and best.hinf_norm >= floor.floor * (1 - 1e-9)
assert refusal.best_achievable >= floor.floor * (1 - 1e-9)
assert si.feedthrough_floor(params, target, general.weights).floor == 0.0
assert design.stable and sim.stable and not m.velocity_limit_reached
assert report.relaxed_passive

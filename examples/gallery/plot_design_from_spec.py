"""
Design for your own actuator from a specification
=================================================

The paper's weights and bounds belong to its platform. For another
actuator, say what the controller must do in physical units, and how well
the actuator is known, and let :func:`~sea_impedance.design_for_spec` find
the most accurate controller that meets all of it on every model of the
actuator. This example does that for the made-up actuator of
``examples/standin_sea.toml`` (a lighter motor side, a softer spring, a
stiffer velocity loop and a 30 rad/s motor), then checks what a user must
check before trusting a controller on hardware:

* stability and passivity on models of the actuator the design never saw;
* the velocity limit, on the motion it was designed for;
* the loop rate, with the computation delay of a real-time target;
* stability when a human hand holds the handle, which the specification
  does not cover: on this actuator it fails for the lightest grips.
"""

# %%
# The actuator, the target and the specification
# -----------------------------------------------
# The actuator is written in code here, with the numbers of
# ``examples/standin_sea.toml`` (``si.SEAParameters.from_toml`` reads such a
# file). The target is a spring of half the SEA's stiffness with the motor's
# own damping: ``P_d = B_d s + K_d``.
import matplotlib.pyplot as plt
import numpy as np

import sea_impedance as si
from sea_impedance.analysis import desired_impedance
from sea_impedance.deploy import minimum_rate_hz, sampled_data_check

params = si.SEAParameters(J_A=4.2e-4, b_f=0.003, K_s=0.031, K_pv=0.06, K_iv=2.0,
                          r=0.00725, K_g=14.0, velocity_limit=30.0)
target = si.ImpedanceTarget(K_d=0.5 * params.K_s, B_d=params.b_f)
print(params)
print(target)

# %%
# The specification, field by field:
#
# * the hand moves over 0.1-3 Hz (a 1/f multisine of 10 lines whose
#   amplitudes sum to the default ``2 rad x 30 / 44``, the paper's share of
#   the velocity limit); the design minimizes its worst RMS error;
# * the velocity command may not exceed 20 rad/s on that motion (headroom
#   below the motor's 30 rad/s);
# * passive over 0.1-5 Hz on every model, with 2 degrees to spare;
# * +-10 % on ``J_A``, ``b_f`` and ``K_s`` (the drive's gains ``K_pv`` and
#   ``K_iv`` are known from its datasheet);
# * a 1 kHz loop whose command is applied one sample late;
# * verified on 24 random models beside the 8 vertices of the box.
#
# Every other field (``|S| <= 2``, the gain bound above 20 Hz) keeps the
# default that :meth:`~sea_impedance.ImpedanceSpec.for_actuator` derives from
# this actuator.
spec = si.ImpedanceSpec.for_actuator(
    params,
    motion_band_hz=(0.1, 3.0),
    max_velocity_rad_s=20.0,
    passivity_band_hz=(0.1, 5.0),
    passivity_margin_deg=2.0,
    uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "b_f", "K_s")),
    rate_hz=1000.0,
    computation_delay=True,
    verification_samples=24,
)
print(f"hand-motion amplitude {spec.amplitude_rad:.4g} rad over {spec.motion_band_hz} Hz; "
      f"controller gain <= {spec.max_controller_gain:.4g} (rad/s)/Nm above "
      f"{spec.gain_band_hz:g} Hz")

# %%
# Design
# ------
# The design chooses its numbers on the nominal actuator, the vertices and a
# few random models (17 here), then verifies the controller on the 24 random
# models of the spec, in continuous time and in the sampled-data loop; a
# failed check would tighten the margins and design again. ``progress=print``
# shows its stages. It takes about 20 s.
design = si.design_for_spec(params, target, spec, progress=print)
print(design.summary())

# %%
# Stability and passivity on models the design never saw
# ------------------------------------------------------
# The design's own verification used the spec's seed. Check it again on 64
# fresh models drawn with another seed (plus the nominal and the 8
# vertices), at 1 kHz with the delay and in continuous time. The margin
# asked is met with room: the worst is at the band's low edge, where the
# target's own damping sets it.
report = si.robust_analysis(design, spec=spec, samples=64, seed=2024)
print(report.summary())
worst_margin, worst_margin_model = report.worst("passivity_margin_deg")
z_d = desired_impedance(target, np.array([2 * np.pi * spec.passivity_band_hz[0]]))[0]
print(f"the target Z_d = B_d + K_d / s itself keeps {90 - abs(np.degrees(np.angle(z_d))):.2f} deg "
      f"at {spec.passivity_band_hz[0]:g} Hz (its damping against its stiffness)")
print(f"worst passivity margin {worst_margin:.3f} deg (asked {spec.passivity_margin_deg:g} deg), "
      f"on a {worst_margin_model.kind} model")

# %%
# The rendered impedance of every one of those models, as an envelope around
# the nominal curve (:func:`~sea_impedance.impedance_envelope`), in the
# sampled-data loop at 1 kHz with the delay: inside the shaded passivity band
# the phase stays within the dotted +-90 degrees.
envelope = si.impedance_envelope(design, spec=spec, samples=64, seed=2024, sampled=True)
fig, (ax_mag, ax_ph) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, layout="constrained")
envelope.plot(axes=(ax_mag, ax_ph), title="rendered impedance over the uncertainty, 1 kHz")
magnitude_width_db, phase_width_deg = envelope.width(spec.passivity_band_hz)
print(f"{envelope.label}: spread over 0.1-5 Hz {magnitude_width_db:.2f} dB, "
      f"{phase_width_deg:.2f} deg")

# %%
# The figures of every model, continuous and sampled: the RMS error on the
# hand motion against the passivity margin. The vertices bound the spread.
fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
for kind, marker in (("nominal", "*"), ("vertex", "s"), ("random", ".")):
    models = [m for m in report.models if m.kind == kind]
    ax.scatter([1e3 * m.worst("motion_error_Nm") for m in models],
               [m.worst("passivity_margin_deg") for m in models], marker=marker, s=60,
               label=kind)
ax.axhline(spec.passivity_margin_deg, color="tab:red", ls=":", label="margin asked")
ax.set_xlabel("RMS error on the 0.1-3 Hz hand motion (mNm), worse of continuous and sampled")
ax.set_ylabel("passivity margin over 0.1-5 Hz (deg)")
ax.grid(alpha=0.3)
ax.legend()

# %%
# The velocity limit
# ------------------
# The cap holds on the nominal actuator and the motor's limit on every
# model, for the motion in the spec. A time simulation on the model that asks
# most, with the command saturated at the motor's limit
# (``nonlinear=True``), shows the command stays clear of it. The 2 Hz tone at
# the full amplitude is not the motion specified: its peak velocity (in the
# summary above) may exceed the cap, and a user whose hand moves that way
# should put it in the spec.
peak, fastest = report.worst("motion_velocity_rad_s")
print(f"peak velocity command on the motion: at most {peak:.3f} rad/s over the models "
      f"(cap {spec.max_velocity_rad_s:g} rad/s on the nominal, motor limit "
      f"{params.velocity_limit:g} rad/s on every model)")
sim = si.simulate(design, spec.motion(), duration=30.0, params=fastest.params, nonlinear=True)
steady = sim.t >= 10.0
m = sim.metrics(settle=10.0)
print(f"simulated on that model after 10 s: max |omega_d| {m.max_velocity_command:.3f} rad/s, "
      f"RMS error {m.rms_tracking_error:.3g} Nm of {np.sqrt(np.mean(sim.tau_d[steady] ** 2)):.3g} "
      f"Nm RMS desired torque; saturated samples {int(sim.saturated[steady].sum())} "
      f"(and {int(sim.saturated[~steady].sum())} in the start from rest, where the hand is "
      "already moving)")
fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
si.plot_simulation(sim, window_s=(20.0, 30.0), axes=axes,
                   title="the 0.1-3 Hz hand motion on the model that asks most velocity")

# %%
# The loop rate and its delay
# ---------------------------
# The controller's fastest pole sets the lowest rate the package will
# discretize it at (:func:`~sea_impedance.deploy.minimum_rate_hz`), and
# :func:`~sea_impedance.loop_rate_needed` the lowest common rate at which the
# sampled loop keeps what the continuous design does. The exact sampled-data
# loop (:func:`~sea_impedance.deploy.sampled_data_check`: zero-order hold on
# the command, the Tustin controller, one sample of delay) is then compared
# with the continuous one on the 2 Hz tone.
print(f"discretizable from {minimum_rate_hz(design.controller):.0f} Hz; "
      f"loop rate needed {si.loop_rate_needed(design, spec):g} Hz")
check = sampled_data_check(design, spec.rate_hz, computation_delay=True,
                           hand_amplitude=spec.amplitude_rad, hand_frequency_hz=2.0)
print(check.summary())

# %%
# With a hand on the handle
# -------------------------
# Passivity at every frequency would promise stability against any passive
# environment (Colgate & Hogan 1988); passivity over a band promises nothing
# outside it. :func:`~sea_impedance.coupled_stability` checks the coupled loop
# directly, against a literature range of human-hand impedances (mass,
# damping, stiffness) reflected to this joint through the cable radius
# ``r``, on the nominal model, the vertices and 8 random models, continuous
# and sampled.
coupled = si.coupled_stability(design, si.human_limb_range("hand", params), spec=spec,
                               samples=8)
print(coupled.summary())
failing = sorted({(c.limb.M_h, c.limb.B_h, c.limb.K_h) for c in coupled.unstable})
print(f"{len(failing)} of 27 hands make some model unstable:")
for M_h, B_h, K_h in failing:
    print(f"  M_h {M_h:.3g} kg m^2, B_h {B_h:.3g} Nm s/rad, K_h {K_h:.3g} Nm/rad")
print(si.passivity(si.closed_loop_physical(design), f_max_hz=5.0).summary())

# %%
# This is what the check is for. The design is passive where it was asked
# to be, but not everywhere: the full passivity check of the nominal loop
# (last lines above) fails over a band of some 24-170 Hz, and the lightest
# hands of the range (the smallest reflected inertia ``M_h``, at any of its
# damping and stiffness) couple to it there. Asking for passivity up to
# 200 Hz is refused as infeasible by ``design_for_spec`` on this actuator
# (the spring's phase is already at -90 degrees there). On hardware, a
# handle with more inertia or physical damping is the remedy; the
# specification has no field for coupled stability, so it is checked here,
# after the design.

# %%
# What must hold
# --------------
# The design met its specification on models it did not use: stable and
# passive over the band with the margin asked, within the cap and the
# motor's limit on the motion specified, and stable at the loop rate with
# its delay.
assert design.metrics.robust["all_stable"] and design.metrics.robust["all_passive"]
assert report.all_stable and report.all_passive
assert worst_margin >= spec.passivity_margin_deg
assert report.nominal.worst("motion_velocity_rad_s") <= spec.max_velocity_rad_s
assert peak <= params.velocity_limit and not sim.saturated[steady].any()
assert check.stable and np.isfinite(si.loop_rate_needed(design, spec))

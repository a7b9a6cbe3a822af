"""
The specification design against the controllers engineers use today
=====================================================================

Before adopting a synthesized controller, compare it with what a
practitioner would write instead. :func:`~sea_impedance.workflows.compare.compare_controllers`
designs, for one actuator, target and specification:

* the paper's mixed H2/H∞ controller;
* three baselines (:mod:`sea_impedance.design.baselines`): a PI torque
  cascade with kinematic feedforward, the PI cascade with the gains of a
  passivity rule for the velocity-sourced SEA, and disturbance-observer (DOB)
  torque control, each with a practitioner's gains and again tuned for the
  same specification (:func:`~sea_impedance.design.tuning.tune_baseline`);
* the specification design (:func:`~sea_impedance.design_for_spec`);
* the limit: the best feedforward any controller with the specification
  design's feedback could have;

and judges them all on the same models of the actuator, continuous and
sampled at the loop rate. The case is the paper's K_d = 0.6 K_s with its
simulated peak velocity (9.811 rad/s) as the cap, a broadband hand motion
over 0.1-5 Hz, +-10 % on ``J_A`` and ``K_s``, and 1 kHz with one sample of
delay. It takes about a minute: the tuning and the specification design
dominate.
"""

# %%
# The comparison
# --------------
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import sea_impedance as si
from sea_impedance.report.plots import bode
from sea_impedance.workflows.compare import compare_controllers

params = si.PAPER_PLATFORM
target = si.ImpedanceTarget.stiffness(0.6, params)
spec = si.ImpedanceSpec.for_actuator(
    params,
    motion_band_hz=(0.1, 5.0),
    max_velocity_rad_s=9.811,
    uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
    verification_samples=8,
)
workdir = tempfile.TemporaryDirectory()
out = Path(workdir.name) / "compare"
rows = compare_controllers(params, target, spec, out_dir=out, progress=print)

# %%
# The table
# ---------
# Worst case over the 13 models (nominal, the 4 vertices, 8 random), the
# worse of continuous and sampled: the RMS tracking error on the broadband
# hand motion (in Nm and in % of its RMS desired torque), the peak velocity
# command on it, and the passivity margin over 0.1-5 Hz (negative: not
# passive on some model, marked ✗). The cap holds on the nominal actuator
# (the motor's own 44 rad/s on every model), so the nominal peak on the
# motion is computed too, from each saved design
# (:func:`~sea_impedance.robust_analysis` without uncertainty), and a
# controller above the cap is marked ↑. The last column is the lowest common
# loop rate that keeps each controller's continuous-time figures
# (:func:`~sea_impedance.loop_rate_needed`).
nominal_peak = {}
for r in rows:
    if r.design:
        nominal = si.robust_analysis(si.load_design(r.design), si.ParameterUncertainty(),
                                     spec=spec, samples=0).nominal
        nominal_peak[r.controller] = nominal.worst("motion_velocity_rad_s")
print(f"{'controller':<52}{'RMS error (Nm)':>15}{'%':>7}{'peak ω_d nominal / worst':>26}"
      f"{'margin (deg)':>14}{'rate (Hz)':>11}")
for r in rows:
    if r.kind == "limit":
        continue
    peak = nominal_peak[r.controller]
    marks = ("" if r.all_passive else " ✗") + (" ↑" if peak > spec.max_velocity_rad_s else "")
    print(f"{r.controller + marks:<52}{r.worst_motion_error_Nm:>15.3g}"
          f"{r.worst_motion_error_percent:>7.2f}{peak:>16.3f} / {r.worst_model_velocity_rad_s:<7.3f}"
          f"{r.worst_passivity_margin_deg:>14.3f}{r.loop_rate_hz:>11g}")
limit = next(r for r in rows if r.kind == "limit")
spec_row = next(r for r in rows if r.kind == "synthesis")
print(f"2 Hz tone, worst model: specification design {spec_row.worst_model_error_Nm:.3g} Nm, "
      f"best feedforward for its feedback {limit.worst_model_error_Nm:.3g} Nm")

# %%
# Reading it: with the practitioner's gains the feedforward cascade is the
# most accurate baseline but is not passive on the models (its feedforward
# costs phase when the actuator is not the one it inverts), and the DOB is
# neither accurate nor passive. Tuned to meet the same specification, the
# three baselines settle at the same error: the tuning turns the feedforward
# and the DOB's Q filter down until they are a plain cascade, since that is
# what stays passive over the box. The specification design keeps a model
# inversion and a loop-shaped feedback and is several times more accurate
# on every model, at the price of a higher order and a 1 kHz loop.
tuned = [r for r in rows if r.controller.endswith("tuned for the spec")]
best_tuned = min(r.worst_motion_error_Nm for r in tuned)
print(f"best tuned baseline {best_tuned:.3g} Nm, specification design "
      f"{spec_row.worst_motion_error_Nm:.3g} Nm: {best_tuned / spec_row.worst_motion_error_Nm:.1f}x")
for r in tuned:
    print(f"{r.controller}: {r.note}")

# %%
# The rendered impedance of every controller
# ------------------------------------------
# Each controller's design was saved as JSON next to ``compare.csv``; loaded
# back with :func:`~sea_impedance.load_design` (which verifies it again), its
# rendered impedance on the nominal actuator is drawn against ``Z_d`` by the
# package's Bode helper, the 0-5 Hz band shaded.
frequency_hz = np.logspace(-1, 2, 400)
curves = []
for r in rows:
    if not r.design:
        continue
    response = si.impedance_response(si.load_design(r.design), frequency_hz=frequency_hz)
    if not curves:
        curves.append(("desired $Z_d$", response.Z_d, {"ls": "--", "lw": 2.0, "color": "k"}))
    style = {"lw": 2.2, "color": "tab:red"} if r.kind == "synthesis" else {"lw": 1.0}
    curves.append((r.controller, response.Z, style))
fig, (ax_mag, ax_ph) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True, layout="constrained")
bode(ax_mag, ax_ph, frequency_hz, curves, (0.0, 5.0))
ax_mag.legend(fontsize=7, ncol=2, loc="lower left")
ax_mag.set_title("rendered impedance on the nominal actuator, K_d = 0.6 K_s")

# %%
# The three figures of the table side by side (the hatched bars are not
# passive on every model).
shown = [r for r in rows if r.kind != "limit"]
names = [r.controller.replace(", tuned for the spec", ", tuned") for r in shown]
fig, axes = plt.subplots(1, 3, figsize=(13, 5.5), sharey=True, layout="constrained")
for ax, (field, label) in zip(axes, [
        ("worst_motion_error_Nm", "worst RMS error on the motion (Nm)"),
        ("worst_model_velocity_rad_s", "worst peak velocity command on the motion (rad/s)"),
        ("worst_passivity_margin_deg", "worst passivity margin 0.1-5 Hz (deg)")], strict=True):
    values = [getattr(r, field) for r in shown]
    bars = ax.barh(names, values, color=["tab:red" if r.kind == "synthesis" else "tab:gray"
                                         for r in shown])
    for bar, r in zip(bars, shown, strict=True):
        if not r.all_passive:
            bar.set_hatch("//")
    ax.set_xlabel(label)
    ax.grid(axis="x", alpha=0.3)
axes[1].axvline(spec.max_velocity_rad_s, color="tab:red", ls=":",
                label="cap (nominal actuator)")
axes[1].legend()
axes[2].axvline(0.0, color="k", lw=0.8)
axes[0].invert_yaxis()

# %%
# What must hold
# --------------
# Every controller was made and judged; the specification design meets its
# specification on every model (stable, passive over the band, within the
# cap on the nominal actuator and the motor's limit on every model), and no
# controller with its feedback can beat the limit's 2 Hz error.
assert all(np.isfinite(r.worst_model_error_Nm) for r in rows)
assert spec_row.all_stable and spec_row.all_passive
assert nominal_peak[spec_row.controller] <= spec.max_velocity_rad_s
assert spec_row.worst_model_velocity_rad_s <= params.velocity_limit
assert spec_row.worst_model_error_Nm >= limit.worst_model_error_Nm
workdir.cleanup()

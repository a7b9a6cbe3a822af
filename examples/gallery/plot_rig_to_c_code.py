"""
From rig logs to C code: identify, design, export, compile
==========================================================

The whole path from an actuator on the bench to a controller on its
real-time target:

1. excite the actuator with a velocity command and log what it does (here
   the package's hardware stand-in plays the rig: Coulomb friction, a
   one-sample delay, encoder quantization and noise, none of which the
   identification is told);
2. identify the paper's model (G1, G2) from the log, with 95 % intervals;
3. design for every actuator in those intervals;
4. discretize at the loop rate and export dependency-free C99;
5. compile the C code with the system compiler and check, step by step,
   that it computes what the Python runtime computes.

Every file goes to a temporary directory.
"""

# %%
# The rig and the experiment
# --------------------------
# The truth is the actuator of ``examples/standin_sea.toml``; the user knows
# the drive's velocity-loop gains, the cable radius, the gear ratio and the
# velocity limit (``known``), and has a rough guess of the rest, used only to
# keep the excitation under the velocity limit. The excitation is 20 s of a
# low-crest-factor multisine over 0.1-40 Hz at 1 kHz
# (:func:`~sea_impedance.identify.excitation`), peaking at 25 % of the
# velocity limit, played with the link clamped.
import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import sea_impedance as si
from sea_impedance.deploy import (
    DiscreteImpedanceController,
    discretize,
    export_c,
    simulate_hardware,
    simulate_open_loop,
)
from sea_impedance.identify import RigLog, excitation, identify, read_log
from sea_impedance.identify.report import write_report

truth = si.SEAParameters(J_A=4.2e-4, b_f=0.003, K_s=0.031, K_pv=0.06, K_iv=2.0,
                         r=0.00725, K_g=14.0, velocity_limit=30.0)
known = {"K_pv": 0.06, "K_iv": 2.0, "r": 0.00725, "K_g": 14.0, "velocity_limit": 30.0}
guess = si.SEAParameters.paper().replace(**known)

workdir = tempfile.TemporaryDirectory()
tmp = Path(workdir.name)
command = excitation("multisine", band_hz=(0.1, 40.0), duration=20.0, rate_hz=1000.0,
                     params=guess)
command.to_csv(tmp / "excite.csv")
print(f"excitation: {command.t.size} samples, {len(command.lines_hz)} lines, peak "
      f"{command.amplitude:.3g} rad/s, crest factor {command.crest_factor:.2f}")

# %%
# The stand-in plays the command (:func:`~sea_impedance.deploy.simulate_open_loop`)
# and its sensors are read (``measured``): the log holds ``t``, ``omega_d``,
# ``tau_L`` (from the quantized spring deflection) and the motor position
# ``phi_A``, written as the CSV a rig would write and read back with the
# checks a real log gets (:func:`~sea_impedance.identify.read_log`: units,
# sampling, saturation, NaN rows).
played = simulate_open_loop(truth, np.loadtxt(tmp / "excite.csv", delimiter=",",
                                              skiprows=1)[:, 1], 1000.0)
columns = played.measured(seed=1)
RigLog.from_arrays(columns["t"], columns["omega_d"], columns["tau_L"],
                   phi_A=columns["phi_A"]).to_csv(tmp / "log.csv")
log = read_log(tmp / "log.csv", velocity_limit=known["velocity_limit"])
print(f"log.csv: {log.t.size} samples at {log.rate_hz:g} Hz, columns {', '.join(log.columns)}")

# %%
# Identification
# --------------
# :func:`~sea_impedance.identify.identify` fits ``J_A``, ``b_f`` and ``K_s``
# (the others are known) by output error on the sampled model, with the delay
# and a Coulomb friction estimated too; the last 20 % of the log is held out.
# Its stages are printed as they start.
result = identify(log, known, progress=print)
for name in result.estimated:
    lo, hi = result.interval(name)
    print(f"{name:>4} = {getattr(result.params, name):.6g}  95 % [{lo:.6g}, {hi:.6g}]  "
          f"(+-{100 * result.half_width[name]:.2f} %); truth {getattr(truth, name):g}")
print(f"delay {result.delay_samples} sample(s); Coulomb friction {result.coulomb_friction:.4g} Nm "
      f"(truth {0.01:g}); held-out fit "
      + ", ".join(f"{c} {v:.2f} %" for c, v in result.fit_percent.items()))

# %%
# The report compares the data with the fitted model: the Welch estimate of
# ``tau_L / omega_d`` with its coherence, against the model's response.
# :func:`~sea_impedance.identify.report.write_report` writes it as PNG files
# and an HTML page; its Bode figure is shown here.
written = write_report(log, result, tmp / "ident")
image = plt.imread(next(p for p in written if p.name == "bode.png"))
fig = plt.figure(figsize=(image.shape[1] / 100, image.shape[0] / 100))
fig.add_axes((0, 0, 1, 1)).imshow(image)
fig.axes[0].set_axis_off()

# %%
# Design for what was measured
# ----------------------------
# The identification writes a parameter file whose ``[uncertainty]`` table
# holds the 95 % intervals. Read back, it is the actuator and the uncertainty
# box of a specification design (the defaults this actuator implies: a 0.1-5
# Hz hand motion of ``2 rad x 30 / 44``, passive 0.1-5 Hz, 1 kHz with one
# sample of delay), here for a spring of 0.6 K_s.
parameter_file = result.to_toml(tmp / "my_sea.toml", source="log.csv")
params = si.SEAParameters.from_toml(parameter_file)
uncertainty = si.ParameterUncertainty.from_toml(parameter_file)
print(parameter_file.read_text())
spec = si.ImpedanceSpec.for_actuator(params, uncertainty=uncertainty, verification_samples=16)
design = si.design_for_spec(params, si.ImpedanceTarget.stiffness(0.6, params), spec,
                            progress=print)
robust = design.metrics.robust
print(f"verified on {robust['models']} models: all stable {robust['all_stable']}, all passive "
      f"{robust['all_passive']}; worst RMS error on the hand motion "
      f"{robust['worst_motion_rms_error_Nm']:.3g} Nm ({robust['worst_motion_error_percent']:.2f} %"
      f" of the RMS desired torque)")

# %%
# The intervals are this narrow because the stand-in's sensors are good and
# the model class holds it; they say nothing about effects outside the class
# (Stribeck friction, backlash, cable dynamics). The next check does: the
# design, discretized at 1 kHz (Tustin) with the runtime's saturation and
# anti-windup, runs against the *true* stand-in (friction, delay,
# quantization, noise) on the hand's 2 Hz tone.
discrete = discretize(design, 1000.0, velocity_limit=params.velocity_limit)
runtime = DiscreteImpedanceController(discrete)
hand = si.Sinusoid(amplitude_rad=spec.amplitude_rad, frequency_hz=2.0)
run = simulate_hardware(runtime, truth, design.target, hand, 10.0, seed=3)
steady = run.t >= 5.0
print(f"on the stand-in: max |e| {np.max(np.abs(run.error_true[steady])):.4g} Nm of "
      f"{np.max(np.abs(run.tau_d[steady])):.4g} Nm desired, max |omega_d| "
      f"{np.max(np.abs(run.omega_d[steady])):.4g} rad/s, fault {bool(run.fault.any())}")

# %%
# Export to C and compile
# -----------------------
# :func:`~sea_impedance.deploy.export_c` writes ``sea_controller.h`` and
# ``sea_controller.c``: the same straight-line step as the Python runtime,
# every coefficient printed so that it reads back as the same double, no
# allocation, no global state. A small driver replays the stand-in run's
# measured inputs (``tau_L`` and ``e``, with their noise and quantization)
# through ``sea_controller_step`` and prints each command.
exported = export_c(runtime, tmp / "build",
                    description="K_d = 0.6 K_s for the actuator identified from log.csv")
print(f"wrote {exported.header.name} and {exported.source.name} ({exported.nstates} states)")
print("\n".join(exported.header.read_text().splitlines()[:12]))

driver = r"""
#include <stdio.h>
#include "sea_controller.h"

int main(void)
{
    sea_controller_state s;
    double tau_L, e;
    sea_controller_init(&s);
    while (scanf("%lf %lf", &tau_L, &e) == 2) {
        printf("%.17g\n", sea_controller_step(&s, tau_L, e));
    }
    return sea_controller_fault(&s);
}
"""
(tmp / "build" / "driver.c").write_text(driver)
steps = 3000
inputs = np.column_stack([run.tau_L_measured[:steps], run.error[:steps]])
runtime.reset()
python_out = np.array([runtime.step(tau_L, e) for tau_L, e in inputs])

compiler = shutil.which("cc") or shutil.which("gcc")
c_out = None
if compiler is None:
    print("no C compiler (cc or gcc) found on PATH: the compile step is skipped")
else:
    exe = tmp / "build" / "driver"
    build = subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
                            "-pedantic", "-o", str(exe), str(tmp / "build" / "driver.c"),
                            str(exported.source), "-lm"], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    text = "\n".join(f"{tau_L:.17g} {e:.17g}" for tau_L, e in inputs) + "\n"
    ran = subprocess.run([str(exe)], input=text, capture_output=True, text=True, timeout=60)
    assert ran.returncode == 0, ran.stderr
    c_out = np.array([float(line) for line in ran.stdout.split()])
    difference = np.max(np.abs(c_out - python_out))
    print(f"compiled with {Path(compiler).name}; {steps} steps: largest |C - Python| "
          f"{difference:.3g} rad/s, on commands up to {np.max(np.abs(python_out)):.3g} rad/s; "
          f"identical in {np.mean(c_out == python_out):.1%} of the steps")

# %%
# The Python runtime's commands during the first three seconds of the run,
# and the compiled step's difference from them, sample by sample.
fig, (ax_cmd, ax_diff) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
t = run.t[:steps]
ax_cmd.plot(t, python_out, color="tab:green", lw=1.0, label=r"Python runtime $\omega_d$")
ax_cmd.plot(t, run.omega_d[:steps], color="k", ls=":", lw=1.0,
            label=r"$\omega_d$ of the stand-in run")
ax_cmd.set_ylabel("velocity command (rad/s)")
ax_cmd.legend(loc="upper right")
if c_out is not None:
    ax_diff.plot(t, c_out - python_out, color="tab:purple", lw=0.8)
    ax_diff.set_ylabel("C - Python (rad/s)")
else:
    ax_diff.text(0.5, 0.5, "no C compiler found", ha="center", transform=ax_diff.transAxes)
ax_diff.set_xlabel("time (s)")
for ax in (ax_cmd, ax_diff):
    ax.grid(alpha=0.3)

# %%
# What must hold
# --------------
# The identification found the stand-in's one-sample delay, the design is
# stable and passive on every model of the identified box, the runtime never
# faulted on the stand-in, and the compiled C step computes the Python
# runtime's commands to rounding (here: bit for bit).
assert result.delay_samples == 1
assert robust["all_stable"] and robust["all_passive"]
assert not run.fault.any()
assert np.allclose(python_out, run.omega_d[:steps], rtol=0, atol=1e-12)
if c_out is not None:
    assert c_out.shape == python_out.shape
    assert np.allclose(c_out, python_out, rtol=1e-12, atol=1e-12)
workdir.cleanup()

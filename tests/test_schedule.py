"""Gain-scheduled impedance: a K_d ramp and a K_d step during the paper's hand motion.

The loop here is written out from the SEA's equations (Yu and Zou 2017, Fig. 3: the PI
velocity loop, the motor inertia, the spring), integrated by RK4 between samples, with the
hand motion 2 sin(2 pi 2 t) rad, the desired torque -K_d(t) phi_L computed from the
commanded stiffness, one sample of computation delay and the motor's velocity limit.
The exported C schedule is compiled with -std=c99 -Wall -Wextra -Werror and matched against
the Python step on the same inputs.
"""

from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.deploy.export_schedule import export_schedule_c
from sea_impedance.deploy.runtime import DiscreteImpedanceController
from sea_impedance.deploy.schedule import ScheduledImpedanceController
from sea_impedance.errors import InvalidParameterError
from sea_impedance.workflows.sweep import schedule_from_sweep

P = si.PAPER_PLATFORM
RATE = 1000.0
FRACTIONS = (0.5, 0.6, 0.7)
CC = shutil.which("cc")
#: The largest |tau_L[k+1] - tau_L[k]| within 5 samples of a switch, Nm (measured here; the
#: hand motion alone changes the torque by up to about 1.2e-3 Nm per sample at 0.5-0.7 K_s).
PINNED_TAU_JUMP = {"ramp": 1.877e-4, "step": 6.449e-4}


@pytest.fixture(scope="module")
def family():
    return [si.design_impedance_controller(P, si.ImpedanceTarget.stiffness(f, P),
                                           gamma_e=0.05, gamma_u=30.0) for f in FRACTIONS]


@pytest.fixture(scope="module")
def schedule(family):
    return ScheduledImpedanceController(family[::-1], RATE)     # any order: sorted by K_d


def _loop(step, kd_of_t, duration=4.0, substeps=20):
    """The sampled loop around the SEA written out here; returns t, K_d, tau_L, e, omega_d."""
    J, b, Ks, Kp, Ki, vmax = P.J_A, P.b_f, P.K_s, P.K_pv, P.K_iv, P.velocity_limit
    dt = 1.0 / RATE
    h = dt / substeps

    def f(x, v, phi):
        phiA, w, xi = x
        return np.array([w, (Kp * (v - w) + Ki * xi - b * w - Ks * (phiA - phi)) / J, v - w])

    x = np.zeros(3)
    pending = 0.0
    rows = []
    for k in range(int(round(duration * RATE))):
        t = k * dt
        phi = 2.0 * math.sin(2 * math.pi * 2.0 * t)
        kd = kd_of_t(t)
        tau = Ks * (x[0] - phi)
        e = -kd * phi - tau
        u = step(kd, tau, e)
        rows.append((t, kd, tau, e, u))
        v, pending = min(max(pending, -vmax), vmax), u          # one sample of delay
        for j in range(substeps):
            s = t + j * h
            p0, p1, p2 = (2.0 * math.sin(4 * math.pi * (s + c * h)) for c in (0.0, 0.5, 1.0))
            k1 = f(x, v, p0)
            k2 = f(x + 0.5 * h * k1, v, p1)
            k3 = f(x + 0.5 * h * k2, v, p1)
            k4 = f(x + h * k3, v, p2)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(rows).T


def _fixed(design):
    ctrl = DiscreteImpedanceController(si.deploy.discretize(design, RATE),
                                       velocity_limit=P.velocity_limit)
    return lambda _kd, tau, e: ctrl.step(tau, e)


def test_a_constant_command_is_the_single_design(schedule, family):
    kd = FRACTIONS[1] * P.K_s
    schedule.reset(kd)
    got = _loop(schedule.step, lambda t: kd, duration=1.0)
    want = _loop(_fixed(family[1]), lambda t: kd, duration=1.0)
    assert schedule.switches == 0
    np.testing.assert_allclose(got[4], want[4], rtol=0, atol=1e-12)


def _steady_error(rows, after):
    t, _, _, e, _ = rows
    return float(np.max(np.abs(e[t >= after])))


@pytest.mark.parametrize("kind", ["ramp", "step"])
def test_a_stiffness_ramp_and_step_keep_the_loop_stable_and_the_torque_continuous(
        schedule, family, kind):
    lo, hi = FRACTIONS[0] * P.K_s, FRACTIONS[-1] * P.K_s
    if kind == "ramp":   # 0.5 -> 0.7 K_s over 1-3 s: through every design
        def kd_of_t(t):
            return lo + (hi - lo) * min(max((t - 1.0) / 2.0, 0.0), 1.0)
    else:                # 0.5 -> 0.7 K_s at once at t = 1.5 s
        def kd_of_t(t):
            return lo if t < 1.5 else hi
    schedule.reset(lo)
    active = []

    def step(k, tau_L, e):
        out = schedule.step(k, tau_L, e)
        active.append(schedule.active)
        return out
    rows = _loop(step, kd_of_t, duration=4.5)
    t, kd, tau, e, u = rows
    at = np.flatnonzero(np.diff(active)) + 1           # the samples where the design changed
    assert schedule.switches == (2 if kind == "ramp" else 1)
    assert np.all(np.isfinite(u)) and np.max(np.abs(u)) < P.velocity_limit
    # torque continuity: the largest sample-to-sample change of tau_L, and of the command
    # omega_d, against the same command (the desired torque -K_d(t) phi_L changes with it)
    # run by the 0.5 and the 0.7 K_s design alone, which never switch
    refs = [_loop(_fixed(d), kd_of_t, duration=4.5) for d in (family[0], family[-1])]
    d_tau, du = float(np.max(np.abs(np.diff(tau)))), float(np.max(np.abs(np.diff(u))))
    ref_tau = max(float(np.max(np.abs(np.diff(r[2])))) for r in refs)
    ref_u = max(float(np.max(np.abs(np.diff(r[4])))) for r in refs)
    assert d_tau <= 1.05 * ref_tau, (d_tau, ref_tau)
    assert du <= 1.1 * ref_u, (du, ref_u)
    # pinned (this loop, 1 kHz): the largest torque change within 5 samples of a switch, Nm
    near = np.unique(np.clip(np.concatenate([at + i for i in range(-1, 5)]), 0, len(tau) - 2))
    jump = float(np.max(np.abs(np.diff(tau))[near]))
    assert jump == pytest.approx(PINNED_TAU_JUMP[kind], rel=0.05), jump
    # once the command rests at 0.7 K_s the loop tracks as the 0.7 K_s design does
    ref = _loop(_fixed(family[-1]), lambda t: hi, duration=4.5)
    assert _steady_error(rows, 4.0) == pytest.approx(_steady_error(ref, 4.0), rel=0.02)


def test_hysteresis_stops_chattering_at_a_midpoint(schedule):
    mid = 0.5 * (schedule.K_d[0] + schedule.K_d[1])
    schedule.reset(schedule.K_d[0])
    for k in range(200):       # a command dithering around the midpoint by 10 % of the gap
        wobble = 0.1 * (schedule.K_d[1] - schedule.K_d[0]) * (1 if k % 2 else -1)
        schedule.step(mid + wobble, 0.0, 0.0)
    assert schedule.switches == 0
    schedule.step(schedule.K_d[1], 0.0, 0.0)
    assert schedule.switches == 1 and schedule.active == 1


def test_the_transfer_gives_the_previous_command(schedule):
    schedule.reset(schedule.K_d[0])
    for _ in range(50):
        last = schedule.step(schedule.K_d[0], 0.01, 0.002)
    first = schedule.step(schedule.K_d[2], 0.0105, 0.0015)       # jump over one design
    assert schedule.active == 2 and first == pytest.approx(last, rel=1e-9, abs=1e-12)


def test_every_design_is_checked_at_the_rate(schedule):
    rows = schedule.check()
    assert [r["K_d"] for r in rows] == pytest.approx(list(schedule.K_d))
    assert all(r["stable"] and r["spectral_radius"] < 1.0 for r in rows)


def test_an_overflow_latches_a_fault_instead_of_raising(schedule):
    schedule.reset(schedule.K_d[0])
    for _ in range(3):       # inputs that overflow a state: a latched fault, no exception
        out = schedule.step(schedule.K_d[0], 1.7e308, -1.7e308)
    assert out == 0.0 and schedule.fault


def test_a_non_finite_command_latches_a_fault(schedule):
    schedule.reset(schedule.K_d[0])
    assert schedule.step(math.nan, 0.0, 0.0) == 0.0 and schedule.fault
    assert schedule.step(schedule.K_d[0], 0.0, 0.0) == 0.0
    schedule.reset(schedule.K_d[0])
    assert not schedule.fault


def test_bad_families_are_refused(family):
    with pytest.raises(InvalidParameterError, match=r"at least two designs, got 1"):
        ScheduledImpedanceController(family[:1], RATE)
    with pytest.raises(InvalidParameterError, match=r"K_d must be distinct"):
        ScheduledImpedanceController([family[0], family[0]], RATE)
    with pytest.raises(InvalidParameterError, match=r"hysteresis=0.5 must be below 0.5"):
        ScheduledImpedanceController(family, RATE, hysteresis=0.5)
    damped_target = si.ImpedanceTarget(K_d=0.6 * P.K_s, B_d=P.b_f)
    damped = si.make_design(P, damped_target, si.Weights.paper(P, damped_target),
                            family[0].controller)
    with pytest.raises(InvalidParameterError, match=r"over stiffness targets; a design has B_d"):
        ScheduledImpedanceController([family[0], damped], RATE)


@pytest.mark.skipif(CC is None, reason="no system C compiler 'cc' on PATH")
def test_the_c_schedule_compiles_strictly_and_matches_the_python_step(schedule, tmp_path):
    lo, hi = schedule.K_d[0], schedule.K_d[-1]
    schedule.reset(lo)
    rows = _loop(schedule.step, lambda t: lo + (hi - lo) * min(max(t - 0.5, 0.0), 1.0) if t < 2.0
                 else (lo if t < 2.5 else hi), duration=3.0)
    export = export_schedule_c(schedule, tmp_path, prefix="sched")
    driver = tmp_path / "driver.c"
    driver.write_text("""\
#include <stdio.h>
#include "sched.h"
int main(void)
{
    sched_state s;
    double kd, tau, e;
    int first = 1;
    while (scanf("%lf %lf %lf", &kd, &tau, &e) == 3) {
        if (first) { sched_init(&s, kd); first = 0; }
        printf("%.17g %d\\n", sched_step(&s, kd, tau, e), s.active);
    }
    return 0;
}
""", encoding="utf-8")
    exe = tmp_path / "driver"
    proc = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-o",
                           str(exe), str(driver), *map(str, export.sources), "-lm"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    text = "\n".join(f"{float(k)!r} {float(a)!r} {float(b)!r}"
                     for k, a, b in zip(rows[1], rows[2], rows[3], strict=True)) + "\n"
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    got = np.array([float(line.split()[0]) for line in out.stdout.splitlines()])
    np.testing.assert_allclose(got, rows[4], rtol=1e-9, atol=1e-12)


def test_a_schedule_from_a_sweep_and_the_export_command(tmp_path, capsys):
    from sea_impedance.cli import main
    from sea_impedance.workflows.sweep import load_grid, run_sweep

    (tmp_path / "grid.toml").write_text("kd_fraction = [0.5, 0.7]\ngamma_e = 0.05\n"
                                        "gamma_u = 30.0\n")
    run_sweep(load_grid(tmp_path / "grid.toml"), tmp_path / "sweep", workers=0, progress=False)
    sched = schedule_from_sweep(tmp_path / "sweep", RATE)
    assert sched.K_d.tolist() == pytest.approx([0.5 * P.K_s, 0.7 * P.K_s])
    assert main(["export", "--schedule", str(tmp_path / "sweep"), "--format", "c", "--rate",
                 "1000", "--out", str(tmp_path / "build")]) == 0
    assert (tmp_path / "build" / "sea_schedule.c").is_file()
    assert (tmp_path / "build" / "sea_schedule_1.h").is_file()
    assert "2 designs" in capsys.readouterr().out
    with pytest.raises(InvalidParameterError, match=r"has no designed points"):
        schedule_from_sweep(tmp_path / "nothing", RATE)

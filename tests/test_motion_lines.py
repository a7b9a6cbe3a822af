"""The lines of a hand motion (issue 24: the user's own motion, recorded or a chirp).

The judge reads a loop at a motion's lines. A tone and a multisine are their own lines; a
recording or a chirp is taken as one period of a periodic motion, its spectrum gathered into
bands. Checked here against what the motion is: its own RMS and peak, and the steady state of
the closed loop simulated in the time domain on the recording played twice (the second
period is the periodic steady state the lines describe).
"""

from __future__ import annotations

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.design.baselines import cascade_pi
from sea_impedance.errors import InvalidParameterError
from sea_impedance.loop import ModelGrid
from sea_impedance.model.motion_lines import MAX_LINES, motion_lines

P = si.PAPER_PLATFORM


def test_a_tone_and_a_multisine_are_their_own_lines():
    ms = si.Multisine(band_hz=(0.1, 5.0), amplitude_rad=0.5, n_components=10, spectrum="1/f")
    lines = motion_lines(ms, top_hz=5.0)
    np.testing.assert_array_equal(lines.frequencies_hz, ms.frequencies_hz)
    np.testing.assert_array_equal(lines.amplitudes_rad, ms.amplitudes_rad)
    assert lines.components is None and lines.dropped_fraction == 0.0
    # the peak is the bound over all phases: the sum of the amplitudes
    assert float(lines.peak(np.ones(10))) == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(InvalidParameterError, match=r"line at 5 Hz, above the 3 Hz"):
        motion_lines(ms, top_hz=3.0)


def test_a_recorded_multisine_gives_its_lines_rms_and_peak_back():
    # a record of exactly one period (10 s) of a multisine on 0.1 Hz lines
    ms = si.Multisine(band_hz=(0.0, 4.0), amplitude_rad=0.5, n_components=8, spectrum="1/f")
    t = np.arange(10_000) * 1e-3
    x = ms.phi_L(t)
    lines = motion_lines(si.RecordedMotion(time_s=t, phi_L_rad=x), top_hz=5.0)
    assert len(lines.frequencies_hz) == 8 <= MAX_LINES     # each line alone in its band
    np.testing.assert_allclose(lines.frequencies_hz, ms.frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(lines.amplitudes_rad, ms.amplitudes_rad, rtol=1e-6)
    assert lines.dropped_fraction < 1e-12
    ones = np.ones(8)
    assert float(lines.rms(ones)) == pytest.approx(float(np.std(x)), rel=1e-7)
    # the peak of the time course (phases kept), not the bound over all phases
    assert float(lines.peak(ones)) == pytest.approx(float(np.max(np.abs(x - x.mean()))), rel=1e-4)
    assert float(lines.peak(ones)) < 0.9 * 0.5


def _hand_record(tmp_path, seconds=20.0):
    """A random hand motion (every line of 0.2-3 Hz, random phases), one period, 0.3 rad
    peak, as a CSV."""
    n = int(seconds * 1000)
    t = np.arange(n) * 1e-3
    f = np.fft.rfftfreq(n, 1e-3)
    rng = np.random.default_rng(11)
    X = np.where((f >= 0.2) & (f <= 3.0), np.exp(2j * np.pi * rng.uniform(size=f.size)), 0.0)
    x = np.fft.irfft(X / np.maximum(f, 0.2), n)       # a 1/f spectrum
    x *= 0.3 / np.abs(x).max()
    path = tmp_path / "hand.csv"
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header="time,phi_L", comments="")
    return path, t, x


def test_the_judges_figures_on_a_recording_are_the_simulated_steady_state(tmp_path):
    # The judge's RMS error and peak velocity command of a controller on a recorded motion
    # (continuous loop, nominal actuator) against the closed loop simulated on the record
    # played twice: its second pass is the periodic steady state.
    path, t, x = _hand_record(tmp_path)
    target = si.ImpedanceTarget.stiffness(0.6, P)
    weights = si.Weights.for_actuator(P, target)
    K = cascade_pi(P, target, kp=200.0, ki=2000.0)
    spec = si.ImpedanceSpec(motion_file=str(path), rate_hz=None)
    assert spec.broadband and isinstance(spec.motion(), si.RecordedMotion)
    fig = ModelGrid([P], target, weights, spec).controller_figures(K)
    n = t.size
    twice = si.RecordedMotion(time_s=np.arange(2 * n) * 1e-3, phi_L_rad=np.tile(x, 2))
    design = si.make_design(P, target, weights, K, kind="baseline")
    sim = si.simulate(design, twice, duration=(2 * n - 1) * 1e-3)
    second = sim.t >= n * 1e-3 - 1e-9
    e = sim.e[second]
    assert float(fig.motion_error_Nm[0]) == pytest.approx(float(np.sqrt(np.mean(
        (e - e.mean()) ** 2))), rel=0.01)
    assert float(fig.motion_velocity_rad_s[0]) == pytest.approx(
        float(np.max(np.abs(sim.omega_d[second]))), rel=0.02)


def test_a_specification_designs_for_a_recorded_motion_and_a_chirp(tmp_path):
    path, _, _ = _hand_record(tmp_path)
    p = si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01,
                         K_g=50.0, velocity_limit=6.0)
    target = si.ImpedanceTarget.stiffness(0.6, p)
    for extra in ({"motion_file": str(path)}, {"motion_shape": "chirp"}):
        spec = si.ImpedanceSpec.for_actuator(p, verification_samples=2, **extra)
        design = si.design_for_spec(p, target, spec)
        robust = design.metrics.robust
        assert robust["all_stable"] and robust["all_passive"]
        assert 0.0 < robust["worst_motion_error_percent"] < 10.0
        assert robust["worst_motion_velocity_rad_s"] < p.velocity_limit
        assert robust.get("motion_file") == extra.get("motion_file")


def test_bad_motions_are_refused_with_the_fix(tmp_path):
    path, _, _ = _hand_record(tmp_path)
    with pytest.raises(InvalidParameterError, match=r"both motion_file=.* and motion_band_hz"):
        si.ImpedanceSpec(motion_file=str(path), motion_band_hz=(0.1, 5.0))
    with pytest.raises(InvalidParameterError, match=r"motion_shape must be one of"):
        si.ImpedanceSpec(motion_shape="square")
    with pytest.raises(InvalidParameterError, match=r"does not exist"):
        si.ImpedanceSpec(motion_file=str(tmp_path / "missing.csv"))
    still = tmp_path / "still.csv"
    still.write_text("time,phi_L\n0,0.1\n1,0.1\n2,0.1\n3,0.1\n4,0.1\n5,0.1\n6,0.1\n7,0.1\n8,0.1\n")
    with pytest.raises(InvalidParameterError, match=r"holds no motion between"):
        si.ImpedanceSpec(motion_file=str(still))
    with pytest.raises(InvalidParameterError, match=r"max_lines must be an integer"):
        motion_lines(si.Chirp(), top_hz=5.0, max_lines=0)
    # the defaults from an actuator leave a recording alone (no band added beside it)
    p = P.replace(K_s=300.0, velocity_limit=6.0)
    spec = si.ImpedanceSpec.for_actuator(p, motion_file=str(path))
    assert spec.motion_band_hz is None and spec.motion_file == str(path)


def test_analyze_simulates_the_motion_asked_or_the_designs_own(tmp_path, capsys):
    from sea_impedance.cli import main
    from sea_impedance.report.analysis_report import analyze_design

    path, _, _ = _hand_record(tmp_path, seconds=8.0)
    assert main(["analyze", "--kd-fraction", "0.6", "--motion-file", str(path)]) == 0
    out = capsys.readouterr().out
    assert "hand motion recorded in hand.csv (7.999 s) (simulated, 7.999 s):" in out
    assert main(["analyze", "--kd-fraction", "0.6", "--motion-band", "0.1", "3",
                 "--motion-shape", "chirp", "--amplitude", "0.5"]) == 0
    assert "hand motion a chirp 0.1-3 Hz over 20 s (0.5 rad) (simulated, 40 s):" in \
        capsys.readouterr().out
    # without a motion option: the paper's tone on the paper's platform (a design without a
    # spec), and a design's own motion when it has a spec
    assert main(["analyze", "--kd-fraction", "0.6"]) == 0
    assert "hand motion 2 rad at 2 Hz (simulated, 40 s):" in capsys.readouterr().out
    p = P.replace(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, velocity_limit=6.0)
    target = si.ImpedanceTarget.stiffness(0.6, p)
    design = si.make_design(p, target, si.Weights.for_actuator(p, target),
                            cascade_pi(p, target, kp=0.05, ki=0.5), kind="baseline")
    text = analyze_design(design, duration=5.0)
    assert "hand motion a 1/f multisine of 10 lines over 0.1-5 Hz (amplitudes summing to " \
           "0.2727 rad) (simulated, 5 s):" in text
    assert main(["analyze", "--kd-fraction", "0.6", "--motion-file", str(path), "--motion-band",
                 "0.1", "3"]) == 2
    assert "give one motion" in capsys.readouterr().err

"""Identification from rig logs: the model, the estimates, their intervals, the round trip.

The logs come from the hardware stand-in (``simulate_open_loop``: RK4 physics
with sensor noise, encoder quantization, Coulomb friction ``tanh`` and a
one-sample delay, none of which the fit is told about) for actuators that are
not the paper's. The truth is what the stand-in was given.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from identify_cases import DYNAMIC, HEAVY, LIGHT, drive, heavy_stand_in_run, log_of, static

from sea_impedance import SEAParameters
from sea_impedance.deploy import HardwareConfig, simulate_open_loop
from sea_impedance.errors import InvalidParameterError
from sea_impedance.identify import (
    RigLog,
    excitation,
    frequency_response,
    identify,
    read_log,
    undetermined,
)
from sea_impedance.identify.model import invariants, simulate
from sea_impedance.model.motion import Multisine
from sea_impedance.model.plant import G1
from sea_impedance.model.spec import ParameterUncertainty


@pytest.fixture(scope="module")
def heavy_run():
    return heavy_stand_in_run()


@pytest.fixture(scope="module")
def heavy_fit(heavy_run):
    """The heavy actuator identified from its clamped-link torque, drive gains known."""
    return identify(log_of(heavy_run, 11, ("t", "omega_d", "tau_L")), drive(HEAVY))


@pytest.fixture(scope="module")
def light_runs():
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=LIGHT)
    clamped = simulate_open_loop(LIGHT, ex.omega_d, ex.rate_hz)
    moving = simulate_open_loop(LIGHT, ex.omega_d, ex.rate_hz,
                                hand_motion=Multisine(band_hz=(0.05, 1.0), amplitude_rad=2.0))
    return clamped, moving


# ---------------------------------------------------------------- what a log determines


def test_invariants_are_the_coefficients_of_G1():
    # Reference: the paper's eq. (2), built independently by plant.G1.
    p = LIGHT
    num, den = (np.ravel(c) for c in G1(p).num[0][0:1] + G1(p).den[0][0:1])
    values = {n: getattr(p, n) for n in DYNAMIC}
    got = invariants(values, motor_side=False, link_moves=False)
    expected = [num[0] / den[0], num[1] / den[0], den[1] / den[0], den[2] / den[0]]
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_clamped_torque_alone_leaves_one_combination_open():
    # Four invariants of G1 for five unknowns: any one of them, once known, fixes the rest.
    options = undetermined(DYNAMIC, motor_side=False, link_moves=False)
    assert sorted(options) == [(n,) for n in sorted(DYNAMIC)]
    assert undetermined(("J_A", "b_f", "K_s"), motor_side=False, link_moves=False) is None
    assert undetermined(DYNAMIC, motor_side=True, link_moves=False) is None
    assert undetermined(DYNAMIC, motor_side=False, link_moves=True) is None


def test_identify_refuses_to_invent_what_the_columns_do_not_determine(heavy_run):
    log = log_of(heavy_run, 0, ("t", "omega_d", "tau_L"))
    with pytest.raises(InvalidParameterError,
                       match=r"link clamped .*no phi_A.* determines only some combinations"
                             r".*fix J_A or b_f or K_s or K_pv or K_iv with --known"):
        identify(log, static(HEAVY))


@pytest.mark.parametrize("known, match", [
    ({"K_pv": 0.05}, r"cannot determine \['r', 'K_g', 'velocity_limit'\].*--known r=\.\.\."),
    ({"K_pv": 0.05, "Kpv": 1.0, "r": 0.007, "K_g": 14, "velocity_limit": 44},
     r"unknown parameter\(s\) \['Kpv'\]"),
    ({**{n: 0.05 for n in DYNAMIC}, "r": 0.007, "K_g": 14, "velocity_limit": 44},
     r"leave at least one of"),
    ({"K_pv": -0.05, "r": 0.007, "K_g": 14, "velocity_limit": 44}, r"K_pv .* positive"),
])
def test_known_values_are_checked(heavy_run, known, match):
    log = log_of(heavy_run, 0, ("t", "omega_d", "tau_L"))
    with pytest.raises(InvalidParameterError, match=match):
        identify(log, known)


# ---------------------------------------------------------------- the sampled model


def test_sampled_model_is_the_ideal_stand_in():
    # Reference: the stand-in's RK4 integration (10 substeps) with every non-ideality off but
    # the one-sample delay; zero-order hold on the command is exact, first-order hold on a
    # smooth hand motion is not (measured: 1.1e-4 of the peak torque, against the stand-in's
    # sensor noise of 2e-4).
    ex = excitation(duration=10, band_hz=(0.5, 40.0), params=LIGHT)
    ideal = HardwareConfig.ideal(computation_delay=True)
    run = simulate_open_loop(LIGHT, ex.omega_d, 1000.0, config=ideal)
    y = simulate(LIGHT, ex.omega_d, None, 1e-3, 1, outputs=("tau_L", "phi_A", "omega_A"))
    for c in ("tau_L", "phi_A", "omega_A"):
        scale = np.max(np.abs(getattr(run, c)))
        assert np.max(np.abs(y[c] - getattr(run, c))) < 1e-9 * scale, c
    hand = Multisine(band_hz=(0.05, 1.0), amplitude_rad=2.0)
    run = simulate_open_loop(LIGHT, ex.omega_d, 1000.0, hand_motion=hand, config=ideal)
    y = simulate(LIGHT, ex.omega_d, run.phi_L, 1e-3, 1)
    assert np.max(np.abs(y["tau_L"] - run.tau_L)) < 3e-4 * np.max(np.abs(run.tau_L))


def test_frequency_response_of_a_known_filter():
    # Reference: y = 0.5 u + 0.5 u(k-1) has H = 0.5 (1 + e^{-jw dt}); with white output noise of
    # SNR s the coherence is s / (1 + s) (Bendat & Piersol, eq. 9.57).
    rng = np.random.default_rng(5)
    u = rng.normal(size=200_000)
    y = 0.5 * u + 0.5 * np.concatenate([[0.0], u[:-1]])
    fr = frequency_response(u, y, 1000.0, resolution_hz=1.0)
    expected = 0.5 * (1 + np.exp(-2j * np.pi * fr.f / 1000.0))
    band = fr.f < 300
    np.testing.assert_allclose(fr.H[band], expected[band], atol=0.03)
    assert np.all(fr.coherence[band] > 0.99)
    noisy = frequency_response(u, y + rng.normal(size=u.size), 1000.0, resolution_hz=1.0)
    snr = np.abs(expected) ** 2  # input and noise both unit variance
    low = noisy.f < 100
    np.testing.assert_allclose(noisy.coherence[low], (snr / (1 + snr))[low], atol=0.06)


# ---------------------------------------------------------------- estimates


CASES = {
    # name: (columns, known fields besides r, K_g, velocity_limit)
    "heavy, link clamped, tau_L only, drive gains known": ("heavy", "clamped",
                                                           ("t", "omega_d", "tau_L"), True),
    "light, link clamped, tau_L and phi_A, nothing known": ("light", "clamped",
                                                            ("t", "omega_d", "tau_L", "phi_A"),
                                                            False),
    "light, link moving, tau_L and phi_L, nothing known": ("light", "moving",
                                                           ("t", "omega_d", "tau_L", "phi_L"),
                                                           False),
}
# Tolerance of each estimate on these 20 s logs (measured: at most 0.4 %, for b_f on the
# moving link, where the hand's motion and the friction are hardest to tell apart).
TOLERANCE = 0.01


# The heavy case in the fast tier, the two light ones (40 s each) in the exhaustive one.
@pytest.mark.parametrize("case", [pytest.param(c, marks=[pytest.mark.slow] if c.startswith("light")
                                               else []) for c in CASES])
def test_estimates_on_stand_in_logs(case, request):
    which, link, columns, gains_known = CASES[case]
    truth = HEAVY if which == "heavy" else LIGHT
    known = drive(truth) if gains_known else static(truth)
    if which == "heavy":    # the same log and knowns as the fixture's
        assert columns == ("t", "omega_d", "tau_L") and known == drive(HEAVY)
        result = request.getfixturevalue("heavy_fit")
    else:
        run = request.getfixturevalue("light_runs")[link == "moving"]
        result = identify(log_of(run, 11, columns), known)
    estimated = tuple(n for n in DYNAMIC if n not in known)
    assert result.estimated == estimated
    for name in estimated:
        rel = getattr(result.params, name) / getattr(truth, name) - 1
        assert abs(rel) < TOLERANCE, (name, rel)
        assert 0 < result.half_width[name] < 0.05, name
    for name in known:
        assert getattr(result.params, name) == known[name]
    assert result.delay_samples == 1  # the stand-in's computation delay
    # The stand-in's Coulomb friction is 0.01 Nm (a tanh of omega / 0.01 rad/s).
    assert result.coulomb_friction == pytest.approx(0.01, rel=0.05)
    assert all(v > 99.0 for v in result.fit_percent.values()), result.fit_percent


@pytest.mark.slow
def test_a_log_that_holds_too_little_is_refused():
    # A command of 0.05 rad/s: the motor hardly moves against its friction and the log is all
    # friction and noise. Refused, never returned: as J_A not determined (+-89 % or more) or
    # as a model that explains 69 % of the held-out torque, depending on where the search
    # ends; both say to raise the amplitude.
    ex = excitation(duration=10, band_hz=(0.5, 40.0), params=LIGHT, amplitude=0.05)
    run = simulate_open_loop(LIGHT, ex.omega_d, ex.rate_hz)
    with pytest.raises(InvalidParameterError,
                       match=r"(the log determines J_A only to \+-[0-9]+ %.* \(95 % interval\), "
                             r"looser than the \+-50 % allowed; tau_L is coherent with omega_d"
                             r"|the fitted model explains only [0-9.]+ % of tau_L on the "
                             r"held-out part).*amplitude"):
        identify(log_of(run, 0, ("t", "omega_d", "tau_L")), drive(LIGHT))


def test_a_loose_parameter_is_refused_with_the_coherent_band(heavy_run):
    # The same log, but a 95 % interval asked to be within +-1e-6 of each estimate.
    with pytest.raises(InvalidParameterError,
                       match=r"determines \w+ only to \+-0 % .*\(95 % interval\), looser than "
                             r"the \+-0 % allowed.*coherent with omega_d .* from .* Hz: excite"):
        identify(log_of(heavy_run, 0, ("t", "omega_d", "tau_L")), drive(HEAVY),
                 max_half_width=1e-8, friction=False)


def test_the_delay_is_found_up_to_ten_milliseconds_and_refused_beyond(heavy_run):
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=HEAVY)
    for extra, found in ((7, 8), (12, None)):
        late = np.concatenate([np.zeros(extra), ex.omega_d[:-extra]])
        run = simulate_open_loop(HEAVY, late, ex.rate_hz)  # plus the stand-in's one sample
        m = run.measured(seed=1)
        log = RigLog.from_arrays(t=m["t"], omega_d=ex.omega_d, tau_L=m["tau_L"])
        if found is None:
            with pytest.raises(InvalidParameterError,
                               match=r"delay looks like 10 samples or more \(10 ms at 1000 Hz\)"):
                identify(log, drive(HEAVY), friction=False)
        else:
            result = identify(log, drive(HEAVY), friction=False)
            assert result.delay_samples == found


def test_b_f_of_zero_is_estimated_with_an_interval_from_zero(tmp_path):
    truth = SEAParameters.paper().replace(b_f=0.0)
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=truth)
    run = simulate_open_loop(truth, ex.omega_d, ex.rate_hz,
                             config=HardwareConfig().with_changes(coulomb_friction=0.0))
    result = identify(log_of(run, 0, ("t", "omega_d", "tau_L")), drive(truth), friction=False)
    lo, hi = result.interval("b_f")
    assert lo == 0.0 and 0.0 <= result.params.b_f < hi < 1e-3 * truth.K_pv
    # Its relative half-width is unbounded; the table caps it below 1 and says so.
    path = result.to_toml(tmp_path / "s.toml")
    assert ParameterUncertainty.from_toml(path).relative["b_f"] == 0.9
    assert "b_f = 0.9  # capped" in path.read_text()


def test_two_actuators_with_one_transfer_function_are_refused():
    # With J_A known and the link clamped, G1 holds K_s and K_iv through their sum and product:
    # (K_s, K_iv, K_pv, b_f) = (1, 0.06, 0.003, 0.05) and a swapped actuator fit equally.
    truth = SEAParameters.paper().replace(K_s=1.0, K_iv=0.06, K_pv=0.003, b_f=0.05)
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=truth)
    run = simulate_open_loop(truth, ex.omega_d, ex.rate_hz)
    with pytest.raises(InvalidParameterError,
                       match=r"the log fits two actuators equally \(.*K_s .* or .*K_iv .* or .*\)"
                             r".*give one more of them as known"):
        identify(log_of(run, 0, ("t", "omega_d", "tau_L")), {"J_A": truth.J_A, **static(truth)},
                 friction=False)


def test_validation_fraction_is_checked(heavy_run):
    with pytest.raises(InvalidParameterError, match="validation must be a fraction from 0 to 0.5"):
        identify(log_of(heavy_run, 0, ("t", "omega_d", "tau_L")), drive(HEAVY), validation=0.7)


# ---------------------------------------------------------------- the parameter file


def test_parameter_file_round_trip(heavy_fit, tmp_path):
    result = heavy_fit
    path = result.to_toml(tmp_path / "my_sea.toml", source="log.csv")
    assert SEAParameters.from_toml(path) == result.params
    table = ParameterUncertainty.from_toml(path)
    assert table is not None and table.relative == pytest.approx(result.half_width, rel=1e-15)
    data = tomllib.loads(path.read_text())
    assert set(data["uncertainty"]) == {"J_A", "b_f", "K_s"}


# ---------------------------------------------------------------- the commands


def run_cli(*args: str, cwd, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sea_impedance.cli", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=cwd,
                          env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin",
                               "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})


@pytest.mark.slow
def test_excite_identify_design_round_trip(tmp_path):
    (tmp_path / "true.toml").write_text(
        "".join(f"{k} = {v!r}\n" for k, v in LIGHT.to_dict().items()))
    proc = run_cli("excite", "--duration", "20", "--band", "0.2", "40", "--params", "true.toml",
                   "--out", "excite.csv", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "peak 7.5 rad/s (25 % of the 30 rad/s limit)" in proc.stdout
    proc = run_cli("experiment", "--excite", "excite.csv", "--params", "true.toml", "--log",
                   "log.csv", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    log = read_log(tmp_path / "log.csv", velocity_limit=LIGHT.velocity_limit)
    assert log.columns == ("t", "omega_d", "tau_L", "phi_A") and log.link_clamped
    known = [f"{k}={v!r}" for k, v in static(LIGHT).items()]
    proc = run_cli("identify", "log.csv", "--known", *known, "--out", "my_sea.toml",
                   "--report", "ident", "--json", "ident.json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "command delay 1 sample(s)" in proc.stdout
    data = json.loads((tmp_path / "ident.json").read_text())
    for name in DYNAMIC:
        assert data["params"][name] == pytest.approx(getattr(LIGHT, name), rel=TOLERANCE)
    for name in ("bode.png", "residuals.png", "validation.png", "report.html"):
        assert (tmp_path / "ident" / name).stat().st_size > 10_000, name
    page = (tmp_path / "ident" / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 3 and "95 % interval" in page
    # The design reads the [uncertainty] table as its uncertainty set (specification mode).
    proc = run_cli("design", "--params", "my_sea.toml", "--kd-fraction", "0.6", "--out",
                   "K.json", cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, proc.stderr
    design = json.loads((tmp_path / "K.json").read_text())
    spec = design["spec"]["uncertainty"]
    assert set(spec) == set(DYNAMIC)
    assert spec == pytest.approx({n: data["half_width_95"][n] for n in DYNAMIC}, rel=1e-12)


INDUSTRIAL = SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01,
                           K_g=50.0, velocity_limit=6.0)


def test_identify_starts_from_the_actuator_the_excitation_was_sized_for(tmp_path):
    # Issue 24: on a 300 Nm/rad actuator a correct fit (K_s = 300) was called "ran away"
    # (more than 1000 times the paper's 0.0484), though excite --params had the guess. excite
    # now writes the guess beside the CSV, and identify --excitation starts there.
    guess = INDUSTRIAL.replace(K_s=200.0, J_A=0.08, b_f=0.3)      # 33-60 % off
    (tmp_path / "guess.toml").write_text(
        "".join(f"{k} = {v!r}\n" for k, v in guess.to_dict().items()))
    (tmp_path / "true.toml").write_text(
        "".join(f"{k} = {v!r}\n" for k, v in INDUSTRIAL.to_dict().items()))
    proc = run_cli("excite", "--params", "guess.toml", "--duration", "20", "--out", "excite.csv",
                   cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "excite.reference.toml" in proc.stdout
    sidecar = tomllib.loads((tmp_path / "excite.reference.toml").read_text())
    assert sidecar["sea"] == guess.to_dict()
    proc = run_cli("experiment", "--excite", "excite.csv", "--params", "true.toml", "--log",
                   "log.csv", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    known = [f"{k}={v!r}" for k, v in static(INDUSTRIAL).items()]
    proc = run_cli("identify", "log.csv", "--excitation", "excite.csv", "--known", *known,
                   "--out", "my_sea.toml", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    fitted = SEAParameters.from_toml(tmp_path / "my_sea.toml")
    assert fitted.K_s == pytest.approx(INDUSTRIAL.K_s, rel=TOLERANCE)
    assert fitted.J_A == pytest.approx(INDUSTRIAL.J_A, rel=TOLERANCE)
    # an excitation without its parameter file is refused, naming the file and the fix
    (tmp_path / "excite.reference.toml").unlink()
    proc = run_cli("identify", "log.csv", "--excitation", "excite.csv", "--known", *known,
                   "--out", "x.toml", cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "excite.reference.toml is missing" in proc.stderr and "--reference" in proc.stderr


@pytest.mark.parametrize("args, match", [
    (("--known", "K_pv"), "is not NAME=VALUE"),
    (("--known", "r=1", "log.csv"), "If it is the log, put it before --known"),
    (("--known", "K_pv=abc"), "is not a number"),
    (("--known", "K_pv=1", "K_pv=2"), "gives K_pv twice"),
])
def test_identify_command_messages(tmp_path, args, match):
    (tmp_path / "log.csv").write_text("t,omega_d,tau_L\n0,0,0\n")
    proc = run_cli("identify", "log.csv", *args, "--out", "x.toml", cwd=tmp_path)
    assert proc.returncode == 2 and match in proc.stderr and "Traceback" not in proc.stderr


def test_a_parameter_file_with_an_uncertainty_table_asks_for_a_robust_design(tmp_path):
    from sea_impedance.cli.main import build_parser
    from sea_impedance.cli.options import impedance_spec_from_args

    path = tmp_path / "my_sea.toml"
    path.write_text("".join(f"{k} = {v!r}\n" for k, v in LIGHT.to_dict().items())
                    + "\n[uncertainty]\nJ_A = 0.02\nK_s = 0.01\n")
    parser = build_parser()
    spec = impedance_spec_from_args(parser.parse_args(
        ["design", "--params", str(path), "--kd-fraction", "0.6"]))
    assert spec is not None and spec.uncertainty.relative == {"J_A": 0.02, "K_s": 0.01}
    # Bounds would ignore the table: refused.
    with pytest.raises(InvalidParameterError, match=r"has an \[uncertainty\] table.*--gamma-e "
                                                    r"design at fixed bounds and would ignore it"):
        impedance_spec_from_args(parser.parse_args(
            ["design", "--params", str(path), "--kd-fraction", "0.6", "--gamma-e", "0.05"]))
    plain = tmp_path / "plain.toml"
    plain.write_text("".join(f"{k} = {v!r}\n" for k, v in LIGHT.to_dict().items()))
    assert impedance_spec_from_args(parser.parse_args(
        ["design", "--params", str(plain), "--kd-fraction", "0.6"])) is None


def test_identify_checks_its_outputs_before_fitting(tmp_path):
    (tmp_path / "log.csv").write_text("t,omega_d,tau_L\n0,0,0\n")
    (tmp_path / "adir").mkdir()
    proc = run_cli("identify", "log.csv", "--known", "r=1", "--out", "adir", cwd=tmp_path)
    assert proc.returncode == 2 and "--out 'adir' is a directory; give a file name" in proc.stderr
    proc = run_cli("identify", "--known", "r=1", "K_g=2", "--out", "x.toml", cwd=tmp_path)
    assert proc.returncode == 2 and "give the log first" in proc.stderr


def test_the_command_line_knows_every_excitation():
    from sea_impedance.cli.identify_commands import EXCITATION_KINDS
    from sea_impedance.identify import KINDS

    assert EXCITATION_KINDS == KINDS


def test_the_model_inputs_refuse_no_signal_and_signals_of_different_lengths():
    from sea_impedance.errors import DimensionError
    from sea_impedance.identify.model import Inputs

    with pytest.raises(DimensionError, match="at least one signal: omega_d, phi_L and torque"):
        Inputs(1e-3, None)
    with pytest.raises(DimensionError, match=r"different lengths \{'omega_d': 100, 'phi_L': 99\}"):
        Inputs(1e-3, np.ones(100), np.ones(99))

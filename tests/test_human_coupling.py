"""Coupled stability of a design held by a human limb M_h s^2 + B_h s + K_h.

References used here, none of them the code under test:
- the characteristic equation of the coupling written out here: with ``tau_L = G(s) phi_L``
  of the loop (from the paper's G1, G2, eq. 2-3, and the controller's matrices) and the limb
  ``M_h phi_L'' + B_h phi_L' + K_h phi_L = tau_L`` (``tau_L`` acts on the hand, paper Fig. 3),
  a coupled pole that is not a pole of the loop alone solves ``M_h s^2 + B_h s + K_h = G(s)``;
- Colgate and Hogan (1988): a passive impedance coupled to a passive environment is stable;
- the Routh criterion on the cubic of a static controller ``omega_d = k_e e + k_t tau_L``
  on an ideal velocity source (``phi_A' = omega_d``), where
  ``Z = K_s (s + k_e K_d) / (s (s + K_s (k_e - k_t)))``: active (not passive) when
  ``k_e K_d > K_s (k_e - k_t)``, and coupled to a limb the characteristic polynomial is
  ``M s^3 + (B + M c) s^2 + (K + B c + K_s) s + K c + K_s b`` with ``c = K_s (k_e - k_t)``,
  ``b = k_e K_d``, unstable for light damping;
- the sampled-data loop tends to the continuous one as the rate grows.

The robust design is ``tests/data/spec-design-0.3Ks.json`` (see ``test_robust_envelope.py``).
"""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.analysis.coupling import coupled_loop_matrix
from sea_impedance.cli import main
from sea_impedance.deploy import discretize
from sea_impedance.loop import physical_loop
from sea_impedance.loop.sampled import sampled_coupled_loop, sampled_spectral_radius
from sea_impedance.report.analysis_report import ROBUST_FIGURES

P = si.PAPER_PLATFORM
DESIGN_FILE = Path(__file__).parent / "data" / "spec-design-0.3Ks.json"
TARGET = si.ImpedanceTarget.stiffness(0.3, P)


@pytest.fixture(scope="module")
def design():
    return si.load_design(DESIGN_FILE)


def _static(k_t: float, k_e: float) -> si.ImpedanceDesign:
    """The static controller omega_d = k_t tau_L + k_e e, for K_d = 0.3 K_s."""
    return si.make_design(P, TARGET, si.Weights.paper(P, TARGET),
                          control.ss([], [], [], [[k_t, k_e]]))


def _loop_torque(K, p, Kd, s):
    """G = tau_L / phi_L of the loop on model p (stiffness target), from G1, G2 (eq. 2-3)."""
    J, b, Ks, Kp, Ki = p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv
    q = J * s**2 + (b + Kp) * s + Ki + Ks
    g1, g2 = Ks * (Kp * s + Ki) / (s * q), -Ks * (J * s**2 + (b + Kp) * s + Ki) / q
    A, B, C, D = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    n = A.shape[0]
    k = np.array([((C @ np.linalg.solve(x * np.eye(n) - A, B)) if n else 0.0) + D for x in s])
    k = k.reshape(len(s), 2)
    return (g1 * k[:, 1] * (-Kd) + g2) / (1.0 + g1 * (k[:, 1] - k[:, 0]))


# ------------------------------------------------------------------------------ ranges


def test_limb_ranges_and_their_scaling_to_the_joint():
    hand = si.HUMAN_LIMB_RANGES["hand"]
    assert hand.translational and hand.units == ("kg", "N s/m", "N/m")
    at_joint = si.human_limb_range("hand", P)
    r2 = P.r**2                                   # the handle moves x = r phi_L
    assert at_joint.mass == pytest.approx((0.5 * r2, 2.5 * r2), rel=1e-12)
    assert at_joint.damping == pytest.approx((2.0 * r2, 30.0 * r2), rel=1e-12)
    assert at_joint.stiffness == pytest.approx((20.0 * r2, 1000.0 * r2), rel=1e-12)
    assert not at_joint.translational and "Tsuji" in at_joint.source
    wrist = si.human_limb_range("wrist")           # a joint aligned with the actuator's
    assert wrist == si.HUMAN_LIMB_RANGES["wrist"].at_actuator(1.0)
    geared = si.human_limb_range("elbow", ratio=2.0)
    assert geared.stiffness == pytest.approx((8.0, 200.0)) and geared.mass[1] == pytest.approx(0.6)
    limbs = wrist.grid(3)
    assert len(limbs) == 27
    corners = {(m, b, k) for m in wrist.mass for b in wrist.damping for k in wrist.stiffness}
    assert corners <= {(x.M_h, x.B_h, x.K_h) for x in limbs}
    assert any(x.M_h == pytest.approx(math.sqrt(0.002 * 0.008)) for x in limbs)   # geometric
    lossless = si.LimbImpedanceRange(mass=(1.0, 1.0), damping=(0.0, 2.0), stiffness=(0.0, 0.0))
    assert [x.B_h for x in lossless.grid(3)] == [0.0, 1.0, 2.0]   # linear from zero


# ------------------------------------------------------------------------ the coupling


def test_the_coupled_poles_solve_the_characteristic_equation(design):
    limb = si.HumanLimb(M_h=1.3e-4, B_h=1e-4, K_h=0.05)
    loop = physical_loop(design)
    poles = np.linalg.eigvals(coupled_loop_matrix(loop, limb.admittance()))
    alone = np.linalg.eigvals(loop.A)
    assert poles.size == alone.size + 2
    moved = np.array([p for p in poles if np.min(np.abs(alone - p)) > 1e-3 * abs(p)])
    assert moved.size >= 2
    h = limb.M_h * moved**2 + limb.B_h * moved + limb.K_h
    g = _loop_torque(design.controller, design.params, design.target.K_d, moved)
    assert np.max(np.abs(h - g) / (np.abs(h) + np.abs(g))) < 1e-5
    # the opposite sign (phi_L = -tau_L / Z_h) would not solve it
    assert np.min(np.abs(h + g) / (np.abs(h) + np.abs(g))) > 0.1


def test_the_sampled_coupled_loop_tends_to_the_continuous_one(design):
    limb = si.HumanLimb(M_h=1.3e-4, B_h=1e-4, K_h=0.05)
    poles = np.linalg.eigvals(coupled_loop_matrix(physical_loop(design), limb.admittance()))
    slow = poles[np.abs(poles) < 300.0]
    errors = []
    for rate in (2000.0, 20000.0):
        F = sampled_coupled_loop(discretize(design, rate), limb.admittance(), params=P,
                                 target=design.target)
        equivalent = np.log(np.linalg.eigvals(F).astype(complex)) * rate
        errors.append(max(float(np.min(np.abs(equivalent - p))) / abs(p) for p in slow))
    assert errors[1] < 0.01 and errors[1] < errors[0] / 4, errors


def test_a_passive_design_is_stable_with_every_passive_limb():
    """Colgate and Hogan (1988), on the static error gain k_e = 10 (rad/s)/Nm, passive at every
    frequency on each model of +-10 %, and limbs from the literature and beyond."""
    d = _static(0.0, 10.0)
    u = si.ParameterUncertainty.uniform(0.1)
    for p, _kind in u.models(P, 0):
        assert si.passivity(si.closed_loop_physical(d, params=p)).passive
    ranges = [si.human_limb_range("hand", P), si.human_limb_range("wrist"),
              si.human_limb_range("elbow"),
              si.LimbImpedanceRange(mass=(1e-7, 1.0), damping=(0.0, 10.0),
                                    stiffness=(0.0, 100.0))]
    for limbs in ranges:
        report = si.coupled_stability(d, limbs, u, samples=0, sampled=False)
        assert len(report.cases) == 33 * 27 and report.rate_hz is None
        assert report.all_stable, report.summary()


def test_a_non_passive_high_gain_controller_is_destabilized_by_a_light_hand():
    """omega_d = 1000 e + 900 tau_L: a high error gain with positive torque feedback cancelling
    90 % of the loop gain. Alone it is stable; its rendered stiffness lags below -90 deg
    between K_s (k_e - k_t) = 4.8 and k_e K_d = 14.5 rad/s, and a hand with little damping
    becomes unstable on it, as the Routh criterion of the ideal-source model predicts."""
    k_e, k_t = 1000.0, 900.0
    d = _static(k_t, k_e)
    pas = si.passivity(si.closed_loop_physical(d))
    assert pas.stable and pas.band_worst_margin_deg < -10.0
    assert sampled_spectral_radius(discretize(d, 1000.0), params=P, target=TARGET,
                                   computation_delay=True) < 1.0
    report = si.coupled_stability(d, si.human_limb_range("hand", P))
    assert not report.all_stable and 0 < len(report.unstable) < 27
    worst, case = report.worst("max_real_part")
    hand = si.human_limb_range("hand", P)
    assert worst > 1.0 and case.limb.B_h == pytest.approx(hand.damping[0])
    assert report.worst("sampled_max_real_part")[0] > 1.0
    assert all(c.stable for c in report.cases if c.limb.B_h == pytest.approx(hand.damping[1]))
    c, b = P.K_s * (k_e - k_t), k_e * TARGET.K_d
    agree, marginal = 0, 0
    for case in report.cases:
        M, B, K = case.limb.M_h, case.limb.B_h, case.limb.K_h
        ideal = float(np.max(np.roots([M, B + M * c, K + B * c + P.K_s, K * c + P.K_s * b]).real))
        agree += (ideal < 0) == (case.max_real_part < 0)
        marginal += abs(ideal) < 0.5
    assert agree >= len(report.cases) - marginal and agree >= 25


def test_the_robust_design_with_the_hand_on_every_model(design):
    report = si.coupled_stability(design, spec=design.spec, samples=2, sampled=False)
    assert len(report.cases) == (1 + 32 + 2) * 27 and report.rate_hz is None
    assert report.all_stable
    real, _ = report.worst("max_real_part")
    assert -1.0 < real < 0.0
    # the design renders a near-pure stiffness, so the coupled mode keeps the hand's own
    # damping: zeta = B_h / (2 sqrt((K_h + K_d) M_h)) at the heaviest, stiffest, least damped hand
    zeta, case = report.worst("min_damping_ratio")
    hand = si.human_limb_range("hand", P)
    assert (case.limb.M_h, case.limb.B_h, case.limb.K_h) == pytest.approx(
        (hand.mass[1], hand.damping[0], hand.stiffness[1]))
    own = hand.damping[0] / (2 * math.sqrt((hand.stiffness[1] + TARGET.K_d) * hand.mass[1]))
    assert zeta == pytest.approx(own, rel=0.1)
    data = report.to_dict()
    assert data["all_stable"] is True and data["cases"] == 35 * 27
    assert data["worst_min_damping_ratio_limb"] == case.limb.to_dict()
    text = report.summary()
    assert "27 limbs x 35 models" in text and "all stable True (0 unstable cases)" in text
    # at the loop rate, on the nominal actuator (every model: the analyze test below)
    sampled = si.coupled_stability(design, spec=design.spec, samples=0,
                                   uncertainty=si.ParameterUncertainty())
    assert sampled.rate_hz == 1000.0 and sampled.computation_delay and sampled.all_stable
    # the hold and the delay move the lightly damped mode little (0.028 against 0.023)
    assert sampled.worst("sampled_min_damping_ratio")[0] == pytest.approx(
        sampled.worst("min_damping_ratio")[0], rel=0.3)


# ------------------------------------------------------------------------------ errors


def test_bad_limbs_are_refused(design):
    with pytest.raises(si.InvalidParameterError, match=r"HumanLimb.M_h .*must be positive, "
                                                       r"got -1.0; give M_h > 0"):
        si.HumanLimb(M_h=-1.0, B_h=0.1, K_h=1.0)
    with pytest.raises(si.InvalidParameterError, match=r"HumanLimb.B_h .*must be finite, got nan"):
        si.HumanLimb(M_h=1.0, B_h=float("nan"), K_h=1.0)
    with pytest.raises(si.InvalidParameterError, match=r"HumanLimb.K_h .*got the string '1'"):
        si.HumanLimb(M_h=1.0, B_h=0.1, K_h="1")  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"K_h .*zero or positive.*passive"):
        si.HumanLimb(M_h=1.0, B_h=0.1, K_h=-2.0)
    with pytest.raises(si.InvalidParameterError, match=r"mass = \(2, 1\) kg m\^2 has low > high"):
        si.LimbImpedanceRange(mass=(2.0, 1.0), damping=(0.0, 1.0), stiffness=(0.0, 1.0))
    with pytest.raises(si.InvalidParameterError, match=r"damping must be a pair \(low, high\) in "
                                                       r"Nm s/rad, got 0.5"):
        si.LimbImpedanceRange(mass=(1.0, 2.0), damping=0.5,  # type: ignore[arg-type]
                              stiffness=(0.0, 1.0))
    with pytest.raises(si.InvalidParameterError, match=r"mass\[0\] \(kg\) must be positive"):
        si.LimbImpedanceRange(mass=(0.0, 1.0), damping=(0.0, 1.0), stiffness=(0.0, 1.0),
                              translational=True)
    with pytest.raises(si.InvalidParameterError, match=r"integer >= 2"):
        si.HUMAN_LIMB_RANGES["wrist"].grid(1)
    with pytest.raises(si.InvalidParameterError, match=r"reflect them to the actuator's joint"):
        si.HUMAN_LIMB_RANGES["hand"].grid()
    with pytest.raises(si.InvalidParameterError, match=r"unknown limb 'knee'"):
        si.human_limb_range("knee", P)
    with pytest.raises(si.InvalidParameterError, match=r"pass params="):
        si.human_limb_range("hand")
    with pytest.raises(si.InvalidParameterError, match=r"ratio .* must be positive"):
        si.HUMAN_LIMB_RANGES["elbow"].at_actuator(0.0)
    with pytest.raises(si.InvalidParameterError, match=r"limbs must be a LimbImpedanceRange"):
        si.coupled_stability(design, [1.0, 2.0])
    with pytest.raises(si.InvalidParameterError, match=r"uncertainty must be a"):
        si.coupled_stability(design, None, 0.1)  # type: ignore[arg-type]
    report = si.coupled_stability(design, si.HumanLimb(1e-4, 1e-3, 0.01), spec=si.ImpedanceSpec(),
                                  sampled=False)      # the nominal model only
    assert len(report.cases) == 1 and report.limbs is None
    with pytest.raises(si.InvalidParameterError, match=r"needs the sampled-data check"):
        report.worst("sampled_max_real_part")
    with pytest.raises(si.InvalidParameterError, match=r"unknown margin 'abscissa'"):
        report.worst("abscissa")


# ------------------------------------------------------------------------------ reports


def test_analyze_reports_the_robust_check_and_the_coupled_stability(tmp_path, capsys):
    assert main(["analyze", "--design", str(DESIGN_FILE), "--limb", "wrist",
                 "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert ("robust check recorded with the design (41 models, +-10 % on J_A, K_iv, K_pv, K_s, "
            "b_f; continuous and at 1000 Hz with one sample of delay)") in text
    assert "all stable True, all passive over 0.1-5 Hz True" in text
    assert "worst tracking error   0.002691 Nm" in text
    assert ("coupled stability with a human limb (27 limbs x 41 models, continuous and at 1000 "
            "Hz with one sample of delay)") in text
    assert "limbs: wrist flexion-extension" in text and "all stable True (0 unstable" in text
    envelope = tmp_path / ROBUST_FIGURES[0]
    assert envelope.stat().st_size > 10_000 and str(envelope) in text


def test_the_html_report_shows_the_robust_block_and_the_coupled_stability(design, tmp_path):
    from sea_impedance.report.html import write_report

    coupled = si.coupled_stability(design, points=2, samples=0)
    case = {"name": "K_d=0.3K_s (spec)", "K_d": TARGET.K_d, "B_d": 0.0, "M_d": 0.0,
            "gamma_e_asked": None, "hinf_norm": design.hinf_norm, "gamma_u_asked": None,
            "h2_norm": None, "max_tracking_error_Nm": 1e-3, "max_motor_velocity_rad_s": 16.5,
            "passive_in_band": True, "passive_full_band": False,
            "paper": {"sim_max_error_Nm": 0.0233, "sim_max_velocity_rad_s": 16.99,
                      "exp_max_error_Nm": None, "exp_max_velocity_rad_s": None},
            "passivity": {"stable": True, "band_worst_margin_deg": 0.0,
                          "band_worst_frequency_hz": 0.1, "full_band_worst_margin_deg": -2.9,
                          "full_band_worst_frequency_hz": 83.9, "failing_bands_hz": []},
            "design_metrics": design.metrics.to_dict(),
            "coupled_stability": coupled.to_dict()}
    page = write_report(tmp_path / "r.html", table="", payload={"cases": [case]},
                        figure_files=[]).read_text(encoding="utf-8")
    assert "<h2>Robustness and coupled stability</h2>" in page
    assert "<td>K_d=0.3K_s (spec)</td><td>41</td>" in page
    assert "worst max real part (1/s)" in page and "Tsuji" in page
    case.pop("coupled_stability")
    case["design_metrics"] = dict(case["design_metrics"], robust=None)
    page = write_report(tmp_path / "r2.html", table="", payload={"cases": [case]},
                        figure_files=[]).read_text(encoding="utf-8")
    assert "Robustness and coupled stability" not in page

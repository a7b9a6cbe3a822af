"""design_for_spec on the paper's platform, verified here independently of the package.

The verification models are drawn here (seed 424242, never used by the design), closed with
the designed controller through loops written out in this module from the paper's G1 and G2
(eq. 2-3): continuous, and with the loop's dead time exp(-1.5 T s) of a 1 kHz loop with one
sample of computation delay. The issue's targets for K_d = 0.3 / 0.6 / 0.9 K_s (paper Table 1,
+-10 % on J_A, b_f, K_s, K_pv, K_iv, passive 0.1-5 Hz, |S| <= 2, gain <= 1e4 above 20 Hz,
nominal peak velocity <= 16.99 / 9.811 / 2.423 rad/s, the paper's simulation figures for these
cases): 2 Hz error <= 2.0e-3 Nm nominal and <= 4.0e-3 Nm on every model; worst over 0-5 Hz
(nominal) below the paper-bound designs' 0.045 / 0.025 / 0.013 Nm (their DesignMetrics,
recorded in the issue).
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.cli import main
from sea_impedance.deploy import discretize, sampled_data_check

P = si.PAPER_PLATFORM
FIELDS = ("J_A", "b_f", "K_s", "K_pv", "K_iv")


#: K_d / K_s, the paper's peak velocity for the case (rad/s), the paper-bound design's worst
#: error over 0-5 Hz (Nm).
CASES = ((0.3, 16.99, 0.045), (0.6, 9.811, 0.025), (0.9, 2.423, 0.013))


# One case in the fast tier, all three in the exhaustive one.
@pytest.fixture(scope="module", ids=lambda c: f"Kd={c[0]}Ks", params=[
    pytest.param(c, marks=[] if c[0] == 0.6 else [pytest.mark.slow]) for c in CASES])
def case(request):
    fraction, velocity, band_error = request.param
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1),
                            max_velocity_rad_s=velocity, max_band_error_Nm=band_error,
                            verification_samples=16)
    return request.param, si.design_for_spec(P, si.ImpedanceTarget.stiffness(fraction, P), spec)


def _own_models(n: int) -> list[si.SEAParameters]:
    rng = np.random.default_rng(424242)
    return [P.replace(**{f: getattr(P, f) * (1 + 0.1 * rng.uniform(-1, 1)) for f in FIELDS})
            for _ in range(n)]


def _loop(K, p, Kd, s, delay_s):
    """tau_L, e and omega_d per unit phi_L, and S, of the loop on model p (stiffness target)."""
    J, b, Ks, Kp, Ki = p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv
    q = J * s**2 + (b + Kp) * s + Ki + Ks
    g1, g2 = Ks * (Kp * s + Ki) / (s * q), -Ks * (J * s**2 + (b + Kp) * s + Ki) / q
    A, B, C, D = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    k = np.array([(C @ np.linalg.solve(x * np.eye(A.shape[0]) - A, B) + D)[0] for x in s])
    d = np.exp(-s * delay_s)
    S = 1.0 / (1.0 + g1 * d * (k[:, 1] - k[:, 0]))
    tau = (g1 * d * k[:, 1] * (-Kd) + g2) * S
    e = -Kd - tau
    v = k[:, 0] * tau + k[:, 1] * e
    return tau, e, v, S


def test_targets_of_the_issue_on_models_the_design_did_not_use(case):
    (_, cap, band_error), design = case
    K, Kd = design.controller, design.target.K_d
    band = np.logspace(-1, math.log10(5.0), 1500)
    hand = np.array([2j * np.pi * 2.0])
    wide = 2j * np.pi * np.logspace(-2, math.log10(499.0), 3000)
    nominal_error = None
    for i, p in enumerate([P, *_own_models(12)]):
        # stable: the eigenvalues of the continuous physical loop (no delay) ...
        loop = si.closed_loop_physical(K, params=p, target=design.target)
        assert np.max(np.linalg.eigvals(np.asarray(loop.A)).real) < 0.0
        for delay in (0.0, 1.5e-3):
            tau, e, v, _ = _loop(K, p, Kd, hand, delay)
            error, velocity = 2.0 * abs(e[0]), 2.0 * abs(v[0])
            assert error <= 4.0e-3, (i, delay, error)
            assert velocity <= (cap if i == 0 else p.velocity_limit) * 1.001, (i, velocity)
            if i == 0 and delay == 0.0:
                nominal_error = error
            tau_b, *_ = _loop(K, p, Kd, 2j * np.pi * band, delay)
            Z = tau_b / (-2j * np.pi * band)
            assert np.min(Z.real) >= -1e-9 * np.max(np.abs(Z)), (i, delay)     # passive in band
            *_, S = _loop(K, p, Kd, wide, delay)
            assert np.max(np.abs(S)) <= 2.0 * 1.01, (i, delay, np.max(np.abs(S)))
    assert nominal_error <= 2.0e-3
    # ... and the sampled-data loop at 1 kHz with one sample of delay, on the same models
    dc = discretize(K, 1000.0)
    for p in [P, *_own_models(12)]:
        check = sampled_data_check(dc, 1000.0, params=p, target=design.target,
                                   computation_delay=True)
        assert check.stable and check.discrete_max_error <= 4.0e-3
    # the controller's gain above 20 Hz (both inputs), up to the Nyquist frequency
    f = np.logspace(math.log10(20.0), math.log10(500.0), 800)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    gains = [np.abs(C @ np.linalg.solve(2j * np.pi * x * np.eye(A.shape[0]) - A, B) + D).max()
             for x in f]
    assert max(gains) <= 1e4 * 1.001
    # worst over 0-5 Hz, nominal, below the paper-bound design's
    assert design.metrics.worst_band_error_Nm <= band_error


def test_the_design_carries_its_spec_and_robust_figures(case, tmp_path):
    (_, cap, _), design = case
    r = design.metrics.robust
    assert r["all_stable"] and r["all_passive"] and r["models"] == 1 + 32 + 16
    assert r["worst_peak_sensitivity"] <= 2.0 and r["rate_hz"] == 1000.0
    assert design.spec.max_velocity_rad_s == cap
    assert any("specification design" in n for n in design.notes)
    path = design.save(tmp_path / "K.json")
    data = json.loads(path.read_text())
    assert data["spec"]["uncertainty"] == {f: 0.1 for f in sorted(FIELDS)}
    assert data["metrics"]["robust"]["all_passive"] is True
    again = si.load_design(path)
    assert again.spec == design.spec and again.metrics.robust == design.metrics.robust
    np.testing.assert_array_equal(np.asarray(again.controller.A), np.asarray(design.controller.A))
    # a hand-edited controller: the recorded robust check no longer applies
    data["controller"]["D"][0][1] += 1.0
    path.write_text(json.dumps(data))
    edited = si.load_design(path)
    assert edited.metrics.robust is None
    assert any("recorded robust check no longer applies" in n for n in edited.notes)


# Known limitation (open, issue 24): the constraint named is the one furthest from its bound
# at the optimizer's closest point, which depends on the optimizer's path: on an AMD EPYC
# (OpenBLAS Haswell kernels) that point misses the passivity margin by more (-14.6 deg) and
# the message names it instead of the velocity that no controller can meet.
@pytest.mark.xfail(strict=False, raises=AssertionError,
                   reason="known limitation on some machines: the binding constraint named "
                   "depends on the optimizer's path (issue 24)")
@pytest.mark.slow
def test_an_unreachable_spec_names_the_binding_constraint():
    # the nominal peak velocity for 2 rad at 2 Hz cannot be 1 rad/s at K_d = 0.3 K_s: perfect
    # tracking alone needs about 16.6 rad/s
    spec = si.ImpedanceSpec(max_velocity_rad_s=1.0, verification_samples=0)
    with pytest.raises(si.InfeasibleSpecificationError,
                       match=r"binding constraint is the nominal velocity command \(rad/s\): "
                             r"best reached 1[0-9]\.\d+, asked 1\b") as info:
        si.design_for_spec(P, si.ImpedanceTarget.stiffness(0.3, P), spec, attempts=1)
    assert not re.search(r"\bnan\b", str(info.value)) and info.value.best_achievable > 10.0


def test_a_damping_beyond_the_motor_names_its_velocity_limit():
    """B_d = 2 b_f at 2 rad, 2 Hz asks the motor for more than its 44 rad/s on the models
    (a sweep over B_d found this edge): the message names that, not a NaN."""
    t = si.ImpedanceTarget(K_d=0.6 * P.K_s, B_d=2.0 * P.b_f)
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1),
                            verification_samples=0)
    with pytest.raises(si.InfeasibleSpecificationError,
                       match=r"after 1 round\(s\); the binding constraint is the velocity "
                             r"command on a design model, as a fraction of its velocity limit: "
                             r"best reached 1\.\d+, asked 1\. No numbers of the design's "
                             r"structure meet every constraint on the \d+ design models"):
        si.design_for_spec(P, t, spec)


def test_bad_input_is_refused():
    t = si.ImpedanceTarget.stiffness(0.3, P)
    with pytest.raises(si.InvalidParameterError, match=r"params must be SEAParameters"):
        si.design_for_spec("paper", t)  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"spec must be an ImpedanceSpec"):
        si.design_for_spec(P, t, {"rate_hz": 1000})  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"the target is zero \(transparency\)"):
        si.design_for_spec(P, si.ImpedanceTarget(K_d=0.0))


@pytest.mark.slow
def test_cli_specification_mode(tmp_path, capsys):
    out = tmp_path / "K.json"
    assert main(["design", "--kd-fraction", "0.3", "--robust", "0.1", "--max-velocity", "16.99",
                 "--verify-samples", "4", "--order", "10", "--max-band-error", "0.045",
                 "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["spec"]["max_order"] == 10 and data["spec"]["max_band_error_Nm"] == 0.045
    assert len(data["controller"]["A"]) <= 10
    assert data["metrics"]["worst_band_error_Nm"] <= 0.045
    robust = data["metrics"]["robust"]
    assert set(robust) >= {"models", "all_stable", "all_passive", "worst_tracking_error_Nm",
                           "worst_peak_velocity_rad_s", "worst_passivity_margin_deg"}
    assert robust["models"] == 1 + 32 + 4 and robust["all_passive"]
    capsys.readouterr()
    assert main(["design", "--kd-fraction", "0.3", "--robust", "0.1", "--gamma-e", "0.05"]) == 2
    assert "drop --gamma-e or the specification options" in capsys.readouterr().err



@pytest.mark.parametrize("at_upper_bound", [False, True], ids=["interior", "upper-bound"])
def test_the_design_jacobian_is_scipys_forward_difference(at_upper_bound):
    # The specification design hands SLSQP its own Jacobian (the value at the point reused,
    # the log-error column exact, the loop's stability margins reused where C_fb does not
    # move). It must be the forward difference SLSQP computes itself (scipy's
    # approx_derivative with SLSQP's absolute step, backwards at an upper bound), on a fresh
    # problem so that no cached value helps it.
    from scipy.optimize._numdiff import approx_derivative

    from sea_impedance.design.spec import _BOUNDS, _FD_STEP, _STARTS, _T_BOUNDS, _Problem
    from sea_impedance.loop import ModelGrid

    target = si.ImpedanceTarget.stiffness(0.6, P)
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")))
    weights = si.Weights.for_actuator(P, target)
    margins = {"sensitivity": 1.94, "passivity_buffer_deg": 0.1, "velocity": 0.995,
               "band_error": 0.97, "gain": 9700.0, "pole": 0.98}
    start = _STARTS[1]
    y = np.array([math.log(v) for v in start[:5]] + [start[5], math.log(start[6]), -3.0])
    if at_upper_bound:
        y[5] = _BOUNDS[5][1]          # the damping at its upper bound: a backward step
    bounds = np.array([*_BOUNDS, _T_BOUNDS]).T

    def fresh():
        return _Problem(P, target, spec, ModelGrid.for_design(P, target, weights, spec))

    mine = fresh().constraint_jacobian(y, margins)
    reference = fresh()
    theirs = approx_derivative(lambda v: reference._constraint_values(v, margins), y,
                               method="2-point", abs_step=_FD_STEP, bounds=tuple(bounds))
    assert mine.shape == theirs.shape == (fresh().constraints(y, margins).size, y.size)
    np.testing.assert_allclose(mine, theirs, rtol=1e-6, atol=1e-6 * np.abs(theirs).max())
    # the cached stability margins are those computed afresh
    problem = fresh()
    x = y[:-1].copy()
    first = problem.stability(x).copy()
    x[5] += 0.5                       # the damping: C_fb unchanged, the cache answers
    np.testing.assert_array_equal(problem.stability(x), first)
    np.testing.assert_array_equal(fresh().stability(x), first)
    x[0] += 0.01                      # the crossover: C_fb moves
    assert not np.array_equal(problem.stability(x), first)
    np.testing.assert_array_equal(problem.stability(x), fresh().stability(x))

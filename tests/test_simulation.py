"""Tests of sea_impedance.analysis.simulation.

Reference values: the analytic frequency response of the closed loop (python-control's
own evaluation), python-control's ``forced_response`` as a peer simulator, scipy's
``expm`` and ``solve_ivp``, hand-derived derivatives of the scenarios, and the
simulation figures of Yu and Zou (2017), Section 4.1.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.linalg as la
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

import sea_impedance as si
from sea_impedance.analysis.simulation import _discretize, _propagate, simulate
from sea_impedance.errors import DimensionError, InvalidParameterError, SeaImpedanceError
from sea_impedance.loop import PHYSICAL_OUTPUTS, closed_loop_physical, physical_loop
from sea_impedance.model.motion import Chirp, Multisine, RecordedMotion, Sinusoid, ideal_desired_torque

P = si.PAPER_PLATFORM
STIFFNESS_CASES = ("stiffness-0.3", "stiffness-0.6", "stiffness-0.9")


@pytest.fixture(scope="module")
def designs(paper_designs):
    """The paper's three stiffness cases designed at the paper's bounds (Section 4.1)."""
    return paper_designs


def _amplitude(t, x, omega):
    """Least-squares amplitude of the omega component of x(t) (offset fitted too)."""
    M = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(M, x, rcond=None)
    return math.hypot(coef[0], coef[1])


# --------------------------------------------------------------------------- linear sim


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_steady_state_amplitude_matches_frequency_response(designs, name):
    """Simulated tau_L, omega_d and e amplitudes equal 2 |T(j 4 pi)| after the transient.

    Reference: python-control's evaluation of the closed loop at s = j 2 pi 2.
    """
    case, target, weights, result = designs[name]
    sc = Sinusoid()
    res = simulate(result, sc, params=P, target=target, weights=weights, duration=16.0, settle=12.0)
    cl = closed_loop_physical(result, params=P, target=target, weights=weights)
    H = cl(1j * sc.omega)
    steady = res.t >= 12.0
    for signal in ("tau_L", "omega_d", "e", "omega_A"):
        expected = sc.amplitude_rad * abs(H[PHYSICAL_OUTPUTS.index(signal), 0])
        got = _amplitude(res.t[steady], getattr(res, signal)[steady], sc.omega)
        assert_allclose(got, expected, rtol=1e-4, err_msg=signal)


def test_matches_forced_response_with_all_inputs(designs):
    """Peer: control.forced_response on the same loop, with motion, disturbance and noise."""
    _, target, weights, result = designs["stiffness-0.6"]
    sc = Multisine(amplitude_rad=1.5, n_components=7, seed=3)
    t = np.arange(0, 3001) * 1e-3
    d = 0.5 * np.sin(2 * np.pi * 7 * t)
    res = simulate(result, sc, params=P, target=target, weights=weights, duration=3.0, disturbance=d,
                   noise=lambda tt: 1e-3 * np.cos(2 * np.pi * 31 * tt))
    cl = closed_loop_physical(result, params=P, target=target, weights=weights)
    peer = control.forced_response(cl, res.t, np.vstack([res.phi_L, res.d, res.n]))
    for i, signal in enumerate(PHYSICAL_OUTPUTS):
        ref = peer.outputs[i]
        assert_allclose(getattr(res, signal), ref, rtol=0, atol=1e-9 * np.abs(ref).max(),
                        err_msg=signal)


def test_zoh_is_step_invariant(designs):
    """With method='zoh' a constant input gives the exact continuous step response.

    Reference: x(t) = int_0^t e^{A s} ds B u, from scipy's expm of the augmented matrix.
    """
    _, target, weights, result = designs["stiffness-0.9"]
    step = RecordedMotion(time_s=[0.0, 1.0], phi_L_rad=[0.1, 0.1])
    res = simulate(result, step, params=P, target=target, weights=weights,
                   duration=1.0, dt=1e-2, method="zoh")
    loop = physical_loop(result, params=P, target=target, weights=weights)
    n = loop.A.shape[0]
    u = np.array([0.1, 0.0, 0.0])
    for k in (1, 7, 50, 100):
        tk = res.t[k]
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = loop.A * tk, loop.B @ u * tk
        x = la.expm(M)[:n, n]
        y = loop.C @ x + loop.D @ u
        assert_allclose([res.tau_L[k], res.omega_d[k]], y[[0, 3]], rtol=1e-9, atol=1e-14)


def test_stiffness_loop_equals_design_model(designs):
    """For W_phi = 1 the physical loop is the design model up to the W_d, W_n scalings."""
    _, target, weights, result = designs["stiffness-0.3"]
    cl = closed_loop_physical(result, params=P, target=target, weights=weights)
    we, wd, wn = (float(np.asarray(w.D).ravel()[0]) if w.nstates == 0 else None
                  for w in (weights.W_e, weights.W_d, weights.W_n))
    assert we is None and wd is not None and wn is not None
    for f in (0.05, 0.5, 2.0, 20.0, 200.0):
        s = 2j * np.pi * f
        H_phys = cl(s)[PHYSICAL_OUTPUTS.index("e")]          # e from [phi_L, d, n]
        H_design = result.closed_loop(s)[0]                   # z_e from [phi_L, d, n]
        W_e = weights.W_e(s)
        assert_allclose(W_e * H_phys * np.array([1.0, wd, wn]), H_design, rtol=1e-7)


def test_block_propagation_equals_plain_recursion():
    """The lifted propagation equals x+ = A x + B u step by step, for any length."""
    rng = np.random.default_rng(0)
    n, p, q = 5, 2, 3
    A = rng.normal(size=(n, n))
    A = 0.9 * A / max(abs(np.linalg.eigvals(A)))
    B, C, D = rng.normal(size=(n, p)), rng.normal(size=(q, n)), rng.normal(size=(q, p))
    for N in (1, 3, 31, 64, 1001):
        u = rng.normal(size=(N, p))
        x0 = rng.normal(size=n)
        y_ref, x = np.empty((N, q)), x0.copy()
        for k in range(N):
            y_ref[k] = C @ x + D @ u[k]
            x = A @ x + B @ u[k]
        assert_allclose(_propagate(A, B, C, D, u, x0), y_ref, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("method", ["zoh", "foh"])
def test_hold_discretization_matches_scipy_cont2discrete(method):
    """The exact hold discretization gives the outputs of scipy.signal.cont2discrete."""
    from scipy.signal import cont2discrete

    rng = np.random.default_rng(1)
    n, m, dt, N = 9, 3, 1e-3, 200
    A = rng.normal(size=(n, n)) * 30.0 - np.diag(np.logspace(0, 3, n))
    B, C, D = rng.normal(size=(n, m)), rng.normal(size=(2, n)), rng.normal(size=(2, m))
    u = rng.normal(size=(N, m))
    phi, g0, g1 = _discretize(A, B, dt, method)
    x, ours = np.zeros(n), []
    for k in range(N):
        ours.append(C @ x + D @ u[k])
        x = phi @ x + g0 @ u[k] + (g1 @ u[k + 1] if k + 1 < N else 0.0)
    Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), dt, method=method)
    xi, theirs = np.zeros(n), []
    if method == "foh":     # scipy's foh state is x - G1 u, so x = 0 means xi = -G1 u[0]
        xi = -(g1 @ u[0])
    for k in range(N):
        theirs.append(Cd @ xi + Dd @ u[k])
        xi = Ad @ xi + Bd @ u[k]
    assert_allclose(np.array(ours), np.array(theirs), rtol=1e-9, atol=1e-12)


# --------------------------------------------------------------------------- paper cases


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_paper_cases_no_worse_than_paper(designs, name):
    """Max tracking error and max control input at the paper's bounds (Section 4.1).

    Paper: 0.3 K_s: 0.0233 Nm, 16.9859 rad/s; 0.6 K_s: 0.0130 Nm, 9.8110 rad/s;
    0.9 K_s: 0.0060 Nm, 2.4232 rad/s; peak desired torque 0.0580 / 0.0870 Nm.
    Checked over the steady state and over the whole run including the transient.
    """
    case, target, weights, result = designs[name]
    res = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=10.0)
    steady, whole = res.metrics(), res.metrics(settle=0.0)
    print(f"\n{name}: {steady.summary()}\n  whole run: max error "
          f"{whole.max_tracking_error:.4g} Nm, max |omega_d| {whole.max_velocity_command:.4g} "
          f"rad/s (paper {case.sim_max_error} Nm, {case.sim_max_velocity} rad/s)")
    for m in (steady, whole):
        assert m.max_tracking_error <= case.sim_max_error
        assert m.max_velocity_command <= case.sim_max_velocity
        assert not m.velocity_limit_reached
    if case.sim_max_desired_torque is not None:
        assert_allclose(steady.peak_desired_torque, case.sim_max_desired_torque, rtol=2e-3)
    assert_allclose(steady.max_ideal_tracking_error, steady.max_tracking_error, rtol=1e-12)
    assert 0 < steady.rms_tracking_error < steady.max_tracking_error


# --------------------------------------------------------------------------- nonlinear


def test_nonlinear_without_saturation_equals_linear(designs):
    _, target, weights, result = designs["stiffness-0.6"]
    lin = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=3.0)
    nl = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=3.0, nonlinear=True)
    assert not nl.saturated.any()
    np.testing.assert_array_equal(nl.tau_L, lin.tau_L)
    np.testing.assert_array_equal(nl.omega_command, lin.omega_d)


def test_saturation_matches_continuous_reference(designs):
    """An 8 Hz, 2 rad motion saturates the 0.3 K_s design; compare with solve_ivp.

    Reference: the continuous loop with the command clip(omega_d, -44, 44) rad/s
    integrated by DOP853 at rtol 1e-10. The simulator resolves the switching
    instants to dt = 1 ms, so agreement is O(dt): 1e-3 of full scale is asked.
    """
    _, target, weights, result = designs["stiffness-0.3"]
    sc = Sinusoid(amplitude_rad=2.0, frequency_hz=8.0)
    res = simulate(result, sc, params=P, target=target, weights=weights,
                   duration=1.0, settle=0.5, nonlinear=True)
    assert res.saturated.mean() > 0.2
    assert np.all(np.abs(res.omega_command) <= P.velocity_limit)
    assert res.metrics().velocity_limit_reached
    loop = physical_loop(result, params=P, target=target, weights=weights)
    L = P.velocity_limit

    def rhs(t, x):
        w = np.array([sc.phi_L(t), 0.0, 0.0])
        request = loop.C[3] @ x + loop.D[3] @ w
        return loop.A @ x + loop.B @ w + loop.b_v * (np.clip(request, -L, L) - request)

    sol = solve_ivp(rhs, (0.0, 1.0), np.zeros(loop.A.shape[0]), t_eval=res.t, method="DOP853",
                    rtol=1e-10, atol=1e-12, max_step=2e-4)
    w = np.column_stack([res.phi_L, res.d, res.n])
    Y = sol.y.T @ loop.C.T + w @ loop.D.T
    for i, signal in enumerate(PHYSICAL_OUTPUTS):
        ref = Y[:, i]
        assert np.max(np.abs(getattr(res, signal) - ref)) <= 1.5e-3 * np.abs(ref).max(), signal
    lin = simulate(result, sc, params=P, target=target, weights=weights, duration=1.0, settle=0.5)
    assert np.max(np.abs(lin.omega_d - res.omega_d)) > 1.0      # saturation changed the run


# --------------------------------------------------------------------------- scenarios


def _central_difference(f, t, h=1e-5):
    return (f(t + h) - f(t - h)) / (2 * h)


@pytest.mark.parametrize("scenario", [
    Sinusoid(amplitude_rad=0.7, frequency_hz=3.0, phase_rad=0.4),
    Multisine(band_hz=(0.5, 5.0), amplitude_rad=2.0, n_components=6, seed=11),
    Chirp(f0_hz=0.2, f1_hz=4.0, amplitude_rad=1.0, sweep_time_s=2.0),
])
def test_scenario_derivatives_are_consistent(scenario):
    t = np.linspace(0.01, 3.0, 301)          # spans the end of the chirp sweep at 2 s
    phi, dphi, ddphi = scenario.derivatives(t)
    assert_allclose(phi, scenario.phi_L(t), rtol=0, atol=1e-15)
    assert_allclose(dphi, _central_difference(scenario.phi_L, t), rtol=1e-6, atol=1e-6)
    first = lambda tt: scenario.derivatives(tt)[1]  # noqa: E731
    mask = np.abs(t - 2.0) > 1e-3            # the chirp's d2phi jumps at the sweep end
    assert_allclose(ddphi[mask], _central_difference(first, t)[mask], rtol=1e-5, atol=1e-4)


def test_multisine_band_and_bound():
    ms = Multisine(band_hz=(1.0, 5.0), amplitude_rad=2.0, n_components=8, seed=2)
    assert_allclose(ms.frequencies_hz, 1.0 + 0.5 * np.arange(1, 9))
    assert np.all(np.abs(ms.phi_L(np.linspace(0, 20, 20001))) <= 2.0)
    assert ms == Multisine(band_hz=(1.0, 5.0), amplitude_rad=2.0, n_components=8, seed=2)
    assert not np.allclose(ms.phi_L(np.arange(5.0)), Multisine(
        band_hz=(1.0, 5.0), amplitude_rad=2.0, n_components=8, seed=3).phi_L(np.arange(5.0)))


def test_chirp_sweeps_then_holds_the_end_frequency():
    ch = Chirp(f0_hz=1.0, f1_hz=3.0, amplitude_rad=0.5, sweep_time_s=1.0)
    _, dphi0, _ = ch.derivatives(np.array([0.0]))
    assert_allclose(dphi0, 0.5 * 2 * np.pi * 1.0)                 # theta(0) = 0: A * 2 pi f0
    t = np.linspace(1.0, 3.0, 201)
    assert_allclose(ch.phi_L(t + 1 / 3.0), ch.phi_L(t), atol=1e-12)  # period 1/f1 after T
    eps = 1e-9                                # continuous at T: jump no larger than slope * 2 eps
    jump = abs(ch.phi_L(np.array([1 + eps]))[0] - ch.phi_L(np.array([1 - eps]))[0])
    assert jump <= 1.01 * 2 * eps * 0.5 * 2 * np.pi * 3.0


def test_ideal_torque_of_a_general_target_is_analytic():
    target = si.paper_case("general").target(P)
    sc = Sinusoid(amplitude_rad=2.0, frequency_hz=2.0)
    t = np.linspace(0, 1, 101)
    w = sc.omega
    expected = -((target.K_d - target.M_d * w**2) * 2 * np.sin(w * t)
                 + target.B_d * 2 * w * np.cos(w * t))
    assert_allclose(ideal_desired_torque(target, sc, t), expected, rtol=1e-13, atol=1e-16)
    rec = RecordedMotion(time_s=t, phi_L_rad=sc.phi_L(t))
    assert ideal_desired_torque(target, rec, t) is None
    stiff = si.ImpedanceTarget(K_d=0.02)
    assert_allclose(ideal_desired_torque(stiff, rec, t), -0.02 * sc.phi_L(t), atol=1e-15)


def test_general_target_desired_torque_is_filtered(designs):
    """tau_d = -P_d W_phi phi_L (implementable) vs the ideal -P_d phi_L, at 2 Hz.

    Reference: P_d(jw) W_phi(jw) with W_phi = (500/(s+500))^2 evaluated by hand. The
    inertia term differentiates the linearly interpolated input, so the deviation
    from the continuous steady state falls as dt^2 (documented in ``simulate``).
    """
    _, _, _, result = designs["stiffness-0.9"]
    target = si.paper_case("general").target(P)
    w = 2 * np.pi * 2.0
    s = 1j * w
    H = -(target.M_d * s**2 + target.B_d * s + target.K_d) * (500 / (s + 500))**2
    deviation = {}
    for dt in (1e-3, 1e-4):
        res = simulate(result, Sinusoid(), params=P, target=target,
                       weights=si.Weights.paper(P, target), duration=7.0, settle=6.0, dt=dt)
        steady = res.t >= 6.0
        exact = 2.0 * np.imag(H * np.exp(1j * w * res.t[steady]))
        deviation[dt] = np.max(np.abs(res.tau_d[steady] - exact))
    assert deviation[1e-4] <= 1e-4 * 2.0 * abs(H)
    assert_allclose(deviation[1e-3] / deviation[1e-4], 100.0, rtol=0.05)   # the dt^2 law
    m = res.metrics()
    assert m.max_ideal_tracking_error is not None
    assert m.max_ideal_tracking_error != m.max_tracking_error


# --------------------------------------------------------------------------- recorded motion


def test_recorded_motion_from_csv(tmp_path):
    path = tmp_path / "motion.csv"
    path.write_text("time,phi_L,comment\n0.0,0.0,start\n\n0.5,1.0,x\n1.0,0.0,end\n")
    rec = RecordedMotion.from_csv(path)
    assert rec.duration == 1.0 and rec.source == str(path)
    assert_allclose(rec.phi_L(np.array([0.0, 0.25, 0.5, 0.75, 1.0])), [0, 0.5, 1, 0.5, 0])
    with pytest.raises(ValueError):
        rec.time_s[0] = 3.0                                  # stored read-only


def test_recorded_motion_drives_a_simulation(designs, tmp_path):
    _, target, weights, result = designs["stiffness-0.9"]
    t = np.arange(0, 2001) * 1e-3
    path = tmp_path / "sine.csv"
    path.write_text("time,phi_L\n" + "\n".join(f"{a:.17g},{b:.17g}" for a, b in
                                               zip(t, Sinusoid().phi_L(t), strict=True)))
    rec = simulate(result, RecordedMotion.from_csv(path), params=P, target=target, weights=weights,
                   duration=2.0)
    ana = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=2.0)
    assert_allclose(rec.tau_L, ana.tau_L, rtol=0, atol=1e-12)
    with pytest.raises(InvalidParameterError, match="outside the recording"):
        simulate(result, RecordedMotion.from_csv(path), params=P, target=target, weights=weights,
                 duration=2.5)


@pytest.mark.parametrize("content, message", [
    ("t,phi\n0,0\n1,1\n", r"lacks the column\(s\) \['time', 'phi_L'\]"),
    ("time,phi_L\n0,0\n0.1,abc\n", r"line 3: phi_L is 'abc', not a number"),
    ("time,phi_L\n0,0\n0.2,1\n0.1,2\n", r"line 4: time 0.1 s does not increase"),
    ("time,phi_L\n0,0\n0.1,1\n0.1,2\n", r"line 4: time 0.1 s does not increase"),
    ("time,phi_L\n0,0\n0.1,nan\n", r"line 3: phi_L is nan; every value must be finite"),
    ("time,phi_L\n0,0\n0.1,1,7\n", r"line 3: 3 field\(s\) but the header has 2"),
    ("time,phi_L\n0,0\n", r"at least two samples, got 1"),
    ("", r"is empty"),
])
def test_csv_errors_name_the_line(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(InvalidParameterError, match=message):
        RecordedMotion.from_csv(path)


def test_csv_missing_file(tmp_path):
    with pytest.raises(InvalidParameterError, match="does not exist"):
        RecordedMotion.from_csv(tmp_path / "nope.csv")


def test_recorded_motion_array_errors():
    with pytest.raises(DimensionError, match="time_s has 3 samples but phi_L_rad has 2"):
        RecordedMotion(time_s=[0, 1, 2], phi_L_rad=[0, 1])
    with pytest.raises(InvalidParameterError, match="sample 2: time 1.0 s does not increase"):
        RecordedMotion(time_s=[0, 1, 1], phi_L_rad=[0, 1, 2])


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize("make, message", [
    (lambda: Sinusoid(amplitude_rad=-1.0), r"Sinusoid.amplitude_rad \(rad\) must be positive"),
    (lambda: Sinusoid(frequency_hz=float("nan")), r"Sinusoid.frequency_hz \(Hz\) must be finite"),
    (lambda: Multisine(band_hz=(5.0, 1.0)), r"f_lo < f_hi, got \(5.0, 1.0\)"),
    (lambda: Multisine(n_components=0), "n_components must be at least 1"),
    (lambda: Multisine(seed=1.5), "seed must be an integer"),
    (lambda: Multisine(band_hz=3.0), "must be a pair"),
    (lambda: Chirp(sweep_time_s=0.0), r"Chirp.sweep_time_s \(s\) must be positive"),
])
def test_scenario_validation(make, message):
    with pytest.raises(InvalidParameterError, match=message):
        make()


def test_simulate_validation(designs):
    _, target, weights, result = designs["stiffness-0.6"]
    sc = Sinusoid()
    cases = [
        (dict(duration=-1.0), InvalidParameterError, r"duration \(s\) must be positive"),
        (dict(duration=1.0, dt=2.0), InvalidParameterError, "exceeds the duration"),
        (dict(duration=1.0, method="rk4"), InvalidParameterError, "'foh' or 'zoh'"),
        (dict(duration=1.0, settle=1.0), InvalidParameterError, "choose settle < duration"),
        (dict(duration=1.0, nonlinear="yes"), InvalidParameterError, "True or False"),
        (dict(duration=1.0, disturbance=np.zeros(5)), DimensionError,
         r"one value per time sample \(1001\)"),
        (dict(duration=1.0, noise=lambda t: t * np.nan), InvalidParameterError,
         r"noise n \(rad\) is not finite at t = 0 s"),
    ]
    for kwargs, error, message in cases:
        with pytest.raises(error, match=message):
            simulate(result, sc, params=P, target=target, weights=weights, **kwargs)
    with pytest.raises(InvalidParameterError, match="scenario must provide phi_L"):
        simulate(result, object(), params=P, target=target, weights=weights, duration=1.0)
    with pytest.raises(DimensionError, match=r"\[tau_L, e\] \(2 inputs\)"):
        simulate(control.ss([], [], [], [[1.0]]), sc, params=P, target=target, weights=weights, duration=1.0)
    with pytest.raises(InvalidParameterError, match="continuous-time"):
        simulate(control.ss([], [], [], [[0.0, 0.0]], dt=1e-3), sc, params=P, target=target, weights=weights,
                 duration=1.0)
    with pytest.raises(InvalidParameterError, match="must be SEAParameters"):
        closed_loop_physical(result, params="paper", target=target, weights=weights)
    res = simulate(result, sc, params=P, target=target, weights=weights, duration=1.0)
    with pytest.raises(InvalidParameterError, match="leaves no samples"):
        res.metrics(settle=2.0)
    assert issubclass(InvalidParameterError, SeaImpedanceError)


def test_disturbance_forms_agree(designs):
    _, target, weights, result = designs["stiffness-0.9"]
    t = np.arange(0, 1001) * 1e-3
    f = lambda tt: 0.3 * np.sin(2 * np.pi * 5 * tt)  # noqa: E731
    a = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=1.0, disturbance=f)
    b = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=1.0, disturbance=f(t))
    c = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=1.0, disturbance=0.2)
    np.testing.assert_array_equal(a.tau_L, b.tau_L)
    assert_allclose(c.d, 0.2)
    assert not np.allclose(a.tau_L, simulate(result, Sinusoid(), params=P, target=target, weights=weights,
                                             duration=1.0).tau_L)


def test_default_settle_and_loop_names(designs):
    _, target, weights, result = designs["stiffness-0.9"]
    cl = closed_loop_physical(result, params=P, target=target, weights=weights)
    assert cl.input_labels == ["phi_L", "d", "n"]
    assert cl.output_labels == list(PHYSICAL_OUTPUTS)
    slowest = np.min(np.abs(np.linalg.eigvals(cl.A).real))
    res = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=4.0)
    assert_allclose(res.settle, min(2.0, 5.0 / slowest))
    res_long = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=30.0)
    assert_allclose(res_long.settle, 5.0 / slowest)
    assert res.stable and res.dt == pytest.approx(1e-3)

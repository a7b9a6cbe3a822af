"""Robustness probes: other actuators, other plants, bad input, the CLI.

Passing tests are regression guards found by seeded random probing; each
``xfail(strict=True)`` is a reproduced bug, kept so that the fix is noticed.
Every synthesis result is re-checked here without the package's own
verification: the closed loop from python-control's ``lft``, stability from
its eigenvalues, the H-infinity norm from a dense frequency sweep and the H2
norm from a Lyapunov equation solved with scipy.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import warnings

import control
import numpy as np
import pytest
import scipy.linalg as la
from reference_plants import sigma_max_sweep

import sea_impedance as si
from sea_impedance.cli import main

PAPER = si.SEAParameters.paper()
FIELDS = ("J_A", "b_f", "K_s", "K_pv", "K_iv", "r", "K_g", "velocity_limit")


# --------------------------------------------------------------------------- helpers


def _h2_reference(A, B, C):
    """H2 norm computed here, with the tolerance it can be trusted to.

    The controllability Gramian when the observability Gramian agrees with it;
    for a stiff or nearly defective loop, where the two disagree, a dense
    trapezoid of ||G(jw)||_F^2 over log frequency (200k points, batched solves).
    """
    Wc = la.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = la.solve_continuous_lyapunov(A.T, -C.T @ C)
    vc, vo = float(np.trace(C @ Wc @ C.T)), float(np.trace(B.T @ Wo @ B))
    if vc > 0 and abs(vc - vo) <= 1e-7 * max(vc, vo):
        return float(np.sqrt(vc)), 1e-5
    mags = np.abs(np.linalg.eigvals(A))
    w = np.logspace(np.log10(mags.min()) - 5, np.log10(mags.max()) + 5, 200_001)
    f = np.empty_like(w)
    eye = np.eye(A.shape[0])
    for i in range(0, w.size, 5000):
        chunk = w[i:i + 5000]
        G = C[None] @ np.linalg.solve(1j * chunk[:, None, None] * eye[None] - A[None],
                                      np.broadcast_to(B, (chunk.size, *B.shape)))
        f[i:i + chunk.size] = np.sum(np.abs(G) ** 2, axis=(1, 2))
    return float(np.sqrt(np.trapezoid(f * w, np.log(w)) / np.pi)), 1e-4


def recheck(sys_, nu, ny, n_zinf, n_z2, res, *, hinf_bound=None, h2_bound=None, rtol=1e-6):
    """Independent re-check; returns (hinf by sweep, h2 by Lyapunov)."""
    cl = sys_.lft(res.controller, nu=nu, ny=ny)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (cl.A, cl.B, cl.C, cl.D))
    poles = np.linalg.eigvals(A)
    assert poles.size == 0 or poles.real.max() < 0.0, f"unstable closed loop {poles.real.max()}"
    assert res.stable
    hinf = h2 = None
    if n_zinf:
        rows = slice(0, n_zinf)
        omega = np.concatenate([[0.0], np.logspace(-6, 8, 5000), np.abs(poles)])
        if np.isfinite(res.peak_frequency):
            omega = np.append(omega, res.peak_frequency)
        hinf = max(float(sigma_max_sweep(A, B, C[rows], D[rows], omega).max()),
                   float(np.linalg.norm(D[rows], 2)))
        assert hinf <= res.hinf_norm * (1 + 1e-6), (hinf, res.hinf_norm)   # sweep is a lower bound
        assert res.hinf_norm <= hinf * (1 + 1e-3), (hinf, res.hinf_norm)   # and a dense one
        for bound in (hinf_bound, res.certified_hinf, res.gamma_inf):
            if bound is not None:
                assert hinf <= bound * (1 + rtol), (hinf, bound)
    if n_z2:
        rows = slice(n_zinf, n_zinf + n_z2)
        assert np.all(np.abs(D[rows]) <= 1e-9 * max(1.0, np.abs(C[rows]).max())), D[rows]
        h2, tol = _h2_reference(A, B, C[rows])
        assert np.isclose(h2, res.h2_norm, rtol=tol), (h2, res.h2_norm)
        for bound in (h2_bound, res.certified_h2, res.gamma_2):
            if bound is not None:
                assert h2 <= bound * (1 + rtol), (h2, bound)
    return hinf, h2


def recheck_design(params, target, weights, res, **bounds):
    plant = si.build_impedance_plant(params, target, weights)
    return recheck(plant.sys, 1, 2, 1, 1, res, **bounds)


def random_actuator(rng, spread=1.0):
    return si.SEAParameters(**{f: getattr(PAPER, f) * 10 ** rng.uniform(-spread, spread)
                               for f in FIELDS})


def random_plant(rng):
    """A random regular plant [w; u] -> [z_inf; z_2; y] (D_yw full row rank, D21 = 0)."""
    n = int(rng.integers(2, 7))
    nu, ny = int(rng.integers(1, 3)), int(rng.integers(1, 3))
    nw, nzi, nz2 = int(rng.integers(ny, ny + 3)), int(rng.integers(nu, nu + 2)), int(rng.integers(nu, nu + 2))
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + rng.uniform(-1.5, 1.0)) * np.eye(n)
    B = rng.standard_normal((n, nw + nu))
    C = rng.standard_normal((nzi + nz2 + ny, n))
    D = np.zeros((nzi + nz2 + ny, nw + nu))
    D[:nzi, :nw] = 0.3 * rng.standard_normal((nzi, nw)) * rng.integers(0, 2)
    D[:nzi, nw:] = rng.standard_normal((nzi, nu))
    D[nzi:nzi + nz2, nw:] = rng.standard_normal((nz2, nu))
    D[nzi + nz2:, :nw] = rng.standard_normal((ny, nw))
    return control.ss(A, B, C, D), (nu, ny, nzi, nz2)


def _channels(P, dims, which):
    nu, ny, nzi, nz2 = dims
    rows = {"hinf": list(range(nzi)), "h2": list(range(nzi, nzi + nz2))}[which]
    return P[rows + list(range(nzi + nz2, nzi + nz2 + ny)), :]


# --------------------------------------------------------------------------- probe 1: other actuators


@pytest.mark.parametrize("case", ["stiffness-0.3", "stiffness-0.6", "stiffness-0.9"])
def test_paper_cases_pass_independent_recheck(case):
    c = si.paper_case(case)
    target = c.target(PAPER)
    res = si.design_impedance_controller(PAPER, target, gamma_e=c.gamma_e, gamma_u=c.gamma_u)
    recheck_design(PAPER, target, None, res, hinf_bound=c.gamma_e, h2_bound=c.gamma_u)


@pytest.mark.slow
def test_random_actuators_stiffness_designs_recheck():
    """Actuators with every Table 1 field scaled by 0.1x..10x, gamma_e a factor above the floor."""
    rng = np.random.default_rng(20240601)
    done, failures = 0, []
    for _ in range(8):
        p = random_actuator(rng)
        target = si.ImpedanceTarget(K_d=rng.uniform(0.1, 1.5) * p.K_s)
        weights = si.Weights.paper(p, target, epsilon=10 ** rng.uniform(-3, -1.5),
                                   M=rng.uniform(0.7, 2.0), omega_0=10 ** rng.uniform(1, 2.5))
        floor = si.feedthrough_floor(p, target, weights).floor
        gamma_e = rng.uniform(2.0, 3.0) * floor
        try:
            res = si.design_impedance_controller(p, target, weights=weights, gamma_e=gamma_e)
        except si.SeaImpedanceError as exc:          # anything else is a bug and fails the test
            failures.append(type(exc).__name__)
            continue
        recheck_design(p, target, weights, res, hinf_bound=gamma_e)
        # The same design with a generous H2 bound (its own certified value, 1.5x) is feasible
        # for the very same LMI, so it must succeed too.
        res2 = si.design_impedance_controller(p, target, weights=weights, gamma_e=gamma_e,
                                              gamma_u=1.5 * res.certified_h2)
        recheck_design(p, target, weights, res2, hinf_bound=gamma_e, h2_bound=1.5 * res.certified_h2)
        done += 1
    assert done >= 6, failures


@pytest.mark.slow
def test_makeweight_error_weight_designs_recheck():
    rng = np.random.default_rng(7)
    for _ in range(3):
        p = random_actuator(rng, 0.5)
        target = si.ImpedanceTarget(K_d=rng.uniform(0.2, 1.0) * p.K_s)
        eps, M = 10 ** rng.uniform(-3, -2), rng.uniform(1.0, 2.0)
        W_e = si.makeweight(1 / eps, (10 ** rng.uniform(1, 2), np.sqrt(1 / eps / M)), 1 / M, 2)
        weights = si.Weights(W_e=W_e, W_u=1 / p.velocity_limit, W_d=0.1, W_n=0.1)
        gamma_e = 3.0 * si.feedthrough_floor(p, target, weights).floor
        res = si.design_impedance_controller(p, target, weights=weights, gamma_e=gamma_e)
        recheck_design(p, target, weights, res, hinf_bound=gamma_e)


def test_large_but_finite_bounds_are_accepted():
    target = si.ImpedanceTarget(K_d=0.6 * PAPER.K_s)
    for kw in ({"gamma_e": 1e3}, {"gamma_e": 0.033, "gamma_u": 1e8}, {"gamma_u": 1e-3}):
        res = si.design_impedance_controller(PAPER, target, **kw)
        recheck_design(PAPER, target, None, res, hinf_bound=kw.get("gamma_e"),
                       h2_bound=kw.get("gamma_u"))


def test_zero_impedance_target_is_designable():
    # Regression: K_d = 0 (the transparent mode) makes y = [tau_L, -tau_L] redundant (D_yw of
    # rank 1) and every design failed with SolverError although a controller exists.
    target = si.ImpedanceTarget(K_d=0.0)
    plant = si.build_impedance_plant(PAPER, target)
    # Witness: design on tau_L alone, then ignore e; it meets gamma_e = 0.1 on the full plant.
    sub = si.mixed_synthesis(plant.sys[[0, 1, 2], :], 1, 1, 1, gamma_inf=0.1)
    K1 = sub.controller
    K = control.ss(K1.A, np.hstack([np.asarray(K1.B), np.zeros((K1.nstates, 1))]), K1.C,
                   np.hstack([np.asarray(K1.D), [[0.0]]]))
    cl = plant.sys.lft(K, nu=1, ny=2)
    assert np.linalg.eigvals(cl.A).real.max() < 0 and si.hinf_norm(cl[0, :]) <= 0.1
    res = si.design_impedance_controller(PAPER, target, gamma_e=0.1)
    recheck_design(PAPER, target, None, res, hinf_bound=0.1)


# A stiffness design whose infeasibility report contradicts a design the package itself makes.
_P17 = dict(J_A=0.000611155926310514, b_f=0.0013617979173670552, K_s=0.19180518581395997,
            K_pv=0.07754601473101518, K_iv=0.49561587388308803, r=0.06405425687599764,
            K_g=6.865651021385136, velocity_limit=96.82020523072285)


def _case17():
    p = si.SEAParameters(**_P17)
    eps, M, wc = 0.001055668597965913, 2.731539691582844, 410.0464224902003
    W_e = si.makeweight(1 / eps, (wc, np.sqrt(1 / eps / M)), 1 / M, 1)
    return p, si.ImpedanceTarget(K_d=0.21607107692351915), si.Weights(
        W_e=W_e, W_u=1 / p.velocity_limit, W_d=0.1, W_n=0.1)


# Regression (fixed, issue 7): best_achievable was ~0.48 while gamma_e=0.1 is met by a design.
@pytest.mark.slow
def test_best_achievable_is_not_contradicted_by_a_design():
    p, target, weights = _case17()
    ok = si.design_impedance_controller(p, target, weights=weights, gamma_e=0.1)
    recheck_design(p, target, weights, ok, hinf_bound=0.1)
    # Below what verified controllers reach: refused, naming a best value that the design
    # above does not contradict (the value is one a verified controller reached). The lowest
    # H-infinity norm the synthesis reaches here depends on the machine's round-off (0.01706
    # where this test was written, 0.01664 on an AMD EPYC), so the bound asked is 10 % below
    # both: at 0.015 the LMIs are infeasible.
    asked = 0.015
    with pytest.raises(si.InfeasibleSpecificationError) as info:
        si.design_impedance_controller(p, target, weights=weights, gamma_e=asked)
    best = info.value.best_achievable
    assert best is not None and asked < best <= ok.hinf_norm, str(info.value)


# --------------------------------------------------------------------------- probe 2: damping and inertia


def _general_like(hz):
    target = si.paper_case("general").target(PAPER)
    weights = si.roll_off_error_weight(si.Weights.paper(PAPER, target), cutoff_hz=hz, order=2)
    return target, weights


@pytest.mark.slow
def test_general_case_rolled_off_min_gamma_e_then_min_h2():
    target, weights = _general_like(3.0)
    a = si.design_impedance_controller(PAPER, target, weights=weights, gamma_u=43.4)
    recheck_design(PAPER, target, weights, a, h2_bound=43.4)
    b = si.design_impedance_controller(PAPER, target, weights=weights, gamma_e=1.5 * a.certified_hinf)
    recheck_design(PAPER, target, weights, b, hinf_bound=1.5 * a.certified_hinf)
    assert b.h2_norm <= a.h2_norm


def test_rolled_off_error_weight_keeps_low_cutoffs_exact():
    weights = si.roll_off_error_weight(si.Weights.paper(), cutoff_hz=5.0, order=2)
    assert weights.W_e.nstates == 3
    assert np.isclose(control.dcgain(weights.W_e), 1 / 0.005, rtol=1e-9)


# Regression (fixed): test_rolled_off_error_weight_keeps_its_dc_gain.
@pytest.mark.parametrize("hz", [500.0, 1000.0])
def test_rolled_off_error_weight_keeps_its_dc_gain(hz):
    weights = si.roll_off_error_weight(si.Weights.paper(), cutoff_hz=hz, order=2)
    assert weights.W_e.nstates == 3
    assert np.isclose(control.dcgain(weights.W_e), 1 / 0.005, rtol=1e-6)


def _damping_case():
    target = si.ImpedanceTarget(K_d=0.31 * PAPER.K_s, B_d=1.27 * PAPER.b_f)
    weights = si.Weights.paper(PAPER, target, epsilon=0.02, M=1.4, omega_0=23.0)
    weights = weights.replace(W_phi=si.lowpass(1300.0, 2))
    return target, si.roll_off_error_weight(weights, cutoff_hz=34.0, order=2)


# Regression (fixed, issue 7): a false InfeasibleSpecificationError ('no controller meets
# gamma_e=0.46; lowest reachable about 390') on the paper platform.
@pytest.mark.slow
def test_damping_target_infeasibility_claim_is_true():
    target, weights = _damping_case()
    plant = si.build_impedance_plant(PAPER, target, weights)
    # Witness: the H-infinity controller of the error channel, made strictly proper by a fast
    # low-pass, meets gamma_e = 0.46 on the full plant (with a large but finite H2 norm).
    K = si.hinf_synthesis(plant.sys[[0, 2, 3], :], 2, 1).controller * control.ss(
        control.tf([1e5], [1, 1e5]))
    cl = plant.sys.lft(K, nu=1, ny=2)
    assert np.linalg.eigvals(cl.A).real.max() < 0 and si.hinf_norm(cl[0, :]) < 0.46
    assert np.isfinite(si.h2_norm(cl[1, :]))
    ok = si.design_impedance_controller(PAPER, target, weights=weights, gamma_e=1.0)
    recheck_design(PAPER, target, weights, ok, hinf_bound=1.0)
    res = si.design_impedance_controller(PAPER, target, weights=weights, gamma_e=0.46)
    recheck_design(PAPER, target, weights, res, hinf_bound=0.46)
    assert np.isfinite(res.h2_norm)


_P7 = dict(J_A=0.00023112052546937965, b_f=0.004104210622717453, K_s=0.007882932994771585,
           K_pv=0.08437933379378215, K_iv=0.7757686799374982, r=0.020460954175487347,
           K_g=28.435446878462223, velocity_limit=32.05576709671699)


@pytest.mark.slow
# Regression (fixed): test_min_h2_feasible_when_own_design_meets_gamma_e.
def test_min_h2_feasible_when_own_design_meets_gamma_e():
    p = si.SEAParameters(**_P7)
    target = si.ImpedanceTarget(K_d=0.010360134502833573, B_d=0.002385063109539978,
                                M_d=9.646887645457681e-05)
    weights = si.Weights.paper(p, target, epsilon=0.03120410892089382, M=1.0918585571675925,
                               omega_0=21.573852611827384).replace(W_phi=si.lowpass(509.0612933572228, 2))
    weights = si.roll_off_error_weight(weights, cutoff_hz=1.5714366764432912, order=2)
    a = si.design_impedance_controller(p, target, weights=weights, gamma_u=0.48192025610205397)
    recheck_design(p, target, weights, a, h2_bound=0.48192025610205397)
    b = si.design_impedance_controller(p, target, weights=weights, gamma_e=1.5 * a.certified_hinf)
    recheck_design(p, target, weights, b, hinf_bound=1.5 * a.certified_hinf)


# --------------------------------------------------------------------------- probe 3: generic plants


def test_random_plants_hinf_h2_mixed_recheck():
    rng = np.random.default_rng(5)
    for _ in range(4):
        P, dims = random_plant(rng)
        nu, ny, nzi, nz2 = dims
        rh = si.hinf_synthesis(_channels(P, dims, "hinf"), ny, nu)
        recheck(_channels(P, dims, "hinf"), nu, ny, nzi, 0, rh)
        r2 = si.h2_synthesis(_channels(P, dims, "h2"), ny, nu)
        recheck(_channels(P, dims, "h2"), nu, ny, 0, nz2, r2)
        try:
            rm = si.mixed_synthesis(P, ny, nu, nz2, gamma_2=1.5 * r2.h2_norm)
        except si.SeaImpedanceError:
            continue
        recheck(P, nu, ny, nzi, nz2, rm, h2_bound=1.5 * r2.h2_norm)
        # The mixed optimum is an H-infinity norm under an extra constraint: never below hinf opt.
        assert rm.hinf_norm >= rh.hinf_norm * (1 - 0.01)


def _slicot(P, ny, nu, kind):
    """control.hinfsyn / h2syn in a subprocess (it can hang); closed-loop norms or None."""
    code = textwrap.dedent(f"""
        import json, sys, numpy as np, control
        d = json.loads(sys.stdin.read())
        P = control.ss(*(np.array(d[k]) for k in "ABCD"))
        K = control.hinfsyn(P, {ny}, {nu})[0] if "{kind}" == "hinf" else control.h2syn(P, {ny}, {nu})
        cl = P.lft(K, nu={nu}, ny={ny})
        print(json.dumps({{k: np.asarray(getattr(cl, k)).tolist() for k in "ABCD"}}))
    """)
    data = json.dumps({k: np.asarray(getattr(P, k)).tolist() for k in "ABCD"})
    try:
        out = subprocess.run([sys.executable, "-c", code], input=data, capture_output=True,
                             text=True, timeout=30)
    except subprocess.TimeoutExpired:
        return None
    if out.returncode:
        return None
    cl = json.loads(out.stdout)
    A, B, C, D = (np.array(cl[k], dtype=float).reshape(len(cl[k]), -1) for k in "ABCD")
    if np.linalg.eigvals(A).real.max() >= 0:
        return None
    if kind == "hinf":
        omega = np.concatenate([[0.0], np.logspace(-6, 8, 5000)])
        return float(max(sigma_max_sweep(A, B, C, D, omega).max(), np.linalg.norm(D, 2)))
    W = la.solve_continuous_lyapunov(A, -B @ B.T)
    return float(np.sqrt(np.trace(C @ W @ C.T)))


@pytest.mark.slow
def test_random_plants_match_slicot():
    pytest.importorskip("slycot")
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(5):
        P, dims = random_plant(rng)
        nu, ny, _nzi, _nz2 = dims
        for kind, f in (("hinf", si.hinf_synthesis), ("h2", si.h2_synthesis)):
            sub = _channels(P, dims, kind)
            try:
                ours = f(sub, ny, nu)
            except si.SeaImpedanceError:
                continue
            ref = _slicot(sub, ny, nu, kind)
            if ref is None or ref < 1e-9:
                continue
            value = ours.hinf_norm if kind == "hinf" else ours.h2_norm
            assert value <= ref * 1.01, (kind, value, ref)
            compared += 1
    assert compared >= 5


_REG_PLANT = dict(
    A=[[-1.4794214017215928, 0.13035548612477726, -1.0187915497039697, 0.6830295921507366,
        0.16322801708677048, 0.8106618983107764],
       [-1.248614810217789, -0.8245412597436181, 1.228812012182094, -0.27415849201463965,
        -0.022449886189613556, 0.12253140402148537],
       [0.052425841776362676, 0.9073825586472529, -2.653784303081988, -1.0808987929251592,
        -0.17601643541176454, 1.9629716106012614],
       [-0.3276088376484004, -0.9405286677684174, -0.8623668726452088, -1.789788325411034,
        1.2281937349924676, -0.6862431171352846],
       [0.22234377860987703, 0.2604827574978832, 0.5109481776803829, 0.1889545954697707,
        -0.9165482600504133, 0.7297550115357907],
       [-0.573339511502536, 2.467246400590262, -1.3218557604206154, -1.2772600633178357,
        1.075500393048241, -1.7847018627389462]],
    B=[[0.23949386164930822, -0.7659786568229704, 1.1788495919599633],
       [0.7244843782012973, 0.31160625629532607, 0.5756569780118106],
       [-0.38553954424869197, -0.5320654969001571, 1.0790150520019992],
       [-0.5983303080304652, -1.530859530658099, 0.5036996352018903],
       [-1.0125545433537233, 0.7234464210268415, -0.5512312602485658],
       [-0.8265764230720232, -0.9989850281663712, 0.5466574903276575]],
    C=[[0.778255903674282, 2.1698338318657964, -0.10630506528992473, 1.3247079550450271,
        0.37041557013123794, 0.756495271107219],
       [-0.4486969354407436, -0.6872261648937884, -0.18156942627104783, -0.7536617148527954,
        0.009123672628446803, -1.037537227525783],
       [0.023145682776247976, 0.19463421346064694, 1.833901634970986, 1.7419975764219133,
        0.5283176292541396, -0.48369688761546414],
       [0.6267964932087111, 0.8358477573655989, -0.17668025360390052, -0.8293713415874506,
        -1.7712765667292065, -0.01900007581263784]],
    D=[[0.0, -0.12875913582543813, 0.39883760477936037], [0.0, -0.06705044788563704, 1.238708631183721],
       [0.0, -0.3480604839268075, 0.94694933314951], [1.7920413979376701, 0.0, 0.0]],
)


# Regression (fixed, issue 7): h2_synthesis was ~18 % above the optimum on this regular plant
# (D12 full column rank, D_yw full row rank, D11 = D_yu = 0): 99.5 vs 84.58 reached by SLICOT
# h2syn (closed loop re-checked by Lyapunov).
def test_h2_synthesis_near_optimal_on_regular_plant():
    P = control.ss(*(np.array(_REG_PLANT[k]) for k in "ABCD"))
    res = si.h2_synthesis(P, 1, 2)
    recheck(P, 2, 1, 0, 3, res)
    assert res.h2_norm <= 84.58 * 1.01


# --------------------------------------------------------------------------- probe 4: bad input


_P = PAPER
_T = si.ImpedanceTarget(K_d=0.6 * PAPER.K_s)
_PG = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])


def _bad_inputs_ok():
    d = PAPER.to_dict()
    cases = []
    for field in FIELDS:
        for value in ("1", None, float("nan"), float("inf"), -1.0, True, [1.0]):
            cases.append((f"SEAParameters.{field}={value!r}",
                          lambda f=field, v=value: si.SEAParameters(**{**d, f: v}), field))
    cases += [
        ("K_d=-1", lambda: si.ImpedanceTarget(K_d=-1.0), "K_d"),
        ("M_d=nan", lambda: si.ImpedanceTarget(K_d=0.1, M_d=float("nan")), "M_d"),
        ("gamma_e str", lambda: si.design_impedance_controller(_P, _T, gamma_e="0.05"), "gamma_e"),
        ("gamma_e nan", lambda: si.design_impedance_controller(_P, _T, gamma_e=float("nan")), "gamma_e"),
        ("gamma_u neg", lambda: si.design_impedance_controller(_P, _T, gamma_u=-1.0), "gamma_u"),
        ("solver", lambda: si.design_impedance_controller(_P, _T, gamma_e=0.05, solver="GUROBI"), "GUROBI"),
        ("tolerance", lambda: si.design_impedance_controller(_P, _T, gamma_e=0.05, tolerance=0.6),
         "tolerance"),
        ("below floor", lambda: si.design_impedance_controller(_P, _T, gamma_e=0.01), "0.0199558"),
        ("W_e unstable", lambda: si.Weights(W_e=control.tf([1], [1, 0]), W_u=1, W_d=1, W_n=1), "s + 1e-3"),
        ("W_e discrete", lambda: si.Weights(W_e=control.ss([[-0.5]], [[1]], [[1]], [[0]], 0.01),
                                            W_u=1, W_d=1, W_n=1), "dt"),
        ("W_e improper", lambda: si.Weights(W_e=control.tf([1, 0], [1]), W_u=1, W_d=1, W_n=1), "lowpass"),
        ("damping needs W_phi", lambda: si.build_impedance_plant(
            _P, si.ImpedanceTarget(K_d=0.01, B_d=0.01), si.Weights.paper()), "lowpass"),
        ("plant tf", lambda: si.hinf_synthesis(control.tf(_PG), 1, 1), "StateSpace"),
        ("plant discrete", lambda: si.hinf_synthesis(control.ss(_PG.A, _PG.B, _PG.C, _PG.D, 0.1), 1, 1),
         "continuous"),
        ("n_meas float", lambda: si.hinf_synthesis(_PG, 1.0, 1), "n_meas"),
        ("n_ctrl too big", lambda: si.hinf_synthesis(_PG, 1, 2), "n_ctrl"),
        ("mixed n_z2 missing", lambda: si.mixed_synthesis(_PG, 1, 1, gamma_inf=2.0), "n_z2"),
        ("unstabilizable", lambda: si.hinf_synthesis(control.ss([[1.0]], [[1.0, 0.0]], [[1.0], [1.0]],
                                                                [[0.0, 1.0], [1.0, 0.0]]), 1, 1),
         "stabilizable"),
        ("duration", lambda: si.simulate(None, si.Sinusoid(), params=_P, target=_T, duration=-1), "duration"),
        ("dt", lambda: si.simulate(None, si.Sinusoid(), params=_P, target=_T, duration=1, dt=0), "dt"),
        ("Multisine band", lambda: si.Multisine(band_hz=(5, 1)), "band_hz"),
        ("Sinusoid freq", lambda: si.Sinusoid(frequency_hz=0), "frequency_hz"),
        ("paper_case", lambda: si.paper_case("x"), "stiffness-0.3"),
    ]
    return cases


@pytest.mark.parametrize("label,call,needle", _bad_inputs_ok(), ids=lambda x: x if isinstance(x, str) else "")
def test_bad_input_raises_a_named_value_error(label, call, needle):
    with pytest.raises(si.SeaImpedanceError) as exc:
        call()
    assert isinstance(exc.value, ValueError), type(exc.value)
    message = str(exc.value)
    assert needle in message, message
    assert "\n" not in message and "Traceback" not in message


def _csv(tmp_path, text, encoding="utf-8"):
    path = tmp_path / "motion.csv"
    path.write_text(text, encoding=encoding)
    return path


@pytest.mark.parametrize("text,needle", [
    ("", "empty"), ("time,x\n0,1\n1,2\n", "phi_L"), ("time,phi_L\n0,1\n1,nan\n", "line 3"),
    ("time,phi_L\n0,1\n1,abc\n", "'abc'"), ("time,phi_L\n0,1\n1,2\n0.5,3\n", "line 4"),
    ("time,phi_L\n0,1\n1\n", "line 3"),
])
def test_bad_csv_names_the_line(tmp_path, text, needle):
    with pytest.raises(si.InvalidParameterError, match=needle):
        si.RecordedMotion.from_csv(_csv(tmp_path, text))


# Regression (fixed): test_csv_with_byte_order_mark_is_read.
def test_csv_with_byte_order_mark_is_read(tmp_path):
    motion = si.RecordedMotion.from_csv(_csv(tmp_path, "\ufefftime,phi_L\n0,1\n1,2\n"))
    assert list(motion.phi_L_rad) == [1.0, 2.0]


def _wrong_type_calls():
    G = si.build_impedance_plant(PAPER, _T)
    return [
        ("design params dict", lambda: si.design_impedance_controller(PAPER.to_dict(), _T, gamma_e=0.05)),
        ("design target float", lambda: si.design_impedance_controller(PAPER, 0.6, gamma_e=0.05)),
        ("design weights str", lambda: si.design_impedance_controller(PAPER, _T, weights="paper",
                                                                      gamma_e=0.05)),
        ("feedthrough_floor str", lambda: si.feedthrough_floor("x", _T)),
        ("Weights.paper str", lambda: si.Weights.paper("x", _T)),
        ("roll_off None", lambda: si.roll_off_error_weight(None, cutoff_hz=5.0)),
        ("stiffness params None", lambda: si.ImpedanceTarget.stiffness(0.5, None)),
        ("SEAParameters missing", lambda: si.SEAParameters(J_A=1.0)),
        ("replace unknown", lambda: PAPER.replace(Ks=1.0)),
        ("closed_loop None", lambda: si.closed_loop(G, None)),
        ("closed_loop tf", lambda: si.closed_loop(G, control.tf([[[1], [1]]], [[[1, 1], [1, 1]]]))),
        ("hinf_norm None", lambda: si.hinf_norm(None)),
        ("hinf_norm nan", lambda: si.hinf_norm(control.ss([[np.nan]], [[1]], [[1]], [[0]]))),
        ("h2_norm None", lambda: si.h2_norm(None)),
        ("lowpass order 200", lambda: si.lowpass(100.0, 200)),
        ("mixed gamma_2 1e300", lambda: si.mixed_synthesis(
            control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0], [1.0]], [[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]]),
            1, 1, 1, gamma_2=1e300)),
        ("Multisine seed -1", lambda: si.Multisine(seed=-1)),
        ("RecordedMotion strings", lambda: si.RecordedMotion(["a", "b"], [1.0, 2.0])),
        ("simulate disturbance str", lambda: si.simulate(
            si.design_impedance_controller(PAPER, _T, gamma_e=0.033, gamma_u=29.9),
            si.Sinusoid(), duration=0.1, disturbance="x")),
    ]


# Regression (fixed): test_wrong_types_raise_sea_impedance_error.
@pytest.mark.parametrize("label,call", _wrong_type_calls(), ids=lambda x: x if isinstance(x, str) else "")
def test_wrong_types_raise_sea_impedance_error(label, call):
    # Regression: these used to leak TypeError, AttributeError, LinAlgError,
    # OverflowError or a bare ValueError.
    with pytest.raises(si.SeaImpedanceError):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call()


# Regression (fixed): test_non_utf8_parameter_file.
def test_non_utf8_parameter_file(tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(si.InvalidParameterError):
        si.SEAParameters.from_toml(path)


# Regression (fixed): test_closed_loop_refuses_discrete_controller.
def test_closed_loop_refuses_discrete_controller():
    G = si.build_impedance_plant(PAPER, _T)
    with pytest.raises(si.SeaImpedanceError):
        si.closed_loop(G, control.ss([[0.5]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], 0.01))


# Regression (fixed): test_missing_solver_is_named_as_missing.
def test_missing_solver_is_named_as_missing():
    import cvxpy

    if "MOSEK" in cvxpy.installed_solvers():
        pytest.skip("MOSEK is installed")
    with pytest.raises(si.SeaImpedanceError, match="(?i)install"):
        si.hinf_synthesis(_PG, 1, 1, solver="MOSEK")


# Regression (fixed): test_design_solver_error_speaks_paper_names.
def test_design_errors_speak_paper_names():
    with pytest.raises(si.SeaImpedanceError) as exc:
        si.design_impedance_controller(PAPER, si.ImpedanceTarget(K_d=0.6 * PAPER.K_s),
                                       gamma_e=0.01, gamma_u=29.9)
    assert "gamma_inf" not in str(exc.value) and "gamma_2" not in str(exc.value)


# --------------------------------------------------------------------------- probe 5: the CLI


@pytest.mark.parametrize("argv", [["--help"], ["design", "--help"], ["analyze", "--help"],
                                  ["reproduce", "--help"], ["export", "--help"],
                                  ["experiment", "--help"], ["--version"]])
def test_cli_help_exits_zero(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip()


@pytest.mark.parametrize("argv,needle", [
    (["design", "--gamma-e", "-1"], "gamma_e"),
    (["design", "--gamma-e", "nan"], "--gamma-e = nan must be finite"),
    (["design", "--kd-fraction", "-0.5", "--gamma-e", "0.05"], "K_d"),
    (["design", "--params", "/nonexistent.toml", "--gamma-e", "0.05"], "does not exist"),
    (["design", "--kd", "0.01", "--kd-fraction", "0.5", "--gamma-e", "0.05"], "--kd"),
    (["design", "--gamma-e", "0.01"], "0.0199558"),
    (["design", "--epsilon", "0", "--gamma-e", "0.05"], "epsilon"),
    (["design", "--bd-fraction", "0.5", "--wphi-cutoff", "-1", "--gamma-e", "0.05"], "cutoff"),
    (["analyze", "--band-hz", "-1", "--gamma-e", "0.033", "--gamma-u", "29.9"], "f_max_hz"),
])
def test_cli_bad_values_one_line_exit_2(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err and "Traceback" not in err, err


@pytest.mark.parametrize("argv", [["bogus"], ["design", "--gamma-e", "abc"], ["design", "--foo"]])
def test_cli_argparse_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "error:" in capsys.readouterr().err


# Regression (fixed): test_cli_huge_bound_no_traceback.
def test_cli_huge_bound_no_traceback(capsys):
    assert main(["design", "--gamma-u", "1e300"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("gamma_u=1e+300 is too large to be a bound; leave it out to impose none."), err


def test_norms_accept_a_transfer_function():
    # 1/(s+1): H-infinity norm 1 (at DC), H2 norm sqrt(1/2) (analytic).
    assert abs(si.hinf_norm(control.tf([1], [1, 1])) - 1.0) < 1e-9
    assert abs(si.h2_norm(control.tf([1], [1, 1])) - np.sqrt(0.5)) < 1e-12

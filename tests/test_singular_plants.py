"""Synthesis on singular problems: unbounded LMI solutions and rank-deficient feedthroughs.

Two families of reference values.

1. Regular plants with a known optimum, augmented by a stable mode that leaves the
   optimum unchanged but makes the optimal LMI solution unbounded (a Lyapunov block grows
   without bound along the mode, so I - XY becomes singular). Before this module,
   ``hinf_synthesis`` raised ``VerificationError: ... I - XY is singular to working
   precision`` on such plants, most readily when the mode is slow. The augmentations, each
   with the reason the optimum does not change (x_a is the new state, lambda > 0 its rate):

   (a) ``u_driven_y_seen``: x_a' = -lambda x_a + b u, y += c x_a; w does not excite it.
       The controller knows u, so it can rebuild c x_a and subtract it from y: the sets of
       achievable closed loops w -> z of the two plants are the same.
   (a0) ``unexcited_seen``: x_a' = -lambda x_a, feeding every state; z += c1 x_a,
       y += c2 x_a. Neither w nor u excites it, so x_a = 0 and no transfer changes.
   (b) ``unseen``: x_a' = -lambda x_a + e x + b1 w + b2 u, seen by neither z nor y (and
       feeding no other state): unobservable, no transfer changes.
   (c) ``decoupled``: x_a' = -lambda x_a, neither excited nor seen.
   (d) ``separate_channel``: a new disturbance w_a and a new performance output z_a with
       x_a' = -lambda x_a + w_a, z_a = c x_a, seen by z only, not by y, not driven by u.
       The closed loop becomes diag(T, c/(s + lambda)): its H-infinity norm is
       max(||T||, c/lambda), unchanged for c/lambda = ref/2; its H2 norm is
       sqrt(||T||_2^2 + c^2/(2 lambda)), which is the reference used for H2.

   A mode "not excited by w but driven by u and seen by z" is left out: it adds the
   filtered control c b/(s + lambda) u to z, which does change the optimum. A mode excited
   by the existing w and seen in the existing z changes it too, hence the separate channel
   in (d). Each augmented plant is also tested after a similarity transform (condition
   number 10), which must not change the optimum either.

   The references: the Scherer, Gahinet and Chilali (1997) Example 7 plant with the
   values recorded in ``tests/test_synthesis_reference.py`` (H-infinity: SLICOT SB10AD,
   verified there; H2: the published 7.748350599360575), and COMPleib plants NN8, AC4, HE1
   with the SB10AD optima of ``tests/data/compleib-cases.json`` (see ``test_compleib.py``).

2. Small singular textbook problems whose optimum is derived here in closed form, with an
   elementary lower bound valid for every stabilizing controller and a controller that
   reaches it (or approaches it). Each value is re-derived numerically inside this module,
   without the package, by minimizing over a one- or two-parameter controller family on a
   dense frequency sweep. See the docstrings of the ``test_*_reference`` tests.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.optimize as opt
from numpy.testing import assert_allclose
from reference_plants import sgc_plant
from test_compleib import (
    PLANTS,
    Blocks,
    ClosedLoop,
    blocks_of,
    check_h2_result,
    check_hinf_result,
    closed_loop,
    compleib_blocks,
    gramian_h2_norm,
    spectral_abscissa,
    swept_hinf_norm,
)

from sea_impedance import h2_synthesis, hinf_synthesis
from sea_impedance.synthesis import hinf_floor

# ---------------------------------------------------------------- 1. augmented regular plants

# SGC (1997) Example 7: H-infinity optimum from SLICOT SB10AD, 9.5080854670415, and the
# published H2 optimum 7.748350599360575; both as recorded (with their sources) in
# tests/test_synthesis_reference.py.
SGC_HINF_OPTIMUM = 9.5080854670415
SGC_H2_OPTIMUM = 7.748350599360575

MODE_RATES = {"slow": 0.01, "moderate": 2.0}  # lambda of the added mode, rad/s
KINDS = ("u_driven_y_seen", "unexcited_seen", "unseen", "decoupled", "separate_channel")


def regular_plants() -> dict[str, tuple[Blocks, float]]:
    """Name -> (blocks, H-infinity optimum) of the regular plants that are augmented."""
    out = {"SGC7": (blocks_of(sgc_plant("hinf"), 1, 1), SGC_HINF_OPTIMUM)}
    for name in ("NN8", "AC4", "HE1"):
        out[name] = (compleib_blocks(name), PLANTS[name]["hinf_ref"])
    return out


def augmented(b: Blocks, kind: str, rate: float, channel_gain: float) -> Blocks:
    """``b`` with one stable mode x_a' = -rate x_a + ... added as described in the docstring.

    ``channel_gain`` is the gain c of z_a = c x_a in the separate channel (d); it is unused
    by the other kinds.
    """
    n, nw, nu = b.A.shape[0], b.B1.shape[1], b.B2.shape[1]
    nz, ny = b.C1.shape[0], b.Cy.shape[0]
    A = np.block([[b.A, np.zeros((n, 1))], [np.zeros((1, n)), -rate * np.ones((1, 1))]])

    def below(M, last=None):  # a last row for the new state
        return np.vstack([M, np.zeros((1, M.shape[1])) if last is None else last])

    def right(M, last=None):  # a last column for the new state
        return np.hstack([M, np.zeros((M.shape[0], 1)) if last is None else last])

    if kind == "u_driven_y_seen":
        return b._replace(A=A, B1=below(b.B1), B2=below(b.B2, np.ones((1, nu))), C1=right(b.C1),
                          Cy=right(b.Cy, np.ones((ny, 1))))
    if kind == "unexcited_seen":
        A[:n, n] = 1.0
        return b._replace(A=A, B1=below(b.B1), B2=below(b.B2), C1=right(b.C1, np.ones((nz, 1))),
                          Cy=right(b.Cy, np.ones((ny, 1))))
    if kind == "unseen":
        A[n, :n] = 1.0
        return b._replace(A=A, B1=below(b.B1, np.ones((1, nw))), B2=below(b.B2, np.ones((1, nu))),
                          C1=right(b.C1), Cy=right(b.Cy))
    if kind == "decoupled":
        return b._replace(A=A, B1=below(b.B1), B2=below(b.B2), C1=right(b.C1), Cy=right(b.Cy))
    if kind == "separate_channel":
        B1 = np.block([[b.B1, np.zeros((n, 1))], [np.zeros((1, nw)), np.ones((1, 1))]])
        C1 = np.block([[b.C1, np.zeros((nz, 1))], [np.zeros((1, n)), channel_gain * np.ones((1, 1))]])
        return b._replace(A=A, B1=B1, B2=below(b.B2), C1=C1, Cy=right(b.Cy),
                          D11=np.block([[b.D11, np.zeros((nz, 1))], [np.zeros((1, nw + 1))]]),
                          D12=np.vstack([b.D12, np.zeros((1, nu))]),
                          D21=np.hstack([b.D21, np.zeros((ny, 1))]))
    raise ValueError(kind)


def transformed(b: Blocks, seed: int = 0) -> Blocks:
    """The same plant in coordinates x = T x_new, T = Q1 diag(1..10) Q2 with random orthogonal Q."""
    n = b.A.shape[0]
    rng = np.random.default_rng(seed)
    Q1, _ = np.linalg.qr(rng.standard_normal((n, n)))
    Q2, _ = np.linalg.qr(rng.standard_normal((n, n)))
    T = Q1 @ np.diag(np.logspace(0, 1, n)) @ Q2
    Ti = np.linalg.inv(T)
    return b._replace(A=Ti @ b.A @ T, B1=Ti @ b.B1, B2=Ti @ b.B2, C1=b.C1 @ T, Cy=b.Cy @ T)


# Known limitation (open) of the LMI route: on AC4 with a slow separate channel in mixed
# coordinates the controller returned is verified and stable but about 23 % above the
# optimum; every solve of the plant as given breaks down and the regularized ones stop
# short (see issue 7's note). The default route (Riccati, for this regular plant) reaches
# the optimum: test_riccati_route_reaches_the_optimum_of_augmented_regular_plants.
_AC4_SHORT = {"AC4-separate_channel-slow-transformed"}
# The same limitation, on machines whose BLAS kernels round differently: on an AMD EPYC
# (OpenBLAS Haswell kernels) these two stop at 0.691 (u_driven_y_seen, slow, transformed)
# and 0.935 (separate_channel, moderate, given) against the optimum 0.557, while they reach
# it where the suite was first run. Not strict, since either outcome occurs; issue 25
# (synthesis right on the first path) is to remove this dependence.
_AC4_SHORT_ON_SOME_MACHINES = {"AC4-u_driven_y_seen-slow-transformed",
                               "AC4-separate_channel-moderate-given"}


def _cases():
    for name in ("SGC7", "NN8", "AC4", "HE1"):
        for kind in KINDS:
            for speed in MODE_RATES:
                for coords in ("given", "transformed"):
                    case_id = f"{name}-{kind}-{speed}-{coords}"
                    marks = [pytest.mark.xfail(strict=True, reason="known limitation: verified "
                                               "but above the optimum by more than 1 %")] \
                        if case_id in _AC4_SHORT else []
                    if name in ("AC4", "HE1"):   # 5-12 s each on the LMI route
                        marks = [*marks, pytest.mark.slow]
                    if case_id in _AC4_SHORT_ON_SOME_MACHINES:
                        marks = [pytest.mark.slow,
                                 pytest.mark.xfail(strict=False, raises=AssertionError,
                                                   reason="known limitation on some machines: "
                                                   "verified but above the optimum by more "
                                                   "than 1 % (issue 25)")]
                    yield pytest.param(name, kind, speed, coords, id=case_id, marks=marks)


@pytest.fixture(scope="module")
def regular():
    return regular_plants()


@pytest.mark.parametrize("name, kind, speed, coords", list(_cases()))
def test_hinf_optimum_unchanged_by_added_mode(regular, name, kind, speed, coords):
    base, reference = regular[name]
    rate = MODE_RATES[speed]
    b = augmented(base, kind, rate, channel_gain=0.5 * reference * rate)  # ||c/(s+rate)|| = ref/2
    if coords == "transformed":
        b = transformed(b)
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="lmi")
    check_hinf_result(b, res)
    detail = f"{name} + {kind} mode at -{rate} ({coords}): ours {res.hinf_norm:.6g}, ref {reference:.6g}"
    assert res.hinf_norm >= reference * (1 - 0.01), detail
    assert res.hinf_norm <= reference * 1.01, detail


def _is_regular(b: Blocks) -> bool:
    return (np.linalg.matrix_rank(b.D12) == b.n_ctrl and np.linalg.matrix_rank(b.D21) == b.n_meas)


def _regular_cases():
    for case in _cases():
        name, kind, speed, coords = case.values
        if _is_regular(augmented(regular_plants()[name][0], kind, 1.0, 1.0)):
            yield pytest.param(name, kind, speed, coords, id=case.id)


@pytest.mark.parametrize("name, kind, speed, coords", list(_regular_cases()))
def test_riccati_route_reaches_the_optimum_of_augmented_regular_plants(regular, name, kind,
                                                                       speed, coords):
    """The default route answers the regular ones by Riccati equations, also where the LMIs
    stop short (AC4 with a slow separate channel in mixed coordinates)."""
    base, reference = regular[name]
    rate = MODE_RATES[speed]
    b = augmented(base, kind, rate, channel_gain=0.5 * reference * rate)
    if coords == "transformed":
        b = transformed(b)
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl)
    check_hinf_result(b, res)
    assert res.solver_info.name == "RICCATI"
    detail = f"{name} + {kind} mode at -{rate} ({coords}): ours {res.hinf_norm:.6g}, ref {reference:.6g}"
    assert res.hinf_norm >= reference * (1 - 0.01), detail
    assert res.hinf_norm <= reference * 1.005, detail


def _h2_cases():
    for kind in KINDS:
        for speed in MODE_RATES:
            for coords in ("given", "transformed"):
                yield pytest.param(kind, speed, coords, id=f"SGC7-{kind}-{speed}-{coords}")


@pytest.mark.parametrize("kind, speed, coords", list(_h2_cases()))
def test_h2_optimum_unchanged_by_added_mode(kind, speed, coords):
    rate = MODE_RATES[speed]
    gain = 0.5 * SGC_H2_OPTIMUM * np.sqrt(2 * rate)  # ||c/(s + rate)||_2 = optimum / 2
    b = augmented(blocks_of(sgc_plant("h2"), 1, 1), kind, rate, channel_gain=gain)
    if coords == "transformed":
        b = transformed(b)
    reference = SGC_H2_OPTIMUM * (np.sqrt(1.25) if kind == "separate_channel" else 1.0)
    res = h2_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl)
    check_h2_result(b, res)
    detail = f"SGC7 + {kind} mode at -{rate} ({coords}): ours {res.h2_norm:.6g}, ref {reference:.6g}"
    assert res.h2_norm >= reference * (1 - 1e-3), detail   # an exact optimum
    assert res.h2_norm <= reference * 1.01, detail


def frequency_response(sys: ClosedLoop | Blocks, omega) -> np.ndarray:
    """G(j w) at each w, for a ClosedLoop or for a plant's [w; u] -> [z; y]."""
    if isinstance(sys, Blocks):
        P = sys.statespace()
        sys = ClosedLoop(*(np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D)))
    A, B, C, D = sys
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega])


def rebuilding_controller(K: control.StateSpace, rate: float, n_meas: int, n_ctrl: int):
    """K made to work on the plant with the ``u_driven_y_seen`` mode.

    It runs a copy xh' = -rate xh + b u of the mode (b = ones) and feeds K with
    y - c xh (c = ones), which is the original plant's y.
    """
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    b, c = np.ones((1, n_ctrl)), np.ones((n_meas, 1))
    A = np.block([[Ak, -Bk @ c], [b @ Ck, -rate - b @ Dk @ c]])
    return control.ss(A, np.vstack([Bk, b @ Dk]), np.hstack([Ck, -Dk @ c]), Dk)


@pytest.mark.parametrize("kind", KINDS)
def test_added_mode_premise(regular, kind):
    # The claim of the module docstring for each augmentation, checked without the package
    # on the SGC plant at both rates: the plant's transfer matrix is unchanged, or (a) the
    # closed loop with a rebuilding controller equals the original one for any controller
    # K, with the mode's rate added twice to its poles, or (d) the closed loop is
    # diag(T, c/(s + rate)).
    base, _ = regular["SGC7"]
    omega = np.array([0.0, 1e-3, 0.3, 1.0, 7.0, 100.0])
    K = control.ss([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [0.5]], [[0.3, -2.0]], [[-0.7]])
    T = closed_loop(base, K)
    for rate in MODE_RATES.values():
        b = augmented(base, kind, rate, channel_gain=2.0)
        if kind in ("unexcited_seen", "unseen", "decoupled"):
            assert_allclose(frequency_response(b, omega), frequency_response(base, omega),
                            rtol=1e-12, atol=1e-12)
        elif kind == "u_driven_y_seen":
            cl = closed_loop(b, rebuilding_controller(K, rate, b.n_meas, b.n_ctrl))
            assert_allclose(frequency_response(cl, omega), frequency_response(T, omega),
                            rtol=1e-9, atol=1e-12)
            # The mode's rate is a double pole of the loop, a defective one (a 2x2 Jordan
            # block): round-off eps splits it into -rate +- O(sqrt(eps |A|)), about 3e-8 here,
            # while the pair's mean stays exact to O(eps). So the other poles are compared
            # as before, the pair's mean to 1e-12 and its spread to sqrt(eps |A|).
            poles = np.sort_complex(np.linalg.eigvals(cl.A))
            pair = np.argsort(np.abs(poles + rate))[:2]
            spread = 10.0 * np.sqrt(np.finfo(float).eps * np.linalg.norm(cl.A, 2))
            assert_allclose(poles[pair], -rate, rtol=0.0, atol=spread)
            assert_allclose(poles[pair].mean(), -rate, rtol=1e-12, atol=1e-14)
            assert_allclose(np.delete(poles, pair), np.sort_complex(np.linalg.eigvals(T.A)),
                            rtol=1e-6, atol=1e-8)
        else:
            cl = closed_loop(b, K)
            G = frequency_response(cl, omega)
            assert_allclose(G[:, :-1, :-1], frequency_response(T, omega), rtol=1e-12, atol=1e-12)
            assert_allclose(G[:, -1, -1], 2.0 / (1j * omega + rate), rtol=1e-12)
            assert_allclose(G[:, -1, :-1], 0.0, atol=1e-14)
            assert_allclose(G[:, :-1, -1], 0.0, atol=1e-14)


def test_separate_channel_reference():
    # The premise of (d), without the package: diag(T, c/(s + lambda)) has H-infinity norm
    # max(||T||, c/lambda) and H2 norm sqrt(||T||^2 + c^2 / (2 lambda)).
    rate, gain = 0.01, 3.0
    T = ClosedLoop(np.array([[-1.0]]), np.array([[2.0]]), np.array([[1.0]]), np.zeros((1, 1)))
    diag = ClosedLoop(np.diag([-1.0, -rate]), np.diag([2.0, 1.0]), np.diag([1.0, gain]),
                      np.zeros((2, 2)))
    assert_allclose(swept_hinf_norm(diag), max(swept_hinf_norm(T), gain / rate), rtol=1e-9)
    assert_allclose(gramian_h2_norm(diag)**2, gramian_h2_norm(T)**2 + gain**2 / (2 * rate),
                    rtol=1e-9)


# ---------------------------------------------------------------- 2. closed-form optima
#
# Sources: elementary derivations written out below (no published table was used). The
# lower bounds use (i) ||T||_inf >= |T(j0)| and that K(0) is real, (ii) the maximum modulus
# principle at an unstable plant pole (an interpolation constraint, e.g. Zhou, Doyle and
# Glover, "Robust and Optimal Control", 1996, Sec. 6.1), (iii) the norm of a matrix is at
# least that of any row or column, the easy half of Parrott's theorem (S. Parrott,
# J. Funct. Anal. 30, 1978; Davis, Kahan and Weinberger, SIAM J. Numer. Anal. 19, 1982).


def noise_free_state(a: float, rho: float) -> Blocks:
    """x' = a x + w + u, z = [x; rho u], y = x: D21 = 0 (no measurement noise)."""
    return Blocks(A=np.array([[a]]), B1=np.ones((1, 1)), B2=np.ones((1, 1)),
                  C1=np.array([[1.0], [0.0]]), Cy=np.ones((1, 1)), D11=np.zeros((2, 1)),
                  D12=np.array([[0.0], [rho]]), D21=np.zeros((1, 1)), D22=np.zeros((1, 1)))


def free_control(a: float, rho: float) -> Blocks:
    """The dual: x' = a x + w1 + u, z = x, y = x + rho w2: D12 = 0 (no control penalty)."""
    return Blocks(A=np.array([[a]]), B1=np.array([[1.0, 0.0]]), B2=np.ones((1, 1)),
                  C1=np.ones((1, 1)), Cy=np.ones((1, 1)), D11=np.zeros((1, 2)),
                  D12=np.zeros((1, 1)), D21=np.array([[0.0, rho]]), D22=np.zeros((1, 1)))


PARROTT = {"p": 0.6, "q": 0.8, "r": 0.5, "s": 0.6}


def parrott_plant(p: float, q: float, r: float, s: float) -> Blocks:
    """noise_free_state(-1, 1) beside a static block of disturbances w2, w3 and control u2.

    x' = -x + w1 + u1, z = [x; u1; p w2 + q w3; r w2 + s w3 + u2], y = [x; w2]: D21 has
    rank 1 < 2 measurements, and D11 is not zero.
    """
    return Blocks(A=-np.ones((1, 1)), B1=np.array([[1.0, 0.0, 0.0]]), B2=np.array([[1.0, 0.0]]),
                  C1=np.array([[1.0], [0.0], [0.0], [0.0]]), Cy=np.array([[1.0], [0.0]]),
                  D11=np.array([[0, 0, 0], [0, 0, 0], [0, p, q], [0, r, s]], dtype=float),
                  D12=np.array([[0, 0], [1, 0], [0, 0], [0, 1]], dtype=float),
                  D21=np.array([[0, 0, 0], [0, 1, 0]], dtype=float), D22=np.zeros((2, 2)))


NOISE_FREE = {"a": -1.0, "rho": 1.0}
NOISE_FREE_OPTIMUM = 1.0 / np.sqrt(2.0)        # rho / sqrt(1 + rho^2 a^2)
UNSTABLE = {"a": 1.0, "rho": 0.5}
UNSTABLE_INFIMUM = 0.5                          # rho, not attained
PARROTT_OPTIMUM = 1.0                           # max(1/sqrt(2), ||[p q]||, ||[q; s]||)


def static(Dk) -> control.StateSpace:
    return control.ss([], [], [], np.atleast_2d(Dk))


def first_order(k: float, m: float) -> control.StateSpace:
    """K(s) = k + m / (s + 1), u = K y: a two-parameter dynamic family."""
    return control.ss([[-1.0]], [[1.0]], [[m]], [[k]])


def loop_norm(b: Blocks, K: control.StateSpace) -> float:
    """H-infinity norm of w -> z by a refined sweep; inf when the loop is unstable.

    600 grid points suffice for these loops of order one to three: the refinement then
    finds the peak to ~1e-10.
    """
    cl = closed_loop(b, K)
    return swept_hinf_norm(cl, points=600) if spectral_abscissa(cl) < -1e-9 else np.inf


def _brute_force_first_order(b: Blocks, maxiter: int = 400) -> float:
    """min over K(s) = k + m/(s + 1) by Nelder-Mead from several starts."""
    best = np.inf
    for start in ((-1.0, 0.0), (-3.0, 1.0), (-0.5, -2.0), (-10.0, 5.0)):
        found = opt.minimize(lambda v: loop_norm(b, first_order(*v)), start, method="Nelder-Mead",
                             options={"xatol": 1e-8, "fatol": 1e-10, "maxiter": maxiter})
        best = min(best, float(found.fun))
    return best


@pytest.mark.parametrize("plant", [noise_free_state, free_control], ids=["D21=0", "D12=0"])
def test_noise_free_state_reference(plant):
    """gamma* = rho / sqrt(1 + rho^2 a^2) for a < 0 (here 1/sqrt(2)), reached by u = -y/(rho^2 |a|).

    Derivation (noise_free_state; free_control is its transpose, which has the same
    norms). With u = K(s) y the loop is x = w/(s - a - K), T = [1; rho K]/(s - a - K). At
    s = 0, K(0) = k is real and |T(0)|^2 = (1 + rho^2 k^2)/(k + a)^2 =: g(k). Its only
    stationary point is k = 1/(rho^2 a) (from rho^2 k (k + a) = 1 + rho^2 k^2), where
    g = rho^2/(1 + rho^2 a^2); g -> rho^2 for |k| -> inf and -> inf at k = -a, so that is
    its minimum. Hence every stabilizing controller has ||T||_inf >= |T(0)| >= gamma*.
    The static k = 1/(rho^2 a) reaches it: T is first order, so its peak is at s = 0.
    """
    b = plant(**NOISE_FREE)
    a, rho = NOISE_FREE["a"], NOISE_FREE["rho"]
    assert_allclose(NOISE_FREE_OPTIMUM, rho / np.sqrt(1 + rho**2 * a**2), rtol=1e-15)
    found = opt.minimize_scalar(lambda k: loop_norm(b, static(k)), bounds=(-20.0, -a - 1e-3),
                                method="bounded", options={"xatol": 1e-10})
    assert_allclose(found.x, 1.0 / (rho**2 * a), rtol=1e-4)
    assert_allclose(found.fun, NOISE_FREE_OPTIMUM, rtol=1e-8)
    # A dynamic family does not beat it (the lower bound), and contains the optimum.
    assert_allclose(_brute_force_first_order(b), NOISE_FREE_OPTIMUM, rtol=1e-6)
    rng = np.random.default_rng(7)
    for k, m in rng.uniform(-10.0, 5.0, size=(100, 2)):
        assert loop_norm(b, first_order(k, m)) >= NOISE_FREE_OPTIMUM * (1 - 1e-9), (k, m)


def test_unstable_noise_free_state_reference():
    """a > 0: the infimum is rho (here 0.5), approached by u = -k y, k -> inf, never reached.

    Derivation. T = [T1; T2] = [1; rho K]/(s - a - K) is stable, hence analytic in the
    closed right half plane, and s = a is an unstable pole of the plant: T2(a) = -rho
    whatever K (if K(a) = 0, T has the pole a; K with a pole at a gives the same limit). By
    the maximum modulus principle ||T||_inf >= ||T2||_inf >= |T2(a)| = rho, and strictly
    more as T1(a) = -1/K(a) != 0. The static u = -k y gives ||T|| = sqrt(1 + rho^2 k^2)/(k - a)
    (peak at s = 0), which decreases to rho as k -> inf (within 1 % of it at k ~ 100).
    """
    b = noise_free_state(**UNSTABLE)
    rho = UNSTABLE["rho"]
    gains = np.logspace(np.log10(1.1 * UNSTABLE["a"]), 5, 60)
    norms = np.array([loop_norm(b, static(-k)) for k in gains])
    assert_allclose(norms, np.sqrt(1 + rho**2 * gains**2) / (gains - UNSTABLE["a"]), rtol=1e-8)
    assert np.all(norms > rho) and np.all(np.diff(norms) < 0)
    assert norms[-1] <= rho * (1 + 1e-4)
    # The interpolation constraint for dynamic controllers: T2(a) = -rho whenever stable.
    rng = np.random.default_rng(11)
    stable_seen = 0
    for k, m in rng.uniform(-50.0, 10.0, size=(100, 2)):
        cl = closed_loop(b, first_order(k, m))
        if spectral_abscissa(cl) >= 0:
            continue
        stable_seen += 1
        s = UNSTABLE["a"]
        T = cl.C @ np.linalg.solve(s * np.eye(cl.A.shape[0]) - cl.A, cl.B) + cl.D
        assert_allclose(T[1, 0], -rho, rtol=1e-9)
        assert swept_hinf_norm(cl, points=600) >= rho * (1 - 1e-12)
    assert stable_seen > 20
    # (Nelder-Mead drifts towards infinite gain here; a bounded number of steps suffices.)
    assert _brute_force_first_order(b, maxiter=60) >= rho * (1 - 1e-12)


def test_parrott_floor_reference():
    """gamma* = 1: the feedthrough floor of Parrott's theorem, above the dynamic part's 1/sqrt(2).

    Derivation. z3 = p w2 + q w3 whatever K, and w3 reaches only z3 and z4 = r w2 + s w3 + u2
    with coefficient s whatever K (w3 is neither measured nor enters the state). So the row
    [0, p, q] and the column [0; 0; q; s] of T(jw) do not depend on K, and
    ||T||_inf >= max(|[p, q]|, |[q, s]|) = max(1, 1) = 1 for p, q, s = 0.6, 0.8, 0.6. The
    controller u1 = -y1, u2 = -(0.8 + r) y2 makes T = diag(T_A(s), [[p, q], [-0.8, s]]): an
    orthogonal matrix (norm 1) beside T_A of norm 1/sqrt(2) (test above). So gamma* = 1.
    The minimizer -0.8 = -s q p / (1 - q^2) is Parrott's central completion.
    """
    p, q, r, s = (PARROTT[key] for key in "pqrs")
    found = opt.minimize_scalar(lambda X: np.linalg.norm([[p, q], [X, s]], 2), bounds=(-5, 5),
                                method="bounded", options={"xatol": 1e-12})
    assert_allclose(found.fun, PARROTT_OPTIMUM, rtol=1e-9)
    assert_allclose(found.x, -s * q * p / (1 - q**2), atol=1e-5)
    b = parrott_plant(**PARROTT)
    assert_allclose(loop_norm(b, static(np.diag([-1.0, -(0.8 + r)]))), PARROTT_OPTIMUM, rtol=1e-9)
    # The package's floor function agrees with the closed form.
    assert_allclose(hinf_floor(b.D11, b.D12, b.D21), PARROTT_OPTIMUM, rtol=1e-12)


@pytest.mark.parametrize("plant, params, optimum", [
    pytest.param(noise_free_state, NOISE_FREE, NOISE_FREE_OPTIMUM, id="D21=0"),
    pytest.param(free_control, NOISE_FREE, NOISE_FREE_OPTIMUM, id="D12=0"),
    pytest.param(noise_free_state, UNSTABLE, UNSTABLE_INFIMUM, id="D21=0-unstable-infimum"),
    pytest.param(parrott_plant, PARROTT, PARROTT_OPTIMUM, id="parrott-floor"),
])
def test_hinf_synthesis_reaches_closed_form_optimum(plant, params, optimum):
    b = plant(**params)
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl)
    check_hinf_result(b, res)
    # No controller is below an exact lower bound; ours is within 1 % above it.
    assert res.hinf_norm >= optimum * (1 - 1e-6), (res.hinf_norm, optimum)
    assert res.hinf_norm <= optimum * 1.01, (res.hinf_norm, optimum)

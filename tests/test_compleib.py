"""H-infinity and H2 synthesis on COMPleib benchmark plants, against SLICOT optima.

Sources
-------
``tests/data/compleib-cases.json`` is a copy of the shared benchmark file
``benchmarks/compleib/compleib-cases.json`` (kept in the repository so that a clone
without the shared workspace can run it). Its ``about`` field records how each
reference was obtained:

* the plants are those of COMPleib 1.1 (F. Leibfritz, "COMPleib: COnstrained
  Matrix-optimization Problem library", University of Trier, 2004; ``COMPleib.m`` of
  09.03.2005), in COMPleib's convention ``x' = A x + B1 w + B u``,
  ``z = C1 x + D11 w + D12 u``, ``y = C x + D21 w`` (D22 = 0); examples that define only
  ``A, B, C`` were completed with COMPleib's defaults (B1 = I, C1 = I, D12 = [0; I],
  D11 = 0, D21 = 0);
* ``hinf_ref`` is the full-order optimum computed with SLICOT SB10AD in a bisection,
  regularized where D12 or D21 is rank deficient, and a projection LMI; a controller
  reaching each ``hinf_ref`` within 0.3 % was verified on the original plant (stability,
  AB13DD and a dense sweep). ``how`` gives each plant's numbers;
* ``h2_ref`` (three plants) is from SB10HD and an LQG Riccati solution, verified by a
  Gramian. No published table of these values was used.

The references are rounded to 5 significant digits. A regularized SB10AD value is the
optimum of a slightly perturbed (penalized) problem, so the true infimum may lie a little
below it; a controller within 1 % below a reference is accepted, one further below means
the plant was built wrong. The H2 references are exact optima, so the lower tolerance there
is 0.1 %.

Every result is re-checked here without the package: the closed loop is formed from the
plant and controller matrices, its stability read from the eigenvalues, its H-infinity
norm from a dense frequency sweep refined around the peak, its H2 norm from the
controllability Gramian.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import NamedTuple

import control
import numpy as np
import pytest
import scipy.linalg as la
import scipy.optimize as opt
from reference_plants import sigma_max_sweep

from sea_impedance import h2_synthesis, hinf_synthesis

DATA = Path(__file__).parent / "data" / "compleib-cases.json"
CASES = json.loads(DATA.read_text(encoding="utf-8"))
PLANTS: dict[str, dict] = CASES["plants"]

# Plants whose H-infinity synthesis took more than ~10 s on the shared 2-core machine,
# measured once per plant: on the committed code of 7b913e5 (idle machine) AGS 10.5 s,
# AC7 6.6 s, TG1 4.6 s, every other plant 0.2-2.2 s; on the synthesis rewrite in
# progress (loaded machine) AGS 72 s, TG1 51 s, AC7 15 s, the others 0.3-8.4 s.
# H2: 0.8-2.5 s on 7b913e5 (AC8 11.6 s under load), none marked.
SLOW = {"AGS", "TG1", "AC7", "BDT1", "DIS1"}
# The plants SB10AD solves as given (full-rank D12 and D21): "SB10AD bisection" in "how".
REGULAR = {"AC4", "AC8", "HE5", "EB1"}


class Blocks(NamedTuple):
    """State-space blocks of a generalized plant [w; u] -> [z; y] (D22 = 0 in COMPleib)."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    Cy: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray

    @property
    def n_meas(self) -> int:
        return self.Cy.shape[0]

    @property
    def n_ctrl(self) -> int:
        return self.B2.shape[1]

    def statespace(self) -> control.StateSpace:
        """The plant with inputs [w; u] and outputs [z; y]."""
        return control.ss(self.A, np.hstack([self.B1, self.B2]), np.vstack([self.C1, self.Cy]),
                          np.block([[self.D11, self.D12], [self.D21, self.D22]]))


def blocks_of(P: control.StateSpace, n_meas: int, n_ctrl: int) -> Blocks:
    """Split a StateSpace [w; u] -> [z; y] into its blocks."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    nw, nz = B.shape[1] - n_ctrl, C.shape[0] - n_meas
    return Blocks(A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:],
                  D[nz:, :nw], D[nz:, nw:])


def compleib_blocks(name: str) -> Blocks:
    """The COMPleib plant ``name`` mapped to [w; u] -> [z; y]; every block size is checked.

    COMPleib's (A, B1, B, C1, C, D11, D12, D21) are (A, B1, B2, C1, Cy, D11, D12, D21) of
    the generalized plant, and D22 = 0.
    """
    m = {key: np.array(value, dtype=float) for key, value in PLANTS[name]["matrices"].items()}
    assert set(m) == {"A", "B1", "B", "C1", "C", "D11", "D12", "D21"}, sorted(m)
    n, nw, nu = m["A"].shape[0], m["B1"].shape[1], m["B"].shape[1]
    nz, ny = m["C1"].shape[0], m["C"].shape[0]
    shapes = {"A": (n, n), "B1": (n, nw), "B": (n, nu), "C1": (nz, n), "C": (ny, n),
              "D11": (nz, nw), "D12": (nz, nu), "D21": (ny, nw)}
    for key, shape in shapes.items():
        assert m[key].shape == shape, f"{name}: {key} is {m[key].shape}, expected {shape}"
    return Blocks(m["A"], m["B1"], m["B"], m["C1"], m["C"], m["D11"], m["D12"], m["D21"],
                  np.zeros((ny, nu)))


class ClosedLoop(NamedTuple):
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


def closed_loop(b: Blocks, K: control.StateSpace) -> ClosedLoop:
    """w -> z with u = K y, written out (well posed only for D22 = 0, which is checked).

    x' = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u, y = Cy x + D21 w;
    xk' = Ak xk + Bk y, u = Ck xk + Dk y.
    """
    assert not np.any(b.D22), "closed_loop assumes D22 = 0"
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    nk = Ak.shape[0]
    Bk, Ck = Bk.reshape(nk, b.n_meas), Ck.reshape(b.n_ctrl, nk)
    A = np.block([[b.A + b.B2 @ Dk @ b.Cy, b.B2 @ Ck], [Bk @ b.Cy, Ak]])
    B = np.vstack([b.B1 + b.B2 @ Dk @ b.D21, Bk @ b.D21])
    C = np.hstack([b.C1 + b.D12 @ Dk @ b.Cy, b.D12 @ Ck])
    D = b.D11 + b.D12 @ Dk @ b.D21
    return ClosedLoop(A, B, C, D)


def spectral_abscissa(cl: ClosedLoop) -> float:
    return float(np.max(np.linalg.eigvals(cl.A).real)) if cl.A.size else -np.inf


def swept_hinf_norm(cl: ClosedLoop, extra_omega=(), *, points: int = 6000) -> float:
    """max sigma_max(G(jw)) over a dense grid, refined around the grid's peak (a lower bound).

    The grid has ``points`` log-spaced frequencies on [1e-5, 1e6] rad/s, the moduli and
    imaginary parts of the poles, and ``extra_omega``; the largest grid value is refined by
    a bounded scalar maximization between its neighbours.
    """
    A, B, C, D = cl
    poles = np.linalg.eigvals(A)
    omega = np.unique(np.concatenate([[0.0], np.logspace(-5, 6, points), np.abs(poles),
                                      np.abs(poles.imag), np.asarray(extra_omega, float)]))
    omega = omega[np.isfinite(omega)]
    sweep = sigma_max_sweep(A, B, C, D, omega)
    i = int(np.argmax(sweep))
    best = float(sweep[i])
    lo, hi = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
    if hi > lo:
        found = opt.minimize_scalar(lambda w: -sigma_max_sweep(A, B, C, D, np.array([w]))[0],
                                    bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-10 * max(hi, 1.0)})
        best = max(best, -float(found.fun))
    return max(best, float(np.linalg.norm(D, 2)))


def gramian_h2_norm(cl: ClosedLoop) -> float:
    """sqrt(trace(C W C^T)) with A W + W A^T + B B^T = 0; the closed loop must be strictly proper."""
    A, B, C, D = cl
    assert np.all(np.abs(D) <= 1e-12 * max(1.0, float(np.abs(C).max()))), f"feedthrough {D}"
    W = la.solve_continuous_lyapunov(A, -B @ B.T)
    return float(np.sqrt(max(np.trace(C @ W @ C.T), 0.0)))


def _stable_loop(b: Blocks, res) -> ClosedLoop:
    """The result's controller closed around ``b`` here; asserts its ports and stability."""
    K = res.controller
    assert (K.ninputs, K.noutputs) == (b.n_meas, b.n_ctrl)
    assert res.stable
    cl = closed_loop(b, K)
    abscissa = spectral_abscissa(cl)
    assert abscissa < 0.0, f"closed loop unstable: spectral abscissa {abscissa:.3g}"
    return cl


def check_hinf_result(b: Blocks, res) -> ClosedLoop:
    """The package's H-infinity result re-checked without the package; returns the loop."""
    cl = _stable_loop(b, res)
    extra = [res.peak_frequency] if np.isfinite(res.peak_frequency) else []
    sweep = swept_hinf_norm(cl, extra)
    # The sweep is a lower bound: the reported norm may not be below it, nor far above.
    assert sweep <= res.hinf_norm * (1 + 1e-6), (sweep, res.hinf_norm)
    assert sweep >= res.hinf_norm * (1 - 1e-3), (sweep, res.hinf_norm)
    assert res.certified_hinf is not None and res.hinf_norm <= res.certified_hinf * (1 + 1e-6)
    return cl


def check_h2_result(b: Blocks, res) -> ClosedLoop:
    """The package's H2 result re-checked without the package; returns the loop."""
    cl = _stable_loop(b, res)
    h2 = gramian_h2_norm(cl)
    np.testing.assert_allclose(h2, res.h2_norm, rtol=1e-6, atol=0.0)
    return cl


# Known limitation (open, issue 25): on some machines the LMI route stops short of AC7's
# optimum; on an AMD EPYC (OpenBLAS Haswell kernels) it returns a verified 0.03831 against
# SLICOT's 0.03787 (1.16 % above, the test allows 1 %), where the suite was first run it
# reached it. Not strict, since either outcome occurs.
SHORT_ON_SOME_MACHINES = {"AC7"}


def _param(name: str, short: frozenset[str] | set[str] = frozenset()):
    marks = [pytest.mark.slow] if name in SLOW else []
    if name in short:
        marks.append(pytest.mark.xfail(strict=False, raises=AssertionError,
                                       reason="known limitation on some machines: verified "
                                       "but above the optimum by more than 1 % (issue 25)"))
    return pytest.param(name, id=name, marks=marks)


# ---------------------------------------------------------------- the data


def test_data_is_the_benchmark_set():
    assert "SB10AD" in CASES["about"] and "COMPleib" in CASES["about"]
    assert len(PLANTS) == 15
    assert sum(case["h2_ref"] is not None for case in PLANTS.values()) == 3
    for name in PLANTS:
        b = compleib_blocks(name)
        assert 3 <= b.A.shape[0] <= 12, name
        assert PLANTS[name]["hinf_ref"] > 0


# ---------------------------------------------------------------- synthesis


@pytest.mark.parametrize("name", [_param(name, SHORT_ON_SOME_MACHINES) for name in PLANTS])
def test_hinf_synthesis_reaches_compleib_optimum(name):
    b = compleib_blocks(name)
    reference = PLANTS[name]["hinf_ref"]
    start = time.perf_counter()
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl)
    seconds = time.perf_counter() - start
    check_hinf_result(b, res)
    detail = f"{name}: ours {res.hinf_norm:.6g}, SLICOT {reference:.6g} ({seconds:.1f} s)"
    assert res.hinf_norm >= reference * (1 - 0.01), f"below the optimum, plant built wrong? {detail}"
    assert res.hinf_norm <= reference * 1.01, detail
    # Regular plants are answered by the Riccati equations, singular ones by the LMIs.
    assert res.solver_info.name == ("RICCATI" if name in REGULAR else "CLARABEL"), detail


@pytest.mark.parametrize("name", [_param(name) for name in sorted(REGULAR)])
def test_lmi_route_reaches_compleib_optimum_of_regular_plants(name):
    """The LMI route, which the regular plants no longer take by default, still reaches them."""
    b = compleib_blocks(name)
    reference = PLANTS[name]["hinf_ref"]
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="lmi")
    check_hinf_result(b, res)
    assert res.solver_info.name == "CLARABEL"
    assert reference * (1 - 0.01) <= res.hinf_norm <= reference * 1.01, (name, res.hinf_norm)


@pytest.mark.parametrize("name", [pytest.param(name, id=name) for name, case in PLANTS.items()
                                  if case["h2_ref"] is not None])
def test_h2_synthesis_reaches_compleib_optimum(name):
    b = compleib_blocks(name)
    reference = PLANTS[name]["h2_ref"]
    res = h2_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl)
    check_h2_result(b, res)
    detail = f"{name}: ours {res.h2_norm:.6g}, SB10HD {reference:.6g}"
    assert res.h2_norm >= reference * (1 - 1e-3), f"below the exact optimum: {detail}"
    assert res.h2_norm <= reference * 1.01, detail

"""Synthesis against reference values: a published example and SLICOT.

Sources
-------
* Scherer, Gahinet and Chilali, "Multiobjective output-feedback control via LMI
  optimization", IEEE TAC 42(7), 1997, Example 7. The plant is the one reproduced in
  python-control's ``examples/scherer_etal_ex7_H2_h2syn.py`` and
  ``examples/scherer_etal_ex7_Hinf_hinfsyn.py`` (repository python-control/python-control).
  The H2 example states the optimal closed-loop H2 norm "7.748350599360575, the same as
  reported in [1]" ([1] = the SGC paper). The H-infinity example prints the gamma of
  ``control.hinfsyn`` but records no number, and no published H-infinity value was found;
  the H-infinity reference is therefore SLICOT's SB10AD (``control.hinfsyn``,
  python-control 0.10.2, slycot 0.7.1, gives 9.5080854670415), whose closed loop is
  verified here with the independent ``hinf_norm``.
* SLICOT SB10AD / SB10HD on a seeded catalogue of random plants that satisfy the standard
  assumptions. SB10AD is called through slycot directly with ``job=1`` (bisection) from
  gamma = 1e6: ``control.hinfsyn`` calls it with ``job=3`` from gamma = 1e100, which took
  over 30 s or hung on 4 of the 16 catalogue plants (python-control issue #152). SB10HD is
  called through ``control.h2syn``. SLICOT runs in a subprocess with a timeout; a plant on
  which it hangs is reported and skipped. SLICOT is not trusted blindly: its closed loop is
  recomputed and its norm checked with ``hinf_norm`` before it serves as a reference.
"""

from __future__ import annotations

import json
import select
import subprocess
import sys
import textwrap
import warnings

import control
import cvxpy as cp
import numpy as np
import pytest
from numpy.testing import assert_allclose
from reference_plants import sgc_plant

from sea_impedance import GeneralizedPlant, h2_norm, h2_synthesis, hinf_norm, hinf_synthesis

# ---------------------------------------------------------------- guarded SLICOT runner

_SLICOT_SCRIPT = textwrap.dedent(r"""
    import json, sys
    import numpy as np
    import control
    import slycot
    data = np.load(sys.argv[1])
    for i in range(int(sys.argv[2]), int(data["count"])):
        P = control.ss(data[f"A{i}"], data[f"B{i}"], data[f"C{i}"], data[f"D{i}"])
        ny, nu, h2 = int(data[f"ny{i}"]), int(data[f"nu{i}"]), bool(data[f"h2{i}"])
        rec = {"index": i}
        try:
            n, m, p = P.nstates, P.ninputs, P.noutputs
            out = slycot.sb10ad(n, m, p, nu, ny, 1e6, *(np.asarray(M) for M in
                                (P.A, P.B, P.C, P.D)), job=1)
            rec["hinf"] = {"gamma": float(out[0]),
                           "K": [np.asarray(M).tolist() for M in out[1:5]]}
        except Exception as exc:
            rec["hinf_error"] = f"{type(exc).__name__}: {exc}"
        if h2:
            try:
                K = control.h2syn(P, ny, nu)
                rec["h2"] = {"K": [np.asarray(M).tolist() for M in (K.A, K.B, K.C, K.D)]}
            except Exception as exc:
                rec["h2_error"] = f"{type(exc).__name__}: {exc}"
        print(json.dumps(rec), flush=True)
""")


def run_slicot(plants, tmp_path, *, timeout=20.0) -> dict[int, dict]:
    """SLICOT H-infinity (and H2 where asked) for each plant, in a subprocess.

    ``plants`` is a list of (StateSpace, n_meas, n_ctrl, want_h2). A plant on which the
    subprocess produces nothing within ``timeout`` seconds is recorded as hung, the process
    is killed, and the run resumes with the next plant.
    """
    path = tmp_path / "plants.npz"
    arrays: dict[str, np.ndarray] = {"count": np.array(len(plants))}
    for i, (P, ny, nu, h2) in enumerate(plants):
        for name in "ABCD":
            arrays[f"{name}{i}"] = np.asarray(getattr(P, name), dtype=float)
        arrays[f"ny{i}"], arrays[f"nu{i}"], arrays[f"h2{i}"] = np.array(ny), np.array(nu), \
            np.array(h2)
    np.savez(path, **arrays)
    results: dict[int, dict] = {}
    start = 0
    while start < len(plants):
        proc = subprocess.Popen([sys.executable, "-c", _SLICOT_SCRIPT, str(path), str(start)],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        assert proc.stdout is not None
        current, outcome = start, "eof"
        try:
            while True:
                ready, _, _ = select.select([proc.stdout], [], [], timeout)
                if not ready:
                    outcome = "hung"
                    break
                line = proc.stdout.readline()
                if not line:
                    break
                rec = json.loads(line)
                results[rec["index"]] = rec
                current = rec["index"] + 1
        finally:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
        if current >= len(plants):
            break
        results[current] = {"index": current, outcome: True}
        start = current + 1
    return results


def controller_from(rec_K) -> control.StateSpace:
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in rec_K)
    nk = A.shape[0] if np.asarray(rec_K[0]).size else 0
    return control.ss(A.reshape(nk, nk), B.reshape(nk, -1) if nk else np.zeros((0, D.shape[1])),
                      C.reshape(-1, nk) if nk else np.zeros((D.shape[0], 0)), D)


def slicot_check(P, ny, nu, rec) -> tuple[float | None, str]:
    """SLICOT's verified H-infinity norm, or None with the reason it cannot serve as reference.

    SB10AD lowers gamma "until the closed-loop system leaves stability" (its documentation):
    its gamma is an estimate, trusted here only when its own controller stabilizes the plant
    and reaches that gamma (closed-loop norm within [0.99, 1.001] of it).
    """
    if rec.get("hung"):
        return None, "SLICOT hung"
    if "hinf" not in rec:
        return None, f"SLICOT failed: {rec.get('hinf_error', 'no output')}"
    gamma = rec["hinf"]["gamma"]
    cl = P.lft(controller_from(rec["hinf"]["K"]), nu, ny)
    abscissa = float(np.max(np.linalg.eigvals(np.asarray(cl.A)).real))
    if abscissa >= 0:
        return None, f"SLICOT's controller does not stabilize (abscissa {abscissa:.3g}, " \
                     f"gamma {gamma:.6g})"
    norm = hinf_norm(cl)
    if not 0.99 * gamma <= norm <= gamma * (1 + 1e-3):
        return None, f"SLICOT's closed-loop norm {norm:.6g} is not its gamma {gamma:.6g}"
    return norm, "ok"


def textbook_lmi_optimum(P, ny, nu) -> float | None:
    """The H-infinity LMI of SGC (1997) in the plant's own coordinates, no conditioning.

    An independent second reference (written here, not the package's formulation): the
    optimal value only, which Clarabel reaches (to its tolerance) even where it reports
    "optimal_inaccurate"; None when it reports neither. D22 does not change the optimal
    gamma (K = K0 (I + D22 K0)^-1 maps the controllers one to one), so it is left out.
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    n, nw, nz = A.shape[0], B.shape[1] - nu, C.shape[0] - ny
    B1, B2, C1, Cy = B[:, :nw], B[:, nw:], C[:nz], C[nz:]
    D11, D12, D21 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw]
    X, Y = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True)
    Ah, Bh = cp.Variable((n, n)), cp.Variable((n, ny))
    Ch, Dh, g = cp.Variable((nu, n)), cp.Variable((nu, ny)), cp.Variable()
    Av = cp.bmat([[A @ X + B2 @ Ch, A + B2 @ Dh @ Cy], [Ah, Y @ A + Bh @ Cy]])
    Bv = cp.vstack([B1 + B2 @ Dh @ D21, Y @ B1 + Bh @ D21])
    Cv = cp.hstack([C1 @ X + D12 @ Ch, C1 + D12 @ Dh @ Cy])
    Dv = D11 + D12 @ Dh @ D21
    M = cp.bmat([[Av + Av.T, Bv, Cv.T], [Bv.T, -g * np.eye(nw), Dv.T],
                 [Cv, Dv, -g * np.eye(nz)]])
    problem = cp.Problem(cp.Minimize(g), [M << 0, cp.bmat([[X, np.eye(n)], [np.eye(n), Y]]) >> 0])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver="CLARABEL")
    except cp.error.SolverError:
        return None
    return float(g.value) if problem.status in ("optimal", "optimal_inaccurate") else None


# ---------------------------------------------------------------- SGC 1997, Example 7

SGC_H2_OPTIMUM = 7.748350599360575     # SGC (1997) Ex. 7, as quoted by python-control
SGC_HINF_SLICOT = 9.5080854670415      # SLICOT SB10AD (see the module docstring)


@pytest.fixture(scope="module")
def sgc_slicot(tmp_path_factory, slycot):
    plants = [(sgc_plant("hinf"), 1, 1, False), (sgc_plant("h2"), 1, 1, True)]
    return run_slicot(plants, tmp_path_factory.mktemp("sgc"))


def test_sgc_example_7_h2(recheck):
    P = sgc_plant("h2")
    res = h2_synthesis(P, n_meas=1, n_ctrl=1)
    assert res.stable and res.method == "h2"
    # No controller beats the optimum; ours is within 1% of it (0.2% by its tolerance).
    assert res.h2_norm >= SGC_H2_OPTIMUM * (1 - 1e-6)
    assert_allclose(res.h2_norm, SGC_H2_OPTIMUM, rtol=0.01)
    assert res.certified_h2 is not None and res.h2_norm <= res.certified_h2 * (1 + 1e-6)
    gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1, n_z2=3)
    recheck(gp, res, h2_bound=res.certified_h2)


def test_sgc_example_7_hinf(recheck):
    P = sgc_plant("hinf")
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    assert res.stable and res.method == "hinf"
    assert res.hinf_norm >= SGC_HINF_SLICOT * (1 - 1e-6)
    assert_allclose(res.hinf_norm, SGC_HINF_SLICOT, rtol=0.01)
    assert res.certified_hinf is not None and res.hinf_norm <= res.certified_hinf * (1 + 1e-6)
    gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    recheck(gp, res, hinf_bound=res.certified_hinf)


def test_sgc_references_reproduced_by_slicot(sgc_slicot):
    # The recorded values are what SLICOT gives today, and SLICOT's controllers achieve them.
    P = sgc_plant("hinf")
    norm, reason = slicot_check(P, 1, 1, sgc_slicot[0])
    assert reason == "ok"
    assert_allclose(sgc_slicot[0]["hinf"]["gamma"], SGC_HINF_SLICOT, rtol=1e-5)
    assert_allclose(norm, SGC_HINF_SLICOT, rtol=1e-5)
    if "h2" not in sgc_slicot[1]:
        pytest.skip(f"SLICOT h2syn unavailable: {sgc_slicot[1]}")
    K = controller_from(sgc_slicot[1]["h2"]["K"])
    assert_allclose(h2_norm(sgc_plant("h2").lft(K, 1, 1)), SGC_H2_OPTIMUM, rtol=1e-9)


# ---------------------------------------------------------------- random catalogue vs SLICOT


def pencil_margin(A, B, C, D, omega) -> float:
    """min over the grid of sigma_min([A - jwI, B; C, D]): small near an imaginary-axis zero.

    The data are of order one, so an absolute threshold is meaningful.
    """
    n = A.shape[0]
    worst = np.inf
    for w in omega:
        M = np.block([[A - 1j * w * np.eye(n), B], [C, D]])
        worst = min(worst, np.linalg.svd(M, compute_uv=False)[min(M.shape) - 1])
    return float(worst)


def catalogue_plant(index: int):
    """A random plant meeting the standard H-infinity assumptions, seeded by ``index``.

    n = 2..8 states; D12 = [0; I] (full column rank), D21 = [0, I] (full row rank); odd
    indices have random D11 and D22; the pencils of (A, B2, C1, D12) and (A, B1, Cy, D21)
    have no zeros near the imaginary axis, (A, B2) is controllable and (Cy, A) observable.
    """
    rng = np.random.default_rng(20240 + index)
    n = 2 + index % 7
    feedthrough = index % 2 == 1
    omega = np.concatenate([[0.0], np.logspace(-3, 3, 61)])
    while True:
        nu, ny = int(rng.integers(1, 3)), int(rng.integers(1, 3))
        nw, nz = ny + int(rng.integers(0, 2)), nu + int(rng.integers(1, 3))
        A = rng.standard_normal((n, n)) / np.sqrt(n)
        B1, B2 = rng.standard_normal((n, nw)), rng.standard_normal((n, nu))
        C1, Cy = rng.standard_normal((nz, n)), rng.standard_normal((ny, n))
        D12 = np.vstack([np.zeros((nz - nu, nu)), np.eye(nu)])
        D21 = np.hstack([np.zeros((ny, nw - ny)), np.eye(ny)])
        D11 = 0.3 * rng.standard_normal((nz, nw)) if feedthrough else np.zeros((nz, nw))
        D22 = 0.3 * rng.standard_normal((ny, nu)) if feedthrough else np.zeros((ny, nu))
        ok = (pencil_margin(A, B2, C1, D12, omega) > 1e-2
              and pencil_margin(A, B1, Cy, D21, omega) > 1e-2
              and np.linalg.matrix_rank(control.ctrb(A, B2)) == n
              and np.linalg.matrix_rank(control.obsv(A, Cy)) == n)
        if ok:
            P = control.ss(A, np.hstack([B1, B2]), np.vstack([C1, Cy]),
                           np.block([[D11, D12], [D21, D22]]))
            return P, ny, nu, not feedthrough


CATALOGUE = list(range(16))

# Catalogue plants on which the package fails, marked strict xfail (a fix turns the
# entry into a failure, to be removed). None now: plants 1, 2, 3, 5, 6, 12 and 13 for
# H-infinity and 6 and 12 for H2 failed at the time of the review (suboptimal by 1.4-6.6 %,
# recovery failures, or a first solve not normalized) and are fixed.
KNOWN_FAILURES: dict[tuple[str, int], str] = {}


def _mark(kind: str, index: int):
    reason = KNOWN_FAILURES.get((kind, index))
    if reason is None:
        return pytest.param(index, id=f"plant{index}")
    return pytest.param(index, id=f"plant{index}",
                        marks=pytest.mark.xfail(strict=True, reason=reason))


@pytest.fixture(scope="module")
def catalogue(tmp_path_factory, slycot):
    plants = [catalogue_plant(i) for i in CATALOGUE]
    return plants, run_slicot(plants, tmp_path_factory.mktemp("catalogue"))


@pytest.mark.slow
@pytest.mark.parametrize("index", [_mark("hinf", i) for i in CATALOGUE])
def test_hinf_synthesis_vs_slicot(catalogue, index, recheck):
    plants, slicot = catalogue
    P, ny, nu, _ = plants[index]
    res = hinf_synthesis(P, n_meas=ny, n_ctrl=nu)
    gp = GeneralizedPlant.from_statespace(P, n_meas=ny, n_ctrl=nu)
    recheck(gp, res, hinf_bound=res.certified_hinf)
    reference, reason = slicot_check(P, ny, nu, slicot[index])
    if reference is None:
        # SLICOT's controller cannot serve as reference (the reason says why). Its gamma
        # still estimates the optimum: when the textbook LMI agrees with it within 1%, two
        # independent methods agree and their optimum is the reference.
        optimum = textbook_lmi_optimum(P, ny, nu)
        gamma = slicot[index].get("hinf", {}).get("gamma")
        if optimum is None or gamma is None or abs(optimum - gamma) > 0.01 * gamma:
            pytest.skip(f"no trusted reference: {reason}; textbook LMI optimum {optimum}")
        reference = min(optimum, gamma)
    # No controller beats the optimum (up to the solvers' accuracy), and ours is within 1%.
    assert res.hinf_norm >= reference * (1 - 2e-3), f"plant {index}"
    assert_allclose(res.hinf_norm, reference, rtol=0.01, err_msg=f"plant {index}: {reason}")


@pytest.mark.slow
@pytest.mark.parametrize("index", [_mark("h2", i) for i in CATALOGUE if i % 2 == 0])
def test_h2_synthesis_vs_slicot(catalogue, index, recheck):
    plants, slicot = catalogue
    P, ny, nu, _ = plants[index]
    res = h2_synthesis(P, n_meas=ny, n_ctrl=nu)
    gp = GeneralizedPlant.from_statespace(P, n_meas=ny, n_ctrl=nu, n_z2=P.noutputs - ny)
    recheck(gp, res, h2_bound=res.certified_h2)
    rec = slicot[index]
    if "h2" not in rec:
        pytest.skip(f"SLICOT h2syn gave no controller: {rec.get('h2_error', rec)}")
    cl = P.lft(controller_from(rec["h2"]["K"]), nu, ny)
    reference = h2_norm(cl)
    if not np.isfinite(reference):
        pytest.skip("SLICOT h2syn's controller does not stabilize the plant")
    assert res.h2_norm >= reference * (1 - 1e-3)  # SB10HD is the exact H2 optimum
    assert_allclose(res.h2_norm, reference, rtol=0.01, err_msg=f"plant {index}")

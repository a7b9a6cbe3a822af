"""Shared fixtures of the foundation tests (kept minimal; other test files add their own)."""

from __future__ import annotations

import fcntl
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
import scipy.linalg as la
from reference_plants import sigma_max_sweep as _sigma_max_sweep

from sea_impedance import SEAParameters

# The test files that take longest (their summed time in either tier, measured with
# --durations), longest first. A run hands whole files to its two workers (--dist loadfile
# --no-loadscope-reorder) in collection order, one more as each finishes: started first,
# the long files run beside each other and the short ones fill in behind them, instead of
# one long file starting last while the other worker idles.
LONG_FILES = (
    "test_identify_intervals.py",
    "test_identify.py",
    "test_robustness.py",
    "test_gallery.py",
    "test_cli.py",
    "test_compare.py",
    "test_every_target.py",
    "test_spec_design.py",
    "test_industrial_actuator.py",
    "test_realization.py",
    "test_compleib.py",
    "test_synthesis_properties.py",
    "test_singular_plants.py",
    "test_baseline_tuning.py",
    "test_paper_cases.py",
    "test_limits.py",
    "test_sweep.py",
    "test_without_slycot.py",
    "test_readme_table.py",
    "test_diagnostics.py",
    "test_docs.py",
    "test_doctests.py",
)


def pytest_collection_modifyitems(config, items):
    """Long files first (see LONG_FILES); each file's tests keep their order."""
    rank = {name: i for i, name in enumerate(LONG_FILES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


@pytest.fixture(scope="session")
def slycot():
    """SLICOT through slycot, for the tests that cross-check against it (skipped without it).

    Requested per test, so that analytic and published-value tests in the same module still
    run on a machine without slycot.
    """
    return pytest.importorskip("slycot")


@pytest.fixture(scope="session")
def paper_params() -> SEAParameters:
    """The platform of the paper's Table 1 (Yu and Zou 2017)."""
    return SEAParameters.paper()


@pytest.fixture(scope="session")
def once_per_run(tmp_path_factory, worker_id) -> Callable[[str, Callable[[], Any]], Any]:
    """``get(key, compute)``: ``compute()`` run once per test run, whichever worker asks first.

    The pytest-xdist workers share the run's temporary root: the first to ask computes
    the value under an exclusive file lock and pickles it there (with cloudpickle, since
    python-control's StateSpace holds a lambda), the others wait for the lock and unpickle
    it. For expensive results several test files need (each file runs on one worker, see
    the Makefile's --dist loadfile).
    """
    import cloudpickle

    root = tmp_path_factory.getbasetemp()
    root = root.parent if worker_id != "master" else root
    memo: dict[str, Any] = {}

    def get(key: str, compute: Callable[[], Any]) -> Any:
        if key not in memo:
            path = root / f"once-{key}.pickle"
            with open(root / f"once-{key}.lock", "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)
                if not path.exists():
                    path.write_bytes(cloudpickle.dumps(compute()))
                memo[key] = pickle.loads(path.read_bytes())
        return memo[key]

    return get


@pytest.fixture(scope="session")
def general_case_once(once_per_run):
    """``design_general_case`` of the paper's platform, with its default sweep, once per run.

    The W_e roll-off sweep (four cutoffs, about 100 s) is what both ``reproduce`` and the
    ``experiment`` command design for the general case; the tests of the two commands run
    them in-process with :func:`sea_impedance.workflows.reproduce.design_general_case` replaced by
    ``patched(real)``, which gives this value for exactly that call and defers every other
    call to the real function.
    """
    from sea_impedance.workflows import reproduce

    real = reproduce.design_general_case
    value = once_per_run("general-case-paper", lambda: real(SEAParameters.paper()))

    def patched(params, **options):
        if params == SEAParameters.paper() and set(options) <= {"progress"}:
            return value
        return real(params, **options)

    return patched


@pytest.fixture(scope="session")
def paper_designs(paper_params):
    """The paper's three stiffness cases designed at both of its bounds (Section 4.1).

    Maps the case name to ``(case, target, weights, result)``; shared by every test
    module that needs a designed controller, so each is designed once per session.
    """
    from sea_impedance import PAPER_CASES, Weights, design_impedance_controller

    out = {}
    for case in PAPER_CASES:
        if not case.is_stiffness:
            continue
        target = case.target(paper_params)
        weights = Weights.paper(paper_params, target)
        result = design_impedance_controller(paper_params, target, weights=weights,
                                             gamma_e=case.gamma_e, gamma_u=case.gamma_u)
        out[case.name] = (case, target, weights, result)
    return out


def _recheck(plant, result, *, hinf_bound=None, h2_bound=None, rtol=1e-6):
    """Re-check a synthesis result independently of the package.

    The closed loop is recomputed with python-control's ``StateSpace.lft``;
    stability from the eigenvalues; the H-infinity norm of the z_inf channel
    from a dense frequency sweep (a lower bound, which must not exceed the
    bound) and from ``hinf_norm``; the H2 norm of the z_2 channel from a
    Lyapunov equation solved here. Returns the values found.
    """
    from sea_impedance import hinf_norm

    cl = plant.sys.lft(result.controller, nu=plant.n_u, ny=plant.n_y)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (cl.A, cl.B, cl.C, cl.D))
    assert cl.ninputs == plant.n_w and cl.noutputs == plant.n_zinf + plant.n_z2
    poles = np.linalg.eigvals(A)
    abscissa = float(np.max(poles.real))
    assert abscissa < 0.0, f"closed loop unstable: spectral abscissa {abscissa:.3g}"
    out = {"abscissa": abscissa}
    if plant.n_zinf:
        rows = slice(0, plant.n_zinf)
        omega = np.concatenate([[0.0], np.logspace(-5, 7, 4000), np.abs(poles)])
        if np.isfinite(result.peak_frequency):
            omega = np.append(omega, result.peak_frequency)
        sweep = float(np.max(_sigma_max_sweep(A, B, C[rows], D[rows], omega)))
        sweep = max(sweep, float(np.linalg.norm(D[rows], 2)))
        norm = hinf_norm(cl[rows, :])
        out.update(sweep=sweep, hinf=norm)
        # The sweep is a lower bound of the true norm; hinf_norm must not be below it.
        assert norm >= sweep * (1 - 1e-8)
        assert np.isclose(norm, result.hinf_norm, rtol=1e-6, atol=0.0)
        if hinf_bound is not None:
            assert sweep <= hinf_bound * (1 + rtol), (sweep, hinf_bound)
            assert norm <= hinf_bound * (1 + rtol), (norm, hinf_bound)
    if plant.n_z2:
        rows = slice(plant.n_zinf, plant.n_zinf + plant.n_z2)
        D2 = D[rows]
        scale = max(1.0, float(np.abs(C[rows]).max()))
        assert np.all(np.abs(D2) <= 1e-12 * scale), f"H2 channel has feedthrough {D2}"
        W = la.solve_continuous_lyapunov(A, -B @ B.T)
        h2 = float(np.sqrt(max(np.trace(C[rows] @ W @ C[rows].T), 0.0)))
        out["h2"] = h2
        assert np.isclose(h2, result.h2_norm, rtol=1e-6, atol=0.0)
        if h2_bound is not None:
            assert h2 <= h2_bound * (1 + rtol), (h2, h2_bound)
    return out


@pytest.fixture(scope="session")
def recheck():
    """The independent re-check of a synthesis result, as a callable (see ``_recheck``)."""
    return _recheck


@pytest.fixture(scope="session")
def sigma_max_sweep():
    """sigma_max(G(jw)) on a grid, computed without the package: f(A, B, C, D, omega)."""
    return _sigma_max_sweep

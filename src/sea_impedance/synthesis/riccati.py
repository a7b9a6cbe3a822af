"""H-infinity synthesis by two Riccati equations and gamma-iteration (regular plants).

For a *regular* plant (``D_zu`` of full column rank, ``D_yw`` of full row rank,
no zeros of ``[A - jwI, B_u; C_z, D_zu]`` or ``[A - jwI, B_w; C_y, D_yw]`` on
the imaginary axis), the H-infinity problem has the state-space solution of
Glover and Doyle (1988): a level gamma is achievable if and only if gamma is
above the feedthrough floor, the Hamiltonians ``H_inf`` and ``J_inf`` have
stabilizing solutions ``X >= 0`` and ``Y >= 0`` and ``rho(X Y) < gamma^2``.
Each test is two ordered Schur decompositions of size ``2n``, so the optimum
is bisected in milliseconds where the LMI route needs several interior-point
solves. The central controller at the final level is returned; the caller
verifies it independently, as every controller.

The plant is brought to the normalized form ``D12 = [0; I]``, ``D21 = [0, I]``
by orthogonal changes of ``z`` and ``w`` (which keep every norm) and scalings of
``u`` and ``y``, and ``D22`` is shifted out of the loop (``K = K~ (I + D22 K~)^-1``).
Singular plants are left to the LMI route, which regularizes them.

References
----------
K. Glover, J. C. Doyle, "State-space formulae for all stabilizing controllers
that satisfy an H-infinity norm bound and relations to risk sensitivity",
Systems & Control Letters 11, 1988; K. Zhou, J. C. Doyle, K. Glover, *Robust
and Optimal Control*, Prentice Hall 1996, Section 17.2 (the general case), whose
symbols are used here; M. G. Safonov, D. J. N. Limebeer, R. Y. Chiang,
"Simplifying the H-infinity theory via loop-shifting", IJC 50(6), 1989.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .assumptions import hinf_floor
from .plant import PlantBlocks

__all__ = ["RiccatiSolution", "riccati_hinf", "regular"]

# Relative rank threshold for D12 and D21: below it the plant is treated as singular.
_RANK_RTOL = 1e-7


@dataclass(frozen=True)
class RiccatiSolution:
    """The central controller at level ``gamma`` and the bracket of the search.

    ``upper`` is the lowest level that passed the Riccati test, ``lower`` the
    highest that failed it (or the feedthrough floor); ``gamma >= upper`` is the
    level of this controller. ``tests`` counts the Riccati tests so far.
    ``consistent`` is False when a level below ``lower`` passed the test after
    all (:data:`PROBES`): the test gave a false "no" on the way, so ``upper`` is
    not known to be near the optimum and the caller must not trust it alone.

    Attributes
    ----------
    Ak, Bk, Ck, Dk : numpy.ndarray
        The central controller from ``y`` to ``u`` of the plant as given (``D_yu``
        and the scalings of ``u`` and ``y`` undone), order ``n``:
        ``(n, n)``, ``(n, n_y)``, ``(n_u, n)``, ``(n_u, n_y)``.
    gamma : float
        The level of this controller (units of ``z`` per unit of ``w``).
    lower : float
        The highest level that failed the test, or the feedthrough floor.
    upper : float
        The lowest level that passed the test.
    tests : int
        Riccati tests made so far.
    consistent : bool
        False when a level below ``lower`` passed (see above); True by default.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> blk = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> sol = next(riccati_hinf(blk, tolerance=0.002))
    >>> sol.lower < sol.upper < sol.gamma, sol.consistent
    (True, True)
    """

    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    gamma: float
    lower: float
    upper: float
    tests: int
    consistent: bool = True


@dataclass(frozen=True)
class _Normalized:
    """The plant in the form D12 = [0; I], D21 = [0, I], D22 = 0, and the way back."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D22: np.ndarray     # of the scaled plant, shifted out of the loop
    u_of: np.ndarray    # u = u_of @ u~
    y_of: np.ndarray    # y~ = y_of @ y


def regular(blk: PlantBlocks) -> bool:
    """Whether ``D_zu`` has full column rank and ``D_yw`` full row rank.

    Each is tested after scaling its columns (the controls) or rows (the
    measurements) to unit norm, a change of units that does not change the
    problem, to 1e-7 of its largest singular value. Imaginary-axis zeros are
    not tested here: with them, no level passes the Riccati test.

    Parameters
    ----------
    blk : PlantBlocks
        Blocks of the generalized plant; ``D_zu`` is ``Dinf_u`` (the H-infinity
        channel).

    Returns
    -------
    bool
        True when both ranks are full (an empty block counts as full).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> blk = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> regular(blk)
    True
    >>> regular(blk._replace(Dyw=blk.Dyw * 0))     # noise-free measurement: singular
    False
    """
    def full(M: np.ndarray, axis: int) -> bool:
        rank = M.shape[1 - axis]
        if rank == 0:
            return True
        norms = np.linalg.norm(M, axis=axis)
        if M.shape[axis] < rank or not np.all(norms > 0):
            return False
        unit = M / norms if axis == 0 else M / norms[:, None]
        s = np.linalg.svd(unit, compute_uv=False)
        return bool(s[-1] > _RANK_RTOL * s[0])

    return full(blk.Dinf_u, 0) and full(blk.Dyw, 1)


def _normalize(blk: PlantBlocks) -> _Normalized:
    """Orthogonal changes of z and w, scalings of u and y (Zhou-Doyle-Glover Section 17.2)."""
    nu, ny = blk.Bu.shape[1], blk.Cy.shape[0]
    U, s, Vt = np.linalg.svd(blk.Dinf_u)              # D12 = U [S; 0] V'
    theta = np.vstack([U[:, nu:].T, U[:, :nu].T])     # theta D12 = [0; S V']
    u_of = Vt.T / s                                   # u = V S^-1 u~
    Ut, st, Vtt = np.linalg.svd(blk.Dyw)              # D21 = U~ [S~, 0] V~'
    theta_w = np.hstack([Vtt[ny:].T, Vtt[:ny].T])     # D21 theta_w = [0, U~ S~]
    y_of = (Ut / st).T                                # y~ = S~^-1 U~' y
    B1, B2 = blk.Bw @ theta_w, blk.Bu @ u_of
    C1, C2 = theta @ blk.Cinf, y_of @ blk.Cy
    # Diagonally balanced states (powers of 2, so exact): a plant whose control enters with a
    # large gain and is weighed with a small one otherwise gives a Hamiltonian whose entries
    # span many decades, and the test for eigenvalues on the imaginary axis, relative to its
    # largest entry, would fail at every level. The controller maps y to u, so its own state
    # coordinates, and with them this change, need no undoing.
    n, nb, nc = blk.A.shape[0], B1.shape[1] + B2.shape[1], C1.shape[0] + C2.shape[0]
    M = np.zeros((n + nb + nc, n + nb + nc))
    M[:n, :n], M[:n, n:n + nb], M[n + nb:, :n] = blk.A, np.hstack([B1, B2]), np.vstack([C1, C2])
    d = sla.matrix_balance(M, permute=False, separate=True)[1][0][:n]
    A = blk.A * (d[None, :] / d[:, None])
    return _Normalized(A=A, B1=B1 / d[:, None], B2=B2 / d[:, None], C1=C1 * d[None, :],
                       C2=C2 * d[None, :], D11=theta @ blk.Dinf_w @ theta_w,
                       D22=y_of @ blk.Dyu @ u_of, u_of=u_of, y_of=y_of)


def _ric(H: np.ndarray, n: int) -> tuple[np.ndarray, bool] | None:
    """The stabilizing solution ``X >= 0`` of the Riccati equation of Hamiltonian ``H`` and
    whether that was borderline, or None.

    None when ``H`` has eigenvalues on (or numerically at) the imaginary axis, the stable
    invariant subspace is not a graph over the first n coordinates, or ``X`` is not
    positive semidefinite (:func:`_psd`). Borderline: ``X`` is zero to its rounding but
    has eigenvalues below zero, so the test cannot tell a zero ``X`` from a small
    indefinite one (:func:`riccati_hinf` decides by the controller).
    """
    try:
        # The size against which a real part counts as zero: that of H balanced by a diagonal
        # similarity (its eigenvalues are those of H; its largest entry is not inflated by
        # the units of the states).
        scale = float(np.max(np.abs(sla.matrix_balance(H, permute=False)[0]))) or 1.0
        T, Z, sdim = sla.schur(H, output="real", sort="lhp")
    except (np.linalg.LinAlgError, ValueError):
        return None    # the reordering failed: eigenvalues too close to the axis to separate
    if sdim != n:
        return None
    ev = np.linalg.eigvals(T)
    if np.min(np.abs(ev.real)) < 1e-10 * scale:
        return None
    U1, U2 = Z[:n, :n], Z[n:, :n]
    cond = float(np.linalg.cond(U1))
    if cond > 1e12:
        return None
    X = np.linalg.solve(U1.T, U2.T).T
    X = (X + X.T) / 2
    # The stable subspace is known to about eps |H| / gap, its gap to the unstable one at
    # least twice the smallest |real part|; X = U2 U1^-1 multiplies that by cond(U1)(1+|X|).
    gap = 2.0 * float(np.min(np.abs(ev.real))) / scale
    floor = 100.0 * np.finfo(float).eps / gap * cond * (1.0 + float(np.linalg.norm(X, 2)))
    if _psd(X):
        return X, False
    return (X, True) if _zero(X, floor) else None


def _psd(X: np.ndarray) -> bool:
    """X >= 0 to 1e-6 of its largest eigenvalue.

    A structural zero eigenvalue (a mode the disturbance does not reach) comes
    out of the Riccati solve at a few 1e-9 of the largest, of either sign; below
    the optimum X is clearly indefinite (it passes through infinity).
    """
    ev = np.linalg.eigvalsh(X)
    return bool(ev.size == 0 or ev[0] >= -1e-6 * max(float(np.max(np.abs(ev))), 1e-300))


def _zero(X: np.ndarray, floor: float) -> bool:
    """Every eigenvalue of X within ``floor``: X may be zero, its signs rounding.

    A zero solution (an exactly measured disturbance gives ``Y = 0``) comes out
    of the Schur solve as rounding of either sign, which a slow pole (a
    near-integrator weight: a small spectral gap) magnifies past any relative
    test; ``floor`` bounds that rounding (:func:`_ric`).
    """
    return bool(np.max(np.abs(np.linalg.eigvalsh(X))) <= floor)


def _blocks(nz: _Normalized) -> tuple[int, int, int, int, int]:
    n = nz.A.shape[0]
    return n, nz.B1.shape[1], nz.B2.shape[1], nz.C1.shape[0], nz.C2.shape[0]


def _riccati_pair(nz: _Normalized, gamma: float):
    """X, Y, F, L of the general case (Zhou-Doyle-Glover Section 17.2) at ``gamma``.

    None when ``gamma`` is not achievable: a Hamiltonian without a stabilizing
    solution, ``X`` or ``Y`` not positive semidefinite, or ``rho(X Y) >= gamma^2``.
    """
    n, nw, nu, nzo, ny = _blocks(nz)
    A, B1, B2, C1, C2, D11 = nz.A, nz.B1, nz.B2, nz.C1, nz.C2, nz.D11
    g2 = gamma * gamma
    B = np.hstack([B1, B2])
    C = np.vstack([C1, C2])
    D1d = np.hstack([D11, np.vstack([np.zeros((nzo - nu, nu)), np.eye(nu)])])   # [D11 D12]
    Dd1 = np.vstack([D11, np.hstack([np.zeros((ny, nw - ny)), np.eye(ny)])])    # [D11; D21]
    R = D1d.T @ D1d
    R[:nw, :nw] -= g2 * np.eye(nw)
    Rt = Dd1 @ Dd1.T
    Rt[:nzo, :nzo] -= g2 * np.eye(nzo)
    try:
        Ri = np.linalg.inv(R)
        Rti = np.linalg.inv(Rt)
    except np.linalg.LinAlgError:
        return None
    Ax = A - B @ Ri @ D1d.T @ C1
    Hx = np.block([[Ax, -B @ Ri @ B.T],
                   [-C1.T @ C1 + C1.T @ D1d @ Ri @ D1d.T @ C1, -Ax.T]])
    xs = _ric(Hx, n)
    if xs is None:
        return None
    X, x_borderline = xs
    Ay = A.T - C.T @ Rti @ Dd1 @ B1.T
    Hy = np.block([[Ay, -C.T @ Rti @ C],
                   [-B1 @ B1.T + B1 @ Dd1.T @ Rti @ Dd1 @ B1.T, -Ay.T]])
    ys = _ric(Hy, n)
    if ys is None:
        return None
    Y, y_borderline = ys
    rho = float(np.max(np.abs(np.linalg.eigvals(X @ Y)))) if n else 0.0
    if rho >= g2 * (1.0 - 1e-9):
        return None
    F = -Ri @ (D1d.T @ C1 + B.T @ X)
    L = -(B1 @ Dd1.T + Y @ C.T) @ Rti
    return X, Y, F, L, x_borderline or y_borderline


_Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _central(nz: _Normalized, gamma: float, pair) -> _Matrices | None:
    """The central controller (Q = 0) of the normalized plant at ``gamma``."""
    n, nw, nu, nzo, ny = _blocks(nz)
    X, Y, F, L, _ = pair
    A, B2, C2, D11 = nz.A, nz.B2, nz.C2, nz.D11
    B = np.hstack([nz.B1, B2])
    g2 = gamma * gamma
    p, m = nzo - nu, nw - ny               # rows of D1111, columns of D1111
    D1111, D1112 = D11[:p, :m], D11[:p, m:]
    D1121, D1122 = D11[p:, :m], D11[p:, m:]
    F12, F2 = F[m:nw], F[nw:]
    L12, L2 = L[:, p:nzo], L[:, nzo:]
    inv_row = np.linalg.inv(g2 * np.eye(p) - D1111 @ D1111.T) if p else np.zeros((0, 0))
    inv_col = np.linalg.inv(g2 * np.eye(m) - D1111.T @ D1111) if m else np.zeros((0, 0))
    Dh11 = -D1121 @ D1111.T @ inv_row @ D1112 - D1122
    try:
        Dh12 = np.linalg.cholesky(np.eye(nu) - D1121 @ inv_col @ D1121.T)
        Dh21 = np.linalg.cholesky(np.eye(ny) - D1112.T @ inv_row @ D1112).T
        Z = np.linalg.inv(np.eye(n) - Y @ X / g2)
    except np.linalg.LinAlgError:
        return None
    Bh2 = Z @ (B2 + L12) @ Dh12
    Ch2 = -Dh21 @ (C2 + F12)
    Bh1 = -Z @ L2 + Bh2 @ np.linalg.solve(Dh12, Dh11)
    Ch1 = F2 + Dh11 @ np.linalg.solve(Dh21, Ch2)
    Ah = A + B @ F + Bh1 @ np.linalg.solve(Dh21, Ch2)
    return Ah, Bh1, Ch1, Dh11


def _back(nz: _Normalized, Ak, Bk, Ck, Dk) -> _Matrices | None:
    """The controller of the user's plant: D22 shifted back in, then u and y unscaled."""
    nu = nz.B2.shape[1]
    D22 = nz.D22
    if np.any(D22):
        # u~ = K~ (y~ - D22 u~): K = K~ (I + D22 K~)^-1.
        M = np.eye(nu) + Dk @ D22
        if np.linalg.cond(M) > 1e12:
            return None
        Mi = np.linalg.inv(M)
        Ck, Dk = Mi @ Ck, Mi @ Dk
        Ak = Ak - Bk @ D22 @ Ck
        Bk = Bk - Bk @ D22 @ Dk
    return Ak, Bk @ nz.y_of, nz.u_of @ Ck, nz.u_of @ Dk @ nz.y_of


def _reaches(blk: PlantBlocks, nz: _Normalized, gamma: float, pair) -> bool:
    """Whether the central controller at ``gamma`` stabilizes the plant and keeps its
    H-infinity norm below ``gamma`` (to 1e-6): a proof that the level is achievable."""
    from .norms import hinf_norm

    central = _central(nz, gamma, pair)
    out = _back(nz, *central) if central is not None else None
    if out is None or not all(np.all(np.isfinite(M)) for M in out):
        return False
    Ak, Bk, Ck, Dk = out
    nu = blk.Bu.shape[1]
    try:
        E = np.linalg.inv(np.eye(nu) - Dk @ blk.Dyu)     # u = E (Ck xk + Dk Cy x + Dk Dyw w)
    except np.linalg.LinAlgError:
        return False
    Ux, Uk, Uw = E @ Dk @ blk.Cy, E @ Ck, E @ Dk @ blk.Dyw
    Yx, Yk, Yw = blk.Cy + blk.Dyu @ Ux, blk.Dyu @ Uk, blk.Dyw + blk.Dyu @ Uw
    A = np.block([[blk.A + blk.Bu @ Ux, blk.Bu @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    B = np.vstack([blk.Bw + blk.Bu @ Uw, Bk @ Yw])
    C = np.hstack([blk.Cinf + blk.Dinf_u @ Ux, blk.Dinf_u @ Uk])
    D = blk.Dinf_w + blk.Dinf_u @ Uw
    if not np.all(np.isfinite(A)) or np.max(np.linalg.eigvals(A).real) >= 0:
        return False
    import control

    return bool(hinf_norm(control.ss(A, B, C, D)) <= gamma * (1.0 + 1e-6))


# Back-offs above the lowest level that passed, tried in turn until a central controller
# can be formed and (in the caller) passes the independent check.
BACK_OFFS = (0.5, 1.0, 2.0, 5.0, 25.0)
_MAX_TESTS = 200

# Relative steps below the bisection's highest failed level that must fail as well: a pass
# there shows a false "no" on the way (the feasible levels are an interval [optimum, inf)).
PROBES = (0.01, 0.05, 0.2)


def riccati_hinf(blk: PlantBlocks, *, tolerance: float,
                 max_gamma: float = 1e12) -> Iterator[RiccatiSolution]:
    """Bisect the optimal level; yield central controllers at levels just above it.

    The lowest level that passes is bracketed to a relative width of
    ``tolerance / 4`` (at most 200 tests, none below 1e-9 of the plant's size);
    controllers are then built at ``upper * (1 + k tolerance)`` for k in
    ``BACK_OFFS`` (a level a little above the optimum keeps ``I - Y X / gamma^2``
    well conditioned), for the caller to verify in turn. ``lower`` is the highest
    level that failed the numerical test (or the feedthrough floor), not a proof
    of infeasibility: near an optimum that is only approached (an exactly
    measured disturbance) the test fails on conditioning first. Yields nothing when the plant is not regular,
    has no states, or no level up to ``max_gamma`` passes; the caller then uses
    the LMI route.

    Parameters
    ----------
    blk : PlantBlocks
        Blocks of the generalized plant; all of ``z`` is the H-infinity channel
        (``Cinf``, ``Dinf_w``, ``Dinf_u``).
    tolerance : float
        Relative width of the search (see above), e.g. 0.002.
    max_gamma : float, optional
        Highest level searched (default 1e12), units of ``z`` per unit of ``w``.

    Yields
    ------
    RiccatiSolution
        The central controller at each back-off level that passes the test and
        gives finite matrices, lowest level first.

    References
    ----------
    K. Glover, J. C. Doyle (1988), "State-space formulae for all stabilizing
    controllers that satisfy an H-infinity norm bound and relations to risk
    sensitivity", Systems & Control Letters 11:167-172; Doyle, Glover,
    Khargonekar & Francis (1989), "State-space solutions to standard H2 and
    H-infinity control problems", IEEE TAC 34(8):831-847; Zhou, Doyle & Glover
    (1996), *Robust and Optimal Control*, Chapter 17 (the general case, with
    ``D11 != 0``, whose formulae and symbols are used).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> blk = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> sol = next(riccati_hinf(blk, tolerance=0.002))
    >>> round(sol.lower, 4), round(sol.upper, 4), round(sol.gamma, 4)
    (0.732, 0.7322, 0.7329)
    """
    if not regular(blk) or blk.Cinf.shape[0] == 0 or blk.A.shape[0] == 0:
        return
    nz = _normalize(blk)
    floor = hinf_floor(blk.Dinf_w, blk.Dinf_u, blk.Dyw)   # Parrott: no level at or below it
    lower = floor
    tests = 0

    def ok(gamma: float):
        nonlocal tests
        tests += 1
        pair = _riccati_pair(nz, gamma)
        if pair is None or not pair[-1]:
            return pair
        # A borderline solution: the level is reached if its central controller reaches it.
        return pair if _reaches(blk, nz, gamma, pair) else None

    # Levels below 1e-9 of the plant's own size are zero to working precision (an optimum
    # of 0 is reached when the disturbance is measured exactly): not searched below.
    size = max(lower, float(np.linalg.norm(nz.D11, 2)) if nz.D11.size else 0.0,
               float(np.linalg.norm(nz.C1, 2) * np.linalg.norm(nz.B1, 2))
               / max(float(np.linalg.norm(nz.A, 2)), 1e-300) if nz.A.size else 0.0) or 1.0
    limit = 1e-9 * size
    upper = max(2.0 * lower, 1e-6 * size)
    if ok(upper) is not None:
        while upper / 4.0 > max(lower, limit):
            if ok(upper / 4.0) is None:
                lower = upper / 4.0
                break
            upper /= 4.0
    else:
        lower = upper
        upper *= 4.0
        while ok(upper) is None:
            lower = upper
            upper *= 4.0
            if upper > max_gamma:
                return
    while upper - lower > 0.25 * tolerance * upper and tests < _MAX_TESTS:
        mid = 0.5 * (lower + upper)
        if mid <= lower or mid >= upper or mid < limit:
            break     # the bracket is at the resolution of floating point
        if ok(mid) is None:
            lower = mid
        else:
            upper = mid
    # The bisection trusts every "no"; a false one (rounding near a slow pole) would stop it
    # above the optimum. Levels below the bracket must fail too.
    consistent = all(ok(lower * (1.0 - f)) is None for f in PROBES
                     if lower * (1.0 - f) > max(floor, limit))
    for back_off in BACK_OFFS:
        gamma = upper * (1.0 + back_off * tolerance)
        pair = ok(gamma)
        if pair is None:
            continue
        central = _central(nz, gamma, pair)
        if central is None:
            continue
        out = _back(nz, *central)
        if out is None or not all(np.all(np.isfinite(M)) for M in out):
            continue
        Ak, Bk, Ck, Dk = out
        yield RiccatiSolution(Ak, Bk, Ck, Dk, gamma=gamma, lower=lower, upper=upper, tests=tests,
                              consistent=consistent)

"""Coordinates the LMIs are solved in: channel scalings, state balancing, LQG start.

The synthesis never asks users to scale their plant. The control and
measurement channels are scaled to unit norm, the performance channels are
normalized by their bounds, and the states are balanced: diagonally at first,
then in LQG-balanced coordinates (the control and filter Riccati solutions
approximate the two Lyapunov blocks of the LMI), and after a solve in
coordinates where the solution's own Lyapunov blocks are equal and diagonal.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as la

from .lmi import LMIData, LMISolution, balancing_transform
from .norms import h2_norm, peak_frequency
from .plant import GeneralizedPlant

__all__ = ["Scaling", "scaled_data", "initial_scaling", "unscale_controller", "LQGStart",
           "lqg_start", "lqg_scaling", "rebalanced"]


@dataclass
class Scaling:
    """x = T x_s, u = Su u_s, y_s = Sy y, z_inf,s = c1 z_inf, z_2,s = c2 z_2.

    The coordinates of one LMI solve (subscript ``s``); ``w`` is not scaled. A
    controller ``D_k`` of the plant is ``Su D_k,s Sy``.

    Attributes
    ----------
    T : numpy.ndarray
        State transformation, ``(n, n)``, invertible.
    Su : numpy.ndarray
        Control scaling, ``(n_u, n_u)``, invertible (in units of ``u``).
    Sy : numpy.ndarray
        Measurement scaling, ``(n_y, n_y)``, invertible (per unit of ``y``).
    c1, c2 : float
        Positive weights of the H-infinity and H2 channels (typically the
        reciprocal of their bound, so that a bound of 1 is asked in scaled units).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> from sea_impedance.synthesis.pipeline import admissible_feedthroughs
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> d0, N = admissible_feedthroughs(gp, gp.blocks())
    >>> sc = initial_scaling(gp, 1.0, 1.0)
    >>> sc.Su.round(4), sc.Sy.round(4), sc.c1
    (array([[0.7071]]), array([[0.7071]]), 1.0)
    """

    T: np.ndarray
    Su: np.ndarray
    Sy: np.ndarray
    c1: float
    c2: float


def scaled_data(gp: GeneralizedPlant, dk_offset: np.ndarray, dk_basis: np.ndarray,
                 sc: Scaling) -> LMIData:
    """The plant in the coordinates of a scaling, as the LMIs take it.

    ``A_s = T^-1 A T``, ``Bw_s = T^-1 Bw``, ``Bu_s = T^-1 Bu Su``,
    ``Cinf_s = c1 Cinf T``, ``Dinf_w,s = c1 Dinf_w``, ``Dinf_u,s = c1 Dinf_u Su`` (and
    likewise for ``z_2`` with ``c2``), ``Cy_s = Sy Cy T``, ``Dyw_s = Sy Dyw``; the
    admissible feedthroughs are mapped by ``vec(D_k,s) = (Sy^-T kron Su^-1) vec(D_k)``.
    ``D_yu`` is left out (see :func:`unscale_controller`).

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant.
    dk_offset, dk_basis : numpy.ndarray
        Its admissible controller feedthroughs ``vec(D_k) = d0 + N theta``,
        ``(n_u * n_y,)`` and ``(n_u * n_y, k)``.
    sc : Scaling
        The coordinates.

    Returns
    -------
    LMIData
        The scaled blocks (dimensionless).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> from sea_impedance.synthesis.pipeline import admissible_feedthroughs
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> d0, N = admissible_feedthroughs(gp, gp.blocks())
    >>> data = scaled_data(gp, d0, N, initial_scaling(gp, 1.0, 1.0))
    >>> data.Bu.round(4), data.Cy.round(4)
    (array([[0.7071]]), array([[0.7071]]))
    """
    b = gp.blocks()
    Ti = np.linalg.inv(sc.T)
    Su, Sy = sc.Su, sc.Sy
    # vec(Dk_s) with Dk = Su Dk_s Sy  ->  vec(Dk_s) = (Sy^-T kron Su^-1) vec(Dk)
    Kmap = np.kron(np.linalg.inv(Sy).T, np.linalg.inv(Su))
    return LMIData(
        A=Ti @ b.A @ sc.T, Bw=Ti @ b.Bw, Bu=Ti @ b.Bu @ Su,
        Cinf=sc.c1 * b.Cinf @ sc.T, Dinf_w=sc.c1 * b.Dinf_w, Dinf_u=sc.c1 * b.Dinf_u @ Su,
        Ch2=sc.c2 * b.Ch2 @ sc.T, Dh2_w=sc.c2 * b.Dh2_w, Dh2_u=sc.c2 * b.Dh2_u @ Su,
        Cy=Sy @ b.Cy @ sc.T, Dyw=Sy @ b.Dyw,
        dk_offset=Kmap @ dk_offset, dk_basis=Kmap @ dk_basis,
    )


def initial_scaling(gp: GeneralizedPlant, c1: float, c2: float) -> Scaling:
    """Channel scalings to unit norm and diagonally balanced states: the first coordinates.

    Each control is scaled by the reciprocal norm of its column of
    ``[Bu; Dinf_u; Dh2_u]``, each measurement by that of its row of ``[Cy, Dyw]``
    (a zero norm counts as 1); ``T`` is the diagonal similarity (powers of 2) that
    balances ``A`` (``scipy.linalg.matrix_balance``).

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant.
    c1, c2 : float
        Weights of the H-infinity and H2 channels, kept as given.

    Returns
    -------
    Scaling
        The coordinates (diagonal ``T``, ``Su``, ``Sy``).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> from sea_impedance.synthesis.pipeline import admissible_feedthroughs
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> d0, N = admissible_feedthroughs(gp, gp.blocks())
    >>> initial_scaling(gp, 2.0, 1.0).Su.round(4)   # the column [Bu; Dinf_u] = [1; 0; 1]
    array([[0.7071]])
    """
    b = gp.blocks()
    n = b.A.shape[0]

    def inv_norms(M: np.ndarray, axis: int) -> np.ndarray:
        norms = np.linalg.norm(M, axis=axis) if M.size else np.zeros(M.shape[1 - axis])
        norms = np.where(norms > 0, norms, 1.0)
        return 1.0 / norms

    Su = np.diag(inv_norms(np.vstack([b.Bu, b.Dinf_u, b.Dh2_u]), axis=0))
    Sy = np.diag(inv_norms(np.hstack([b.Cy, b.Dyw]), axis=1))
    if n:
        _, (scale, _perm) = la.matrix_balance(b.A, permute=False, separate=True)
        T = np.diag(scale)
    else:
        T = np.eye(0)
    return Scaling(T=T, Su=Su, Sy=Sy, c1=c1, c2=c2)


def unscale_controller(Ak, Bk, Ck, Dk, sc: Scaling, Dyu: np.ndarray) -> control.StateSpace:
    """The controller of the plant as given from one recovered in scaled coordinates.

    Undoes the channel scalings (``Bk Sy``, ``Su Ck``, ``Su Dk Sy``; the state
    transformation ``T`` does not enter the controller), restores ``D_yu`` by
    ``K = (I + K0 D_yu)^-1 K0``, and balances the controller's realization by a
    diagonal similarity (which does not change ``K(s)``).

    Parameters
    ----------
    Ak, Bk, Ck, Dk : numpy.ndarray
        The controller recovered from the LMI solution
        (:func:`~sea_impedance.synthesis.lmi.recover_controller`), scaled units.
    sc : Scaling
        The coordinates of that solution.
    Dyu : numpy.ndarray
        The plant's feedthrough from ``u`` to ``y``, ``(n_y, n_u)``.

    Returns
    -------
    control.StateSpace
        The controller from ``y`` to ``u`` in the plant's units (without signal
        names).

    Examples
    --------
    >>> import numpy as np
    >>> sc = Scaling(T=np.eye(1), Su=np.array([[2.0]]), Sy=np.array([[0.5]]), c1=1.0, c2=1.0)
    >>> K = unscale_controller(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
    ...                        np.array([[-3.0]]), sc, np.zeros((1, 1)))
    >>> K.D                                  # Su Dk Sy
    array([[-3.]])
    """
    Bk, Ck, Dk = Bk @ sc.Sy, sc.Su @ Ck, sc.Su @ Dk @ sc.Sy
    if np.any(Dyu):
        # Undo the removal of D_yu: K = (I + K0 D_yu)^-1 K0 in state space.
        nu = Dk.shape[0]
        F = np.linalg.inv(np.eye(Dyu.shape[0]) + Dyu @ Dk)   # (I + Dyu Dk0)^-1
        G = np.linalg.inv(np.eye(nu) + Dk @ Dyu)             # (I + Dk0 Dyu)^-1
        Ak = Ak - Bk @ Dyu @ G @ Ck
        Bk = Bk @ F
        Ck = G @ Ck
        Dk = G @ Dk
    if Ak.size:
        # Balance the realization for numerical hygiene (does not change K(s)).
        _, (scale, _perm) = la.matrix_balance(Ak, permute=False, separate=True)
        Ak = Ak * (1.0 / scale)[:, None] * scale[None, :]
        Bk = Bk / scale[:, None]
        Ck = Ck * scale[None, :]
    return control.ss(Ak, Bk, Ck, Dk)


@dataclass(frozen=True)
class LQGStart:
    """LQG-balanced coordinates and the norms an LQG controller reaches (scaled units).

    Attributes
    ----------
    T : numpy.ndarray
        State transformation to LQG-balanced coordinates, ``(n, n)``.
    hinf : float
        H-infinity norm of the ``z_inf`` channel with the LQG controller (``inf``
        when not computed, the channel is empty or the loop is unstable).
    h2 : float
        H2 norm of the ``z_2`` channel with the LQG controller (``inf`` likewise).

    Examples
    --------
    >>> import numpy as np
    >>> LQGStart(T=np.eye(2), hinf=1.5, h2=float("inf")).hinf
    1.5
    """

    T: np.ndarray
    hinf: float
    h2: float


def lqg_start(data: LMIData, *, estimate: bool = True) -> LQGStart | None:
    """State transform to LQG-balanced coordinates, and an estimate of the norms.

    The control and filter Riccati solutions of the H2 problem with every
    performance output approximate the two Lyapunov blocks Y and X of the
    LMI, so balancing them gives the LMI well-scaled variables from the start.
    The LQG controller they define is stabilizing; its closed-loop norms are
    upper bounds of the optima and serve to normalize the performance
    channels when no bound is given. Small regularization keeps singular
    problems (no penalty on u) solvable. Returns None when a Riccati equation
    cannot be solved. With ``estimate=False`` the norms are not computed (inf).

    Parameters
    ----------
    data : LMIData
        The plant in the current coordinates.
    estimate : bool, optional
        Compute the closed-loop norms of the LQG controller (default True).

    Returns
    -------
    LQGStart or None
        ``T`` with ``T^-1 P_f T^-T = T^T P_c T`` diagonal
        (:func:`~sea_impedance.synthesis.lmi.balancing_transform` of the filter and
        control Riccati solutions) and the norm estimates, in the scaled units of
        ``data``; None without states, when a Riccati equation fails or a solution
        is not positive definite.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> from sea_impedance.synthesis.pipeline import admissible_feedthroughs
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> d0, N = admissible_feedthroughs(gp, gp.blocks())
    >>> start = lqg_start(scaled_data(gp, d0, N, initial_scaling(gp, 1.0, 1.0)))
    >>> round(start.hinf, 4), start.h2           # no H2 channel
    (0.9215, inf)
    """
    n = data.A.shape[0]
    if n == 0:
        return None
    C = np.vstack([data.Cinf, data.Ch2])
    D = np.vstack([data.Dinf_u, data.Dh2_u])
    R = D.T @ D
    R = R + (1e-6 * np.trace(R) + 1e-12) * np.eye(R.shape[0])
    S = data.Dyw @ data.Dyw.T
    S = S + (1e-6 * np.trace(S) + 1e-12) * np.eye(S.shape[0])
    try:
        # a degenerate plant (a zero on the imaginary axis) gives NaN, refused below
        with np.errstate(invalid="ignore"):
            Q = C.T @ C
            W = data.Bw @ data.Bw.T
            Pc = la.solve_continuous_are(data.A, data.Bu, Q + 1e-12 * max(np.trace(Q), 1e-300)
                                         * np.eye(n), R, s=C.T @ D)
            Pf = la.solve_continuous_are(data.A.T, data.Cy.T,
                                         W + 1e-12 * max(np.trace(W), 1e-300) * np.eye(n), S,
                                         s=data.Bw @ data.Dyw.T)
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not (np.all(np.isfinite(Pc)) and np.all(np.isfinite(Pf))):
        return None
    Pc, Pf = 0.5 * (Pc + Pc.T), 0.5 * (Pf + Pf.T)
    if min(np.linalg.eigvalsh(Pc).min(), np.linalg.eigvalsh(Pf).min()) <= 0:
        return None
    F = np.linalg.solve(R, data.Bu.T @ Pc + D.T @ C)             # u = -F x_hat
    L = (Pf @ data.Cy.T + data.Bw @ data.Dyw.T) @ np.linalg.inv(S)  # observer gain
    Acl = np.block([[data.A, -data.Bu @ F], [L @ data.Cy, data.A - data.Bu @ F - L @ data.Cy]])
    Bcl = np.vstack([data.Bw, L @ data.Dyw])
    hinf_est = h2_est = np.inf
    if estimate and np.max(np.linalg.eigvals(Acl).real) < 0:
        if data.Cinf.size:
            C1cl = np.hstack([data.Cinf, -data.Dinf_u @ F])
            hinf_est = peak_frequency(control.ss(Acl, Bcl, C1cl, data.Dinf_w))[0]
        if data.Ch2.size:
            C2cl = np.hstack([data.Ch2, -data.Dh2_u @ F])
            h2_est = h2_norm(control.ss(Acl, Bcl, C2cl, data.Dh2_w))
    return LQGStart(T=balancing_transform(Pf, Pc), hinf=float(hinf_est), h2=float(h2_est))


def lqg_scaling(gp: GeneralizedPlant, dk_offset: np.ndarray, dk_basis: np.ndarray,
                base: Scaling, *, estimate: bool = True
                ) -> tuple[Scaling | None, LQGStart | None]:
    """LQG-balanced coordinates with channel scalings that do not depend on the realization.

    The control and measurement scalings are taken from the column and row
    norms of Bu, Cy in LQG-balanced coordinates (which are unique up to an
    orthogonal change), then the balancing is redone with them, so that two
    realizations of the same plant lead to the same scaled problem. With
    ``estimate=False`` the LQG norms are not computed (inf): a design with
    every bound fixed needs only the coordinates.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant.
    dk_offset, dk_basis : numpy.ndarray
        Its admissible controller feedthroughs ``vec(D_k) = d0 + N theta``.
    base : Scaling
        Starting coordinates: its ``T``, ``c1`` and ``c2`` are used, its ``Su``
        and ``Sy`` are replaced.
    estimate : bool, optional
        Compute the LQG controller's norms (default True).

    Returns
    -------
    scaling : Scaling or None
        The LQG-balanced coordinates with their channel scalings (those of the
        first pass when the second fails); None when the first pass finds no LQG
        solution.
    start : LQGStart or None
        The LQG solution and its norm estimates (scaled units); None when it
        cannot be computed.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> from sea_impedance.synthesis.pipeline import admissible_feedthroughs
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> d0, N = admissible_feedthroughs(gp, gp.blocks())
    >>> sc, start = lqg_scaling(gp, d0, N, initial_scaling(gp, 1.0, 1.0))
    >>> sc.Su.round(4), round(start.hinf, 4)
    (array([[0.7071]]), 0.9215)
    """
    b = gp.blocks()
    unit = Scaling(T=base.T, Su=np.eye(b.Bu.shape[1]), Sy=np.eye(b.Cy.shape[0]), c1=base.c1,
                    c2=base.c2)
    # The first pass only balances; its norm estimates are needed only if the second fails.
    first = lqg_start(scaled_data(gp, dk_offset, dk_basis, unit), estimate=False)
    if first is None:
        return None, None
    sc1 = Scaling(T=unit.T @ first.T, Su=unit.Su, Sy=unit.Sy, c1=unit.c1, c2=unit.c2)
    d1 = scaled_data(gp, dk_offset, dk_basis, sc1)

    def inv_norms(M: np.ndarray, axis: int) -> np.ndarray:
        norms = np.linalg.norm(M, axis=axis) if M.size else np.zeros(M.shape[1 - axis])
        return 1.0 / np.where(norms > 0, norms, 1.0)

    Su = np.diag(inv_norms(np.vstack([d1.Bu, d1.Dinf_u, d1.Dh2_u]), axis=0))
    Sy = np.diag(inv_norms(np.hstack([d1.Cy, d1.Dyw]), axis=1))
    sc2 = Scaling(T=sc1.T, Su=Su, Sy=Sy, c1=unit.c1, c2=unit.c2)
    second = lqg_start(scaled_data(gp, dk_offset, dk_basis, sc2), estimate=estimate)
    if second is None:
        return sc1, lqg_start(scaled_data(gp, dk_offset, dk_basis, unit), estimate=estimate)
    return Scaling(T=sc2.T @ second.T, Su=Su, Sy=Sy, c1=unit.c1, c2=unit.c2), second


def rebalanced(sc: Scaling, sol: LMISolution, c1: float, c2: float) -> Scaling:
    """Coordinates where a solution's Lyapunov blocks are equal and diagonal.

    Parameters
    ----------
    sc : Scaling
        The coordinates ``sol`` was solved in.
    sol : LMISolution
        A successful solve (``X``, ``Y`` positive definite).
    c1, c2 : float
        New weights of the H-infinity and H2 channels.

    Returns
    -------
    Scaling
        ``T = sc.T @ balancing_transform(sol.X, sol.Y)``, the same ``Su`` and
        ``Sy``, and ``c1``, ``c2``.

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance.synthesis.lmi import LMISolution
    >>> sol = LMISolution(X=np.diag([4.0, 1.0]), Y=np.diag([1.0, 9.0]), Ahat=np.zeros((2, 2)),
    ...                   Bhat=np.zeros((2, 1)), Chat=np.zeros((1, 2)), Dhat=np.zeros((1, 1)),
    ...                   gamma=1.0, nu=None, status="optimal", iterations=10,
    ...                   solve_time=0.0, setup_time=0.0)
    >>> sc = Scaling(T=np.eye(2), Su=np.eye(1), Sy=np.eye(1), c1=1.0, c2=1.0)
    >>> T = rebalanced(sc, sol, 0.5, 1.0).T
    >>> np.round(T.T @ sol.Y @ T, 6)         # sqrt(eig(X Y)) on the diagonal
    array([[2., 0.],
           [0., 3.]])
    """
    return Scaling(T=sc.T @ balancing_transform(sol.X, sol.Y), Su=sc.Su, Sy=sc.Sy, c1=c1, c2=c2)

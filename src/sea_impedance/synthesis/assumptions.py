"""Checks of the assumptions behind output-feedback synthesis, with actionable messages."""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from ..errors import AssumptionError
from .plant import PlantBlocks

__all__ = ["check_stabilizable_detectable", "hinf_floor", "h2_feedthrough_parametrization"]


def _uncontrollable_unstable_modes(A: np.ndarray, B: np.ndarray, tol: float) -> list[complex]:
    """Distinct eigenvalues with Re >= 0 that fail the PBH rank test for (A, B).

    The test is made in coordinates balanced by a diagonal similarity and
    relative to the size of ``[lambda I - A, B]``, so that badly scaled but
    valid plants pass.
    """
    n = A.shape[0]
    _, (scale, _perm) = la.matrix_balance(A, permute=False, separate=True)
    Ab = A * (1.0 / scale)[:, None] * scale[None, :]
    Bb = B / scale[:, None]
    b_norm = float(np.linalg.norm(Bb, 2)) if Bb.size else 0.0
    if b_norm > 0:
        Bb = Bb * (max(1.0, float(np.linalg.norm(Ab, 2))) / b_norm)
    a_scale = max(1.0, float(np.linalg.norm(Ab, 2)))
    bad: list[complex] = []
    for lam in np.linalg.eigvals(Ab):
        if lam.real < -1e-9 * a_scale:
            continue
        M = np.hstack([lam * np.eye(n) - Ab, Bb])
        sv = la.svdvals(M)
        if sv[-1] <= tol * max(sv[0], 1e-300):
            if not any(abs(lam - b) <= 1e-8 * a_scale for b in bad):
                bad.append(complex(lam))
    return bad


def check_stabilizable_detectable(blk: PlantBlocks, *, tol: float = 1e-12) -> None:
    """Raise AssumptionError if (A, Bu) is not stabilizable or (Cy, A) not detectable.

    The Popov-Belevitch-Hautus rank test of ``[lambda I - A, Bu]`` (and of its
    dual for ``Cy``) at every eigenvalue with ``Re(lambda) >= 0``, made in
    coordinates balanced by a diagonal similarity, relative to the largest
    singular value, so that badly scaled but valid plants pass.

    Parameters
    ----------
    blk : PlantBlocks
        Blocks of the generalized plant (:meth:`GeneralizedPlant.blocks`).
    tol : float, optional
        Relative rank tolerance of the test (default 1e-12): a mode fails when the
        smallest singular value is at most ``tol`` times the largest.

    Raises
    ------
    AssumptionError
        If an eigenvalue with ``Re >= 0`` cannot be moved by ``u`` (not
        stabilizable) or is not seen by ``y`` (not detectable); the message names
        the modes.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[1.0]], [[1.0, 0.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    >>> blk = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1).blocks()
    >>> check_stabilizable_detectable(blk)          # the pole at s = 1 is not driven by u
    Traceback (most recent call last):
        ...
    sea_impedance.errors.AssumptionError: the plant is not stabilizable from the control input: ...
    """
    if blk.A.shape[0] == 0:
        return
    bad = _uncontrollable_unstable_modes(blk.A, blk.Bu, tol)
    if bad:
        raise AssumptionError(
            f"the plant is not stabilizable from the control input: mode(s) "
            f"{', '.join(f'{b:.4g}' for b in bad)} cannot be moved by u. A weight on an exogenous "
            "input (W_d, W_n, W_phi) with a pole at s = 0 or in the right half plane is driven "
            "by w alone; make every weight stable (e.g. s + 1e-3 instead of s)."
        )
    bad = _uncontrollable_unstable_modes(blk.A.T, blk.Cy.T, tol)
    if bad:
        raise AssumptionError(
            f"the plant is not detectable from the measurements: mode(s) "
            f"{', '.join(f'{b:.4g}' for b in bad)} are not asymptotically stable and invisible in "
            "y. A weight on a performance output (W_e, W_u) with a pole at s = 0 is not seen by "
            "the measurements; make every weight stable (e.g. s + 1e-3 instead of s), or measure "
            "a signal that sees the mode."
        )


def _orth_complement(M: np.ndarray, side: str) -> np.ndarray:
    """Orthonormal basis of range(M)^perp (side='left') or null(M) (side='right')."""
    if side == "left":
        return la.null_space(M.T) if M.size else np.eye(M.shape[0])
    return la.null_space(M) if M.size else np.eye(M.shape[1])


def hinf_floor(Dinf_w: np.ndarray, Dinf_u: np.ndarray, Dyw: np.ndarray, *,
               strictly_proper: bool = False) -> float:
    """Lowest H-infinity norm any controller can reach because of the feedthrough.

    The closed loop at infinite frequency is ``Dinf_w + Dinf_u D_k D_yw``. By
    Parrott's theorem the smallest norm over ``D_k`` is
    ``max(||U^T Dinf_w||, ||Dinf_w V||)`` with U spanning range(Dinf_u)^perp and V
    spanning null(D_yw). For a strictly proper controller it is ``||Dinf_w||``.

    Parameters
    ----------
    Dinf_w : numpy.ndarray
        Feedthrough from ``w`` to ``z_inf``, shape ``(n_zinf, n_w)``.
    Dinf_u : numpy.ndarray
        Feedthrough from ``u`` to ``z_inf``, shape ``(n_zinf, n_u)``.
    Dyw : numpy.ndarray
        Feedthrough from ``w`` to ``y``, shape ``(n_y, n_w)``.
    strictly_proper : bool, optional
        Bound for strictly proper controllers (``D_k = 0``) instead of every
        controller (default False).

    Returns
    -------
    float
        The floor, in the units of ``z_inf`` per unit of ``w``; 0 when there is no
        ``z_inf`` channel.

    References
    ----------
    S. Parrott (1978), "On a quotient norm and the Sz.-Nagy-Foias lifting
    theorem", J. Functional Analysis 30:311-328; K. Zhou, J. C. Doyle, K. Glover
    (1996), *Robust and Optimal Control*, Prentice Hall (matrix dilation, and the
    H-infinity problem with ``D11 != 0``).

    Examples
    --------
    >>> import numpy as np
    >>> Dinf_w, Dinf_u, Dyw = np.array([[1.0, 0.5]]), np.array([[1.0]]), np.array([[1.0, 0.0]])
    >>> hinf_floor(Dinf_w, Dinf_u, Dyw)     # u cancels the first w, not the unmeasured second
    0.5
    >>> round(hinf_floor(Dinf_w, Dinf_u, Dyw, strictly_proper=True), 4)   # ||Dinf_w||
    1.118
    """
    if Dinf_w.size == 0:
        return 0.0
    if strictly_proper:
        return float(np.linalg.norm(Dinf_w, 2))
    U = _orth_complement(Dinf_u, "left")
    V = _orth_complement(Dyw, "right")
    left = float(np.linalg.norm(U.T @ Dinf_w, 2)) if U.size else 0.0
    right = float(np.linalg.norm(Dinf_w @ V, 2)) if V.size else 0.0
    return max(left, right)


def h2_feedthrough_parametrization(Dh2_w: np.ndarray, Dh2_u: np.ndarray, Dyw: np.ndarray,
                                   n_u: int, n_y: int) -> tuple[np.ndarray, np.ndarray]:
    """All D_k with Dh2_w + Dh2_u D_k D_yw = 0, as ``vec(D_k) = d0 + N theta``.

    A controller feedthrough ``D_k`` keeps the H2 norm of the ``z_2`` channel
    finite only if it cancels that channel's feedthrough from ``w``. ``vec`` is
    column-major (Fortran order).

    Parameters
    ----------
    Dh2_w : numpy.ndarray
        Feedthrough from ``w`` to ``z_2``, shape ``(n_z2, n_w)``.
    Dh2_u : numpy.ndarray
        Feedthrough from ``u`` to ``z_2``, shape ``(n_z2, n_u)``.
    Dyw : numpy.ndarray
        Feedthrough from ``w`` to ``y``, shape ``(n_y, n_w)``.
    n_u, n_y : int
        Numbers of controls and measurements (the shape of ``D_k``).

    Returns
    -------
    d0 : numpy.ndarray
        A particular solution, shape ``(n_u * n_y,)`` (least squares, zero when
        ``Dh2_w`` is empty).
    N : numpy.ndarray
        Orthonormal basis of the solutions of the homogeneous equation, shape
        ``(n_u * n_y, k)``; the identity when every ``D_k`` is admissible, ``k = 0``
        when ``D_k = d0`` is the only one.

    Raises
    ------
    AssumptionError
        If no ``D_k`` cancels ``Dh2_w`` (residual above 1e-9 relative): the H2 norm
        is infinite for every controller.

    Examples
    --------
    >>> import numpy as np
    >>> d0, N = h2_feedthrough_parametrization(np.array([[1.0, 0.0]]), np.array([[1.0]]),
    ...                                        np.array([[1.0, 0.0]]), 1, 1)
    >>> d0, N.shape                          # only D_k = -1 cancels it
    (array([-1.]), (1, 0))
    >>> h2_feedthrough_parametrization(np.array([[1.0, 1.0]]), np.array([[1.0]]),
    ...                                np.array([[1.0, 0.0]]), 1, 1)
    Traceback (most recent call last):
        ...
    sea_impedance.errors.AssumptionError: the H2 channel's feedthrough Dh2_w cannot be cancelled ...
    """
    if Dh2_w.size == 0:
        return np.zeros(n_u * n_y), np.eye(n_u * n_y)
    # vec(Dh2_u Dk Dyw) = (Dyw^T kron Dh2_u) vec(Dk), column-major vec.
    K = np.kron(Dyw.T, Dh2_u)
    rhs = -Dh2_w.reshape(-1, order="F")
    if not np.any(K):
        if np.allclose(Dh2_w, 0.0):
            return np.zeros(n_u * n_y), np.eye(n_u * n_y)
        raise AssumptionError(
            f"the H2 channel has direct feedthrough from w (D_z2w = {np.array2string(Dh2_w, precision=4)}) "
            "that no controller can cancel, so its H2 norm is infinite. Make the H2-weighted outputs "
            "strictly proper in w, e.g. give the weight a low-pass roll-off."
        )
    sol, *_ = la.lstsq(K, rhs)
    residual = float(np.linalg.norm(K @ sol - rhs))
    if residual > 1e-9 * max(1.0, float(np.linalg.norm(rhs))):
        raise AssumptionError(
            f"the H2 channel's feedthrough Dh2_w cannot be cancelled by any controller feedthrough "
            f"(residual {residual:.3g}); its H2 norm is infinite. Make the H2 outputs strictly "
            "proper in w."
        )
    return sol, la.null_space(K)

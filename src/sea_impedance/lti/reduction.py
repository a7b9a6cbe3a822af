"""Controller order reduction: a minimal realization, then balanced truncation.

A controller built from blocks (feedforward, reference, feedback) repeats
dynamics the blocks share; :func:`reduce_controller` first removes what is
uncontrollable or unobservable (a minimal realization), then, if an order is
asked, truncates the stable part by square-root balanced truncation (Moore
1981; Laub, Heath, Paige and Ward 1987) and keeps the marginally stable part
(the PI integrator) exactly. The H-infinity error of the stable part is at
most twice the sum of the discarded Hankel singular values (Glover 1984),
which is reported. A reduced controller is a different controller: the caller
verifies it again (``design_for_spec`` does, on every model).

References
----------
B. C. Moore, "Principal component analysis in linear systems", IEEE TAC
26(1), 1981. A. J. Laub, M. T. Heath, C. C. Paige and R. C. Ward, IEEE TAC
32(2), 1987. K. Glover, Int. J. Control 39(6), 1984.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as la

from ..errors import InvalidParameterError

__all__ = ["ReducedController", "reduce_controller"]


@dataclass(frozen=True)
class ReducedController:
    """A reduced controller and what the reduction cost.

    Returned by :func:`reduce_controller`.

    Attributes
    ----------
    controller : control.StateSpace
        The reduced controller (same inputs, outputs, labels and name; its
        units those of the original).
    original_order, minimal_order : int
        States before, and after removing uncontrollable or unobservable ones.
    hankel_values : numpy.ndarray
        Hankel singular values of the stable part of the controller, largest
        first (in the unit of its gain; exact zeros for stable states that are
        uncontrollable or unobservable).
    error_bound : float
        ``2 sum`` of the discarded Hankel singular values: a bound on the
        H-infinity norm of the change, in the unit of the controller's gain
        (0 up to round-off when nothing stable was truncated).

    References
    ----------
    K. Glover, "All optimal Hankel-norm approximations of linear
    multivariable systems and their L-infinity error bounds", Int. J.
    Control 39(6), 1115-1193, 1984.

    Examples
    --------
    ``100 / ((s + 1)(s + 100))`` truncated to its slow pole:

    >>> import control
    >>> G = control.ss(control.tf([100.0], [1.0, 101.0, 100.0]))
    >>> r = reduce_controller(G, 1)
    >>> r.controller.nstates, r.hankel_values.round(4), round(r.error_bound, 4)
    (1, array([0.5049, 0.0049]), 0.0097)
    """

    controller: control.StateSpace
    original_order: int
    minimal_order: int
    hankel_values: np.ndarray
    error_bound: float


def _split(A: np.ndarray, B: np.ndarray, C: np.ndarray, tol: float
           ) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """(A, B, C) as a stable part and the rest (eigenvalues with Re >= -tol), decoupled."""
    n = A.shape[0]
    T, Z, k = la.schur(A, output="real", sort=lambda re, im: re < -tol)
    if k in (0, n):
        Bz, Cz = Z.T @ B, C @ Z
        return ((T, Bz, Cz), (np.zeros((0, 0)), np.zeros((0, B.shape[1])),
                              np.zeros((C.shape[0], 0)))) if k == n else \
            ((np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0))),
             (T, Bz, Cz))
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    # [I X; 0 I] block-diagonalizes T when T11 X - X T22 = -T12
    X = la.solve_sylvester(T11, -T22, -T12)
    Bz, Cz = Z.T @ B, C @ Z
    B1 = Bz[:k] - X @ Bz[k:]
    C2 = Cz[:, :k] @ X + Cz[:, k:]
    return (T11, B1, Cz[:, :k]), (T22, Bz[k:], C2)


def reduce_controller(K: control.StateSpace, order: int | None = None, *,
                      tol: float = 1e-9) -> ReducedController:
    """A minimal realization of ``K``, truncated to ``order`` states when given.

    Parameters
    ----------
    K : control.StateSpace
        A continuous-time controller.
    order : int, optional
        Largest number of states wanted; default the minimal realization.
        It cannot be below the number of marginally stable states (kept).
    tol : float
        Relative tolerance of the minimal realization (default ``1e-9``): of
        the rank of the Krylov bases of the marginally stable part, and of the
        Hankel singular values to the largest for the stable part.

    Returns
    -------
    ReducedController
        The reduced controller, its orders before and after the minimal
        realization, the Hankel singular values and the error bound.

    Raises
    ------
    InvalidParameterError
        For an order that is not a positive integer, or below the number of
        marginally stable states.

    Examples
    --------
    Two copies of the same PI-lag controller in parallel are one, twice:

    >>> import control
    >>> K = control.ss(control.tf([1.0, 2.0], [1.0, 3.0, 0.0]))
    >>> r = reduce_controller(control.parallel(K, K))
    >>> r.original_order, r.minimal_order, r.controller.nstates
    (4, 2, 2)

    Truncated to one state, the controller keeps its integrator and loses its
    pole at -3:

    >>> r = reduce_controller(K, 1)
    >>> r.controller.nstates, round(r.error_bound, 4)
    (1, 0.1111)
    """
    if order is not None and (isinstance(order, bool) or not isinstance(order, int)
                              or order < 1):
        raise InvalidParameterError(f"order must be a positive integer, got {order!r}.")
    A, B, C, D = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    n0 = A.shape[0]
    scale = max(1.0, float(np.max(np.abs(np.linalg.eigvals(A))))) if n0 else 1.0
    (A1, B1, C1), (A2, B2, C2) = _split(A, B, C, 1e-9 * scale)
    A2, B2, C2 = _kalman_minimal(A2, B2, C2, tol)
    # the stable part: Gramians, Hankel singular values, square-root truncation
    hsv = np.zeros(0)
    if A1.shape[0]:
        P = la.solve_continuous_lyapunov(A1, -B1 @ B1.T)
        Q = la.solve_continuous_lyapunov(A1.T, -C1.T @ C1)
        Lp = _psd_factor(P)
        Lq = _psd_factor(Q)
        U, hsv, Vt = la.svd(Lq.T @ Lp)
        keep = int(np.sum(hsv > tol * max(hsv[0], 1e-300)))
        minimal = keep + A2.shape[0]
        wanted = keep if order is None else max(0, min(keep, order - A2.shape[0]))
    else:
        minimal = wanted = A2.shape[0]
        keep = 0
    if order is not None and order < A2.shape[0]:
        raise InvalidParameterError(
            f"order={order} is below the {A2.shape[0]} marginally stable state(s) of the "
            f"controller (integrators), which are kept; ask for at least {A2.shape[0]}.")
    if A1.shape[0] and wanted > 0:
        s = hsv[:wanted]
        W = Lq @ U[:, :wanted] / np.sqrt(s)
        V = Lp @ Vt[:wanted].T / np.sqrt(s)
        Ar, Br, Cr = W.T @ A1 @ V, W.T @ B1, C1 @ V
    else:
        Ar, Br, Cr = np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0))
    bound = 2.0 * float(np.sum(hsv[wanted:])) if hsv.size else 0.0
    An = la.block_diag(Ar, A2) if A2.size else Ar
    Bn = np.vstack([Br, B2])
    Cn = np.hstack([Cr, C2])
    out = control.ss(An, Bn, Cn, D, inputs=K.input_labels, outputs=K.output_labels,
                     name=K.name)
    return ReducedController(controller=out, original_order=n0,
                             minimal_order=int(minimal), hankel_values=hsv,
                             error_bound=bound if math.isfinite(bound) else math.inf)


def _range(M: np.ndarray, tol: float) -> np.ndarray:
    """An orthonormal basis of the column space of M."""
    if M.size == 0:
        return np.zeros((M.shape[0], 0))
    U, sv, _ = la.svd(M, full_matrices=False)
    return U[:, :int(np.sum(sv > tol * max(sv[0], 1e-300)))]


def _kalman_minimal(A: np.ndarray, B: np.ndarray, C: np.ndarray, tol: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The controllable and observable part of a (small) realization, by Krylov bases."""
    n = A.shape[0]
    if n == 0:
        return A, B, C
    blocks = [B]
    for _ in range(n - 1):
        blocks.append(A @ blocks[-1])
    V = _range(np.hstack(blocks), tol)                    # controllable subspace
    A, B, C = V.T @ A @ V, V.T @ B, C @ V
    n = A.shape[0]
    if n == 0:
        return A, B, C
    rows = [C]
    for _ in range(n - 1):
        rows.append(rows[-1] @ A)
    W = _range(np.vstack(rows).T, tol)                    # observable subspace
    return W.T @ A @ W, W.T @ B, C @ W


def _psd_factor(M: np.ndarray) -> np.ndarray:
    """L with L L^T = M for a symmetric positive semidefinite M (eigenvalue factor)."""
    w, V = la.eigh((M + M.T) / 2)
    return V * np.sqrt(np.clip(w, 0.0, None))

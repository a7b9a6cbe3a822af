"""Plants the LMIs can be solved on when the given one is singular.

Two transformations, both verified afterwards on the user's plant:

- ``minimal_plant`` removes the modes that no input ``[w; u]`` excites or no
  output ``[z; y]`` sees. They do not change any closed-loop transfer function,
  yet they make the LMI's optimal Lyapunov blocks unbounded (an unexcited mode
  is known exactly to the controller, so the filter block grows without
  limit). Such modes are stable whenever the plant is stabilizable and
  detectable, so removing them keeps the closed loop internally stable.
- ``regularized_plant`` adds fictitious inputs and outputs of relative size
  ``eps``: measurement noise in the directions that ``D_yw`` leaves noise-free,
  a penalty on the control directions the performance outputs do not weigh,
  and (``states=True``) process noise on every state and a penalty on every
  state. The user's plant is a sub-block of the regularized one, so any bound
  certified on the regularized plant also bounds the user's closed loop, and
  the norms converge to the user's optimum as ``eps`` goes to zero.

References
----------
A. Varga, "Minimal realization procedures based on balancing and related
techniques", 1991 (orthogonal staircase reduction); K. Zhou, J. Doyle,
K. Glover, *Robust and Optimal Control*, 1996, Section 17.5 (regularizing
singular H-infinity problems).
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg as la

from .plant import GeneralizedPlant, PlantBlocks

__all__ = ["minimal_plant", "regularized_plant", "singular_structure"]


def _rank(M: np.ndarray, tol: float = 1e-9) -> int:
    if M.size == 0:
        return 0
    s = la.svdvals(M)
    return int(np.sum(s > tol * max(s[0], 1e-300)))


def _controllable_basis(A: np.ndarray, B: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of the controllable subspace of (A, B) by the staircase algorithm."""
    n = A.shape[0]
    Z = np.eye(n)
    A_t = A.copy()
    block = B.copy()
    k = 0
    scale = max(float(np.linalg.norm(A, 2)), float(np.linalg.norm(B, 2)), 1e-300)
    while k < n and block.size:
        U, s, _ = la.svd(block)
        r = int(np.sum(s > tol * scale))
        if r == 0:
            break
        # Rotate the remaining coordinates so that the new block spans the first r of them.
        Q = np.eye(n)
        Q[k:, k:] = U
        A_t = Q.T @ A_t @ Q
        Z = Z @ Q
        k += r
        block = A_t[k:, k - r:k]
    return Z[:, :k]


def minimal_plant(gp: GeneralizedPlant, *, tol: float = 1e-10) -> GeneralizedPlant:
    """The plant without the modes ``[w; u]`` cannot excite or ``[z; y]`` cannot see.

    The reduction is made in coordinates balanced by a diagonal similarity
    (so that badly scaled plants are not truncated) with orthogonal staircase
    steps. The partitions and signal names are kept.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant.
    tol : float, optional
        Relative rank tolerance of the staircase steps (default 1e-10, relative to
        the larger of ``||A||`` and ``||B||``).

    Returns
    -------
    GeneralizedPlant
        ``gp`` itself when it is already minimal (or has no states); otherwise the
        minimal part, whose states are the original states that span it best
        (so that removing an added, uncoupled mode gives back the plant as it was).

    References
    ----------
    A. Varga (1991), "Minimal realization procedures based on balancing and related
    techniques" (orthogonal staircase reduction).

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> A = np.diag([-1.0, -2.0])                     # the second mode is neither driven nor seen
    >>> B = np.array([[1.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    >>> C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    >>> D = np.array([[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    >>> gp = GeneralizedPlant.from_statespace(control.ss(A, B, C, D), n_meas=1, n_ctrl=1)
    >>> minimal_plant(gp).sys.A
    array([[-1.]])
    """
    sys = gp.sys
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return gp
    _, (scale, _perm) = la.matrix_balance(A, permute=False, separate=True)
    Ab = A * (1.0 / scale)[:, None] * scale[None, :]
    Bb, Cb = B / scale[:, None], C * scale[None, :]
    Vc = _controllable_basis(Ab, Bb, tol)
    if Vc.shape[1] == 0:
        Ar, Br, Cr = np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0))
    else:
        Vo = _controllable_basis((Vc.T @ Ab @ Vc).T, (Cb @ Vc).T, tol)
        V = Vc @ Vo                                   # orthonormal basis of the minimal part
        if V.shape[1] == n:
            return gp
        # Keep the user's coordinates where the minimal part allows: the reduced states are
        # the original states that span it best (pivoted QR), not an arbitrary rotation,
        # so that removing an added, uncoupled mode gives back the plant as it was.
        _q, _r, piv = la.qr(V.T, pivoting=True)
        idx = np.sort(piv[:V.shape[1]])
        M = V[idx, :] * scale[idx][:, None]           # x[idx] = M x_r
        Mi = np.linalg.inv(M)
        Ar, Br, Cr = M @ (V.T @ Ab @ V) @ Mi, M @ (V.T @ Bb), (Cb @ V) @ Mi
    reduced = control.ss(Ar, Br, Cr, D, inputs=gp.input_names, outputs=gp.output_names)
    return GeneralizedPlant(reduced, gp.n_w, gp.n_u, gp.n_zinf, gp.n_z2, gp.n_y, gp.metadata)


def singular_structure(gp: GeneralizedPlant) -> tuple[str, ...]:
    """Why the plant is singular for the LMI solution: the rank conditions that fail.

    Returns a tuple of short descriptions (empty for a regular plant):
    ``D_yw`` without full row rank (a noise-free measurement combination), or
    the performance outputs' control feedthrough without full column rank
    (a control direction that costs nothing at high frequency).

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant. ``D_zu`` is ``Dinf_u`` when there is an H-infinity channel,
        else ``Dh2_u``.

    Returns
    -------
    tuple of str
        One sentence per failing condition (ranks relative to 1e-9 of the largest
        singular value); empty for a regular plant.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0], [0, 1.0], [0, 0]])       # y = x: no measurement noise
    >>> singular_structure(GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1))
    ('D_yw has no full row rank (a combination of the measurements is noise-free)',)
    """
    b = gp.blocks()
    reasons = []
    if _rank(b.Dyw) < b.Dyw.shape[0]:
        reasons.append("D_yw has no full row rank (a combination of the measurements is "
                       "noise-free)")
    # The fictitious control penalty goes to the H-infinity channel when there is one.
    Dzu = b.Dinf_u if gp.n_zinf else b.Dh2_u
    if _rank(Dzu) < Dzu.shape[1]:
        reasons.append("D_zu has no full column rank (a control direction is not weighted at "
                       "high frequency)")
    return tuple(reasons)


def _deficient(M: np.ndarray, side: str, tol: float = 1e-9) -> np.ndarray:
    """Orthonormal directions in which M has (relatively) no gain: left or right."""
    if M.size == 0:
        return np.eye(M.shape[0] if side == "left" else M.shape[1])
    U, s, Vt = la.svd(M)
    r = int(np.sum(s > tol * max(s[0], 1e-300))) if s.size else 0
    return U[:, r:] if side == "left" else Vt[r:].T


def regularized_plant(gp: GeneralizedPlant, eps: float, *, states: bool) -> GeneralizedPlant:
    """The plant with fictitious inputs and outputs of relative size ``eps``.

    Extra inputs are appended to ``w`` and extra outputs to the H-infinity
    channel (to the H2 channel when there is no H-infinity channel); the user's
    plant is the sub-block from the original ``w`` to the original ``z``. Sizes
    are relative to the plant's own blocks in coordinates balanced by a
    diagonal similarity.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant.
    eps : float
        Relative size of the fictitious channels (e.g. 1e-2 to 1e-6): measurement
        noise ``eps ||D_yw||`` (or ``eps ||C_y||`` when ``D_yw = 0``) in the
        directions ``D_yw`` leaves noise-free, and a control penalty
        ``eps ||D_zu||`` (or ``eps ||C_z|| ||B_u|| / ||A||`` when ``D_zu = 0``)
        in the control directions ``D_zu`` does not weigh.
    states : bool
        Also add process noise on every state and a penalty on every state, each of
        relative size ``eps``.

    Returns
    -------
    GeneralizedPlant
        The regularized plant, with the same states, ``u`` and ``y``; the extra
        inputs are named ``w_reg0, w_reg1, ...`` and the extra outputs
        ``z_reg0, z_reg1, ...``.

    References
    ----------
    K. Zhou, J. C. Doyle, K. Glover (1996), *Robust and Optimal Control*, Prentice
    Hall, Chapter 17 (relaxing the rank assumptions of the H-infinity problem).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0], [0, 1.0], [0, 0]])       # y = x: no measurement noise
    >>> reg = regularized_plant(GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1),
    ...                         1e-3, states=False)
    >>> reg.input_names, reg.blocks().Dyw
    (['u[0]', 'w_reg0', 'u[1]'], array([[0.   , 0.001]]))
    >>> singular_structure(reg)
    ()
    """
    b: PlantBlocks = gp.blocks()
    n = b.A.shape[0]
    n_u, n_y = b.Bu.shape[1], b.Cy.shape[0]
    _, (scale, _perm) = la.matrix_balance(b.A, permute=False, separate=True)
    T, Ti = np.diag(scale), np.diag(1.0 / scale)

    def norm(M: np.ndarray) -> float:
        return float(np.linalg.norm(M, 2)) if M.size else 0.0

    # Measurement noise where D_yw has none, sized by D_yw (or by C_y if D_yw is zero).
    N_y = _deficient(b.Dyw, "left")
    ref_y = norm(b.Dyw) or norm(b.Cy @ T)
    extra_w_y = eps * ref_y * N_y                                    # (n_y, k)
    # Control penalty where the performance outputs weigh no control.
    Dzu = b.Dinf_u if gp.n_zinf else b.Dh2_u
    N_u = _deficient(Dzu, "right")
    Cz = np.vstack([b.Cinf, b.Ch2])
    a_norm = max(norm(Ti @ b.A @ T), 1e-300)
    # static gain u -> z
    ref_u = norm(np.vstack([b.Dinf_u, b.Dh2_u])) or norm(Cz @ T) * norm(Ti @ b.Bu) / a_norm
    extra_z_u = eps * ref_u * N_u.T                                  # (j, n_u)
    # Process noise on every state and a penalty on every state (balanced coordinates).
    if states:
        extra_w_x = eps * norm(Ti @ b.Bw) * T                        # (n, n) in x = T x_b
        extra_z_x = eps * norm(Cz @ T) * Ti                          # (n, n)
    else:
        extra_w_x = np.zeros((n, 0))
        extra_z_x = np.zeros((0, n))
    k_y, k_x = extra_w_y.shape[1], extra_w_x.shape[1]
    k_zu, k_zx = extra_z_u.shape[0], extra_z_x.shape[0]
    n_extra_w, n_extra_z = k_y + k_x, k_zu + k_zx
    Bw = np.hstack([b.Bw, np.zeros((n, k_y)), extra_w_x])
    Dyw = np.hstack([b.Dyw, extra_w_y, np.zeros((n_y, k_x))])
    # The extra outputs see only the states and the control, never w.
    C_extra = np.vstack([np.zeros((k_zu, n)), extra_z_x])
    D_extra_u = np.vstack([extra_z_u, np.zeros((k_zx, n_u))])
    D_extra_w = np.zeros((n_extra_z, b.Bw.shape[1] + n_extra_w))
    to_hinf = gp.n_zinf > 0
    Cinf, Dinf_w, Dinf_u = b.Cinf, np.hstack([b.Dinf_w, np.zeros((b.Dinf_w.shape[0], n_extra_w))]), b.Dinf_u
    Ch2, Dh2_w, Dh2_u = b.Ch2, np.hstack([b.Dh2_w, np.zeros((b.Dh2_w.shape[0], n_extra_w))]), b.Dh2_u
    if to_hinf:
        Cinf, Dinf_w, Dinf_u = np.vstack([Cinf, C_extra]), np.vstack([Dinf_w, D_extra_w]), \
            np.vstack([Dinf_u, D_extra_u])
    else:
        Ch2, Dh2_w, Dh2_u = np.vstack([Ch2, C_extra]), np.vstack([Dh2_w, D_extra_w]), \
            np.vstack([Dh2_u, D_extra_u])
    B = np.hstack([Bw, b.Bu])
    C = np.vstack([Cinf, Ch2, b.Cy])
    D = np.block([[Dinf_w, Dinf_u], [Dh2_w, Dh2_u], [Dyw, b.Dyu]])
    w_names = gp.input_names[:gp.n_w] + [f"w_reg{i}" for i in range(n_extra_w)]
    z1_names = gp.output_names[:gp.n_zinf]
    z2_names = gp.output_names[gp.n_zinf:gp.n_zinf + gp.n_z2]
    extra_z_names = [f"z_reg{i}" for i in range(n_extra_z)]
    if to_hinf:
        z1_names = z1_names + extra_z_names
    else:
        z2_names = z2_names + extra_z_names
    sys = control.ss(b.A, B, C, D,
                     inputs=w_names + gp.control_names(),
                     outputs=z1_names + z2_names + gp.measurement_names())
    return GeneralizedPlant(sys, gp.n_w + n_extra_w, gp.n_u,
                            gp.n_zinf + (n_extra_z if to_hinf else 0),
                            gp.n_z2 + (0 if to_hinf else n_extra_z), gp.n_y, gp.metadata)

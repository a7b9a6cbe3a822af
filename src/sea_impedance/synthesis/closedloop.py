"""Closing a generalized plant with a controller (lower LFT)."""

from __future__ import annotations

import control
import numpy as np

from ..errors import AssumptionError, DimensionError
from .plant import GeneralizedPlant

__all__ = ["closed_loop"]


def closed_loop(plant: GeneralizedPlant, controller: control.StateSpace) -> control.StateSpace:
    """The closed loop from w to [z_inf; z_2] with ``u = K y``.

    The lower linear fractional transformation of the plant by the controller,
    ``D_yu`` included (``u = (I - D_k D_yu)^-1 (C_k x_k + D_k C_y x + D_k D_yw w)``).
    The closed-loop states are ``[x_plant; x_controller]``.

    Parameters
    ----------
    plant : GeneralizedPlant
        The plant ``[w; u] -> [z_inf; z_2; y]``.
    controller : control.StateSpace
        Continuous-time controller from the ``n_y`` measurements to the ``n_u``
        controls (a static gain has no states).

    Returns
    -------
    control.StateSpace
        From ``w`` to ``[z_inf; z_2]``, with the plant's signal names, of order
        ``plant.nstates + controller.nstates``.

    Raises
    ------
    DimensionError
        If the controller's sizes do not fit the plant's ``y`` and ``u``.
    AssumptionError
        If the loop is ill posed (``I - D_k D_yu`` singular: condition number above 1e12).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant, hinf_norm
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> cl = closed_loop(gp, control.ss([], [], [], [[-0.5]]))   # u = -0.5 y
    >>> cl.A, cl.ninputs, cl.noutputs
    (array([[-1.5]]), 2, 2)
    >>> round(hinf_norm(cl), 4)
    0.7676
    """
    if not isinstance(plant, GeneralizedPlant):
        raise DimensionError(f"plant must be a GeneralizedPlant, got {type(plant).__name__}.")
    if not isinstance(controller, control.StateSpace):
        raise DimensionError(
            f"the controller must be a control.StateSpace, got {type(controller).__name__}; "
            "convert a transfer function with control.ss(K).")
    if not controller.isctime():
        raise DimensionError(
            f"the controller is discrete-time (dt={controller.dt}); close the loop of the "
            "continuous plant with a continuous controller, or use sea_impedance.deploy for "
            "the sampled-data loop.")
    blk = plant.blocks()
    if controller.ninputs != plant.n_y or controller.noutputs != plant.n_u:
        raise DimensionError(
            f"the controller maps {controller.ninputs} inputs to {controller.noutputs} outputs; "
            f"the plant needs {plant.n_y} measurements to {plant.n_u} controls."
        )
    Ak, Bk, Ck, Dk = (np.asarray(m, dtype=float) for m in (controller.A, controller.B,
                                                            controller.C, controller.D))
    nk = Ak.shape[0]
    Ak = Ak.reshape(nk, nk)
    Bk = Bk.reshape(nk, plant.n_y)
    Ck = Ck.reshape(plant.n_u, nk)
    E_inv = np.eye(plant.n_u) - Dk @ blk.Dyu
    if np.linalg.cond(E_inv) > 1e12:
        raise AssumptionError("the feedback loop is ill posed: I - D_k D_yu is singular.")
    E = np.linalg.inv(E_inv)
    # u = E (Ck xk + Dk Cy x + Dk Dyw w)
    Ux = E @ Dk @ blk.Cy
    Uk = E @ Ck
    Uw = E @ Dk @ blk.Dyw
    # y = Cy x + Dyw w + Dyu u
    Yx = blk.Cy + blk.Dyu @ Ux
    Yk = blk.Dyu @ Uk
    Yw = blk.Dyw + blk.Dyu @ Uw
    Cz = np.vstack([blk.Cinf, blk.Ch2])
    Dzw = np.vstack([blk.Dinf_w, blk.Dh2_w])
    Dzu = np.vstack([blk.Dinf_u, blk.Dh2_u])
    A = np.block([[blk.A + blk.Bu @ Ux, blk.Bu @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    B = np.vstack([blk.Bw + blk.Bu @ Uw, Bk @ Yw])
    C = np.hstack([Cz + Dzu @ Ux, Dzu @ Uk])
    D = Dzw + Dzu @ Uw
    names = plant.output_names[: plant.n_zinf + plant.n_z2]
    return control.ss(A, B, C, D, inputs=plant.input_names[: plant.n_w], outputs=names)

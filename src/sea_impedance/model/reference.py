"""The desired torque: the target impedance applied to the shaped hand motion.

The paper's controller cannot differentiate the measured hand position twice,
so the desired torque it tracks is the implementable
``tau_d = -P_d W_phi phi_L`` with ``P_d = M_d s^2 + B_d s + K_d`` (eq. 5-7) and
the low-pass ``W_phi`` making ``P_d W_phi`` proper. This one realization is
used by the design model, the physical loop, the sampled-data loop and the
hardware stand-in.

References
----------
Yu and Zou (2017), Eq. (5)-(7), Eq. (10) (where ``-P_d W_phi`` enters the
error) and Section 3.2 (W_phi).
"""

from __future__ import annotations

from typing import Any

import control
import numpy as np

from ..errors import InvalidParameterError, WeightError
from .parameters import ImpedanceTarget
from .weights import Weights, as_weight

__all__ = ["desired_torque_filter", "shaped_reference"]


def _w_phi(W_phi: Any) -> control.StateSpace:
    if isinstance(W_phi, Weights):
        return as_weight("W_phi", W_phi.W_phi)
    return as_weight("W_phi", W_phi)


def shaped_reference(target: ImpedanceTarget,
                     W_phi: Weights | float | control.TransferFunction | control.StateSpace
                     ) -> control.StateSpace:
    """``phi_L -> [W_phi phi_L; P_d W_phi phi_L]``, realized on the states of ``W_phi``.

    ``P_d W_phi`` is realized through the derivatives of the output of
    ``W_phi`` (``C A`` and ``C A^2``), so the desired torque needs no states
    of its own.

    Parameters
    ----------
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    W_phi : Weights, float, control.TransferFunction or control.StateSpace
        The shaping of the hand motion, dimensionless (a :class:`Weights`
        supplies its ``W_phi``); validated by :func:`as_weight`.

    Returns
    -------
    control.StateSpace
        Input ``phi_L`` (rad); outputs ``phi_f = W_phi phi_L`` (rad) and
        ``Pd_phi_f = P_d W_phi phi_L`` (N·m); the states of ``W_phi``.

    Raises
    ------
    InvalidParameterError
        If ``target`` is not an :class:`ImpedanceTarget`.
    WeightError
        When ``P_d W_phi`` is improper (a damping target needs W_phi of
        relative degree 1, an inertia target of relative degree 2), or when
        ``W_phi`` is not a valid weight (not proper, stable, finite, SISO).

    See Also
    --------
    desired_torque_filter : Its second output, negated.

    References
    ----------
    Yu & Zou (2017), Eq. (6), Eq. (10) and Section 3.2.

    Examples
    --------
    A general target (the paper's last case) needs a W_phi of relative degree 2:

    >>> from sea_impedance import ImpedanceTarget, lowpass
    >>> from sea_impedance.model.reference import shaped_reference
    >>> target = ImpedanceTarget(K_d=0.04, B_d=0.003, M_d=6.9e-5)
    >>> sys = shaped_reference(target, lowpass(500.0, 2))
    >>> sys.nstates, sys.output_labels
    (2, ['phi_f', 'Pd_phi_f'])
    >>> shaped_reference(target, 1.0)
    Traceback (most recent call last):
    ...
    sea_impedance.errors.WeightError: P_d W_phi is improper: ...
    """
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    w_phi = _w_phi(W_phi)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (w_phi.A, w_phi.B, w_phi.C, w_phi.D))
    need = target.relative_degree_needed
    markov0 = float(D[0, 0])
    markov1 = float((C @ B)[0, 0]) if A.size else 0.0
    scale = max(1.0, abs(markov0),
                float(np.abs(C).max(initial=0.0)) * float(np.abs(B).max(initial=0.0)))
    bad = ((need >= 1 and abs(markov0) > 1e-12 * scale)
           or (need >= 2 and abs(markov1) > 1e-12 * scale))
    if bad:
        raise WeightError(
            f"P_d W_phi is improper: the target (M_d={target.M_d}, B_d={target.B_d}) needs W_phi "
            f"of relative degree {need}, but the given W_phi has a lower one. Use "
            f"W_phi = lowpass(cutoff, order={need}) with a cutoff well above the interaction band."
        )
    c_pd = target.K_d * C
    d_pd = target.K_d * D
    if target.B_d:
        c_pd = c_pd + target.B_d * (C @ A)
        d_pd = d_pd + target.B_d * (C @ B)
    if target.M_d:
        c_pd = c_pd + target.M_d * (C @ A @ A)
        d_pd = d_pd + target.M_d * (C @ A @ B)
    return control.ss(A, B, np.vstack([C, c_pd]), np.vstack([D, d_pd]),
                      inputs=["phi_L"], outputs=["phi_f", "Pd_phi_f"], name="shaped_reference")


def desired_torque_filter(target: ImpedanceTarget,
                          W_phi: Weights | float | control.TransferFunction | control.StateSpace
                          ) -> control.StateSpace:
    """The filter ``phi_L -> tau_d = -(P_d W_phi) phi_L`` (rad -> N·m), Eq. (5)-(7).

    Parameters
    ----------
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    W_phi : Weights, float, control.TransferFunction or control.StateSpace
        The shaping of the hand motion; pass the design's weights
        (``design.weights``). A pure stiffness target is usually designed with
        ``W_phi = 1`` (then ``tau_d = -K_d phi_L``).

    Returns
    -------
    control.StateSpace
        SISO, input ``phi_L`` (rad), output ``tau_d`` (N·m), on the states of
        ``W_phi``.

    Raises
    ------
    InvalidParameterError
        If ``target`` is not an :class:`ImpedanceTarget`.
    WeightError
        If ``P_d W_phi`` is improper or ``W_phi`` is not a valid weight (see
        :func:`shaped_reference`).

    References
    ----------
    Yu & Zou (2017), Eq. (5)-(7) and Eq. (10).

    Examples
    --------
    >>> import sea_impedance as si
    >>> F = si.desired_torque_filter(si.ImpedanceTarget(K_d=0.03), 1.0)
    >>> float(F.D[0, 0])
    -0.03
    """
    both = shaped_reference(target, W_phi)
    out = -both[1, :]
    return control.ss(out.A, out.B, out.C, out.D, inputs=["phi_L"], outputs=["tau_d"],
                      name="desired_torque")

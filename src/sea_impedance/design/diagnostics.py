"""Well-posedness diagnostics of the impedance-matching problem.

The lowest H-infinity norm any controller can reach is at least the norm of
the closed loop at infinite frequency. In the impedance-matching plant the
control reaches the error only through G1, which is strictly proper, so that
value is fixed by the weights and the target alone (paper eq. 10):

    z_e(inf) = -W_e(inf) (P_d W_phi + G2 W_phi)(inf) phi_L + W_e(inf) (G2 W_n)(inf) n

This module explains where such a floor comes from and builds the weight
adjustment that removes it.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .._validation import finite_float
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights, lowpass
from ..synthesis.assumptions import hinf_floor
from .impedance_plant import build_impedance_plant

__all__ = ["FloorReport", "feedthrough_floor", "roll_off_error_weight"]


@dataclass(frozen=True)
class FloorReport:
    """Why the H-infinity bound of the error channel cannot go below ``floor``.

    Attributes
    ----------
    floor : float
        Lowest ||T_{w, W_e e}||_inf any controller can reach (feedthrough bound).
    from_hand_motion : float
        ``|z_e / phi_L|`` at infinite frequency: W_e(inf) ``|(P_d W_phi)(inf) + (G2 W_phi)(inf)|``.
    from_noise : float
        ``|z_e / n|`` at infinite frequency: W_e(inf) ``|G2(inf) W_n(inf)|``.
    desired_torque_feedthrough : float
        (P_d W_phi)(inf) in Nm/rad: M_d times the squared W_phi cutoff for a
        second-order low-pass, the inertia term the actuator cannot render at
        high frequency.
    spring_feedthrough : float
        (G2 W_phi)(inf) in Nm/rad: -K_s with W_phi = 1 (at high frequency the
        motor cannot move and the hand meets the bare spring), 0 with a low-pass.
    error_weight_at_infinity : float
        ``|W_e(inf)|`` = 1/M for the paper's W_e.

    Examples
    --------
    The paper's general target: the inertia term filtered by ``W_phi`` sets the floor.

    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> report = feedthrough_floor(p, si.paper_case("general").target(p))
    >>> round(report.floor, 2), round(report.desired_torque_feedthrough, 2)
    (17.25, 17.25)
    """

    floor: float
    from_hand_motion: float
    from_noise: float
    desired_torque_feedthrough: float
    spring_feedthrough: float
    error_weight_at_infinity: float

    def explain(self) -> str:
        """A paragraph for the user: where the floor comes from and what removes it.

        Returns
        -------
        str
            The floor and its two terms (N·m/rad from the hand motion, and the
            noise channel's); when the desired torque's feedthrough dominates, the
            advice to roll ``W_e`` off (:func:`roll_off_error_weight`). A floor of
            zero (e.g. a ``W_e`` already rolled off) says so and advises nothing.
        """
        if self.floor == 0.0:
            return (
                "No H-infinity floor from feedthrough: at infinite frequency the weighted error "
                f"is W_e(inf) = {self.error_weight_at_infinity:.4g} times "
                f"{_signed_sum([self.desired_torque_feedthrough, self.spring_feedthrough])} "
                f"Nm/rad from the hand motion, and {self.from_noise:.4g} from the noise channel, "
                "so nothing at infinite frequency bounds what a controller reaches."
            )
        text = (
            f"H-infinity floor {self.floor:.4g}: at infinite frequency the weighted error is "
            f"W_e(inf) = {self.error_weight_at_infinity:.4g} times (P_d W_phi)(inf) + "
            f"(G2 W_phi)(inf) = "
            f"{_signed_sum([self.desired_torque_feedthrough, self.spring_feedthrough])} Nm/rad "
            f"from the hand motion, and {self.from_noise:.4g} from the noise channel. The actuator "
            "cannot act at infinite frequency (G1 is strictly proper), so no controller can do "
            "better."
        )
        if abs(self.desired_torque_feedthrough) > 10 * abs(self.spring_feedthrough):
            text += (
                " The floor is dominated by the desired torque's feedthrough: the inertia term "
                "M_d s^2 filtered by W_phi stays large up to the W_phi cutoff, far above the "
                "interaction band. A W_e that rolls off above the band (see "
                "roll_off_error_weight) removes the floor."
            )
        return text


def _signed_sum(terms: list[float]) -> str:
    """``"a - b"`` rather than ``"a + (-b)"``, zero terms left out (``"0"`` if all are zero)."""
    nonzero = [t for t in terms if t != 0.0]
    if not nonzero:
        return "0"
    text = f"{nonzero[0]:.4g}"
    for t in nonzero[1:]:
        text += f" {'-' if t < 0 else '+'} {abs(t):.4g}"
    return text


def _dc(sys: control.StateSpace) -> float:
    return float(np.asarray(sys.D, dtype=float).reshape(-1)[0])


def feedthrough_floor(params: SEAParameters, target: ImpedanceTarget,
                      weights: Weights | None = None) -> FloorReport:
    """Explain the H-infinity floor of the error channel for these weights.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    weights : Weights, optional
        The weights of the generalized plant; default
        :meth:`Weights.for_actuator` for this actuator and target.

    Returns
    -------
    FloorReport
        The floor (the lowest H-infinity norm of the weighted error channel,
        dimensionless) and its parts at infinite frequency.

    Raises
    ------
    InvalidParameterError
        From :func:`~sea_impedance.build_impedance_plant`: ``params``, ``target``
        or ``weights`` of the wrong type.

    References
    ----------
    Yu and Zou (2017), eq. (10): A11 = -(P_d + G2) W_phi W_e, A13 = G2 W_n W_e.
    K. Zhou, J. C. Doyle and K. Glover, *Robust and Optimal Control*, Prentice
    Hall, 1996 (Parrott's theorem: the feedthrough bounds the achievable norm).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> report = feedthrough_floor(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> round(report.floor, 5), round(report.spring_feedthrough, 4)
    (0.01996, -0.0484)
    >>> print(report.explain())
    H-infinity floor 0.01996: at infinite frequency the weighted error is W_e(inf) = 1 times
    (P_d W_phi)(inf) + (G2 W_phi)(inf) = 0.02904 - 0.0484 Nm/rad from the hand motion, and
    0.00484 from the noise channel. The actuator cannot act at infinite frequency (G1 is
    strictly proper), so no controller can do better.
    """
    weights = weights if weights is not None else Weights.for_actuator(params, target)
    plant = build_impedance_plant(params, target, weights)
    b = plant.blocks()
    floor = hinf_floor(b.Dinf_w, b.Dinf_u, b.Dyw, strictly_proper=True)
    we_inf = _dc(weights.W_e)
    w_phi = weights.W_phi
    A, B, C, D = (np.asarray(m, dtype=float) for m in (w_phi.A, w_phi.B, w_phi.C, w_phi.D))
    pd_inf = target.K_d * float(D.reshape(-1)[0])
    if A.size:
        pd_inf += target.B_d * float((C @ B)[0, 0]) + target.M_d * float((C @ A @ B)[0, 0])
    g2_inf = -params.K_s * float(D.reshape(-1)[0]) + 0.0  # (G2 W_phi)(inf)
    return FloorReport(
        floor=float(floor),
        from_hand_motion=float(abs(b.Dinf_w[0, 0])),
        from_noise=float(abs(b.Dinf_w[0, 2])),
        desired_torque_feedthrough=pd_inf,
        spring_feedthrough=g2_inf,
        error_weight_at_infinity=we_inf,
    )


def roll_off_error_weight(weights: Weights, *, cutoff_hz: float, order: int = 2) -> Weights:
    """The weights with W_e multiplied by a low-pass ``(w_c / (s + w_c))^order``.

    A strictly proper W_e puts no weight on the error at infinite frequency,
    where no controller can act, so the feedthrough floor disappears and the
    H-infinity bound measures the error in the band that matters.

    Parameters
    ----------
    weights : Weights
        The weights to adjust; the others are kept.
    cutoff_hz : float
        The low-pass corner ``w_c / (2 pi)``, Hz, positive.
    order : int, optional
        The low-pass order, 1 to 8 for a strictly proper W_e (0 leaves it
        unchanged); default 2.

    Returns
    -------
    Weights
        A copy with ``W_e`` times the low-pass (``order`` more states).

    Raises
    ------
    InvalidParameterError
        If ``cutoff_hz`` is not a positive finite number.
    WeightError
        If ``weights`` is not a :class:`~sea_impedance.Weights`, or ``order`` is
        not an integer from 0 to 8 (:func:`~sea_impedance.lowpass`).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.paper_case("general").target(p)
    >>> rolled = roll_off_error_weight(si.Weights.for_actuator(p, target), cutoff_hz=20.0)
    >>> rolled.W_e.nstates, feedthrough_floor(p, target, rolled).floor
    (3, 0.0)
    """
    fc = finite_float("W_e roll-off cutoff (Hz)", cutoff_hz, positive=True)
    if not isinstance(weights, Weights):
        from ..errors import WeightError

        raise WeightError(f"weights must be a Weights value, got {type(weights).__name__}.")
    return weights.replace(W_e=weights.W_e * lowpass(2 * np.pi * fc, order))

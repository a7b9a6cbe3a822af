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
        |z_e / phi_L| at infinite frequency: W_e(inf) |(P_d W_phi)(inf) + (G2 W_phi)(inf)|.
    from_noise : float
        |z_e / n| at infinite frequency: W_e(inf) |G2(inf) W_n(inf)|.
    desired_torque_feedthrough : float
        (P_d W_phi)(inf) in Nm/rad: M_d times the squared W_phi cutoff for a
        second-order low-pass, the inertia term the actuator cannot render at
        high frequency.
    spring_feedthrough : float
        (G2 W_phi)(inf) in Nm/rad: -K_s with W_phi = 1 (at high frequency the
        motor cannot move and the hand meets the bare spring), 0 with a low-pass.
    error_weight_at_infinity : float
        |W_e(inf)| = 1/M for the paper's W_e.
    """

    floor: float
    from_hand_motion: float
    from_noise: float
    desired_torque_feedthrough: float
    spring_feedthrough: float
    error_weight_at_infinity: float

    def explain(self) -> str:
        """A paragraph for the user."""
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

    References
    ----------
    Yu and Zou (2017), eq. (10): A11 = -(P_d + G2) W_phi W_e, A13 = G2 W_n W_e.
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
    """The weights with W_e multiplied by a low-pass (cutoff in Hz, given order).

    A strictly proper W_e puts no weight on the error at infinite frequency,
    where no controller can act, so the feedthrough floor disappears and the
    H-infinity bound measures the error in the band that matters.
    """
    fc = finite_float("W_e roll-off cutoff (Hz)", cutoff_hz, positive=True)
    if not isinstance(weights, Weights):
        from ..errors import WeightError

        raise WeightError(f"weights must be a Weights value, got {type(weights).__name__}.")
    return weights.replace(W_e=weights.W_e * lowpass(2 * np.pi * fc, order))

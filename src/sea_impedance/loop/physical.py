"""The physical closed loop of an SEA impedance controller, built from ``plant.py``.

The *physical* closed loop differs from the design model of
:func:`~sea_impedance.build_impedance_plant` in one place only: the real hand
position ``phi_L`` drives the spring directly, whereas the design model lets
the spring see ``W_phi phi_L``. The controller still receives the error
against the implementable desired torque ``tau_d = -P_d W_phi phi_L`` of
:mod:`~sea_impedance.model.reference` (it cannot differentiate ``phi_L`` twice), so
for a stiffness target with ``W_phi = 1`` the physical loop and the design
model coincide. The disturbance ``d`` (rad/s, added to the velocity command)
and the noise ``n`` (rad, subtracted from ``phi_L`` where it enters the
spring, as in the paper's eq. 1) are in physical units: the design model's
normalized inputs are ``d / W_d`` and ``n / W_n``.

Every stage that closes the loop (simulation, analysis, metrics, reports)
takes a design here: an :class:`~sea_impedance.ImpedanceDesign` carries its
actuator, target and weights; a bare controller needs them given.

References
----------
Yu and Zou (2017), Fig. 3-4, eq. (1)-(3) and (9)-(10).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, TypeAlias, runtime_checkable

import control
import numpy as np

from ..errors import DimensionError, InvalidParameterError
from ..lti import freqresp
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import sea_state_space
from ..model.reference import shaped_reference
from ..model.weights import Weights

__all__ = ["CarriesController", "DesignLike", "PHYSICAL_INPUTS", "PHYSICAL_OUTPUTS", "LoopParts",
           "PhysicalLoop", "as_controller", "closed_loop_physical", "physical_loop",
           "resolve_design", "controller_response"]


@runtime_checkable
class CarriesController(Protocol):
    """A value that holds a controller ``[tau_L, e] -> omega_d``: an
    :class:`~sea_impedance.ImpedanceDesign` (which also carries its actuator, target and
    weights) or a :class:`~sea_impedance.SynthesisResult`."""

    @property
    def controller(self) -> control.StateSpace: ...


DesignLike: TypeAlias = CarriesController | control.StateSpace | control.TransferFunction
"""What closes a loop: an :class:`~sea_impedance.ImpedanceDesign` (which carries its
actuator, target and weights), a SynthesisResult, or a bare controller
``[tau_L, e] -> omega_d``."""

PHYSICAL_INPUTS = ("phi_L", "d", "n")
PHYSICAL_OUTPUTS = ("tau_L", "tau_d", "e", "omega_d", "omega_A")


@dataclass(frozen=True)
class LoopParts:
    """What closing the loop needs: the controller, actuator, target and weights.

    ``weights`` is None only for a bare controller on a stiffness target
    given without weights; then ``W_phi = 1`` (``tau_d = -K_d phi_L``).
    """

    controller: control.StateSpace
    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights | None

    @property
    def W_phi(self) -> Any:
        """The hand-motion shaping of the desired torque."""
        return self.weights.W_phi if self.weights is not None else 1.0

    def require_weights(self, why: str) -> Weights:
        """The weights, or an error naming ``why`` they are needed."""
        if self.weights is None:
            raise InvalidParameterError(
                f"{why} needs the design weights: pass weights=Weights(...) with the bare "
                "controller, or pass the ImpedanceDesign, which carries them.")
        return self.weights


def resolve_design(design: DesignLike, *, params: SEAParameters | None = None,
                   target: ImpedanceTarget | None = None,
                   weights: Weights | None = None) -> LoopParts:
    """The loop parts of a design, with the keyword overrides given.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or TransferFunction
        A design carries its actuator, target and weights (each may be
        overridden to evaluate it elsewhere). A bare controller
        ``[tau_L, e] -> omega_d`` needs ``params`` and ``target``, and
        ``weights`` unless the target is a pure stiffness (then ``W_phi = 1``).

    Raises
    ------
    InvalidParameterError
        When what the loop needs is neither in the design nor given; nothing
        falls back to the paper's weights.
    """
    params = params if params is not None else getattr(design, "params", None)
    target = target if target is not None else getattr(design, "target", None)
    weights = weights if weights is not None else getattr(design, "weights", None)
    if params is None or target is None:
        raise InvalidParameterError(
            f"a bare controller ({type(design).__name__}) needs params= and target= (and "
            "weights= for W_phi); or pass the ImpedanceDesign that design_impedance_controller "
            "or load_design returns, which carries them.")
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    if weights is not None and not isinstance(weights, Weights):
        raise InvalidParameterError(f"weights must be Weights, got {type(weights).__name__}.")
    if weights is None and not target.is_stiffness:
        raise InvalidParameterError(
            f"the target (K_d={target.K_d}, B_d={target.B_d}, M_d={target.M_d}) has damping or "
            "inertia, so the desired torque -P_d W_phi phi_L needs the design's W_phi: pass "
            "weights=Weights(...) with the bare controller, or pass the ImpedanceDesign.")
    return LoopParts(as_controller(design), params, target, weights)


def as_controller(controller: Any) -> control.StateSpace:
    """The continuous controller ``[tau_L, e] -> omega_d`` of a design or a bare system."""
    if isinstance(controller, CarriesController):
        controller = controller.controller
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    if not isinstance(controller, control.StateSpace):
        raise InvalidParameterError(
            f"controller must be a control.StateSpace, TransferFunction, SynthesisResult or "
            f"ImpedanceDesign, "
            f"got {type(controller).__name__}."
        )
    if controller.ninputs != 2 or controller.noutputs != 1:
        raise DimensionError(
            f"the impedance controller must map [tau_L, e] (2 inputs) to omega_d (1 output), "
            f"got {controller.ninputs} input(s) and {controller.noutputs} output(s)."
        )
    if not controller.isctime():
        raise InvalidParameterError(
            f"the controller must be continuous-time (dt=0), got dt={controller.dt}; use the "
            "continuous design, or the deployment tools for a discrete controller."
        )
    return controller


@dataclass(frozen=True)
class PhysicalLoop:
    """Matrices of the physical closed loop and where the velocity command enters.

    ``x' = A x + B [phi_L, d, n]``, outputs ``C x + D w`` in the order of
    :data:`PHYSICAL_OUTPUTS`; ``b_v`` is the column of ``x'`` per unit of
    applied velocity command (used to saturate it).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    b_v: np.ndarray
    states: tuple[str, ...]
    parts: LoopParts

    def statespace(self) -> control.StateSpace:
        """The loop as a named ``control.StateSpace``."""
        return control.ss(self.A, self.B, self.C, self.D, inputs=list(PHYSICAL_INPUTS),
                          outputs=list(PHYSICAL_OUTPUTS), states=list(self.states),
                          name="physical_loop")


def physical_loop(design: DesignLike, *, params: SEAParameters | None = None,
                  target: ImpedanceTarget | None = None,
                  weights: Weights | None = None) -> PhysicalLoop:
    """The matrices of the physical closed loop (see :func:`closed_loop_physical`)."""
    parts = resolve_design(design, params=params, target=target, weights=weights)
    K = parts.controller
    sea = sea_state_space(parts.params)
    Ap, Bp, Cp, Dp = (np.asarray(m, dtype=float) for m in (sea.A, sea.B, sea.C, sea.D))
    F = shaped_reference(parts.target, parts.W_phi)
    Af, Bf, Cf, Df = (np.asarray(m, dtype=float) for m in (F.A, F.B, F.C, F.D))
    nk = K.nstates
    Ak = np.asarray(K.A, dtype=float).reshape(nk, nk)
    Bk = np.asarray(K.B, dtype=float).reshape(nk, 2)
    Ck = np.asarray(K.C, dtype=float).reshape(1, nk)
    Dk = np.asarray(K.D, dtype=float).reshape(1, 2)
    nf = Af.shape[0]
    n = 3 + nf + nk
    sp, sf, sk = slice(0, 3), slice(3, 3 + nf), slice(3 + nf, n)
    # Each signal is a pair (row over the states, row over w = [phi_L, d, n]).
    phi_s_w = np.array([1.0, 0.0, -1.0])
    tau_x, tau_w = np.zeros(n), Dp[0, 1] * phi_s_w
    tau_x[sp] = Cp[0]
    om_x, om_w = np.zeros(n), np.zeros(3)
    om_x[sp] = Cp[1]
    td_x, td_w = np.zeros(n), -Df[1, 0] * np.array([1.0, 0.0, 0.0])
    td_x[sf] = -Cf[1]
    e_x, e_w = td_x - tau_x, td_w - tau_w
    y_x, y_w = np.vstack([tau_x, e_x]), np.vstack([tau_w, e_w])
    wd_x, wd_w = (Dk @ y_x).ravel(), (Dk @ y_w).ravel()
    wd_x[sk] += Ck[0]
    A = np.zeros((n, n))
    B = np.zeros((n, 3))
    b_v = np.zeros(n)
    b_v[sp] = Bp[:, 0]
    A[sp, sp] = Ap
    A[sp] += np.outer(Bp[:, 0], wd_x)
    B[sp] += np.outer(Bp[:, 0], wd_w + np.array([0.0, 1.0, 0.0])) + np.outer(Bp[:, 1], phi_s_w)
    if nf:
        A[sf, sf] = Af
        B[sf, 0] = Bf[:, 0]
    A[sk, sk] += Ak
    A[sk] += Bk @ y_x
    B[sk] += Bk @ y_w
    C = np.vstack([tau_x, td_x, e_x, wd_x, om_x])
    D = np.vstack([tau_w, td_w, e_w, wd_w, om_w])
    states = (("phi_A", "omega_A", "xi") + tuple(f"w_phi[{i}]" for i in range(nf))
              + tuple(f"k[{i}]" for i in range(nk)))
    return PhysicalLoop(A=A, B=B, C=C, D=D, b_v=b_v, states=states, parts=parts)


def closed_loop_physical(design: DesignLike, *, params: SEAParameters | None = None,
                         target: ImpedanceTarget | None = None,
                         weights: Weights | None = None) -> control.StateSpace:
    """The physical closed loop from ``[phi_L, d, n]`` to ``[tau_L, tau_d, e, omega_d, omega_A]``.

    The hand position ``phi_L`` (rad) drives the spring directly; the
    controller measures ``tau_L`` and ``e = tau_d - tau_L`` with the
    implementable desired torque ``tau_d = -P_d W_phi phi_L`` (for a stiffness
    target with ``W_phi = 1`` this is ``-K_d phi_L`` and the loop equals the
    design model). ``d`` (rad/s) adds to the velocity command, ``n`` (rad) is
    subtracted from ``phi_L`` where it enters the spring (paper eq. 1); both in
    physical units, i.e. ``W_d`` and ``W_n`` are not applied.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult or control.StateSpace
        The design, or a bare controller ``[tau_L, e] -> omega_d`` (a
        feedthrough is allowed) given with ``params`` and ``target``.
    params, target, weights : optional
        Overrides (evaluate the design on another actuator or target); see
        :func:`resolve_design`. Only ``W_phi`` of the weights is used.

    Returns
    -------
    control.StateSpace
        Inputs ``phi_L`` (rad), ``d`` (rad/s), ``n`` (rad); outputs ``tau_L``,
        ``tau_d``, ``e`` (Nm), ``omega_d``, ``omega_A`` (rad/s). States are the
        SEA's ``[phi_A, omega_A, xi]``, those of ``W_phi`` and the controller's.

    References
    ----------
    Yu and Zou (2017), Fig. 3-4, eq. (1)-(3) and (9)-(10).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.paper_case("stiffness-0.6").target(p)
    >>> design = si.design_impedance_controller(p, target, gamma_e=0.033, gamma_u=29.9)
    >>> cl = closed_loop_physical(design)
    >>> cl.output_labels
    ['tau_L', 'tau_d', 'e', 'omega_d', 'omega_A']
    """
    return physical_loop(design, params=params, target=target, weights=weights).statespace()


def controller_response(K: Any, s: np.ndarray) -> np.ndarray:
    """``K(s)`` of a one-output controller at the points ``s``, shape ``(len(s), inputs)``
    (for ``[tau_L, e] -> omega_d``: the tau_L and e channels); see :func:`~sea_impedance.lti.freqresp`."""
    return freqresp(K, s)[:, 0, :]

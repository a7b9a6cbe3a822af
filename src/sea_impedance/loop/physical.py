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
from typing import TypeAlias

import control
import numpy as np

from ..errors import DimensionError, InvalidParameterError
from ..lti import freqresp
from ..lti.discretize import CarriesController, Controller
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import sea_state_space
from ..model.reference import shaped_reference
from ..model.weights import Weights

__all__ = ["CarriesController", "DesignLike", "PHYSICAL_INPUTS", "PHYSICAL_OUTPUTS", "LoopParts",
           "PhysicalLoop", "as_controller", "closed_loop_physical", "physical_loop",
           "resolve_design", "controller_response"]


DesignLike: TypeAlias = Controller
"""What closes a loop: an :class:`~sea_impedance.ImpedanceDesign` (which carries its
actuator, target and weights), a :class:`~sea_impedance.SynthesisResult`, or a bare
controller ``[tau_L, e] -> omega_d`` (``control.StateSpace`` or ``TransferFunction``)."""

PHYSICAL_INPUTS = ("phi_L", "d", "n")
PHYSICAL_OUTPUTS = ("tau_L", "tau_d", "e", "omega_d", "omega_A")


@dataclass(frozen=True)
class LoopParts:
    """What closing the loop needs: the controller, actuator, target and weights.

    Made by :func:`resolve_design`, which checks each part.

    Parameters
    ----------
    controller : control.StateSpace
        The continuous controller, inputs ``[tau_L, e]`` (N·m), output
        ``omega_d`` (rad/s).
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    weights : Weights or None
        The design weights; None only for a bare controller on a stiffness
        target given without weights, and then ``W_phi = 1``
        (``tau_d = -K_d phi_L``).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> parts = resolve_design(cascade_pi(p, target, kp=200.0, ki=2000.0),
    ...                        params=p, target=target)
    >>> parts.weights is None, parts.W_phi
    (True, 1.0)
    """

    controller: control.StateSpace
    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights | None

    @property
    def W_phi(self) -> control.StateSpace | float:
        """The hand-motion shaping of the desired torque: the weights' ``W_phi``, else 1."""
        return self.weights.W_phi if self.weights is not None else 1.0

    def require_weights(self, why: str) -> Weights:
        """The weights, or an error naming why they are needed.

        Parameters
        ----------
        why : str
            What needs the weights, for the message (e.g. ``"the H2 norm"``).

        Returns
        -------
        Weights
            ``self.weights``.

        Raises
        ------
        InvalidParameterError
            If ``weights`` is None (a bare controller given without weights).
        """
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
    params : SEAParameters, optional
        The actuator; default the design's.
    target : ImpedanceTarget, optional
        The desired impedance; default the design's.
    weights : Weights, optional
        The weights (only ``W_phi`` shapes the loop); default the design's.

    Returns
    -------
    LoopParts
        The continuous controller (:func:`as_controller`), actuator, target and
        weights (None for a bare controller on a stiffness target without them).

    Raises
    ------
    InvalidParameterError
        When what the loop needs is neither in the design nor given (nothing
        falls back to the paper's weights), when ``params``, ``target`` or
        ``weights`` is of the wrong type, and when the controller is not a
        continuous system (:func:`as_controller`).
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    >>> resolve_design(K, params=p, target=target).target.K_d == target.K_d
    True
    >>> resolve_design(K)
    Traceback (most recent call last):
        ...
    sea_impedance.errors.InvalidParameterError: a bare controller (StateSpace) needs params= ...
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


def as_controller(controller: DesignLike) -> control.StateSpace:
    """The continuous controller ``[tau_L, e] -> omega_d`` of a design or a bare system.

    Parameters
    ----------
    controller : ImpedanceDesign, SynthesisResult, control.StateSpace or TransferFunction
        A value carrying a controller (:class:`CarriesController`), or the
        controller itself; a transfer function is realized as a state space.

    Returns
    -------
    control.StateSpace
        The controller, inputs ``[tau_L, e]`` (N·m), output ``omega_d`` (rad/s).

    Raises
    ------
    InvalidParameterError
        If ``controller`` is none of the types above, or is discrete-time.
    DimensionError
        If it does not have two inputs and one output.

    Examples
    --------
    >>> import control
    >>> K = as_controller(control.ss([], [], [], [[0.0, 100.0]]))   # omega_d = 100 e
    >>> K.ninputs, K.noutputs, K.nstates
    (2, 1, 0)
    >>> as_controller(control.tf([1.0], [1.0, 1.0]))
    Traceback (most recent call last):
        ...
    sea_impedance.errors.DimensionError: the impedance controller must map [tau_L, e] ...
    """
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

    ``x' = A x + B w`` with ``w = [phi_L, d, n]`` (:data:`PHYSICAL_INPUTS`: rad,
    rad/s, rad), outputs ``C x + D w`` in the order of :data:`PHYSICAL_OUTPUTS`
    (``tau_L``, ``tau_d``, ``e`` in N·m; ``omega_d``, ``omega_A`` in rad/s). Made
    by :func:`physical_loop`; ``n = 3 + n_phi + n_K`` states.

    Parameters
    ----------
    A : numpy.ndarray
        State matrix, shape ``(n, n)``, 1/s on the SEA's states.
    B : numpy.ndarray
        Input matrix, shape ``(n, 3)``.
    C : numpy.ndarray
        Output matrix, shape ``(5, n)``.
    D : numpy.ndarray
        Feedthrough, shape ``(5, 3)``.
    b_v : numpy.ndarray
        The column of ``x'`` per unit of applied velocity command (rad/s), shape
        ``(n,)`` (used to saturate the command).
    states : tuple of str
        The states' names: the SEA's ``phi_A``, ``omega_A``, ``xi``, then
        ``w_phi[i]`` of ``W_phi`` and ``k[i]`` of the controller.
    parts : LoopParts
        The controller, actuator, target and weights the loop was closed with.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> loop = physical_loop(cascade_pi(p, target, kp=200.0, ki=2000.0), params=p,
    ...                      target=target)
    >>> loop.A.shape, loop.B.shape, loop.states
    ((5, 5), (5, 3), ('phi_A', 'omega_A', 'xi', 'k[0]', 'k[1]'))
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    b_v: np.ndarray
    states: tuple[str, ...]
    parts: LoopParts

    def statespace(self) -> control.StateSpace:
        """The loop as a named ``control.StateSpace``.

        Returns
        -------
        control.StateSpace
            Inputs :data:`PHYSICAL_INPUTS`, outputs :data:`PHYSICAL_OUTPUTS`, states
            named by ``states``; the system is named ``"physical_loop"``.
        """
        return control.ss(self.A, self.B, self.C, self.D, inputs=list(PHYSICAL_INPUTS),
                          outputs=list(PHYSICAL_OUTPUTS), states=list(self.states),
                          name="physical_loop")


def physical_loop(design: DesignLike, *, params: SEAParameters | None = None,
                  target: ImpedanceTarget | None = None,
                  weights: Weights | None = None) -> PhysicalLoop:
    """The matrices of the physical closed loop (see :func:`closed_loop_physical`).

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or TransferFunction
        The design, or a bare controller ``[tau_L, e] -> omega_d`` given with
        ``params`` and ``target``.
    params : SEAParameters, optional
        The actuator; default the design's.
    target : ImpedanceTarget, optional
        The desired impedance; default the design's.
    weights : Weights, optional
        Only ``W_phi`` is used; default the design's (``W_phi = 1`` for a bare
        controller on a stiffness target).

    Returns
    -------
    PhysicalLoop
        The matrices, the input column of the velocity command and the states.

    Raises
    ------
    InvalidParameterError
        From :func:`resolve_design`: a missing or mistyped part, or a controller
        that is not continuous.
    DimensionError
        If the controller does not map ``[tau_L, e]`` to ``omega_d``.

    References
    ----------
    Yu and Zou (2017), Fig. 3-4, Eq. (1)-(3).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> loop = physical_loop(cascade_pi(p, target, kp=200.0, ki=2000.0), params=p,
    ...                      target=target)
    >>> bool(np.all(np.linalg.eigvals(loop.A).real < 0))   # stable
    True
    """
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
    params : SEAParameters, optional
        The actuator, overriding the design's (see :func:`resolve_design`).
    target : ImpedanceTarget, optional
        The desired impedance, overriding the design's.
    weights : Weights, optional
        Overrides the design's; only ``W_phi`` is used.

    Returns
    -------
    control.StateSpace
        Inputs ``phi_L`` (rad), ``d`` (rad/s), ``n`` (rad); outputs ``tau_L``,
        ``tau_d``, ``e`` (Nm), ``omega_d``, ``omega_A`` (rad/s). States are the
        SEA's ``[phi_A, omega_A, xi]``, those of ``W_phi`` and the controller's.

    Raises
    ------
    InvalidParameterError
        From :func:`resolve_design`: a missing or mistyped part, or a controller
        that is not continuous.
    DimensionError
        If the controller does not map ``[tau_L, e]`` to ``omega_d``.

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


def controller_response(K: control.StateSpace | control.TransferFunction,
                        s: np.ndarray) -> np.ndarray:
    """The frequency response ``K(s)`` of a one-output controller at the points ``s``.

    Parameters
    ----------
    K : control.StateSpace or control.TransferFunction
        The controller; for ``[tau_L, e] -> omega_d`` its channels are in
        (rad/s)/(N·m).
    s : numpy.ndarray of complex
        The points, ``j omega`` in rad/s (flattened); see
        :func:`~sea_impedance.lti.freqresp`.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(s), inputs)``: for ``[tau_L, e] -> omega_d`` the
        ``tau_L`` and ``e`` channels in the columns.

    Examples
    --------
    >>> import control, numpy as np
    >>> K = control.ss([], [], [], [[-2.0, 100.0]])
    >>> controller_response(K, np.array([1j, 10j])).real
    array([[ -2., 100.],
           [ -2., 100.]])
    """
    return freqresp(K, s)[:, 0, :]

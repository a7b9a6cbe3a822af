"""Lower bounds on the tracking error at the hand frequency, from the SEA physics alone.

Nothing here uses the design engine (:mod:`~sea_impedance.design.spec`): the
models are the SEA of :mod:`~sea_impedance.model.plant`, the programs are convex
and solved here with cvxpy (Clarabel).

The error of a two-degree-of-freedom controller
-----------------------------------------------
A controller ``omega_d = K_tau tau_L + K_e e`` (inputs ``[tau_L, e]`` as in
:mod:`~sea_impedance.loop`, ``e = tau_d - tau_L``) is, since
``tau_L = tau_d - e``, the feedforward ``K_e tau_d`` plus the feedback
``-C tau_L`` with ``C = K_e - K_tau``. In the sampled-data loop at the rate
``1/T`` the torque at the sample instants is (plant.py, paper eq. 2-3)::

    tau_L = G1(z) z^-d omega_d + G2(jw) phi_L,

with ``G1(z)`` the zero-order-hold sampling of G1, ``d = 1`` with a
computation delay (else 0), and ``G2(jw)`` exact: the hand motion is a
continuous sinusoid, and the steady-state response to it at the sample
instants is that of G2. Closing ``omega_d = K_e tau_d - C tau_L``::

    tau_L = S (G1 z^-d K_e tau_d + G2 phi_L),    S = 1 / (1 + G1 z^-d C),
    e     = S ((1 + G1 z^-d (C - K_e)) tau_d - G2 phi_L)
          = S (tau_d - G2 phi_L - G1 z^-d K_tau tau_d).

With the desired torque ``tau_d = T_d phi_L`` (``T_d = -P_d W_phi``,
:func:`~sea_impedance.desired_torque_filter`, run at the loop rate by Tustin's
map as in the sampled-data loop) and at the hand frequency
``z0 = exp(j w0 T)``, model ``i`` gives::

    e_i / phi_L = S_i (a_i - G_i F),    a_i = T_d(z0) - G2_i(j w0),   G_i = G1_i(z0),
                                         F = z0^-d K_tau(z0) T_d(z0).

``a_i`` is the error with no velocity command (Nm/rad), ``F`` the velocity
command of the feedforward path per rad of hand motion ((rad/s)/rad), the
same on every model because the controller is. In continuous time
(``spec.rate_hz`` None) read ``s`` for ``z``, ``G1(s)`` and ``d = 0``. The
tests check this identity against :mod:`~sea_impedance.loop.sampled`.

The bound
---------
If ``|S_i(z0)| >= s_i`` on each model, then for one controller::

    max_i |e_i| >= max_i s_i |a_i - G_i F| >= min_F max_i s_i |a_i - G_i F|,

times the amplitude of the hand motion. The inner problem is a small
second-order cone program in the complex number ``F``. Two choices of ``s_i``:

*Any feedback* (``feedback=None``): ``s_i`` is the smallest ``|S(z0)|`` of
any feedback that stabilizes model ``i`` alone and keeps ``|S| <=
max_sensitivity`` at every frequency and the controller gain below
``max_controller_gain`` above ``gain_band_hz``. Each channel of the
controller below ``G`` gives ``|C| <= 2 G``, so ``|Q| = |C S| <= 2 G
max_sensitivity``, a relaxation (the bound stays valid); the gain is read on
the discrete controller from ``gain_band_hz`` to :func:`gain_band_top_hz`.
``P = G1 z^-d`` has the integrator's pole at ``z = 1``; with a constant gain
``k`` that stabilizes it (the fastest-decaying one of a scan),
``S0 = 1 / (1 + k P)`` and ``N = P S0`` are stable, ``k N + S0 = 1``, and
every stabilizing feedback has::

    S = S0 (1 - N Y),    Q = C S = S0 (k + S0 Y),    Y stable

(Youla-Kucera parametrization with the coprime factors ``P = N / S0``).
``Y`` is a constant plus ``basis`` Laguerre functions; the constraints are
imposed on a frequency grid. The finite basis makes the computed ``s_i`` an
upper estimate of the infimum, the grid a relaxation; :class:`SensitivityFloor`
reports the peak ``|S|`` and ``|Q|`` of the minimizer on a grid four times
denser.

**This infimum is zero.** A feedback with poles at ``exp(+-j w0 T)`` (a
resonator at the hand frequency, the internal model of the hand motion)
makes ``S_i(z0) = 0`` on every model it stabilizes; a resonator of small gain
changes ``S`` only by a notch around ``w0`` of magnitude at most one, so the
sensitivity and gain bounds away from ``w0`` still hold. The programs confirm
it: with four Laguerre functions or more ``s_i`` is zero to solver precision
(below 1e-7; a constant ``Y`` alone leaves about 0.15), and so is the bound;
:meth:`SensitivityFloor.controller` rebuilds a feedback that reaches it.
It is zero for any feedback, too, when there is a single model: ``F = a_0 /
G_0`` cancels the error. What limits the error at one frequency is a
constraint the internal model violates: for a stiffness target, band
passivity (``Im(e / phi_L) >= 0`` around ``w0``, which the phase turn of the
notch breaks). With one controller common to all models that constraint is
not convex in the controller, and it is not part of this bound.
``benchmarks/bench_quality.py`` shows both sides: a specification design
plus a 2 Hz resonator keeps stability, ``|S|``, gain and velocity on every
model with a 2 Hz error at round-off level; for the stiffness targets it then
fails passivity, for targets with damping it passes every check.

*A given feedback* (``feedback=controller``): ``S_i(z0)`` is that feedback's
own, exactly, and the bound is the best any feedforward can do with it: a
lower bound on the worst error of every controller with the same
``C = K_e - K_tau``. When ``w0`` lies in the passivity band the rendered
impedance ``Z_i = (e_i / phi_L - T_d) / (j w0)`` must keep
``|arg Z_i| <= 90 deg - passivity_margin_deg`` on every model, two linear
inequalities in ``F`` (a necessary part of band passivity), imposed too.

References
----------
Yu and Zou (2017), eq. (2)-(3) (G1, G2), (5)-(7) (desired torque), Section
4.1 (hand motion). D. C. Youla, H. A. Jabr and J. J. Bongiorno, "Modern
Wiener-Hopf design of optimal controllers, part II", IEEE TAC 21(3), 1976
(parametrization). B. A. Francis and W. M. Wonham, "The internal model
principle of control theory", Automatica 12(5), 1976. B. Wahlberg, "System
identification using Laguerre models", IEEE TAC 36(5), 1991 (basis).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import control
import cvxpy as cp
import numpy as np

from .._validation import finite_float
from ..errors import InfeasibleSpecificationError, InvalidParameterError, SolverError
from ..loop import DesignLike, sensitivity
from ..loop.sampled import held_sea
from ..lti import freqresp, siso_response, state_matrices
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import G2
from ..model.reference import desired_torque_filter
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from .sensitivity_floor import (
    CHECK_GRID_POINTS,
    SensitivityFloor,
    basis_size,
    constraint_grids,
    gain_band_top_hz,
    min_sensitivity,
)

if TYPE_CHECKING:
    from ..lti.discretize import DiscreteController

__all__ = ["ErrorBound", "SensitivityFloor", "min_sensitivity", "tracking_error_bound",
           "gain_band_top_hz", "sea_plant"]



def sea_plant(params: SEAParameters, spec: ImpedanceSpec) -> control.StateSpace:
    """The loop's plant from the velocity command to ``tau_L`` at ``spec``'s rate and delay.

    :func:`~sea_impedance.loop.sampled.held_sea`, the engine's held SEA (G1 of
    paper eq. 2, sampled with a zero-order hold, one sample late with
    ``spec.computation_delay``); the continuous G1 when ``spec.rate_hz`` is None.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    spec : ImpedanceSpec
        Its ``rate_hz`` (Hz, or None for continuous time) and
        ``computation_delay`` are used.

    Returns
    -------
    control.StateSpace
        SISO, velocity command (rad/s) to ``tau_L`` (Nm); discrete with
        ``dt = 1 / rate_hz`` s, or continuous.

    References
    ----------
    Yu and Zou (2017), Eq. (2).

    Examples
    --------
    >>> import sea_impedance as si
    >>> P = sea_plant(si.PAPER_PLATFORM, si.ImpedanceSpec())    # 1 kHz, one sample of delay
    >>> P.dt, P.nstates
    (0.001, 4)
    """
    return held_sea(params, spec.rate_hz, spec.computation_delay)


def _desired_torque(target: ImpedanceTarget, weights: Weights, spec: ImpedanceSpec) -> complex:
    """``T_d`` at the hand frequency, Nm/rad: continuous, or by Tustin's map at the loop rate."""
    w0 = 2 * math.pi * spec.frequency_hz
    s = 1j * w0 if spec.rate_hz is None else 2j * spec.rate_hz * math.tan(w0 / (2 * spec.rate_hz))
    return complex(siso_response(desired_torque_filter(target, weights.W_phi), np.array([s]))[0])


def _hand_point(spec: ImpedanceSpec) -> complex:
    w0 = 2 * math.pi * spec.frequency_hz
    return complex(np.exp(1j * w0 / spec.rate_hz)) if spec.rate_hz is not None else 1j * w0


def _feedback_sensitivity(feedback: Any, models: Sequence[SEAParameters], spec: ImpedanceSpec
                          ) -> tuple[np.ndarray, np.ndarray]:
    """``S_i`` at the hand frequency and the peak ``|S_i|`` on the check grid, for a given
    controller ``[tau_L, e] -> omega_d`` (its feedback ``C = K_e - K_tau``)."""
    from ..loop import as_controller
    from ..lti.discretize import DiscreteController, discretize

    if isinstance(feedback, DiscreteController):
        if spec.rate_hz is None or not math.isclose(feedback.rate_hz, spec.rate_hz, rel_tol=1e-12):
            raise InvalidParameterError(
                f"the discrete controller runs at {feedback.rate_hz:g} Hz but spec.rate_hz is "
                f"{spec.rate_hz}; pass the continuous controller, or a spec with its rate.")
        mats = (feedback.Ad, feedback.Bd, feedback.Cd, feedback.Dd)
        dt: float | None = feedback.dt
    else:
        K = as_controller(getattr(feedback, "controller", feedback))
        if spec.rate_hz is not None:
            dc = discretize(K, spec.rate_hz)    # as the robust analysis runs it
            mats, dt = (dc.Ad, dc.Bd, dc.Cd, dc.Dd), dc.dt
        else:
            mats, dt = state_matrices(K), None
    f, _ = constraint_grids(dt, spec.frequency_hz, None, CHECK_GRID_POINTS)
    lam = np.exp(2j * np.pi * f * dt) if dt is not None else 2j * np.pi * f
    lam = np.concatenate([[_hand_point(spec)], lam])
    k = freqresp(tuple(mats), lam)[:, 0, :]
    c = k[:, 1] - k[:, 0]
    S = np.array([sensitivity(siso_response(sea_plant(p, spec), lam) * c) for p in models])
    return S[:, 0], np.max(np.abs(S[:, 1:]), axis=1)


# -- the bound ------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ErrorBound:
    """A lower bound on the worst tracking error at the hand frequency over a set of models.

    See the module docstring for the derivation. Arrays are read-only and
    follow ``models``.

    Attributes
    ----------
    bound_Nm : float
        ``min_F max_i |S_i| |a_i - G_i F|`` times the amplitude, Nm: no
        controller of the class (any feedback, or the given one) has a smaller
        worst error on ``models`` (for any feedback, up to the finite basis:
        see the module docstring).
    errors_Nm : numpy.ndarray
        ``|S_i| |a_i - G_i F|`` times the amplitude at the ``F`` found, Nm.
    sensitivity : numpy.ndarray
        ``s_i`` (real, any feedback) or ``S_i(z0)`` of the given feedback (complex).
    peak_sensitivity : numpy.ndarray
        Peak ``|S_i|`` of the feedback the bound assumes on the check grid
        (the minimizer's for any feedback; the given feedback's).
    open_loop_error : numpy.ndarray
        ``a_i = T_d - G2_i``, the error with no velocity command, Nm/rad (complex).
    actuation : numpy.ndarray
        ``G_i = G1_i`` at the hand frequency (sampled, without the delay), Nm/(rad/s) (complex).
    feedforward : complex
        The ``F`` found, (rad/s)/rad: the velocity command of the feedforward
        path per rad of hand motion, ``z0^-d K_tau(z0) T_d(z0)``.
    desired_torque : complex
        ``T_d`` at the hand frequency, Nm/rad.
    models : tuple of SEAParameters
        The models, nominal first when the default set is used.
    feedback : str
        ``"any"`` or ``"given"``.
    passivity_imposed : bool
        Passivity at the hand frequency was imposed on ``F`` (given feedback only).
    basis : int
        Laguerre functions per model (0 with a given feedback).
    floors : tuple of SensitivityFloor
        The per-model programs (any feedback; empty with a given feedback),
        each with the feedback that reaches its ``s_i``.
    amplitude_rad, frequency_hz : float
        The hand motion.
    rate_hz : float or None
        Loop rate of the sampled loop, Hz (None: continuous).
    time_s : float
        Wall time, s.

    Examples
    --------
    The best any feedforward does with the feedback of a baseline controller,
    on the nominal actuator and the two ends of a 10 % range of ``K_s``:

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("K_s",)))
    >>> b = tracking_error_bound(p, target, spec, feedback=cascade_passivity_rule(p, target))
    >>> b.feedback, b.passivity_imposed, round(b.bound_Nm, 5)    # Nm
    ('given', True, 0.00121)
    """

    bound_Nm: float
    errors_Nm: np.ndarray
    sensitivity: np.ndarray
    peak_sensitivity: np.ndarray
    open_loop_error: np.ndarray
    actuation: np.ndarray
    feedforward: complex
    desired_torque: complex
    models: tuple[SEAParameters, ...]
    feedback: str
    passivity_imposed: bool
    basis: int
    floors: tuple[SensitivityFloor, ...]
    amplitude_rad: float
    frequency_hz: float
    rate_hz: float | None
    time_s: float

    def summary(self) -> str:
        """Two lines: the bound and what it assumes.

        Returns
        -------
        str
            The bound (Nm) with the hand motion and the number of models, then
            the class of controllers, the range of ``|S(jw0)|`` and the wall
            time (s).
        """
        what = ("any feedback meeting the sensitivity and gain bounds"
                if self.feedback == "any" else "the given feedback, best feedforward"
                + (", passive at the hand frequency" if self.passivity_imposed else ""))
        return (f"tracking error bound {self.bound_Nm:.4g} Nm at {self.frequency_hz:g} Hz, "
                f"{self.amplitude_rad:g} rad, over {len(self.models)} models\n"
                f"  class: {what}; |S(jw0)| from {float(np.min(np.abs(self.sensitivity))):.3g} to "
                f"{float(np.max(np.abs(self.sensitivity))):.3g}; {self.time_s:.2f} s")


def _best_feedforward(S: np.ndarray, a: np.ndarray, G: np.ndarray, *,
                      passivity: tuple[complex, float, float] | None) -> tuple[float, complex]:
    """``min_F max_i |S_i (a_i - G_i F)|`` and its ``F``; ``passivity = (T_d, w0, margin_deg)``
    adds ``|arg((e_i - T_d) / (j w0))| <= 90 - margin`` for every model."""
    f_scale = float(np.max(np.abs(a / G)))
    e_scale = max(float(np.max(np.abs(S * a))), 1e-300)
    # e_i / e_scale = off_i + lin_i (x0 + j x1) with F = f_scale (x0 + j x1)
    lin = -(S * G) * f_scale / e_scale
    off = S * a / e_scale
    re_rows = np.column_stack([lin.real, -lin.imag])
    im_rows = np.column_stack([lin.imag, lin.real])
    x = cp.Variable(2)
    t = cp.Variable()
    e_re, e_im = re_rows @ x + off.real, im_rows @ x + off.imag
    cons = [cp.norm(cp.vstack([e_re, e_im]), axis=0) <= t]
    if passivity is not None:
        Td, _w0, margin = passivity
        # Z = (e - T_d) / (j w0) and |arg Z| <= 90 - m  <=>  Re(r (e - T_d) / j) >= 0 for
        # r = exp(+-j m) (w0 > 0 drops out); in units of e_scale.
        for r in (np.exp(1j * math.radians(margin)), np.exp(-1j * math.radians(margin))):
            c = r / 1j
            cons.append(c.real * e_re - c.imag * e_im >= float((c * Td).real) / e_scale)
    prob = cp.Problem(cp.Minimize(t), cons)
    try:
        prob.solve(solver="CLARABEL")
    except cp.SolverError as exc:
        raise SolverError(f"Clarabel failed on the feedforward program: {exc}") from exc
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        raise InfeasibleSpecificationError(
            "no feedforward keeps the rendered impedance passive at the hand frequency on every "
            "model with this feedback; lower spec.passivity_margin_deg or change the feedback.",
            quantity="passivity")
    if prob.status not in ("optimal", "optimal_inaccurate") or x.value is None:
        raise SolverError(f"Clarabel returned {prob.status!r} on the feedforward program.")
    F = complex(f_scale * (x.value[0] + 1j * x.value[1]))
    return float(np.max(np.abs(S * (a - G * F)))), F


def tracking_error_bound(params: SEAParameters, target: ImpedanceTarget,
                         spec: ImpedanceSpec | None = None, *,
                         models: Sequence[SEAParameters] | None = None,
                         feedback: DesignLike | DiscreteController | None = None,
                         weights: Weights | None = None,
                         basis: int = 16, pole_hz: float | None = None,
                         progress: Callable[[str], None] | None = None) -> ErrorBound:
    """A lower bound on the worst tracking error at the hand frequency, from the physics alone.

    Parameters
    ----------
    params : SEAParameters
        The nominal actuator.
    target : ImpedanceTarget
        The desired impedance (not zero).
    spec : ImpedanceSpec, optional
        Hand motion, loop rate and delay, ``max_sensitivity``,
        ``max_controller_gain`` above ``gain_band_hz``, passivity band and
        margin, uncertainty. Default :class:`ImpedanceSpec`.
    models : sequence of SEAParameters, optional
        The models the worst case is taken over. Default the nominal actuator
        and the vertices of ``spec.uncertainty``. A single model gives 0.
    feedback : ImpedanceDesign, control.StateSpace, control.TransferFunction or DiscreteController, optional
        None: any feedback meeting the specification's sensitivity and gain
        bounds on each model (the per-model programs); the bound is then zero
        to solver precision (internal model principle, module docstring).
        A controller ``[tau_L, e] -> omega_d``: keep its feedback
        ``K_e - K_tau`` (discretized at ``spec.rate_hz`` as the robust analysis
        does) and bound what any feedforward reaches with it.
    weights : Weights, optional
        ``W_phi`` of the desired torque; default the feedback's (an
        ImpedanceDesign carries them), else :meth:`Weights.for_actuator`.
    basis : int
        Laguerre functions per model (any feedback), an integer >= 0; default 16.
    pole_hz : float, optional
        Laguerre pole, Hz, > 0; default ``spec.gain_band_hz``.
    progress : callable, optional
        Called with a line of text per stage.

    Returns
    -------
    ErrorBound
        The bound (Nm), the per-model errors and sensitivities, and the
        feedforward found.

    Raises
    ------
    InvalidParameterError
        If ``params``, ``target``, ``spec``, ``weights`` or a model is of the
        wrong type, the target is zero, ``models`` is empty or not a sequence,
        ``basis`` is not an integer >= 0, ``pole_hz`` is not positive, or the
        feedback is not a controller ``[tau_L, e] -> omega_d`` (a discrete one
        at another rate than ``spec.rate_hz``).
    InfeasibleSpecificationError
        When a model's program has no feasible point, or no feedforward keeps
        the given feedback passive at the hand frequency.
    SolverError
        When the solver fails.

    References
    ----------
    Yu and Zou (2017), Eq. (2)-(3) and (5)-(7), Section 4.1. D. C. Youla,
    H. A. Jabr and J. J. Bongiorno, "Modern Wiener-Hopf design of optimal
    controllers, part II", IEEE TAC 21(3), 1976. B. A. Francis and
    W. M. Wonham, "The internal model principle of control theory",
    Automatica 12(5), 1976.

    Examples
    --------
    Any feedback: zero to solver precision (the internal model principle, see
    the module docstring), here on the nominal actuator and the two ends of a
    10 % range of ``K_s``:

    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("K_s",)))
    >>> b = tracking_error_bound(p, si.ImpedanceTarget.stiffness(0.6, p), spec, basis=4)
    >>> len(b.models), b.bound_Nm < 1e-9
    (3, True)
    """
    t0 = time.perf_counter()
    say = progress or (lambda _m: None)
    spec = spec if spec is not None else ImpedanceSpec.for_actuator(params)
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(
            f"params must be SEAParameters, got {type(params).__name__}; e.g. "
            "SEAParameters.paper().")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}; e.g. "
            "ImpedanceTarget.stiffness(0.6, params).")
    if not isinstance(spec, ImpedanceSpec):
        raise InvalidParameterError(
            f"spec must be an ImpedanceSpec, got {type(spec).__name__}; e.g. "
            "ImpedanceSpec(uncertainty=ParameterUncertainty.uniform(0.1)).")
    if target.K_d == target.B_d == target.M_d == 0.0:
        raise InvalidParameterError(
            "the target is zero (K_d = B_d = M_d = 0): the desired torque vanishes and the "
            "feedforward has nothing to act on; give a stiffness, damping or inertia.")
    n = basis_size(basis)
    pole = spec.gain_band_hz if pole_hz is None else finite_float(
        "pole_hz (Laguerre pole, Hz)", pole_hz, positive=True)
    if models is None:
        model_list = [params, *spec.uncertainty.vertices(params)]
    else:
        if isinstance(models, SEAParameters) or not isinstance(models, Sequence):
            raise InvalidParameterError(
                f"models must be a sequence of SEAParameters, e.g. [params, *spec.uncertainty."
                f"vertices(params)]; got {type(models).__name__}.")
        model_list = list(models)
        bad = [i for i, m in enumerate(model_list) if not isinstance(m, SEAParameters)]
        if bad:
            raise InvalidParameterError(
                f"models[{bad[0]}] is a {type(model_list[bad[0]]).__name__}, not SEAParameters; "
                "give every model as SEAParameters (e.g. params.replace(K_s=...)).")
        if not model_list:
            raise InvalidParameterError("models is empty; give at least one SEAParameters.")
    if weights is None:
        weights = getattr(feedback, "weights", None) or Weights.for_actuator(params, target)
    if not isinstance(weights, Weights):
        raise InvalidParameterError(f"weights must be Weights, got {type(weights).__name__}.")

    w0 = 2 * math.pi * spec.frequency_hz
    lam0 = _hand_point(spec)
    Td = _desired_torque(target, weights, spec)
    g2 = np.array([complex(siso_response(G2(p), np.array([1j * w0]))[0]) for p in model_list])
    plants = [sea_plant(p, spec) for p in model_list]
    delay = lam0 if (spec.rate_hz is not None and spec.computation_delay) else 1.0
    # G_i without the delay; F carries it (module docstring)
    G = np.array([complex(siso_response(P, np.array([lam0]))[0]) for P in plants]) * delay
    a = Td - g2

    passivity = None
    if feedback is None:
        top = gain_band_top_hz(spec)
        q_max = 2.0 * spec.max_controller_gain * spec.max_sensitivity
        floors: list[SensitivityFloor] = []
        for i, P in enumerate(plants, start=1):
            floors.append(min_sensitivity(P, spec.frequency_hz,
                                          max_sensitivity=spec.max_sensitivity, max_gain=q_max,
                                          gain_band_hz=(spec.gain_band_hz, top), basis=n,
                                          pole_hz=pole))
            if i % 10 == 0 or i == len(plants):
                say(f"sensitivity floor: {i}/{len(plants)} models, largest "
                    f"{max(fl.value for fl in floors):.3g}")
        S = np.array([fl.value for fl in floors], dtype=complex)
        peaks = np.array([fl.peak_sensitivity for fl in floors])
        kind, used_basis = "any", n
    else:
        S, peaks = _feedback_sensitivity(feedback, model_list, spec)
        lo, hi = spec.passivity_band_hz
        if lo <= spec.frequency_hz <= hi:
            passivity = (Td, w0, spec.passivity_margin_deg)
        kind, used_basis, floors = "given", 0, []
        say(f"given feedback: |S(jw0)| {np.min(np.abs(S)):.3g} to {np.max(np.abs(S)):.3g} on "
            f"{len(model_list)} models")
    worst, F = _best_feedforward(S, a, G, passivity=passivity)
    errors = np.abs(S * (a - G * F)) * spec.amplitude_rad
    say(f"feedforward program: bound {worst * spec.amplitude_rad:.4g} Nm")
    out = {}
    for name, arr in (("errors_Nm", errors), ("sensitivity", S if kind == "given" else S.real),
                      ("peak_sensitivity", peaks), ("open_loop_error", a), ("actuation", G)):
        arr = np.array(arr)
        arr.flags.writeable = False
        out[name] = arr
    return ErrorBound(bound_Nm=worst * spec.amplitude_rad, feedforward=F, desired_torque=Td,
                      models=tuple(model_list), feedback=kind,
                      passivity_imposed=passivity is not None, basis=used_basis,
                      floors=tuple(floors),
                      amplitude_rad=spec.amplitude_rad, frequency_hz=spec.frequency_hz,
                      rate_hz=spec.rate_hz, time_s=time.perf_counter() - t0, **out)

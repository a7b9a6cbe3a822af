"""One-call impedance controller design: build the plant, synthesize, verify."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .._validation import finite_float
from ..analysis.metrics import design_metrics
from ..errors import InfeasibleSpecificationError, InvalidParameterError, SolverError
from ..model.parameters import PAPER_PLATFORM, ImpedanceTarget, SEAParameters
from ..model.weights import Weights
from ..synthesis import (
    SynthesisResult,
    closed_loop,
    h2_norm,
    hinf_norm,
    hinf_synthesis,
    is_stable,
    mixed_synthesis,
    remembered,
)
from .impedance_plant import GeneralizedPlant, build_impedance_plant
from .value import ImpedanceDesign, from_synthesis

__all__ = ["design_impedance_controller", "default_bounds", "DefaultBounds",
           "DEFAULT_BOUND_FACTORS"]


DEFAULT_BOUND_FACTORS = (1.5, 3.0, 10.0)
"""Without bounds, gamma_e is the first of these factors times the lowest H-infinity norm
reachable (with the motor-effort channel free) at which a controller of finite H2 norm is found."""


@dataclass(frozen=True)
class DefaultBounds:
    """Norm bounds chosen for a design when the user gives none, and why.

    Made by :func:`default_bounds`.

    Parameters
    ----------
    gamma_e : float or None
        Bound on the H-infinity norm of the weighted error channel (paper
        Eq. (15)), dimensionless; None when it is to be derived.
    gamma_u : float or None
        Bound on the H2 norm of the weighted motor-effort channel (paper
        Eq. (16)); None when it is to be minimized.
    reason : str
        Where the bounds come from, for the design's notes.
    lowest_hinf : float or None, optional
        When set, the bounds are to be derived: ``gamma_e = factor x lowest_hinf``
        for the first of :data:`DEFAULT_BOUND_FACTORS` at which a controller is
        found (``gamma_e`` and ``gamma_u`` are then None); default None.

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> b = default_bounds(p, si.paper_case("stiffness-0.6").target(p))
    >>> b.gamma_e, b.gamma_u, b.lowest_hinf
    (0.033, 29.9, None)
    """

    gamma_e: float | None
    gamma_u: float | None
    reason: str
    lowest_hinf: float | None = None


def default_bounds(params: SEAParameters, target: ImpedanceTarget,
                   weights: Weights | None = None, *, solver: str = "CLARABEL") -> DefaultBounds:
    """Bounds for a design made without ``gamma_e`` and ``gamma_u``.

    The paper's bounds for its three stiffness cases on its own platform
    (Section 4.1). For any other actuator or target, the lowest H-infinity
    norm of the error channel that this actuator, target and weights reach
    (an H-infinity design with the motor-effort channel free) is returned as
    ``lowest_hinf``: the design multiplies it by the first of
    ``DEFAULT_BOUND_FACTORS`` at which a controller is found, and minimizes
    the motor effort's H2 norm under it.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        The weights of the generalized plant; default
        :meth:`Weights.for_actuator`. Not used for the paper's cases.
    solver : str, optional
        The LMI solver of the H-infinity synthesis (a CVXPY solver name);
        default ``"CLARABEL"``.

    Returns
    -------
    DefaultBounds
        The paper's ``gamma_e`` and ``gamma_u`` for its cases, else ``lowest_hinf``
        (dimensionless) and no bounds.

    Raises
    ------
    InvalidParameterError
        From :func:`~sea_impedance.build_impedance_plant`: arguments of the wrong
        type.
    SolverError
        From the H-infinity synthesis, off the paper's cases (with no bound there
        is nothing to be infeasible: a solver that reports so has failed).

    References
    ----------
    Yu and Zou (2017), Section 4.1 (the bounds of its three stiffness cases),
    Eq. (15)-(16).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> default_bounds(p, si.paper_case("stiffness-0.3").target(p)).reason
    "the paper's bounds for its case (gamma_e=0.058, gamma_u=43.4)"
    """
    from ..model.paper import paper_bounds

    bounds = paper_bounds(params, target)
    if bounds is not None:
        return DefaultBounds(bounds[0], bounds[1],
                             f"the paper's bounds for its case (gamma_e={bounds[0]:g}, "
                             f"gamma_u={bounds[1]:g})")
    plant = build_impedance_plant(params, target, weights)
    error_only = GeneralizedPlant(plant.sys[list(range(plant.n_zinf))
                                            + list(range(plant.n_zinf + plant.n_z2,
                                                         plant.sys.noutputs)), :],
                                  plant.n_w, plant.n_u, plant.n_zinf, 0, plant.n_y)
    best = hinf_synthesis(error_only, solver=solver).hinf_norm
    return DefaultBounds(None, None, "derived from the actuator", lowest_hinf=best)


#: The loop rate a mixed design is fitted to when none is given, Hz.
DEFAULT_RATE_HZ = 1000.0

#: Where the fitted bandwidth puts the controller's fastest pole: this share of what the
#: loop-rate rule allows (the pole moves with W_e's bandwidth, about 3.3 times it).
RATE_FIT = 0.9

#: Designs beyond the first that fit the bandwidth to the loop rate.
FIT_DESIGNS = 2

#: A fitted design is kept only if its tracking error is at most this many times the
#: first's (narrowing the bandwidth for the rate costs some tracking; no more than this).
ERROR_GIVEN_FOR_RATE = 1.5


def design_impedance_controller(params: SEAParameters, target: ImpedanceTarget, *,
                                weights: Weights | None = None, gamma_e: float | None = None,
                                gamma_u: float | None = None, solver: str = "CLARABEL",
                                tolerance: float = 0.002,
                                rate_hz: float | None = DEFAULT_RATE_HZ) -> ImpedanceDesign:
    """Design a mixed H2/H-infinity impedance controller for an SEA.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d`` (paper Eq. (6)).
    weights : Weights, optional
        Default :meth:`Weights.for_actuator` (the paper's Table 1 on its platform,
        scaled to the actuator's bandwidth elsewhere), then fitted to ``rate_hz``.
    rate_hz : float or None
        The loop rate the controller will run at, Hz (default 1000). With the default
        weights and no bounds off the paper's platform (bounds given are read against
        the weights as they are), W_e's bandwidth (and W_phi's cutoff) are
        refitted (at most two more designs) so that a stiffness target's controller has
        its fastest pole just inside the loop-rate rule at this rate
        (:func:`~sea_impedance.lti.discretize.minimum_rate_hz`): the mixed design's
        tracking error goes about as one over that bandwidth, and the rate is what
        bounds it. A refitted design is kept when the rate runs it and, if the first
        ran too, it warns no more than the first and tracks within 1.5 times its error;
        the notes say what was tried. None: the weights as they are.
    gamma_e : float, optional
        Bound on ||T_{w, W_e e}||_inf (paper Eq. (15)), positive, dimensionless.
        Without it the H-infinity norm is minimized under ``gamma_u``.
    gamma_u : float, optional
        Bound on ||T_{w, W_u u}||_2 (paper Eq. (16)), positive. Without it the
        H2 norm is minimized under ``gamma_e``. With neither,
        :func:`default_bounds` chooses them (the paper's for its cases, else
        derived from this actuator) and the result's notes say which.
    solver : str, optional
        The LMI solver (a CVXPY solver name); default ``"CLARABEL"``.
    tolerance : float, optional
        Relative back-off of the optimized bound before the synthesis's final,
        centering solve, in (0, 0.5); default 0.002 (within 0.2 % of the optimum
        the LMIs find).

    Returns
    -------
    ImpedanceDesign
        The controller maps ``[tau_L, e]`` to ``omega_d``; the norms are those
        of the plant built by ``build_impedance_plant(params, target, weights)``;
        the design carries the actuator, target and weights (the paper's
        Table 1 weights for this target when none are given).
        ``metrics`` holds the design's quality in physical units
        (:func:`sea_impedance.analysis.metrics.design_metrics` on the paper's hand
        motion, 2 rad at 2 Hz): tracking error, worst error over 0-5 Hz, peak
        velocity command against the limit, relaxed-passivity margin.

    Raises
    ------
    InvalidParameterError
        If ``params``, ``target`` or ``weights`` is of the wrong type, a bound or
        ``rate_hz`` is not a positive finite number (or a bound is above 1e12), or
        ``tolerance`` is not in (0, 0.5).
    InfeasibleSpecificationError
        When no controller meets the bounds (the message names ``gamma_e`` or
        ``gamma_u`` and the best value reachable), or, without bounds, when no
        controller of finite motor-effort H2 norm is found.
    SolverError
        When the LMI solver fails.
    VerificationError
        For the zero (transparent) target, when the controller designed on
        ``tau_L`` alone fails its check on the full plant.

    References
    ----------
    Yu and Zou (2017), Fig. 4, Eq. (9)-(10) and (15)-(16); C. Scherer, P. Gahinet
    and M. Chilali, "Multiobjective output-feedback control via LMI
    optimization", IEEE Trans. Automatic Control 42(7), 896-911, 1997.

    Examples
    --------
    The paper's second case, ``K_d = 0.6 K_s`` with its bounds (Section 4.1):

    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.paper_case("stiffness-0.6").target(p)
    >>> d = design_impedance_controller(p, target, gamma_e=0.033, gamma_u=29.9)
    >>> d.kind, d.stable, d.hinf_norm <= 0.033, d.h2_norm <= 29.9
    ('mixed', True, True, True)
    >>> round(d.metrics.tracking_error_Nm, 3)   # the paper simulates 0.0130 N·m
    0.011
    """
    t0 = time.perf_counter()
    with remembered():   # the error channel alone is solved once, not once per bound tried
        design = _design(params, target, weights=weights, gamma_e=gamma_e, gamma_u=gamma_u,
                         solver=solver, tolerance=tolerance, rate_hz=rate_hz)
    # The wall time of the whole design: the default bounds' searches and the loop-rate
    # refits included, not the last synthesis alone.
    return dataclasses.replace(design, provenance=dataclasses.replace(
        design.provenance, time_s=time.perf_counter() - t0))


def _design(params: SEAParameters, target: ImpedanceTarget, *, weights: Weights | None,
            gamma_e: float | None, gamma_u: float | None, solver: str, tolerance: float,
            rate_hz: float | None) -> ImpedanceDesign:
    """:func:`design_impedance_controller` without its wall time."""
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    if (weights is None and gamma_e is None and gamma_u is None and rate_hz is not None
            and params != PAPER_PLATFORM):
        return _at_the_loop_rate(params, target, finite_float("rate_hz", rate_hz, positive=True),
                                 gamma_e=gamma_e, gamma_u=gamma_u, solver=solver,
                                 tolerance=tolerance)
    gamma_e = None if gamma_e is None else finite_float("gamma_e", gamma_e, positive=True)
    gamma_u = None if gamma_u is None else finite_float("gamma_u", gamma_u, positive=True)
    for name, value in (("gamma_e", gamma_e), ("gamma_u", gamma_u)):
        if value is not None and value > 1e12:
            raise InvalidParameterError(
                f"{name}={value:.3g} is too large to be a bound; leave it out to impose none.")
    if gamma_e is None and gamma_u is None:
        chosen = default_bounds(params, target, weights, solver=solver)
        if chosen.lowest_hinf is None:
            paper = design_impedance_controller(params, target, weights=weights,
                                                gamma_e=chosen.gamma_e, gamma_u=chosen.gamma_u,
                                                solver=solver, tolerance=tolerance,
                                                rate_hz=rate_hz)
            return dataclasses.replace(paper, notes=(f"no bounds given: {chosen.reason}",)
                                       + paper.notes)
        lowest = chosen.lowest_hinf
        fallback: ImpedanceDesign | None = None
        for factor in DEFAULT_BOUND_FACTORS:
            bound = factor * lowest
            try:
                derived = design_impedance_controller(params, target, weights=weights,
                                                      gamma_e=bound, solver=solver,
                                                      tolerance=tolerance, rate_hz=rate_hz)
            except InfeasibleSpecificationError as exc:
                last = exc
                continue
            reason = (f"gamma_e = {factor:g} x the lowest H-infinity norm this actuator and "
                      f"target reach ({lowest:.4g}) = {bound:.4g}; the motor effort's H2 norm "
                      "is minimized under it")
            derived = dataclasses.replace(derived, notes=(f"no bounds given: {reason}",)
                                          + derived.notes)
            if derived.h2_minimized:
                return derived
            # The mixed LMIs failed there and the H2 norm was not minimized: a looser
            # gamma_e may give a controller of moderate motor effort.
            fallback = fallback or derived
        if fallback is not None:
            return fallback
        raise InfeasibleSpecificationError(
            f"no bounds given, and no controller of finite motor-effort H2 norm was found at "
            f"gamma_e up to {DEFAULT_BOUND_FACTORS[-1]:g} x the lowest H-infinity norm reachable "
            f"({lowest:.4g}); give --gamma-e/--gamma-u, or lower the noise and "
            f"disturbance weights W_n, W_d to fit this actuator. Last: {last}",
            quantity="gamma_e", best_achievable=None) from last
    plant = build_impedance_plant(params, target, weights)
    result: SynthesisResult
    try:
        if target.K_d == 0.0 and target.B_d == 0.0 and target.M_d == 0.0:
            result = _design_transparent(plant, gamma_e, gamma_u, solver, tolerance)
        else:
            result = mixed_synthesis(plant, gamma_inf=gamma_e, gamma_2=gamma_u, solver=solver,
                                     tolerance=tolerance)
    except InfeasibleSpecificationError as exc:
        # Speak the paper's names: gamma_e bounds the error channel, gamma_u the control.
        message = _paper_names(str(exc))
        quantity = {"gamma_inf": "gamma_e", "gamma_2": "gamma_u"}.get(exc.quantity, exc.quantity)
        raise InfeasibleSpecificationError(message, quantity=quantity,
                                           best_achievable=exc.best_achievable) from exc
    except SolverError as exc:
        raise SolverError(_paper_names(str(exc))) from exc
    realized = weights if weights is not None else Weights.for_actuator(params, target)
    metrics = design_metrics(result.controller, params=params, target=target, weights=realized)
    return from_synthesis(result, params, target, realized, metrics)


def _at_the_loop_rate(params: SEAParameters, target: ImpedanceTarget, rate_hz: float, *,
                      gamma_e: float | None, gamma_u: float | None, solver: str,
                      tolerance: float) -> ImpedanceDesign:
    """The default weights' design, its W_e bandwidth fitted to the loop rate (see
    :func:`design_impedance_controller`)."""
    from ..lti.discretize import minimum_rate_hz
    from ..model.paper import TABLE_1_WEIGHTS
    from ..model.weights import bandwidth_ratio, scaled_bandwidths

    def design(omega_0: float) -> ImpedanceDesign:
        weights = Weights.for_actuator(
            params, target, **scaled_bandwidths(omega_0 / TABLE_1_WEIGHTS["omega_0"]))
        return design_impedance_controller(params, target, weights=weights, gamma_e=gamma_e,
                                           gamma_u=gamma_u, solver=solver, tolerance=tolerance,
                                           rate_hz=None)

    first_w0 = TABLE_1_WEIGHTS["omega_0"] * bandwidth_ratio(params)
    first = design(first_w0)
    tried = [(first_w0, minimum_rate_hz(first.controller), first)]
    kept, why = first, ""
    if not target.is_stiffness:
        # A damping or inertia target's fastest pole comes from W_phi and the B_d s term,
        # not from W_e's bandwidth: nothing to fit.
        return dataclasses.replace(first, notes=first.notes + (
            f"W_e's bandwidth: Table 1 scaled to this actuator ({first_w0:.4g} rad/s); the "
            f"controller needs a {tried[0][1]:.4g} Hz loop (rate asked {rate_hz:g} Hz; for a "
            "damping or inertia target the bandwidth does not set it)",))
    # The fastest pole grows with the bandwidth as a power (about 1): fitted from the
    # designs so far, at most two more.
    exponent = 1.0
    for _ in range(FIT_DESIGNS):
        w_last, need_last, _d = tried[-1]
        if need_last <= 0:
            break                  # a static controller: no pole to fit
        if len(tried) > 1:
            (w_a, need_a, _), (w_b, need_b, _) = tried[-2], tried[-1]
            if w_a != w_b and need_a > 0 and need_b > 0 and need_a != need_b:
                exponent = min(max(math.log(need_b / need_a) / math.log(w_b / w_a), 0.5), 3.0)
        w0 = w_last * (RATE_FIT * rate_hz / need_last) ** (1.0 / exponent)
        if math.isclose(w0, w_last, rel_tol=0.03):
            break
        try:
            fitted = design(w0)
        except (InfeasibleSpecificationError, SolverError) as exc:
            why = f"; at {w0:.4g} rad/s no design ({type(exc).__name__})"
            break
        need = minimum_rate_hz(fitted.controller)
        tried.append((w0, need, fitted))
        first_runs = tried[0][1] <= rate_hz
        if need <= rate_hz and (not first_runs or (
                len(fitted.metrics.warnings()) <= len(first.metrics.warnings())
                and fitted.metrics.tracking_error_percent
                <= ERROR_GIVEN_FOR_RATE * first.metrics.tracking_error_percent)):
            kept = fitted
            if need >= RATE_FIT * 0.9 * rate_hz:
                break              # close enough to the rate: the widest it runs
    kept_w0, kept_need = next((w, n) for w, n, d in tried if d is kept)
    note = (f"W_e's bandwidth fitted to the {rate_hz:g} Hz loop (the loop-rate rule): Table 1 "
            f"scaled to this actuator, {first_w0:.4g} rad/s, needs {tried[0][1]:.4g} Hz; "
            + ", ".join(f"{w:.4g} rad/s needs {n:.4g} Hz" for w, n, _ in tried[1:])
            + (f"{'; ' if len(tried) > 1 else ''}kept {kept_w0:.4g} rad/s ({kept_need:.4g} Hz)")
            + why)
    return dataclasses.replace(kept, notes=kept.notes + (note,))


def _paper_names(message: str) -> str:
    return message.replace("gamma_inf", "gamma_e").replace("gamma_2", "gamma_u")


def _design_transparent(plant, gamma_e, gamma_u, solver, tolerance) -> SynthesisResult:
    """Zero impedance (the transparent mode): P_d = 0 makes e = -tau_L exactly.

    The two measurements are then the same signal (D_yw loses rank), which the
    synthesis cannot handle; the controller is designed on tau_L alone and
    given a zero gain on e, and its closed loop is verified on the full plant.
    """
    import control

    reduced = GeneralizedPlant(plant.sys[[0, 1, 2], :], plant.n_w, plant.n_u, plant.n_zinf,
                               plant.n_z2, 1)
    res = mixed_synthesis(reduced, gamma_inf=gamma_e, gamma_2=gamma_u, solver=solver,
                          tolerance=tolerance)
    K1 = res.controller
    n = K1.nstates
    K = control.ss(K1.A, np.hstack([np.asarray(K1.B).reshape(n, 1), np.zeros((n, 1))]), K1.C,
                   np.hstack([np.asarray(K1.D).reshape(1, 1), [[0.0]]]),
                   inputs=plant.measurement_names(), outputs=plant.control_names(), name="K")
    cl = closed_loop(plant, K)
    stable = is_stable(cl)
    hinf, h2 = hinf_norm(cl[:plant.n_zinf, :]), h2_norm(cl[plant.n_zinf:, :])
    if not stable or (gamma_e is not None and hinf > gamma_e * (1 + 1e-6)) or (
            gamma_u is not None and h2 > gamma_u * (1 + 1e-6)):
        from ..errors import VerificationError

        raise VerificationError(
            f"the transparent-mode controller failed its check on the full plant (stable "
            f"{stable}, H-infinity {hinf:.6g}, H2 {h2:.6g}).")
    return dataclasses.replace(res, controller=K, closed_loop=cl, hinf_norm=hinf, h2_norm=h2,
                               stable=stable,
                               notes=res.notes + ("zero impedance: e = -tau_L, designed on "
                                                  "tau_L alone (zero gain on e)",))

"""One-call impedance controller design: build the plant, synthesize, verify."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._validation import finite_float
from ..analysis.metrics import design_metrics
from ..errors import InfeasibleSpecificationError, InvalidParameterError, SolverError
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights
from ..synthesis import (
    SynthesisResult,
    closed_loop,
    h2_norm,
    hinf_norm,
    hinf_synthesis,
    is_stable,
    mixed_synthesis,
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
    """Norm bounds chosen for a design when the user gives none, and why."""

    gamma_e: float | None
    gamma_u: float | None
    reason: str
    lowest_hinf: float | None = None
    """When set, the bounds are to be derived: gamma_e = factor x lowest_hinf, the first of
    DEFAULT_BOUND_FACTORS at which a controller is found (``gamma_e`` is then None)."""


def default_bounds(params: SEAParameters, target: ImpedanceTarget,
                   weights: Weights | None = None, *, solver: str = "CLARABEL") -> DefaultBounds:
    """Bounds for a design made without ``gamma_e`` and ``gamma_u``.

    The paper's bounds for its three stiffness cases on its own platform
    (Table 1). For any other actuator or target, ``gamma_e`` is the lowest
    H-infinity norm of the error channel that this actuator, target and
    weights reach (an H-infinity design with the motor-effort channel free)
    is returned as ``lowest_hinf``: the design multiplies it by the first of
    ``DEFAULT_BOUND_FACTORS`` at which a controller is found, and minimizes the
    motor effort's H2 norm under it.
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


def design_impedance_controller(params: SEAParameters, target: ImpedanceTarget, *,
                                weights: Weights | None = None, gamma_e: float | None = None,
                                gamma_u: float | None = None, solver: str = "CLARABEL",
                                tolerance: float = 0.002) -> ImpedanceDesign:
    """Design a mixed H2/H-infinity impedance controller for an SEA.

    Parameters
    ----------
    params : SEAParameters
    target : ImpedanceTarget
    weights : Weights, optional
        Defaults to the paper's Table 1 weights for this actuator and target.
    gamma_e : float, optional
        Bound on ||T_{w, W_e e}||_inf (paper eq. 13). Without it the
        H-infinity norm is minimized under ``gamma_u``.
    gamma_u : float, optional
        Bound on ||T_{w, W_u u}||_2 (paper eq. 14). Without it the H2 norm is
        minimized under ``gamma_e``. With neither, :func:`default_bounds`
        chooses them (the paper's for its cases, else derived from this
        actuator) and the result's notes say which.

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
    """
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
                                                solver=solver, tolerance=tolerance)
            return dataclasses.replace(paper, notes=(f"no bounds given: {chosen.reason}",)
                                       + paper.notes)
        lowest = chosen.lowest_hinf
        fallback: ImpedanceDesign | None = None
        for factor in DEFAULT_BOUND_FACTORS:
            bound = factor * lowest
            try:
                derived = design_impedance_controller(params, target, weights=weights,
                                                      gamma_e=bound, solver=solver,
                                                      tolerance=tolerance)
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

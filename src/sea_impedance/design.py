"""One-call impedance controller design: build the plant, synthesize, verify."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._validation import finite_float
from .errors import InfeasibleSpecificationError, InvalidParameterError, SolverError
from .generalized import GeneralizedPlant, build_impedance_plant
from .metrics import design_metrics
from .parameters import ImpedanceTarget, SEAParameters
from .synthesis import (
    SolverInfo,
    SynthesisResult,
    closed_loop,
    h2_norm,
    hinf_floor,
    hinf_synthesis,
    is_stable,
    mixed_synthesis,
    peak_frequency,
)
from .weights import Weights

__all__ = ["ImpedanceDesign", "design_impedance_controller", "make_design", "default_bounds",
           "DefaultBounds", "DEFAULT_BOUND_FACTORS"]


def _package_version() -> str:
    from . import __version__

    return __version__


@dataclass(frozen=True, eq=False)
class ImpedanceDesign(SynthesisResult):
    """A designed impedance controller with everything it was designed for: one value.

    It is a :class:`SynthesisResult` (controller, asked, certified and
    verified norms, solver information, notes, ``metrics``) that also carries
    the actuator, the target and the weights as realized, so that every later
    stage (simulation, analysis, deployment, reports) takes the design alone
    and nothing is rebuilt from defaults. ``save(path)`` writes it as JSON;
    :func:`sea_impedance.load_design` reads it back exactly.

    Attributes
    ----------
    params : SEAParameters
        The actuator designed for.
    target : ImpedanceTarget
        The desired impedance P_d = M_d s^2 + B_d s + K_d.
    weights : Weights
        The weights of the generalized plant (paper Fig. 4), as realized.
    version : str
        The sea-impedance version that made the design.
    """

    params: SEAParameters = field(kw_only=True)
    target: ImpedanceTarget = field(kw_only=True)
    weights: Weights = field(kw_only=True)
    version: str = field(kw_only=True, default_factory=_package_version)

    @property
    def gamma_e(self) -> float | None:
        """The bound asked on the error channel (paper eq. 13); ``gamma_inf``."""
        return self.gamma_inf

    @property
    def gamma_u(self) -> float | None:
        """The bound asked on the motor-effort channel (paper eq. 14); ``gamma_2``."""
        return self.gamma_2

    def plant(self) -> GeneralizedPlant:
        """The generalized plant of this design (paper eq. 10)."""
        return build_impedance_plant(self.params, self.target, self.weights)

    def save(self, path: str | Path) -> Path:
        """Write the design as JSON (see :mod:`sea_impedance.design_file`); returns the path."""
        from .design_file import save_design

        return save_design(self, path)


def make_design(params: SEAParameters, target: ImpedanceTarget, weights: Weights,
                controller: Any, *, gamma_e: float | None = None, gamma_u: float | None = None,
                certified_hinf: float | None = None, certified_h2: float | None = None,
                solver_name: str = "none", solver_status: str = "given",
                notes: tuple[str, ...] = (),
                stored_norms: tuple[float | None, float | None] | None = None,
                version: str | None = None) -> ImpedanceDesign:
    """An :class:`ImpedanceDesign` of a given controller, verified on its plant.

    The closed loop, its stability, norms and metrics are computed here,
    independently of how the controller was made (a file, a hand-tuned or
    baseline controller). ``stored_norms`` are the verified norms recorded
    with the controller: when the recomputed ones differ, the controller is
    not the one designed, the LMI certificate is dropped and a note says so.
    """
    import control

    K = controller.controller if isinstance(controller, SynthesisResult) else controller
    plant = build_impedance_plant(params, target, weights)
    K = control.ss(K.A, K.B, K.C, K.D, inputs=plant.measurement_names(),
                   outputs=plant.control_names(), name="K")
    cl = closed_loop(plant, K)
    stable = is_stable(cl)
    hinf, w_peak = peak_frequency(cl[:plant.n_zinf, :]) if stable else (np.inf, float("nan"))
    h2 = h2_norm(cl[plant.n_zinf:, :]) if stable else np.inf
    notes = tuple(notes)
    if stored_norms is not None:
        changed = [f"{name} {old:.6g} -> {new:.6g}" for name, old, new in
                   (("H-infinity", stored_norms[0], hinf), ("H2", stored_norms[1], h2))
                   if old is not None and not np.isclose(new, old, rtol=1e-6, atol=0.0)]
        if changed:
            certified_hinf = certified_h2 = None
            notes += ("the controller is not the one designed: its verified norms changed ("
                      + ", ".join(changed) + "); the design's LMI certificate no longer "
                      "applies",)
    for name, bound, value in (("gamma_e", gamma_e, hinf), ("gamma_u", gamma_u, h2)):
        if bound is not None and not value <= bound * (1 + 1e-6):
            notes += (f"the controller does not meet {name}={bound:.6g} (verified "
                      f"{value:.6g})",)
    b = plant.blocks()
    floor = hinf_floor(b.D11, b.D12, b.Dyw)
    metrics = design_metrics(params, target, weights, K)
    return ImpedanceDesign(
        controller=K, closed_loop=cl, method="mixed", gamma_inf=gamma_e, gamma_2=gamma_u,
        certified_hinf=certified_hinf, certified_h2=certified_h2, hinf_norm=float(hinf),
        h2_norm=float(h2), stable=stable, hinf_floor=float(floor),
        solver_info=SolverInfo(name=solver_name, status=solver_status, iterations=0, time=0.0),
        peak_frequency=w_peak, notes=notes, metrics=metrics, params=params, target=target,
        weights=weights, version=version or _package_version())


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
    from .paper import paper_bounds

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
        (:func:`sea_impedance.metrics.design_metrics` on the paper's hand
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
            if not any("H2 norm finite but not minimized" in n for n in derived.notes):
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
    realized = weights if weights is not None else Weights.paper(params, target)
    metrics = design_metrics(params, target, realized, result.controller)
    base = {f.name: getattr(result, f.name) for f in dataclasses.fields(SynthesisResult)}
    return ImpedanceDesign(**dict(base, metrics=metrics), params=params, target=target,
                           weights=realized)


def _paper_names(message: str) -> str:
    return message.replace("gamma_inf", "gamma_e").replace("gamma_2", "gamma_u")


def _design_transparent(plant, gamma_e, gamma_u, solver, tolerance) -> SynthesisResult:
    """Zero impedance (the transparent mode): P_d = 0 makes e = -tau_L exactly.

    The two measurements are then the same signal (D_yw loses rank), which the
    synthesis cannot handle; the controller is designed on tau_L alone and
    given a zero gain on e, and its closed loop is verified on the full plant.
    """
    import control
    import numpy as np

    from .generalized import GeneralizedPlant
    from .synthesis import closed_loop, h2_norm, hinf_norm, is_stable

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
        from .errors import VerificationError

        raise VerificationError(
            f"the transparent-mode controller failed its check on the full plant (stable "
            f"{stable}, H-infinity {hinf:.6g}, H2 {h2:.6g}).")
    return dataclasses.replace(res, controller=K, closed_loop=cl, hinf_norm=hinf, h2_norm=h2,
                               stable=stable,
                               notes=res.notes + ("zero impedance: e = -tau_L, designed on "
                                                  "tau_L alone (zero gain on e)",))

"""The design value (:class:`ImpedanceDesign`): one type for every kind of controller.

A design is composed of its parts: the actuator, the target, the weights as
realized, the request, the controller, its :class:`Verification` on the
generalized plant (paper eq. 10) and its :class:`Provenance` (how it was made:
kind, optimizer, bounds, certificates, time), plus its metrics.
:func:`make_design` makes one of any controller and verifies it there,
independently of how it was made; :func:`from_synthesis` of a mixed synthesis
result. The design is written here (:func:`save_design`, schema
``sea-impedance/design`` version 1: plain JSON, floats by their shortest
round-trip ``repr``, so matrices and weights read back bit for bit); it is read,
checked and verified again by :mod:`sea_impedance.design.file`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.metrics import DesignMetrics, design_metrics
from ..lti import poles
from ..lti.discretize import fastest_pole
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from ..synthesis import (
    SolverInfo,
    SynthesisResult,
    closed_loop,
    h2_norm,
    hinf_floor,
    is_stable,
    peak_frequency,
)
from ..version import __version__
from .impedance_plant import GeneralizedPlant, build_impedance_plant
from .provenance import DesignKind, Provenance, Verification

if TYPE_CHECKING:
    import control

    from .provenance import SpecDesignInfo

__all__ = ["ImpedanceDesign", "Verification", "Provenance", "DesignKind", "make_design",
           "from_synthesis", "verify_on_plant", "SCHEMA", "SCHEMA_VERSION", "design_to_dict",
           "design_json", "save_design"]

@dataclass(frozen=True, eq=False)
class ImpedanceDesign:
    """A designed impedance controller with everything it was designed for: one value.

    The same type for every kind of controller (a mixed H2/H-infinity design, a
    specification design, a baseline, a tuned baseline or a given controller):
    the actuator, the target, the weights as realized, the request, the
    controller, its verification on the generalized plant, its provenance and
    its metrics. Every later stage (simulation, analysis, deployment, reports)
    takes the design alone and nothing is rebuilt from defaults. ``save(path)``
    writes it as JSON; :func:`sea_impedance.load_design` reads it back exactly.
    The fields of a synthesis result (``hinf_norm``, ``gamma_e``, ``solver_info``,
    ``closed_loop``, ...) are read-only properties over these parts.

    Attributes
    ----------
    params : SEAParameters
        The actuator designed for.
    target : ImpedanceTarget
        The desired impedance P_d = M_d s^2 + B_d s + K_d.
    weights : Weights
        The weights of the generalized plant (paper Fig. 4), as realized.
    controller : control.StateSpace
        ``[tau_L, e] -> omega_d`` (paper Fig. 4's K).
    verification : Verification
        The closed loop on the generalized plant: stability and both norms,
        computed here, independently of the optimizer.
    provenance : Provenance
        How the controller was made (kind, optimizer, bounds, certificates, time).
    metrics : DesignMetrics
        The design's quality in physical units (tracking error, worst error in the
        band, peak velocity command, relaxed-passivity margin; the robust figures of
        a specification design).
    spec : ImpedanceSpec or None
        The specification a specification design (or a tuned baseline) was made for.
    notes : tuple of str
        What a reader should know (the defaults chosen, a truncation, a changed file).

    See Also
    --------
    make_design : the design of a given controller.
    sea_impedance.design_impedance_controller : the mixed H2/H-infinity design.
    sea_impedance.design_for_spec : the specification design.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> d = si.make_design(p, target, weights, cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> d.kind, d.stable, d.controller.nstates
    ('given', True, 2)
    >>> round(d.metrics.tracking_error_Nm, 4)
    0.0103
    """

    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights
    controller: control.StateSpace
    verification: Verification
    provenance: Provenance
    metrics: DesignMetrics
    spec: ImpedanceSpec | None = None
    notes: tuple[str, ...] = ()

    # The fields of a synthesis result, as read-only views of the parts.
    @property
    def closed_loop(self) -> control.StateSpace:
        """From w to [z_inf; z_2]: ``verification.closed_loop``."""
        return self.verification.closed_loop

    @property
    def stable(self) -> bool:
        """Closed-loop stability on the generalized plant."""
        return self.verification.stable

    @property
    def hinf_norm(self) -> float:
        """The verified H-infinity norm of the error channel."""
        return self.verification.hinf_norm

    @property
    def h2_norm(self) -> float:
        """The verified H2 norm of the motor-effort channel."""
        return self.verification.h2_norm

    @property
    def peak_frequency(self) -> float:
        """Where the H-infinity norm is reached, rad/s."""
        return self.verification.peak_frequency

    @property
    def hinf_floor(self) -> float:
        """The H-infinity floor from the plant's feedthrough."""
        return self.verification.hinf_floor

    @property
    def gamma_e(self) -> float | None:
        """The bound asked on the error channel (paper Eq. (15))."""
        return self.provenance.gamma_e

    @property
    def gamma_u(self) -> float | None:
        """The bound asked on the motor-effort channel (paper Eq. (16))."""
        return self.provenance.gamma_u

    @property
    def gamma_inf(self) -> float | None:
        """``gamma_e``, by the generic synthesis's name."""
        return self.provenance.gamma_e

    @property
    def gamma_2(self) -> float | None:
        """``gamma_u``, by the generic synthesis's name."""
        return self.provenance.gamma_u

    @property
    def certified_hinf(self) -> float | None:
        """The H-infinity bound the LMIs certify, or None."""
        return self.provenance.certified_hinf

    @property
    def certified_h2(self) -> float | None:
        """The H2 bound the LMIs certify, or None."""
        return self.provenance.certified_h2

    @property
    def solver_info(self) -> SolverInfo:
        """The optimizer's record: ``provenance.solver``."""
        return self.provenance.solver

    @property
    def h2_minimized(self) -> bool:
        """False when the H2 norm was not minimized."""
        return self.provenance.h2_minimized

    @property
    def controller_changed(self) -> bool:
        """The controller is not the one designed (an edited file)."""
        return self.provenance.controller_changed

    @property
    def spec_info(self) -> SpecDesignInfo | None:
        """How a specification design went, or None."""
        return self.provenance.spec_info

    @property
    def version(self) -> str:
        """The sea-impedance version that made the design."""
        return self.provenance.version

    @property
    def kind(self) -> DesignKind:
        """How the controller was made: ``provenance.kind``."""
        return self.provenance.kind

    @property
    def method(self) -> str:
        """``"mixed"`` for a mixed H2/H-infinity design, else the design's kind."""
        return self.provenance.kind

    @property
    def controller_poles(self) -> np.ndarray:
        """The controller's poles, rad/s."""
        return poles(self.controller)

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """The poles of the closed loop on the generalized plant."""
        return poles(self.closed_loop)

    def plant(self) -> GeneralizedPlant:
        """The generalized plant of this design (paper eq. 10).

        Returns
        -------
        GeneralizedPlant
            ``build_impedance_plant(params, target, weights)``: inputs
            ``[phi_L, d, n, omega_d]``, outputs ``[z_e, z_u, tau_L, e]``.
        """
        return build_impedance_plant(self.params, self.target, self.weights)

    def save(self, path: str | Path) -> Path:
        """Write the design as JSON (:func:`save_design`).

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write (its folders are created); overwritten if it exists.

        Returns
        -------
        pathlib.Path
            ``path``.
        """
        return save_design(self, path)

    def summary(self) -> str:
        """A short account: how it was made, what it was asked and certified, what holds.

        Returns
        -------
        str
            Lines: the provenance; for a mixed design the bounds asked, certified
            and verified and the H-infinity floor, else the closed loop's
            stability on the generalized plant; the controller's order and fastest
            pole (rad/s); the notes; the metrics' summary.
        """
        def fmt(x: float | None) -> str:
            return "-" if x is None else f"{x:.6g}"
        p, v = self.provenance, self.verification
        lines = [p.describe()]
        if p.kind == "mixed":
            lines += [f"  asked:     gamma_e={fmt(p.gamma_e)}  gamma_u={fmt(p.gamma_u)}",
                      f"  certified: hinf<={fmt(p.certified_hinf)}  h2<={fmt(p.certified_h2)}"]
            if p.solver.status != "optimal":
                lines.append(f"  note: status {p.solver.status}: the solver stopped short of "
                             "its accuracy target, so the certified bounds are approximate; "
                             "the verified norms below are independent of it.")
            lines += [f"  verified:  hinf={v.hinf_norm:.6g}  h2={v.h2_norm:.6g}  "
                      f"stable={v.stable}",
                      f"  H-infinity floor from feedthrough: {v.hinf_floor:.6g}"]
        else:
            # The weighted norms are the mixed design's objective, not this controller's: only
            # the stability of its loop on the generalized plant is reported here.
            lines.append(f"  closed loop on the generalized plant: stable={v.stable}")
        lines.append(f"  controller order {self.controller.nstates}, fastest pole "
                     f"{fastest_pole(self.controller):.4g} rad/s")
        lines += [f"  note: {note}" for note in self.notes]
        lines.append(self.metrics.summary())
        return "\n".join(lines)


def verify_on_plant(params: SEAParameters, target: ImpedanceTarget, weights: Weights,
                    controller: control.StateSpace) -> tuple[control.StateSpace, Verification]:
    """The controller with the plant's port names, and its :class:`Verification`.

    The closed loop on :func:`~sea_impedance.build_impedance_plant`'s plant, its
    stability from the eigenvalues, the H-infinity norm of the error channel and
    the H2 norm of the motor-effort channel (both inf when unstable), computed
    independently of how the controller was made.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights
        The weights of the generalized plant.
    controller : control.StateSpace
        The controller ``[tau_L, e] -> omega_d``.

    Returns
    -------
    K : control.StateSpace
        The controller with inputs ``["tau_L", "e"]``, output ``["omega_d"]``,
        named ``"K"``.
    verification : Verification
        The closed loop from ``w`` to ``[z_e; z_u]`` and its figures.

    Raises
    ------
    InvalidParameterError
        From :func:`~sea_impedance.build_impedance_plant`: arguments of the wrong
        type.

    References
    ----------
    Yu and Zou (2017), Eq. (9)-(10) and (13)-(14).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> K, v = verify_on_plant(p, target, weights, cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> K.input_labels, v.stable, round(v.hinf_norm, 4)
    (['tau_L', 'e'], True, 0.0384)
    """
    import control

    plant = build_impedance_plant(params, target, weights)
    K = control.ss(controller.A, controller.B, controller.C, controller.D,
                   inputs=plant.measurement_names(), outputs=plant.control_names(), name="K")
    cl = closed_loop(plant, K)
    stable = is_stable(cl)
    hinf, w_peak = peak_frequency(cl[:plant.n_zinf, :]) if stable else (np.inf, float("nan"))
    h2 = h2_norm(cl[plant.n_zinf:, :]) if stable else np.inf
    b = plant.blocks()
    floor = hinf_floor(b.Dinf_w, b.Dinf_u, b.Dyw)
    return K, Verification(closed_loop=cl, stable=stable, hinf_norm=float(hinf),
                           h2_norm=float(h2), peak_frequency=float(w_peak),
                           hinf_floor=float(floor))


def make_design(params: SEAParameters, target: ImpedanceTarget, weights: Weights,
                controller: control.StateSpace | SynthesisResult | ImpedanceDesign, *,
                kind: DesignKind = "given", gamma_e: float | None = None,
                gamma_u: float | None = None, certified_hinf: float | None = None,
                certified_h2: float | None = None, solver: SolverInfo | None = None,
                solver_name: str = "none", solver_status: str = "given",
                time_s: float = float("nan"), notes: tuple[str, ...] = (),
                stored_norms: tuple[float | None, float | None] | None = None,
                version: str | None = None) -> ImpedanceDesign:
    """An :class:`ImpedanceDesign` of a given controller, verified on its plant.

    The closed loop, its stability, norms and metrics are computed here,
    independently of how the controller was made (a file, a hand-tuned or
    baseline controller). ``stored_norms`` are the verified norms recorded
    with the controller: when the recomputed ones differ, the controller is
    not the one designed, the LMI certificate is dropped and a note says so.
    A bound ``gamma_e`` or ``gamma_u`` the controller does not meet is noted.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights
        The weights of the generalized plant (only ``W_phi`` shapes the loop).
    controller : control.StateSpace, SynthesisResult or ImpedanceDesign
        The controller ``[tau_L, e] -> omega_d``, or a value carrying one.
    kind : {"given", "mixed", "spec", "baseline", "tuned"}, optional
        How it was made (:data:`DesignKind`); default ``"given"``.
    gamma_e : float, optional
        The bound asked on the error channel's H-infinity norm (paper Eq. (15)).
    gamma_u : float, optional
        The bound asked on the motor-effort channel's H2 norm (paper Eq. (16)).
    certified_hinf : float, optional
        The H-infinity bound an LMI solution certifies.
    certified_h2 : float, optional
        The H2 bound an LMI solution certifies.
    solver : SolverInfo, optional
        The optimizer's record; default one made of ``solver_name`` and
        ``solver_status``.
    solver_name : str, optional
        Default ``"none"``.
    solver_status : str, optional
        Default ``"given"``.
    time_s : float, optional
        The design's wall time, s; default nan (unknown).
    notes : tuple of str, optional
        Notes kept with the design (others are added here).
    stored_norms : tuple of (float or None, float or None), optional
        The verified ``(H-infinity, H2)`` norms recorded with the controller (a
        design file); compared to the recomputed ones at a relative 1e-6.
    version : str, optional
        The sea-impedance version that made it; default this one.

    Returns
    -------
    ImpedanceDesign
        Verified on its generalized plant, with :func:`~sea_impedance.design_metrics`
        at the paper's hand motion (2 rad at 2 Hz).

    Raises
    ------
    InvalidParameterError
        Arguments of the wrong type (:func:`~sea_impedance.build_impedance_plant`),
        an unknown ``kind``.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    >>> d = make_design(p, target, weights, K, kind="baseline", gamma_e=0.03)
    >>> d.provenance.describe()
    "baseline controller (its rule's gains)"
    >>> d.notes
    ('the controller does not meet gamma_e=0.03 (verified 0.038389)',)
    """
    K = controller.controller if isinstance(controller, SynthesisResult | ImpedanceDesign) \
        else controller
    K, verification = verify_on_plant(params, target, weights, K)
    hinf, h2 = verification.hinf_norm, verification.h2_norm
    notes = tuple(notes)
    controller_changed = False
    if stored_norms is not None:
        changed = [f"{name} {old:.6g} -> {new:.6g}" for name, old, new in
                   (("H-infinity", stored_norms[0], hinf), ("H2", stored_norms[1], h2))
                   if old is not None and not np.isclose(new, old, rtol=1e-6, atol=0.0)]
        if changed:
            controller_changed = True
            certified_hinf = certified_h2 = None
            notes += ("the controller is not the one designed: its verified norms changed ("
                      + ", ".join(changed) + "); the design's LMI certificate no longer "
                      "applies",)
    for name, bound, value in (("gamma_e", gamma_e, hinf), ("gamma_u", gamma_u, h2)):
        if bound is not None and not value <= bound * (1 + 1e-6):
            notes += (f"the controller does not meet {name}={bound:.6g} (verified "
                      f"{value:.6g})",)
    provenance = Provenance(
        kind=kind, solver=solver or SolverInfo(name=solver_name, status=solver_status,
                                               iterations=0, time=0.0),
        gamma_e=gamma_e, gamma_u=gamma_u, certified_hinf=certified_hinf,
        certified_h2=certified_h2, time_s=time_s, controller_changed=controller_changed,
        version=version or __version__)
    metrics = design_metrics(K, params=params, target=target, weights=weights)
    return ImpedanceDesign(params=params, target=target, weights=weights, controller=K,
                           verification=verification, provenance=provenance, metrics=metrics,
                           notes=notes)


def from_synthesis(result: SynthesisResult, params: SEAParameters, target: ImpedanceTarget,
                   weights: Weights, metrics: DesignMetrics) -> ImpedanceDesign:
    """The design of a mixed synthesis result: its verification and certificates as they are.

    Nothing is recomputed: the result's closed loop, norms, certificates and
    solver record become the design's :class:`Verification` and
    :class:`Provenance` (kind ``"mixed"``).

    Parameters
    ----------
    result : SynthesisResult
        The mixed synthesis on ``build_impedance_plant(params, target, weights)``.
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights
        The weights the plant was built with.
    metrics : DesignMetrics
        The controller's metrics (:func:`~sea_impedance.design_metrics`).

    Returns
    -------
    ImpedanceDesign
        With the result's notes.

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> res = si.mixed_synthesis(si.build_impedance_plant(p, target, weights),
    ...                          gamma_inf=0.033, gamma_2=29.9)
    >>> metrics = si.design_metrics(res.controller, params=p, target=target, weights=weights)
    >>> d = from_synthesis(res, p, target, weights, metrics)
    >>> d.kind, d.certified_hinf, d.hinf_norm <= 0.033
    ('mixed', 0.033, True)
    """
    verification = Verification(closed_loop=result.closed_loop, stable=result.stable,
                                hinf_norm=result.hinf_norm, h2_norm=result.h2_norm,
                                peak_frequency=result.peak_frequency,
                                hinf_floor=result.hinf_floor)
    provenance = Provenance(kind="mixed", solver=result.solver_info, gamma_e=result.gamma_inf,
                            gamma_u=result.gamma_2, certified_hinf=result.certified_hinf,
                            certified_h2=result.certified_h2,
                            h2_minimized=result.h2_minimized, time_s=result.solver_info.time)
    return ImpedanceDesign(params=params, target=target, weights=weights,
                           controller=result.controller, verification=verification,
                           provenance=provenance, metrics=metrics, notes=result.notes)


# -- the design file's writer (its reader, which verifies again, is design/file.py) ----------

SCHEMA = "sea-impedance/design"
SCHEMA_VERSION = 1
_WEIGHTS = ("W_e", "W_u", "W_d", "W_n", "W_phi")
_PORTS = {"inputs": ["tau_L", "e"], "outputs": ["omega_d"]}


def _matrices(sys: control.StateSpace) -> dict[str, Any]:
    return {name: np.asarray(getattr(sys, name), dtype=float).tolist() for name in "ABCD"}


def design_to_dict(design: ImpedanceDesign) -> dict[str, Any]:
    """The JSON-ready content of a design file (schema ``sea-impedance/design``, version 1).

    Parameters
    ----------
    design : ImpedanceDesign
        The design.

    Returns
    -------
    dict of str to object
        Numbers, strings, lists and dicts only: the schema, the package version,
        the actuator, target, weights' and controller's matrices, bounds,
        certified and verified norms (None where infinite), solver record,
        provenance, notes, metrics and specification.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> d = si.make_design(p, target, weights, cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> data = design_to_dict(d)
    >>> data["schema"], data["controller"]["inputs"], data["verified"]["h2"]
    ('sea-impedance/design', ['tau_L', 'e'], None)
    """
    info = design.solver_info
    return {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "package_version": design.version,
        "params": design.params.to_dict(),
        "target": design.target.to_dict(),
        "weights": {name: _matrices(getattr(design.weights, name)) for name in _WEIGHTS},
        "bounds": {"gamma_e": design.gamma_inf, "gamma_u": design.gamma_2},
        "certified": {"hinf": design.certified_hinf, "h2": design.certified_h2},
        "verified": {"hinf": _finite(design.hinf_norm), "h2": _finite(design.h2_norm),
                     "stable": bool(design.stable)},
        "hinf_floor": design.hinf_floor,
        "solver": {"name": info.name, "status": info.status, "iterations": info.iterations,
                   "time_s": info.time,
                   "stages": [dataclasses.asdict(stage) for stage in info.stages]},
        "provenance": {"kind": design.provenance.kind,
                       "time_s": _finite(design.provenance.time_s),
                       "h2_minimized": design.provenance.h2_minimized},
        "notes": list(design.notes),
        "metrics": design.metrics.to_dict() if design.metrics is not None else None,
        "spec": design.spec.to_dict() if design.spec is not None else None,
        "controller": dict(_matrices(design.controller), **_PORTS),
    }


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def design_json(design: ImpedanceDesign) -> str:
    """The text :func:`save_design` writes: the design as JSON (schema version 1).

    Parameters
    ----------
    design : ImpedanceDesign
        The design.

    Returns
    -------
    str
        :func:`design_to_dict` as indented JSON, floats by their shortest
        round-trip ``repr``, ending in a newline.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> d = si.make_design(p, target, weights, cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> for line in design_json(d).splitlines()[:3]:
    ...     print(line)
    {
     "schema": "sea-impedance/design",
     "schema_version": 1,
    """
    return json.dumps(design_to_dict(design), indent=1, allow_nan=False) + "\n"


def save_design(design: ImpedanceDesign, path: str | Path) -> Path:
    """Write ``design`` to ``path`` as JSON (schema version 1).

    Parameters
    ----------
    design : ImpedanceDesign
        The design.
    path : str or pathlib.Path
        The file to write; its folders are created, an existing file is
        overwritten.

    Returns
    -------
    pathlib.Path
        ``path``.

    See Also
    --------
    sea_impedance.load_design : reads it back, checked and verified again.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> weights = si.Weights.for_actuator(p, target)
    >>> d = si.make_design(p, target, weights, cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = save_design(d, Path(tmp) / "designs" / "cascade.json")
    ...     si.load_design(path).kind
    'given'
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(design_json(design), encoding="utf-8")
    return out

"""The design value (:class:`ImpedanceDesign`) and its file: plain JSON, read back exactly.

An :class:`ImpedanceDesign` is what every stage after the synthesis takes;
:func:`make_design` makes one of any controller, verified on its plant.
The file format is schema ``sea-impedance/design``, version 1.

Nothing in a design file is executed or unpickled: it holds numbers, strings
and lists only. Floats are written by Python's shortest round-trip ``repr``,
so the controller matrices and the realized weights are read back bit for
bit. On loading, the file is checked for consistency (schema and version,
ports, matrix shapes, finite entries, the physical parameters' own checks)
and the controller is verified again on the plant rebuilt from the file:
closed-loop stability, norms and metrics are recomputed, so a controller
edited by hand changes every result downstream, and the certificate of the
original design is dropped when the controller is no longer the one designed.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.metrics import design_metrics
from ..errors import InvalidParameterError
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

if TYPE_CHECKING:
    import control

__all__ = ["ImpedanceDesign", "make_design", "SCHEMA", "SCHEMA_VERSION", "design_to_dict",
           "save_design", "load_design", "design_from_dict"]

SCHEMA = "sea-impedance/design"
SCHEMA_VERSION = 1
_WEIGHTS = ("W_e", "W_u", "W_d", "W_n", "W_phi")
_PORTS = {"inputs": ["tau_L", "e"], "outputs": ["omega_d"]}


def _package_version() -> str:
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
    spec : ImpedanceSpec or None
        The specification of a design made by
        :func:`~sea_impedance.design_for_spec` (None for a gamma design).
    spec_info : SpecDesignInfo or None
        How that design went (not saved: the parameters chosen, the
        verification report, the time).
    """

    params: SEAParameters = field(kw_only=True)
    target: ImpedanceTarget = field(kw_only=True)
    weights: Weights = field(kw_only=True)
    version: str = field(kw_only=True, default_factory=_package_version)
    spec: ImpedanceSpec | None = field(kw_only=True, default=None)
    spec_info: Any = field(kw_only=True, default=None, compare=False)
    controller_changed: bool = field(kw_only=True, default=False)
    """True when the controller's verified norms differ from those stored with it (a design
    file whose controller was edited): its LMI certificate no longer applies."""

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
        """Write the design as JSON (see :func:`save_design`); returns the path."""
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
    b = plant.blocks()
    floor = hinf_floor(b.Dinf_w, b.Dinf_u, b.Dyw)
    metrics = design_metrics(K, params=params, target=target, weights=weights)
    return ImpedanceDesign(
        controller=K, closed_loop=cl, method="mixed", gamma_inf=gamma_e, gamma_2=gamma_u,
        certified_hinf=certified_hinf, certified_h2=certified_h2, hinf_norm=float(hinf),
        h2_norm=float(h2), stable=stable, hinf_floor=float(floor),
        solver_info=SolverInfo(name=solver_name, status=solver_status, iterations=0, time=0.0),
        peak_frequency=w_peak, notes=notes, metrics=metrics, params=params, target=target,
        weights=weights, version=version or _package_version(),
        controller_changed=controller_changed)



def _matrices(sys: control.StateSpace) -> dict[str, Any]:
    return {name: np.asarray(getattr(sys, name), dtype=float).tolist() for name in "ABCD"}


def design_to_dict(design: ImpedanceDesign) -> dict[str, Any]:
    """The JSON-ready content of a design file."""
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
                   "time_s": info.time},
        "notes": list(design.notes),
        "metrics": design.metrics.to_dict() if design.metrics is not None else None,
        "spec": design.spec.to_dict() if design.spec is not None else None,
        "controller": dict(_matrices(design.controller), **_PORTS),
    }


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def design_json(design: ImpedanceDesign) -> str:
    """The text :func:`save_design` writes: the design as JSON (schema version 1)."""
    return json.dumps(design_to_dict(design), indent=1, allow_nan=False) + "\n"


def save_design(design: ImpedanceDesign, path: str | Path) -> Path:
    """Write ``design`` to ``path`` as JSON (schema version 1); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(design_json(design), encoding="utf-8")
    return out


def load_design(path: str | Path) -> ImpedanceDesign:
    """Read a design file written by :func:`save_design` (or ``sea-impedance design --out``).

    Raises
    ------
    InvalidParameterError
        When the file is not a design file of this schema version, or is
        inconsistent: missing fields, ports that are not ``[tau_L, e] ->
        omega_d``, matrices of the wrong shape, non-finite entries, or
        parameters that fail their own checks. The message names the field.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidParameterError(f"design file {str(p)!r} does not exist.") from None
    except UnicodeDecodeError:
        raise InvalidParameterError(f"design file {str(p)!r} is not UTF-8 text.") from None
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise InvalidParameterError(f"design file {str(p)!r} is not valid JSON ({exc}).") from None
    return design_from_dict(data, source=str(p))


def _no_constant(name: str) -> None:
    raise InvalidParameterError(f"the design file holds {name}; every number must be finite.")


def _field(data: Any, key: str, where: str) -> Any:
    if not isinstance(data, dict) or key not in data:
        raise InvalidParameterError(f"{where}: the field {key!r} is missing.")
    return data[key]


def _matrix(value: Any, shape: tuple[int | None, int | None], where: str) -> np.ndarray:
    """A finite real matrix of the given shape (None: any size along that axis)."""
    try:
        M = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{where} is not a matrix of numbers.") from None
    if M.ndim == 1 and M.size == 0:
        M = M.reshape(0, 0)
    if M.ndim != 2:
        raise InvalidParameterError(f"{where} must be a matrix (a list of rows), got "
                                    f"{M.ndim} dimension(s).")
    for axis, want in enumerate(shape):
        if want is not None and M.shape[axis] != want:
            raise InvalidParameterError(
                f"{where} has shape {M.shape[0]}x{M.shape[1]}; expected "
                f"{'x'.join('n' if s is None else str(s) for s in shape)} "
                f"({'rows' if axis == 0 else 'columns'} do not match).")
    if not np.all(np.isfinite(M)):
        raise InvalidParameterError(f"{where} has non-finite entries; every entry must be finite.")
    return M


def _statespace(value: Any, n_in: int, n_out: int, where: str) -> control.StateSpace:
    import control

    A = _matrix(_field(value, "A", where), (None, None), f"{where}.A")
    n = A.shape[0]
    if A.shape[1] != n:
        raise InvalidParameterError(f"{where}.A must be square, got {A.shape[0]}x{A.shape[1]}.")
    B = _matrix(_field(value, "B", where), (n, n_in), f"{where}.B") if n else np.zeros((0, n_in))
    C = _matrix(_field(value, "C", where), (n_out, n), f"{where}.C") if n else np.zeros((n_out, 0))
    D = _matrix(_field(value, "D", where), (n_out, n_in), f"{where}.D")
    return control.ss(A, B, C, D)


def design_from_dict(data: Any, *, source: str = "the design") -> ImpedanceDesign:
    """The design held by the content of a design file (see :func:`load_design`)."""
    schema = _field(data, "schema", source)
    if schema != SCHEMA:
        raise InvalidParameterError(f"{source} is not a sea-impedance design file (schema "
                                    f"{schema!r}, expected {SCHEMA!r}).")
    version = _field(data, "schema_version", source)
    if version != SCHEMA_VERSION:
        raise InvalidParameterError(
            f"{source} has design schema version {version!r}; this sea-impedance "
            f"({__version__}) reads version {SCHEMA_VERSION}. Design it again with this version.")
    try:
        params = SEAParameters(**_field(data, "params", source))
        target = ImpedanceTarget(**_field(data, "target", source))
    except TypeError as exc:
        raise InvalidParameterError(f"{source}: params or target has unknown fields ({exc}).") \
            from None
    weights_data = _field(data, "weights", source)
    weights = Weights(**{name: _statespace(_field(weights_data, name, f"{source}: weights"),
                                           1, 1, f"{source}: weights.{name}")
                         for name in _WEIGHTS})
    ctrl = _field(data, "controller", source)
    for key, want in _PORTS.items():
        if _field(ctrl, key, f"{source}: controller") != want:
            raise InvalidParameterError(
                f"{source}: the controller's {key} are {ctrl[key]!r}; an impedance controller "
                f"maps {_PORTS['inputs']} to {_PORTS['outputs']}.")
    K = _statespace(ctrl, 2, 1, f"{source}: controller")
    bounds = _field(data, "bounds", source)
    certified = _field(data, "certified", source)
    solver = _field(data, "solver", source)
    stored = _field(data, "verified", source)
    notes = tuple(str(n) for n in _field(data, "notes", source))
    spec = _spec(data, source)
    design = make_design(params, target, weights, K,
                       gamma_e=_optional(bounds, "gamma_e", source),
                       gamma_u=_optional(bounds, "gamma_u", source),
                       certified_hinf=_optional(certified, "hinf", source),
                       certified_h2=_optional(certified, "h2", source),
                       solver_name=str(_field(solver, "name", source)),
                       solver_status=str(_field(solver, "status", source)),
                       notes=notes,
                       stored_norms=(_optional(stored, "hinf", source),
                                     _optional(stored, "h2", source)),
                       version=str(_field(data, "package_version", source)))
    if spec is None:
        return design
    # The robust figures are recorded, not recomputed (seconds per model): kept only while the
    # controller is the one they were computed for.
    robust = (_field(data, "metrics", source) or {}).get("robust")
    unchanged = not design.controller_changed
    metrics = design.metrics
    if robust is not None and unchanged and metrics is not None:
        metrics = dataclasses.replace(metrics, robust=dict(robust))
    elif robust is not None:
        design = dataclasses.replace(design, notes=design.notes + (
            "the recorded robust check no longer applies (the controller changed); run "
            "robust_analysis again",))
    return dataclasses.replace(design, spec=spec, metrics=metrics)


def _spec(data: Any, source: str) -> ImpedanceSpec | None:
    value = data.get("spec") if isinstance(data, dict) else None
    if value is None:
        return None
    if not isinstance(value, dict):
        raise InvalidParameterError(f"{source}: spec must be a table of ImpedanceSpec fields.")
    try:
        return ImpedanceSpec.from_dict(value)
    except TypeError as exc:
        raise InvalidParameterError(f"{source}: spec is not an ImpedanceSpec ({exc}).") from None


def _optional(data: Any, key: str, where: str) -> float | None:
    value = _field(data, key, where)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidParameterError(f"{where}: {key} must be a finite number or null, got "
                                    f"{value!r}.")
    return float(value)

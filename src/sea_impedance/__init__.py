"""sea-impedance: mixed H2/H-infinity impedance control of series elastic actuators.

The public API, following the data flow parameters -> plant -> weights ->
generalized plant -> synthesis -> simulation and analysis. Deployment
(discretization, runtime controller, C export, hardware stand-in) lives in
``sea_impedance.deploy``; figures and the HTML report in ``sea_impedance.report``.

The names are imported from their modules on first use (PEP 562), so that
``import sea_impedance`` and the command line's ``--help`` do not load
python-control, cvxpy, scipy and matplotlib until something needs them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import _compat

_compat.install()

if TYPE_CHECKING:
    from .analysis.coupling import (
        HUMAN_LIMB_RANGES,
        CoupledStabilityReport,
        HumanLimb,
        LimbImpedanceRange,
        coupled_stability,
        human_limb_range,
    )
    from .analysis.envelope import ImpedanceEnvelope, impedance_envelope
    from .analysis.frequency import (
        PassivityReport,
        closed_loop_poles,
        impedance_response,
        passivity,
        sensitivity_response,
    )
    from .analysis.limits import tracking_error_bound
    from .analysis.metrics import DesignMetrics, design_metrics
    from .analysis.robust import RobustReport, loop_rate_needed, robust_analysis
    from .analysis.simulation import SimulationResult, simulate
    from .design.diagnostics import FloorReport, feedthrough_floor, roll_off_error_weight
    from .design.file import load_design, save_design
    from .design.impedance_plant import GeneralizedPlant, build_impedance_plant
    from .design.mixed import DefaultBounds, default_bounds, design_impedance_controller
    from .design.spec import design_for_spec
    from .design.value import ImpedanceDesign, Provenance, Verification, make_design
    from .errors import (
        AssumptionError,
        DimensionError,
        DiscretizationError,
        InfeasibleSpecificationError,
        InvalidParameterError,
        SeaImpedanceError,
        SolverError,
        VerificationError,
        WeightError,
    )
    from .loop import closed_loop_physical
    from .model.motion import Chirp, Multisine, RecordedMotion, Scenario, Sinusoid
    from .model.paper import PAPER_CASES, PaperCase, paper_case
    from .model.parameters import PAPER_PLATFORM, ImpedanceTarget, SEAParameters
    from .model.plant import G1, G2, sea_state_space
    from .model.reference import desired_torque_filter
    from .model.spec import ImpedanceSpec, ParameterUncertainty
    from .model.weights import Weights, lowpass, makeweight, performance_weight
    from .report.plots import plot_impedance, plot_impedance_envelope, plot_sensitivity, plot_simulation
    from .synthesis import (
        SynthesisResult,
        closed_loop,
        h2_norm,
        h2_synthesis,
        hinf_norm,
        hinf_synthesis,
        mixed_synthesis,
    )
    from .workflows.request import DesignRequest, design_from_request

from .version import __version__ as __version__  # noqa: E402

__all__ = [
    "SEAParameters",
    "ImpedanceTarget",
    "PAPER_PLATFORM",
    "sea_state_space",
    "G1",
    "G2",
    "Weights",
    "performance_weight",
    "lowpass",
    "makeweight",
    "GeneralizedPlant",
    "build_impedance_plant",
    "desired_torque_filter",
    "hinf_synthesis",
    "h2_synthesis",
    "mixed_synthesis",
    "SynthesisResult",
    "closed_loop",
    "hinf_norm",
    "h2_norm",
    "design_impedance_controller",
    "ImpedanceDesign",
    "Provenance",
    "Verification",
    "make_design",
    "load_design",
    "save_design",
    "default_bounds",
    "design_for_spec",
    "DesignRequest",
    "design_from_request",
    "tracking_error_bound",
    "ImpedanceSpec",
    "ParameterUncertainty",
    "robust_analysis",
    "RobustReport",
    "loop_rate_needed",
    "impedance_envelope",
    "ImpedanceEnvelope",
    "coupled_stability",
    "CoupledStabilityReport",
    "HumanLimb",
    "LimbImpedanceRange",
    "HUMAN_LIMB_RANGES",
    "human_limb_range",
    "DefaultBounds",
    "DesignMetrics",
    "design_metrics",
    "feedthrough_floor",
    "FloorReport",
    "roll_off_error_weight",
    "Scenario",
    "Sinusoid",
    "Multisine",
    "Chirp",
    "RecordedMotion",
    "simulate",
    "SimulationResult",
    "closed_loop_physical",
    "passivity",
    "PassivityReport",
    "impedance_response",
    "sensitivity_response",
    "closed_loop_poles",
    "plot_impedance",
    "plot_impedance_envelope",
    "plot_sensitivity",
    "plot_simulation",
    "PaperCase",
    "PAPER_CASES",
    "paper_case",
    "SeaImpedanceError",
    "InvalidParameterError",
    "DimensionError",
    "WeightError",
    "AssumptionError",
    "InfeasibleSpecificationError",
    "SolverError",
    "VerificationError",
    "DiscretizationError",
]

# The module of each public name, for the lazy import below.
_NAMES_BY_MODULE: dict[str, tuple[str, ...]] = {
    ".analysis.frequency": ("PassivityReport", "closed_loop_poles", "impedance_response", "passivity",
                  "sensitivity_response"),
    ".design.mixed": ("design_impedance_controller", "default_bounds", "DefaultBounds"),
    ".design.value": ("ImpedanceDesign", "Provenance", "Verification", "make_design"),
    ".design.file": ("load_design", "save_design"),
    ".analysis.limits": ("tracking_error_bound",),
    ".analysis.coupling": ("HUMAN_LIMB_RANGES", "CoupledStabilityReport", "HumanLimb",
                        "LimbImpedanceRange", "coupled_stability", "human_limb_range"),
    ".analysis.metrics": ("DesignMetrics", "design_metrics"),
    ".design.diagnostics": ("FloorReport", "feedthrough_floor", "roll_off_error_weight"),
    ".errors": ("AssumptionError", "DimensionError", "DiscretizationError",
                "InfeasibleSpecificationError", "InvalidParameterError", "SeaImpedanceError",
                "SolverError", "VerificationError", "WeightError"),
    ".design.impedance_plant": ("GeneralizedPlant", "build_impedance_plant"),
    ".loop": ("closed_loop_physical",),
    ".model.motion": ("Chirp", "Multisine", "RecordedMotion", "Scenario", "Sinusoid"),
    ".model.paper": ("PAPER_CASES", "PaperCase", "paper_case"),
    ".model.parameters": ("PAPER_PLATFORM", "ImpedanceTarget", "SEAParameters"),
    ".model.plant": ("G1", "G2", "sea_state_space"),
    ".report.plots": ("plot_impedance", "plot_impedance_envelope", "plot_sensitivity",
               "plot_simulation"),
    ".model.reference": ("desired_torque_filter",),
    ".analysis.robust": ("RobustReport", "loop_rate_needed", "robust_analysis"),
    ".analysis.envelope": ("ImpedanceEnvelope", "impedance_envelope"),
    ".model.spec": ("ImpedanceSpec", "ParameterUncertainty"),
    ".design.spec": ("design_for_spec",),
    ".workflows.request": ("DesignRequest", "design_from_request"),
    ".analysis.simulation": ("SimulationResult", "simulate"),
    ".synthesis": ("SynthesisResult", "closed_loop", "h2_norm", "h2_synthesis", "hinf_norm",
                   "hinf_synthesis", "mixed_synthesis"),
    ".model.weights": ("Weights", "lowpass", "makeweight", "performance_weight"),
}
_MODULE_OF = {name: module for module, names in _NAMES_BY_MODULE.items() for name in names}


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first access (PEP 562)."""
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # later accesses skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

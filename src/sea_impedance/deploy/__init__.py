"""Deployment: discretization, runtime controller, C export, hardware stand-in.

The data flow is ``SynthesisResult -> discretize -> DiscreteController ->
DiscreteImpedanceController`` (Python runtime) or ``export_c`` (C99), checked
by ``sampled_data_check`` (linear, exact sampling) and ``simulate_hardware``
(nonlinear stand-in), and exercised by ``run_experiments``. A family of
stiffness designs (a sweep over K_d) runs as one gain-scheduled controller,
``ScheduledImpedanceController`` / ``export_schedule_c``.
"""

# First the old path's module (deploy/discretize.py), so that the function imported below
# rebinds the package's name `discretize`.
from . import discretize as _old_discretize_path  # noqa: F401

# isort: split
from ..loop.sampled import SampledDataCheck, discrete_loop, sampled_data_check
from ..lti.discretize import NYQUIST_MARGIN, DiscreteController, discretize, minimum_rate_hz
from .experiment import (
    STIFFNESS_CASES,
    ExperimentReport,
    ExperimentRun,
    plot_experiments,
    run_experiments,
)
from .export_c import CExport, export_c
from .export_schedule import ScheduleExport, export_schedule_c
from .hardware import (
    HardwareConfig,
    HardwareRun,
    OpenLoopRun,
    simulate_hardware,
    simulate_open_loop,
)
from .runtime import (
    DEFAULT_ANTIWINDUP_BANDWIDTH,
    SAFE_OUTPUT,
    DiscreteImpedanceController,
    RuntimeCoefficients,
    StepProgram,
    runtime_coefficients,
    step_program,
)
from .schedule import ScheduledImpedanceController

__all__ = [
    "NYQUIST_MARGIN",
    "DiscreteController",
    "discretize",
    "minimum_rate_hz",
    "SampledDataCheck",
    "sampled_data_check",
    "discrete_loop",
    "DEFAULT_ANTIWINDUP_BANDWIDTH",
    "SAFE_OUTPUT",
    "DiscreteImpedanceController",
    "RuntimeCoefficients",
    "StepProgram",
    "runtime_coefficients",
    "step_program",
    "CExport",
    "export_c",
    "ScheduleExport",
    "export_schedule_c",
    "ScheduledImpedanceController",
    "HardwareConfig",
    "HardwareRun",
    "simulate_hardware",
    "OpenLoopRun",
    "simulate_open_loop",
    "STIFFNESS_CASES",
    "ExperimentReport",
    "ExperimentRun",
    "plot_experiments",
    "run_experiments",
]

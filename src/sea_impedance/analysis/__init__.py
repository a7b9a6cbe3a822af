"""Analysing a controller: frequency responses and passivity (``frequency``), metrics,
simulation, robust analysis over the uncertainty, impedance envelopes, coupled stability
with a human limb, and the limits any feedback meets.

The names of ``sea_impedance.analysis`` before it was a package (the module now
``analysis.frequency``) are importable from here.
"""

from .frequency import (
    DEFAULT_PASSIVITY_TOLERANCE_DEG,
    ImpedanceResponse,
    PassivityReport,
    SensitivityResponse,
    closed_loop_poles,
    desired_impedance,
    frequency_response,
    impedance_response,
    passivity,
    rendered_impedance,
    sensitivity_response,
)

__all__ = ["frequency_response", "rendered_impedance", "desired_impedance", "ImpedanceResponse",
           "impedance_response", "PassivityReport", "passivity",
           "DEFAULT_PASSIVITY_TOLERANCE_DEG", "closed_loop_poles", "SensitivityResponse",
           "sensitivity_response"]

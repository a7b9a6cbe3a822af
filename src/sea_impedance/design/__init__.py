"""Designing a controller: the impedance-matching plant (``impedance_plant``), the mixed
H2/H-infinity design (``mixed``), the design value (``value``), the specification design
(``spec``), the baselines and their tuning, and the weight diagnostics.

The names of ``sea_impedance.design`` before it was a package (the module now
``design.mixed``) are importable from here.
"""

from .mixed import DEFAULT_BOUND_FACTORS, DefaultBounds, default_bounds, design_impedance_controller

__all__ = ["DEFAULT_BOUND_FACTORS", "DefaultBounds", "default_bounds",
           "design_impedance_controller"]

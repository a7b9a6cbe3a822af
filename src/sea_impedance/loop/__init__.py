"""The closed loop of an SEA impedance controller.

:mod:`.physical` builds the physical closed loop's state space (the SEA, the
desired-torque filter and the controller); :mod:`.figures` holds the loop's
frequency-domain figures (sensitivity, torque, error, velocity command,
rendered impedance, passivity margin), written once for every consumer;
:mod:`.sampled` the exact sampled-data loop at a rate; :mod:`.response` the
judge's figures of a controller over a set of models on a specification's
grid, continuous and sampled, which the specification design and the baseline
tuner both optimize.
"""

from .figures import (
    LoopFigures,
    close_loop,
    motion_peak,
    motion_rms,
    passivity_margin_deg,
    rendered_impedance_of,
    sensitivity,
)
from .physical import (
    PHYSICAL_INPUTS,
    PHYSICAL_OUTPUTS,
    DesignLike,
    LoopParts,
    PhysicalLoop,
    as_controller,
    closed_loop_physical,
    controller_response,
    physical_loop,
    resolve_design,
)
from .response import GridFigures, ModelGrid

__all__ = ["DesignLike", "GridFigures", "ModelGrid", "PHYSICAL_INPUTS", "PHYSICAL_OUTPUTS",
           "LoopFigures", "LoopParts", "PhysicalLoop",
           "as_controller", "close_loop", "closed_loop_physical", "controller_response",
           "motion_peak", "motion_rms",
           "passivity_margin_deg", "physical_loop", "rendered_impedance_of", "resolve_design",
           "sensitivity"]

"""Generic LMI synthesis over any generalized plant ([w; u] -> [z_inf; z_2; y])."""

from .api import h2_synthesis, hinf_synthesis, mixed_synthesis
from .assumptions import check_stabilizable_detectable, hinf_floor
from .closedloop import closed_loop
from .ledger import Budget, BudgetSpentError, RouteRecord
from .norms import h2_norm, hinf_norm, is_stable, peak_frequency
from .plant import GeneralizedPlant, PlantBlocks
from .result import SolverInfo, StageInfo, SynthesisResult
from .routes import remembered
from .strategy import STRATEGIES, Strategy

__all__ = [
    "GeneralizedPlant",
    "PlantBlocks",
    "hinf_synthesis",
    "h2_synthesis",
    "mixed_synthesis",
    "SynthesisResult",
    "SolverInfo",
    "StageInfo",
    "Budget",
    "BudgetSpentError",
    "RouteRecord",
    "Strategy",
    "STRATEGIES",
    "remembered",
    "closed_loop",
    "hinf_norm",
    "h2_norm",
    "is_stable",
    "peak_frequency",
    "hinf_floor",
    "check_stabilizable_detectable",
]

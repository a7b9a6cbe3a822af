"""Where a design came from and how it was checked: :class:`Provenance` and :class:`Verification`.

Both are parts of an :class:`~sea_impedance.ImpedanceDesign`. The verification
is computed on the generalized plant (paper eq. 10), independently of the
optimizer; the provenance records how the controller was made: its kind, the
optimizer's record (the LMI solver's stages for a mixed design), the bounds
asked, the certificates and the time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, get_args

from ..analysis.robust import RobustReport
from ..errors import InvalidParameterError
from ..synthesis import SolverInfo
from ..version import __version__

if TYPE_CHECKING:
    import control

__all__ = ["DesignKind", "Provenance", "SpecDesignInfo", "Verification"]


def _package_version() -> str:
    return __version__


@dataclass(frozen=True)
class SpecDesignInfo:
    """How a specification design went: the numbers chosen, the checks, the time.

    Attributes
    ----------
    parameters : dict of str to float
        The seven numbers of the controller structure (see the module docstring).
    design_models : int
        Models the numbers were chosen on (nominal and vertices).
    attempts : int
        Design rounds (each failing verification tightens the design margins).
    robust : RobustReport
        The verification on models the design did not use, and the sampled loop.
    time_s : float
        Wall time, s.
    """

    parameters: dict[str, float]
    design_models: int
    attempts: int
    robust: RobustReport
    time_s: float


DesignKind = Literal["mixed", "spec", "baseline", "tuned", "given"]
"""How a design's controller was made: ``"mixed"`` (the mixed H2/H-infinity LMIs, paper
Section 3), ``"spec"`` (:func:`~sea_impedance.design_for_spec`), ``"baseline"`` (a
textbook controller with its rule's gains), ``"tuned"`` (a baseline structure tuned for a
specification) or ``"given"`` (a controller handed to :func:`make_design`)."""
_KINDS = get_args(DesignKind)


@dataclass(frozen=True)
class Verification:
    """The controller checked on its generalized plant, independently of how it was made.

    Attributes
    ----------
    closed_loop : control.StateSpace
        From ``w`` to ``[z_inf; z_2]`` (paper eq. 10 closed by the controller).
    stable : bool
        Every closed-loop pole in the open left half plane.
    hinf_norm : float
        H-infinity norm of the error channel (Hamiltonian test; inf when unstable).
    h2_norm : float
        H2 norm of the motor-effort channel (Gramian; inf when unstable or when the
        loop has a direct feedthrough from w to z_2, as a controller with a
        feedthrough of its own has).
    peak_frequency : float
        Where the H-infinity norm is reached, rad/s (nan when unstable).
    hinf_floor : float
        The lowest H-infinity norm any controller reaches because of the plant's
        feedthrough.
    """

    closed_loop: control.StateSpace
    stable: bool
    hinf_norm: float
    h2_norm: float
    peak_frequency: float
    hinf_floor: float


@dataclass(frozen=True)
class Provenance:
    """Where a design's controller came from: method, optimizer, certificates, time.

    Attributes
    ----------
    kind : {"mixed", "spec", "baseline", "tuned", "given"}
        See :data:`DesignKind`.
    solver : SolverInfo
        The optimizer's record: the LMI solver and its stages for a mixed design,
        ``SLSQP`` for a specification design, ``none`` for a given controller.
    gamma_e, gamma_u : float or None
        The bounds asked of a mixed design (paper eqs. 13 and 14).
    certified_hinf, certified_h2 : float or None
        The bounds the LMI solution certifies (common Lyapunov matrix); None when no
        certificate applies.
    h2_minimized : bool
        False when the mixed LMIs failed at the H-infinity bound and the controller is
        the H-infinity one with a roll-off.
    time_s : float
        Wall time of the design, s (nan when unknown, as for a file).
    controller_changed : bool
        The controller is not the one designed (a design file edited by hand): its
        verified norms differ from those stored with it and the certificate is dropped.
    spec_info : SpecDesignInfo or None
        How a specification design went (not saved).
    version : str
        The sea-impedance version that made the design.
    """

    kind: DesignKind
    solver: SolverInfo
    gamma_e: float | None = None
    gamma_u: float | None = None
    certified_hinf: float | None = None
    certified_h2: float | None = None
    h2_minimized: bool = True
    time_s: float = float("nan")
    controller_changed: bool = False
    spec_info: SpecDesignInfo | None = field(default=None, compare=False)
    version: str = field(default_factory=_package_version)

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise InvalidParameterError(f"provenance kind {self.kind!r} is unknown; use one "
                                        f"of {', '.join(_KINDS)}.")

    def describe(self) -> str:
        """One line: how the controller was made, by what, in how long."""
        s = self.solver
        took = "" if math.isnan(self.time_s) else f", {_duration(self.time_s)}"
        if self.kind == "mixed":
            return (f"mixed H2/H-infinity design (LMIs, solver {s.name} {s.status}, "
                    f"{len(s.stages)} solve(s){took})")
        if self.kind == "spec":
            info = self.spec_info
            how = (f" on {info.design_models} design models, {info.attempts} round(s)"
                   if info is not None else "")
            return f"specification design ({s.name}{how}{took})"
        if self.kind == "tuned":
            return f"baseline structure tuned for a specification{took}"
        if self.kind == "baseline":
            return "baseline controller (its rule's gains)"
        return "given controller"


def _duration(seconds: float) -> str:
    return f"{seconds * 1e3:.0f} ms" if seconds < 1.0 else f"{seconds:.1f} s"

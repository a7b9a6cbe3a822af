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

from ..analysis.motion_bound import MotionErrorBound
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
        The seven numbers of the controller structure (see
        :mod:`sea_impedance.design.spec`): ``crossover_hz`` (Hz), ``pi_ratio``,
        ``lead_ratio``, ``rolloff_ratio`` (dimensionless), ``feedforward_hz``
        (Hz), ``damping`` (in units of 1 % of ``|P_d(j w)| / w`` at the hand
        tone, N·m/(rad/s)) and ``damping_corner_hz`` (Hz); and
        ``feedforward_order``, the order of the feedforward low-pass (3 or 5).
    design_models : int
        Models the numbers were chosen on (the nominal, the vertices of the
        uncertainty box and the random interior models of
        :meth:`~sea_impedance.loop.ModelGrid.for_design`).
    attempts : int
        Design rounds (each failing verification tightens the design margins).
    robust : RobustReport
        The verification on models the design did not use, and the sampled loop.
    time_s : float
        Wall time, s.
    feedforward_bound : MotionErrorBound or None
        The design's worst RMS error on the motion over its design models (the
        sampled loop) against the best any feedforward does with its feedback
        (:func:`~sea_impedance.analysis.motion_bound.motion_error_bound`); its
        ``ratio`` is at least 1. None when not computed.

    Examples
    --------
    :func:`~sea_impedance.design_for_spec` makes one (``design.spec_info``):

    >>> import dataclasses
    >>> [f.name for f in dataclasses.fields(SpecDesignInfo)]
    ['parameters', 'design_models', 'attempts', 'robust', 'time_s', 'feedforward_bound']
    """

    parameters: dict[str, float]
    design_models: int
    attempts: int
    robust: RobustReport
    time_s: float
    feedforward_bound: MotionErrorBound | None = None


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

    References
    ----------
    Yu and Zou (2017), Eq. (10) and (13)-(16).

    Examples
    --------
    A PI cascade on the paper's generalized plant: stable, and of infinite H2 norm
    since its feedthrough on ``e`` reaches ``z_2`` directly:

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> from sea_impedance.design.value import verify_on_plant
    >>> _, v = verify_on_plant(p, target, si.Weights.for_actuator(p, target),
    ...                        cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> v.stable, round(v.hinf_norm, 4), v.h2_norm, round(v.hinf_floor, 4)
    (True, 0.0384, inf, 0.02)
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
        The bounds asked of a mixed design (paper Eq. (15) and (16)).
    certified_hinf, certified_h2 : float or None
        The bounds the LMI solution certifies (common Lyapunov matrix); None when no
        certificate applies.
    h2_minimized : bool
        False when the mixed LMIs failed at the H-infinity bound and the controller is
        the H-infinity one with a roll-off.
    time_s : float
        Wall time of the whole design, s: for a mixed design by
        :func:`~sea_impedance.design_impedance_controller` the searches for
        default bounds and the loop-rate refits included (nan when unknown, as
        for a file).
    controller_changed : bool
        The controller is not the one designed (a design file edited by hand): its
        verified norms differ from those stored with it and the certificate is dropped.
    spec_info : SpecDesignInfo or None
        How a specification design went (not saved).
    version : str
        The sea-impedance version that made the design; default this one's.

    Raises
    ------
    InvalidParameterError
        If ``kind`` is not one of :data:`DesignKind`.

    Examples
    --------
    >>> from sea_impedance.synthesis import SolverInfo
    >>> given = Provenance(kind="given", solver=SolverInfo(name="none", status="given",
    ...                                                   iterations=0, time=0.0))
    >>> given.describe()
    'given controller'
    >>> Provenance(kind="by hand", solver=given.solver)
    Traceback (most recent call last):
        ...
    sea_impedance.errors.InvalidParameterError: provenance kind 'by hand' is unknown; ...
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
        """One line: how the controller was made, by what, in how long.

        Returns
        -------
        str
            E.g. ``"mixed H2/H-infinity design (LMIs, solver CLARABEL
            optimal_inaccurate, 1 solve(s) in the synthesis kept, 395 ms in all)"``:
            the solves of the synthesis whose controller was kept, and the wall
            time of the whole design (left out when unknown).
        """
        s = self.solver
        took = "" if math.isnan(self.time_s) else f", {_duration(self.time_s)}"
        if self.kind == "mixed":
            return (f"mixed H2/H-infinity design (LMIs, solver {s.name} {s.status}, "
                    f"{len(s.stages)} solve(s) in the synthesis kept{took}"
                    f"{'' if math.isnan(self.time_s) else ' in all'})")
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

"""Coupled stability: the rendered impedance held by a human limb ``M_h s^2 + B_h s + K_h``.

A design is passive where a person touches it so that it stays stable with
any passive environment (Colgate and Hogan 1988). Passivity over a band is
less than that; this module checks the coupled system directly. The limb is
a mass-damper-spring at the actuator's joint,

    M_h phi_L'' + B_h phi_L' + K_h phi_L = tau_L,

driven by the interaction torque ``tau_L``, which the paper defines as the
torque acting on the hand (Fig. 2); the actuator closes ``tau_L`` on
``phi_L`` through its physical loop (:mod:`~sea_impedance.loop`, rendered
impedance ``Z = tau_L / (-s phi_L)``, eq. 4). In impedances:
``(Z(s) + Z_h(s)) s phi_L = 0`` with ``Z_h = M_h s + B_h + K_h / s``, so a
passive ``Z`` and a passive limb cannot lose stability. The check is by
eigenvalues of the coupled loop, continuous and sampled-data (the SEA and
the limb sampled together exactly, the controller discretized at the
spec's rate with its computation delay,
:func:`~sea_impedance.loop.sampled.sampled_coupled_loop`), on a grid
over the limb ranges (corners and interior points) and on every model of an
uncertainty set.

Limb ranges
-----------
:data:`HUMAN_LIMB_RANGES` gives three ranges, each bracketing values reported
for posture maintenance and slow voluntary movement, from relaxed to
co-contracted muscles (envelopes for a stability check, not a model of one
person; measure your users' when the result depends on the edges):

* ``"hand"``: the hand holding a handle, translational (the paper's platform:
  the handle slides on a guide), mass 0.5-2.5 kg, damping 2-30 N s/m,
  stiffness 20-1000 N/m. Mussa-Ivaldi, Hogan and Bizzi (1985) (stiffness in
  posture), Dolan, Friedman and Nagurka (1993) and Tsuji, Morasso, Goto and
  Ito (1995) (mass, damping and stiffness at the hand).
* ``"wrist"``: flexion-extension, rotational, inertia 0.002-0.008 kg m^2,
  damping 0.01-0.2 Nm s/rad, stiffness 0.5-20 Nm/rad. Gielen and Houk (1984)
  (viscosity), De Serres and Milner (1991) (stiffness with co-contraction),
  Charles and Hogan (2011) (inertia, damping, passive stiffness).
* ``"elbow"``: flexion-extension, rotational, inertia 0.05-0.15 kg m^2,
  damping 0.2-8 Nm s/rad, stiffness 2-50 Nm/rad. Viviani, Soechting and
  Terzuolo (1976) (stiffness 2.57 kgf m/rad = 25 Nm/rad and viscosity
  0.85 kgf m s/rad = 8.3 Nm s/rad during sinusoidal movement), Bennett,
  Hollerbach, Xu and Hunter (1992) (stiffness during cyclic movement).

Scaling to the actuator's joint (:meth:`LimbImpedanceRange.at_actuator`):
when the limb's coordinate moves ``q = n phi_L`` as the actuator's joint
turns ``phi_L``, the same power ``tau_L phi_L' = f_q q'`` on both sides gives
the limb at the actuator's joint as ``n^2 (M, B, K)``. For a joint aligned
with the actuator's (an exoskeleton) ``n = 1``; for a handle on a cable wound
on a pulley of radius ``rho`` (m), ``n = rho`` m/rad turns kg, N s/m, N/m into
kg m^2, Nm s/rad, Nm/rad. :func:`human_limb_range` uses the actuator's ``r``
(the output shaft the cable winds on, paper Table 1) for the hand.

References
----------
Yu and Zou (2017), Fig. 2 (``tau_L`` acts on the hand), eq. (4), Section 4.2.
J. E. Colgate and N. Hogan, "Robust control of dynamically interacting
systems", Int. J. Control 48(1):65-88, 1988. N. Hogan, "Impedance control: an
approach to manipulation", ASME J. Dyn. Syst. Meas. Control 107:1-24, 1985.
F. A. Mussa-Ivaldi, N. Hogan and E. Bizzi, J. Neurosci. 5(10):2732-2743, 1985.
J. M. Dolan, M. B. Friedman and M. L. Nagurka, IEEE Trans. Syst. Man Cybern.
23(3):698-709, 1993. T. Tsuji, P. G. Morasso, K. Goto and K. Ito, Biol. Cybern.
72:475-485, 1995. C. C. A. M. Gielen and J. C. Houk, J. Neurophysiol.
52(3):553-569, 1984. S. De Serres and T. E. Milner, Exp. Brain Res.
86:451-458, 1991. S. K. Charles and N. Hogan, J. Biomech. 44(4):614-621, 2011.
P. Viviani, J. F. Soechting and C. A. Terzuolo, J. Physiol. (Paris)
72(1):45-58, 1976. D. J. Bennett, J. M. Hollerbach, Y. Xu and I. W. Hunter,
Exp. Brain Res. 88:433-442, 1992.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import control
import numpy as np

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..loop import DesignLike, PhysicalLoop, physical_loop, resolve_design
from ..loop.sampled import sampled_coupled_loop
from ..lti.discretize import discretize
from ..model.parameters import SEAParameters
from ..model.spec import ImpedanceSpec, ParameterUncertainty
from .robust import resolve_spec

__all__ = ["HumanLimb", "LimbImpedanceRange", "HUMAN_LIMB_RANGES", "human_limb_range",
           "coupled_loop_matrix", "CoupledCase", "CoupledStabilityReport", "coupled_stability"]


@dataclass(frozen=True)
class HumanLimb:
    """One limb impedance ``M_h s^2 + B_h s + K_h`` at the actuator's joint.

    Attributes
    ----------
    M_h : float
        Inertia, kg m^2 (> 0: a limb and its handle always have inertia).
    B_h : float
        Damping, Nm s/rad (>= 0).
    K_h : float
        Stiffness, Nm/rad (>= 0).

    Raises
    ------
    InvalidParameterError
        If ``M_h`` is not positive, or ``B_h`` or ``K_h`` is negative, or any
        of them is not a finite number.

    References
    ----------
    N. Hogan, "Impedance control: an approach to manipulation", ASME J. Dyn.
    Syst. Meas. Control 107, 1-24, 1985.

    Examples
    --------
    >>> limb = HumanLimb(M_h=0.01, B_h=0.05, K_h=1.0)
    >>> Y = limb.admittance()
    >>> Y.input_labels, Y.output_labels
    (['tau_L'], ['phi_L'])
    >>> limb.to_dict()
    {'M_h': 0.01, 'B_h': 0.05, 'K_h': 1.0}
    """

    M_h: float
    B_h: float
    K_h: float

    def __post_init__(self) -> None:
        what = {"M_h": ("limb inertia at the actuator's joint, kg m^2", "positive"),
                "B_h": ("limb damping, Nm s/rad", "nonnegative"),
                "K_h": ("limb stiffness, Nm/rad", "nonnegative")}
        for name, (doc, sign) in what.items():
            hint = ("give M_h > 0, since a limb and its handle always have inertia"
                    if name == "M_h" else f"give {name} >= 0, since a human limb is passive")
            object.__setattr__(self, name, finite_float(
                f"HumanLimb.{name} ({doc})", getattr(self, name), positive=sign == "positive",
                nonnegative=sign == "nonnegative", range_hint=hint))

    def admittance(self) -> control.StateSpace:
        """``phi_L / tau_L = 1 / (M_h s^2 + B_h s + K_h)``, states ``[phi_L, omega_L]``.

        Returns
        -------
        control.StateSpace
            Continuous SISO system from ``tau_L`` (Nm) to ``phi_L`` (rad), states
            ``phi_L`` (rad) and ``omega_L`` (rad/s), no feedthrough.
        """
        M, B, K = self.M_h, self.B_h, self.K_h
        return control.ss([[0.0, 1.0], [-K / M, -B / M]], [[0.0], [1.0 / M]], [[1.0, 0.0]],
                          [[0.0]], inputs=["tau_L"], outputs=["phi_L"],
                          states=["phi_L", "omega_L"], name="limb")

    def to_dict(self) -> dict[str, float]:
        """The three values by name (JSON-ready).

        Returns
        -------
        dict of str to float
            ``M_h`` (kg m^2), ``B_h`` (Nm s/rad) and ``K_h`` (Nm/rad).
        """
        return {"M_h": self.M_h, "B_h": self.B_h, "K_h": self.K_h}


def _range(name: str, unit: str, value: Any, *, positive: bool) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"LimbImpedanceRange.{name} must be a pair (low, high) in {unit}, got {value!r}."
        ) from None
    sign = "> 0 (a limb always has inertia)" if positive else ">= 0 (a human limb is passive)"
    lo = finite_float(f"LimbImpedanceRange.{name}[0] ({unit})", lo, positive=positive,
                      nonnegative=not positive, range_hint=f"give a value {sign}")
    hi = finite_float(f"LimbImpedanceRange.{name}[1] ({unit})", hi, positive=positive,
                      nonnegative=not positive, range_hint=f"give a value {sign}")
    if hi < lo:
        raise InvalidParameterError(
            f"LimbImpedanceRange.{name} = ({lo:g}, {hi:g}) {unit} has low > high; give "
            "(low, high).")
    return lo, hi


def _axis(lo: float, hi: float, points: int) -> np.ndarray:
    if hi == lo:
        return np.array([lo])
    if lo > 0.0:
        return np.geomspace(lo, hi, points)
    return np.linspace(lo, hi, points)


@dataclass(frozen=True)
class LimbImpedanceRange:
    """Ranges of a limb's inertia, damping and stiffness.

    Attributes
    ----------
    mass, damping, stiffness : (float, float)
        (low, high). Rotational: kg m^2, Nm s/rad, Nm/rad at the actuator's
        joint. Translational (``translational=True``, at a handle): kg, N s/m,
        N/m, to be reflected to the joint by :meth:`at_actuator`.
    translational : bool
        The ranges are at a handle moving in a line, not at the joint; default
        False.
    source : str
        Where the numbers come from (and how they were scaled); default
        ``"given by the user"``.

    Raises
    ------
    InvalidParameterError
        If a range is not a pair (low, high) with low <= high, a mass is not
        positive, a damping or stiffness is negative, ``translational`` is not
        a bool or ``source`` not a string.

    Examples
    --------
    >>> hand = HUMAN_LIMB_RANGES["hand"]
    >>> hand.units
    ('kg', 'N s/m', 'N/m')
    >>> at_joint = hand.at_actuator(0.00725)    # a cable on a 7.25 mm shaft, m/rad
    >>> at_joint.units, len(at_joint.grid(2))
    (('kg m^2', 'Nm s/rad', 'Nm/rad'), 8)
    """

    mass: tuple[float, float]
    damping: tuple[float, float]
    stiffness: tuple[float, float]
    translational: bool = False
    source: str = "given by the user"

    def __post_init__(self) -> None:
        units = self.units
        object.__setattr__(self, "mass", _range("mass", units[0], self.mass, positive=True))
        object.__setattr__(self, "damping", _range("damping", units[1], self.damping,
                                                   positive=False))
        object.__setattr__(self, "stiffness", _range("stiffness", units[2], self.stiffness,
                                                     positive=False))
        if not isinstance(self.translational, bool):
            raise InvalidParameterError(
                f"LimbImpedanceRange.translational must be True or False, got "
                f"{self.translational!r}.")
        if not isinstance(self.source, str):
            raise InvalidParameterError(
                f"LimbImpedanceRange.source must be a string, got {type(self.source).__name__}.")

    @property
    def units(self) -> tuple[str, str, str]:
        """Units of mass, damping and stiffness."""
        return (("kg", "N s/m", "N/m") if self.translational
                else ("kg m^2", "Nm s/rad", "Nm/rad"))

    def at_actuator(self, ratio: float) -> LimbImpedanceRange:
        """The ranges at the actuator's joint, each multiplied by ``ratio**2``.

        Parameters
        ----------
        ratio : float
            How far the limb's coordinate moves per radian of the actuator's
            joint, > 0: rad/rad for a joint range (1 for a limb joint aligned
            with the actuator's), m/rad for a translational range at a handle
            (the radius of the pulley its cable winds on).

        Returns
        -------
        LimbImpedanceRange
            The reflected range, rotational (kg m^2, Nm s/rad, Nm/rad), its
            ``source`` saying how it was scaled.

        Raises
        ------
        InvalidParameterError
            If ``ratio`` is not positive and finite.
        """
        n = finite_float("ratio (limb motion per rad of the actuator's joint, rad/rad or m/rad)",
                         ratio, positive=True)
        k = n * n
        return LimbImpedanceRange(
            mass=(self.mass[0] * k, self.mass[1] * k),
            damping=(self.damping[0] * k, self.damping[1] * k),
            stiffness=(self.stiffness[0] * k, self.stiffness[1] * k), translational=False,
            source=f"{self.source}; reflected to the actuator's joint by ratio^2 = {k:.6g} "
                   f"({'m' if self.translational else 'rad'}/rad)^2")

    def grid(self, points: int = 3) -> tuple[HumanLimb, ...]:
        """Limbs on a ``points``-per-axis grid: the corners and interior points.

        Geometric spacing along an axis starting above zero, linear from zero;
        an axis whose low and high are equal has one point.

        Parameters
        ----------
        points : int
            Grid points per parameter (inertia, damping, stiffness), >= 2;
            default 3 (27 limbs).

        Returns
        -------
        tuple of HumanLimb
            ``points**3`` limbs (fewer for degenerate axes), inertia varying
            slowest.

        Raises
        ------
        InvalidParameterError
            If ``points`` is not an integer >= 2, or the range is
            translational (reflect it with :meth:`at_actuator` first).
        """
        if isinstance(points, bool) or not isinstance(points, int) or points < 2:
            raise InvalidParameterError(
                f"points (grid points per limb parameter) must be an integer >= 2, so that the "
                f"corners are included; got {points!r}.")
        if self.translational:
            raise InvalidParameterError(
                f"the limb ranges are translational ({', '.join(self.units)} at a handle); "
                "reflect them to the actuator's joint first: range.at_actuator(ratio=...) with "
                "the handle's travel per rad (m/rad), e.g. the actuator's r.")
        axes = [_axis(*r, points) for r in (self.mass, self.damping, self.stiffness)]
        return tuple(HumanLimb(float(m), float(b), float(k))
                     for m, b, k in itertools.product(*axes))

    def to_dict(self) -> dict[str, Any]:
        """The ranges, their units and source (JSON-ready).

        Returns
        -------
        dict
            ``mass``, ``damping``, ``stiffness`` as ``[low, high]`` lists,
            ``units`` (three strings) and ``source``.
        """
        return {"mass": list(self.mass), "damping": list(self.damping),
                "stiffness": list(self.stiffness), "units": list(self.units),
                "source": self.source}


HUMAN_LIMB_RANGES: dict[str, LimbImpedanceRange] = {
    "hand": LimbImpedanceRange(
        mass=(0.5, 2.5), damping=(2.0, 30.0), stiffness=(20.0, 1000.0), translational=True,
        source="hand on a handle, posture to slow movement: Mussa-Ivaldi, Hogan & Bizzi 1985; "
               "Dolan, Friedman & Nagurka 1993; Tsuji, Morasso, Goto & Ito 1995"),
    "wrist": LimbImpedanceRange(
        mass=(0.002, 0.008), damping=(0.01, 0.2), stiffness=(0.5, 20.0),
        source="wrist flexion-extension: Gielen & Houk 1984; De Serres & Milner 1991; "
               "Charles & Hogan 2011"),
    "elbow": LimbImpedanceRange(
        mass=(0.05, 0.15), damping=(0.2, 8.0), stiffness=(2.0, 50.0),
        source="elbow flexion-extension: Viviani, Soechting & Terzuolo 1976; Bennett, "
               "Hollerbach, Xu & Hunter 1992"),
}
"""Literature ranges of limb impedance (see the module docstring for the sources)."""


def human_limb_range(name: str, params: SEAParameters | None = None, *,
                     ratio: float | None = None) -> LimbImpedanceRange:
    """A range of :data:`HUMAN_LIMB_RANGES` at the actuator's joint.

    Parameters
    ----------
    name : {"hand", "wrist", "elbow"}
        Which literature range.
    params : SEAParameters, optional
        The actuator; for ``"hand"`` its ``r`` (m, the output shaft the cable
        winds on) is the default ``ratio``.
    ratio : float, optional
        Limb motion per rad of the actuator's joint, m/rad for the hand, rad/rad
        for a joint (see :meth:`LimbImpedanceRange.at_actuator`); default
        ``params.r`` for the hand, 1 for a joint.

    Returns
    -------
    LimbImpedanceRange
        The range reflected to the actuator's joint (kg m^2, Nm s/rad, Nm/rad).

    Raises
    ------
    InvalidParameterError
        If ``name`` is not one of the ranges, ``"hand"`` is asked for with
        neither ``params`` nor ``ratio``, or ``ratio`` is not positive.

    Examples
    --------
    >>> import sea_impedance as si
    >>> hand = human_limb_range("hand", si.PAPER_PLATFORM)    # reflected by r = 7.25 mm
    >>> [f"{m:.3g}" for m in hand.mass]                         # kg m^2
    ['2.63e-05', '0.000131']
    >>> human_limb_range("elbow").stiffness                     # Nm/rad, ratio 1
    (2.0, 50.0)
    """
    if name not in HUMAN_LIMB_RANGES:
        raise InvalidParameterError(
            f"unknown limb {name!r}; the literature ranges are {sorted(HUMAN_LIMB_RANGES)}, or "
            "give your own LimbImpedanceRange(mass=..., damping=..., stiffness=...).")
    limb = HUMAN_LIMB_RANGES[name]
    if ratio is None and limb.translational:
        if not isinstance(params, SEAParameters):
            raise InvalidParameterError(
                f"the {name!r} range is at a handle (kg, N s/m, N/m): pass params= (its r, the "
                "radius the cable winds on, reflects it to the joint) or ratio= in m/rad.")
        ratio = params.r
    return limb.at_actuator(1.0 if ratio is None else ratio)


def coupled_loop_matrix(loop: PhysicalLoop, admittance: control.StateSpace) -> np.ndarray:
    """The ``A`` matrix of the physical loop with ``phi_L = Y(s) tau_L`` closed.

    The coupled loop is stable when every eigenvalue of the matrix has a
    negative real part.

    Parameters
    ----------
    loop : PhysicalLoop
        The physical closed loop of :func:`~sea_impedance.loop.physical_loop`
        (input ``phi_L``, rad; output ``tau_L``, Nm).
    admittance : control.StateSpace
        A continuous SISO admittance ``Y``, ``tau_L`` (Nm) -> ``phi_L`` (rad),
        without feedthrough, e.g. :meth:`HumanLimb.admittance`.

    Returns
    -------
    numpy.ndarray
        Square matrix of the size of ``loop.A`` plus that of
        ``admittance.A``; the state is the loop's followed by the
        admittance's.

    Raises
    ------
    InvalidParameterError
        If ``admittance`` is not SISO or has a feedthrough.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> from sea_impedance.loop import physical_loop
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> loop = physical_loop(cascade_passivity_rule(p, target), params=p, target=target)
    >>> A = coupled_loop_matrix(loop, HumanLimb(M_h=0.01, B_h=0.05, K_h=1.0).admittance())
    >>> A.shape, bool(np.all(np.linalg.eigvals(A).real < 0))
    ((6, 6), True)
    """
    A, b, c, d = loop.A, loop.B[:, 0], loop.C[0], float(loop.D[0, 0])
    Ae, Be, Ce, De = (np.atleast_2d(np.asarray(M, dtype=float))
                      for M in (admittance.A, admittance.B, admittance.C, admittance.D))
    if admittance.ninputs != 1 or admittance.noutputs != 1 or np.any(De != 0.0):
        raise InvalidParameterError(
            "the admittance must be SISO tau_L -> phi_L without feedthrough, got "
            f"{admittance.ninputs} input(s), {admittance.noutputs} output(s), D = {De.tolist()}.")
    return np.block([[A, np.outer(b, Ce[0])], [Be @ c[None, :], Ae + d * (Be @ Ce)]])


def _margins(eig: np.ndarray) -> tuple[float, float]:
    """(largest real part, smallest damping ratio -Re/|lambda|) of continuous poles."""
    mag = np.abs(eig)
    zeta = np.where(mag > 0.0, -eig.real / np.where(mag > 0.0, mag, 1.0), 0.0)
    return float(np.max(eig.real)), float(np.min(zeta))


def _sampled_margins(eig: np.ndarray, rate_hz: float) -> tuple[float, float]:
    """The margins of the equivalent continuous poles ``ln(z) * rate`` (z = 0 left out)."""
    z = eig[np.abs(eig) > 1e-300]
    return _margins(np.log(z.astype(complex)) * rate_hz)


@dataclass(frozen=True)
class CoupledCase:
    """One model of the actuator held by one limb.

    Attributes
    ----------
    params : SEAParameters
        The model.
    kind : str
        ``"nominal"``, ``"vertex"`` or ``"random"``.
    limb : HumanLimb
        The limb (at the actuator's joint).
    max_real_part : float
        Largest real part of the continuous coupled loop's poles, 1/s
        (negative: stable).
    min_damping_ratio : float
        Smallest ``-Re(p) / |p|`` over those poles (negative: unstable).
    sampled_max_real_part, sampled_min_damping_ratio : float or None
        The same of the sampled-data loop's equivalent continuous poles
        ``ln(z) * rate``, 1/s and dimensionless; None without a loop rate.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> report = coupled_stability(d, HumanLimb(M_h=0.01, B_h=0.05, K_h=1.0), sampled=False)
    >>> case = report.cases[0]
    >>> case.kind, case.stable, round(case.max_real_part, 3), round(case.min_damping_ratio, 3)
    ('nominal', True, -2.498, 0.247)
    """

    params: SEAParameters
    kind: str
    limb: HumanLimb
    max_real_part: float
    min_damping_ratio: float
    sampled_max_real_part: float | None = None
    sampled_min_damping_ratio: float | None = None

    @property
    def stable(self) -> bool:
        """Continuous and (when checked) sampled coupled loops both stable."""
        return self.max_real_part < 0.0 and (self.sampled_max_real_part is None
                                             or self.sampled_max_real_part < 0.0)


_FIGURES = ("max_real_part", "min_damping_ratio", "sampled_max_real_part",
            "sampled_min_damping_ratio")


@dataclass(frozen=True)
class CoupledStabilityReport:
    """Coupled stability of a design over limbs and models: per case and worst case.

    Attributes
    ----------
    cases : tuple of CoupledCase
        Every (model, limb) pair, the models in the order of
        :meth:`ParameterUncertainty.models`.
    limbs : LimbImpedanceRange or None
        The ranges the limbs were drawn from (None for limbs given one by one).
    uncertainty : ParameterUncertainty
        The set the models were drawn from.
    rate_hz : float or None
        Rate of the sampled-data check, Hz; None when only the continuous loop
        was checked.
    computation_delay : bool
        The sampled check applied each command one sample late.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> report = coupled_stability(d, points=2)    # the hand range, 8 limbs
    >>> report.all_stable, len(report.cases), report.rate_hz
    (True, 8, 1000.0)
    >>> value, case = report.worst("max_real_part")
    >>> round(value, 3)    # 1/s
    -0.826
    """

    cases: tuple[CoupledCase, ...]
    limbs: LimbImpedanceRange | None
    uncertainty: ParameterUncertainty
    rate_hz: float | None
    computation_delay: bool

    @property
    def all_stable(self) -> bool:
        """Every case stable (continuous and, when checked, sampled)."""
        return all(c.stable for c in self.cases)

    @property
    def unstable(self) -> tuple[CoupledCase, ...]:
        """The cases that are not stable."""
        return tuple(c for c in self.cases if not c.stable)

    def worst(self, name: str) -> tuple[float, CoupledCase]:
        """The worst value of a margin over the cases, and the case where it occurs.

        Parameters
        ----------
        name : str
            The margin: ``"max_real_part"`` or ``"sampled_max_real_part"``
            (worst is the largest, 1/s), ``"min_damping_ratio"`` or
            ``"sampled_min_damping_ratio"`` (worst is the smallest).

        Returns
        -------
        value : float
            The worst value.
        case : CoupledCase
            The first case where it occurs.

        Raises
        ------
        InvalidParameterError
            If ``name`` is not one of the margins, or a sampled margin is asked
            for when no sampled-data check was made.
        """
        if name not in _FIGURES:
            raise InvalidParameterError(f"unknown margin {name!r}; known: {list(_FIGURES)}.")
        if name.startswith("sampled") and self.rate_hz is None:
            raise InvalidParameterError(
                f"{name} needs the sampled-data check: run coupled_stability with a spec that "
                "has rate_hz.")
        sign = 1.0 if name.endswith("max_real_part") else -1.0
        case = max(self.cases, key=lambda c: sign * float(getattr(c, name)))
        return float(getattr(case, name)), case

    def _where(self, case: CoupledCase) -> str:
        nominal = self.cases[0].params
        changed = {k: round(getattr(case.params, k) / getattr(nominal, k), 4)
                   for k in self.uncertainty.relative}
        limb = case.limb
        return (f"M_h={limb.M_h:.3g} kg m^2, B_h={limb.B_h:.3g} Nm s/rad, K_h={limb.K_h:.3g} "
                f"Nm/rad; {case.kind} model{' ' + str(changed) if changed else ''}")

    def summary(self) -> str:
        """A few lines: how many cases, whether all are stable, the worst margins and where.

        Returns
        -------
        str
            The number of limbs and models, the limb ranges, whether all are
            stable, and each worst margin with its limb and model.
        """
        models = len({(c.kind, c.params) for c in self.cases})
        where = (f"continuous and at {self.rate_hz:g} Hz"
                 + (" with one sample of delay" if self.computation_delay else "")
                 if self.rate_hz is not None else "continuous")
        lines = [f"coupled stability with a human limb ({len(self.cases) // max(models, 1)} "
                 f"limbs x {models} models, {where}):",
                 f"  limbs: {self.limbs.source if self.limbs else 'given'}"]
        if self.limbs is not None:
            u = self.limbs.units
            lines.append(f"  M_h {self.limbs.mass[0]:.3g}-{self.limbs.mass[1]:.3g} {u[0]}, "
                         f"B_h {self.limbs.damping[0]:.3g}-{self.limbs.damping[1]:.3g} {u[1]}, "
                         f"K_h {self.limbs.stiffness[0]:.3g}-{self.limbs.stiffness[1]:.3g} {u[2]}")
        lines.append(f"  all stable {self.all_stable} ({len(self.unstable)} unstable cases)")
        names = _FIGURES if self.rate_hz is not None else _FIGURES[:2]
        for name in names:
            value, case = self.worst(name)
            unit = " 1/s" if name.endswith("real_part") else ""
            lines.append(f"  worst {name.replace('_', ' '):<26}{value:.4g}{unit} "
                         f"({self._where(case)})")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Worst cases and where (JSON-ready).

        Returns
        -------
        dict
            Counts, ``all_stable``, the rate and delay, the limb ranges and the
            uncertainty, and per margin ``worst_<name>`` with the limb
            (``worst_<name>_limb``) and model kind (``worst_<name>_model``)
            where it occurs.
        """
        out: dict[str, Any] = {"cases": len(self.cases), "all_stable": self.all_stable,
                               "unstable_cases": len(self.unstable), "rate_hz": self.rate_hz,
                               "computation_delay": self.computation_delay,
                               "limbs": self.limbs.to_dict() if self.limbs else None,
                               "uncertainty": self.uncertainty.to_dict()}
        for name in (_FIGURES if self.rate_hz is not None else _FIGURES[:2]):
            value, case = self.worst(name)
            out[f"worst_{name}"] = value
            out[f"worst_{name}_limb"] = case.limb.to_dict()
            out[f"worst_{name}_model"] = case.kind
        return out


def _limbs(limbs: Any, params: SEAParameters, points: int
           ) -> tuple[tuple[HumanLimb, ...], LimbImpedanceRange | None]:
    if limbs is None:
        limbs = human_limb_range("hand", params)
    if isinstance(limbs, LimbImpedanceRange):
        return limbs.grid(points), limbs
    if isinstance(limbs, HumanLimb):
        return (limbs,), None
    if isinstance(limbs, Sequence) and limbs and all(isinstance(x, HumanLimb) for x in limbs):
        return tuple(limbs), None
    raise InvalidParameterError(
        "limbs must be a LimbImpedanceRange (e.g. human_limb_range('hand', params)), a HumanLimb "
        f"or a non-empty sequence of HumanLimb; got {type(limbs).__name__}.")


def coupled_stability(design: DesignLike,
                      limbs: LimbImpedanceRange | HumanLimb | Sequence[HumanLimb] | None = None,
                      uncertainty: ParameterUncertainty | None = None, *,
                      spec: ImpedanceSpec | None = None, samples: int | None = None,
                      seed: int | None = None, points: int = 3,
                      sampled: bool = True) -> CoupledStabilityReport:
    """Stability of the design coupled to human limbs, on every model of an uncertainty set.

    Parameters
    ----------
    design : ImpedanceDesign
        The design (it carries its actuator, target and weights); its actuator
        is the nominal model.
    limbs : LimbImpedanceRange, HumanLimb or sequence of HumanLimb, optional
        Default the hand range reflected by the actuator's ``r``
        (``human_limb_range("hand", design.params)``). A range is checked on
        its :meth:`~LimbImpedanceRange.grid` of ``points`` per axis.
    uncertainty : ParameterUncertainty, optional
        Default ``spec.uncertainty``.
    spec : ImpedanceSpec, optional
        Loop rate, computation delay and uncertainty; default ``design.spec``
        when the design was made from a specification, else
        ``ImpedanceSpec.for_actuator(design.params)`` (as
        :func:`~sea_impedance.robust_analysis`; 1 kHz with one sample of delay).
    samples : int, optional
        Random interior models; default the spec's ``verification_samples``.
    seed : int, optional
        Seed of the random models; default the spec's ``seed``.
    points : int
        Grid points per limb parameter (>= 2; default 3, 27 limbs).
    sampled : bool
        Also check the sampled-data loop at ``spec.rate_hz`` (when it has
        one); default True.

    Returns
    -------
    CoupledStabilityReport
        One case per (model, limb), with the poles' largest real part (1/s)
        and smallest damping ratio.

    Raises
    ------
    InvalidParameterError
        If ``sampled`` is not a bool, ``spec`` or ``uncertainty`` is of the
        wrong type, the design does not carry its actuator and target (a bare
        controller), ``limbs`` is of none of the accepted kinds, ``points`` is
        not an integer >= 2, or the range is translational.

    References
    ----------
    J. E. Colgate and N. Hogan, "Robust control of dynamically interacting
    systems", Int. J. Control 48(1), 65-88, 1988: a passive impedance coupled
    to a passive environment is stable. Yu and Zou (2017), Fig. 2, Eq. (4).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> coupled_stability(d, points=2).all_stable
    True
    """
    spec = resolve_spec(spec, uncertainty, design)
    if not isinstance(sampled, bool):
        raise InvalidParameterError(f"sampled must be True or False, got {sampled!r}.")
    parts = resolve_design(design)
    grid, limb_range = _limbs(limbs, parts.params, points)
    models = spec.models(parts.params, samples, seed)
    rate = spec.rate_hz if sampled else None
    dc = discretize(parts.controller, rate) if rate is not None else None
    delay = spec.computation_delay
    cases = []
    for p, kind in models:
        loop = physical_loop(design, params=p)
        for limb in grid:
            Y = limb.admittance()
            real, zeta = _margins(np.linalg.eigvals(coupled_loop_matrix(loop, Y)))
            case = CoupledCase(params=p, kind=kind, limb=limb, max_real_part=real,
                               min_damping_ratio=zeta)
            if dc is not None and rate is not None:
                F = sampled_coupled_loop(dc, Y, params=p, target=parts.target,
                                         weights=parts.weights, computation_delay=delay)
                s_real, s_zeta = _sampled_margins(np.linalg.eigvals(F), rate)
                case = replace(case, sampled_max_real_part=s_real,
                               sampled_min_damping_ratio=s_zeta)
            cases.append(case)
    return CoupledStabilityReport(cases=tuple(cases), limbs=limb_range,
                                  uncertainty=spec.uncertainty, rate_hz=rate,
                                  computation_delay=rate is not None and delay)

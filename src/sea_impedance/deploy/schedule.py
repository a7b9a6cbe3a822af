"""Gain-scheduled impedance: a family of designs over K_d, switched without a bump.

A therapist turns the stiffness up and down while the device runs. The family
is a set of designs for stiffness targets ``K_d,1 < ... < K_d,N`` (same
actuator, B_d and M_d; typically a sweep over ``kd_fraction``), each
discretized at the loop rate and run by its own
:class:`~sea_impedance.deploy.runtime.DiscreteImpedanceController`. Each
sample the step takes the commanded ``K_d`` with the measurements:

* **Selection with hysteresis.** The active design is the one nearest to
  the commanded ``K_d``; it changes to an adjacent one only once the command
  is nearer to that one by ``hysteresis`` times their spacing (default a
  quarter), so a command resting near a midpoint does not chatter. A jump
  of more than one neighbour goes straight to the nearest design.
* **Bumpless transfer (conditioning by tracking).** Every design runs each
  sample. The inactive ones run in their anti-windup form with the command
  actually applied, ``z <- A z + B y + L (omega_applied - C z - D y)``
  (Hanus, Kinnaert and Henrotte 1987), so their states stay consistent with
  the loop instead of winding up open loop. At a change, the new design's
  state gets the smallest correction that makes its output, for the current
  measurement, equal the command applied at the previous sample:
  ``z <- z + C^T (omega_prev - C z - D y) / |C|^2``. The velocity command
  does not jump at the switch and the controller takes over from a state
  near the one it would have had; the torque, the spring's deflection, is
  continuous anyway. The cost is N controllers per sample.
* The desired torque is the caller's: ``e = -K_d(t) phi_L - tau_L`` with the
  commanded ``K_d`` (each design was made for a stiffness target, W_phi = 1).

What is guaranteed: every design of the family is stable and passive on its
own (each was verified when designed; :meth:`ScheduledImpedanceController.check`
re-checks each in the sampled-data loop at the rate with one sample of
delay). What is not: stability for arbitrarily fast switching, which no
frozen-K_d check implies. It is checked, not proved, by simulating K_d ramps
and steps during the hand motion (``tests/test_schedule.py``, which pins the
largest sample-to-sample torque change at a switch); the hysteresis bounds
how often a slowly varying command can switch.

References
----------
Yu and Zou (2017), Section 4 (stiffness cases). W. J. Rugh and J. S. Shamma,
"Research on gain scheduling", Automatica 36 (2000) (frozen-parameter
designs and their limits). R. Hanus, M. Kinnaert and J.-L. Henrotte,
"Conditioning technique, a general anti-windup and bumpless transfer
method", Automatica 23 (1987).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..lti.discretize import discretize
from .runtime import SAFE_OUTPUT, DiscreteImpedanceController

if TYPE_CHECKING:
    from ..design.value import ImpedanceDesign

__all__ = ["ScheduledImpedanceController", "DEFAULT_HYSTERESIS"]

#: Fraction of the spacing of two adjacent designs by which the command must be nearer the
#: new one before the schedule switches.
DEFAULT_HYSTERESIS = 0.25


class ScheduledImpedanceController:
    """A family of stiffness designs run as one controller: ``step(K_d, tau_L, e)``.

    Parameters
    ----------
    designs : sequence of ImpedanceDesign
        At least two, for stiffness targets with distinct K_d on one actuator
        (the same ``params``, B_d = M_d = 0), in any order.
    rate_hz : float
        Loop rate, Hz, > 0 (each design is discretized by Tustin at it, with
        the actuator's ``velocity_limit`` as output saturation).
    hysteresis : float
        Fraction of the spacing of two adjacent designs by which the command
        must be nearer the new one before the schedule switches; in
        [0, 0.5), default :data:`DEFAULT_HYSTERESIS` (0.25).

    Attributes
    ----------
    designs : tuple of ImpedanceDesign
        The designs, sorted by increasing K_d.
    K_d : numpy.ndarray
        The family's stiffnesses, Nm/rad, increasing.
    members : tuple of DiscreteImpedanceController
        Their runtime controllers, in the same order.
    rate_hz : float
        Loop rate, Hz.
    hysteresis : float
        As given (dimensionless).
    params : SEAParameters
        The actuator shared by the designs.
    active : int
        Index of the design in use.
    switches : int
        Changes of design since :meth:`reset`.

    Raises
    ------
    InvalidParameterError
        If ``rate_hz`` is not positive, ``hysteresis`` is outside [0, 0.5),
        fewer than two designs are given, a design has B_d or M_d, the
        designs are for different actuators, or two have the same K_d.
    DiscretizationError
        If ``rate_hz`` is too low for a design's controller
        (:func:`~sea_impedance.lti.discretize.discretize`) or its anti-windup
        cannot be placed.

    References
    ----------
    W. J. Rugh and J. S. Shamma, "Research on gain scheduling", Automatica
    36(10), 1401-1425, 2000. R. Hanus, M. Kinnaert and J.-L. Henrotte,
    "Conditioning technique, a general anti-windup and bumpless transfer
    method", Automatica 23(6), 729-739, 1987.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> def design(fraction):  # a cheap stiffness design: the PI cascade, verified
    ...     target = si.ImpedanceTarget.stiffness(fraction, p)
    ...     K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    ...     return si.make_design(p, target, si.Weights.paper(p, target), K)
    >>> sched = ScheduledImpedanceController([design(0.6), design(0.3)], 1000.0)
    >>> sched.K_d.round(5).tolist()  # Nm/rad, sorted
    [0.01452, 0.02904]
    >>> sched.nearest(0.0225), sched.select(0.0225)  # nearer design 1, but inside the hysteresis
    (1, 0)
    >>> u = sched.step(0.029, 0.0, 0.001)  # K_d (Nm/rad), tau_L (Nm), e (Nm) -> rad/s
    >>> sched.active, sched.switches, abs(u) < 1e-12  # switched; starts from the last command, 0
    (1, 1, True)
    """

    def __init__(self, designs: Sequence[ImpedanceDesign], rate_hz: float, *,
                 hysteresis: float = DEFAULT_HYSTERESIS) -> None:
        rate = finite_float("rate_hz", rate_hz, positive=True)
        h = finite_float("hysteresis", hysteresis, nonnegative=True)
        if h >= 0.5:
            raise InvalidParameterError(
                f"hysteresis={h:g} must be below 0.5 (a fraction of the spacing of two designs; "
                "0.5 would never switch).")
        designs = list(designs)
        if len(designs) < 2:
            raise InvalidParameterError(
                f"a schedule needs at least two designs, got {len(designs)}; sweep kd_fraction "
                "over two or more values.")
        params = designs[0].params
        for d in designs:
            if d.target.B_d != 0.0 or d.target.M_d != 0.0:
                raise InvalidParameterError(
                    f"the schedule is over stiffness targets; a design has B_d={d.target.B_d:g}, "
                    f"M_d={d.target.M_d:g}.")
            if d.params != params:
                raise InvalidParameterError(
                    "every design of a schedule must be for the same actuator (params differ).")
        order = sorted(range(len(designs)), key=lambda i: designs[i].target.K_d)
        kd = np.array([designs[i].target.K_d for i in order])
        if np.any(np.diff(kd) <= 0.0):
            raise InvalidParameterError(
                f"the designs' K_d must be distinct, got {sorted(kd.tolist())} Nm/rad.")
        self.designs = tuple(designs[i] for i in order)
        self.K_d = kd
        self.rate_hz = rate
        self.hysteresis = h
        self.params = params
        self.members = tuple(DiscreteImpedanceController(discretize(d, rate),
                                                         velocity_limit=params.velocity_limit)
                             for d in self.designs)
        # each design's runtime A, B, C, D, L as Python floats, for the tracking and transfer
        self._tables = tuple(
            (np.asarray(c.A, dtype=float).tolist(), np.asarray(c.B, dtype=float).tolist(),
             np.asarray(c.C, dtype=float).reshape(-1).tolist(),
             np.asarray(c.D, dtype=float).reshape(-1).tolist(),
             np.asarray(c.L, dtype=float).reshape(-1).tolist())
            for c in (m.coefficients for m in self.members))
        self.active = 0
        self.switches = 0
        self._last = 0.0
        self._fault = False

    @property
    def dt(self) -> float:
        """Sample period, s."""
        return 1.0 / self.rate_hz

    @property
    def fault(self) -> bool:
        """True once a non-finite command or measurement was seen (latched until reset)."""
        return self._fault or self.members[self.active].fault

    def nearest(self, K_d: float) -> int:
        """The index of the design nearest to ``K_d``.

        Parameters
        ----------
        K_d : float
            Commanded stiffness, Nm/rad.

        Returns
        -------
        int
            Index into :attr:`K_d` (the first of two equally near ones).
        """
        return int(np.argmin(np.abs(self.K_d - K_d)))

    def select(self, K_d: float) -> int:
        """The design to use for the command ``K_d`` from the active one (with hysteresis).

        The active design is kept while the nearest one is adjacent to it and
        the command is nearer that one by at most ``hysteresis`` times their
        spacing; otherwise the nearest design is chosen. The state is not
        changed.

        Parameters
        ----------
        K_d : float
            Commanded stiffness, Nm/rad.

        Returns
        -------
        int
            Index of the design to use.
        """
        i, j = self.active, self.nearest(K_d)
        if j == i:
            return i
        if abs(j - i) == 1:
            gap = abs(self.K_d[j] - self.K_d[i])
            if abs(K_d - self.K_d[i]) - abs(K_d - self.K_d[j]) <= self.hysteresis * gap:
                return i
        return j

    def reset(self, K_d: float | None = None) -> None:
        """Zero every design's state, clear the faults, start with the design nearest ``K_d``.

        A K_d that is not finite raises here; the exported ``init``, which
        cannot raise, starts with the first design instead.

        Parameters
        ----------
        K_d : float, optional
            Commanded stiffness, Nm/rad; default None: the first (softest) design.

        Raises
        ------
        InvalidParameterError
            If ``K_d`` is given and is not a finite number.
        """
        for m in self.members:
            m.reset()
        self.active = 0 if K_d is None else self.nearest(finite_float("K_d", K_d))
        self.switches = 0
        self._last = 0.0
        self._fault = False

    def transfer_state(self, index: int, output: float, tau_L: float, e: float
                       ) -> list[float]:
        """The state a switch to design ``index`` sets: the nearest one whose output is ``output``.

        ``z + C^T (output - C z - D y) / |C|^2`` from the design's current
        (tracking) runtime state ``z``, with the arithmetic of the C code in
        its order; ``z`` unchanged when ``C = 0``. Nothing is changed.

        Parameters
        ----------
        index : int
            The design, an index into :attr:`members`.
        output : float
            The command the design's output must equal, rad/s.
        tau_L, e : float
            The measurement ``y`` of the sample, Nm.

        Returns
        -------
        list of float
            The runtime state (:attr:`DiscreteImpedanceController.runtime_state`
            coordinates), one entry per state of the design.
        """
        A, B, C, D, L = self._tables[index]
        z = list(self.members[index].runtime_state)
        norm2 = cz = 0.0
        for c, x in zip(C, z, strict=True):
            norm2 += c * c
            cz += c * x
        rhs = output - cz - (D[0] * tau_L + D[1] * e)
        return [x + c * (rhs / norm2) if norm2 > 0.0 else x for c, x in zip(C, z, strict=True)]

    def _track(self, index: int, tau_L: float, e: float, applied: float) -> bool:
        """An inactive design follows the loop: ``z <- A z + B y + L (applied - C z - D y)``,
        its anti-windup form with the command actually applied (the arithmetic of the C code,
        in its order). False, and the state untouched, when the result is not finite."""
        A, B, C, D, L = self._tables[index]
        z = self.members[index].runtime_state
        u = D[0] * tau_L + D[1] * e
        for c, x in zip(C, z, strict=True):
            u += c * x
        nxt = []
        for row, b, gain in zip(A, B, L, strict=True):
            acc = b[0] * tau_L + b[1] * e + gain * (applied - u)
            for a, x in zip(row, z, strict=True):
                acc += a * x
            nxt.append(acc)
        if not all(math.isfinite(v) for v in nxt):
            return False
        if nxt:
            self.members[index].set_runtime_state(nxt)
        return True

    def step(self, K_d: float, tau_L: float, e: float) -> float:
        """One sample: commanded stiffness, measured torque and error -> velocity command.

        Selects the design (:meth:`select`), transfers the state at a change
        (:meth:`transfer_state` from the previous command), steps it and lets
        every other design track the command applied. A non-finite input, or
        a non-finite state of a tracking design, returns :data:`SAFE_OUTPUT`
        (0 rad/s) and latches the fault.

        Parameters
        ----------
        K_d : float
            Commanded stiffness, Nm/rad.
        tau_L : float
            Measured interaction torque, Nm.
        e : float
            Matching error ``-K_d phi_L - tau_L``, Nm, with the commanded K_d.

        Returns
        -------
        float
            The velocity command ``omega_d``, rad/s, within the velocity limit.
        """
        if self.fault or not (math.isfinite(K_d) and math.isfinite(tau_L) and math.isfinite(e)):
            self._fault = True
            return SAFE_OUTPUT
        j = self.select(K_d)
        if j != self.active:
            z = self.transfer_state(j, self._last, tau_L, e)
            if not all(math.isfinite(v) for v in z):
                self._fault = True
                return SAFE_OUTPUT
            if z:
                self.members[j].set_runtime_state(z)
            self.active = j
            self.switches += 1
        u = self.members[j].step(tau_L, e)
        if self.members[j].fault:
            return SAFE_OUTPUT
        for i in range(len(self.members)):
            if i != j and not self._track(i, tau_L, e, u):
                self._fault = True
                return SAFE_OUTPUT
        self._last = u
        return u

    def check(self) -> list[dict[str, Any]]:
        """Each design on its own in the sampled-data loop at the rate with one sample of delay.

        See :func:`~sea_impedance.loop.sampled.sampled_data_check`; a frozen-K_d
        check, which says nothing about fast switching.

        Returns
        -------
        list of dict
            One per design, in the order of :attr:`K_d`: ``"K_d"`` (Nm/rad),
            ``"stable"`` (bool), ``"spectral_radius"`` of the sampled loop
            (dimensionless), ``"max_error_Nm"`` and
            ``"max_velocity_command_rad_s"`` for the paper's 2 rad, 2 Hz hand
            motion.
        """
        from ..loop.sampled import sampled_data_check

        out = []
        for kd, d in zip(self.K_d, self.designs, strict=True):
            c = sampled_data_check(d, self.rate_hz, computation_delay=True)
            out.append({"K_d": float(kd), "stable": c.stable, "spectral_radius": c.spectral_radius,
                        "max_error_Nm": c.discrete_max_error,
                        "max_velocity_command_rad_s": c.discrete_max_velocity_command})
        return out


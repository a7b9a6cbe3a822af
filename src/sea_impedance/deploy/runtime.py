"""The discrete impedance controller as it runs in the real-time loop.

One call of :meth:`DiscreteImpedanceController.step` per sample takes the
measured interaction torque ``tau_L`` and the matching error
``e = tau_d - tau_L`` (both Nm) and returns the motor velocity command
``omega_d`` (rad/s), saturated at the motor velocity limit, with anti-windup
and a latched fault on non-finite data.

The arithmetic of one step is written once, as a short straight-line
*program* of linear combinations (:func:`step_program`), and rendered both to
Python (compiled once per controller, so a step costs a few hundred ns of
plain float arithmetic) and to C (:mod:`.export_c`). Both renderings use the
same coefficients, written so that they round-trip exactly, and the same
order of operations, so the Python and C controllers agree to the last bit
on IEEE-754 hardware without fused multiply-add contraction.

References
----------
K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
Section 9.4 (anti-windup for a controller in state-space form: the observer
form ``x[k+1] = Ad x + Bd y + L (sat(u) - u)``). P. Hippe, *Windup in
Control*, Springer 2006, ch. 2-3.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.signal import place_poles

from .._validation import finite_float
from ..errors import DimensionError, DiscretizationError, InvalidParameterError
from ..lti.discretize import DiscreteController

__all__ = [
    "DiscreteImpedanceController",
    "RuntimeCoefficients",
    "runtime_coefficients",
    "step_program",
    "StepProgram",
    "DEFAULT_ANTIWINDUP_BANDWIDTH",
    "SAFE_OUTPUT",
]

DEFAULT_ANTIWINDUP_BANDWIDTH = 10.0
"""rad/s. Controller modes slower than this are sped up to it while the output
saturates (time constant 0.1 s, a fifth of the 2 Hz hand motion's period),
which keeps the near-integrator inherited from W_e (pole near -0.3 rad/s)
from winding up; faster modes are left untouched."""

SAFE_OUTPUT = 0.0
"""rad/s: the velocity command returned while a fault is latched (motor at rest;
the spring keeps the handle compliant)."""


@dataclass(frozen=True, eq=False)
class RuntimeCoefficients:
    """Everything one step needs, in the runtime coordinates ``z = T^-1 x``.

    ``u = C z + D y``; ``u_s = clip(u, -limit, limit)``;
    ``z[k+1] = A z + B y + L (u_s - u)``, ``y = [tau_L, e]`` (Nm), ``u``
    and ``u_s`` in rad/s. Made by :func:`runtime_coefficients`; the arrays
    are read-only.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        The controller in runtime coordinates (a real block-diagonal modal
        form when the eigenvectors are well conditioned, else those of the
        source). Shapes (n, n), (n, 2), (1, n), (1, 2); ``C`` in rad/s per
        state unit, ``D`` in (rad/s)/Nm, ``B`` in state units per Nm.
    L : numpy.ndarray
        Anti-windup gain, shape (n,), state units per rad/s; zero for the
        modes that are not moved.
    T : numpy.ndarray
        ``x = T z`` maps runtime to source coordinates (``DiscreteController``'s),
        shape (n, n).
    velocity_limit : float
        Output saturation, rad/s.
    antiwindup_bandwidth : float
        rad/s (0: anti-windup off); see :data:`DEFAULT_ANTIWINDUP_BANDWIDTH`.
    antiwindup_poles : numpy.ndarray
        Eigenvalues of ``A - L C`` (z-plane, dimensionless): the controller's
        dynamics while saturated.
    modal : bool
        Whether the runtime coordinates are the modal form.
    discrete : DiscreteController
        The controller these coefficients realize.

    See Also
    --------
    runtime_coefficients, step_program

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> co = runtime_coefficients(dc)
    >>> co.nstates, co.modal, co.velocity_limit
    (1, True, 44.0)
    >>> round(float(abs(co.antiwindup_poles[0])), 6)  # the PI's integrator moved to exp(-10 rad/s * 1 ms)
    0.99005
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    L: np.ndarray
    T: np.ndarray
    velocity_limit: float
    antiwindup_bandwidth: float
    antiwindup_poles: np.ndarray
    modal: bool
    discrete: DiscreteController

    @property
    def nstates(self) -> int:
        """Number of controller states ``n``."""
        return int(self.A.shape[0])

    @property
    def dt(self) -> float:
        """Sample period, s."""
        return self.discrete.dt


def _real_modal_form(Ad: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(T, M)`` with ``Ad T = T M`` and M real block diagonal, or None if ill conditioned."""
    n = Ad.shape[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 0))
    lam, V = np.linalg.eig(Ad)
    cols: list[np.ndarray] = []
    M = np.zeros((n, n))
    used = np.zeros(n, dtype=bool)
    scale = max(1.0, float(np.max(np.abs(lam))))
    for i in range(n):
        if used[i]:
            continue
        used[i] = True
        if abs(lam[i].imag) <= 1e-13 * scale:
            k = len(cols)
            M[k, k] = lam[i].real
            cols.append(V[:, i].real / np.linalg.norm(V[:, i].real))
            continue
        # the conjugate partner
        partners = [j for j in range(n) if not used[j]
                    and abs(lam[j] - np.conj(lam[i])) <= 1e-9 * scale]
        if not partners:
            return None
        used[partners[0]] = True
        v = V[:, i] if lam[i].imag > 0 else np.conj(V[:, i])
        lr = lam[i] if lam[i].imag > 0 else np.conj(lam[i])
        vr, vi = v.real, v.imag
        theta = 0.5 * math.atan2(-2.0 * float(vr @ vi), float(vr @ vr - vi @ vi))
        v = v * np.exp(1j * theta)  # makes the real and imaginary parts orthogonal
        vr, vi = v.real, v.imag
        k = len(cols)
        M[k:k + 2, k:k + 2] = [[lr.real, lr.imag], [-lr.imag, lr.real]]
        # one common scale for both columns keeps the rotation form of the block
        norm = float(np.linalg.norm(v))
        cols.extend([vr / norm, vi / norm])
    T = np.column_stack(cols)
    if np.linalg.cond(T) > 1e8:
        return None
    return T, M


def _antiwindup_gain(A: np.ndarray, C: np.ndarray, dt: float, bandwidth: float
                     ) -> np.ndarray:
    """L placing the poles of ``A - L C``: modes slower than ``bandwidth`` moved to it."""
    n = A.shape[0]
    if n == 0:
        return np.zeros(0)
    lam = np.linalg.eigvals(A)
    target = lam.astype(complex).copy()
    moved = False
    for i, z in enumerate(lam):
        if abs(z) < 1e-12:
            continue
        s = np.log(complex(z)) / dt
        if abs(s) < bandwidth:
            target[i] = np.exp(s * (bandwidth / abs(s)) * dt) if abs(s) > 0 else np.exp(
                -bandwidth * dt)
            moved = True
    if not moved:
        return np.zeros(n)
    # keep the placed poles distinct (single-output placement needs it)
    for i in range(n):
        for j in range(i):
            if abs(target[i] - target[j]) < 1e-9 and abs(target[i].imag) < 1e-12:
                target[i] = target[i] * (1.0 - 1e-4 * (i + 1))
    try:
        gain = place_poles(A.T, C.T, target).gain_matrix.T
    except ValueError as exc:
        raise DiscretizationError(
            f"cannot place the anti-windup poles at {bandwidth:g} rad/s ({exc}); a slow "
            "controller mode is not observable from its output. Lower antiwindup_bandwidth "
            "below the slow mode or pass antiwindup_bandwidth=0 to disable anti-windup."
        ) from None
    L = np.asarray(gain, dtype=float).reshape(n)
    # In modal coordinates the exact gain is zero outside the moved modes; drop the
    # rounding residue there so the step carries no meaningless terms.
    L[np.abs(L) <= 1e-12 * float(np.max(np.abs(L)))] = 0.0
    return L


def runtime_coefficients(discrete: DiscreteController, *, velocity_limit: float | None = None,
                         antiwindup_bandwidth: float = DEFAULT_ANTIWINDUP_BANDWIDTH
                         ) -> RuntimeCoefficients:
    """The coefficients of the runtime step for ``discrete``.

    The controller is brought to a real block-diagonal modal form (kept in
    the source coordinates when its eigenvectors are ill conditioned) and the
    anti-windup gain ``L`` is placed so that the modes of ``A - L C`` slower
    than ``antiwindup_bandwidth`` move to it.

    Parameters
    ----------
    discrete : DiscreteController
        A controller ``[tau_L, e] -> omega_d`` (Nm, Nm -> rad/s) from
        :func:`~sea_impedance.lti.discretize.discretize`.
    velocity_limit : float, optional
        Output saturation, rad/s, > 0. Defaults to ``discrete.velocity_limit``;
        one of the two must be given.
    antiwindup_bandwidth : float
        rad/s, >= 0 (0 disables anti-windup); default
        :data:`DEFAULT_ANTIWINDUP_BANDWIDTH` (10 rad/s).

    Returns
    -------
    RuntimeCoefficients
        The step's matrices in runtime coordinates, with the limit and the
        anti-windup gain.

    Raises
    ------
    InvalidParameterError
        If ``discrete`` is not a ``DiscreteController``, if no velocity limit
        is given either way, or if the limit is not positive and finite or the
        bandwidth is negative or not finite.
    DimensionError
        If the controller does not have 2 inputs and 1 output.
    DiscretizationError
        If the anti-windup poles cannot be placed (a slow mode not observable
        from the output).

    References
    ----------
    K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
    Prentice Hall, 1997, Section 9.4 (anti-windup in observer form).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> co = runtime_coefficients(dc)
    >>> co.D.tolist()  # Tustin: kp + ki dt / 2 from e
    [[0.0, 201.0]]
    >>> co.L.shape
    (1,)
    """
    if not isinstance(discrete, DiscreteController):
        raise InvalidParameterError(
            f"expected a DiscreteController (from discretize), got {type(discrete).__name__}."
        )
    if discrete.ninputs != 2 or discrete.noutputs != 1:
        raise DimensionError(
            f"the runtime controller maps [tau_L, e] to omega_d (2 inputs, 1 output); this "
            f"controller has {discrete.ninputs} inputs and {discrete.noutputs} outputs."
        )
    limit = velocity_limit if velocity_limit is not None else discrete.velocity_limit
    if limit is None:
        raise InvalidParameterError(
            "no velocity limit: pass velocity_limit (rad/s), e.g. params.velocity_limit, or "
            "give it to discretize(..., velocity_limit=...)."
        )
    limit = finite_float("velocity_limit (rad/s)", limit, positive=True)
    bandwidth = finite_float("antiwindup_bandwidth (rad/s)", antiwindup_bandwidth,
                             nonnegative=True)
    Ad, Bd, Cd, Dd = (np.array(m, dtype=float) for m in (discrete.Ad, discrete.Bd,
                                                          discrete.Cd, discrete.Dd))
    modal = _real_modal_form(Ad)
    if modal is not None:
        T, A = modal
        Tinv = np.linalg.inv(T)
        B, C = Tinv @ Bd, Cd @ T
    else:
        n = Ad.shape[0]
        T, A, B, C = np.eye(n), Ad, Bd, Cd
    L = _antiwindup_gain(A, C, discrete.dt, bandwidth) if bandwidth > 0 else np.zeros(
        A.shape[0])
    poles = np.linalg.eigvals(A - np.outer(L, C)) if A.size else np.array([], dtype=complex)
    out = {}
    for name, value in (("A", A), ("B", B), ("C", C), ("D", Dd), ("L", L), ("T", T),
                        ("antiwindup_poles", poles)):
        arr = np.array(value)
        arr.flags.writeable = False
        out[name] = arr
    return RuntimeCoefficients(velocity_limit=limit, antiwindup_bandwidth=bandwidth,
                               modal=modal is not None, discrete=discrete, **out)


# ----------------------------------------------------------------------------------------------
# The step as a straight-line program, rendered to Python here and to C in export_c
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StepProgram:
    """One controller step as linear combinations over named scalars.

    Variables: ``x0 .. x{n-1}`` (state, runtime coordinates), ``tau_L``,
    ``e`` (inputs, Nm), ``w`` (saturation excess ``u_s - u``, rad/s). Each
    combination is a tuple of ``(coefficient, variable)`` terms summed left
    to right; the Python step and the C export render the same terms in the
    same order.

    Attributes
    ----------
    output : tuple of (float, str)
        Terms of the unsaturated output ``u``, rad/s.
    updates : tuple of tuple of (float, str)
        Terms of each next state ``n0 .. n{n-1}``.
    velocity_limit : float
        Output saturation, rad/s.
    safe_output : float
        Output returned while faulted, rad/s (:data:`SAFE_OUTPUT`).

    See Also
    --------
    step_program

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> prog = step_program(runtime_coefficients(dc))
    >>> prog.output
    ((20.0, 'x0'), (201.0, 'e'))
    >>> prog.nstates, prog.velocity_limit, prog.safe_output
    (1, 44.0, 0.0)
    """

    output: tuple[tuple[float, str], ...]
    updates: tuple[tuple[tuple[float, str], ...], ...]
    velocity_limit: float
    safe_output: float

    @property
    def nstates(self) -> int:
        """Number of controller states ``n``."""
        return len(self.updates)


def step_program(coeffs: RuntimeCoefficients) -> StepProgram:
    """The straight-line program of one step (exact zeros dropped).

    Parameters
    ----------
    coeffs : RuntimeCoefficients
        From :func:`runtime_coefficients`.

    Returns
    -------
    StepProgram
        The output terms ``C z + D y`` and the state-update terms
        ``A z + B y + L w``, with every coefficient that is exactly 0 left out.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> prog = step_program(runtime_coefficients(dc))
    >>> prog.updates  # the integrator: z + 0.1 e + L w
    (((1.0, 'x0'), (0.1, 'e'), (0.000497..., 'w')),)
    """
    n = coeffs.nstates
    xs = [f"x{j}" for j in range(n)]

    def terms(pairs: Sequence[tuple[float, str]]) -> tuple[tuple[float, str], ...]:
        return tuple((float(c), v) for c, v in pairs if float(c) != 0.0)

    output = terms([*zip(coeffs.C[0], xs, strict=True),
                    (coeffs.D[0, 0], "tau_L"), (coeffs.D[0, 1], "e")])
    updates = tuple(
        terms([*zip(coeffs.A[i], xs, strict=True), (coeffs.B[i, 0], "tau_L"),
               (coeffs.B[i, 1], "e"), (coeffs.L[i], "w")])
        for i in range(n)
    )
    return StepProgram(output=output, updates=updates, velocity_limit=coeffs.velocity_limit,
                       safe_output=SAFE_OUTPUT)


def render_sum(terms: Sequence[tuple[float, str]], number: Callable[[float], str]) -> str:
    """``c0 * v0 + c1 * v1 + ...`` with negative coefficients in parentheses; ``0.0`` if empty."""
    if not terms:
        return number(0.0)
    parts = []
    for c, v in terms:
        text = number(c)
        parts.append(f"({text}) * {v}" if text.startswith("-") else f"{text} * {v}")
    return " + ".join(parts)


_PY_TEMPLATE = '''\
def step(tau_L, e):
    if fault[0] or (tau_L - tau_L) != 0.0 or (e - e) != 0.0:
        fault[0] = True
        return {safe}
{load}
    u = {output}
    if u - u != 0.0:
        fault[0] = True
        return {safe}
    us = {lim} if u > {lim} else ({neg_lim} if u < {neg_lim} else u)
    w = us - u
{updates}
    t = {total}
    if t - t != 0.0:
        fault[0] = True
        return {safe}
{store}
    return us
'''


def _python_source(program: StepProgram) -> str:
    n = program.nstates
    lim = repr(program.velocity_limit)
    load = "\n".join(f"    x{j} = z[{j}]" for j in range(n)) or "    pass"
    updates = "\n".join(f"    n{j} = {render_sum(t, repr)}" for j, t in enumerate(program.updates))
    store = "\n".join(f"    z[{j}] = n{j}" for j in range(n)) or "    pass"
    total = " + ".join(f"n{j}" for j in range(n)) or "0.0"
    return _PY_TEMPLATE.format(safe=repr(program.safe_output), load=load,
                               output=render_sum(program.output, repr), lim=lim,
                               neg_lim=repr(-program.velocity_limit), updates=updates or "",
                               total=total, store=store)


def _compile_step(program: StepProgram, z: list[float], fault: list[bool]
                  ) -> Callable[[float, float], float]:
    namespace: dict[str, Any] = {"z": z, "fault": fault}
    code = compile(_python_source(program), "<sea_impedance runtime step>", "exec")
    exec(code, namespace)  # noqa: S102 - source generated above from floats only
    step: Callable[[float, float], float] = namespace["step"]
    return step


class DiscreteImpedanceController:
    """Runtime impedance controller: saturation, anti-windup, fault latch, bumpless start.

    Parameters
    ----------
    discrete : DiscreteController
        From :func:`~sea_impedance.lti.discretize.discretize` (inputs
        ``[tau_L, e]`` in Nm, output ``omega_d`` in rad/s).
    velocity_limit : float, optional
        Output saturation, rad/s, > 0; defaults to ``discrete.velocity_limit``
        (one of the two must be given).
    antiwindup_bandwidth : float
        rad/s, >= 0 (0 disables anti-windup); default
        :data:`DEFAULT_ANTIWINDUP_BANDWIDTH` (10 rad/s).
    initial_state : array_like, optional
        State restored by :meth:`reset` without arguments, in the coordinates
        of ``discrete``, shape (n,) (default zeros).

    Attributes
    ----------
    step : callable
        ``step(tau_L, e) -> omega_d``: one sample (Nm, Nm -> rad/s).
    program : StepProgram
        The straight-line program the step was compiled from (shared with
        :func:`~sea_impedance.deploy.export_c.export_c`).

    Raises
    ------
    InvalidParameterError
        As :func:`runtime_coefficients` (no or a bad velocity limit, a
        negative bandwidth, not a ``DiscreteController``), or for an
        ``initial_state`` that is not finite.
    DimensionError
        If the controller is not ``[tau_L, e] -> omega_d`` or
        ``initial_state`` has the wrong size.
    DiscretizationError
        If the anti-windup poles cannot be placed.

    Notes
    -----
    **Step.** ``u = C x + D y`` with ``y = [tau_L, e]``;
    ``omega_d = clip(u, -limit, +limit)``; ``x <- A x + B y + L (omega_d - u)``.

    **Anti-windup (observer / back-calculation form).** The term
    ``L (omega_d - u)`` is zero while the output is inside the limits, so the
    controller is then exactly the discretized design. While it saturates the
    state obeys ``x <- (A - L C) x + (B - L D) y + L omega_d``: the
    controller keeps "observing" the command that was actually applied. ``L``
    places the eigenvalues of ``A - L C`` at those of ``A`` except that modes
    slower than ``antiwindup_bandwidth`` (the near-integrator at about
    -0.3 rad/s inherited from W_e) are moved to that bandwidth. Because
    ``A - L C`` is stable with a fast slowest mode, the state stays bounded
    by the input's size however long the saturation lasts, and the output
    leaves the limit within a few ``1 / antiwindup_bandwidth`` once the
    excitation stops, instead of after several seconds of unwinding.

    **Faults.** If ``tau_L`` or ``e`` is NaN or infinite, or a computed output
    or next state is not finite (overflow), the step returns
    :data:`SAFE_OUTPUT` (0 rad/s), sets :attr:`fault`, and leaves the state
    as it was before the step. The fault is latched: every later step returns
    0 rad/s without touching the state until :meth:`reset` clears it.

    **Bumpless start.** After :meth:`reset` the state is ``x0`` and the first
    output is ``clip(C x0 + D y1)`` for the first measurement ``y1``. With
    the default ``x0 = 0`` and a ZOH-discretized controller (``D = 0``) the
    first command is exactly 0 rad/s whatever the measurement, so a motor at
    rest sees no step. With Tustin (``D != 0``) use
    ``reset(output=omega_now, measurement=(tau_L_now, e_now))``: it sets ``x0``
    to the minimum-norm state with ``C x0 + D y0 = omega_now``, so the first
    output equals ``omega_now`` (to rounding) when the first step receives
    ``y0``.

    **Speed.** The step is compiled once into straight-line Python float
    arithmetic over a modal (block-diagonal) realization; see the module
    docstring. ``step`` is an instance attribute bound to that function.

    References
    ----------
    K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
    Prentice Hall, 1997, Section 9.4 (anti-windup in observer form).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> ctrl = DiscreteImpedanceController(dc)
    >>> ctrl
    DiscreteImpedanceController(rate=1000 Hz, method='tustin', states=1, limit=44 rad/s, fault=False)
    >>> round(ctrl.step(0.0, 0.01), 6)  # tau_L = 0 Nm, e = 0.01 Nm -> rad/s
    2.01
    >>> ctrl.step(float("nan"), 0.0), ctrl.fault  # latched fault, safe output
    (0.0, True)
    >>> ctrl.reset()
    >>> ctrl.fault
    False
    """

    step: Callable[[float, float], float]

    def __init__(self, discrete: DiscreteController, *, velocity_limit: float | None = None,
                 antiwindup_bandwidth: float = DEFAULT_ANTIWINDUP_BANDWIDTH,
                 initial_state: Sequence[float] | np.ndarray | None = None) -> None:
        self._coeffs = runtime_coefficients(discrete, velocity_limit=velocity_limit,
                                            antiwindup_bandwidth=antiwindup_bandwidth)
        self._Tinv = np.linalg.inv(self._coeffs.T) if self._coeffs.nstates else np.zeros((0, 0))
        self._initial = self._checked_state(initial_state) if initial_state is not None else (
            np.zeros(self._coeffs.nstates))
        self._z: list[float] = [0.0] * self._coeffs.nstates
        self._fault: list[bool] = [False]
        self.program = step_program(self._coeffs)
        self.step = _compile_step(self.program, self._z, self._fault)
        self.step.__doc__ = ("step(tau_L, e) -> omega_d: one sample; tau_L and e in Nm, the "
                             "returned velocity command in rad/s.")
        self.reset()

    # -- configuration -------------------------------------------------------------------------

    @property
    def coefficients(self) -> RuntimeCoefficients:
        """The runtime coefficients the step uses (:func:`runtime_coefficients`)."""
        return self._coeffs

    @property
    def discrete(self) -> DiscreteController:
        """The discrete controller this runtime realizes."""
        return self._coeffs.discrete

    @property
    def velocity_limit(self) -> float:
        """Output saturation, rad/s."""
        return self._coeffs.velocity_limit

    @property
    def dt(self) -> float:
        """Sample period, s."""
        return self._coeffs.dt

    # -- state ---------------------------------------------------------------------------------

    @property
    def fault(self) -> bool:
        """True once a non-finite input or result was seen (latched until :meth:`reset`)."""
        return self._fault[0]

    @property
    def state(self) -> np.ndarray:
        """The controller state in the coordinates of :attr:`discrete` (a copy)."""
        return self._coeffs.T @ np.array(self._z, dtype=float)

    @property
    def runtime_state(self) -> tuple[float, ...]:
        """The state in the runtime (modal) coordinates, as used by the step and the C code."""
        return tuple(self._z)

    def _checked_state(self, state: Any) -> np.ndarray:
        arr = np.asarray(state, dtype=float).reshape(-1)
        if arr.size != self._coeffs.nstates:
            raise DimensionError(
                f"the controller has {self._coeffs.nstates} states; got a state of size "
                f"{arr.size}."
            )
        if not np.all(np.isfinite(arr)):
            raise InvalidParameterError(f"the state must be finite, got {arr.tolist()}.")
        return arr

    def reset(self, *, state: Sequence[float] | np.ndarray | None = None,
              output: float | None = None,
              measurement: tuple[float, float] = (0.0, 0.0)) -> None:
        """Clear the fault and set the state.

        Parameters
        ----------
        state : array_like, optional
            New state in the coordinates of :attr:`discrete`. Default: the
            constructor's ``initial_state`` (zeros).
        output : float, optional
            Bumpless start: the first output wanted, rad/s, within the limit.
            Sets the minimum-norm state ``x0`` with ``C x0 + D y0 = output``
            for ``y0 = measurement``. Exclusive with ``state``.
        measurement : (float, float)
            ``y0 = (tau_L, e)``, Nm, the measurement expected at the first step
            (used with ``output`` only); default ``(0.0, 0.0)``.

        Raises
        ------
        InvalidParameterError
            If both ``state`` and ``output`` are given, if ``state`` is not
            finite, or for a bad bumpless request (see :meth:`bumpless_state`).
        DimensionError
            If ``state`` does not have one entry per controller state.
        """
        if state is not None and output is not None:
            raise InvalidParameterError("give either state or output to reset(), not both.")
        if output is not None:
            x0 = self.bumpless_state(output, measurement)
        elif state is not None:
            x0 = self._checked_state(state)
        else:
            x0 = self._initial
        z = self._Tinv @ x0 if x0.size else x0
        self._z[:] = [float(v) for v in z]
        self._fault[0] = False

    def set_runtime_state(self, z: Sequence[float] | np.ndarray) -> None:
        """Set the state in the runtime (modal) coordinates, as the step and the C code hold it.

        The fault flag is left as it is.

        Parameters
        ----------
        z : array_like
            The new state in runtime coordinates (:attr:`runtime_state`), shape (n,).

        Raises
        ------
        DimensionError
            If ``z`` does not have one entry per controller state.
        InvalidParameterError
            If an entry of ``z`` is not finite.
        """
        arr = np.asarray(z, dtype=float).reshape(-1)
        if arr.size != self._coeffs.nstates:
            raise DimensionError(
                f"the controller has {self._coeffs.nstates} states; got a state of size "
                f"{arr.size}.")
        if not np.all(np.isfinite(arr)):
            raise InvalidParameterError(f"the state must be finite, got {arr.tolist()}.")
        self._z[:] = [float(v) for v in arr]

    def bumpless_state(self, output: float, measurement: tuple[float, float] = (0.0, 0.0)
                       ) -> np.ndarray:
        """Minimum-norm state ``x0`` (source coordinates) with ``C x0 + D y0 = output``.

        ``x0 = C^T (output - D y0) / |C|^2`` with the source matrices ``Cd``,
        ``Dd``; the zero state when the output does not depend on the state
        and ``D y0`` already equals ``output``.

        Parameters
        ----------
        output : float
            The first output wanted, rad/s, within ``+-velocity_limit``.
        measurement : (float, float)
            ``y0 = (tau_L, e)``, Nm, the measurement of the first step;
            default ``(0.0, 0.0)``.

        Returns
        -------
        numpy.ndarray
            ``x0``, shape (n,), in the coordinates of :attr:`discrete`.

        Raises
        ------
        InvalidParameterError
            If ``output`` is not finite or exceeds the velocity limit, if
            ``measurement`` is not a pair of finite numbers, or if the output
            does not depend on the state and ``D y0`` differs from ``output``.
        """
        u0 = finite_float("bumpless output (rad/s)", output)
        if abs(u0) > self.velocity_limit:
            raise InvalidParameterError(
                f"bumpless output {u0:g} rad/s is outside the velocity limit "
                f"+-{self.velocity_limit:g} rad/s."
            )
        try:
            y0 = np.array([finite_float("measurement tau_L (Nm)", measurement[0]),
                           finite_float("measurement e (Nm)", measurement[1])])
        except (TypeError, IndexError):
            raise InvalidParameterError(
                f"measurement must be a pair (tau_L, e) in Nm, got {measurement!r}."
            ) from None
        dc = self.discrete
        Cd = np.asarray(dc.Cd, dtype=float)[0]
        rhs = u0 - float(np.asarray(dc.Dd, dtype=float)[0] @ y0)
        norm2 = float(Cd @ Cd)
        if norm2 == 0.0:
            if abs(rhs) > 1e-12 * max(1.0, abs(u0)):
                raise InvalidParameterError(
                    "the controller output does not depend on its state; a bumpless output of "
                    f"{u0:g} rad/s cannot be set for this measurement."
                )
            return np.zeros(dc.nstates)
        return Cd * (rhs / norm2)

    # -- conveniences --------------------------------------------------------------------------

    def run(self, tau_L: Sequence[float] | np.ndarray, e: Sequence[float] | np.ndarray
            ) -> np.ndarray:
        """Step through two equally long sequences from the current state.

        The state and the fault flag carry over from earlier steps; call
        :meth:`reset` first for a run from rest.

        Parameters
        ----------
        tau_L : array_like
            Measured interaction torque per sample, Nm.
        e : array_like
            Matching error ``tau_d - tau_L`` per sample, Nm; as long as ``tau_L``.

        Returns
        -------
        numpy.ndarray
            The velocity commands ``omega_d``, rad/s, one per sample.

        Raises
        ------
        DimensionError
            If ``tau_L`` and ``e`` differ in length.
        """
        t = np.asarray(tau_L, dtype=float).reshape(-1)
        err = np.asarray(e, dtype=float).reshape(-1)
        if t.shape != err.shape:
            raise DimensionError(
                f"tau_L and e must have the same length, got {t.size} and {err.size}."
            )
        step = self.step
        return np.array([step(a, b) for a, b in zip(t.tolist(), err.tolist(), strict=True)])

    def __repr__(self) -> str:
        return (f"DiscreteImpedanceController(rate={self.discrete.rate_hz:g} Hz, "
                f"method={self.discrete.method!r}, states={self._coeffs.nstates}, "
                f"limit={self.velocity_limit:g} rad/s, fault={self.fault})")

"""Error hierarchy of sea-impedance.

Every error the package raises derives from :class:`SeaImpedanceError`.
Bad input derives from :class:`ValueError` as well, numerical failures from
:class:`RuntimeError`, so callers may catch either the package's own base
class or the builtin they already know.
"""

from __future__ import annotations

__all__ = [
    "SeaImpedanceError",
    "InvalidParameterError",
    "DimensionError",
    "WeightError",
    "AssumptionError",
    "InfeasibleSpecificationError",
    "SolverError",
    "VerificationError",
    "DiscretizationError",
]


class SeaImpedanceError(Exception):
    """Base class of every error raised by sea-impedance.

    The package never raises it directly, only its subclasses; catch it to
    handle any of them. Bases: :class:`Exception`.

    Examples
    --------
    >>> from sea_impedance.errors import SeaImpedanceError
    >>> from sea_impedance.identify import excitation
    >>> try:
    ...     excitation("sine")
    ... except SeaImpedanceError as err:
    ...     print(type(err).__name__, "-", err)
    InvalidParameterError - unknown excitation kind 'sine'; choose one of multisine, chirp, prbs.
    """


class InvalidParameterError(SeaImpedanceError, ValueError):
    """A value given by the user is out of range, not finite or of the wrong kind.

    Raised by the checks of every public entry point: a parameter that is not
    positive or not finite, an unknown option, a rig log that fails a check,
    an estimate the log does not determine. Its messages name the value, its
    unit and the fix. Bases: :class:`SeaImpedanceError`, :class:`ValueError`.

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> try:
    ...     SEAParameters.paper().replace(K_s=-1.0)
    ... except ValueError as err:
    ...     print(type(err).__name__, "-", err)
    InvalidParameterError - SEAParameters.K_s (spring stiffness, Nm/rad) must be positive, got -1.0; ...
    """


class DimensionError(InvalidParameterError):
    """Matrix or channel sizes that do not fit together.

    Raised for state-space matrices of inconsistent shapes, a channel or
    partition a system does not have, or signals of mismatched lengths.
    Bases: :class:`InvalidParameterError` (so also :class:`ValueError`).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.lti import siso_response
    >>> try:
    ...     siso_response(control.tf([1.0], [1.0, 1.0]), [1j], output=1)
    ... except ValueError as err:
    ...     print(type(err).__name__, "-", err)
    DimensionError - the system has 1 output(s) and 1 input(s); channel (1, 0) does not exist.
    """


class WeightError(InvalidParameterError):
    """A weighting function that is improper, unstable or otherwise unusable.

    Raised when a weight of the synthesis is not SISO, not continuous-time,
    improper, unstable, zero or non-finite, or when the reference model
    ``P_d W_phi`` it forms is improper. Bases: :class:`InvalidParameterError`
    (so also :class:`ValueError`).

    Examples
    --------
    >>> from sea_impedance.model.weights import lowpass
    >>> try:
    ...     lowpass(500.0, order=9)
    ... except ValueError as err:
    ...     print(type(err).__name__, "-", err)
    WeightError - low-pass order must be an integer from 0 to 8, got 9.
    """


class AssumptionError(SeaImpedanceError, ValueError):
    """The generalized plant violates an assumption of the synthesis.

    For example it is not stabilizable from the control input, not detectable
    from the measurements, a feedthrough makes the H2 norm infinite, or the
    loop with the controller's feedthrough is ill posed. Raised by the
    synthesis functions before any solve. Bases: :class:`SeaImpedanceError`,
    :class:`ValueError`.

    Examples
    --------
    An unstable mode that the control input does not reach:

    >>> import control
    >>> from sea_impedance.synthesis import hinf_synthesis
    >>> P = control.ss([[1.0]], [[1.0, 0.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    >>> try:
    ...     hinf_synthesis(P, n_meas=1, n_ctrl=1)
    ... except ValueError as err:
    ...     print(type(err).__name__, "-", err)
    AssumptionError - the plant is not stabilizable from the control input: mode(s) 1+0j ...
    """


class InfeasibleSpecificationError(SeaImpedanceError, ValueError):
    """No controller meets the requested bounds.

    Raised by the synthesis and design functions when the norm bounds asked
    for (``gamma_inf``, ``gamma_2``; the paper's ``gamma_e``, ``gamma_u``)
    or the checks of a specification cannot all be met, and by the analysis
    programs when no feedback or feedforward meets their bounds. Bases:
    :class:`SeaImpedanceError`, :class:`ValueError`.

    Parameters
    ----------
    message : str
        The error message: what could not be met, and what to relax.
    quantity : str, optional
        Which bound could not be met (stored as :attr:`quantity`).
    best_achievable : float, optional
        The lowest value of that bound that can be met, when known, in the
        bound's unit (stored as :attr:`best_achievable`).

    Attributes
    ----------
    quantity : str
        Which bound could not be met: ``"gamma_inf"`` or ``"gamma_2"`` from
        the synthesis functions, ``"gamma_e"`` or ``"gamma_u"`` from
        :func:`~sea_impedance.design_impedance_controller`, the binding check
        of a specification design, ``"passivity"`` or ``"sensitivity"`` from
        the analysis programs; ``""`` when not known.
    best_achievable : float or None
        The lowest value of the bound that can be met, when it is known.

    References
    ----------
    C. Scherer, P. Gahinet and M. Chilali, "Multiobjective output-feedback
    control via LMI optimization", IEEE TAC 42(7), 896-911, 1997.

    Examples
    --------
    A direct feedthrough of 1 from ``w`` to ``z_inf`` that no controller can
    change makes any ``gamma_inf`` below 1 infeasible:

    >>> import control
    >>> from sea_impedance.synthesis import mixed_synthesis
    >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0], [1.0]],
    ...                [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    >>> try:
    ...     mixed_synthesis(P, n_meas=1, n_ctrl=1, n_z2=1, gamma_inf=0.5)
    ... except ValueError as err:
    ...     print(type(err).__name__, err.quantity, err.best_achievable)
    InfeasibleSpecificationError gamma_inf 1.0
    """

    def __init__(self, message: str, *, quantity: str = "",
                 best_achievable: float | None = None) -> None:
        super().__init__(message)
        self.quantity = quantity
        self.best_achievable = best_achievable


class SolverError(SeaImpedanceError, RuntimeError):
    """The numerical solver failed to return a usable solution.

    Raised when the LMI or convex program is not solved (a solver failure or
    status other than optimal, or no value returned), when the controller
    cannot be recovered from the LMI solution, or when the Riccati route
    finds no verified controller. Bases: :class:`SeaImpedanceError`,
    :class:`RuntimeError`.

    Examples
    --------
    >>> from sea_impedance.errors import SolverError
    >>> try:
    ...     raise SolverError("the LMI solver returned no value for X.")
    ... except RuntimeError as err:
    ...     print(type(err).__name__, "-", err)
    SolverError - the LMI solver returned no value for X.
    """


class VerificationError(SeaImpedanceError, RuntimeError):
    """A computed controller failed the independent check of its guarantees.

    Raised when no controller recovered from the solver's solution is
    closed-loop stable with verified H-infinity and H2 norms within the
    certified bounds and the bounds asked for. Bases:
    :class:`SeaImpedanceError`, :class:`RuntimeError`.

    Examples
    --------
    >>> from sea_impedance.errors import SeaImpedanceError, VerificationError
    >>> err = VerificationError("the closed loop is unstable.")
    >>> isinstance(err, RuntimeError), isinstance(err, SeaImpedanceError)
    (True, True)
    """


class DiscretizationError(SeaImpedanceError, ValueError):
    """A controller cannot be run at the requested loop rate.

    Raised by :func:`~sea_impedance.lti.discretize.discretize` when the rate
    is below the rule ``rate_hz >= 2 * nyquist_margin * max|p_i| / (2 pi)``
    or the pre-warp frequency is not below the Nyquist frequency, by the
    runtime when the anti-windup poles cannot be placed, and by the export
    commands when the sampled loop is unstable. Bases:
    :class:`SeaImpedanceError`, :class:`ValueError`.

    Examples
    --------
    A controller pole at 1000 rad/s (159 Hz) on a 100 Hz loop:

    >>> import control
    >>> from sea_impedance.lti.discretize import discretize
    >>> K = control.ss(control.tf([1000.0], [1.0, 1000.0]))
    >>> try:
    ...     discretize(K, 100.0)
    ... except ValueError as err:
    ...     print(type(err).__name__, "-", err)
    DiscretizationError - loop rate 100 Hz is too low for this controller: ... needs at least 1592 Hz. ...
    """

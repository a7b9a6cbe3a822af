"""The published cases and figures of Yu and Zou (2017), as data.

Every number here is quoted from the paper's Section 4 ("Simulation and
results", "Experiment and results") and Table 1; nothing is computed.
"""

from __future__ import annotations

from dataclasses import dataclass

from .parameters import PAPER_PLATFORM, ImpedanceTarget, SEAParameters

__all__ = ["PaperCase", "PAPER_CASES", "paper_case", "paper_bounds", "HAND_MOTION_AMPLITUDE",
           "HAND_MOTION_FREQUENCY", "RELAXED_PASSIVITY_BAND_HZ", "TABLE_1_WEIGHTS"]

HAND_MOTION_AMPLITUDE = 2.0      # rad, simulated hand motion phi_L = 2 sin(2 pi 2 t)
HAND_MOTION_FREQUENCY = 2.0      # Hz
RELAXED_PASSIVITY_BAND_HZ = 5.0  # Hz, "below 5 Hz" (Section 4.2)

#: The paper's Table 1 weights, by the keywords of :meth:`~sea_impedance.Weights.paper`:
#: W_e's low-frequency error ratio ``epsilon``, high-frequency gain ``1/M`` and bandwidth
#: ``omega_0`` (rad/s, eq. 20), the disturbance and noise scales ``W_d`` (rad/s) and
#: ``W_n`` (rad), and the cutoff of W_phi's low-pass for damping and inertia targets
#: (rad/s).
TABLE_1_WEIGHTS: dict[str, float] = {"epsilon": 0.005, "M": 1.0, "omega_0": 60.0,
                                     "W_d": 0.1, "W_n": 0.1, "W_phi_cutoff": 500.0}


@dataclass(frozen=True)
class PaperCase:
    """One design case of the paper with the figures it reports.

    The four cases are :data:`PAPER_CASES`; the numbers are quoted, not
    computed.

    Attributes
    ----------
    name : str
        Short identifier, e.g. ``"stiffness-0.3"``.
    K_d_fraction, B_d_fraction, M_d_fraction : float
        Target as fractions of K_s, b_f and J_A (dimensionless):
        ``K_d = K_d_fraction K_s`` and so on.
    gamma_e, gamma_u : float or None
        The paper's bounds on the H-infinity norm of ``w -> e~`` (Eq. 15) and
        the H2 norm of ``w -> u~`` (Eq. 16), of the weighted channels (None
        where the paper gives none).
    sim_max_error, sim_max_velocity, sim_max_desired_torque : float or None
        Simulation figures (Section 4.1, the hand motion 2 sin(2 pi 2 t)
        rad): worst tracking error (N·m), maximum control input (rad/s),
        maximum desired torque (N·m); None where the paper gives none.
    exp_max_torque, exp_max_velocity, exp_max_error : float
        Experiment figures (Section 4.3): maximum interaction torque (N·m),
        maximum velocity (rad/s), worst tracking error (N·m).

    References
    ----------
    Yu & Zou (2017), Section 4 ("Simulation and results", "Experiment and
    results").

    Examples
    --------
    >>> from sea_impedance import SEAParameters, paper_case
    >>> case = paper_case("stiffness-0.6")
    >>> case.gamma_e, case.gamma_u, case.is_stiffness
    (0.033, 29.9, True)
    >>> round(case.target(SEAParameters.paper()).K_d, 5)
    0.02904
    """

    name: str
    K_d_fraction: float
    B_d_fraction: float
    M_d_fraction: float
    gamma_e: float | None
    gamma_u: float | None
    sim_max_error: float | None
    sim_max_velocity: float | None
    sim_max_desired_torque: float | None
    exp_max_torque: float
    exp_max_velocity: float
    exp_max_error: float

    def target(self, params: SEAParameters) -> ImpedanceTarget:
        """The case's desired impedance on an actuator.

        Parameters
        ----------
        params : SEAParameters
            The actuator whose ``K_s`` (N·m/rad), ``b_f`` (N·m/(rad/s)) and
            ``J_A`` (kg·m²) the fractions scale.

        Returns
        -------
        ImpedanceTarget
            ``K_d = K_d_fraction K_s``, ``B_d = B_d_fraction b_f``,
            ``M_d = M_d_fraction J_A``.

        Raises
        ------
        InvalidParameterError
            If a fraction is negative (the target refuses it).
        """
        return ImpedanceTarget(K_d=self.K_d_fraction * params.K_s,
                               B_d=self.B_d_fraction * params.b_f,
                               M_d=self.M_d_fraction * params.J_A)

    @property
    def is_stiffness(self) -> bool:
        """True when the case is a pure stiffness (no damping or inertia fraction)."""
        return self.B_d_fraction == 0.0 and self.M_d_fraction == 0.0


PAPER_CASES: tuple[PaperCase, ...] = (
    PaperCase("stiffness-0.3", 0.3, 0.0, 0.0, 0.0580, 43.4, 0.0233, 16.9859, None,
              0.0565, 14.5953, 0.0180),
    PaperCase("stiffness-0.6", 0.6, 0.0, 0.0, 0.0330, 29.9, 0.0130, 9.8110, 0.0580,
              0.0915, 10.1295, 0.0128),
    PaperCase("stiffness-0.9", 0.9, 0.0, 0.0, 0.0222, 0.685, 0.0060, 2.4232, 0.0870,
              0.1346, 3.1241, 0.0079),
    PaperCase("general", 0.9, 0.5, 0.1, None, None, None, None, None,
              0.1153, 13.0338, 0.0727),
)


def paper_bounds(params: SEAParameters, target: ImpedanceTarget
                 ) -> tuple[float | None, float | None] | None:
    """The paper's (gamma_e, gamma_u) when ``target`` is one of its cases on its platform, else None.

    The bounds belong to the paper's actuator (Table 1): on any other actuator
    the same fractions of K_s call for other bounds, so None is returned.

    Parameters
    ----------
    params : SEAParameters
        The actuator; only :data:`~sea_impedance.PAPER_PLATFORM` (equal
        fields) has bounds.
    target : ImpedanceTarget
        The desired impedance, matched to a case's ``K_d``, ``B_d`` and ``M_d``
        within a relative 1e-9.

    Returns
    -------
    tuple of (float or None, float or None), or None
        ``(gamma_e, gamma_u)`` of the matching case; None when the actuator is
        not the paper's, or no case with a bound matches (the general case
        has none).

    References
    ----------
    Yu & Zou (2017), Section 4.1 (the bounds of the stiffness cases).

    Examples
    --------
    >>> from sea_impedance import ImpedanceTarget, SEAParameters
    >>> from sea_impedance.model.paper import paper_bounds
    >>> p = SEAParameters.paper()
    >>> paper_bounds(p, ImpedanceTarget.stiffness(0.9, p))
    (0.0222, 0.685)
    >>> other = p.replace(K_s=300.0)
    >>> print(paper_bounds(other, ImpedanceTarget.stiffness(0.9, other)))
    None
    """
    import math

    if params != PAPER_PLATFORM:
        return None
    for case in PAPER_CASES:
        if case.gamma_e is None and case.gamma_u is None:
            continue
        ref = case.target(params)
        if all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15)
               for a, b in ((ref.K_d, target.K_d), (ref.B_d, target.B_d), (ref.M_d, target.M_d))):
            return case.gamma_e, case.gamma_u
    return None


def paper_case(name: str) -> PaperCase:
    """Look up a case by name (``stiffness-0.3``, ``stiffness-0.6``, ``stiffness-0.9``, ``general``).

    Parameters
    ----------
    name : str
        The case's :attr:`PaperCase.name`.

    Returns
    -------
    PaperCase
        The case of :data:`PAPER_CASES` with that name.

    Raises
    ------
    InvalidParameterError
        If no case has that name.

    Examples
    --------
    >>> from sea_impedance import paper_case
    >>> case = paper_case("general")
    >>> case.K_d_fraction, case.B_d_fraction, case.M_d_fraction
    (0.9, 0.5, 0.1)
    >>> case.exp_max_error
    0.0727
    """
    for case in PAPER_CASES:
        if case.name == name:
            return case
    from ..errors import InvalidParameterError
    raise InvalidParameterError(
        f"unknown paper case {name!r}; choose one of {[c.name for c in PAPER_CASES]}."
    )

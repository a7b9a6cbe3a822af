"""Physical parameters of a series elastic actuator and the desired impedance.

References
----------
N. Yu and W. Zou, "Impedance control of a cable-driven SEA with mixed
H2/H-infinity synthesis", Assembly Automation 37(3), 2017: Table 1 (platform
parameters), Eq. (2)-(3) (G1, G2), Eq. (6)-(7) (P_d, Z_d).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._validation import finite_float, read_toml, reject_unknown
from ..errors import InvalidParameterError

if TYPE_CHECKING:  # imported where used: the command line's --help reads the request's fields
    import control

__all__ = ["SEAParameters", "ImpedanceTarget", "PAPER_PLATFORM"]


def _unit(unit: str, doc: str) -> Any:
    # No usable default: None marks a missing field, refused by __post_init__.
    return field(default=None, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class SEAParameters:
    """Parameters of a velocity-sourced series elastic actuator (paper, Fig. 3).

    The motor (inertia ``J_A``, viscous damping ``b_f``) runs under a PI
    velocity loop with gains ``K_pv``, ``K_iv``; a spring of stiffness ``K_s``
    joins the motor side to the human-side handle. ``r`` and ``K_g`` describe
    the transmission; they do not enter the paper's linear model, which is
    written on the joint side, but are kept for conversions and reports.

    Every field must be given (there are no defaults: start from
    :meth:`paper` and :meth:`replace` what differs). Each is stored as a
    float; all are positive except ``b_f``, which may be 0.

    Attributes
    ----------
    J_A : float
        Motor-side inertia, kg·m², > 0.
    b_f : float
        Motor-side viscous damping, N·m/(rad/s), >= 0 (0 if negligible).
    K_s : float
        Spring stiffness, N·m/rad, > 0.
    K_pv : float
        Proportional gain of the motor velocity loop, N·m/(rad/s), > 0.
    K_iv : float
        Integral gain of the motor velocity loop, N·m/rad (the paper writes
        N·m/(rad/s)), > 0.
    r : float
        Radius of the motor output shaft, m, > 0.
    K_g : float
        Gear ratio of the gear head (dimensionless, e.g. 14 for 14:1), > 0.
    velocity_limit : float
        Motor velocity limit, rad/s, > 0; used for W_u and for saturation.

    Raises
    ------
    InvalidParameterError
        If a field is missing, is not a finite real number (a string, a
        boolean, NaN or infinity), or is not positive (``b_f``: is negative).

    See Also
    --------
    ImpedanceTarget : The impedance to render on this actuator.

    References
    ----------
    Yu & Zou (2017), Table 1 (the paper's platform) and Fig. 3.

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> p = SEAParameters.paper()
    >>> p.K_s, p.velocity_limit
    (0.0484, 44.0)
    >>> p.replace(K_s=300.0).K_s
    300.0
    """

    J_A: float = _unit("kg m^2", "motor-side inertia")
    b_f: float = _unit("Nm/(rad/s)", "motor-side viscous damping")
    K_s: float = _unit("Nm/rad", "spring stiffness")
    K_pv: float = _unit("Nm/(rad/s)", "velocity loop proportional gain")
    K_iv: float = _unit("Nm/rad", "velocity loop integral gain")
    r: float = _unit("m", "output shaft radius")
    K_g: float = _unit("1", "gear ratio")
    velocity_limit: float = _unit("rad/s", "motor velocity limit")

    def __post_init__(self) -> None:
        missing = [f.name for f in dataclasses.fields(self) if getattr(self, f.name) is None]
        if missing:
            raise InvalidParameterError(
                f"SEAParameters is missing {missing}; give every field "
                f"({', '.join(f.name for f in dataclasses.fields(self))}) or start from "
                "SEAParameters.paper().replace(...).")
        for f in dataclasses.fields(self):
            doc, unit = f.metadata["doc"], f.metadata["unit"]
            fix = {"b_f": f"give the {doc} of your actuator, in {unit} (0 if negligible)",
                   "K_g": f"give the {doc} of your actuator, e.g. 14 for 14:1"
                   }.get(f.name, f"give the {doc} of your actuator, in {unit}")
            value = finite_float(
                f"SEAParameters.{f.name} ({doc}, {'dimensionless' if unit == '1' else unit})",
                getattr(self, f.name),
                positive=f.name != "b_f",
                nonnegative=f.name == "b_f",
                range_hint=fix,
            )
            object.__setattr__(self, f.name, value)

    @classmethod
    def paper(cls) -> SEAParameters:
        """The cable-driven SEA platform of the paper's Table 1.

        Returns
        -------
        SEAParameters
            ``J_A = 6.90e-4`` kg·m², ``b_f = 0.0059`` N·m/(rad/s), ``K_s = 2 x
            0.0242`` N·m/rad (two springs), ``K_pv = 0.0457`` N·m/(rad/s),
            ``K_iv = 1.3455`` N·m/rad, ``r = 7.25e-3`` m, ``K_g = 14`` and
            ``velocity_limit = 44`` rad/s (the paper's motor velocity threshold).

        References
        ----------
        Yu & Zou (2017), Table 1 and Section 4.
        """
        return cls(J_A=6.90e-4, b_f=0.0059, K_s=2 * 0.0242, K_pv=0.0457, K_iv=1.3455,
                   r=7.25e-3, K_g=14.0, velocity_limit=44.0)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> SEAParameters:
        """Build from a mapping whose keys are the field names; unknown keys are refused.

        Parameters
        ----------
        values : mapping of str to float
            Every field of :class:`SEAParameters` by name, in its unit (e.g. a
            TOML table); each value is validated as in the constructor.

        Returns
        -------
        SEAParameters
            The actuator.

        Raises
        ------
        InvalidParameterError
            If ``values`` is not a mapping, has a key that is not a field, lacks
            a field, or holds a value the constructor refuses.
        """
        if not isinstance(values, Mapping):
            raise InvalidParameterError(
                f"SEA parameters must be a table of name = value pairs, got {type(values).__name__}."
            )
        names = [f.name for f in dataclasses.fields(cls)]
        reject_unknown("SEA parameter", values, names)
        missing = [n for n in names if n not in values]
        if missing:
            raise InvalidParameterError(
                f"SEA parameters are missing {missing}; give every one of {names}."
            )
        return cls(**{n: values[n] for n in names})

    @classmethod
    def from_toml(cls, path: str | Path) -> SEAParameters:
        """Read parameters from a TOML file (top level or a ``[sea]`` table).

        The fields are read from the file's ``[sea]`` table when it has one,
        else from its top-level keys. An ``[uncertainty]`` table, if any, is
        not read here but by
        :meth:`~sea_impedance.ParameterUncertainty.from_toml`.

        Parameters
        ----------
        path : str or pathlib.Path
            The TOML file (UTF-8).

        Returns
        -------
        SEAParameters
            The actuator.

        Raises
        ------
        InvalidParameterError
            If the file does not exist, cannot be read or is not valid TOML, or
            if its table is refused by :meth:`from_mapping` (unknown, missing or
            invalid fields).
        """
        data = read_toml(path, "parameter file")
        table: Mapping[str, Any] = {k: v for k, v in data.items() if k != "uncertainty"}
        if "sea" in data and isinstance(data["sea"], Mapping):
            table = data["sea"]
        return cls.from_mapping(table)

    def to_dict(self) -> dict[str, float]:
        """The fields by name, in their units (the inverse of :meth:`from_mapping`).

        Returns
        -------
        dict of str to float
            ``{"J_A": ..., "b_f": ..., ..., "velocity_limit": ...}``.
        """
        return dataclasses.asdict(self)

    def replace(self, **changes: float) -> SEAParameters:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes : float
            New values of fields, by name, in their units.

        Returns
        -------
        SEAParameters
            The changed copy; ``self`` is unchanged.

        Raises
        ------
        InvalidParameterError
            If a keyword is not a field, or a new value is refused by the
            constructor.
        """
        reject_unknown("SEA parameter", changes, [f.name for f in dataclasses.fields(self)])
        return dataclasses.replace(self, **changes)


PAPER_PLATFORM = SEAParameters.paper()


@dataclass(frozen=True)
class ImpedanceTarget:
    """Desired impedance :math:`P_d(s) = M_d s^2 + B_d s + K_d` (paper, Eq. 6).

    Attributes
    ----------
    K_d : float
        Virtual stiffness, N·m/rad, >= 0.
    B_d : float
        Virtual damping, N·m/(rad/s), >= 0 (default 0).
    M_d : float
        Virtual inertia, kg·m², >= 0 (default 0).

    Raises
    ------
    InvalidParameterError
        If a field is not a finite real number or is negative (a negative
        virtual stiffness, damping or inertia is not passive).

    See Also
    --------
    ImpedanceTarget.stiffness : A pure stiffness as a fraction of ``K_s``.

    References
    ----------
    Yu & Zou (2017), Eq. (6) (:math:`P_d`) and Eq. (7) (:math:`Z_d`).
    N. Hogan, "Impedance control: an approach to manipulation", ASME J. Dyn.
    Syst. Meas. Control 107(1), 1985.

    Examples
    --------
    >>> from sea_impedance import ImpedanceTarget, SEAParameters
    >>> target = ImpedanceTarget(K_d=0.04, B_d=0.003)
    >>> target.is_stiffness, target.relative_degree_needed
    (False, 1)
    >>> round(ImpedanceTarget.stiffness(0.6, SEAParameters.paper()).K_d, 5)
    0.02904
    """

    K_d: float
    B_d: float = 0.0
    M_d: float = 0.0

    def __post_init__(self) -> None:
        for name, what, unit in (("K_d", "stiffness", "Nm/rad"), ("B_d", "damping", "Nm/(rad/s)"),
                                 ("M_d", "inertia", "kg m^2")):
            value = finite_float(
                f"ImpedanceTarget.{name} (virtual {what}, {unit})", getattr(self, name),
                nonnegative=True,
                range_hint=f"give {name} >= 0 (0 for no {what} term), since a negative virtual "
                           f"{what} is not passive",
            )
            object.__setattr__(self, name, value)

    @classmethod
    def stiffness(cls, fraction: float, params: SEAParameters) -> ImpedanceTarget:
        """Pure stiffness ``fraction * params.K_s``, as in the paper's stiffness cases.

        Parameters
        ----------
        fraction : float
            The virtual stiffness as a fraction of the spring's, >= 0
            (dimensionless; the paper's cases are 0.3, 0.6 and 0.9).
        params : SEAParameters
            The actuator whose ``K_s`` (N·m/rad) is scaled.

        Returns
        -------
        ImpedanceTarget
            ``K_d = fraction * params.K_s`` N·m/rad, ``B_d = M_d = 0``.

        Raises
        ------
        InvalidParameterError
            If ``fraction`` is not a finite number or is negative, or if
            ``params`` is not an :class:`SEAParameters`.

        References
        ----------
        Yu & Zou (2017), Section 4.1 (the stiffness cases).
        """
        fraction = finite_float(
            "stiffness fraction of K_s", fraction, nonnegative=True,
            range_hint="give a fraction >= 0, e.g. 0.6, since K_d = fraction * K_s and a "
                       "negative virtual stiffness is not passive")
        if not isinstance(params, SEAParameters):
            raise InvalidParameterError(
                f"params must be SEAParameters, got {type(params).__name__}.")
        return cls(K_d=fraction * params.K_s)

    @property
    def is_stiffness(self) -> bool:
        """True when the target has neither damping nor inertia."""
        return self.B_d == 0.0 and self.M_d == 0.0

    @property
    def relative_degree_needed(self) -> int:
        """Order of low-pass W_phi needed to make P_d W_phi proper (0, 1 or 2)."""
        return 2 if self.M_d > 0 else (1 if self.B_d > 0 else 0)

    @property
    def P_d(self) -> control.TransferFunction:
        """tau_d / (-phi_L) = M_d s^2 + B_d s + K_d, N·m/rad (paper, Eq. 6; improper when
        M_d or B_d > 0)."""
        import control

        return control.tf([self.M_d, self.B_d, self.K_d], [1.0])

    @property
    def Z_d(self) -> control.TransferFunction:
        """Desired impedance tau_d / (-dphi_L/dt) = M_d s + B_d + K_d / s, N·m/(rad/s)
        (paper, Eq. 7)."""
        import control

        return control.tf([self.M_d, self.B_d, self.K_d], [1.0, 0.0])

    def to_dict(self) -> dict[str, float]:
        """The fields by name, in their units.

        Returns
        -------
        dict of str to float
            ``{"K_d": ..., "B_d": ..., "M_d": ...}``.
        """
        return dataclasses.asdict(self)

"""Physical parameters of a series elastic actuator and the desired impedance.

References
----------
N. Yu and W. Zou, "Impedance control of a cable-driven SEA with mixed
H2/H-infinity synthesis", Assembly Automation 37(3), 2017: Table 1 (platform
parameters), equations (2)-(3) (G1, G2), (6)-(7) (P_d, Z_d).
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

    Attributes
    ----------
    J_A : float
        Motor-side inertia, kg m^2.
    b_f : float
        Motor-side viscous damping, Nm/(rad/s).
    K_s : float
        Spring stiffness, Nm/rad.
    K_pv : float
        Proportional gain of the motor velocity loop, Nm/(rad/s).
    K_iv : float
        Integral gain of the motor velocity loop, Nm/rad (the paper writes Nm/(rad/s)).
    r : float
        Radius of the motor output shaft, m.
    K_g : float
        Gear ratio of the gear head (dimensionless, e.g. 14 for 14:1).
    velocity_limit : float
        Motor velocity limit, rad/s; used for W_u and for saturation.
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
        """The cable-driven SEA platform of the paper's Table 1."""
        return cls(J_A=6.90e-4, b_f=0.0059, K_s=2 * 0.0242, K_pv=0.0457, K_iv=1.3455,
                   r=7.25e-3, K_g=14.0, velocity_limit=44.0)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> SEAParameters:
        """Build from a mapping whose keys are the field names; unknown keys are refused."""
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

        An ``[uncertainty]`` table, if any, is read by
        :meth:`~sea_impedance.ParameterUncertainty.from_toml`.
        """
        data = read_toml(path, "parameter file")
        table: Mapping[str, Any] = {k: v for k, v in data.items() if k != "uncertainty"}
        if "sea" in data and isinstance(data["sea"], Mapping):
            table = data["sea"]
        return cls.from_mapping(table)

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    def replace(self, **changes: float) -> SEAParameters:
        """A copy with some fields changed (validated again)."""
        reject_unknown("SEA parameter", changes, [f.name for f in dataclasses.fields(self)])
        return dataclasses.replace(self, **changes)


PAPER_PLATFORM = SEAParameters.paper()


@dataclass(frozen=True)
class ImpedanceTarget:
    """Desired impedance P_d(s) = M_d s^2 + B_d s + K_d (paper, eq. 6).

    Attributes
    ----------
    K_d : float
        Virtual stiffness, Nm/rad.
    B_d : float
        Virtual damping, Nm/(rad/s).
    M_d : float
        Virtual inertia, kg m^2.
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
        """Pure stiffness ``fraction * params.K_s``, as in the paper's stiffness cases."""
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
        """tau_d / (-phi_L) = M_d s^2 + B_d s + K_d (improper when M_d or B_d > 0)."""
        import control

        return control.tf([self.M_d, self.B_d, self.K_d], [1.0])

    @property
    def Z_d(self) -> control.TransferFunction:
        """Desired impedance tau_d / (-dphi_L/dt) = M_d s + B_d + K_d / s (paper, eq. 7)."""
        import control

        return control.tf([self.M_d, self.B_d, self.K_d], [1.0, 0.0])

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

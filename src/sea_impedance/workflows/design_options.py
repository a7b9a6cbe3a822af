"""The design options of ``sea-impedance design``, and the design they describe.

The commands (:mod:`~sea_impedance.cli`) add these options to their parsers;
a sweep (:mod:`~sea_impedance.workflows.sweep`) writes each of its points as such a
command line, so that both design the same way (:func:`design_from_args`).
Every command that needs a design either designs one from these options or,
with ``--design FILE.json``, loads a saved one and never re-designs.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InvalidParameterError

if TYPE_CHECKING:  # imported where used, so that --help does not load python-control
    from ..model.parameters import ImpedanceTarget, SEAParameters
    from ..model.weights import Weights

__all__ = ["DesignSpec", "add_design_options", "add_design_file_option", "design_spec_from_args",
           "spec_and_design", "quality_exit_code", "design_from_spec", "add_spec_options",
           "impedance_spec_from_args", "design_from_args", "design_option_actions"]


@dataclass(frozen=True)
class DesignSpec:
    """What the design options of the CLI describe."""

    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights
    gamma_e: float | None
    gamma_u: float | None
    name: str


def add_design_options(parser: argparse.ArgumentParser, *, default_kd: float = 0.6) -> None:
    """Options shared by every command that designs a controller."""
    g = parser.add_argument_group("actuator and target")
    g.add_argument("--params", metavar="FILE.toml", type=Path,
                   help="SEA parameters (keys = SEAParameters fields); default: the paper's Table 1")
    g.add_argument("--kd-fraction", type=float, default=None, metavar="F",
                   help=f"virtual stiffness K_d as a fraction of K_s (default {default_kd})")
    g.add_argument("--bd-fraction", type=float, default=0.0, metavar="F",
                   help="virtual damping B_d as a fraction of b_f (default 0)")
    g.add_argument("--md-fraction", type=float, default=0.0, metavar="F",
                   help="virtual inertia M_d as a fraction of J_A (default 0)")
    g.add_argument("--kd", type=float, default=None, metavar="NM_PER_RAD",
                   help="virtual stiffness K_d in Nm/rad (instead of --kd-fraction)")
    b = parser.add_argument_group("norm bounds (paper eq. 13-14)")
    b.add_argument("--gamma-e", type=float, default=None, metavar="G",
                   help="bound on ||T_{w,We e}||_inf; alone, the H2 norm is minimized under it "
                        "(neither: the paper's bounds for its stiffness cases on its platform, "
                        "else gamma_e = 1.5 x the lowest reachable with the H2 norm minimized)")
    b.add_argument("--gamma-u", type=float, default=None, metavar="G",
                   help="bound on ||T_{w,Wu u}||_2; alone, the H-infinity norm is minimized")
    w = parser.add_argument_group("weights (paper Table 1 by default)")
    w.add_argument("--epsilon", type=float, default=0.005, help="W_e low-frequency error ratio")
    w.add_argument("--peak-sensitivity", type=float, default=1.0, metavar="M",
                   help="W_e high-frequency gain 1/M")
    w.add_argument("--bandwidth", type=float, default=60.0, metavar="RAD_S",
                   help="W_e bandwidth omega_0, rad/s")
    w.add_argument("--we-rolloff-hz", type=float, default=None, metavar="HZ",
                   help="multiply W_e by a low-pass at this frequency (removes the H-inf floor)")
    w.add_argument("--we-rolloff-order", type=int, default=2, metavar="N")
    w.add_argument("--wd", type=float, default=0.1, help="disturbance weight W_d")
    w.add_argument("--wn", type=float, default=0.1, help="noise weight W_n")
    w.add_argument("--wphi-cutoff", type=float, default=500.0, metavar="RAD_S",
                   help="cutoff of the low-pass W_phi used when B_d or M_d > 0, rad/s")
    r = parser.add_argument_group("report")
    r.add_argument("--track-warning", type=float, default=None, metavar="PERCENT",
                   help="warn that the design does not track from this tracking error, %% of "
                        "the desired torque (default 10)")


def design_option_actions() -> dict[str, argparse.Action]:
    """The options of ``sea-impedance design`` that choose a design (actuator file, target,
    bounds, weights, specification), by their underscored names, with their argparse
    actions (type, nargs, choices): what a sweep grid may set."""
    parser = argparse.ArgumentParser(add_help=False)
    add_design_options(parser)
    add_spec_options(parser)
    return {a.dest: a for a in parser._actions if a.option_strings}  # noqa: SLF001


def design_spec_from_args(args: argparse.Namespace, *, default_kd: float = 0.6) -> DesignSpec:
    """Turn parsed design options into validated values (raises SeaImpedanceError)."""
    from ..model.parameters import ImpedanceTarget, SEAParameters
    from ..model.weights import Weights, lowpass, performance_weight

    params = SEAParameters.from_toml(args.params) if args.params else SEAParameters.paper()
    if args.kd is not None and args.kd_fraction is not None:
        raise InvalidParameterError("give either --kd or --kd-fraction, not both.")
    if args.kd is not None:
        K_d = args.kd
        name = f"K_d={args.kd:g}"
    else:
        frac = default_kd if args.kd_fraction is None else args.kd_fraction
        K_d = frac * params.K_s
        name = f"K_d={frac:g}K_s"
    target = ImpedanceTarget(K_d=K_d, B_d=args.bd_fraction * params.b_f,
                             M_d=args.md_fraction * params.J_A)
    if not target.is_stiffness:
        name += f", B_d={args.bd_fraction:g}b_f, M_d={args.md_fraction:g}J_A"
    w_phi: Any = 1.0 if target.is_stiffness else lowpass(args.wphi_cutoff, 2)
    weights = Weights(W_e=performance_weight(args.epsilon, args.peak_sensitivity, args.bandwidth),
                      W_u=1.0 / params.velocity_limit, W_d=args.wd, W_n=args.wn, W_phi=w_phi)
    if args.we_rolloff_hz is not None:
        from ..design.diagnostics import roll_off_error_weight

        weights = roll_off_error_weight(weights, cutoff_hz=args.we_rolloff_hz,
                                        order=args.we_rolloff_order)
    # Without bounds the design function chooses them (the paper's for its cases on its
    # platform, else derived from this actuator) and says which in its notes.
    gamma_e, gamma_u = args.gamma_e, args.gamma_u
    return DesignSpec(params=params, target=target, weights=weights, gamma_e=gamma_e,
                      gamma_u=gamma_u, name=name)


def design_from_args(args: argparse.Namespace, progress: Any = None) -> tuple[DesignSpec, Any]:
    """The design the ``design`` command makes from its parsed options: by
    :func:`~sea_impedance.design_for_spec` when a specification option is given, else the
    mixed H2/H-infinity design; ``progress`` (a callable) follows the specification design."""
    spec = design_spec_from_args(args)
    ispec = impedance_spec_from_args(args, spec.params)
    if ispec is None:
        return spec, with_track_warning(design_from_spec(spec), args)
    from ..design.spec import design_for_spec

    return spec, with_track_warning(design_for_spec(spec.params, spec.target, ispec,
                                                    weights=spec.weights, progress=progress),
                                    args)


def with_track_warning(design: Any, args: argparse.Namespace) -> Any:
    """The design with its metrics' "does not track" threshold from ``--track-warning``."""
    percent = getattr(args, "track_warning", None)
    if percent is None:
        return design
    from .._validation import finite_float

    percent = finite_float("--track-warning (tracking error, % of the desired torque)",
                           percent, positive=True)
    return dataclasses.replace(design, metrics=dataclasses.replace(
        design.metrics, track_warning_percent=percent))


def design_from_spec(spec: DesignSpec) -> Any:
    """Design the controller a :class:`DesignSpec` describes."""
    from ..design.mixed import design_impedance_controller

    return design_impedance_controller(spec.params, spec.target, weights=spec.weights,
                                       gamma_e=spec.gamma_e, gamma_u=spec.gamma_u)


# Design options that --design replaces (a saved design carries them).
_REPLACED_BY_DESIGN = ("params", "kd_fraction", "kd", "gamma_e", "gamma_u", "we_rolloff_hz")


def spec_and_design(args: argparse.Namespace) -> tuple[DesignSpec, Any]:
    """The design the options describe: loaded from ``--design FILE.json``, else designed now."""
    path = getattr(args, "design", None)
    if path is None:
        spec = design_spec_from_args(args)
        return spec, with_track_warning(design_from_spec(spec), args)
    given = [f"--{name.replace('_', '-')}" for name in _REPLACED_BY_DESIGN
             if getattr(args, name, None) is not None]
    given += [f"--{name.replace('_', '-')}" for name in ("bd_fraction", "md_fraction")
              if getattr(args, name, 0.0) != 0.0]
    if given:
        raise InvalidParameterError(
            f"--design {path} already fixes the actuator, target, weights and controller; "
            f"drop {', '.join(given)} (or drop --design to design anew).")
    from ..design.file import load_design

    design = load_design(path)
    spec = DesignSpec(params=design.params, target=design.target, weights=design.weights,
                      gamma_e=design.gamma_inf, gamma_u=design.gamma_2,
                      name=f"from {path} (K_d={design.target.K_d:.4g}, B_d={design.target.B_d:.4g}"
                           f", M_d={design.target.M_d:.4g})")
    return spec, with_track_warning(design, args)


def add_design_file_option(parser: argparse.ArgumentParser) -> None:
    """``--design FILE.json``: use a saved design instead of designing one."""
    parser.add_argument("--design", metavar="FILE.json", type=Path, default=None,
                        help="use this saved design (from design --out) instead of designing; "
                             "never re-designs")


def quality_exit_code(result: Any, strict: bool) -> int:
    """Exit status for a design's metrics: 3 with --strict when any warning was printed."""
    warnings = result.metrics.warnings() if result.metrics is not None else ()
    if warnings and strict:
        print(f"--strict: {len(warnings)} warning(s) on the design's quality; exit status 3",
              file=sys.stderr)
        return 3
    return 0


# ------------------------------------------------------------------ specification mode

def add_spec_options(parser: argparse.ArgumentParser) -> None:
    """Options of the specification mode (no gamma): design_for_spec. Generated from the
    fields of :class:`~sea_impedance.model.spec.ImpedanceSpec` that declare one
    (:func:`~sea_impedance.model.spec.request_options`), with their defaults."""
    from ..model.spec import request_defaults, request_options

    defaults = request_defaults()
    g = parser.add_argument_group(
        "specification mode (any of these: design for the specification, no gamma needed)")
    for option in request_options():
        g.add_argument(option.flag, type=option.kind, nargs=option.nargs, default=None,
                       metavar=option.metavar, help=option.help_text(defaults))


def impedance_spec_from_args(args: argparse.Namespace, params: Any = None) -> Any:
    """The ImpedanceSpec the specification options describe, or None when none is given.

    A ``--params`` file with an ``[uncertainty]`` table (as ``identify`` writes)
    asks for the specification mode by itself, robust to that table; bounds
    (``--gamma-e``, ``--gamma-u``) with such a file are refused, since they would
    ignore the table.
    """
    from ..model.spec import ImpedanceSpec, ParameterUncertainty

    params_file = getattr(args, "params", None)
    given = [f"--{name.replace('_', '-')}" for name in ("gamma_e", "gamma_u", "we_rolloff_hz")
             if getattr(args, name, None) is not None]
    from ..model.spec import request_options

    options = request_options()
    if all(getattr(args, option.dest, None) is None for option in options):
        if not params_file or ParameterUncertainty.from_toml(params_file) is None:
            return None
        if given:
            raise InvalidParameterError(
                f"--params {params_file} has an [uncertainty] table, which asks for a design "
                f"robust to it (the specification mode); {', '.join(given)} design at fixed "
                "bounds and would ignore it: drop them, or remove the table from the file.")
    if given:
        raise InvalidParameterError(
            f"the specification mode (--robust, --passivity-band, --max-velocity, --rate, ...) "
            f"chooses the controller itself; drop {', '.join(given)} or the specification "
            "options.")
    table = ParameterUncertainty.from_toml(args.params) if args.params else None
    if table is not None and args.robust is not None:
        raise InvalidParameterError(
            f"--params {args.params} has an [uncertainty] table; drop --robust (or the table).")
    uncertainty = table if table is not None else (
        ParameterUncertainty.uniform(args.robust) if args.robust is not None
        else ParameterUncertainty())
    values: dict[str, Any] = {"uncertainty": uncertainty}
    for option in options:
        value = getattr(args, option.dest, None)
        if value is not None and option.field != "uncertainty":
            values[option.field] = tuple(value) if option.nargs else value
    # defaults from the actuator (the paper's scenario on the paper's platform)
    return ImpedanceSpec.for_actuator(params, **values) if params is not None \
        else ImpedanceSpec(**values)


"""Deployment subcommands of the CLI: ``export`` and ``experiment``.

``sea-impedance export --format c --rate HZ --out DIR`` designs a controller
(the design options of the main CLI; by default the paper's K_d = 0.6 K_s
case at its bounds gamma_e = 0.033, gamma_u = 29.9), discretizes it, checks
the sampled-data loop and writes C99 sources.
``sea-impedance experiment --out DIR`` reruns the paper's stiffness
experiments on the hardware stand-in and writes a table, PNG plots and JSON.

Handlers return an exit code; bad input raises :class:`SeaImpedanceError`
subclasses with one-line messages, which the main CLI prints.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import DiscretizationError, InvalidParameterError
from .options import DesignSpec, add_design_file_option, add_design_options

if TYPE_CHECKING:  # imported where used, so that --help does not load python-control
    from ..design.value import ImpedanceDesign

__all__ = ["add_deploy_commands", "deploy_design", "DeployDesign"]


@dataclass(frozen=True)
class DeployDesign(DesignSpec):
    """A design made from command-line options: the :class:`DesignSpec` and its result.

    Made by :func:`deploy_design`.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance (N·m/rad, N·m·s/rad, kg·m²).
    weights : Weights
        The weights of the generalized plant.
    gamma_e : float or None
        The H-infinity bound asked (Yu & Zou (2017), Eq. (15)); None: not given.
    gamma_u : float or None
        The H2 bound asked (Eq. (16)); None: not given.
    name : str
        A short label for messages.
    result : ImpedanceDesign
        The design (its ``gamma_inf``, ``gamma_2`` the bounds it was made at).

    Examples
    --------
    >>> from sea_impedance.cli.main import build_parser
    >>> args = build_parser().parse_args(["export", "--kd-fraction", "0.9", "--out", "build/"])
    >>> design = deploy_design(args)
    >>> isinstance(design, DeployDesign), design.name, design.gamma_e, design.result.gamma_inf
    (True, 'K_d=0.9K_s', None, 0.0222)
    """

    result: ImpedanceDesign


def deploy_design(args: argparse.Namespace) -> DeployDesign:
    """The design of ``args``: loaded from ``--design FILE.json``, else designed from the options.

    Without bounds, the design function chooses them (the paper's for its
    stiffness cases on its platform, else derived from the actuator).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``export`` or ``experiment`` command line (the design options and
        ``--design``).

    Returns
    -------
    DeployDesign
        The actuator, target, weights, bounds asked and the design
        (:func:`~sea_impedance.cli.options.spec_and_design`).

    Raises
    ------
    InvalidParameterError
        If an option is refused, ``--design`` is given with options a saved design
        fixes, or the design file is invalid.
    InfeasibleSpecificationError
        Without ``--design``, if no controller meets the bounds.

    Examples
    --------
    >>> from sea_impedance.cli.main import build_parser
    >>> args = build_parser().parse_args(["export", "--kd-fraction", "0.9", "--out", "build/"])
    >>> design = deploy_design(args)
    >>> design.name, round(design.result.hinf_norm, 4)
    ('K_d=0.9K_s', 0.0217)
    """
    from .options import spec_and_design

    spec, result = spec_and_design(args)
    fields = {f.name: getattr(spec, f.name) for f in dataclasses.fields(spec)}
    return DeployDesign(**fields, result=result)


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.6g}"


def unstable_export_message(check: Any) -> str:
    """Why a controller is not exported: a loop the controller does not stabilize even in
    continuous time (a faster rate cannot help), or one the rate and delay destabilize."""
    head = (f"the sampled-data loop at {check.rate_hz:g} Hz (with a one-sample computation "
            f"delay) is unstable: spectral radius {check.spectral_radius:.6f} >= 1")
    if not check.continuous_stable:
        return (f"{head}, and so is the continuous loop: the controller does not stabilize "
                "this actuator at any rate (an edited or foreign controller?); design it again "
                "(sea-impedance design ... --out K.json) rather than raising --rate.")
    return (f"{head}, while the continuous loop is stable: the rate and the delay destabilize "
            "it. Raise --rate, or design for this rate (sea-impedance design --rate HZ).")


def _cmd_export(args: argparse.Namespace) -> int:
    from ..deploy import discretize, export_c, sampled_data_check

    if args.format != "c":  # argparse restricts the choices; keep the check for API callers
        raise InvalidParameterError(f"unknown export format {args.format!r}; use --format c.")
    if args.schedule is not None:
        return _export_schedule(args)
    design = deploy_design(args)
    dc = discretize(design.result, args.rate, method=args.method, prewarp_hz=args.prewarp_hz,
                    velocity_limit=design.params.velocity_limit)
    check = sampled_data_check(dc, dc.rate_hz, params=design.params, target=design.target,
                               weights=design.weights, computation_delay=True)
    if not check.stable:
        raise DiscretizationError(unstable_export_message(check))
    r = design.result
    description = (
        f"{design.name} (K_d={design.target.K_d:.6g} Nm/rad, B_d={design.target.B_d:.6g} "
        f"Nm/(rad/s), M_d={design.target.M_d:.6g} kg m^2); gamma_e={_fmt(r.gamma_inf)}, "
        f"gamma_u={_fmt(r.gamma_2)}; verified hinf={r.hinf_norm:.6g}, h2={r.h2_norm:.6g}; "
        f"sampled-data check at {dc.rate_hz:g} Hz with one-sample delay: spectral radius "
        f"{check.spectral_radius:.6f}, 2 Hz max |e| {check.discrete_max_error:.4g} Nm "
        f"({100 * check.error_change:+.2f} % vs continuous)"
    )
    files = export_c(dc, args.out, prefix=args.prefix, antiwindup_bandwidth=args.antiwindup_bandwidth,
                     description=description)
    print(f"design {design.name}")
    print(r.summary())
    print(check.summary())
    print(f"wrote {files.header}")
    print(f"wrote {files.source}")
    return 0


def _export_schedule(args: argparse.Namespace) -> int:
    from ..deploy.export_schedule import export_schedule_c
    from ..workflows.sweep import schedule_from_sweep

    sched = schedule_from_sweep(args.schedule, args.rate)
    checks = sched.check()
    unstable = [f"{r['K_d']:.4g}" for r in checks if not r["stable"]]
    if unstable:
        raise DiscretizationError(
            f"the sampled-data loop at {args.rate:g} Hz (one-sample delay) is unstable for the "
            f"designs at K_d = {', '.join(unstable)} Nm/rad. Raise --rate.")
    prefix = "sea_schedule" if args.prefix == "sea_controller" else args.prefix
    files = export_schedule_c(sched, args.out, prefix=prefix)
    print(f"schedule of {len(sched.K_d)} designs from {args.schedule}: K_d = "
          f"{', '.join(f'{k:.4g}' for k in sched.K_d)} Nm/rad at {args.rate:g} Hz")
    for row in checks:
        print(f"  K_d {row['K_d']:.4g}: sampled loop with one-sample delay "
              f"{'stable' if row['stable'] else 'UNSTABLE'} (spectral radius "
              f"{row['spectral_radius']:.6f}), 2 Hz max |e| {row['max_error_Nm']:.4g} Nm")
    print(f"wrote {files.header}, {files.source} and {len(files.members)} designs' .h/.c")
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from ..deploy.experiment import run_experiments
    from ..model.parameters import SEAParameters

    if (args.excite is None) != (args.log is None):
        raise InvalidParameterError("--excite and --log go together: the stand-in plays the "
                                    "command of --excite and writes the rig log to --log.")
    if args.excite is not None:
        return _play_excitation(args)
    if args.design is not None:
        from .options import spec_and_design

        spec, design = spec_and_design(args)
        report = run_experiments(spec.params, rate_hz=args.rate, duration=args.duration,
                                 seed=args.seed, cases=(), hand_peak=args.hand_peak,
                                 extra_cases=[("design", design)])
        return _write_experiments(report, Path(args.out))
    params = SEAParameters.from_toml(args.params) if args.params else SEAParameters.paper()
    extra = []
    if not args.no_general:
        from ..workflows.reproduce import design_general_case

        print("designing the general impedance case (W_e roll-off sweep) ...", file=sys.stderr,
              flush=True)
        general = design_general_case(params)
        extra.append(("general", general.result))
    report = run_experiments(params, rate_hz=args.rate, duration=args.duration, seed=args.seed,
                             extra_cases=extra, hand_peak=args.hand_peak)
    return _write_experiments(report, Path(args.out))


def _play_excitation(args: argparse.Namespace) -> int:
    """``experiment --excite FILE --log LOG``: the stand-in as the rig of an identification."""
    import numpy as np

    from ..deploy.hardware import simulate_open_loop
    from ..model.motion import Multisine
    from ..model.parameters import SEAParameters

    params = SEAParameters.from_toml(args.params) if args.params else SEAParameters.paper()
    path = Path(args.excite)
    try:
        with path.open(encoding="utf-8") as f:
            header = f.readline().strip()
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as exc:
        raise InvalidParameterError(f"--excite {str(path)!r} is not a t,omega_d CSV written by "
                                    f"sea-impedance excite: {exc}") from None
    if header.replace(" ", "") != "t,omega_d" or table.shape[1] != 2 or table.shape[0] < 2:
        raise InvalidParameterError(
            f"--excite {str(path)!r} must have the header t,omega_d and one row per sample "
            f"(as sea-impedance excite writes it); got the header {header!r}.")
    steps = np.diff(table[:, 0])
    rate = 1.0 / float(np.median(steps))
    motion = (Multisine(band_hz=(0.05, 1.0), amplitude_rad=args.hand_peak, seed=args.seed)
              if args.link == "moving" else None)
    run = simulate_open_loop(params, table[:, 1], rate, hand_motion=motion)
    columns = run.measured(seed=args.seed)
    names = [c for c in ("t", "omega_d", "tau_L", "phi_L", "phi_A") if c in columns]
    out = Path(args.log)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(out, np.column_stack([columns[c] for c in names]), fmt="%.17g", delimiter=",",
               header=",".join(names), comments="")
    print(f"played {path} ({table.shape[0]} samples at {rate:g} Hz) on the stand-in "
          f"({'link clamped' if motion is None else 'link moved by a hand'}; noise, "
          f"quantization, friction and a one-sample delay); wrote {out} ({', '.join(names)})")
    return 0


def _write_experiments(report: Any, out: Path) -> int:
    from ..deploy.experiment import plot_experiments

    print(report.table())
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"--out {str(out)!r} exists and is not a directory.")
    out.mkdir(parents=True, exist_ok=True)
    fig = report.plot()
    overview = out / "experiments.png"
    fig.savefig(overview, dpi=110)
    print(f"wrote {overview}")
    for run in report.runs:
        path = out / f"experiment_{run.name}.png"
        plot_experiments([run]).savefig(path, dpi=110)
        print(f"wrote {path}")
    path = out / "experiments.json"
    path.write_text(json.dumps(report.to_dict(), indent=2), encoding="utf-8")
    print(f"wrote {path}")
    return 0


def add_deploy_commands(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
                        add_design_options: Callable[[argparse.ArgumentParser], None]
                        = add_design_options) -> None:
    """Register ``export`` and ``experiment`` on the main CLI's subparsers.

    ``export`` takes the design options, ``--design`` and its own (``--format``,
    ``--rate`` in Hz, ``--method``, ``--prewarp-hz``, ``--antiwindup-bandwidth`` in
    rad/s, ``--prefix``, ``--schedule``, ``--out``); ``experiment`` its own
    (``--rate``, ``--duration`` in s, ``--seed``, ``--params``, ``--hand-peak`` in
    rad, ``--no-general``, ``--excite``, ``--log``, ``--link``) and ``--design``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The object returned by ``ArgumentParser.add_subparsers``.
    add_design_options : callable
        Adds the shared design options (``--params``, ``--kd-fraction``, ...,
        ``--gamma-e``, ``--gamma-u``) to a parser; default
        :func:`~sea_impedance.cli.options.add_design_options`.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="sea-impedance")
    >>> add_deploy_commands(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["export", "--kd-fraction", "0.9", "--out", "build/"])
    >>> args.command, args.rate, args.method, args.prefix
    ('export', 1000.0, 'tustin', 'sea_controller')
    """
    p = subparsers.add_parser(
        "export", help="design, discretize and export the controller as C99",
        description="Design a controller (default: the paper's K_d = 0.6 K_s case at "
                    "gamma_e = 0.033, gamma_u = 29.9), discretize it for the loop rate, check the "
                    "sampled-data loop and write <prefix>.h and <prefix>.c.")
    add_design_options(p)
    add_design_file_option(p)
    g = p.add_argument_group("export")
    g.add_argument("--format", choices=["c"], default="c", help="output format (default c)")
    g.add_argument("--rate", type=float, default=1000.0, metavar="HZ",
                   help="loop rate, Hz (default 1000)")
    g.add_argument("--method", choices=["tustin", "zoh"], default="tustin",
                   help="discretization (default tustin, pre-warped at the fastest pole)")
    g.add_argument("--prewarp-hz", type=float, default=None, metavar="HZ",
                   help="Tustin pre-warp frequency, Hz")
    g.add_argument("--antiwindup-bandwidth", type=float, default=10.0, metavar="RAD_S",
                   help="anti-windup: slow controller modes are moved to this, rad/s (default 10)")
    g.add_argument("--prefix", default="sea_controller", help="C prefix (default sea_controller; "
                   "sea_schedule with --schedule)")
    g.add_argument("--schedule", metavar="DIR", type=Path, default=None,
                   help="export the gain schedule of a sweep over kd_fraction (its designed "
                        "points): one controller per K_d and a step taking the commanded K_d")
    g.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.set_defaults(func=_cmd_export)

    p = subparsers.add_parser(
        "experiment", help="rerun the paper's experiments on the hardware stand-in",
        description="Design the paper's three stiffness cases at its bounds, run each against "
                    "the nonlinear SEA stand-in with a random multisine hand motion, print the "
                    "figures beside the paper's and write PNG plots and experiments.json.")
    p.add_argument("--out", default="experiments", metavar="DIR",
                   help="output folder (default experiments/)")
    p.add_argument("--rate", type=float, default=1000.0, metavar="HZ",
                   help="loop rate, Hz (default 1000)")
    p.add_argument("--duration", type=float, default=10.0, metavar="S",
                   help="length of each run, s (default 10)")
    p.add_argument("--seed", type=int, default=0, help="hand-motion and noise seed (default 0)")
    p.add_argument("--params", metavar="FILE.toml", type=Path, default=None,
                   help="SEA parameters; default the paper's Table 1")
    p.add_argument("--hand-peak", type=float, default=2.0, metavar="RAD",
                   help="peak of the hand motion, rad (default 2, the paper's simulated "
                        "amplitude; its experimental torques suggest about 3 rad)")
    p.add_argument("--no-general", action="store_true",
                   help="skip the general impedance case (its design runs a weight sweep)")
    g = p.add_argument_group("identification run (no controller)")
    g.add_argument("--excite", metavar="EXCITE.csv", default=None,
                   help="play this velocity command (from sea-impedance excite) open loop on "
                        "the stand-in, with --params as the true actuator, and write --log")
    g.add_argument("--log", metavar="LOG.csv", default=None,
                   help="the rig log to write: t, omega_d, tau_L, phi_A (and phi_L)")
    g.add_argument("--link", choices=["clamped", "moving"], default="clamped",
                   help="clamp the link (default) or let a hand move it (--hand-peak, slow "
                        "multisine) during the identification run")
    add_design_file_option(p)
    p.set_defaults(func=_cmd_experiment)

"""The design commands: ``reproduce``, ``design``, ``analyze`` and ``compare``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .options import (
    add_design_file_option,
    add_design_options,
    add_motion_options,
    add_request_file_option,
    add_spec_options,
    design_from_args,
    design_spec_from_args,
    impedance_spec_from_args,
    motion_from_args,
    quality_exit_code,
    spec_and_design,
)

__all__ = ["add_design_commands"]


def _cmd_design(args: argparse.Namespace) -> int:
    import sys

    spec, result = design_from_args(
        args, progress=lambda m: print(m, file=sys.stderr, flush=True))
    print(f"design {spec.name}")
    print(result.summary())
    if args.out:
        print(f"wrote {result.save(args.out)} (load it with --design or sea_impedance.load_design)")
    return quality_exit_code(result, args.strict)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from ..analysis.coupling import human_limb_range
    from ..report.analysis_report import analyze_design

    spec, design = spec_and_design(args)
    report = analyze_design(design, band_hz=args.band_hz,
                            out_dir=Path(args.out) if args.out else None,
                            limbs=human_limb_range(args.limb, design.params),
                            motion=motion_from_args(args, design.params))
    print(f"design {spec.name}")
    print(design.summary())
    print(report)
    return quality_exit_code(design, args.strict)


def _cmd_compare(args: argparse.Namespace) -> int:
    import sys

    from ..model.spec import ImpedanceSpec
    from ..workflows.compare import compare_controllers

    spec = design_spec_from_args(args)
    ispec = impedance_spec_from_args(args, spec.params) or ImpedanceSpec.for_actuator(spec.params)
    rows = compare_controllers(spec.params, spec.target, ispec, out_dir=Path(args.out),
                               progress=lambda m: print(m, file=sys.stderr, flush=True))
    print(comparison_table(rows, ispec, spec.params.velocity_limit, spec.name))
    print(f"wrote {Path(args.out) / 'compare.csv'}, compare.html, impedance.png and designs/")
    return 0


def comparison_table(rows: Any, ispec: Any, velocity_limit: float, name: str) -> str:
    """The comparison as aligned text: one row per controller, with marks ✗ (not passive
    on every model) and ↑ (over the velocity limit on some model), and the reason of a
    controller that could not be made."""
    import math

    def num(x: float, fmt: str) -> str:
        return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)
    head = ("controller", "kind", "nominal", "worst", f"0-{ispec.tracking_band_hz:g} Hz",
            "RMS %", "omega_d", "margin", "")
    table = []
    for r in rows:
        marks = ("✗" if r.all_passive is False else "") + (
            "↑" if r.worst_model_velocity_rad_s > velocity_limit * (1 + 1e-9) else "")
        table.append((r.controller, r.kind, num(r.tracking_error_Nm, ".3g"),
                      num(r.worst_model_error_Nm, ".3g"), num(r.worst_band_error_Nm, ".3g"),
                      num(r.worst_motion_error_percent, ".3g"), num(r.peak_velocity_rad_s, ".4g"),
                      num(r.passivity_margin_deg, ".3g"),
                      marks))
    widths = [max(len(row[i]) for row in (head, *table)) for i in range(len(head))]

    def line(cells: tuple[str, ...]) -> str:
        return "  ".join(c.ljust(w) if i < 2 else c.rjust(w)
                         for i, (c, w) in enumerate(zip(cells, widths, strict=True))).rstrip()
    motion = ("the tone" if ispec.motion_band_hz is None else
              f"the broadband motion {ispec.motion_band_hz[0]:g}-{ispec.motion_band_hz[1]:g} Hz")
    out = [f"compare {name}: errors in Nm for the hand motion {ispec.amplitude_rad:g} rad at "
           f"{ispec.frequency_hz:g} Hz (nominal, worst model); RMS %: the worst model's RMS "
           f"error on {motion}, % of the RMS desired torque; omega_d in rad/s (limit "
           f"{velocity_limit:g}), passivity margin in deg; ✗ not passive on every model, "
           "↑ over the velocity limit on some model",
           line(head), line(tuple("-" * w for w in widths))]
    out += [line(row) for row in table]
    out += [f"  {r.controller}: {r.note}" for r in rows if r.note.startswith("not designed")]
    return "\n".join(out)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from ..workflows.reproduce import reproduce_paper

    compare: tuple[str, ...] | bool = (False if args.no_compare else
                                       tuple(args.compare) if args.compare else True)
    reproduce_paper(Path(args.out), progress=not args.quiet, compare=compare,
                    compare_samples=args.compare_samples)
    return 0


def add_design_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser],
                        epilog: str) -> None:
    """Register ``reproduce``, ``design``, ``analyze`` and ``compare`` on the main parser's
    subparsers.

    ``design`` and ``compare`` take the design and specification options and
    ``--request``; ``analyze`` the design options and ``--design``; ``reproduce``
    its own (``--out``, ``--no-compare``, ``--compare``, ``--compare-samples``,
    ``--quiet``).

    Parameters
    ----------
    sub : argparse._SubParsersAction
        What ``ArgumentParser.add_subparsers`` returned.
    epilog : str
        The text shown after ``design --help`` (the main parser's examples).

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="sea-impedance")
    >>> sub = parser.add_subparsers(dest="command")
    >>> add_design_commands(sub, "examples: ...")
    >>> sorted(sub.choices)
    ['analyze', 'compare', 'design', 'reproduce']
    >>> args = parser.parse_args(["reproduce", "--no-compare", "--quiet"])
    >>> args.out, args.no_compare, args.compare_samples
    ('results', True, 8)
    """

    p = sub.add_parser("reproduce", help="reproduce the paper's four cases: table, figures, report",
                       description="Design, simulate and analyze the paper's four cases, compare "
                                   "every controller side by side on five targets (compare/), "
                                   "and write results.json, PNG figures and report.html to "
                                   "--out.")
    p.add_argument("--out", default="results", help="output folder (default: results/)")
    p.add_argument("--no-compare", action="store_true",
                   help="skip the side-by-side comparison (most of the run time)")
    p.add_argument("--compare", nargs="+", metavar="CASE",
                   help="compare only these targets (stiffness-0.3, stiffness-0.6, "
                        "stiffness-0.9, damping-1.0bf, general; default all)")
    p.add_argument("--compare-samples", type=int, default=8, metavar="N",
                   help="random models beside the vertices in the comparison (default 8)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("design", help="design one controller and print its verified norms",
                       description="Design a mixed H2/H-infinity impedance controller.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=epilog)
    add_design_options(p)
    add_spec_options(p)
    add_request_file_option(p)
    p.add_argument("--out", metavar="FILE.json",
                   help="save the design (actuator, target, weights, controller, norms, metrics) "
                        "as JSON, for analyze/export/experiment --design")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 3 when the design breaks the velocity limit, is not "
                        "passive in the relaxed band, or does not track")
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser("analyze", help="design, then impedance, passivity and hand-motion metrics",
                       description="Design a controller, then report its rendered impedance, "
                                   "(relaxed) passivity, poles and hand-motion metrics (on the "
                                   "motion the design was made for, or the one asked).")
    add_design_options(p)
    add_design_file_option(p)
    add_motion_options(p)
    p.add_argument("--band-hz", type=float, default=5.0,
                   help="relaxed passivity band [0, f] in Hz (default 5, as in the paper)")
    p.add_argument("--limb", choices=("hand", "wrist", "elbow"), default="hand",
                   help="human-limb impedance ranges of the coupled-stability check (default "
                        "hand: a hand on a handle, reflected to the joint by the actuator's r; "
                        "wrist, elbow: a limb joint aligned with the actuator's)")
    p.add_argument("--out", metavar="DIR", help="also write figures to this folder")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 3 when the design's metrics carry a warning")
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("compare", help="the paper's design, the baselines and the specification "
                                       "design side by side",
                       description="Design the paper's mixed H2/H-infinity controller, the PI "
                                   "cascade, passivity-rule and DOB baselines and the "
                                   "specification design for one actuator and target; judge "
                                   "them on the same models; write compare.csv, each design's "
                                   "JSON, impedance.png and compare.html to --out.")
    add_design_options(p)
    add_spec_options(p)
    add_request_file_option(p)
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.set_defaults(func=_cmd_compare)

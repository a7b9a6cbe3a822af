"""Export the runtime controller as dependency-free C99.

:func:`export_c` writes ``<prefix>.h`` and ``<prefix>.c`` implementing the
same step as :class:`~sea_impedance.deploy.runtime.DiscreteImpedanceController`
(saturation, anti-windup, latched fault on non-finite data), rendered from the
same straight-line program (:func:`~sea_impedance.deploy.runtime.step_program`)
with every coefficient printed with ``%.17g`` so that it round-trips to the
same double. The state lives in a caller-owned struct of fixed size; there is
no dynamic allocation, no global state and nothing beyond ``<math.h>``'s
``isfinite``.

Interface (with the default prefix)::

    typedef struct sea_controller_state sea_controller_state;
    void   sea_controller_init(sea_controller_state *s);
    double sea_controller_step(sea_controller_state *s, double tau_L, double e);
    int    sea_controller_fault(const sea_controller_state *s);
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidParameterError
from ..lti.discretize import DiscreteController
from .runtime import (
    DEFAULT_ANTIWINDUP_BANDWIDTH,
    DiscreteImpedanceController,
    RuntimeCoefficients,
    StepProgram,
    render_sum,
    runtime_coefficients,
    step_program,
)

__all__ = ["export_c", "CExport", "c_number"]

C_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def c_number(value: float) -> str:
    """A C double literal that round-trips exactly (``%.17g``, always with a '.' or exponent).

    Parameters
    ----------
    value : float
        The number to write (a coefficient, rad/s, Hz or s, as the caller's).

    Returns
    -------
    str
        ``format(value, ".17g")``, with ``.0`` appended when that has neither
        a decimal point nor an exponent, so that C reads it as a ``double``.

    Raises
    ------
    InvalidParameterError
        If ``value`` is NaN or infinite.

    Examples
    --------
    >>> c_number(44.0), c_number(0.1), c_number(1e300)
    ('44.0', '0.10000000000000001', '1.0000000000000001e+300')
    """
    if not math.isfinite(value):
        raise InvalidParameterError(f"cannot write the non-finite coefficient {value!r} to C.")
    text = format(value, ".17g")  # identical to C's "%.17g"
    if not any(ch in text for ch in ".eEn"):
        text += ".0"
    return text


@dataclass(frozen=True)
class CExport:
    """Paths written by :func:`export_c`.

    Attributes
    ----------
    header, source : pathlib.Path
        The ``.h`` and ``.c`` files.
    prefix : str
        The C identifier prefix.
    nstates : int
        Number of controller states (the state array has ``max(1, nstates)``
        entries).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = export_c(dc, tmp, prefix="knee")
    ...     print(out.header.name, out.source.name, out.prefix, out.nstates)
    knee.h knee.c knee 1
    """

    header: Path
    source: Path
    prefix: str
    nstates: int


def _comment_lines(coeffs: RuntimeCoefficients, description: str | None) -> list[str]:
    dc = coeffs.discrete
    src = dc.source
    poles = np.linalg.eigvals(np.asarray(src.A, dtype=float)) if src.nstates else np.array([])
    pole_text = ", ".join(f"{p.real:.6g}{p.imag:+.6g}j" for p in sorted(poles, key=abs)) or "none"
    aw = ", ".join(f"{abs(z):.6g}" for z in coeffs.antiwindup_poles) or "none"
    lines = [
        f"Loop rate:          {dc.rate_hz:.17g} Hz (dt = {dc.dt:.17g} s)",
        f"Discretization:     {dc.method}" + (
            f", pre-warped at {dc.prewarp_hz:.6g} Hz" if dc.prewarp_hz is not None else ""),
        f"Velocity limit:     +-{coeffs.velocity_limit:.17g} rad/s (output saturation)",
        f"Anti-windup:        observer form, modes slower than {coeffs.antiwindup_bandwidth:g} "
        "rad/s moved to it",
        f"                    |poles of A - L C| = {aw}",
        "Fault output:       0 rad/s, latched until {prefix}_init",
        f"States:             {coeffs.nstates} ("
        + ("real modal form" if coeffs.modal else "source coordinates") + ")",
        "Continuous design:  "
        f"{src.nstates} states, inputs {list(src.input_labels)}, outputs "
        f"{list(src.output_labels)}",
        f"                    poles (rad/s): {pole_text}",
    ]
    if description:
        lines.append("Design:             " + description.strip().replace("*/", "* /"))
    return lines


def _header(coeffs: RuntimeCoefficients, prefix: str, description: str | None) -> str:
    guard = prefix.upper() + "_H"
    up = prefix.upper()
    n_arr = max(1, coeffs.nstates)
    info = "\n".join(" * " + line.replace("{prefix}", prefix)
                     for line in _comment_lines(coeffs, description))
    return f"""\
/*
 * {prefix}.h -- SEA impedance controller, generated by sea_impedance.deploy.export_c.
 * Do not edit: regenerate from the design instead.
 *
{info}
 *
 * Inputs (each sample): tau_L, the measured interaction torque, Nm, and
 * e = tau_d - tau_L, the impedance-matching error, Nm. Output: the motor
 * velocity command omega_d, rad/s, saturated at the limit above.
 *
 * Step: u = C x + D y; omega_d = clip(u, -limit, limit);
 *       x <- A x + B y + L (omega_d - u)   (y = [tau_L, e]).
 * A NaN/inf input, or a non-finite output or next state, returns 0 rad/s,
 * leaves the state untouched and latches the fault flag until init.
 * C99, fixed-size state, no dynamic allocation.
 */
#ifndef {guard}
#define {guard}

#define {up}_RATE_HZ {c_number(coeffs.discrete.rate_hz)}
#define {up}_DT {c_number(coeffs.discrete.dt)}
#define {up}_VELOCITY_LIMIT {c_number(coeffs.velocity_limit)}
#define {up}_NSTATES {coeffs.nstates}

typedef struct {prefix}_state {prefix}_state;

struct {prefix}_state {{
    double x[{n_arr}];  /* controller state (runtime coordinates) */
    int fault;          /* 1 once a non-finite value was seen */
}};

/* Zero the state and clear the fault (bumpless start: the first output is
   D y for the first measurement y, i.e. 0 rad/s for a ZOH design). */
void {prefix}_init({prefix}_state *s);

/* One sample: measured torque tau_L (Nm) and error e (Nm) -> omega_d (rad/s). */
double {prefix}_step({prefix}_state *s, double tau_L, double e);

/* Nonzero while a fault is latched. */
int {prefix}_fault(const {prefix}_state *s);

#endif /* {guard} */
"""


def _source(program: StepProgram, prefix: str) -> str:
    n = program.nstates
    safe = c_number(program.safe_output)
    lim = c_number(program.velocity_limit)
    neg_lim = c_number(-program.velocity_limit)
    decl_vars = [f"x{j}" for j in range(n)] + [f"n{j}" for j in range(n)] + ["u", "us", "w", "t"]
    init = "\n".join(f"    s->x[{j}] = 0.0;" for j in range(max(1, n)))
    load = "\n".join(f"    x{j} = s->x[{j}];" for j in range(n))
    updates = "\n".join(f"    n{j} = {render_sum(terms, c_number)};"
                        for j, terms in enumerate(program.updates))
    store = "\n".join(f"    s->x[{j}] = n{j};" for j in range(n))
    total = " + ".join(f"n{j}" for j in range(n)) or "0.0"
    voids = "    " + " ".join(f"(void){v};" for v in decl_vars)
    return f"""\
/* {prefix}.c -- generated by sea_impedance.deploy.export_c; see {prefix}.h. */
#include <math.h>
#include "{prefix}.h"

void {prefix}_init({prefix}_state *s)
{{
{init}
    s->fault = 0;
}}

int {prefix}_fault(const {prefix}_state *s)
{{
    return s->fault;
}}

double {prefix}_step({prefix}_state *s, double tau_L, double e)
{{
    double {", ".join(decl_vars)};
    if (s->fault || !isfinite(tau_L) || !isfinite(e)) {{
        s->fault = 1;
        return {safe};
    }}
{load}
    u = {render_sum(program.output, c_number)};
    if (!isfinite(u)) {{
        s->fault = 1;
        return {safe};
    }}
    us = u > {lim} ? {lim} : (u < {neg_lim} ? {neg_lim} : u);
    w = us - u;
{updates}
    t = {total};
    if (!isfinite(t)) {{
        s->fault = 1;
        return {safe};
    }}
{store}
{voids}
    return us;
}}
"""


def export_c(discrete_controller: DiscreteController | DiscreteImpedanceController,
             out_dir: str | Path, *, prefix: str = "sea_controller",
             velocity_limit: float | None = None,
             antiwindup_bandwidth: float = DEFAULT_ANTIWINDUP_BANDWIDTH,
             description: str | None = None) -> CExport:
    """Write ``<prefix>.h`` and ``<prefix>.c`` for the controller.

    Parameters
    ----------
    discrete_controller : DiscreteController or DiscreteImpedanceController
        The controller ``[tau_L, e] -> omega_d`` (Nm, Nm -> rad/s); for a
        runtime controller its coefficients (limit, anti-windup) are used as
        they are, and ``antiwindup_bandwidth`` is ignored.
    out_dir : str or pathlib.Path
        Directory, created if missing; existing files of the same name are replaced.
    prefix : str
        C identifier prefix of the files, type and functions; default
        ``"sea_controller"``.
    velocity_limit : float, optional
        Output saturation, rad/s; defaults to
        ``discrete_controller.velocity_limit``. Not allowed with a
        ``DiscreteImpedanceController``.
    antiwindup_bandwidth : float
        rad/s, >= 0 (0 disables anti-windup), as for the runtime controller;
        default :data:`~sea_impedance.deploy.runtime.DEFAULT_ANTIWINDUP_BANDWIDTH`.
    description : str, optional
        The design it came from (target, bounds, verified norms), copied into
        the header comment.

    Returns
    -------
    CExport
        The paths of ``<prefix>.h`` and ``<prefix>.c``, the prefix and the
        number of states.

    Raises
    ------
    InvalidParameterError
        If ``prefix`` is not a C identifier, ``velocity_limit`` is given with a
        ``DiscreteImpedanceController``, the controller is of neither type,
        ``out_dir`` exists and is not a directory, or for a missing or bad
        limit or bandwidth (:func:`~sea_impedance.deploy.runtime.runtime_coefficients`).
    DimensionError
        If the controller is not ``[tau_L, e] -> omega_d`` (2 inputs, 1 output).
    DiscretizationError
        If the anti-windup poles cannot be placed.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0,
    ...                feedforward=False)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = export_c(dc, tmp)
    ...     header = Path(out.header).read_text()
    ...     print(sorted(f.name for f in Path(tmp).iterdir()))
    ...     print([line for line in header.splitlines() if "NSTATES" in line])
    ['sea_controller.c', 'sea_controller.h']
    ['#define SEA_CONTROLLER_NSTATES 1']
    """
    if not isinstance(prefix, str) or not C_IDENTIFIER.match(prefix):
        raise InvalidParameterError(
            f"prefix must be a C identifier (letters, digits, underscores, not starting with a "
            f"digit), got {prefix!r}."
        )
    if isinstance(discrete_controller, DiscreteImpedanceController):
        if velocity_limit is not None:
            raise InvalidParameterError(
                "velocity_limit is fixed by the runtime controller; pass its DiscreteController "
                "to export with another limit."
            )
        coeffs = discrete_controller.coefficients
    elif isinstance(discrete_controller, DiscreteController):
        coeffs = runtime_coefficients(discrete_controller, velocity_limit=velocity_limit,
                                      antiwindup_bandwidth=antiwindup_bandwidth)
    else:
        raise InvalidParameterError(
            "export_c needs a DiscreteController (from discretize) or a "
            f"DiscreteImpedanceController, got {type(discrete_controller).__name__}."
        )
    program = step_program(coeffs)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"output path {str(out)!r} exists and is not a directory.")
    out.mkdir(parents=True, exist_ok=True)
    header = out / f"{prefix}.h"
    source = out / f"{prefix}.c"
    header.write_text(_header(coeffs, prefix, description), encoding="utf-8")
    source.write_text(_source(program, prefix), encoding="utf-8")
    return CExport(header=header, source=source, prefix=prefix, nstates=coeffs.nstates)

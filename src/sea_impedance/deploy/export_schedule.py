"""C99 export of a gain-scheduled impedance controller.

:func:`export_schedule_c` writes one controller per design of a
:class:`~sea_impedance.deploy.schedule.ScheduledImpedanceController`
(:func:`~sea_impedance.deploy.export_c.export_c`, prefixes ``<prefix>_0``,
``<prefix>_1``, ...) and ``<prefix>.h`` / ``<prefix>.c``: the selection with
hysteresis and the bumpless transfer of the Python step, sample for sample
(the same arithmetic in the same order, so the two agree to rounding).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidParameterError
from .export_c import C_IDENTIFIER, CExport, c_number, export_c
from .runtime import SAFE_OUTPUT
from .schedule import ScheduledImpedanceController

__all__ = ["ScheduleExport", "export_schedule_c"]


@dataclass(frozen=True)
class ScheduleExport:
    """Paths written by :func:`export_schedule_c`: the schedule's files and each design's.

    Attributes
    ----------
    header, source : pathlib.Path
        The schedule's ``<prefix>.h`` and ``<prefix>.c``.
    prefix : str
        The C identifier prefix of the schedule.
    members : tuple of CExport
        Each design's files (prefixes ``<prefix>_0``, ``<prefix>_1``, ...), in
        the order of the schedule's ``K_d``.

    Examples
    --------
    >>> import tempfile
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import ScheduledImpedanceController
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> def design(fraction):  # a cheap stiffness design: the PI cascade, verified
    ...     target = si.ImpedanceTarget.stiffness(fraction, p)
    ...     K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    ...     return si.make_design(p, target, si.Weights.paper(p, target), K)
    >>> sched = ScheduledImpedanceController([design(0.3), design(0.6)], 1000.0)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = export_schedule_c(sched, tmp)
    ...     print([path.name for path in out.sources])
    ['sea_schedule.c', 'sea_schedule_0.c', 'sea_schedule_1.c']
    """

    header: Path
    source: Path
    prefix: str
    members: tuple[CExport, ...]

    @property
    def sources(self) -> tuple[Path, ...]:
        """Every ``.c`` file to compile: the schedule's, then each design's."""
        return (self.source, *(m.source for m in self.members))


def _array(values: np.ndarray) -> str:
    return "{" + ", ".join(c_number(float(v)) for v in values) + "}"


def export_schedule_c(schedule: ScheduledImpedanceController, out_dir: str | Path, *,
                      prefix: str = "sea_schedule") -> ScheduleExport:
    """Write the schedule and its designs as C99 (see the module docstring).

    Each design is written by :func:`~sea_impedance.deploy.export_c.export_c`
    as ``<prefix>_<i>.h`` / ``.c`` with its runtime coefficients; the schedule
    as ``<prefix>.h`` / ``.c`` with ``<prefix>_init(s, K_d)`` and
    ``<prefix>_step(s, K_d, tau_L, e)`` (Nm/rad, Nm, Nm -> rad/s).

    Parameters
    ----------
    schedule : ScheduledImpedanceController
        The family of designs to export.
    out_dir : str or pathlib.Path
        Directory, created if missing; existing files of the same names are replaced.
    prefix : str
        C identifier prefix of the schedule; default ``"sea_schedule"``.

    Returns
    -------
    ScheduleExport
        The paths of the schedule's files and of each design's.

    Raises
    ------
    InvalidParameterError
        If ``schedule`` is not a ``ScheduledImpedanceController``, ``prefix``
        is not a C identifier, or ``out_dir`` exists and is not a directory.

    Examples
    --------
    >>> import tempfile
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import ScheduledImpedanceController
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> def design(fraction):  # a cheap stiffness design: the PI cascade, verified
    ...     target = si.ImpedanceTarget.stiffness(fraction, p)
    ...     K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    ...     return si.make_design(p, target, si.Weights.paper(p, target), K)
    >>> sched = ScheduledImpedanceController([design(0.3), design(0.6)], 1000.0)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = export_schedule_c(sched, tmp)
    ...     header = out.header.read_text()
    >>> [line for line in header.splitlines() if "NDESIGNS" in line]
    ['#define SEA_SCHEDULE_NDESIGNS 2']
    """
    if not isinstance(schedule, ScheduledImpedanceController):
        raise InvalidParameterError(
            f"export_schedule_c needs a ScheduledImpedanceController, got "
            f"{type(schedule).__name__}.")
    if not isinstance(prefix, str) or not C_IDENTIFIER.match(prefix):
        raise InvalidParameterError(
            f"prefix must be a C identifier (letters, digits, underscores, not starting with a "
            f"digit), got {prefix!r}.")
    out = Path(out_dir)
    members = tuple(
        export_c(m, out, prefix=f"{prefix}_{i}",
                 description=f"member {i} of {prefix}: K_d = {kd:.6g} Nm/rad")
        for i, (m, kd) in enumerate(zip(schedule.members, schedule.K_d, strict=True)))
    n = len(members)
    up = prefix.upper()
    includes = "\n".join(f'#include "{m.prefix}.h"' for m in members)
    fields = "\n".join(f"    {m.prefix}_state m{i};" for i, m in enumerate(members))
    header = out / f"{prefix}.h"
    header.write_text(f"""\
/*
 * {prefix}.h -- gain-scheduled SEA impedance controller, generated by
 * sea_impedance.deploy.export_schedule. Do not edit: regenerate from the sweep.
 *
 * {n} designs for K_d = {", ".join(f"{k:.6g}" for k in schedule.K_d)} Nm/rad at
 * {schedule.rate_hz:g} Hz. Each sample: the commanded stiffness K_d (Nm/rad), the
 * measured torque tau_L (Nm) and the error e = -K_d phi_L - tau_L (Nm) -> the motor
 * velocity command (rad/s). The nearest design is used, with hysteresis
 * {schedule.hysteresis:g} of the spacing; at a change the new design's state is the
 * minimum-norm one whose output equals the previous command (bumpless).
 * A NaN/inf input latches a fault (output 0 rad/s) until init.
 */
#ifndef {up}_H
#define {up}_H

{includes}

#define {up}_NDESIGNS {n}
#define {up}_RATE_HZ {c_number(schedule.rate_hz)}

typedef struct {prefix}_state {prefix}_state;

struct {prefix}_state {{
{fields}
    int active;       /* index of the design in use */
    long switches;    /* changes of design since init */
    double last;      /* the command applied at the previous sample, rad/s */
    int fault;
}};

/* Zero every design, clear the faults, start with the design nearest K_d. */
void {prefix}_init({prefix}_state *s, double K_d);

/* One sample: commanded K_d (Nm/rad), tau_L (Nm), e (Nm) -> omega_d (rad/s). */
double {prefix}_step({prefix}_state *s, double K_d, double tau_L, double e);

#endif /* {up}_H */
""", encoding="utf-8")
    kd = _array(schedule.K_d)
    tables = []
    nmax = max(1, max(m.coefficients.nstates for m in schedule.members))
    for i, m in enumerate(schedule.members):
        c = m.coefficients
        n_i = c.nstates
        size = max(1, n_i)

        def flat(a: np.ndarray, count: int) -> str:
            return _array(np.asarray(a, dtype=float).reshape(-1)) if count else "{0.0}"
        tables.append(
            f"static const double A{i}[{max(1, n_i * n_i)}] = {flat(c.A, n_i)};\n"
            f"static const double B{i}[{max(1, 2 * n_i)}] = {flat(c.B, n_i)};\n"
            f"static const double L{i}[{size}] = {flat(c.L, n_i)};\n"
            f"static const double C{i}[{size}] = {flat(c.C, n_i)};\n"
            f"static const double D{i}[2] = {_array(np.asarray(c.D, dtype=float)[0])};")
    inits = "\n".join(f"    {m.prefix}_init(&s->m{i});" for i, m in enumerate(members))
    steps = "\n".join(f"    case {i}: return {m.prefix}_step(&s->m{i}, tau_L, e);"
                      for i, m in enumerate(members))
    faults = " || ".join(f"{m.prefix}_fault(&s->m{i})" for i, m in enumerate(members))
    transfers = "\n".join(
        f"        case {i}: transfer(s->m{i}.x, C{i}, D{i}, {m.nstates}, s->last, tau_L, e); "
        "break;" for i, m in enumerate(members))
    tracks = "\n".join(
        f"    if (s->active != {i} && !track(s->m{i}.x, A{i}, B{i}, L{i}, C{i}, D{i}, "
        f"{m.nstates}, tau_L, e, u)) {{\n"
        "        s->fault = 1;\n"
        f"        return {c_number(SAFE_OUTPUT)};\n"
        "    }" for i, m in enumerate(members))
    source = out / f"{prefix}.c"
    source.write_text(f"""\
/* {prefix}.c -- generated by sea_impedance.deploy.export_schedule; see {prefix}.h. */
#include <math.h>
#include "{prefix}.h"

static const double KD[{n}] = {kd};
{chr(10).join(tables)}

static int nearest(double K_d)
{{
    int i, best = 0;
    for (i = 1; i < {n}; ++i) {{
        if (fabs(KD[i] - K_d) < fabs(KD[best] - K_d)) {{
            best = i;
        }}
    }}
    return best;
}}

static int select_design(int active, double K_d)
{{
    int j = nearest(K_d);
    if (j == active) {{
        return active;
    }}
    if (j == active + 1 || j == active - 1) {{
        double gap = fabs(KD[j] - KD[active]);
        if (fabs(K_d - KD[active]) - fabs(K_d - KD[j]) <= {c_number(schedule.hysteresis)} * gap) {{
            return active;
        }}
    }}
    return j;
}}

/* x <- x + C (u - C x - D y) / |C|^2: the state nearest x whose output is u. */
static void transfer(double *x, const double *C, const double *D, int n, double u,
                     double tau_L, double e)
{{
    int k;
    double norm2 = 0.0, cx = 0.0, rhs;
    for (k = 0; k < n; ++k) {{
        norm2 += C[k] * C[k];
        cx += C[k] * x[k];
    }}
    rhs = u - cx - (D[0] * tau_L + D[1] * e);
    for (k = 0; k < n; ++k) {{
        x[k] = norm2 > 0.0 ? x[k] + C[k] * (rhs / norm2) : x[k];
    }}
}}

/* An inactive design follows the loop: x <- A x + B y + L (applied - C x - D y).
   Returns 0, leaving x as it was, when the result is not finite. */
static int track(double *x, const double *A, const double *B, const double *L,
                 const double *C, const double *D, int n, double tau_L, double e,
                 double applied)
{{
    int r, k;
    double u = D[0] * tau_L + D[1] * e, next[{nmax}];
    for (k = 0; k < n; ++k) {{
        u += C[k] * x[k];
    }}
    for (r = 0; r < n; ++r) {{
        double acc = B[2 * r] * tau_L + B[2 * r + 1] * e + L[r] * (applied - u);
        for (k = 0; k < n; ++k) {{
            acc += A[r * n + k] * x[k];
        }}
        if (!isfinite(acc)) {{
            return 0;
        }}
        next[r] = acc;
    }}
    for (r = 0; r < n; ++r) {{
        x[r] = next[r];
    }}
    return 1;
}}

void {prefix}_init({prefix}_state *s, double K_d)
{{
{inits}
    s->active = isfinite(K_d) ? nearest(K_d) : 0;
    s->switches = 0;
    s->last = 0.0;
    s->fault = 0;
}}

static double member_step({prefix}_state *s, double tau_L, double e)
{{
    switch (s->active) {{
{steps}
    default: return {c_number(SAFE_OUTPUT)};
    }}
}}

double {prefix}_step({prefix}_state *s, double K_d, double tau_L, double e)
{{
    int j;
    double u;
    if (s->fault || {faults} || !isfinite(K_d) || !isfinite(tau_L) || !isfinite(e)) {{
        s->fault = 1;
        return {c_number(SAFE_OUTPUT)};
    }}
    j = select_design(s->active, K_d);
    if (j != s->active) {{
        switch (j) {{
{transfers}
        default: break;
        }}
        s->active = j;
        s->switches += 1;
    }}
    u = member_step(s, tau_L, e);
    if ({faults}) {{
        return {c_number(SAFE_OUTPUT)};
    }}
{tracks}
    s->last = u;
    return u;
}}
""", encoding="utf-8")
    return ScheduleExport(header=header, source=source, prefix=prefix, members=members)

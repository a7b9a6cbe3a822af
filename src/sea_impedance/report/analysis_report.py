"""The text report of one design, and its figures: what ``sea-impedance analyze`` prints and writes."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..paper import RELAXED_PASSIVITY_BAND_HZ

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..simulation import SimulationResult

__all__ = ["analyze_design", "analysis_figures", "ANALYSIS_FIGURES"]

ANALYSIS_FIGURES = ("impedance.png", "hand_motion.png", "controller_bode.png",
                    "velocity_channel.png")
"""The files ``analyze_design(..., out_dir=...)`` writes, in this order."""


def analysis_figures(design: Any, simulation: SimulationResult, *,
                     band_hz: float = RELAXED_PASSIVITY_BAND_HZ) -> dict[str, Figure]:
    """The figures of one design, by file name (see :data:`ANALYSIS_FIGURES`).

    * ``impedance.png``: rendered Z_a beside the desired Z_d (paper Fig. 7a,
      eq. 4 and 7), the band 0-``band_hz`` shaded;
    * ``hand_motion.png``: desired and actual torque, velocity command and
      motor velocity over the last 2.5 periods of ``simulation`` (the steady
      state, as in the paper's Fig. 6);
    * ``controller_bode.png``: the controller K from tau_L and from e to
      omega_d (paper Fig. 4), magnitude and phase over Hz;
    * ``velocity_channel.png``: |omega_d / phi_L| against the motor velocity
      limit per rad of hand motion, the paper's 2 rad, 2 Hz point marked.

    Every title names the case: K_d, B_d, M_d and gamma_e, gamma_u asked
    and verified.

    Parameters
    ----------
    design : ImpedanceDesign
    simulation : SimulationResult
        A run of the design under a sinusoidal hand motion.
    band_hz : float
        f_max, the upper edge of the relaxed-passivity band, Hz.
    """
    from . import figures as F

    case = [("", design)]
    return {
        "impedance.png": F.impedance_figure(design, band_hz=band_hz),
        "hand_motion.png": F.hand_motion_figure(simulation, design),
        "controller_bode.png": F.controller_bode_figure(case, band_hz=band_hz),
        "velocity_channel.png": F.velocity_channel_figure(case, band_hz=band_hz),
    }


def analyze_design(design: Any, *, band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                   out_dir: Path | None = None, duration: float = 40.0) -> str:
    """Impedance, passivity, poles and hand-motion figures of an :class:`ImpedanceDesign`.

    Everything comes from the design itself (its actuator, target, weights
    and controller). The hand-motion figure is the steady state of a
    ``duration``-second simulation of the paper's 2 rad, 2 Hz motion; with
    ``out_dir`` the figures of :func:`analysis_figures` are written there.

    Parameters
    ----------
    design : ImpedanceDesign
    band_hz : float
        f_max, the upper edge of the relaxed-passivity band, Hz; default
        5 Hz as in the paper (Section 4.2).
    out_dir : Path, optional
        Folder for the PNG figures (created if missing).
    duration : float
        Simulated time, s.

    Returns
    -------
    str
        The report text.
    """
    from ..analysis import closed_loop_poles, passivity
    from ..loop import closed_loop_physical
    from ..motion import Sinusoid
    from ..simulation import simulate

    loop = closed_loop_physical(design)
    pas = passivity(loop, f_max_hz=band_hz)
    sim = simulate(design, Sinusoid(), duration=duration)
    poles = closed_loop_poles(loop)
    lines = [f"passivity (relaxed: phase of Z within +-90 deg below f_max = {band_hz:g} Hz):",
             pas.summary(), "hand motion 2 rad at 2 Hz (simulated):",
             sim.metrics().summary(),
             f"closed-loop poles (rad/s): slowest {np.min(np.abs(poles)):.4g}, fastest "
             f"{np.max(np.abs(poles)):.4g}, max real part {np.max(poles.real):.4g}"]
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name, fig in analysis_figures(design, sim, band_hz=band_hz).items():
            fig.savefig(out_dir / name, dpi=120)
            written.append(str(out_dir / name))
        lines.append("wrote " + ", ".join(written))
    return "\n".join(lines)

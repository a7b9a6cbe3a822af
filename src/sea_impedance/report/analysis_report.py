"""The text report of one design, and its figures: what ``sea-impedance analyze`` prints."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..paper import RELAXED_PASSIVITY_BAND_HZ

__all__ = ["analyze_design"]


def analyze_design(design: Any, *, band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                   out_dir: Path | None = None, duration: float = 40.0) -> str:
    """Impedance, passivity, poles and hand-motion figures of an :class:`ImpedanceDesign`.

    Everything comes from the design itself (its actuator, target, weights
    and controller). The hand-motion figures are the steady state of a
    ``duration``-second simulation of the paper's 2 rad, 2 Hz motion.
    """
    from ..analysis import closed_loop_poles, impedance_response, passivity, plot_impedance
    from ..simulation import Sinusoid, closed_loop_physical, simulate

    loop = closed_loop_physical(design.params, design.target, design.weights, design.controller)
    pas = passivity(loop, f_max_hz=band_hz)
    sim = simulate(design, Sinusoid(), duration=duration)
    poles = closed_loop_poles(loop)
    lines = ["passivity:", pas.summary(), "hand motion 2 rad at 2 Hz (simulated):",
             sim.metrics().summary(),
             f"closed-loop poles (rad/s): slowest {np.min(np.abs(poles)):.4g}, fastest "
             f"{np.max(np.abs(poles)):.4g}, max real part {np.max(poles.real):.4g}"]
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        plot_impedance(impedance_response(loop, design.target)).savefig(
            out_dir / "impedance.png", dpi=120)
        sim.plot().savefig(out_dir / "hand_motion.png", dpi=120)
        lines.append(f"wrote {out_dir / 'impedance.png'} and {out_dir / 'hand_motion.png'}")
    return "\n".join(lines)

"""Generic linear time-invariant numerics: no SEA code, no drawing.

:func:`freqresp` is the one frequency response of the package: every transfer
function, controller and closed loop is evaluated through it, at points of the
s-plane (``j omega``) or the z-plane (``exp(j omega dt)``).
"""

from .frequency import db, freqresp, phase_deg, poles, siso_response, state_matrices

__all__ = ["db", "freqresp", "phase_deg", "poles", "siso_response", "state_matrices"]

"""The actuators and stand-in logs of the identification tests (test_identify*.py).

The logs come from the hardware stand-in (``simulate_open_loop``: RK4 physics
with sensor noise, encoder quantization, Coulomb friction ``tanh`` and a
one-sample delay, none of which the fit is told about) for actuators that are
not the paper's. The truth is what the stand-in was given.
"""

from __future__ import annotations

from sea_impedance import SEAParameters
from sea_impedance.deploy import simulate_open_loop
from sea_impedance.identify import RigLog, excitation

# Two actuators unlike the paper's Table 1 (heavier and stiffer; lighter, softer, other drive).
HEAVY = SEAParameters.paper().replace(J_A=1.1e-3, b_f=0.01, K_s=0.08)
LIGHT = SEAParameters.paper().replace(J_A=4.2e-4, b_f=0.003, K_s=0.031, K_pv=0.06, K_iv=2.0,
                                      velocity_limit=30.0)
DYNAMIC = ("J_A", "b_f", "K_s", "K_pv", "K_iv")


def static(p: SEAParameters) -> dict[str, float]:
    return {"r": p.r, "K_g": p.K_g, "velocity_limit": p.velocity_limit}


def drive(p: SEAParameters) -> dict[str, float]:
    return {"K_pv": p.K_pv, "K_iv": p.K_iv, **static(p)}


def log_of(run, seed: int, columns: tuple[str, ...]) -> RigLog:
    m = run.measured(seed=seed)
    return RigLog.from_arrays(**{c: m[c] for c in columns})


def heavy_stand_in_run():
    """The heavy actuator on the stand-in, link clamped, 20 s of a 0.2-40 Hz excitation."""
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=HEAVY)
    return simulate_open_loop(HEAVY, ex.omega_d, ex.rate_hz)

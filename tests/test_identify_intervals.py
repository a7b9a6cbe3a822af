"""Identification's 95 % intervals: how often they cover the truth, on many stand-in logs.

Apart from ``test_identify.py`` so that its long friction case (8 fits with the friction
in the loop, about 7 minutes) runs beside the rest of identification on the other test
worker.
"""

from __future__ import annotations

import numpy as np
import pytest
from identify_cases import HEAVY, drive, heavy_stand_in_run, log_of

from sea_impedance.deploy import HardwareConfig, simulate_open_loop
from sea_impedance.identify import excitation, identify


def coverage(run, truth, columns, known, seeds, friction=True):
    hits, ratios = {}, []
    for seed in seeds:
        result = identify(log_of(run, seed, columns), known, validation=0.0, friction=friction)
        for name in result.estimated:
            err = abs(getattr(result.params, name) / getattr(truth, name) - 1)
            hits.setdefault(name, []).append(err <= result.half_width[name])
            ratios.append(err / result.half_width[name])
    return {n: float(np.mean(h)) for n, h in hits.items()}, float(np.median(ratios))


def test_intervals_cover_the_truth_when_the_model_holds():
    # Noise, quantization (each run with its own encoder zero) and the delay, no friction, fitted
    # without the friction term: the model class holds the stand-in. 12 runs x 3 parameters:
    # a 95 % interval misses 1.8 of the 36 on average, 5 or more with probability 3 %.
    # Measured: 35 of 36 covered (b_f 11 of 12), median error / half-width 0.41.
    ex = excitation(duration=20, band_hz=(0.2, 40.0), params=HEAVY)
    config = HardwareConfig().with_changes(coulomb_friction=0.0)
    run = simulate_open_loop(HEAVY, ex.omega_d, ex.rate_hz, config=config)
    covered, ratio = coverage(run, HEAVY, ("t", "omega_d", "tau_L"), drive(HEAVY), range(12),
                              friction=False)
    assert np.mean(list(covered.values())) >= 32 / 36, covered
    # Honest, not merely wide: the typical error is a sizeable part of the half-width
    # (0.34 for exact normal intervals; 0.08 would mean intervals four times too wide).
    assert ratio > 0.15, ratio


@pytest.mark.slow
def test_intervals_with_the_stand_in_friction():
    # The stand-in as it is: its Coulomb friction (tanh of omega / 0.01 rad/s) is in the model
    # class of the final fit. Measured: 23 of 24 covered (K_s 7 of 8), median error /
    # half-width 0.46. With the friction only superposed on linear responses (the fit before
    # its final stage), b_f was biased by about -0.05 %, its own half-width, here, and by
    # -0.5 % (against +-0.36 %) on an actuator ten times heavier.
    covered, ratio = coverage(heavy_stand_in_run(), HEAVY, ("t", "omega_d", "tau_L"),
                              drive(HEAVY), range(8))
    assert np.mean(list(covered.values())) >= 22 / 24, covered
    assert ratio > 0.15, ratio

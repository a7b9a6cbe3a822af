"""Tests of sea_impedance.identify.excitation: velocity-command excitation signals.

Reference values are analytic (DFT of a periodic signal, instantaneous frequency of
a logarithmic sweep, sinc^2 spectrum of a held PRBS) or measured here and stated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from sea_impedance.errors import InvalidParameterError
from sea_impedance.identify.excitation import KINDS, Excitation, excitation
from sea_impedance.model.parameters import SEAParameters

PAPER = SEAParameters.paper()  # velocity_limit = 44 rad/s

# A few configurations besides the default, for the invariants every signal must keep.
CONFIGS = [
    {},
    {"band_hz": (0.5, 100.0), "rate_hz": 2000.0, "duration": 9.0, "amplitude": 30.0},
    {"band_hz": (1.3, 17.0), "rate_hz": 500.0, "duration": 7.7, "fraction": 0.6},
    {"band_hz": (2.0, 240.0), "rate_hz": 500.0, "duration": 5.0},  # high edge near Nyquist
]


def crest(x: np.ndarray) -> float:
    return float(np.max(np.abs(x)) / np.sqrt(np.mean(x ** 2)))


def one_period(e: Excitation) -> np.ndarray:
    assert e.period_s is not None
    return e.omega_d[: round(e.period_s * e.rate_hz)]


# --- invariants of every kind -----------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("config", CONFIGS)
def test_peak_is_the_amplitude_and_below_the_velocity_limit(kind, config):
    e = excitation(kind, **config)
    expected = config.get("amplitude", config.get("fraction", 0.25) * PAPER.velocity_limit)
    assert e.kind == kind
    assert e.amplitude == expected
    assert_allclose(np.max(np.abs(e.omega_d)), expected, rtol=1e-12, atol=0)
    assert np.max(np.abs(e.omega_d)) < PAPER.velocity_limit
    assert_array_equal(e.t, np.arange(e.t.size) / e.rate_hz)
    assert e.t[-1] < config.get("duration", 60.0)
    assert np.all(np.isfinite(e.omega_d))


def test_default_amplitude_is_a_quarter_of_the_paper_velocity_limit():
    assert excitation().amplitude == 11.0
    slow = PAPER.replace(velocity_limit=10.0)
    assert excitation("chirp", params=slow, fraction=0.5).amplitude == 5.0


@pytest.mark.parametrize("kind", ["multisine", "prbs"])
@pytest.mark.parametrize("config", CONFIGS)
def test_periodic_kinds_hold_whole_periods_and_have_zero_mean(kind, config):
    e = excitation(kind, **config)
    rate, duration = e.rate_hz, config.get("duration", 60.0)
    assert e.period_s is not None
    n_period = e.period_s * rate
    assert n_period == round(n_period)
    n_period = round(n_period)
    periods, rest = divmod(e.omega_d.size, n_period)
    assert rest == 0 and periods >= 2
    assert (periods + 1) * n_period > round(duration * rate)  # no further whole period would fit
    assert e.period_s >= 1 / e.band_hz[0] - 1 / rate  # the period reaches the band's low edge
    assert_array_equal(e.omega_d.reshape(periods, n_period), np.tile(one_period(e), (periods, 1)))
    assert abs(np.mean(one_period(e))) < 1e-12 * e.amplitude


# --- multisine ---------------------------------------------------------------------------------

@pytest.mark.parametrize("config", CONFIGS)
def test_multisine_spectrum_is_flat_on_the_lines_and_empty_elsewhere(config):
    e = excitation(**config)
    x = one_period(e)
    spectrum = np.abs(np.fft.rfft(x))
    f = np.fft.rfftfreq(x.size, 1 / e.rate_hz)
    assert e.lines_hz is not None
    excited = np.isin(np.arange(f.size), np.round(e.lines_hz * e.period_s).astype(int))
    assert excited.sum() == e.lines_hz.size
    assert np.max(spectrum[~excited]) < 1e-9 * np.max(spectrum)
    assert_allclose(spectrum[excited], np.max(spectrum), rtol=1e-6)
    assert_allclose(f[excited], e.lines_hz, rtol=1e-12)
    # The lines are every harmonic of f0 = 1 / period, from the low edge to the high edge.
    low, high = e.band_hz
    f0 = 1 / e.period_s
    assert_allclose(e.lines_hz, f0 * np.arange(1, e.lines_hz.size + 1), rtol=1e-12)
    assert low <= e.lines_hz[0] < low * (1 + low / e.rate_hz) + 1e-12
    assert e.lines_hz[-1] <= high < e.lines_hz[-1] + f0


def test_multisine_default_layout():
    e = excitation()
    assert e.period_s == 10.0 and e.omega_d.size == 60_000
    assert e.lines_hz is not None and e.lines_hz.size == 400
    assert_allclose(e.lines_hz[[0, -1]], [0.1, 40.0], rtol=1e-12)


def test_multisine_crest_factor_beats_random_and_schroeder_phases():
    # Measured on the default (400 lines, 10 000 samples per period): 1.501 after
    # clipping; Schroeder phases alone give 1.663; the 10 random-phase draws below give
    # 3.1 to 4.5. (A chirp has about sqrt(2) = 1.43, a PRBS about 1.0.)
    e = excitation()
    assert e.lines_hz is not None
    n, bins = 10_000, np.arange(1, 401)
    rng = np.random.default_rng(1)
    random_crest = []
    for _ in range(10):
        spectrum = np.zeros(n // 2 + 1, dtype=complex)
        spectrum[bins] = np.exp(1j * rng.uniform(0, 2 * np.pi, bins.size))
        random_crest.append(crest(np.fft.irfft(spectrum, n)))
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[bins] = np.exp(-1j * np.pi * bins * (bins - 1) / bins.size)
    schroeder = crest(np.fft.irfft(spectrum, n))
    assert e.crest_factor < 1.55
    assert e.crest_factor < schroeder - 0.1
    assert e.crest_factor < 0.6 * min(random_crest)
    assert e.crest_factor == pytest.approx(crest(e.omega_d), rel=1e-15)


@pytest.mark.parametrize("config", CONFIGS[1:])
def test_multisine_crest_factor_stays_low_for_other_bands(config):
    e = excitation(**config)
    assert e.crest_factor < 1.75  # measured 1.26 to 1.51 for these bands


# --- chirp -------------------------------------------------------------------------------------

def test_chirp_starts_and_ends_at_zero_and_is_not_periodic():
    e = excitation("chirp")
    assert e.omega_d[0] == 0.0 and e.omega_d[-1] == 0.0
    assert e.period_s is None and e.lines_hz is None
    assert e.omega_d.size == 60_000
    fade = round(0.02 * e.omega_d.size)
    assert np.max(np.abs(e.omega_d[:20])) < 1e-3 * e.amplitude  # a gentle start
    assert np.max(np.abs(e.omega_d[fade:-fade])) > 0.99 * e.amplitude


def test_chirp_instantaneous_frequency_is_a_log_sweep_across_the_band():
    band, duration, rate = (1.0, 40.0), 20.0, 1000.0
    e = excitation("chirp", band_hz=band, duration=duration, rate_hz=rate)
    t, x = e.t, e.omega_d
    T, ratio = t[-1], band[1] / band[0]

    def cycles(a: float, b: float) -> float:  # integral of f(t) = f_low ratio**(t/T)
        return band[0] * T / math.log(ratio) * (ratio ** (b / T) - ratio ** (a / T))

    sign_changes = np.flatnonzero(np.diff(np.signbit(x)))
    for a, b in [(0.5, 3.0), (8.0, 10.0), (17.5, 19.5)]:  # start, middle and end of the sweep
        window = (t[sign_changes] >= a) & (t[sign_changes] < b)
        assert abs(window.sum() - 2 * cycles(a, b)) <= 2
    # Local frequency 1 / (2 x spacing of zero crossings): log f is linear in t and runs
    # from the low edge at t = 0 to the high edge at t = T.
    crossings = t[sign_changes]
    mid, local_f = (crossings[1:] + crossings[:-1]) / 2, 0.5 / np.diff(crossings)
    keep = (mid > 2.0) & (mid < 19.0)
    slope, intercept = np.polyfit(mid[keep], np.log(local_f[keep]), 1)
    assert_allclose(np.exp([intercept, intercept + slope * T]), band, rtol=0.03)


# --- prbs --------------------------------------------------------------------------------------

@pytest.mark.parametrize("config", CONFIGS)
def test_prbs_is_a_two_level_maximum_length_sequence(config):
    e = excitation("prbs", **config)
    x = one_period(e)
    levels = np.unique(x)
    assert levels.size == 2
    # Before mean removal the levels are +-1: a maximum-length sequence of 2**m - 1 bits
    # has one more "+1" than "-1", so the mean is 1 / (2**m - 1) and the levels differ
    # from -+peak by that shift.
    high_count = int(np.sum(x == levels[1]))
    low_count = x.size - high_count
    hold = math.gcd(high_count, low_count)
    bits = x.size // hold
    assert bits + 1 == 2 ** round(math.log2(bits + 1))
    assert (high_count - low_count) // hold == 1
    shift = 1 / bits
    assert_allclose(levels, e.amplitude * np.array([-1.0, (1 - shift) / (1 + shift)]), rtol=1e-12)
    # Each bit is held for a whole number of samples, at a bit rate >= 2.5 x high edge.
    runs = np.diff(np.flatnonzero(np.diff(x)))
    assert np.all(runs % hold == 0)
    assert e.rate_hz / hold >= 2.5 * e.band_hz[1] or hold == 1


@pytest.mark.parametrize("config", CONFIGS)
def test_prbs_power_at_the_high_edge_is_within_6_db_of_low_frequencies(config):
    e = excitation("prbs", **config)
    x = one_period(e)
    power = np.abs(np.fft.rfft(x)) ** 2
    f = np.fft.rfftfreq(x.size, 1 / e.rate_hz)
    low, high = e.band_hz
    low_power = np.mean(power[(f > 0) & (f <= 3 * low)])
    edge_power = np.mean(power[(f >= 0.95 * high) & (f <= high)])
    # Measured -2.3 to 0.0 dB for CONFIGS; sinc^2(0.4) = -2.4 dB by design.
    assert 10 * np.log10(edge_power / low_power) > -6.0


def test_prbs_seed_shifts_the_sequence():
    a, b = excitation("prbs", seed=0), excitation("prbs", seed=3)
    pa, pb = one_period(a), one_period(b)
    assert not np.array_equal(pa, pb)
    shifts = [np.array_equal(np.roll(pa, k), pb) for k in range(0, pa.size, 10)]
    assert any(shifts)


# --- value object and CSV ----------------------------------------------------------------------

def test_arrays_are_read_only():
    e = excitation()
    with pytest.raises(ValueError):
        e.omega_d[0] = 1.0


@pytest.mark.parametrize("kind", KINDS)
def test_csv_round_trip_is_exact(kind, tmp_path):
    e = excitation(kind, band_hz=(1.0, 40.0), duration=3.0)
    path = e.to_csv(tmp_path / f"{kind}.csv")
    assert path == tmp_path / f"{kind}.csv"
    with open(path, encoding="utf-8") as handle:
        assert handle.readline() == "t,omega_d\n"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (e.t.size, 2)
    assert_array_equal(data[:, 0], e.t)
    assert_array_equal(data[:, 1], e.omega_d)


# --- bad input ---------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, message", [
    ({"kind": "sine"}, r"unknown excitation kind 'sine'; choose one of multisine, chirp, prbs"),
    ({"band_hz": (40.0, 0.1)}, r"0 < low < high, got low 40.0 Hz and high 0.1 Hz"),
    ({"band_hz": (0.0, 40.0)}, r"low edge \(Hz\) must be positive, got 0.0"),
    ({"band_hz": 40.0}, r"band_hz must be a pair \(low, high\) in Hz, got 40.0"),
    ({"band_hz": (0.1, 500.0)}, r"500.0 Hz is at or above the Nyquist frequency 500.0 Hz.*below 500.0 Hz"),
    ({"band_hz": (0.1, float("nan"))}, r"high edge \(Hz\) must be finite, got nan"),
    ({"duration": float("nan")}, r"duration \(length of the experiment, s\) must be finite, got nan"),
    ({"duration": -1.0}, r"duration .* must be positive, got -1.0; give the length"),
    ({"duration": 19.0}, r"duration 19.0 s holds fewer than 2 periods .*10.0 s each.*duration >= 20.0 s"),
    ({"kind": "prbs", "duration": 20.0}, r"fewer than 2 periods of the prbs .*duration >= 20.46 s"),
    ({"kind": "chirp", "duration": 10.0}, r"shorter than 2 periods .*duration >= 20.0 s"),
    ({"rate_hz": float("nan")}, r"rate_hz \(sampling rate, Hz\) must be finite, got nan"),
    ({"rate_hz": -1000.0}, r"rate_hz .* must be positive, got -1000.0"),
    ({"amplitude": 0.0}, r"amplitude \(peak velocity command, rad/s\) must be positive, got 0.0"),
    ({"amplitude": 44.0}, r"amplitude 44.0 rad/s is at or above the motor velocity limit 44.0 rad/s"
                          r".*saturate.*below 44.0 rad/s, e.g. 11.0 rad/s"),
    ({"fraction": 1.0}, r"fraction must lie in \(0, 1\), got 1.0; give e.g. 0.25"),
    ({"fraction": 0.0}, r"fraction must lie in \(0, 1\), got 0.0"),
    ({"params": {"velocity_limit": 44.0}}, r"params must be SEAParameters, got dict"),
    ({"seed": -1}, r"seed must be a non-negative integer, got -1"),
    ({"band_hz": (300.0, 301.0)}, r"holds no harmonic of f0 = 333.3"),
])
def test_bad_input_is_refused_with_the_value_and_the_fix(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        excitation(**kwargs)

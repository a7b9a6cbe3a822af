"""Tests of the report figures: rendered headless, not blank, labelled with units.

The figures are matplotlib ``Figure`` objects made without pyplot; the tests save
them as PNG and check that the image has content (pixel variance), that every
axes has drawn lines, and that the axis labels carry units.
"""

from __future__ import annotations

import matplotlib
import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

import sea_impedance as si
from sea_impedance.analysis import (
    impedance_response,
    plot_impedance,
    plot_sensitivity,
    plot_weight_influence,
    sensitivity_response,
)
from sea_impedance.errors import InvalidParameterError
from sea_impedance.report import figure5, figure6, figure7, save_figure
from sea_impedance.simulation import Sinusoid, closed_loop_physical, simulate

P = si.PAPER_PLATFORM
STIFFNESS_CASES = ("stiffness-0.3", "stiffness-0.6", "stiffness-0.9")


@pytest.fixture(scope="module")
def designed(paper_designs):
    """Designs at the paper's bounds and a short simulation of each (4 s of 2 Hz motion)."""
    return {name: (target, weights, result,
                   simulate(result, Sinusoid(), params=P, target=target, weights=weights,
                            duration=4.0, settle=2.0))
            for name, (_case, target, weights, result) in paper_designs.items()}


def _check_png(path, min_variance=1e-3):
    image = mpimg.imread(str(path))
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 500
    assert float(np.var(image[..., :3])) > min_variance, "the image is (nearly) blank"


def _check_axes(fig: Figure, n_axes: int, units: tuple[str, ...]):
    axes = fig.get_axes()
    assert len(axes) == n_axes
    labels = " ".join(ax.get_xlabel() + " " + ax.get_ylabel() for ax in axes)
    for unit in units:
        assert unit in labels, f"no axis labelled with {unit!r}: {labels!r}"
    for ax in axes:
        assert ax.get_lines(), "an axes without any line"
        for line in ax.get_lines():
            y = np.asarray(line.get_ydata(), dtype=float)
            assert np.all(np.isfinite(y[np.isfinite(y)]))


def test_figures_leave_pyplot_and_the_backend_alone(designed):
    """The library never calls matplotlib.use, and its figures are not pyplot-managed
    (no global figure list to leak into); the tests run with MPLBACKEND=Agg."""
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    target, weights, result, sim = designed["stiffness-0.9"]
    figs = [figure5(result, P, target, weights), figure6([("0.9", sim)]), sim.plot()]
    assert plt.get_fignums() == before
    assert matplotlib.get_backend().lower() == "agg"
    assert all(isinstance(f, Figure) for f in figs)


def test_figure5(designed, tmp_path):
    target, weights, result, _ = designed["stiffness-0.6"]
    fig = figure5(result, P, target, weights, path=tmp_path / "fig5.png")
    _check_png(tmp_path / "fig5.png")
    _check_axes(fig, 1, ("(Hz)", "(dB)"))
    labels = fig.get_axes()[0].get_legend_handles_labels()[1]
    assert any("W_e" in lab for lab in labels) and any("|S|" in lab for lab in labels)
    assert any("bound" in lab for lab in labels)         # stiffness target: gamma_e bound drawn


def test_figure6(designed, tmp_path):
    runs = [(f"K_d = {si.paper_case(n).K_d_fraction} K_s", designed[n][3])
            for n in STIFFNESS_CASES]
    fig = figure6(runs, path=tmp_path / "fig6.png")
    _check_png(tmp_path / "fig6.png")
    _check_axes(fig, 6, ("(Nm)", "(rad/s)", "time (s)"))
    assert fig.legends, "figure-level legend missing"
    first = fig.get_axes()[0]
    assert "0.3" in first.get_title() and "Nm" in first.get_title()
    with pytest.raises(InvalidParameterError, match="at least one"):
        figure6([])
    with pytest.raises(InvalidParameterError, match=r"\(case name, SimulationResult\) pairs"):
        figure6([("a", 3.0)])


def test_figure7(designed, tmp_path):
    target, weights, result, _ = designed["stiffness-0.9"]
    fig = figure7(result, P, target, weights, path=tmp_path / "fig7.png")
    _check_png(tmp_path / "fig7.png")
    _check_axes(fig, 4, ("(Hz)", "Nm·s/rad", "(deg)"))
    titles = [ax.get_title() for ax in fig.get_axes()]
    assert any(t.startswith("(a)") for t in titles) and any(t.startswith("(b)") for t in titles)


def test_simulation_plot_and_window(designed, tmp_path):
    sim = designed["stiffness-0.3"][3]
    fig = sim.plot()
    _check_axes(fig, 2, ("(Nm)", "(rad/s)", "time (s)"))
    save_figure(fig, tmp_path / "sub" / "sim.png")
    _check_png(tmp_path / "sub" / "sim.png")
    windowed = sim.plot(window_s=(3.0, 4.0))
    x = windowed.get_axes()[0].get_lines()[0].get_xdata()
    assert x.min() >= 3.0 and x.max() <= 4.0
    with pytest.raises(InvalidParameterError, match="contains no samples"):
        sim.plot(window_s=(10.0, 11.0))


def test_saturated_run_shows_the_limit(designed):
    target, weights, result, _ = designed["stiffness-0.3"]
    sim = simulate(result, Sinusoid(frequency_hz=8.0), params=P, target=target, weights=weights, duration=1.0,
                   settle=0.5, nonlinear=True)
    labels = sim.plot().get_axes()[1].get_legend_handles_labels()[1]
    assert "velocity limit" in labels and "applied (saturated)" in labels


def test_analysis_plots_standalone(designed, tmp_path):
    target, weights, result, _ = designed["stiffness-0.9"]
    cl = closed_loop_physical(P, target, weights, result)
    figs = [
        plot_impedance(impedance_response(cl, target)),
        impedance_response(cl, target).plot(band_hz=None),
        plot_weight_influence(si.paper_case("general").target(P), si.lowpass(500.0, 2)),
        plot_sensitivity(sensitivity_response(P, target, weights, result), gamma_e=0.0222),
    ]
    for i, fig in enumerate(figs):
        assert isinstance(fig, Figure)
        save_figure(fig, tmp_path / f"a{i}.png")
        _check_png(tmp_path / f"a{i}.png")
    mag, phase = figs[0].get_axes()
    assert "Nm·s/rad" in mag.get_ylabel() and "deg" in phase.get_ylabel()
    assert mag.get_xscale() == "log"

"""Tests of the report figures: rendered headless, not blank, labelled with units.

The figures are matplotlib ``Figure`` objects made without pyplot; the tests save
them as PNG and check that the image has content (pixel variance), that every
axes has drawn lines, and that the axis labels carry units. They also check what
the figures say: every title names the case (K_d, B_d, M_d and the bounds asked
and verified), time histories show 2.5 periods of the steady state, and the
drawn frequency responses equal ``C (jwI - A)^-1 B + D`` computed here with numpy
from the controller's or the closed loop's matrices.
"""

from __future__ import annotations

import dataclasses

import matplotlib
import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

import sea_impedance as si
from sea_impedance.analysis.frequency import impedance_response, sensitivity_response
from sea_impedance.analysis.simulation import simulate
from sea_impedance.errors import InvalidParameterError
from sea_impedance.loop import closed_loop_physical
from sea_impedance.model.motion import Sinusoid
from sea_impedance.report import figure5, figure6, figure7, save_figure
from sea_impedance.report.figures import (
    bounds_text,
    case_title,
    controller_bode_figure,
    impedance_figure,
    plot_weight_influence,
    steady_state_window,
    target_text,
    velocity_channel_figure,
)
from sea_impedance.report.plots import plot_impedance, plot_sensitivity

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
    # One sub-figure per case, titled by the case name; its axes give the steady-state peaks.
    assert [sub.get_suptitle() for sub in fig.subfigs] == [name for name, _ in runs]
    first = fig.get_axes()[0]
    assert "Nm" in first.get_title() and "steady state" in first.get_title()
    # Default window: the last 2.5 periods of the 2 Hz motion, i.e. (4 - 1.25, 4) s.
    for ax in fig.get_axes():
        np.testing.assert_allclose(ax.get_xlim(), (2.75, 4.0), rtol=0, atol=1.5e-3)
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
    cl = closed_loop_physical(result, params=P, target=target, weights=weights)
    figs = [
        plot_impedance(impedance_response(cl, target)),
        impedance_response(cl, target).plot(band_hz=None),
        plot_weight_influence(si.paper_case("general").target(P), si.lowpass(500.0, 2)),
        plot_sensitivity(sensitivity_response(result, params=P, target=target, weights=weights),
                         gamma_e=0.0222),
    ]
    for i, fig in enumerate(figs):
        assert isinstance(fig, Figure)
        save_figure(fig, tmp_path / f"a{i}.png")
        _check_png(tmp_path / f"a{i}.png")
    mag, phase = figs[0].get_axes()
    assert "Nm·s/rad" in mag.get_ylabel() and "deg" in phase.get_ylabel()
    assert mag.get_xscale() == "log"


# ----------------------------------------------------------------- titles name the case


def _titles(fig: Figure) -> str:
    """Every title of a figure: axes titles, sub-figure and figure suptitles."""
    texts = [ax.get_title() for ax in fig.get_axes()]
    texts += [sub.get_suptitle() for sub in fig.subfigs]
    texts.append(fig.get_suptitle())
    return "\n".join(texts)


def test_case_title_names_target_and_bounds(designed):
    target, _weights, result, _ = designed["stiffness-0.6"]
    title = case_title(result, P, target, name="stiffness-0.6")
    first, second = title.split("\n")
    assert first.startswith("stiffness-0.6: ")
    # K_d = 0.6 K_s = 0.6 * 2 * 0.0242 = 0.02904 Nm/rad (Table 1); B_d and M_d named at zero.
    assert "$K_d$ = 0.02904 Nm/rad (0.6 $K_s$)" in first
    assert "$B_d$ = 0 Nm·s/rad" in first and "$M_d$ = 0 kg·m²" in first
    assert second == (f"$\\gamma_e$ asked 0.033, verified {result.hinf_norm:.4g}; "
                      f"$\\gamma_u$ asked 29.9, verified {result.h2_norm:.4g}")
    minimized = dataclasses.replace(result, provenance=dataclasses.replace(result.provenance,
                                                                       gamma_e=None))
    assert bounds_text(minimized).startswith("$\\gamma_e$ not asked, verified ")


def test_target_text_general_case_and_wrapping():
    general = si.paper_case("general").target(P)
    text = target_text(general, P)
    # B_d = 0.5 b_f = 0.00295 Nm s/rad and M_d = 0.1 J_A = 6.9e-5 kg m^2 (Table 1).
    assert "$B_d$ = 0.00295 Nm·s/rad (0.5 $b_f$)" in text
    assert "$M_d$ = 6.9e-05 kg·m² (0.1 $J_A$)" in text
    wrapped = target_text(general, P, width=60).split("\n")
    assert len(wrapped) == 3 and all(line.count("$") == 4 for line in wrapped)
    assert ", ".join(w.rstrip(",") for w in wrapped) == text


def test_paper_figures_name_case_and_bounds(designed):
    target, weights, result, _ = designed["stiffness-0.9"]
    for fig in (figure5(result, P, target, weights), figure7(result, P, target, weights)):
        titles = _titles(fig)
        assert f"{target.K_d:.4g} Nm/rad" in titles          # 0.04356
        assert "asked 0.0222" in titles and f"verified {result.hinf_norm:.4g}" in titles
        assert "asked 0.685" in titles and f"verified {result.h2_norm:.4g}" in titles
        assert "$B_d$" in titles and "$M_d$" in titles
    panel_b = figure7(result, P, target, weights).get_axes()[1].get_title()
    assert panel_b.startswith("(b)") and "0.00295 Nm·s/rad" in panel_b


def test_steady_state_window(designed):
    sim = designed["stiffness-0.6"][3]              # 4 s of 2 Hz, settle 2 s
    assert steady_state_window(sim) == pytest.approx((2.75, 4.0), abs=1e-12)
    assert steady_state_window(sim, periods=2) == pytest.approx((3.0, 4.0), abs=1e-12)
    assert steady_state_window(sim, periods=10)[0] == pytest.approx(2.0)   # not before settle
    with pytest.raises(InvalidParameterError, match="positive number of hand-motion periods"):
        steady_state_window(sim, periods=0)
    recorded = dataclasses.replace(sim, scenario="a recording")
    with pytest.raises(InvalidParameterError, match="periodic hand motion.*window_s"):
        steady_state_window(recorded)


# ----------------------------------------------------------------- design figures


def _numpy_response(A, B, C, D, omega):
    """C (jwI - A)^-1 B + D of a SISO channel, written here with numpy alone."""
    n = A.shape[0]
    return np.array([(C @ np.linalg.solve(1j * w * np.eye(n) - A, B)).item() + D for w in omega])


def test_controller_bode_equals_numpy_response(designed):
    _target, _weights, result, _ = designed["stiffness-0.6"]
    fig = controller_bode_figure([("stiffness-0.6", result)])
    _check_axes(fig, 2, ("(Hz)", "(rad/s)/Nm", "(deg)"))
    mag, phase = fig.get_axes()
    K = result.controller
    A, B, C, D = (np.asarray(m, dtype=float) for m in (K.A, K.B, K.C, K.D))
    for column, word in ((0, "tau_L"), (1, "e =")):
        line = next(ln for ln in mag.get_lines() if word in ln.get_label())
        f = np.asarray(line.get_xdata(), dtype=float)
        idx = [0, int(np.argmin(np.abs(f - 2.0))), f.size // 2, f.size - 1]
        want = _numpy_response(A, B[:, column], C[0], D[0, column], 2 * np.pi * f[idx])
        np.testing.assert_allclose(np.asarray(line.get_ydata())[idx],
                                   20 * np.log10(np.abs(want)), rtol=1e-9, atol=1e-9)
        ph = next(ln for ln in phase.get_lines() if word in ln.get_label())
        drawn = np.radians(np.asarray(ph.get_ydata())[idx])
        np.testing.assert_allclose(np.exp(1j * drawn), want / np.abs(want), atol=1e-9)
    assert 2.0 in np.asarray(line.get_xdata())                     # the 2 Hz point is exact
    titles = _titles(fig)
    assert "stiffness-0.6" in titles and "0.02904 Nm/rad" in titles and "asked 29.9" in titles
    with pytest.raises(InvalidParameterError, match=r"\(case name, ImpedanceDesign\) pairs"):
        controller_bode_figure([result])


def test_velocity_channel_marks_the_paper_motion(designed):
    target, _weights, result, _ = designed["stiffness-0.3"]
    fig = velocity_channel_figure([("stiffness-0.3", result)])
    (ax,) = fig.get_axes()
    assert "(rad/s)/rad" in ax.get_ylabel() and "(Hz)" in ax.get_xlabel()
    curve, marker, limit = (next(ln for ln in ax.get_lines() if cond(ln)) for cond in (
        lambda ln: ln.get_marker() in ("None", "", None) and ln.get_linestyle() == "-",
        lambda ln: ln.get_marker() == "o",
        lambda ln: ln.get_linestyle() == "--"))
    # The marked point times 2 rad is the 2 Hz peak velocity command of metrics.py (Sec. 4.1).
    assert marker.get_xdata()[0] == 2.0
    np.testing.assert_allclose(2.0 * marker.get_ydata()[0], result.metrics.peak_velocity_rad_s,
                               rtol=1e-9)
    np.testing.assert_allclose(limit.get_ydata(), [P.velocity_limit / 2.0] * 2)   # 44 / 2
    # The curve is |omega_d / phi_L| of the physical loop, recomputed here with numpy.
    cl = closed_loop_physical(result, params=P, target=target)
    i, j = cl.output_labels.index("omega_d"), cl.input_labels.index("phi_L")
    f = np.asarray(curve.get_xdata(), dtype=float)
    k = [10, f.size // 3, f.size - 10]
    A, B, C, D = (np.asarray(m, dtype=float) for m in (cl.A, cl.B, cl.C, cl.D))
    want = np.abs(_numpy_response(A, B[:, j], C[i], D[i, j], 2 * np.pi * f[k]))
    np.testing.assert_allclose(np.asarray(curve.get_ydata())[k], want, rtol=1e-9)
    titles = _titles(fig)
    assert f"{target.K_d:.4g} Nm/rad" in titles and "asked 0.058" in titles
    from sea_impedance.report.plots import plot_velocity_demand

    with pytest.raises(InvalidParameterError, match="amplitude_rad .* must be positive"):
        plot_velocity_demand(f, [("x", 1.0 + 0 * f)], velocity_limit=44,
                             amplitude_rad=0.0, motion_frequency_hz=2.0)
    with pytest.raises(InvalidParameterError, match="outside the frequency grid"):
        plot_velocity_demand(f, [("x", 1.0 + 0 * f)], velocity_limit=44, amplitude_rad=2.0,
                             motion_frequency_hz=5e3)


def test_impedance_figure_of_a_general_target(designed):
    """Z_a beside Z_d for a target with damping and inertia (the paper draws only Z_d)."""
    _target, _weights, result, _ = designed["stiffness-0.9"]
    general = si.paper_case("general").target(P)
    design = si.make_design(P, general, si.Weights.paper(P, general), result.controller)
    fig = impedance_figure(design, name="general")
    mag, _phase = fig.get_axes()
    desired = next(ln for ln in mag.get_lines() if "Z_d" in ln.get_label())
    actual = next(ln for ln in mag.get_lines() if "Z_a" in ln.get_label())
    f = np.asarray(desired.get_xdata(), dtype=float)
    w = 2 * np.pi * f
    Z_d = general.M_d * 1j * w + general.B_d + general.K_d / (1j * w)          # eq. (7)
    np.testing.assert_allclose(desired.get_ydata(), 20 * np.log10(np.abs(Z_d)), rtol=1e-12)
    cl = closed_loop_physical(design)
    i, j = cl.output_labels.index("tau_L"), cl.input_labels.index("phi_L")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (cl.A, cl.B, cl.C, cl.D))
    k = [0, f.size // 2, f.size - 1]
    Z_a = _numpy_response(A, B[:, j], C[i], D[i, j], w[k]) / (-1j * w[k])        # eq. (4)
    np.testing.assert_allclose(np.asarray(actual.get_ydata())[k], 20 * np.log10(np.abs(Z_a)),
                               rtol=1e-9)
    title = _titles(fig)
    assert "general: " in title and "0.00295 Nm·s/rad" in title and "6.9e-05 kg·m²" in title
    assert "$\\gamma_e$ not asked" in title

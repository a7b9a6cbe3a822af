"""The design request, declared once: the command line, a sweep grid's points and the
Python API build the same DesignRequest, and its options show their declared defaults."""

from __future__ import annotations

import pytest

from sea_impedance.cli.main import build_parser
from sea_impedance.cli.options import request_from_args
from sea_impedance.errors import InvalidParameterError
from sea_impedance.model.spec import request_defaults, request_options
from sea_impedance.workflows.request import DesignRequest, request_option_table
from sea_impedance.workflows.sweep.grid import SweepGrid

# A value for every option of the request's own (the mixed design's), as typed.
GIVEN = {"params": ["sea.toml"], "kd_fraction": ["0.3"], "bd_fraction": ["0.5"],
         "md_fraction": ["0.2"], "kd": ["0.02"], "gamma_e": ["0.05"], "gamma_u": ["30"],
         "epsilon": ["0.01"], "peak_sensitivity": ["2"], "bandwidth": ["40"],
         "we_rolloff_hz": ["50"], "we_rolloff_order": ["3"], "wd": ["0.2"], "wn": ["0.3"],
         "wphi_cutoff": ["300"], "track_warning": ["5"]}


def test_every_option_of_the_request_reaches_its_field_and_shows_its_default(capsys):
    options = request_options(DesignRequest)
    assert {o.field for o in options} == set(GIVEN)
    parser = build_parser()
    defaults = request_defaults(DesignRequest)
    for option in options:
        request = request_from_args(parser.parse_args(["design", option.flag,
                                                       *GIVEN[option.field]]))
        assert getattr(request, option.field) == option.kind(GIVEN[option.field][0])
        assert all(getattr(request, o.field) == defaults[o.field] for o in options
                   if o.field != option.field), option.flag
        assert request.spec == ()
    with pytest.raises(SystemExit):
        parser.parse_args(["design", "--help"])
    def norm(text):   # argparse wraps lines, also after a hyphen
        return " ".join(text.split()).replace("- ", "-")
    page = norm(capsys.readouterr().out)
    for option in options:
        assert norm(option.help_text(defaults)) in page, option.flag
    assert "--epsilon EPS W_e low-frequency error ratio (default 0.005, the paper's Table 1)" in page
    assert "% of the desired torque (default 10)" in page


def test_the_command_line_a_grid_point_and_python_give_one_request(tmp_path):
    grid = SweepGrid.from_dict({"kd_fraction": [0.3, 0.9], "robust": 0.1,
                                "passivity_band": [0.2, 4.0], "rate": 500, "order": 6,
                                "epsilon": 0.01}, base=tmp_path)
    parser = build_parser()
    for point in grid.points():
        from_cli = request_from_args(parser.parse_args(point.argv()))
        assert from_cli == point.request()
        assert DesignRequest.from_options(from_cli.options()) == from_cli
    python = DesignRequest(kd_fraction=0.3, epsilon=0.01,
                           spec=(("passivity_band", (0.2, 4.0)), ("robust", 0.1),
                                 ("rate", 500.0), ("order", 6)))
    assert python.impedance_spec() == grid.points()[0].request().impedance_spec()
    spec = grid.points()[0].request().impedance_spec()
    assert (spec.passivity_band_hz, spec.rate_hz, spec.max_order) == ((0.2, 4.0), 500.0, 6)


@pytest.mark.parametrize("values, message", [
    ({"kd_fractoin": 0.3}, r"'kd_fractoin' is not an option of sea-impedance design; did you "
                           r"mean 'kd_fraction'\?"),
    ({"gamma_e": "big"}, r"gamma_e = 'big' is not a number"),
    ({"order": 2.5}, r"order = 2.5 must be an integer"),
    ({"passivity_band": [0.1]}, r"passivity_band takes 2 numbers"),
    ({"robust": [0.1, 0.2]}, r"robust takes one value"),
    ({"epsilon": float("inf")}, r"epsilon = inf must be finite"),
    ({"params": 3}, r"params = 3 is not a file path"),
])
def test_a_bad_request_is_refused_naming_the_option(values, message):
    with pytest.raises(InvalidParameterError, match=message):
        DesignRequest.from_options(values)


def test_every_option_has_one_name_across_the_request_and_the_specification():
    own = [o.dest for o in request_options(DesignRequest)]
    spec = [o.dest for o in request_options()]
    assert not set(own) & set(spec)
    assert set(request_option_table()) == set(own) | set(spec)


def test_a_request_built_in_python_is_checked_like_one_from_options():
    with pytest.raises(InvalidParameterError, match=r"\['robsut'\] are not specification "
                                                    r"options; use .*robust"):
        DesignRequest(spec=(("robsut", 0.1),))
    with pytest.raises(InvalidParameterError, match=r"DesignRequest: epsilon = 'small' is not "
                                                    r"a number"):
        DesignRequest(epsilon="small")
    # the same request however its specification pairs are ordered
    assert DesignRequest(spec=(("rate", 500.0), ("robust", 0.1))) == DesignRequest(
        spec=[("robust", 0.1), ("rate", 500.0)])


def test_a_request_file_gives_the_same_request_and_the_command_line_overrides_it(tmp_path):
    (tmp_path / "sea.toml").write_text("J_A = 7e-4\n")
    (tmp_path / "request.toml").write_text(
        'params = "sea.toml"\nkd_fraction = 0.5\nrobust = 0.1\nmotion_band = [0.1, 3.0]\n')
    from_file = DesignRequest.from_toml(tmp_path / "request.toml")
    assert from_file == DesignRequest.from_options(
        {"params": str(tmp_path / "sea.toml"), "kd_fraction": 0.5, "robust": 0.1,
         "motion_band": [0.1, 3.0]})
    parser = build_parser()
    over = request_from_args(parser.parse_args(
        ["design", "--request", str(tmp_path / "request.toml"), "--kd-fraction", "0.3"]))
    assert over == DesignRequest.from_options({**from_file.options(), "kd_fraction": 0.3})
    (tmp_path / "bad.toml").write_text("robustness = 0.1\n")
    with pytest.raises(InvalidParameterError, match=r"request file .*bad.toml.*: 'robustness' "
                                                    r"is not an option.*did you mean 'robust'"):
        DesignRequest.from_toml(tmp_path / "bad.toml")
    with pytest.raises(InvalidParameterError, match=r"request file .*none.toml. does not exist"):
        DesignRequest.from_toml(tmp_path / "none.toml")


def test_the_request_without_weights_uses_the_librarys_one_default(tmp_path):
    import numpy as np

    from sea_impedance.errors import WeightError
    from sea_impedance.model.weights import Weights

    (tmp_path / "sea.toml").write_text("J_A = 0.05\nb_f = 0.5\nK_s = 300.0\nK_pv = 10.0\n"
                                       "K_iv = 200.0\nr = 0.05\nK_g = 1.0\n"
                                       "velocity_limit = 6.0\n")
    for options in ({"kd_fraction": 0.5}, {"kd_fraction": 0.5, "bd_fraction": 1.0}):
        spec = DesignRequest.from_options({"params": str(tmp_path / "sea.toml"),
                                           **options}).design_spec()
        default = Weights.for_actuator(spec.params, spec.target)
        for name in ("W_e", "W_u", "W_d", "W_n", "W_phi"):
            a, b = getattr(spec.weights, name), getattr(default, name)
            assert all(np.array_equal(x, y) for x, y in zip((a.A, a.B, a.C, a.D),
                                                            (b.A, b.B, b.C, b.D), strict=True)), name
    assert float(default.W_u.D[0, 0]) == 1 / 6.0
    given = DesignRequest(kd_fraction=0.5, epsilon=0.01, wn=0.2).design_spec().weights
    assert float(given.W_n.D[0, 0]) == 0.2
    assert abs(float(given.W_e.D[0, 0]) - 1.0) < 1e-12   # 1/M, Table 1's M
    with pytest.raises(WeightError, match=r"unknown Table 1 weight\(s\) \['eps'\]; use "
                                          r"epsilon, M, omega_0"):
        Weights.for_actuator(spec.params, eps=0.1)

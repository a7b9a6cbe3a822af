"""A design is one value: saved as JSON, read back exactly, taken by every later stage (issue 8)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.cli import main
from sea_impedance.design.file import SCHEMA_VERSION

PAPER = si.SEAParameters.paper()


@pytest.fixture(scope="module")
def damping_design():
    target = si.ImpedanceTarget(K_d=0.9 * PAPER.K_s, B_d=0.5 * PAPER.b_f)
    return si.design_impedance_controller(PAPER, target, gamma_u=43.4)


@pytest.fixture()
def saved(damping_design, tmp_path):
    return damping_design.save(tmp_path / "K.json")


def _edit(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))
    return path


def test_round_trip_is_exact(damping_design, saved):
    loaded = si.load_design(saved)
    assert isinstance(loaded, si.ImpedanceDesign)
    for name in "ABCD":
        assert np.array_equal(np.asarray(getattr(loaded.controller, name)),
                              np.asarray(getattr(damping_design.controller, name))), name
        for w in ("W_e", "W_u", "W_d", "W_n", "W_phi"):
            assert np.array_equal(np.asarray(getattr(getattr(loaded.weights, w), name)),
                                  np.asarray(getattr(getattr(damping_design.weights, w), name)))
    assert loaded.params == damping_design.params and loaded.target == damping_design.target
    # Norms and metrics are recomputed on loading, and agree exactly for the same controller.
    assert loaded.hinf_norm == damping_design.hinf_norm
    assert loaded.h2_norm == damping_design.h2_norm
    assert loaded.metrics.to_dict() == damping_design.metrics.to_dict()
    assert loaded.certified_hinf == damping_design.certified_hinf
    assert loaded.version == si.__version__
    assert not any("not the one designed" in n for n in loaded.notes)
    assert not loaded.controller_changed


def test_file_is_plain_json_with_a_schema_version(saved):
    data = json.loads(saved.read_text())
    assert data["schema"] == "sea-impedance/design" and data["schema_version"] == SCHEMA_VERSION
    assert set(data["metrics"]) >= {"tracking_error_Nm", "tracking_error_percent",
                                    "worst_band_error_Nm", "peak_velocity_rad_s",
                                    "passivity_margin_deg"}


def test_a_hand_edited_controller_changes_the_results(damping_design, saved):
    edited = si.load_design(_edit(saved, lambda d: d["controller"]["C"][0].__setitem__(
        0, 1.5 * d["controller"]["C"][0][0])))
    assert edited.hinf_norm != damping_design.hinf_norm
    assert edited.certified_hinf is None and edited.certified_h2 is None
    assert edited.controller_changed
    assert any(n.startswith("the controller is not the one designed: its verified norms "
                            "changed (") for n in edited.notes), edited.notes
    assert edited.metrics.tracking_error_Nm != damping_design.metrics.tracking_error_Nm


@pytest.mark.parametrize("change, message", [
    (lambda d: d.__setitem__("schema_version", 2),
     r"has design schema version 2; this sea-impedance .* reads version 1"),
    (lambda d: d.__setitem__("schema", "other"), r"is not a sea-impedance design file"),
    (lambda d: d["controller"].__setitem__("inputs", ["e", "tau_L"]),
     r"the controller's inputs are \['e', 'tau_L'\]; an impedance controller maps"),
    (lambda d: d["controller"].__setitem__("B", d["controller"]["B"][:-1]),
     r"controller\.B has shape 5x2; expected 6x2 \(rows do not match\)"),
    (lambda d: d["controller"].__setitem__("D", [[0.0, 0.0, 0.0]]),
     r"controller\.D has shape 1x3; expected 1x2 \(columns do not match\)"),
    (lambda d: d["weights"].pop("W_e"), r"weights: the field 'W_e' is missing"),
    (lambda d: d["params"].__setitem__("K_s", -1.0), r"K_s"),
    (lambda d: d["params"].__setitem__("spring", 1.0), r"params or target has unknown fields"),
    (lambda d: d["bounds"].__setitem__("gamma_u", "43"), r"gamma_u must be a finite number"),
])
def test_inconsistent_files_are_refused(saved, change, message):
    with pytest.raises(si.InvalidParameterError, match=message):
        si.load_design(_edit(saved, change))


def test_non_finite_and_non_json_files_are_refused(saved, tmp_path):
    text = saved.read_text().replace('"hinf_floor": ', '"hinf_floor": NaN, "x": ', 1)
    bad = tmp_path / "nan.json"
    bad.write_text(text)
    with pytest.raises(si.InvalidParameterError, match="holds NaN; every number must be finite"):
        si.load_design(bad)
    bad.write_text("{not json")
    with pytest.raises(si.InvalidParameterError, match="is not valid JSON"):
        si.load_design(bad)
    with pytest.raises(si.InvalidParameterError, match="does not exist"):
        si.load_design(tmp_path / "missing.json")


def test_simulate_takes_the_design_alone_and_overrides(damping_design):
    sim = si.simulate(damping_design, si.Sinusoid(), duration=6.0)
    bare = si.simulate(damping_design.controller, si.Sinusoid(), duration=6.0,
                       params=damping_design.params, target=damping_design.target,
                       weights=damping_design.weights)
    np.testing.assert_array_equal(sim.tau_L, bare.tau_L)
    softer = si.simulate(damping_design, si.Sinusoid(), duration=6.0,
                         params=PAPER.replace(K_s=0.9 * PAPER.K_s))
    assert not np.allclose(softer.tau_L, sim.tau_L)
    with pytest.raises(si.InvalidParameterError, match="a bare controller .* needs params= "
                                                       "and target="):
        si.simulate(damping_design.controller, si.Sinusoid(), duration=1.0)


def test_cli_uses_a_saved_design_without_redesigning(tmp_path, capsys, monkeypatch):
    path = tmp_path / "K.json"
    assert main(["design", "--kd-fraction", "0.6", "--out", str(path)]) == 0
    capsys.readouterr()

    def no_synthesis(*args, **kwargs):
        raise AssertionError("a command given --design ran an LMI synthesis")

    monkeypatch.setattr("sea_impedance.synthesis.routes.lmi_design", no_synthesis)

    def run_all(tag: str) -> tuple[str, str, dict]:
        assert main(["analyze", "--design", str(path)]) == 0
        analysis = capsys.readouterr().out
        assert f"design from {path}" in analysis and "passivity" in analysis
        build, exp = tmp_path / f"build-{tag}", tmp_path / f"exp-{tag}"
        assert main(["export", "--design", str(path), "--rate", "1000", "--out", str(build)]) == 0
        assert main(["experiment", "--design", str(path), "--duration", "1",
                     "--out", str(exp)]) == 0
        capsys.readouterr()
        code = (build / "sea_controller.c").read_text()
        runs = json.loads((exp / "experiments.json").read_text())["runs"]
        return analysis, code, runs[0]["metrics"]

    analysis, code, metrics = run_all("designed")
    # A hand-edited controller changes every result, and analyze says so.
    _edit(path, lambda d: d["controller"]["D"][0].__setitem__(0, 0.5))
    analysis2, code2, metrics2 = run_all("edited")
    assert "the controller is not the one designed" in analysis2
    assert "the controller is not the one designed" not in analysis
    assert code2 != code
    assert metrics2["max_tracking_error"] != metrics["max_tracking_error"]
    assert main(["analyze", "--design", str(path), "--kd-fraction", "0.3"]) == 2
    assert "drop --kd-fraction" in capsys.readouterr().err


# -- one value for every kind of controller (issue 23): composed of its parts -----------------

SPEC_FILE = __file__.rsplit("/", 1)[0] + "/data/spec-design-0.3Ks.json"


def test_a_mixed_design_is_composed_of_its_parts(damping_design):
    d = damping_design
    assert not isinstance(d, si.SynthesisResult)
    assert isinstance(d.verification, si.Verification) and isinstance(d.provenance, si.Provenance)
    assert d.kind == "mixed" and d.provenance.solver.stages
    # the synthesis fields are views of the parts, not copies
    assert d.hinf_norm == d.verification.hinf_norm and d.gamma_u == d.provenance.gamma_u == 43.4
    assert d.gamma_2 == d.gamma_u and d.gamma_inf is d.gamma_e is None
    assert d.solver_info is d.provenance.solver and d.closed_loop is d.verification.closed_loop
    # the wall time of the whole design (its metrics, the synthesis routes tried), not the
    # solves of the synthesis kept alone
    assert d.provenance.time_s >= d.solver_info.time > 0
    assert d.summary().startswith("mixed H2/H-infinity design (LMIs, solver ")


def test_a_given_controller_is_the_same_type_with_its_own_kind(damping_design):
    given = si.make_design(PAPER, damping_design.target, damping_design.weights,
                           damping_design.controller)
    assert type(given) is si.ImpedanceDesign and given.kind == "given"
    assert given.certified_hinf is None and given.gamma_u is None
    # verified again, independently of the synthesis: the same closed loop, the same norms
    assert np.isclose(given.hinf_norm, damping_design.hinf_norm, rtol=1e-9)
    assert np.isclose(given.h2_norm, damping_design.h2_norm, rtol=1e-9)
    assert given.summary().splitlines()[0] == "given controller"


def test_the_kind_and_time_survive_the_file(damping_design, saved):
    data = json.loads(saved.read_text())
    assert data["provenance"] == {"kind": "mixed", "time_s": damping_design.provenance.time_s,
                                  "h2_minimized": True}
    loaded = si.load_design(saved)
    assert loaded.provenance == damping_design.provenance


def test_an_older_file_without_provenance_loads_with_the_kind_its_solver_tells():
    # written by sea-impedance 0.1.0, before the provenance table
    data = json.loads(open(SPEC_FILE, encoding="utf-8").read())
    assert "provenance" not in data and data["solver"]["name"] == "SLSQP"
    design = si.load_design(SPEC_FILE)
    assert design.kind == "spec" and design.spec is not None
    first = design.summary().splitlines()[0]
    assert first.startswith("specification design (SLSQP"), first
    # no weighted norms for a controller that was not designed on them (issue 24)
    assert "hinf=" not in design.summary() and "h2=" not in design.summary()
    assert "closed loop on the generalized plant: stable=True" in design.summary()


@pytest.mark.parametrize("kind, message", [
    ("robust", r"provenance.kind is 'robust'; expected one of mixed, spec, baseline, tuned, given"),
])
def test_an_unknown_provenance_kind_is_refused(saved, kind, message):
    with pytest.raises(si.InvalidParameterError, match=message):
        si.load_design(_edit(saved, lambda d: d["provenance"].__setitem__("kind", kind)))


def test_an_unknown_kind_is_refused_in_python():
    from sea_impedance.synthesis import SolverInfo

    with pytest.raises(si.InvalidParameterError, match=r"provenance kind 'lmi' is unknown"):
        si.Provenance(kind="lmi", solver=SolverInfo(name="x", status="y", iterations=0,
                                                    time=0.0))

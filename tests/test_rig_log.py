"""Tests of the rig log reader and checker (sea_impedance.identify.rig_log)."""

from __future__ import annotations

import numpy as np
import pytest

from sea_impedance.errors import InvalidParameterError
from sea_impedance.identify.rig_log import (
    MIN_SAMPLES,
    OPTIONAL,
    REQUIRED,
    RigLog,
    check_log,
    read_log,
)

RATE = 1000.0


def signals(n: int = 10_000, rate: float = RATE, seed: int = 0) -> dict[str, np.ndarray]:
    """A plausible 6-column log: chirp-like command, torque, positions, motor velocity."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate
    omega_d = 5.0 * np.sin(2 * np.pi * (0.1 + 2.0 * t / t[-1]) * t) + 0.1 * rng.standard_normal(n)
    phi_A = np.cumsum(omega_d) / rate
    phi_L = 0.05 * np.sin(2 * np.pi * 0.3 * t)
    return {"t": t, "omega_d": omega_d, "tau_L": 0.0484 * (phi_A - phi_L), "phi_L": phi_L,
            "phi_A": phi_A, "omega_A": omega_d + 0.01 * rng.standard_normal(n)}


def write(path, columns: dict[str, np.ndarray], *, names=None, fmt="%.17g") -> str:
    """Write columns to CSV under header ``names`` (default: the keys)."""
    names = list(columns) if names is None else names
    table = np.column_stack(list(columns.values()))
    np.savetxt(path, table, fmt=fmt, delimiter=",", header=",".join(names), comments="")
    return str(path)


def write_text(path, lines: list[str]) -> str:
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def good_lines(n: int = 6000, cols=REQUIRED) -> list[str]:
    s = signals(n)
    return [",".join(cols)] + [",".join(repr(float(s[c][k])) for c in cols) for k in range(n)]


# --- good logs -----------------------------------------------------------------------------------


def test_round_trip_is_exact(tmp_path):
    log = RigLog.from_arrays(**signals(), velocity_limit=44.0)
    path = log.to_csv(tmp_path / "run.csv")
    back = read_log(path, velocity_limit=44.0)
    assert back.columns == REQUIRED + OPTIONAL
    for name in back.columns:
        a, b = getattr(log, name), getattr(back, name)
        assert a.dtype == b.dtype == np.float64
        assert np.array_equal(a.view(np.int64), b.view(np.int64)), name  # 0 ulp
    assert back.source == str(path)
    assert path.read_text().splitlines()[0] == "t,omega_d,tau_L,phi_L,phi_A,omega_A"


def test_optional_columns_absent_means_clamped(tmp_path):
    s = signals()
    log = read_log(write(tmp_path / "a.csv", {c: s[c] for c in REQUIRED}))
    assert log.link_clamped and log.phi_L is None and log.phi_A is None and log.omega_A is None
    assert log.columns == REQUIRED
    log2 = read_log(write(tmp_path / "b.csv", {c: s[c] for c in REQUIRED + ("phi_L",)}))
    assert not log2.link_clamped and log2.columns == REQUIRED + ("phi_L",)
    np.testing.assert_array_equal(log2.phi_L, s["phi_L"])


def test_column_order_and_header_whitespace(tmp_path):
    s = signals()
    order = ["omega_A", "tau_L", "t", "phi_A", "omega_d"]
    path = write(tmp_path / "r.csv", {c: s[c] for c in order},
                 names=[" omega_A", "tau_L ", "  t", "phi_A\t", " omega_d "])
    log = read_log(path)
    assert log.columns == ("t", "omega_d", "tau_L", "phi_A", "omega_A")
    for c in log.columns:
        np.testing.assert_array_equal(getattr(log, c), s[c])


def test_rate_dt_duration_and_segment():
    s = signals(n=10_000, rate=500.0)
    s["t"] = s["t"] + 12.5  # a log need not start at 0
    log = RigLog.from_arrays(**s)
    assert log.rate_hz == pytest.approx(500.0, rel=1e-12)
    assert log.dt == pytest.approx(2e-3, rel=1e-12)
    assert log.duration == pytest.approx(20.0, rel=1e-12)
    seg = log.segment(2.0, 7.0)
    assert seg.t.size == 2500 and seg.t[0] == 0.0
    assert seg.columns == log.columns
    np.testing.assert_array_equal(seg.tau_L, log.tau_L[1000:3500])
    np.testing.assert_allclose(seg.t, log.t[1000:3500] - log.t[1000])
    check_log(seg)
    with pytest.raises(InvalidParameterError, match=r"segment \[30, 40\) s holds no samples"):
        log.segment(30.0, 40.0)


def test_arrays_are_read_only_copies():
    s = signals()
    log = RigLog.from_arrays(**s)
    s["tau_L"][0] = 99.0
    assert log.tau_L[0] != 99.0
    with pytest.raises(ValueError):
        log.tau_L[0] = 1.0


def test_ignore_columns(tmp_path):
    lines = good_lines(cols=REQUIRED)
    lines = [lines[0] + ",temp_C"] + [ln + ",warm" for ln in lines[1:]]
    path = write_text(tmp_path / "x.csv", lines)
    with pytest.raises(InvalidParameterError, match=r"unknown column\(s\) \['temp_C'\].*accepted columns"):
        read_log(path)
    assert read_log(path, ignore_columns=("temp_C",)).columns == REQUIRED
    assert read_log(path, ignore_columns="temp_C").columns == REQUIRED


def test_a_60s_1khz_six_column_log_reads_whole(tmp_path):
    # Its speed against numpy's readers is benchmarks/bench_rig_log.py's (a ratio, not a
    # timed test).
    data = signals(n=60_000)
    log = read_log(RigLog.from_arrays(**data).to_csv(tmp_path / "big.csv"))
    assert log.t.size == 60_000 and log.columns == tuple(data)
    for name, values in data.items():
        assert np.allclose(getattr(log, name), values, rtol=1e-12, atol=1e-15), name


# --- file and header errors ----------------------------------------------------------------------


def test_missing_file_directory_and_empty(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"nope.csv' does not exist"):
        read_log(tmp_path / "nope.csv")
    with pytest.raises(InvalidParameterError, match="is a directory"):
        read_log(tmp_path)
    (tmp_path / "e.csv").write_text("")
    with pytest.raises(InvalidParameterError, match="e.csv' is empty"):
        read_log(tmp_path / "e.csv")
    (tmp_path / "h.csv").write_text("t,omega_d,tau_L\n")
    with pytest.raises(InvalidParameterError, match="header but no data rows"):
        read_log(tmp_path / "h.csv")


def test_no_header(tmp_path):
    path = write_text(tmp_path / "n.csv", good_lines()[1:])
    with pytest.raises(InvalidParameterError, match=r"has no header row \(line 1 is numbers\)"):
        read_log(path)


def test_not_numeric_names_row_line_and_column(tmp_path):
    lines = good_lines()
    cells = lines[12].split(",")
    cells[2] = "0.3Nm"
    lines[12] = ",".join(cells)
    path = write_text(tmp_path / "bad.csv", lines)
    with pytest.raises(InvalidParameterError,
                       match=r"row 12 \(CSV line 13\), column 'tau_L': '0.3Nm' is not a number"):
        read_log(path)


def test_blank_lines_are_skipped_and_lines_still_named(tmp_path):
    lines = good_lines()
    lines.insert(0, "")  # leading blank line before the header
    lines.insert(11, "")  # blank line after data row 9 (CSV line 12)
    good = lines[21]
    cells = good.split(",")  # data row 19, CSV line 22
    cells[1] = ""
    lines[21] = ",".join(cells)
    with pytest.raises(InvalidParameterError, match=r"omega_d has 1 NaN row \(row 19 \(CSV line 22\)\)"):
        read_log(write_text(tmp_path / "b.csv", lines))
    lines[21] = good
    assert read_log(write_text(tmp_path / "ok.csv", lines)).t.size == 6000


def test_not_utf8(tmp_path):
    (tmp_path / "l.csv").write_bytes("t,omega_d,tau_L\n0,1,\xb5\n".encode("latin-1"))
    with pytest.raises(InvalidParameterError, match="is not UTF-8 text"):
        read_log(tmp_path / "l.csv")


def test_ragged_row(tmp_path):
    lines = good_lines()
    lines[40] += ",1.0"
    with pytest.raises(InvalidParameterError, match="CSV line 41 has 4 cells but the header has 3"):
        read_log(write_text(tmp_path / "r.csv", lines))


def test_semicolon_file(tmp_path):
    lines = [ln.replace(",", ";") for ln in good_lines()]
    with pytest.raises(InvalidParameterError, match="not comma-separated"):
        read_log(write_text(tmp_path / "s.csv", lines))


def test_empty_and_duplicate_header_names(tmp_path):
    lines = good_lines()
    lines = [lines[0] + ","] + [ln + "," for ln in lines[1:]]
    with pytest.raises(InvalidParameterError, match="header column 4 has no name"):
        read_log(write_text(tmp_path / "e.csv", lines))
    lines = good_lines()
    lines = [lines[0] + ",tau_L"] + [ln + ",0" for ln in lines[1:]]
    with pytest.raises(InvalidParameterError, match=r"repeats column\(s\) \['tau_L'\]"):
        read_log(write_text(tmp_path / "d.csv", lines))


def test_missing_required_with_did_you_mean(tmp_path):
    lines = good_lines()
    lines[0] = "t,omega_d,Tau_L"
    with pytest.raises(InvalidParameterError,
                       match=r"missing the required column\(s\) \['tau_L'\] \(found \['t', 'omega_d', "
                             r"'Tau_L'\]\); column 'Tau_L' is not known, did you mean 'tau_L'\?"):
        read_log(write_text(tmp_path / "m.csv", lines))
    lines[0] = "time,omega_d,tau_L"
    with pytest.raises(InvalidParameterError, match=r"\['t'\] \(found \['time', 'omega_d', 'tau_L'\]\)"):
        read_log(write_text(tmp_path / "m2.csv", lines))


def test_unknown_optional_near_miss(tmp_path):
    lines = good_lines()
    lines = [lines[0] + ",phiL"] + [ln + ",0.0" for ln in lines[1:]]
    with pytest.raises(InvalidParameterError,
                       match=r"unknown column\(s\) \['phiL'\]; column 'phiL' is not known, did you mean "
                             r"'phi_L'\?.*ignore_columns"):
        read_log(write_text(tmp_path / "u.csv", lines))


# --- content checks --------------------------------------------------------------------------------


def test_nan_and_empty_cells_name_column_count_and_rows(tmp_path):
    lines = good_lines()
    for row in (17, 18, 940):
        cells = lines[row].split(",")
        cells[2] = "nan" if row != 18 else " "
        lines[row] = ",".join(cells)
    with pytest.raises(InvalidParameterError,
                       match=r"tau_L has 3 NaN rows \(rows 17, 18, 940 \(CSV lines 18, 19, 941\)\); "
                             "drop or interpolate"):
        read_log(write_text(tmp_path / "nan.csv", lines))
    s = signals()
    s["phi_L"][[3, 5, 7, 9, 11, 13]] = np.nan
    with pytest.raises(InvalidParameterError, match=r"phi_L has 6 NaN rows \(rows 4, 6, 8, 10, 12, \.\.\.\)"):
        RigLog.from_arrays(**s)


def test_infinite_values():
    s = signals()
    s["omega_A"][100] = np.inf
    with pytest.raises(InvalidParameterError, match=r"omega_A has 1 infinite row \(row 101\)"):
        RigLog.from_arrays(**s)


def test_shapes_and_non_numeric_arrays():
    s = signals()
    s["tau_L"] = s["tau_L"][:-1]
    with pytest.raises(InvalidParameterError, match=r"length of t \(10000\); tau_L has shape \(9999,\)"):
        RigLog.from_arrays(**s)
    s = signals()
    s["phi_A"] = s["phi_A"].reshape(100, 100)
    with pytest.raises(InvalidParameterError, match=r"phi_A has shape \(100, 100\)"):
        RigLog.from_arrays(**s)
    with pytest.raises(InvalidParameterError, match=r"tau_L \(Nm\) is required, got None"):
        RigLog.from_arrays([0.0, 1.0], [0.0, 1.0], None)
    with pytest.raises(InvalidParameterError, match="omega_d must be an array of numbers in rad/s"):
        RigLog.from_arrays([0.0, 1.0], ["a", "b"], [0.0, 1.0])


def test_time_not_increasing(tmp_path):
    s = signals()
    s["t"][500] = s["t"][499]
    with pytest.raises(InvalidParameterError, match=r"strictly increasing, but row 501 has t = 0\.499"):
        RigLog.from_arrays(**s)
    with pytest.raises(InvalidParameterError, match=r"row 501 \(CSV line 502\)"):
        read_log(write(tmp_path / "t.csv", s))


def test_time_unevenly_sampled():
    s = signals()
    s["t"][3000:] += 0.0005  # one step of 1.5 ms
    with pytest.raises(InvalidParameterError,
                       match=r"not evenly sampled: the step into row 3001 is 0\.0015 s against a median "
                             r"of 0\.001 s \(50 % off, allowed 1 %\); identification assumes a fixed loop"):
        RigLog.from_arrays(**s)
    s = signals()
    s["t"] = np.arange(s["t"].size) / RATE + 2e-6 * np.sin(np.arange(s["t"].size))  # < 1 % jitter passes
    RigLog.from_arrays(**s)


def test_time_in_milliseconds():
    s = signals()
    s["t"] = s["t"] * 1000.0
    with pytest.raises(InvalidParameterError,
                       match=r"t steps by 1 s \(a 1 Hz log\) — is t in milliseconds\? give t in seconds"):
        RigLog.from_arrays(**s)


@pytest.mark.parametrize(("n", "rate", "text"), [(MIN_SAMPLES - 1, 100.0, "999 samples over 9.99 s"),
                                                 (4000, 1000.0, "4000 samples over 4 s")])
def test_too_short(n, rate, text):
    with pytest.raises(InvalidParameterError, match=rf"too short, {text}; .* at least 1000 samples and 5 s"):
        RigLog.from_arrays(**signals(n=n, rate=rate))


@pytest.mark.parametrize(("column", "scale", "text"), [
    ("omega_d", 60 / (2 * np.pi) * 100, r"omega_d peaks at .* rad/s, above the plausibility bound 2000 "
                                        r"rad/s .*rpm \* 2\*pi/60"),
    ("tau_L", 1e6, r"tau_L peaks at .* Nm, above .*mNm or Nmm\?"),
    ("phi_L", 180 / np.pi * 100, r"phi_L peaks at .* rad, .*degrees or encoder counts\? give rad"),
    ("phi_A", 4096.0, r"phi_A peaks at .*degrees or encoder counts\? give rad"),
])
def test_units_that_look_wrong(column, scale, text):
    s = signals()
    s[column] = s[column] * scale
    with pytest.raises(InvalidParameterError, match=text):
        RigLog.from_arrays(**s)


def test_units_against_velocity_limit():
    s = signals()  # |omega_d| <= ~5.4 rad/s
    RigLog.from_arrays(**s)
    with pytest.raises(InvalidParameterError, 
                       match=r"omega_d peaks at .* more than 5 x the velocity limit 1 "):
        RigLog.from_arrays(**s, velocity_limit=1.0)
    with pytest.raises(InvalidParameterError, match=r"velocity_limit \(rad/s\) must be positive"):
        RigLog.from_arrays(**s, velocity_limit=-1.0)


def test_saturated_command():
    s = signals()
    s["omega_d"] = np.clip(s["omega_d"], -4.0, 4.0)
    share = np.mean(np.abs(s["omega_d"]) >= 0.999 * 4.0) * 100
    assert share > 1
    with pytest.raises(InvalidParameterError,
                       match=rf"omega_d is at the velocity limit \(4 rad/s\) in {share:.1f} % of the samples"
                             r" \(first at row \d+\); the servo saturated.*lower the excitation amplitude"):
        RigLog.from_arrays(**s, velocity_limit=4.0)
    RigLog.from_arrays(**s, velocity_limit=8.0)
    RigLog.from_arrays(**s)  # no limit, no saturation check


def test_constant_command_and_torque():
    s = signals()
    s["omega_d"] = np.zeros_like(s["omega_d"])
    with pytest.raises(InvalidParameterError,
                       match=r"omega_d is constant \(0 rad/s in every row\); .*excitation"):
        RigLog.from_arrays(**s)
    s = signals()
    s["tau_L"] = np.full_like(s["tau_L"], 0.25)
    with pytest.raises(InvalidParameterError, match=r"tau_L is constant \(0.25 Nm .*torque sensor"):
        RigLog.from_arrays(**s)


def test_check_log_returns_the_log_and_rejects_other_types():
    log = RigLog(**signals())
    assert check_log(log) is log
    with pytest.raises(InvalidParameterError, match="check_log needs a RigLog, got dict"):
        check_log(signals())


@pytest.mark.parametrize(("scale", "unit", "limit"), [(60 / (2 * np.pi), "rpm", 20.0),
                                                      (180 / np.pi, "deg/s", 70.0)])
def test_a_command_logged_in_rpm_or_deg_s_is_named_against_the_velocity_limit(scale, unit, limit):
    # |omega_d| <= ~5.4 rad/s: 52 in rpm, 310 in deg/s, both below the 2000 rad/s plausibility
    # bound and the 5 x limit check; a command above the limit it is clipped to is a unit error
    s = signals()
    peak = float(np.max(np.abs(s["omega_d"])))
    s["omega_d"] = s["omega_d"] * scale
    with pytest.raises(InvalidParameterError,
                       match=rf"omega_d \(the velocity command\) peaks at .* rad/s, above the "
                             rf"velocity limit {limit:g} rad/s .*in {unit} it would peak at "
                             rf"{peak:.4g} rad/s, within the limit.*rpm \* 2\*pi/60"):
        RigLog.from_arrays(**s, velocity_limit=limit)

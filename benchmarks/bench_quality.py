"""Benchmark: the specification design's tracking error against independent bounds.

For the paper's three stiffness cases (K_d = 0.3/0.6/0.9 K_s, nominal velocity capped at the
paper's simulated maximum) and two damping targets (B_d = b_f at 0.6 K_s, and the paper's
general case 0.9 K_s, 0.5 b_f, 0.1 J_A), with +-10 % on J_A, b_f, K_s, K_pv, K_iv at 1 kHz with
one sample of delay, the script reports:

- the paper-bound design's 2 Hz error (``design_impedance_controller``, nominal);
- the specification design (``design_for_spec``): nominal and worst 2 Hz error, design time;
- ``tracking_error_bound`` for any feedback meeting |S| <= 2 and the gain bound (nominal and
  32 vertices): zero to solver precision, because a feedback with an internal model of the
  2 Hz motion makes S(z0) = 0 on every model (limits.py); its basis convergence;
- the same bound with the design's own feedback kept (best feedforward, passive at 2 Hz): how
  far the design's feedforward is from the best one for its feedback;
- the design with a 2 Hz resonator added to its feedback, checked by ``robust_analysis``:
  what the internal model does to the worst error, and which check of the specification
  it breaks.

- the broadband objective: the specification design for a 0.1-5 Hz 1/f motion (+-10 % on J_A
  and K_s), its worst RMS error on its design models, and the best any feedforward reaches with
  its feedback (``motion_error_bound``, over every feedback the bound is zero on a motion of
  lines, for the reason above), with their ratio.

Nothing here times a test; the peer measured in the same run is the paper's design.
Run: ``.venv/bin/python benchmarks/bench_quality.py [--basis N] [--json PATH]``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import control
import numpy as np

import sea_impedance as si
from sea_impedance.analysis.limits import sea_plant
from sea_impedance.deploy import discretize
from sea_impedance.loop import controller_response
from sea_impedance.loop.sampled import sampled_sensitivity

P = si.PAPER_PLATFORM


def cases() -> list[tuple[str, si.ImpedanceTarget, float | None]]:
    """(name, target, nominal velocity cap) of the five cases."""
    out: list[tuple[str, si.ImpedanceTarget, float | None]] = []
    for case in si.PAPER_CASES:
        if case.is_stiffness:
            out.append((case.name, case.target(P), case.sim_max_velocity))
    out.append(("damping-1.0bf", si.ImpedanceTarget(K_d=0.6 * P.K_s, B_d=1.0 * P.b_f), None))
    out.append(("general", si.paper_case("general").target(P), None))
    return out


def controller_gain(K: control.StateSpace, spec: si.ImpedanceSpec) -> float:
    """Largest gain of either channel of K from gain_band_hz to the Nyquist frequency."""
    assert spec.rate_hz is not None
    f = np.geomspace(spec.gain_band_hz, spec.rate_hz / 2, 400)
    return float(np.max(np.abs(controller_response(K, 2j * np.pi * f))))


def with_internal_model(design: si.ImpedanceDesign, spec: si.ImpedanceSpec,
                        width: float = 0.2) -> si.ImpedanceDesign:
    """The design with a resonator at the hand frequency added to its e channel.

    Two terms ``eps/2 (alpha s + beta) / (s^2 + w^2)`` add to the feedback ``K_e - K_tau``
    only; their phase makes the closed-loop poles they create move into the stable region by
    about ``width w0`` on the nominal model (``Re(S P R) > 0`` near ``w0``). One has
    ``w = w0`` (zero error in the continuous loop), the other the ``w`` that the controller's
    Tustin map (with its own pre-warping) sends to ``exp(+-j w0 T)`` (zero error in the
    sampled-data loop).
    """
    assert spec.rate_hz is not None
    T, w0 = 1.0 / spec.rate_hz, 2 * math.pi * spec.frequency_hz
    K = design.controller
    dc = discretize(K, spec.rate_hz)
    z0 = np.exp(1j * w0 * T)
    S = sampled_sensitivity(dc, [spec.frequency_hz], params=design.params,
                            computation_delay=spec.computation_delay)[0]
    Pz = complex(np.asarray(sea_plant(design.params, spec)(z0)).ravel()[0])
    g = S * Pz
    c = np.conj(g) / abs(g)
    eps = width * w0 / abs(g)
    wp = 2 * math.pi * dc.prewarp_hz if dc.prewarp_hz else 2.0 / T
    w_sampled = wp * math.tan(w0 * T / 2) / math.tan(wp * T / 2)
    R = control.ss(control.tf([[[0.0], [0.0]]], [[[1.0], [1.0]]]))
    for w in (w0, w_sampled):   # one for the continuous loop, one for the sampled loop
        R = R + control.ss(control.tf([[[0.0], [eps * c.real, -eps * w0 * c.imag]]],
                                      [[[1.0], [1.0, 0.0, w**2]]]))
    Kn = control.ss(K) + control.ss(R)
    Kn = control.ss(Kn.A, Kn.B, Kn.C, Kn.D, inputs=["tau_L", "e"], outputs=["omega_d"])
    new = si.make_design(design.params, design.target, design.weights, Kn,
                         solver_name="resonator", solver_status="given")
    assert discretize(Kn, spec.rate_hz).prewarp_hz == dc.prewarp_hz
    return new


def failures(report: si.RobustReport, design: si.ImpedanceDesign, spec: si.ImpedanceSpec) -> str:
    bad = []
    if not report.all_stable:
        bad.append("stability")
    margin, _ = report.worst("passivity_margin_deg")
    if margin < spec.passivity_margin_deg - 1e-6:
        bad.append(f"passivity {margin:.2f} deg")
    sens, _ = report.worst("peak_sensitivity")
    if sens > spec.max_sensitivity:
        bad.append(f"|S| {sens:.2f}")
    if report.nominal.worst("peak_velocity_rad_s") > spec.velocity_cap(P) * (1 + 1e-6):
        bad.append("velocity cap")
    if max(m.worst("peak_velocity_rad_s") / m.params.velocity_limit for m in report.models) > 1:
        bad.append("velocity limit")
    gain = controller_gain(design.controller, spec)
    if gain > spec.max_controller_gain * (1 + 1e-6):
        bad.append(f"gain {gain:.3g}")
    return ", ".join(bad) if bad else "none"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--basis", type=int, default=16, help="Laguerre functions per model")
    parser.add_argument("--json", type=Path, default=None, help="also write the rows as JSON here")
    args = parser.parse_args()

    def say(msg: str) -> None:
        print(f"  {msg}", flush=True)

    print("basis convergence (K_d = 0.6 K_s, nominal and 32 vertices): largest s_i and the bound",
          flush=True)
    target = si.ImpedanceTarget.stiffness(0.6, P)
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1))
    convergence = []
    for n in (0, 2, 4, 8, 16, 32):
        try:
            b = si.tracking_error_bound(P, target, spec, basis=n)
        except si.InfeasibleSpecificationError as exc:
            convergence.append({"basis": n, "infeasible": str(exc)})
            print(f"  basis {n:>2}: infeasible on some model ({exc})", flush=True)
            continue
        convergence.append({"basis": n, "max_s_i": float(np.max(b.sensitivity)),
                            "bound_Nm": b.bound_Nm, "time_s": b.time_s})
        print(f"  basis {n:>2}: max s_i {np.max(b.sensitivity):.3e}, bound {b.bound_Nm:.3e} Nm, "
              f"peak |S| of the minimizers {np.max(b.peak_sensitivity):.3f}, {b.time_s:.1f} s",
              flush=True)

    rows = []
    for name, target, cap in cases():
        print(f"-- {name}: K_d {target.K_d:.4g} Nm/rad, B_d {target.B_d:.4g}, M_d {target.M_d:.4g}"
              + (f", nominal velocity <= {cap:g} rad/s" if cap else ""), flush=True)
        row: dict = {"case": name}
        t0 = time.perf_counter()
        paper = si.design_impedance_controller(P, target)
        row["paper_error_Nm"] = paper.metrics.tracking_error_Nm
        row["paper_band_Nm"] = paper.metrics.worst_band_error_Nm
        say(f"paper-bound design: 2 Hz error {row['paper_error_Nm']:.4g} Nm, worst 0-5 Hz "
            f"{row['paper_band_Nm']:.4g} Nm ({time.perf_counter() - t0:.1f} s)")
        # the issue's targets: the paper's velocity, and no worse than the paper over 0-5 Hz
        spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1),
                                max_velocity_rad_s=cap, max_band_error_Nm=row["paper_band_Nm"])
        t0 = time.perf_counter()
        design = None
        try:
            design = si.design_for_spec(P, target, spec, progress=say)
            row["spec_nominal_Nm"] = design.metrics.tracking_error_Nm
            row["spec_worst_Nm"] = design.metrics.robust["worst_tracking_error_Nm"]
            row["spec_band_Nm"] = design.metrics.worst_band_error_Nm
            row["order"] = design.controller.nstates
        except si.InfeasibleSpecificationError as exc:
            row["spec_nominal_Nm"] = row["spec_worst_Nm"] = row["spec_band_Nm"] = None
            row["infeasible"] = str(exc)
            say(f"specification design infeasible: {exc}")
        row["design_s"] = time.perf_counter() - t0
        bound = si.tracking_error_bound(P, target, spec, basis=args.basis, progress=say)
        row["bound_Nm"], row["bound_s"] = bound.bound_Nm, bound.time_s
        row["bound_max_s_i"] = float(np.max(bound.sensitivity))
        row["bound_max_peak_S"] = float(np.max(bound.peak_sensitivity))
        if design is not None:
            floor = si.tracking_error_bound(P, target, spec, feedback=design, progress=say)
            row["floor_Nm"], row["floor_s"] = floor.bound_Nm, floor.time_s
            say("internal model: resonator at 2 Hz added to the feedback, robust check")
            im = with_internal_model(design, spec)
            report = si.robust_analysis(im, spec=spec)
            row["im_worst_Nm"] = report.worst("tracking_error_Nm")[0]
            row["im_fails"] = failures(report, im, spec)
            say(f"worst error: design {row['spec_worst_Nm']:.4g} Nm, best feedforward for its "
                f"feedback {row['floor_Nm']:.4g} Nm, with the internal model "
                f"{row['im_worst_Nm']:.3g} Nm (fails: {row['im_fails']})")
        rows.append(row)

    def num(x: float | None, fmt: str = ".3e") -> str:
        return "-" if x is None else format(x, fmt)

    def ratio(a: float | None, b: float | None) -> str:
        if a is None or b is None:
            return "-"
        return f"{a / b:.3g}" if b > 0 else "inf"

    print("\n2 Hz tracking error, 2 rad hand motion (Nm); bound: any feedback with |S| <= 2 and "
          "the gain bound, nominal + 32 vertices")
    head = (f"{'case':<15}{'paper':>11}{'spec nom':>11}{'spec worst':>11}{'bound':>11}"
            f"{'worst/bnd':>11}{'design s':>10}{'bound s':>9}")
    print(head)
    for r in rows:
        print(f"{r['case']:<15}{num(r['paper_error_Nm']):>11}{num(r['spec_nominal_Nm']):>11}"
              f"{num(r['spec_worst_Nm']):>11}{num(r['bound_Nm']):>11}"
              f"{ratio(r['spec_worst_Nm'], r['bound_Nm']):>11}{r['design_s']:>10.1f}"
              f"{r['bound_s']:>9.1f}")
    print("\nworst error over 0-5 Hz on the nominal actuator (Nm) and the controller order")
    print(f"{'case':<15}{'paper':>11}{'spec':>11}{'order':>7}")
    for r in rows:
        print(f"{r['case']:<15}{num(r['paper_band_Nm']):>11}{num(r.get('spec_band_Nm')):>11}"
              f"{r.get('order', '-'):>7}")
    print("\nwith the design's own feedback kept: best feedforward (passive at 2 Hz) and the "
          "design plus a 2 Hz internal model")
    print(f"{'case':<15}{'spec worst':>11}{'floor':>11}{'worst/flr':>11}{'floor s':>9}"
          f"{'+IM worst':>11}  +IM fails")
    for r in rows:
        print(f"{r['case']:<15}{num(r['spec_worst_Nm']):>11}{num(r.get('floor_Nm')):>11}"
              f"{ratio(r['spec_worst_Nm'], r.get('floor_Nm')):>11}"
              f"{num(r.get('floor_s'), '.1f'):>9}{num(r.get('im_worst_Nm')):>11}  "
              f"{r.get('im_fails', '-')}")
    # The broadband objective (issue 24): the worst model's RMS error on a 0.1-5 Hz 1/f
    # motion against the best feedforward for the design's feedback on its design models.
    print("\nbroadband 0.1-5 Hz 1/f motion (2 rad), +-10 % on J_A and K_s: the design's worst "
          "RMS error over its design models against the best feedforward for its feedback")
    print(f"{'case':<15}{'RMS %':>9}{'bound %':>9}{'ratio':>8}{'verified worst %':>18}"
          f"{'design s':>10}")
    broadband = []
    for name, target, _cap in cases():
        spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
                                motion_band_hz=(0.1, 5.0), verification_samples=8)
        t0 = time.perf_counter()
        try:
            design = si.design_for_spec(P, target, spec)
        except si.InfeasibleSpecificationError as exc:
            print(f"{name:<15}  refused: {str(exc)[:90]}")
            broadband.append({"case": name, "infeasible": str(exc)})
            continue
        b = design.spec_info.feedforward_bound
        assert b is not None
        pct = 100.0 / b.torque_Nm
        row = {"case": name, "rms_percent": b.achieved_Nm * pct, "bound_percent": b.bound_Nm * pct,
               "ratio": b.ratio, "design_s": time.perf_counter() - t0,
               "verified_worst_percent": design.metrics.robust["worst_motion_error_percent"]}
        broadband.append(row)
        print(f"{name:<15}{row['rms_percent']:>9.3g}{row['bound_percent']:>9.3g}"
              f"{row['ratio']:>8.3g}{row['verified_worst_percent']:>18.3g}"
              f"{row['design_s']:>10.1f}", flush=True)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"rows": rows, "convergence": convergence,
                                         "broadband": broadband}, indent=1) + "\n",
                             encoding="utf-8")
        print(f"\nwritten {args.json}")


if __name__ == "__main__":
    main()

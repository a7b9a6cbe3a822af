"""Benchmark: the specification design with the defaults from each actuator (issue 24's survey).

Four actuators (the paper's 0.0484 Nm/rad cable SEA; a 300 Nm/rad, 6 rad/s industrial joint;
a 5000 Nm/rad stiff joint at 4 rad/s; a 50 Nm/rad heavy one, J_A 0.5 kg m^2, at 3 rad/s) and
four targets (K_d = 0.3 / 0.6 / 0.9 K_s, and K_d = 0.5 K_s with B_d = b_f), each designed by
``design_for_spec`` with ``ImpedanceSpec.for_actuator`` (+-10 % on J_A and K_s, 8
verification samples, 1 kHz with one sample of delay). Off the paper's platform the motion
is the default broadband 1/f multisine over 0.1-5 Hz; on it, the paper's 2 Hz tone and the
same broadband motion. Per design: the time, the worst model's RMS error on the motion (% of
the RMS desired torque), the nominal tone error, the worst velocity against the limit, the
worst passivity margin, or the binding constraint of a refusal; and the design's worst RMS error
on its design models over the best any feedforward reaches with its feedback
(``SpecDesignInfo.feedforward_bound``, the sampled loop).

Nothing here times a test. Run: ``.venv/bin/python benchmarks/bench_actuators.py [NAME ...]``
(about 10 minutes for all).
"""

from __future__ import annotations

import re
import sys
import time

import sea_impedance as si

ACTUATORS = {
    "paper": si.SEAParameters.paper(),
    "industrial": si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0,
                                   r=0.01, K_g=50.0, velocity_limit=6.0),
    "stiff": si.SEAParameters(K_s=5000.0, J_A=0.2, b_f=2.0, K_pv=40.0, K_iv=800.0, r=0.02,
                              K_g=100.0, velocity_limit=4.0),
    "heavy": si.SEAParameters(K_s=50.0, J_A=0.5, b_f=1.0, K_pv=20.0, K_iv=200.0, r=0.02,
                              K_g=80.0, velocity_limit=3.0),
}


def targets(p: si.SEAParameters) -> list[tuple[str, si.ImpedanceTarget]]:
    return [(f"{k} K_s", si.ImpedanceTarget.stiffness(k, p)) for k in (0.3, 0.6, 0.9)] + [
        ("damping", si.ImpedanceTarget(K_d=0.5 * p.K_s, B_d=p.b_f))]


def row(name: str, label: str, p: si.SEAParameters, target: si.ImpedanceTarget,
        band: tuple[float, float] | None) -> str:
    extra = {} if band is None else {"motion_band_hz": band}
    spec = si.ImpedanceSpec.for_actuator(
        p, uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
        verification_samples=8, **extra)
    motion = "2 Hz tone" if spec.motion_band_hz is None else "0.1-5 Hz 1/f"
    t0 = time.perf_counter()
    try:
        d = si.design_for_spec(p, target, spec)
    except si.SeaImpedanceError as exc:
        m = re.search(r"binding constraint is the (.*?): best reached ([^,]*), asked ([^ ]*)",
                      str(exc))
        why = f"{m.group(1)}: best {m.group(2)}, asked {m.group(3)}" if m else str(exc)[:120]
        return f"| {name} | {label} | {motion} | {time.perf_counter() - t0:.0f} s | refused: {why} |"
    seconds = time.perf_counter() - t0
    r, m = d.metrics.robust, d.metrics
    rms = r.get("worst_motion_error_percent")
    velocity = r.get("worst_motion_velocity_rad_s", r["worst_peak_velocity_rad_s"])
    bound = d.spec_info.feedforward_bound
    ratio = "-" if bound is None else f"{bound.ratio:.2f}"
    return (f"| {name} | {label} | {motion} | {seconds:.0f} s | "
            f"{'-' if rms is None else f'{rms:.2f} %'} | {ratio} | "
            f"{m.tracking_error_percent:.2f} % | "
            f"{velocity:.3g} / {p.velocity_limit:g} rad/s | "
            f"{r['worst_passivity_margin_deg']:.2g} deg | "
            f"{'yes' if r['all_stable'] and r['all_passive'] else 'NO'} |")


def main(names: list[str]) -> None:
    print("| actuator | target | motion | time | worst-model RMS error | ratio to the best "
          "feedforward | nominal tone error | worst velocity | worst margin | stable and "
          "passive on every model |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in names or list(ACTUATORS):
        p = ACTUATORS[name]
        for label, target in targets(p):
            for band in ((None, (0.1, 5.0)) if name == "paper" else (None,)):
                print(row(name, label, p, target, band), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

"""SynthesisResult: the account it gives of itself."""

from __future__ import annotations

import control

from sea_impedance.synthesis import SolverInfo, SynthesisResult


def result_with_status(status: str) -> SynthesisResult:
    """A hand-made result (first-order controller, stable loop); only the solver status varies."""
    K = control.ss([[-10.0]], [[1.0]], [[1.0]], [[0.0]])
    loop = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    return SynthesisResult(controller=K, closed_loop=loop, method="mixed", gamma_inf=0.05,
                           gamma_2=30.0, certified_hinf=0.05, certified_h2=30.0, hinf_norm=0.049,
                           h2_norm=29.5, stable=True, hinf_floor=0.02,
                           solver_info=SolverInfo(name="CLARABEL", status=status, iterations=40,
                                                  time=0.1))


def test_summary_explains_an_inaccurate_solve():
    text = result_with_status("optimal_inaccurate").summary()
    flat = " ".join(line.strip() for line in text.splitlines())
    assert ("note: status optimal_inaccurate means the solver stopped short of its accuracy target, "
            "so the certified bounds are approximate. The controller was nevertheless verified "
            "independently of the solver: the verified norms below are the ones to trust.") in flat
    # The note stands between the solver line and the norms it points to.
    lines = text.splitlines()
    assert lines[0].startswith("mixed synthesis, solver CLARABEL (optimal_inaccurate)")
    assert lines[1].startswith("  note:")
    assert any(line.startswith("  verified:  hinf=0.049") for line in lines[2:])


def test_summary_of_an_accurate_solve_has_no_note():
    text = result_with_status("optimal").summary()
    assert "note" not in text and "stopped short" not in text
    assert text.splitlines()[1].startswith("  asked:")

"""The main job must not need slycot, which is only a test-time cross-check.

``make reproduce`` installs the package without the test extras, so every
code path of design, simulation, analysis and deployment is run here in a
subprocess where ``import slycot`` fails.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import sys
    sys.modules["slycot"] = None          # any 'import slycot' now raises ImportError
    import control
    import sea_impedance as si
    from sea_impedance.deploy import discretize, DiscreteImpedanceController
    from sea_impedance.workflows.reproduce import design_general_case

    p = si.PAPER_PLATFORM
    # A weight given as a transfer function is realized and validated without slycot.
    w = si.Weights.paper(p).replace(W_e=control.tf([1, 60.0], [1, 0.3]) * control.tf([1, 2], [1, 2]))
    assert abs(control.dcgain(w.W_e) - 200.0) < 1e-9
    case = si.paper_case("stiffness-0.6")
    target = case.target(p)
    res = si.design_impedance_controller(p, target, gamma_e=case.gamma_e, gamma_u=case.gamma_u)
    assert res.stable and res.hinf_norm <= case.gamma_e
    sim = si.simulate(res, si.Sinusoid(), duration=2.0)
    assert sim.metrics().max_tracking_error > 0
    loop = si.closed_loop_physical(res, params=p, target=target)
    assert si.passivity(loop).relaxed_passive
    ctrl = DiscreteImpedanceController(discretize(res, 1000.0, velocity_limit=44.0))
    assert abs(ctrl.step(0.01, 0.001)) < 44.0
    general = design_general_case(p, cutoffs_hz=(3.0,))
    assert general.result.stable
    print("ok")
""")


@pytest.mark.slow
def test_design_simulation_deploy_without_slycot():
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          timeout=300, env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin",
                                            "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().endswith("ok")

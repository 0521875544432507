"""No communication step size may make an integrator fail (issue 9).

fmpy's Co-Simulation driver with steps T/25 ... T/125 ends steps on the
stiffness switch at (eps - 1) T (plus rounding); a few irrational steps end
anywhere. CVODE must take all of them and agree with the exact solver.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import SOLVER_CVODE, SOLVER_EXACT

OMEGA = 1.3
PERIOD = 2.0 * math.pi / OMEGA
DIVISIONS = [25, 50, 75, 100, 125, 7.0 * math.sqrt(2.0), 10.0 * math.pi, math.e * 13.0]


def _run(fmu_path, solver: int, step: float):
    return simulate_fmu(str(fmu_path), fmi_type="CoSimulation",
                        start_values={"Omega": OMEGA, "zeta": 0.05, "solver": solver},
                        stop_time=6 * PERIOD, output_interval=step, output=["X", "V"])


@pytest.mark.parametrize("division", DIVISIONS, ids=[f"T/{d:.6g}" for d in DIVISIONS])
def test_cvode_takes_every_step_size_and_agrees_with_the_exact_solver(fmu_path, division):
    step = PERIOD / division
    cvode, exact = _run(fmu_path, SOLVER_CVODE, step), _run(fmu_path, SOLVER_EXACT, step)
    assert len(cvode) == len(exact)
    assert cvode["time"][-1] == pytest.approx(6 * PERIOD, abs=step)
    np.testing.assert_allclose(cvode["X"], exact["X"], rtol=0, atol=1e-7)
    np.testing.assert_allclose(cvode["V"], exact["V"], rtol=0, atol=1e-7)

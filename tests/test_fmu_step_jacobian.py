"""The Co-Simulation step Jacobian outputs dX_dX0, dX_dV0, dV_dX0, dV_dV0.

The oracle is a central finite difference of the stroboscopic map itself: the
map is evaluated by fresh instances started from perturbed initial states, so
the difference knows nothing of how the FMU propagates its flow matrices.
"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SOLVER_CVODE, SOLVER_EXACT
from pysim.params import GearParams

JACOBIAN_NAMES = ("dX_dX0", "dX_dV0", "dV_dX0", "dV_dV0")

#: (parameters, start state): a period-3 orbit with impacts on both flanks
#: nearby, a damped period-1 orbit in permanent contact, a chaotic orbit with
#: grazing-free double-sided impacts.
CASES = {
    "P3 impacts": (GearParams(Omega=1.3), (1.2, -0.4)),
    "P1 contact": (GearParams(Omega=0.95, zeta=0.1), (1.6, 0.1)),
    "chaotic": (GearParams(Omega=0.8, zeta=0.02), (0.3, 0.8)),
}
CVODE_TOL = {"rtol": 1e-12, "atol": 1e-14}


def _norm_rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _jacobian(slave) -> np.ndarray:
    return np.array(slave.get(*JACOBIAN_NAMES)).reshape(2, 2)


def _step_map(slaves, params, x0, v0, n_periods, solver, n_steps=1):
    """State after n_periods and the Jacobians of each of the n_steps equal steps."""
    extra = CVODE_TOL if solver == SOLVER_CVODE else {}
    s = slaves("CS").initialize(params, x0, v0, solver=solver, **extra)
    jacs = []
    for _ in range(n_steps):
        s.step(n_periods * s.period / n_steps)
        jacs.append(_jacobian(s))
    end = s.state()
    s.close()
    return end, jacs


def _finite_difference(slaves, params, x0, v0, n_periods, solver, delta):
    cols = []
    for e in np.eye(2):
        plus, _ = _step_map(slaves, params, x0 + delta * e[0], v0 + delta * e[1], n_periods, solver)
        minus, _ = _step_map(slaves, params, x0 - delta * e[0], v0 - delta * e[1], n_periods, solver)
        cols.append((plus - minus) / (2.0 * delta))
    return np.column_stack(cols)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("n_periods", [1, 4])
def test_exact_jacobian_matches_finite_differences(slaves, case, n_periods):
    params, (x0, v0) = CASES[case]
    _, (jac,) = _step_map(slaves, params, x0, v0, n_periods, SOLVER_EXACT)
    fd = _finite_difference(slaves, params, x0, v0, n_periods, SOLVER_EXACT, 1e-6)
    assert _norm_rel(jac, fd) < 1e-6, f"{case}, {n_periods} periods:\n{jac}\nvs finite differences\n{fd}"
    # the map is not trivial: the Jacobian is far from the identity
    assert np.linalg.norm(jac - np.eye(2)) > 1e-2


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("n_periods", [1, 4])
def test_cvode_jacobian_matches_finite_differences(slaves, case, n_periods):
    params, (x0, v0) = CASES[case]
    _, (jac,) = _step_map(slaves, params, x0, v0, n_periods, SOLVER_CVODE)
    own = _finite_difference(slaves, params, x0, v0, n_periods, SOLVER_CVODE, 1e-5)
    exact = _finite_difference(slaves, params, x0, v0, n_periods, SOLVER_EXACT, 1e-6)
    assert _norm_rel(jac, own) < 1e-6, f"{case}: CVODE Jacobian\n{jac}\nvs its own map's differences\n{own}"
    assert _norm_rel(jac, exact) < 1e-6, f"{case}: CVODE Jacobian\n{jac}\nvs the exact map's differences\n{exact}"


@pytest.mark.parametrize("solver", [SOLVER_EXACT, SOLVER_CVODE])
def test_jacobian_of_two_steps_is_the_product(slaves, solver):
    params, (x0, v0) = CASES["P3 impacts"]
    end_one, (whole,) = _step_map(slaves, params, x0, v0, 6, solver)
    end_two, (first, second) = _step_map(slaves, params, x0, v0, 6, solver, n_steps=2)
    tol = 1e-12 if solver == SOLVER_EXACT else 1e-8
    np.testing.assert_allclose(end_two, end_one, rtol=0, atol=tol)
    assert _norm_rel(second @ first, whole) < tol
    # and the order matters: the later step multiplies from the left
    assert _norm_rel(first @ second, whole) > 1e-3


def test_jacobian_is_identity_before_a_step_and_in_model_exchange(slaves):
    cs = slaves("CS").initialize(GearParams(Omega=1.3), 1.2, -0.4)
    np.testing.assert_array_equal(_jacobian(cs), np.eye(2))
    cs.step(cs.period)
    assert np.linalg.norm(_jacobian(cs) - np.eye(2)) > 1e-2
    cs.step(0.0)
    np.testing.assert_array_equal(_jacobian(cs), np.eye(2))
    me = slaves("ME").initialize(GearParams(Omega=1.3), 1.2, -0.4)
    np.testing.assert_array_equal(_jacobian(me), np.eye(2))


def test_determinant_is_the_damping_contraction(slaves):
    """Liouville: det of the flow matrix of X'' + 2 zeta X' + ... is exp(-2 zeta h), in every region."""
    params = GearParams(Omega=1.3, zeta=0.02)
    for solver in (SOLVER_EXACT, SOLVER_CVODE):
        s = slaves("CS").initialize(params, 1.2, -0.4, solver=solver,
                                    **(CVODE_TOL if solver == SOLVER_CVODE else {}))
        h = 3 * s.period
        s.step(h)
        assert np.linalg.det(_jacobian(s)) == pytest.approx(np.exp(-2 * params.zeta * h), rel=1e-9)


def test_long_step_jacobian_does_not_overflow_inside_the_step(slaves):
    """400 chaotic periods in one step: the product stays representable and equals the per-period product."""
    params = GearParams(Omega=0.8, zeta=0.0)
    _, (whole,) = _step_map(slaves, params, 0.3, 0.8, 400, SOLVER_EXACT)
    _, per_period = _step_map(slaves, params, 0.3, 0.8, 400, SOLVER_EXACT, n_steps=400)
    product = np.eye(2)
    for jac in per_period:
        product = jac @ product
    assert np.all(np.isfinite(whole))
    assert np.max(np.abs(whole)) > 1e10, "expected a strongly expanding chaotic map"
    assert _norm_rel(whole, product) < 1e-8

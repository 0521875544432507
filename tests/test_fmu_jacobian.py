"""fmi2GetDirectionalDerivative against central differences of fmi2GetDerivatives.

Within one contact region and stiffness phase the right-hand side is affine
in (X, V), so a central difference with a step that stays inside the region
is exact up to rounding; the closed-form Jacobian must match it everywhere.
"""

import ctypes
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from pysim.params import GearParams

# (X, V, tau): one point in each contact region, in both stiffness phases
POINTS = [(1.7, 0.3, 0.5), (0.2, -0.4, 0.5), (-1.6, 0.1, 0.5), (1.4, -0.2, 7.5), (-1.3, 0.6, 7.5)]
H = 1e-4


def _me_at(slaves, x, v, tau):
    me = slaves("ME")
    me.initialize(GearParams(), x0=x, v0=v)
    me.fmu.newDiscreteStates()
    me.fmu.enterContinuousTimeMode()
    me.fmu.setTime(tau)
    me.fmu.enterEventMode()  # the stiffness phase is a discrete state: update it at tau
    me.fmu.newDiscreteStates()
    me.fmu.enterContinuousTimeMode()
    return me


def _derivatives(me, x, v):
    states = (ctypes.c_double * 2)(x, v)
    out = (ctypes.c_double * 2)()
    me.fmu.setContinuousStates(states, 2)
    me.fmu.getDerivatives(out, 2)
    return np.array(out)


@pytest.mark.parametrize("x, v, tau", POINTS)
def test_jacobian_matches_central_differences(slaves, vrs, x, v, tau):
    me = _me_at(slaves, x, v, tau)
    knowns = [vrs["X"], vrs["V"]]
    unknowns = [vrs["der(X)"], vrs["der(V)"]]
    closed = np.column_stack([me.fmu.getDirectionalDerivative(unknowns, knowns, list(seed))
                              for seed in np.eye(2)])
    numeric = np.column_stack([(_derivatives(me, x + H * e[0], v + H * e[1]) -
                                _derivatives(me, x - H * e[0], v - H * e[1])) / (2 * H) for e in np.eye(2)])
    np.testing.assert_allclose(closed, numeric, rtol=0, atol=1e-9)
    k = me.get("k")
    region = 1 if x > 1 else (-1 if x < -1 else 0)
    expected = np.array([[0.0, 1.0], [-k if region else 0.0, -2 * 0.02]])
    np.testing.assert_allclose(closed, expected, rtol=0, atol=1e-15)
    phase_k = 1 + 0.116 if (tau % (2 * math.pi / 0.7)) < 0.68 * 2 * math.pi / 0.7 else 1 - 0.414
    assert k == pytest.approx(phase_k, abs=1e-15)


def test_output_derivatives_match_differences(slaves, vrs):
    me = _me_at(slaves, 1.5, 0.2, 0.5)
    knowns = [vrs["X"], vrs["V"]]
    unknowns = [vrs["f"], vrs["Fmesh"]]
    closed = np.column_stack([me.fmu.getDirectionalDerivative(unknowns, knowns, list(seed)) for seed in np.eye(2)])

    def outputs(x):
        _derivatives(me, x, 0.2)
        return np.array(me.fmu.getReal(unknowns))

    numeric_x = (outputs(1.5 + H) - outputs(1.5 - H)) / (2 * H)
    np.testing.assert_allclose(closed[:, 0], numeric_x, atol=1e-9)
    np.testing.assert_allclose(closed[:, 1], [0.0, 0.0], atol=0)


def test_unsupported_directional_derivative_is_refused(slaves, vrs):
    me = _me_at(slaves, 0.0, 0.0, 0.5)
    with pytest.raises(FMICallException):
        me.fmu.getDirectionalDerivative([vrs["der(V)"]], [vrs["zeta"]], [1.0])
    assert any("not available" in m for m in me.log.errors())

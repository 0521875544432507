"""Newton shooting and Floquet multipliers (pysim.dynamics.shooting) against independent checks.

Oracles: the scipy DOP853 reference integrator (pysim/reference.py, no FMU
code) for the fixed points; central differences of the map for the FMU's
Jacobian outputs; Liouville's formula det = exp(-2 zeta n T) (the divergence
of the vector field is the constant -2 zeta); the FMU's tangent-vector
Lyapunov exponent over a long run for the Floquet exponent; long brute-force
runs from perturbed starts for the stability.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pysim.dynamics import reference
from pysim.dynamics.orbit import integrate_orbit
from pysim.dynamics.shooting import ShootingError, orbit_from_run, refine_orbit, stroboscopic_map
from pysim.params import GearParams
from pysim.system import GearSystem, OrbitSettings

#: The two coexisting period-1 orbits at Omega = 0.7, zeta = 0.0025 (issue 11).
LOW_DAMPING = GearParams(zeta=0.0025, Omega=0.7)
COEXISTING = ((2.7251, -1.1765), (-1.7830, 1.8119))


def test_newton_converges_quadratically():
    system = GearSystem(LOW_DAMPING)
    orbit = refine_orbit(system, (2.6, -1.0), 1, jacobian="fmu")
    r = np.array(orbit.residuals)
    assert r[-1] < 1e-13  # machine precision of a state of size ~3
    # iterations above the round-off floor: r_{k+1} <= C r_k^2, and the measured order is ~2
    quadratic = [(a, b) for a, b in zip(r, r[1:]) if b > 1e-13]
    assert len(quadratic) >= 2, r
    for a, b in quadratic:
        assert b <= 10.0 * a * a, r
    (a, b), (_, c) = quadratic[-2], quadratic[-1]
    order = math.log(c / b) / math.log(b / a)
    assert 1.8 < order < 2.6, (r, order)


@pytest.mark.parametrize("guess", COEXISTING)
def test_coexisting_period_one_orbits(guess):
    system = GearSystem(LOW_DAMPING)
    orbit = refine_orbit(system, guess, 1)
    assert np.linalg.norm(orbit.fixed_point - guess) < 1e-3
    assert orbit.minimal_period == 1
    # a fixed point of the scipy oracle's map too
    ref = reference.integrate_orbit(LOW_DAMPING, *orbit.fixed_point, 1)
    assert np.linalg.norm(ref.poincare[1] - orbit.fixed_point) < 1e-8
    # stable: complex multipliers of modulus exp(-zeta T) < 1 ...
    assert orbit.stability == "stable"
    assert np.allclose(np.abs(orbit.multipliers), math.exp(-LOW_DAMPING.zeta * LOW_DAMPING.period), rtol=1e-9)
    # ... and a brute-force run from a perturbed start comes back to it
    start = orbit.fixed_point + np.array([1e-3, -1e-3])
    run = integrate_orbit(GearSystem(LOW_DAMPING), OrbitSettings(4000, 4), *start)
    assert np.linalg.norm(run.poincare[-1] - orbit.fixed_point) < 1e-7
    assert orbit.impact == "III"


def test_the_two_orbits_are_different():
    system = GearSystem(LOW_DAMPING)
    a, b = (refine_orbit(system, g, 1) for g in COEXISTING)
    assert np.linalg.norm(a.fixed_point - b.fixed_point) > 1.0


@pytest.mark.parametrize("omega, period", [(0.7, 1), (0.75, 6), (0.9, 4), (1.3, 3)])
def test_fmu_jacobian_matches_finite_differences(omega, period):
    """Multipliers from the FMU's Jacobian outputs equal central-difference ones; det is Liouville's."""
    params = GearParams(Omega=omega, zeta=0.0025 if omega == 0.7 else 0.02)
    system = GearSystem(params)
    x = COEXISTING[0] if omega == 0.7 else orbit_from_run(system, OrbitSettings(), period=period).fixed_point
    fmu = stroboscopic_map(system, x, period, "fmu").monodromy
    fd = stroboscopic_map(system, x, period, "fd").monodromy
    mu_fmu = np.sort_complex(np.linalg.eigvals(fmu))
    mu_fd = np.sort_complex(np.linalg.eigvals(fd))
    assert np.abs(mu_fmu - mu_fd).max() < 1e-6 * max(1.0, np.abs(mu_fd).max())
    liouville = math.exp(-2 * params.zeta * period * params.period)
    assert abs(np.linalg.det(fmu) - liouville) < 1e-12
    # the map carries rounding noise: at Omega = 0.75 second differences of P^6 at spacing 1e-7 are
    # about 2e-13 (1.7e-13 and 2.0e-13 measured before and after issue 21's cell walk), which central
    # differences at FD_STEP = 1e-6 turn into errors up to about 1e-7 (measured 5e-10 and 1.0e-7)
    assert abs(np.linalg.det(fd) - liouville) < 3e-7


#: A Poincaré point of the stable P6 orbit at Omega = 0.75 (the run from (-1e-9, 0) ends on it).
P6_POINT = (0.5047361483188751, -0.2704252955365321)


def test_floquet_exponent_equals_lyapunov_exponent():
    """A stable P6 orbit with real multipliers: log max|mu| / (nT) against the FMU's tanLog average."""
    system = GearSystem(GearParams(Omega=0.75))
    # from a point of the P6 cycle: from rest the chaotic transient ends on P6 or on a coexisting P2
    # depending on round-off (tests/golden: Omega = 0.75 is not robust; the portable math gives P2)
    orbit = orbit_from_run(system, OrbitSettings(), *P6_POINT)
    assert orbit.period == 6 and orbit.stable
    assert np.all(np.abs(orbit.multipliers.imag) < 1e-12)  # a node: the exponent is not simply -zeta
    assert abs(orbit.floquet_exponent + 0.02) > 1e-2
    run = integrate_orbit(GearSystem(system.params), OrbitSettings(60, 6000), *orbit.fixed_point)
    assert abs(orbit.floquet_exponent - run.lle) < 1e-3
    assert abs(orbit.floquet_exponent - run.lle) < 1e-5  # measured 1e-7 here: far inside the 1e-3


def test_refine_refuses_bad_input_and_reports_failure():
    system = GearSystem(GearParams())
    with pytest.raises(ValueError, match="period"):
        refine_orbit(system, (0.0, 0.0), 0)
    with pytest.raises(ValueError, match="guess"):
        refine_orbit(system, (math.nan, 0.0), 1)
    with pytest.raises(ValueError, match="jacobian"):
        refine_orbit(system, (0.0, 0.0), 1, jacobian="magic")
    with pytest.raises(ShootingError, match="did not converge"):
        refine_orbit(system, (0.0, 0.0), 1, max_iter=1)


def test_a_trial_step_the_fmu_refuses_is_halved_not_fatal(monkeypatch):
    """A full Newton step can leave the FMU's state range (|X|, |V| <= 1e6), as one did from a
    brute-force guess in the study: the FMU's refusal must shorten the step, not end the study."""
    import pysim.dynamics.shooting as shooting
    from pysim.fmu.contract import FmuError

    system = GearSystem(LOW_DAMPING)
    plain = refine_orbit(system, (2.6, -1.0), 1, jacobian="fmu")
    real, calls = shooting.evaluate_map, []

    def refusing_first_trial(system, x, n, method):
        calls.append(tuple(x))
        if len(calls) == 2:  # the first trial of the line search
            raise FmuError("fmi2SetReal: X = -4808291.69 is outside the allowed range: |X| <= 1e6")
        return real(system, x, n, method)

    monkeypatch.setattr(shooting, "evaluate_map", refusing_first_trial)
    recovered = refine_orbit(system, (2.6, -1.0), 1, jacobian="fmu")
    assert len(calls) > 3
    np.testing.assert_allclose(recovered.points[0], plain.points[0], atol=1e-12)

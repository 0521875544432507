"""Checks of a two-parameter curve by one-parameter continuation, the independent method.

At a value ``v`` of the curve's second parameter the curve point is solved with that parameter held
(:func:`point_at`); separately, the branch of period-``n`` orbits is followed in the first parameter at
``v`` over a short window by :func:`pysim.dynamics.continuation.branch.follow_branch` (its own corrector, its
own event location by Brent's method on the chord), and the event of the curve's kind nearest the curve
point is taken (:func:`one_parameter_event`). The two values of the first parameter should agree to the
location tolerances of both methods (1e-9 each).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pysim.dynamics.continuation.branch import follow_branch
from pysim.dynamics.continuation.cascade import doubled_orbit_start
from pysim.dynamics.continuation.events import Event
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.curves.codim2 import flip_coefficient
from pysim.dynamics.curves.follow import Curve, solve_at, start_vector
from pysim.dynamics.curves.problem import CurveError, CurveProblem
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError, refine_orbit, resolve_jacobian
from pysim.system import GearSystem

#: Half-width of the one-parameter window around the curve point, in the first parameter.
CHECK_WINDOW = 0.004
#: Where the one-parameter branch starts, from the curve point (a fold's orbit exists on one side only).
START_OFFSETS = (-0.002, 0.002)


@dataclass(frozen=True)
class CurveCheck:
    """One check: the curve's and the one-parameter continuation's value of the first parameter.

    Attributes
    ----------
    second : float
        The second parameter's value (held).
    on_curve : float
        The first parameter on the curve (defining system solved with the second held).
    one_parameter : float
        The same event located by one-parameter continuation (nan when it found none).
    difference : float
        ``|on_curve - one_parameter|``.
    """

    second: float
    on_curve: float
    one_parameter: float
    difference: float


def point_at(system: GearSystem, curve: Curve, second: float, method: str = "auto") -> PeriodicOrbit:
    """The curve's orbit with its second parameter at ``second``, from the curve points around it.

    Raises
    ------
    CurveError
        When ``second`` is outside the curve's span or Newton fails there.
    """
    spec = curve.spec
    problem = CurveProblem(system, spec, resolve_jacobian(system, method))
    us = np.array([start_vector(p, spec) for p in curve.points])
    target = second / spec.scales[1]
    for a, b in zip(us[:-1], us[1:]):
        if (a[3] - target) * (b[3] - target) <= 0 and a[3] != b[3]:
            guess = a + (target - a[3]) / (b[3] - a[3]) * (b - a)
            guess[3] = target
            return problem.orbit(solve_at(problem, guess, fixed=3))
    raise CurveError(f"{spec.params[1]} = {second:g} is outside the curve's span")


def _matches(event: Event, curve: Curve) -> bool:
    if event.kind != curve.spec.kind:
        return False
    return curve.spec.grazing is None or event.detail.startswith(curve.spec.grazing + ":")


def one_parameter_event(system: GearSystem, curve: Curve, orbit: PeriodicOrbit,
                        settings: ContinuationSettings = ContinuationSettings(ds=0.002, ds_max=0.004)) -> float:
    """The first parameter of the event of the curve's kind nearest ``orbit``, by one-parameter continuation
    at ``orbit``'s value of the second parameter (nan when the window holds none)."""
    first, second = curve.spec.params
    at = system.with_value(second, orbit.value(second))
    centre = orbit.value(first)
    for offset in START_OFFSETS:
        try:
            start = refine_orbit(at.with_value(first, centre + offset), orbit.fixed_point, curve.spec.period)
        except ShootingError:
            continue  # a fold's orbit exists on one side only
        branch = follow_branch(at, first, start, (centre - CHECK_WINDOW, centre + CHECK_WINDOW), settings)
        values = [e.value for e in branch.events if _matches(e, curve)]
        if values:
            return min(values, key=lambda v: abs(v - centre))
    return float("nan")


def check_curve(system: GearSystem, curve: Curve, seconds) -> list[CurveCheck]:
    """:class:`CurveCheck` at each value of the second parameter in ``seconds``."""
    checks = []
    first = curve.spec.params[0]
    for second in seconds:
        orbit = point_at(system, curve, float(second))
        found = one_parameter_event(system, curve, orbit)
        checks.append(CurveCheck(float(second), orbit.value(first), found, abs(found - orbit.value(first))))
    return checks


def check_points(system: GearSystem, curve: Curve, span: tuple[float, float]) -> list[CurveCheck]:
    """:class:`CurveCheck` at every computed point of the curve whose second parameter lies in ``span``."""
    first, second = curve.spec.params
    lo, hi = sorted(span)
    checks = []
    for orbit in curve.points:
        if lo <= orbit.value(second) <= hi:
            found = one_parameter_event(system, curve, orbit)
            checks.append(CurveCheck(orbit.value(second), orbit.value(first), found, abs(found - orbit.value(first))))
    return checks


@dataclass(frozen=True)
class CriticalityCheck:
    """The criticality of a period doubling at a held second parameter, by two methods.

    Attributes
    ----------
    second : float
    first : float
        Where one-parameter continuation located the doubling.
    coefficient : float
        The flip normal-form coefficient on the curve there (> 0 supercritical).
    doubled_side : int
        +1 / -1: the side of ``first`` (in the first parameter) the doubled branch leaves to.
    unstable_side : int
        The side on which the period-``n`` orbit is unstable.
    """

    second: float
    first: float
    coefficient: float
    doubled_side: int
    unstable_side: int

    @property
    def supercritical_by_branch(self) -> bool:
        """Supercritical: the doubled branch lies where the period-``n`` orbit is unstable."""
        return self.doubled_side == self.unstable_side

    @property
    def agree(self) -> bool:
        return self.supercritical_by_branch == (self.coefficient > 0)


def criticality_check(system: GearSystem, curve: Curve, second: float,
                      settings: ContinuationSettings = ContinuationSettings(ds=0.001, ds_max=0.002, max_steps=12)
                      ) -> CriticalityCheck:
    """The flip coefficient on a period-doubling curve at ``second`` against the doubled branch's direction.

    The doubled branch is followed by one-parameter continuation from the doubling (the project's branch
    switch, :func:`pysim.dynamics.continuation.cascade.doubled_orbit_start`) at the held ``second``; its
    side against the side where the period-``n`` orbit is unstable gives the criticality independently of
    the normal form.
    """
    first_name, second_name = curve.spec.params
    orbit = point_at(system, curve, second)
    problem = CurveProblem(system, curve.spec, resolve_jacobian(system, "auto"))
    solution = solve_at(problem, start_vector(orbit, curve.spec), fixed=3)
    coefficient = flip_coefficient(problem, solution)
    at = system.with_value(second_name, second)
    centre = orbit.value(first_name)
    parent = None
    for offset in START_OFFSETS:
        try:
            start = refine_orbit(at.with_value(first_name, centre + offset), orbit.fixed_point, curve.spec.period)
        except ShootingError:
            continue
        parent = follow_branch(at, first_name, start, (centre - CHECK_WINDOW, centre + CHECK_WINDOW),
                               ContinuationSettings(ds=0.002, ds_max=0.004))
        break
    doublings = [] if parent is None else [e for e in parent.events if e.kind == "period-doubling"]
    if not doublings:
        raise CurveError(f"no period doubling near {first_name} = {centre:.8g} at {second_name} = {second:g}")
    event = min(doublings, key=lambda e: abs(e.value - centre))
    beyond = [p for p in parent.points if p.value(first_name) > event.value + 1e-6]
    unstable_side = 1 if min(beyond, key=lambda p: p.value(first_name)).stability == "unstable" else -1
    doubled, tangent = doubled_orbit_start(at, first_name, event)
    branch = follow_branch(at, first_name, doubled, (event.value - CHECK_WINDOW, event.value + CHECK_WINDOW),
                           settings, tangent=tangent, directions=(1,))
    moved = [v - event.value for v in branch.values[1:] if abs(v - event.value) > 1e-7]
    if not moved:
        raise CurveError(f"the doubled branch at {first_name} = {event.value:.8g} did not move in {first_name}")
    return CriticalityCheck(second, event.value, coefficient, 1 if moved[-1] > 0 else -1, unstable_side)

"""Events between two branch points: test functions of the monodromy (period doubling, fold,
Neimark-Sacker), grazings and crossing-count changes, each located along the chord to LOCATE_TOL.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from pysim.dynamics.continuation.criticality import criticality_of, normal_form_coefficient, reduced_coefficient
from pysim.dynamics.continuation.problem import (
    EVENT_KINDS,
    LOCATE_TOL,
    Corrected,
    Problem,
    correct,
    minimal_period,
    null_vector,
)
from pysim.dynamics.impact import impact_type
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError
from pysim.fmu.contract import FmuError


@dataclass(frozen=True)
class Event:
    """A located bifurcation (or grazing) on a branch.

    Attributes
    ----------
    kind : str
        One of :data:`EVENT_KINDS`.
    value : float
        Parameter value, located to :data:`LOCATE_TOL`.
    bracket : float
        Width in the parameter of the final bracket.
    point : PeriodicOrbit
        The orbit at the event.
    index : int
        The event lies between branch points ``index - 1`` and ``index``.
    detail : str
        What crossed (which multiplier, which extreme, how the crossing count changed).
    coefficient : float
        Of a period doubling: ``kappa``, the cubic coefficient of ``P^{2n}`` on its centre manifold, from the
        monodromy (:func:`pysim.dynamics.continuation.criticality.normal_form_coefficient`); NaN otherwise.
    coefficient_check : float
        The same from map values only (:func:`pysim.dynamics.continuation.criticality.reduced_coefficient`).
    """

    kind: str
    value: float
    bracket: float
    point: PeriodicOrbit
    index: int
    detail: str
    coefficient: float = float("nan")
    coefficient_check: float = float("nan")

    @property
    def criticality(self) -> str:
        """Of a period doubling: from the sign of :attr:`coefficient`
        (:func:`pysim.dynamics.continuation.criticality.criticality_of`); ``""`` for other kinds."""
        return criticality_of(self.coefficient) if self.kind == "period-doubling" else ""


def test_functions(monodromy: np.ndarray) -> dict[str, float]:
    """Period-doubling, fold and Neimark-Sacker test functions of a 2 x 2 monodromy."""
    tr, det = float(np.trace(monodromy)), float(np.linalg.det(monodromy))
    return {"period-doubling": 1.0 + tr + det, "fold": 1.0 - tr + det, "neimark-sacker": det - 1.0,
            "complex": tr * tr < 4.0 * det}


def grazing_functions(x_min: float, x_max: float) -> dict[str, float]:
    """Distances of the orbit's extremes from the contact levels (a zero is a grazing)."""
    return {"max X = +1": x_max - 1.0, "max X = -1": x_max + 1.0, "min X = +1": x_min - 1.0,
            "min X = -1": x_min + 1.0}


def _multiplier_text(multipliers: np.ndarray) -> str:
    return ", ".join(f"{m.real:.6g}" if abs(m.imag) < 1e-12 else f"{m.real:.6g}{m.imag:+.6g}i" for m in multipliers)


# ------------------------------------------------------------------ event location
class _Chord:
    """Branch points between two corrected points, by correction in the hyperplane normal to the chord."""

    def __init__(self, problem: Problem, a: Corrected, b: Corrected, tol: float) -> None:
        self.problem, self.a, self.b, self.tol = problem, a, b, tol
        self.direction = b.u - a.u
        self.length = float(np.linalg.norm(self.direction))
        self.normal = self.direction / self.length
        self.cache: dict[float, Corrected] = {0.0: a, 1.0: b}

    def at(self, theta: float) -> Corrected:
        if theta not in self.cache:
            found = correct(self.problem, self.a.u + theta * self.direction, self.normal, self.tol)
            if found is None:
                raise ShootingError(f"corrector failed inside a step at theta = {theta:.6g}")
            self.cache[theta] = found
        return self.cache[theta]

    def xtol(self) -> float:
        return LOCATE_TOL / max(self.length, 1e-300)


def _locate_continuous(chord: _Chord, func) -> tuple[float, Corrected]:
    theta = brentq(lambda th: func(chord.at(th)), 0.0, 1.0, xtol=chord.xtol(), rtol=1e-15, maxiter=200)
    return theta, chord.at(theta)


def _refine_period_doubling(problem: Problem, u: np.ndarray, period: int, max_iter: int = 12
                            ) -> tuple[Corrected, float]:
    """Newton on ``P^m(x; p) = x``, ``det(M + I) = 0`` from ``u``; the point as a period-``n`` branch point.

    Returns the corrected point (evaluated with the branch's period) and the
    last Newton step in the scaled parameter.
    """
    half = replace(problem, period=period)
    u = np.array(u, dtype=float)
    for _ in range(max_iter):
        f, jac, ev = half.evaluate(u)
        g = test_functions(ev.monodromy)["period-doubling"]
        row = np.empty(3)
        for j in range(3):
            h = 1e-6 * max(1.0, abs(u[j]))
            du = np.zeros(3)
            du[j] = h
            plus = half.map(u[2] + du[2], u[:2] + du[:2], half.method).monodromy
            minus = half.map(u[2] - du[2], u[:2] - du[:2], half.method).monodromy
            row[j] = (test_functions(plus)["period-doubling"] - test_functions(minus)["period-doubling"]) / (2 * h)
        step = -np.linalg.solve(np.vstack((jac, row)), np.concatenate((f, [g])))
        u = u + step
        if np.linalg.norm(step) <= LOCATE_TOL * 1e-2:
            break
    else:
        raise ShootingError(f"the period doubling of the period-{period} orbit did not converge")
    f, jac, ev = problem.evaluate(u)
    return Corrected(u, null_vector(jac) if np.all(np.isfinite(jac)) else np.zeros(3), ev, 0), abs(float(step[2]))


def merge_at(problem: Problem, near: Corrected, index: int) -> Event | None:
    """The merge event of a doubled branch whose steps beyond ``near`` all land on the lower-period orbit."""
    try:
        at, step = _refine_period_doubling(problem, near.u, problem.period // 2)
    except (ShootingError, np.linalg.LinAlgError):
        return None
    if np.linalg.norm(at.u - near.u) > 1e-3:
        return None
    point = problem.point(at.u, at.ev)
    return Event("merge", point.value(problem.param), abs(step) * problem.scale, point, index,
                 f"the period-{problem.period} orbit merges into a period-{problem.period // 2} orbit (where that "
                 f"orbit doubles its period); multipliers {_multiplier_text(point.multipliers)}")


def _locate_count(chord: _Chord, count_a: int) -> tuple[float, float, Corrected]:
    lo, hi = 0.0, 1.0
    while (hi - lo) > chord.xtol():
        mid = 0.5 * (lo + hi)
        if chord.at(mid).ev.contact_changes == count_a:
            lo = mid
        else:
            hi = mid
    mid = 0.5 * (lo + hi)
    return mid, hi - lo, chord.at(mid)


def doubling_coefficients(problem: Problem, at: Corrected) -> tuple[float, float]:
    """``kappa`` of a located period doubling, from the monodromy and from map values (NaN where the map cannot
    be evaluated there)."""
    system = problem.system_at(at.u[2])
    try:
        return (normal_form_coefficient(system, at.u[:2], problem.period, problem.method),
                reduced_coefficient(system, at.u[:2], problem.period))
    except (ShootingError, FmuError, np.linalg.LinAlgError):
        return float("nan"), float("nan")


def events_between(problem: Problem, a: Corrected, b: Corrected, index: int, tol: float) -> list[Event]:
    """Every event between two consecutive branch points, located, in chord order."""
    chord = _Chord(problem, a, b, tol)
    ta, tb = test_functions(a.ev.monodromy), test_functions(b.ev.monodromy)
    found: list[tuple[float, Event]] = []

    def event(kind: str, theta: float, at: Corrected, detail: str, bracket_theta: float | None = None) -> None:
        width = abs(chord.direction[2] * problem.scale) * (bracket_theta if bracket_theta is not None
                                                           else chord.xtol())
        point = problem.point(at.u, at.ev)
        kappa = kappa_check = float("nan")
        if kind == "period-doubling":
            kappa, kappa_check = doubling_coefficients(problem, at)
        found.append((theta, Event(kind, point.value(problem.param), width, point, index,
                                   f"{detail}; multipliers {_multiplier_text(point.multipliers)}", kappa,
                                   kappa_check)))

    for kind in ("period-doubling", "fold"):
        if ta[kind] * tb[kind] < 0:
            theta, at = _locate_continuous(chord, lambda c, k=kind: test_functions(c.ev.monodromy)[k])
            detail = "a real multiplier crosses -1" if kind == "period-doubling" else "a real multiplier crosses +1"
            event(kind, theta, at, detail)
    if ta["neimark-sacker"] * tb["neimark-sacker"] < 0 and (ta["complex"] or tb["complex"]):
        theta, at = _locate_continuous(chord, lambda c: test_functions(c.ev.monodromy)["neimark-sacker"])
        if test_functions(at.ev.monodromy)["complex"]:
            event("neimark-sacker", theta, at, "a complex pair crosses the unit circle")
    ga, gb = grazing_functions(a.ev.x_min, a.ev.x_max), grazing_functions(b.ev.x_min, b.ev.x_max)
    explained = False
    for name in ga:
        if ga[name] * gb[name] < 0:
            theta, at = _locate_continuous(chord, lambda c, k=name: grazing_functions(c.ev.x_min, c.ev.x_max)[k])
            event("grazing", theta, at, f"{name}: impact type {impact_type(a.ev.x_min, a.ev.x_max)} -> "
                                        f"{impact_type(b.ev.x_min, b.ev.x_max)}")
            explained = True
    if problem.period % 2 == 0:
        half = problem.period // 2
        da = a.ev.points[half] - a.ev.points[0]
        norm_a = float(np.linalg.norm(da))
        if norm_a > 0 and da @ (b.ev.points[half] - b.ev.points[0]) < 0:
            theta, at = _locate_continuous(chord, lambda c: (c.ev.points[half] - c.ev.points[0]) @ da / norm_a)
            if minimal_period(at.ev.points[:-1], problem.period) < problem.period:
                # near the merge the corrector may land on the lower-period orbit, which solves P^n(x) = x
                # too: the merge point is that orbit's period doubling, located on it directly
                try:
                    at, step = _refine_period_doubling(problem, at.u, half)
                except ShootingError:
                    step = None
                event("merge", theta, at, f"the period-{problem.period} orbit merges into a period-{half} orbit "
                                          "(where that orbit doubles its period)",
                      bracket_theta=None if step is None else step / max(abs(chord.direction[2]), 1e-300))
    count_a, count_b = a.ev.contact_changes, b.ev.contact_changes
    if count_a != count_b and not explained and (count_a - count_b) % 2 == 0:
        theta, width, at = _locate_count(chord, count_a)
        event("grazing", theta, at, f"a local extreme of X touches +-1: contact crossings per orbit "
                                    f"{count_a} -> {count_b}", bracket_theta=width)
    return [e for _, e in sorted(found, key=lambda item: item[0])]

"""What continuation adds to the seed study, as typed records (read back from ``study.json``): each label
boundary beside the bifurcation continuation finds there, and the coexisting orbits at the study points.
"""

from __future__ import annotations

from dataclasses import dataclass

from pysim.dynamics.periodic_orbit import PeriodicOrbit

#: Half-width of the window around a boundary in which the orbit is continued, as a share of the sweep's range.
BOUNDARY_WINDOW = 0.01
#: A bifurcation this close to a label boundary explains it (slow convergence next to a bifurcation
#: shifts brute-force labels by about this much).
EXPLAINS = 2e-3


@dataclass(frozen=True)
class BoundaryContinuation:
    """A label-bisection boundary beside what continuation of the orbit on its periodic side finds.

    Attributes
    ----------
    param : str
    bisection : float
        The label-bisection boundary.
    from_label, to_label : str
        Labels below and above it.
    period : int or None
        Period of the continued orbit (None: neither side is periodic).
    side : str
        Which side's orbit was continued (``"below"`` or ``"above"``), or why none.
    kind : str or None
        Nearest period doubling, fold or Neimark-Sacker of that orbit's branch in the window.
    value : float or None
        Its parameter value (located to 1e-9).
    multipliers : list of (float, float)
        Floquet multipliers there.
    grazing : float or None
        Nearest grazing of the branch in the window.
    explains : bool
        The bifurcation lies within :data:`EXPLAINS` of the boundary.
    covered : bool
        The branch reaches the boundary.
    criticality : str
        Of a period doubling: ``supercritical``, ``subcritical`` or ``degenerate`` (from the normal-form
        coefficient, :mod:`pysim.dynamics.continuation.criticality`); ``""`` otherwise.
    """

    param: str
    bisection: float
    from_label: str
    to_label: str
    period: int | None
    side: str
    kind: str | None
    value: float | None
    multipliers: list[tuple[float, float]]
    grazing: float | None
    explains: bool
    covered: bool = True
    criticality: str = ""

    @property
    def distance(self) -> float | None:
        return None if self.value is None else abs(self.value - self.bisection)


@dataclass(frozen=True)
class PointOrbits:
    """Coexisting periodic orbits (stable and unstable) at one study point, sorted by minimal period,
    stable first, then by the Poincaré ``X``."""

    param: str
    value: float
    orbits: list[PeriodicOrbit]


@dataclass(frozen=True)
class ContinuationStudy:
    """What continuation adds to the study: the boundaries explained, the orbits at the study points."""

    boundaries: list[BoundaryContinuation]
    points: list[PointOrbits]
    window: float
    periods: tuple[int, ...]
    wall_time: float

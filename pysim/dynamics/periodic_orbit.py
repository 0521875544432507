"""The one record of a periodic orbit: what shooting refines, continuation follows and the study lists.

A :class:`PeriodicOrbit` is a fixed point of ``P^n``, ``P`` the stroboscopic map, with its model
parameters, its ``n`` Poincaré points, its monodromy ``d P^n / d x`` and the run's counts. Everything a
reader asks of an orbit (multipliers, stability, impact type, minimal period, Floquet exponent) is
derived from those fields, so the record written to ``study.json`` (:func:`pysim.records.to_data`) is
read back (:func:`pysim.records.from_data`) as the same orbit with the same derived values.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pysim.dynamics.impact import impact_type
from pysim.params import GearParams

#: Multipliers this close to the unit circle are neutral (zeta = 0 conserves area: |mu| = 1 there).
NEUTRAL_TOL = 1e-9


def sorted_multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of the monodromy matrix, largest modulus first (complex dtype)."""
    values = np.linalg.eigvals(monodromy).astype(complex)
    return values[np.argsort(-np.abs(values), kind="stable")]


def stability_of(multipliers: np.ndarray) -> str:
    """``"stable"`` (all ``|mu| < 1``), ``"unstable"`` (one ``|mu| > 1``) or ``"neutral"`` (the largest on the circle)."""
    largest = float(np.abs(multipliers).max())
    if abs(largest - 1.0) <= NEUTRAL_TOL:
        return "neutral"
    return "stable" if largest < 1.0 else "unstable"


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """A period-``n`` orbit of the stroboscopic map.

    Attributes
    ----------
    params : GearParams
        Model parameters of the orbit (on a branch: the continued parameter at this point).
    period : int
        ``n``: the orbit is a fixed point of ``P^n`` (its minimal period may divide ``n``;
        see :attr:`minimal_period`).
    points : numpy.ndarray
        ``(n, 2)`` Poincaré points ``x, P(x), ..., P^(n-1)(x)`` at ``tau = 0, T, ...``.
    monodromy : numpy.ndarray
        ``d P^n / d x`` at ``points[0]``.
    x_min, x_max : float
        Exact extremes of ``X`` along the orbit.
    contact_changes, grazings : int
        Crossings of ``X = +-1`` and grazing contacts per orbit.
    residuals : tuple of float
        ``|P^n(x_k) - x_k|`` at every Newton iterate of shooting, the last one at ``points[0]``
        (empty for a continuation point, whose corrector tolerance is the branch's).
    jacobian : str
        Where the monodromy came from: ``"fmu"``, ``"fd"``, or ``"switch"`` (a branch switch's start).
    """

    params: GearParams
    period: int
    points: np.ndarray = field(repr=False)
    monodromy: np.ndarray = field(repr=False)
    x_min: float
    x_max: float
    contact_changes: int
    grazings: int
    residuals: tuple[float, ...] = ()
    jacobian: str = "fmu"

    def __eq__(self, other: object) -> bool:
        """Field by field, arrays by value (a record read back from JSON equals the one written)."""
        if not isinstance(other, PeriodicOrbit):
            return NotImplemented
        return all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
                   for a, b in ((getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self)))

    __hash__ = None  # arrays inside: not hashable

    def value(self, param: str) -> float:
        """The orbit's value of the model parameter ``param`` (on a branch: where along it)."""
        return getattr(self.params, param)

    @property
    def fixed_point(self) -> np.ndarray:
        return self.points[0]

    # the derived values a label check reads several times per orbit are cached (the record is frozen)
    @cached_property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers (eigenvalues of :attr:`monodromy`), largest modulus first."""
        return sorted_multipliers(self.monodromy)

    @cached_property
    def stability(self) -> str:
        """``"stable"``, ``"unstable"`` or ``"neutral"`` (see :func:`stability_of`)."""
        return stability_of(self.multipliers)

    @property
    def stable(self) -> bool:
        """Asymptotically stable: every multiplier inside the unit circle (beyond round-off)."""
        return self.stability == "stable"

    @property
    def impact(self) -> str:
        """Impact type of the orbit (:func:`pysim.dynamics.impact.impact_type`)."""
        return impact_type(self.x_min, self.x_max)

    @property
    def floquet_exponent(self) -> float:
        """``log max|multiplier| / (n T)``: the orbit's largest Lyapunov exponent per unit ``tau``."""
        return math.log(float(np.abs(self.multipliers).max())) / (self.period * self.params.period)

    @cached_property
    def minimal_period(self) -> int:
        """Smallest ``d`` dividing ``n`` with ``P^d(x) = x`` (to 1e-7 of the orbit's size)."""
        size = max(1.0, float(np.ptp(self.points[:, 0])) if self.period > 1 else 1.0)
        for d in range(1, self.period):
            if self.period % d == 0 and np.linalg.norm(self.points[d] - self.points[0]) <= 1e-7 * size:
                return d
        return self.period

    def to_dict(self) -> dict:
        """The orbit for a reader (``pysim orbit --refine --json``, a branch file's start orbits): the fields
        and every derived value, multipliers as ``[re, im]`` pairs. :func:`pysim.records.to_data` gives the
        fields alone, which read back into this record."""
        return {
            "params": self.params.as_dict(),
            "period": self.period,
            "minimal_period": self.minimal_period,
            "points": self.points.tolist(),
            "multipliers": [[m.real, m.imag] for m in self.multipliers],
            "abs_multipliers": np.abs(self.multipliers).tolist(),
            "monodromy": self.monodromy.tolist(),
            "stability": self.stability,
            "floquet_exponent": self.floquet_exponent,
            "impact": self.impact,
            "x_min": self.x_min,
            "x_max": self.x_max,
            "contact_changes": self.contact_changes,
            "grazings": self.grazings,
            "residuals": list(self.residuals),
            "jacobian": self.jacobian,
        }

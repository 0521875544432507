"""The seed study's results as typed records.

:func:`pysim.studies.study.reproduce` computes a :class:`StudyData`, writes it to
``study.json`` (:meth:`StudyData.to_json`) and hands it to
:mod:`pysim.studies.report`; :meth:`StudyData.from_json` reads the file back into the
same types, so the report can be rebuilt, and tested, without recomputing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

from pysim.dynamics.analysis import PointRecord
from pysim.dynamics.hill import UnstableBand
from pysim.params import GearParams
from pysim.records import from_data, to_data
from pysim.seed import IMPACT_WINDOW, SeedRow
from pysim.studies.continuation_records import ContinuationStudy
from pysim.studies.impactmap import IMPACT_ORBIT, Attractor
from pysim.studies.sweep import SweepRow
from pysim.system import GearSystem, OrbitSettings

#: The seed's Table 1 parameters, exact solver.
SEED_SYSTEM = GearSystem()


@dataclass(frozen=True)
class StudyConfig:
    """Resolution of the study (the seed's settings unless ``quick``)."""

    omega_step: float = 0.001
    zeta_step: float = 0.0001
    impact_shape: tuple[int, int] = IMPACT_WINDOW.shape
    orbit: OrbitSettings = field(default_factory=OrbitSettings)
    impact_orbit: OrbitSettings = IMPACT_ORBIT
    reading_omega_step: float = 0.01
    reading_zeta_step: float = 0.001
    probe: bool = True

    @classmethod
    def quick(cls) -> "StudyConfig":
        """Coarse grids and shorter runs: a smoke run of the whole pipeline, not the study."""
        return cls(omega_step=0.02, zeta_step=0.001, impact_shape=(12, 12), reading_omega_step=0.05,
                   reading_zeta_step=0.005, orbit=OrbitSettings(n_transient=500, n_sample=256))

    def system(self, params: GearParams) -> GearSystem:
        """The exact-solver system of a study point (run for :attr:`orbit`, or :attr:`impact_orbit` in an
        impact map)."""
        return replace(SEED_SYSTEM, params=params)


@dataclass(frozen=True)
class ThirdLabel:
    """A label other than the two a bisection separates, found at its midpoint."""

    value: float
    label: str


@dataclass(frozen=True)
class Boundary:
    """Where the label changes from ``from_label`` to ``to_label``, bracketed by ``[lo, hi]``."""

    lo: float
    hi: float
    at: float
    from_label: str
    to_label: str
    third: ThirdLabel | None = None


@dataclass(frozen=True)
class Segment:
    """A run of equal labels along a sweep (``"mixed"``: short runs of several labels)."""

    label: str
    lo: float
    hi: float
    n: int
    labels: tuple[str, ...]


def segment(values: list[float], labels: list[str], min_run: int = 3) -> list[Segment]:
    """Runs of equal labels along a sweep; runs shorter than ``min_run`` merge into 'mixed' segments."""
    runs: list[tuple[str, list[float]]] = []
    for v, lab in zip(values, labels):
        if runs and runs[-1][0] == lab:
            runs[-1][1].append(v)
        else:
            runs.append((lab, [v]))
    merged: list[tuple[str, list[float], set[str]]] = []
    for lab, vals in runs:
        stable = len(vals) >= min_run
        if not stable and merged and merged[-1][0] == "mixed":
            merged[-1][1].extend(vals)
            merged[-1][2].add(lab)
        else:
            merged.append((lab if stable else "mixed", list(vals), {lab}))
    return [Segment(lab, vals[0], vals[-1], len(vals), tuple(sorted(labs))) for lab, vals, labs in merged]


@dataclass(frozen=True)
class SweepStudy:
    """One sweep of the study with its segments and bisected boundaries."""

    param: str
    rows: list[SweepRow]
    segments: list[Segment]
    boundaries: list[Boundary]
    tolerance: float
    complete: bool


@dataclass(frozen=True)
class StudyPoint:
    """One of the seed's study points with both solvers."""

    param: str
    value: float
    exact: PointRecord
    cvode: PointRecord


@dataclass(frozen=True)
class ImpactSummary:
    """An impact map reduced to what the report shows."""

    percentages: dict[str, float]
    attractors: list[Attractor]
    shape: tuple[int, int]
    complete: bool = True


@dataclass(frozen=True)
class Reading:
    """An alternative reading of the seed's model on the coarse grids."""

    name: str
    text: str
    change: dict[str, float]
    meaning: str
    omega: list[SweepRow]
    zeta: list[SweepRow]


@dataclass(frozen=True)
class ClosestReading:
    """The reading closest to the seed, rerun at the study's resolution."""

    name: str
    text: str
    meaning: str
    change: dict[str, float]
    score: float
    scores: dict[str, float]
    omega: SweepStudy
    zeta: SweepStudy
    impact: ImpactSummary


@dataclass(frozen=True)
class Phase:
    """Wall time of one part of the run; ``seed_study`` marks the parts that are the seed's studies."""

    name: str
    seconds: float
    seed_study: bool


@dataclass(frozen=True)
class StudyData:
    """Everything :func:`pysim.studies.study.reproduce` computed."""

    config: StudyConfig
    quick: bool
    jobs: int
    omega: SweepStudy
    zeta: SweepStudy
    impact: ImpactSummary
    points: list[StudyPoint]
    readings: list[Reading]
    closest: ClosestReading | None
    seed_tables: dict[str, list[SeedRow]]
    timings: list[Phase]
    wall_time: float
    continuation: ContinuationStudy | None = None
    #: Omega bands (Table 2's zeta) where the large-amplitude motion is parametrically unstable.
    hill_bands: list[UnstableBand] | None = None
    #: The mesh stiffness from the gear geometry and the dynamics with it (Markdown sections, issue 16).
    stiffness_sections: list[str] = field(default_factory=list)

    @property
    def study_time(self) -> float:
        """Seconds spent on the seed's studies (Tables 2-4, the study points)."""
        return sum(p.seconds for p in self.timings if p.seed_study)

    def to_json(self, path: Path, provenance: dict | None = None) -> Path:
        """Write ``study.json`` (with the derived ``study_time`` for readers such as the benchmark, and the
        ``provenance`` record of :func:`pysim.runs.provenance.provenance` when given)."""
        extra = {"study_time": self.study_time} | ({"provenance": provenance} if provenance is not None else {})
        path.write_text(json.dumps({**to_data(self), **extra}, indent=1))
        return path

    @classmethod
    def from_json(cls, path: Path) -> "StudyData":
        """Read a file written by :meth:`to_json` back into the same types.

        Raises
        ------
        ValueError
            One line naming the file and the first field that is not as this pysim writes it (e.g. a
            ``study.json`` from before the one orbit record, whose orbits lack ``points`` and ``monodromy``).
        """
        data = json.loads(path.read_text())
        data.pop("study_time", None)
        data.pop("provenance", None)
        try:
            return from_data(cls, data)
        except (TypeError, KeyError) as exc:
            raise ValueError(f"{path} is not a study.json this pysim can read ({exc}); rerun `pysim reproduce` "
                             "to write it again") from None

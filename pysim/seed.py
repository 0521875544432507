"""The seed study's claims (shared/seeds/000_2388099c6c0cf04b.txt), as data.

These are the rows to compare against, never targets: the reproduction
reports where the literal model agrees and where it does not.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SeedRow:
    """One row of a seed table: motion claimed on an interval of a parameter."""

    lo: float
    hi: float
    motion: str            # as the seed writes it
    accepted: tuple        # labels counted as agreeing
    note: str = ""


#: Table 2: motion types vs Omega at zeta = 0.02.
TABLE2 = (
    SeedRow(0.7, 0.799, "Period-1", ("P1",)),
    SeedRow(0.799, 0.865, "Period-2", ("P2",)),
    SeedRow(0.865, 1.028, "Period-4", ("P4",)),
    SeedRow(1.028, 1.191, "Period-2 (again)", ("P2",)),
    SeedRow(1.191, 1.459, "Mixed (P3, P6, chaos)", ("P3", "P6", "chaos"),
            "period-3 at 1.3, period-6 at 1.442, chaos at 1.219"),
    SeedRow(1.459, 1.555, "Period-2", ("P2",)),
    SeedRow(1.555, 1.7, "Period-1", ("P1",)),
)

#: Seed's interior boundaries of Table 2.
TABLE2_BOUNDARIES = (0.799, 0.865, 1.028, 1.191, 1.459, 1.555)

#: Table 3: motion types vs zeta at Omega = 0.7.
TABLE3 = (
    SeedRow(0.0, 0.00275, "Chaos", ("chaos",)),
    SeedRow(0.00275, 0.0165, "Period-3", ("P3",)),
    SeedRow(0.0165, 0.025, "Period-1", ("P1",)),
)
TABLE3_BOUNDARIES = (0.00275, 0.0165)

#: Table 4: impact-state percentages at Omega = 0.7, zeta = 0.02 (100 x 100 grid on [-2,2] x [-2,1]).
TABLE4 = {"III": 45.0, "II": 55.0, "I": 0.0}

#: Points the seed singles out, with the motion it reports there.
STUDY_POINTS = (
    ("Omega", 0.9, "Period-4", ("P4",)),
    ("Omega", 1.219, "Chaos", ("chaos",)),
    ("Omega", 1.3, "Period-3", ("P3",)),
    ("Omega", 1.442, "Period-6", ("P6",)),
    ("zeta", 0.0, "Chaos", ("chaos",)),
    ("zeta", 0.01, "Period-3", ("P3",)),
)

"""`make bench`'s instruction counts (pysim.studies.bench.instruction_counts): the callgrind probe runs
and counts per period.

Oracle: on an attractor the count grows linearly with the periods run, so the increments over two equal
further stretches agree; the per-period figure is that increment.
"""

from __future__ import annotations

from pysim.studies import bench


def test_instruction_counts_are_per_period_on_the_attractor(monkeypatch):
    monkeypatch.setattr(bench, "CALLGRIND_PERIODS", (300, 600))
    counts = bench.instruction_counts()
    assert set(counts) == {name for name, _, _ in bench.BENCH_ORBITS}
    for name, params, start in bench.BENCH_ORBITS:
        per_period = counts[name]["now"]
        assert 1_000 < per_period < 100_000
        further = (bench._callgrind_count(params, start, 900) - counts[name]["counts"]["600"]) / 300
        assert abs(further / per_period - 1) < 0.02, (name, per_period, further)

"""The report is built from the study's data, row by row, beside the seed's rows."""

import re

import numpy as np
import pytest

from pysim.report import build_report, row_agreement, rows_in
from pysim.seed import TABLE2, TABLE3
from pysim.study import grid, segment


def _sweep(param, values, label_of):
    rows = [{"value": float(v), "label": label_of(v), "direction": "zero", "lle": -0.02, "sensitive": "False"}
            for v in values]
    labels = [r["label"] for r in rows]
    return {"param": param, "rows": rows, "segments": segment([r["value"] for r in rows], labels),
            "boundaries": [{"at": 0.8, "lo": 0.7999, "hi": 0.8001, "from": "P1", "to": "P2", "third": None}],
            "tolerance": 1e-4}


def _data(omega_label, zeta_label, percentages):
    return {
        "config": {"orbit": {"n_transient": 10, "n_sample": 20}, "omega_step": 0.01, "zeta_step": 0.001,
                   "reading_omega_step": 0.05, "reading_zeta_step": 0.005},
        "jobs": 1,
        "wall_time": 1.0,
        "timings": {"x": 1.0},
        "omega": _sweep("Omega", grid(0.7, 1.7, 0.01), omega_label),
        "zeta": _sweep("zeta", grid(0.0, 0.025, 0.001), zeta_label),
        "impact": {"percentages": percentages, "attractors": [], "shape": [4, 4]},
        "points": [],
        "readings": [],
    }


def _row_line(text, interval):
    return next(line for line in text.splitlines() if line.startswith(f"| {interval} |"))


def test_rows_follow_the_data_not_fixed_text():
    all_p1 = _data(lambda v: "P1", lambda z: "P3", {"III": 45.0, "II": 55.0, "I": 0.0, "no-contact": 0.0})
    all_p2 = _data(lambda v: "P2", lambda z: "chaos", {"III": 10.0, "II": 90.0, "I": 0.0, "no-contact": 0.0})
    one, two = build_report(all_p1), build_report(all_p2)
    # the seed's first row of Table 2 (Period-1) beside the computed labels
    assert "agrees" in _row_line(one, "0.7 – 0.799") and "P1 100%" in _row_line(one, "0.7 – 0.799")
    assert "differs" in _row_line(two, "0.7 – 0.799") and "P2 100%" in _row_line(two, "0.7 – 0.799")
    # Table 3's middle row is Period-3
    assert "agrees" in _row_line(one, "0.00275 – 0.0165")
    assert "differs" in _row_line(two, "0.00275 – 0.0165")
    # Table 4 percentages come from the data
    assert re.search(r"Double-sided \(Type III\) \| ~45% \| 45\.0% \| \+0\.0 pp \| \*\*agrees", one)
    assert re.search(r"Double-sided \(Type III\) \| ~45% \| 10\.0% \| -35\.0 pp \| \*\*differs", two)
    # every seed row appears
    for seed in TABLE2 + TABLE3:
        assert f"| {seed.lo:g} – {seed.hi:g} |" in one


def test_row_agreement_counts_grid_points_in_the_interval():
    rows = [{"value": v, "label": "P2" if v < 0.85 else "P4", "sensitive": "True" if v == 0.81 else "False"}
            for v in np.round(np.arange(0.80, 0.87, 0.01), 2)]
    inside = rows_in(rows, TABLE2[1].lo, TABLE2[1].hi, last=False)
    assert [r["value"] for r in inside] == [0.80, 0.81, 0.82, 0.83, 0.84, 0.85, 0.86]
    result = row_agreement(TABLE2[1], inside)
    assert result["fraction"] == pytest.approx(5 / 7)
    assert result["verdict"] == "partly"
    assert result["sensitive"] == 1


def test_segments_merge_short_runs_into_mixed_stretches():
    values = list(range(12))
    labels = ["P1"] * 4 + ["chaos", "P3", "chaos"] + ["P2"] * 5
    segs = segment(values, labels)
    assert [(s["label"], s["lo"], s["hi"]) for s in segs] == [("P1", 0, 3), ("mixed", 4, 6), ("P2", 7, 11)]
    assert segs[1]["labels"] == ["P3", "chaos"]

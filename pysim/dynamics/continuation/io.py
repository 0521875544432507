"""Branches as rows (CSV), records (JSON) and files.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from pysim.dynamics.continuation.branch import Branch
from pysim.dynamics.continuation.cascade import doubling_sides
from pysim.dynamics.continuation.events import Event
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.records import CSV_COMMENT, csv_lines


def branch_rows(branches: list[Branch]) -> list[dict]:
    """Flat rows (one per branch point and per event) for CSV; period-doubling rows carry their criticality
    (:data:`CSV_FIELDS`)."""
    sides = doubling_sides(branches)
    rows = []
    for k, branch in enumerate(branches):
        events_at = {}
        for j, e in enumerate(branch.events):
            events_at.setdefault(e.index, []).append((j, e))
        for i, p in enumerate(branch.points):
            for j, e in events_at.get(i, []):
                rows.append(_row(k, branch, e.point, e.kind, e.value, e, sides.get((k, j), "")))
            rows.append(_row(k, branch, p, "", p.value(branch.param)))
    return rows


def _row(k: int, branch: Branch, p: PeriodicOrbit, kind: str, value: float, event: Event | None = None,
         side: str = "") -> dict:
    m = p.multipliers
    doubling = event is not None and event.kind == "period-doubling"
    return {"branch": k, "param": branch.param, "value": value, "period": branch.period, "event": kind,
            "X": float(p.points[0, 0]), "V": float(p.points[0, 1]),
            "mu1_re": m[0].real, "mu1_im": m[0].imag, "mu2_re": m[1].real, "mu2_im": m[1].imag,
            "abs_mu_max": float(np.abs(m).max()), "stability": p.stability, "impact": p.impact,
            "x_min": p.x_min, "x_max": p.x_max, "contact_changes": p.contact_changes,
            "criticality": event.criticality if doubling else "",
            "nf_coefficient": event.coefficient if doubling else "",
            "nf_coefficient_check": event.coefficient_check if doubling else "",
            "criticality_branch": side}


#: Columns of ``branches.csv``. On period-doubling rows: ``criticality`` (super-/subcritical/degenerate, from
#: the sign of the normal-form coefficient ``nf_coefficient``, ``kappa`` of ``P^{2n}``), ``nf_coefficient_check``
#: (the same from map values only) and ``criticality_branch`` (from the side the followed doubled branch lies
#: on; empty when none was followed); empty on the other rows.
CSV_FIELDS = ("branch", "param", "value", "period", "event", "X", "V", "mu1_re", "mu1_im", "mu2_re", "mu2_im",
              "abs_mu_max", "stability", "impact", "x_min", "x_max", "contact_changes", "criticality",
              "nf_coefficient", "nf_coefficient_check", "criticality_branch")


def point_record(p: PeriodicOrbit, param: str) -> dict:
    """A branch point as ``branches.json`` holds it: where on the branch, the orbit and what it is."""
    return {"value": p.value(param), "points": p.points.tolist(), "multipliers": [[m.real, m.imag] for m in p.multipliers],
            "stability": p.stability, "impact": p.impact, "x_min": p.x_min, "x_max": p.x_max,
            "contact_changes": p.contact_changes}


def event_record(e: Event, param: str) -> dict:
    record = {"kind": e.kind, "value": e.value, "bracket": e.bracket, "index": e.index, "detail": e.detail,
              "orbit": point_record(e.point, param)}
    if e.kind == "period-doubling":
        record.update(criticality=e.criticality, nf_coefficient=e.coefficient,
                      nf_coefficient_check=e.coefficient_check)
    return record


def branches_record(branches: list[Branch]) -> list[dict]:
    """JSON-ready list of branches (points, multipliers, stability, events)."""
    return [{"param": b.param, "period": b.period, "origin": b.origin, "end": b.end, "wall_time": b.wall_time,
             "stops": [s.name for s in b.stops], "takes_slot": b.takes_slot,
             "born_at": None if b.born_at is None else b.born_at.value,
             "points": [point_record(p, b.param) for p in b.points],
             "events": [event_record(e, b.param) for e in b.events]}
            for b in branches]


def write_branches(branches: list[Branch], out_dir, meta: dict | None = None, header: list[str] = ()) -> tuple:
    """Write ``branches.csv`` and ``branches.json`` into ``out_dir``; return their paths.

    ``header``: comment lines (each starting with :data:`CSV_COMMENT`) written above the CSV's column header,
    e.g. the provenance; :func:`read_branch_rows` skips them.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = out / "branches.csv", out / "branches.json"
    if any(not line.startswith(CSV_COMMENT) or "\n" in line for line in header):
        raise ValueError(f"CSV header lines must be single lines starting with {CSV_COMMENT!r}")
    with open(csv_path, "w", newline="") as f:
        for line in header:
            f.write(line + "\n")
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        writer.writeheader()
        writer.writerows(branch_rows(branches))
    json_path.write_text(json.dumps({"meta": meta or {}, "branches": branches_record(branches)}, indent=1))
    return csv_path, json_path


def read_branch_rows(path) -> list[dict]:
    """The rows of a ``branches.csv`` (strings, as :class:`csv.DictReader` gives them), comment lines skipped."""
    with open(path, newline="") as f:
        return list(csv.DictReader(csv_lines(f)))

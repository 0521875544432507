"""Curves as CSV rows and JSON records (``curves.csv``, ``curves.json``)."""

from __future__ import annotations

from pysim.dynamics.curves.follow import Codim2Point, Curve
from pysim.dynamics.periodic_orbit import PeriodicOrbit

#: Columns of ``curves.csv``: one row per curve point and per codimension-two point (``codim2`` names it).
CSV_FIELDS = ("curve", "kind", "period", "grazing", "param1", "value1", "param2", "value2", "codim2", "X", "V",
              "mu1_re", "mu1_im", "mu2_re", "mu2_im", "stability", "impact", "x_min", "x_max")


def _orbit_cells(p: PeriodicOrbit) -> dict:
    m = p.multipliers
    return {"X": float(p.points[0, 0]), "V": float(p.points[0, 1]), "mu1_re": m[0].real, "mu1_im": m[0].imag,
            "mu2_re": m[1].real, "mu2_im": m[1].imag, "stability": p.stability, "impact": p.impact,
            "x_min": p.x_min, "x_max": p.x_max}


def curve_rows(curves: list[Curve]) -> list[dict]:
    """Flat rows, curve by curve in arclength order, each codimension-two point before the point it precedes."""
    rows = []
    for k, curve in enumerate(curves):
        spec = curve.spec
        head = {"curve": k, "kind": spec.kind, "period": spec.period, "grazing": spec.grazing or "",
                "param1": spec.params[0], "param2": spec.params[1]}
        at: dict[int, list[Codim2Point]] = {}
        for c in curve.codim2:
            at.setdefault(c.index, []).append(c)
        for i, p in enumerate(curve.points):
            for c in at.get(i, []):
                rows.append({**head, "value1": c.values[0], "value2": c.values[1], "codim2": c.kind,
                             **_orbit_cells(c.orbit)})
            rows.append({**head, "value1": p.value(spec.params[0]), "value2": p.value(spec.params[1]), "codim2": "",
                         **_orbit_cells(p)})
    return rows


def _point(p: PeriodicOrbit, params: tuple[str, str]) -> dict:
    return {"values": [p.value(params[0]), p.value(params[1])], "points": p.points.tolist(),
            "multipliers": [[m.real, m.imag] for m in p.multipliers], "stability": p.stability,
            "impact": p.impact, "x_min": p.x_min, "x_max": p.x_max}


def curves_record(curves: list[Curve]) -> list[dict]:
    """JSON-ready curves: spec, origin, why each end stopped, points and codimension-two points."""
    return [{"kind": c.spec.kind, "period": c.spec.period, "params": list(c.spec.params),
             "grazing": c.spec.grazing, "origin": c.origin, "stops": [s.value for s in c.stops],
             "points": [_point(p, c.spec.params) for p in c.points],
             "codim2": [{"kind": z.kind, "values": list(z.values), "index": z.index, "bracket": z.bracket,
                         "orbit": _point(z.orbit, c.spec.params)} for z in c.codim2]}
            for c in curves]

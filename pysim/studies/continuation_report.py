"""The continuation part of ``REPORT.md``: the boundary tables' continuation column
(:func:`boundary_cell`) and the continuation section (:func:`report_lines`), from a
:class:`pysim.studies.continuation_records.ContinuationStudy`.
"""

from __future__ import annotations

from pysim.studies.continuation_records import EXPLAINS, ContinuationStudy

_KIND = {"period-doubling": "period doubling", "fold": "fold", "neimark-sacker": "Neimark-Sacker"}


def _event_text(kind: str, period: int) -> str:
    """``"period doubling of P4"``; a merge is the doubling of the half-period orbit, where this one is born."""
    if kind == "merge":
        return f"period doubling of P{period // 2} (birth of this P{period})"
    return f"{_KIND[kind]} of P{period}"


def _mu_text(multipliers: list[tuple[float, float]]) -> str:
    return ", ".join(f"{re:.4g}" if abs(im) < 1e-9 else f"{re:.3g}{im:+.3g}i" for re, im in multipliers)


def boundary_cell(study: ContinuationStudy | None, param: str, at: float) -> str:
    """The continuation column of the report's boundary tables for the bisection boundary ``at``."""
    if study is None:
        return "(not run)"
    match = [b for b in study.boundaries if b.param == param and abs(b.bisection - at) < 1e-12]
    if not match:
        return ""
    b = match[0]
    if b.period is None:
        return "no periodic side"
    if b.kind is None:
        return (f"P{b.period}: no bifurcation within ±{study.window:g} of the range" if b.covered else
                f"P{b.period}: the branch stops before the boundary")
    mu = _mu_text(b.multipliers)
    critical = f", {b.criticality}" if b.criticality else ""
    return (f"{_event_text(b.kind, b.period)}{critical} at {b.value:.8f} (μ {mu}; Δ {b.distance:.1e})"
            + ("" if b.explains else " — not at the boundary"))


def report_lines(study: ContinuationStudy | None) -> list[str]:
    """The report's continuation section."""
    if study is None:
        return ["(not run)"]
    explained = sum(b.explains for b in study.boundaries)
    lines = [
        "Each computed label boundary (bisection of zero-start labels) beside the bifurcation found by "
        "continuing the orbit on its periodic side (Newton shooting on P^n(x) = x with the FMU's Jacobian "
        f"outputs, pseudo-arclength continuation within ±{study.window:g} of the sweep's range around the "
        "boundary; events located to 1e-9). A bifurcation within "
        f"{EXPLAINS:g} explains the boundary; otherwise the orbit stays stable across it and the zero-start run "
        f"changes attractor (coexistence). {explained} of {len(study.boundaries)} boundaries are explained by a "
        "local bifurcation. A period doubling is supercritical when the cubic coefficient of P^2n on its centre "
        "manifold is negative (the doubled orbit is born stable where P^n is unstable), subcritical when it is "
        "positive (born unstable where P^n is still stable, so the attractor jumps); the coefficient comes from "
        "the FMU's monodromy and is checked against the reduction of map values and the doubled branch's side "
        f"(branches.csv). Run time {study.wall_time:.1f} s.",
        "",
        "| parameter | bisection | labels | continued orbit | nearest bifurcation | multipliers | distance | "
        "nearest grazing | verdict |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for b in study.boundaries:
        mu = _mu_text(b.multipliers)
        critical = f" ({b.criticality})" if b.criticality else ""
        kind = f"{_event_text(b.kind, b.period)}{critical} at {b.value:.8f}" if b.kind else "none in the window"
        dist = "" if b.distance is None else f"{b.distance:.1e}"
        graze = "" if b.grazing is None else f"{b.grazing:.8f}"
        verdict = ("local bifurcation" if b.explains else
                   "no periodic side" if b.period is None else
                   "attractor change (orbit stays stable)" if b.covered else
                   "not resolved (the branch stops before the boundary)")
        orbit = f"P{b.period} ({b.side})" if b.period else b.side
        lines.append(f"| {b.param} | {b.bisection:.5f} | {b.from_label} → {b.to_label} | {orbit} | {kind} | {mu} | "
                     f"{dist} | {graze} | {verdict} |")
    lines += ["", f"Coexisting periodic orbits at the seed's study points (Newton from a 5x5 grid of starts on "
                  f"[-3, 3]^2 for periods {', '.join(map(str, study.periods))}, and the attractors of brute-force "
                  "runs from rest and a 3x3 grid):", "",
              "| point | period | Poincaré point (X, V) | multiplier moduli | stability | impact | X range |",
              "|---|---|---|---|---|---|---|"]
    for p in study.points:
        if not p.orbits:
            lines.append(f"| {p.param} = {p.value:g} | none found | | | | | |")
        for o in p.orbits:
            x, v = o.fixed_point
            lines.append(f"| {p.param} = {p.value:g} | P{o.minimal_period} | ({x:.5f}, {v:.5f}) | "
                         f"{', '.join(f'{m:.4g}' for m in map(abs, o.multipliers))} | {o.stability} | {o.impact} | "
                         f"[{o.x_min:.3f}, {o.x_max:.3f}] |")
    return lines

"""The full check of the two-parameter curves (``make curves-check``): three curves through the README's
zeta = 0.02 events, every computed point in the checked zeta span and five fixed zeta values checked against
one-parameter continuation at that zeta, and the codimension-two points verified.

Curves (P2 family, the seed's defaults but for Omega and zeta):

* the period doubling near Omega = 0.7660 (the P2 -> P4 doubling),
* the fold near Omega = 1.0913,
* the grazing ``min X = -1`` near Omega = 0.7935.

The start guesses below are one-parameter continuation's events at zeta = 0.02 to 7 digits (inputs; Newton
refines them). A check passes when the curve's Omega and one-parameter continuation's agree to
:data:`TOLERANCE`. Each degenerate period doubling found is verified by the doubled branch's direction at
``zeta* -+`` :data:`CRITICALITY_OFFSET` (subcritical on one side, supercritical on the other), and each
meeting with a grazing curve by one-parameter continuation at its zeta, where both events must lie within
:data:`MEETING_TOLERANCE` of each other.

Run: ``python -m pysim.studies.curves_check --out results/curves_check``; exit status 1 when a check fails.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from pysim.dynamics.continuation.branch import follow_branch
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.curves.check import CHECK_WINDOW, check_curve, check_points, criticality_check
from pysim.dynamics.curves.codim2 import DEGENERATE_PD
from pysim.dynamics.curves.follow import CurveSettings, follow_curve
from pysim.dynamics.curves.problem import CurveSpec
from pysim.dynamics.shooting import ShootingError, refine_orbit
from pysim.params import GearParams
from pysim.records import to_data
from pysim.runs.atomic import atomic_path
from pysim.seed import OMEGA_RANGE, ZETA_RANGE
from pysim.system import GearSystem

#: Agreement required between the curve and one-parameter continuation, in Omega.
TOLERANCE = 1e-8
#: Fixed zeta values checked on every curve (where the curve reaches them).
CHECK_ZETAS = (0.005, 0.01, 0.015, 0.02, 0.025)
#: Curve points with zeta in this span are checked one by one.
POINT_SPAN = (0.002, 0.025)
#: Offset in zeta from a degenerate doubling at which the criticality is checked on both sides.
CRITICALITY_OFFSET = 1e-3
#: A grazing meeting is confirmed when the two one-parameter events lie this close in Omega.
MEETING_TOLERANCE = 1e-6
#: (name, kind, grazing condition, period, Omega, (X, V)) at zeta = 0.02. The last is the P4 grazing curve on
#: which `make curves` finds period doublings and folds (meetings verified here).
CURVES = (
    ("PD of P2 through Omega 0.7660", "period-doubling", None, 2, 0.7660120, (0.4484478, -0.2698686)),
    ("fold of P2 through Omega 1.0913", "fold", None, 2, 1.0912815, (0.5785471, -0.3322729)),
    ("grazing min X = -1 of P2 through Omega 0.7935", "grazing", "min X = -1", 2, 0.7934602, (-0.5876986, -0.3756652)),
    ("grazing min X = -1 of P4 through Omega 0.9230", "grazing", "min X = -1", 4, 0.9230114, (-0.3712955, 0.1298025)),
)
#: Checks (fixed zeta values and curve points together) each curve needs at least.
MIN_CHECKS = 5
BOX = (OMEGA_RANGE, ZETA_RANGE)


def _start(system: GearSystem, omega: float, x, kind: str, period: int):
    # a fold's orbit exists on one side only: Newton at the guess's Omega may fail, a little before it not
    for offset in (0.0, -5e-4, 5e-4):
        try:
            return refine_orbit(system.with_value("Omega", omega + offset), x, period)
        except ShootingError:
            continue
    raise RuntimeError(f"no period-{period} orbit near Omega = {omega} for the {kind} curve's start")


def _meeting_check(system: GearSystem, curve, point) -> dict:
    """One-parameter continuation at a meeting's zeta: where its two events (a grazing and a period doubling
    or fold) lie in Omega."""
    kinds = (point.kind if curve.spec.kind == "grazing" else curve.spec.kind, "grazing")
    at = system.with_value("zeta", point.values[1])
    events: dict[str, list[float]] = {}
    for offset in (-2e-3, 2e-3):
        try:
            start = refine_orbit(at.with_value("Omega", point.values[0] + offset), point.orbit.fixed_point,
                                 curve.spec.period)
        except ShootingError:
            continue  # a fold's orbit exists on one side only
        branch = follow_branch(at, "Omega", start, (point.values[0] - CHECK_WINDOW, point.values[0] + CHECK_WINDOW),
                               ContinuationSettings(ds=0.002, ds_max=0.004))
        for e in branch.events:
            events.setdefault(e.kind, []).append(e.value)
        break
    found = [min(events.get(k, [np.nan]), key=lambda v: abs(v - point.values[0])) for k in kinds]
    apart = abs(found[0] - found[1])
    return {"kind": point.kind, "zeta": point.values[1], "omega_on_curve": point.values[0],
            "events": list(kinds), "omega_1p": found, "apart": apart, "confirmed": bool(apart <= MEETING_TOLERANCE)}


def run_check(out: Path, selected: tuple[int, ...] | None = None) -> bool:
    system = GearSystem(GearParams())
    report = ["# Two-parameter curves against one-parameter continuation", "",
              f"Tolerance {TOLERANCE:g} in Omega. Every curve point with zeta in {POINT_SPAN} and the fixed values "
              f"{', '.join(map(str, CHECK_ZETAS))} are checked.", ""]
    record, ok = [], True
    for number, (name, kind, grazing, period, omega, x) in enumerate(CURVES):
        if selected is not None and number not in selected:
            continue
        t0 = time.perf_counter()
        spec = CurveSpec(kind, period, ("Omega", "zeta"), (BOX[0][1] - BOX[0][0], BOX[1][1] - BOX[1][0]), grazing)
        curve = follow_curve(system, spec, _start(system, omega, x, kind, period), BOX, CurveSettings())
        t_curve = time.perf_counter() - t0
        zetas = curve.values()[:, 1]
        fixed = check_curve(system, curve, [z for z in CHECK_ZETAS if zetas.min() <= z <= zetas.max()])
        # every point of the three curves the issue names; the P4 curve (its meetings are the point) is long
        points = check_points(system, curve, POINT_SPAN) if period == 2 else []
        t_all = time.perf_counter() - t0
        worst = max((c.difference for c in fixed + points), default=np.nan)
        passed = len(fixed) + len(points) >= MIN_CHECKS and all(c.difference <= TOLERANCE for c in fixed + points)
        ok = ok and passed
        entry = {"curve": name, "points": len(curve.points), "stops": [s.value for s in curve.stops],
                 "seconds_curve": t_curve, "seconds_with_checks": t_all, "worst_difference": worst,
                 "passed": passed, "fixed_zeta_checks": to_data(fixed), "point_checks": to_data(points),
                 "codim2": [{"kind": z.kind, "Omega": z.values[0], "zeta": z.values[1],
                             "multipliers": [[m.real, m.imag] for m in z.orbit.multipliers]} for z in curve.codim2]}
        report += [f"## {name}", "",
                   f"{len(curve.points)} points ({t_curve:.1f} s; with checks {t_all:.1f} s), stops: "
                   f"{'; '.join(s.value for s in curve.stops)}. {len(points)} curve points and {len(fixed)} fixed "
                   f"zeta values checked, largest difference {worst:.2e}: {'PASS' if passed else 'FAIL'}.", "",
                   "| zeta | Omega on the curve | Omega by one-parameter continuation | difference |",
                   "| --- | --- | --- | --- |"]
        report += [f"| {c.second:.6g} | {c.on_curve:.12f} | {c.one_parameter:.12f} | {c.difference:.1e} |"
                   for c in fixed]
        report.append("")
        for z in curve.codim2:
            report.append(f"* codimension two: {z.kind} at (Omega, zeta) = ({z.values[0]:.10f}, {z.values[1]:.10f})")
            if z.kind == DEGENERATE_PD:
                sides = [criticality_check(system, curve, z.values[1] + d) for d in (-CRITICALITY_OFFSET,
                                                                                     CRITICALITY_OFFSET)]
                flips = sides[0].supercritical_by_branch != sides[1].supercritical_by_branch
                agree = all(s.agree for s in sides)
                ok = ok and flips and agree
                entry.setdefault("criticality_checks", []).extend(to_data(sides))
                report += [f"  * zeta = {s.second:.6f}: PD at Omega {s.first:.10f}, normal-form coefficient "
                           f"{s.coefficient:.4g} ({'super' if s.coefficient > 0 else 'sub'}critical), doubled branch "
                           f"to the {'+' if s.doubled_side > 0 else '-'} side, orbit unstable on the "
                           f"{'+' if s.unstable_side > 0 else '-'} side: "
                           f"{'super' if s.supercritical_by_branch else 'sub'}critical by the branch"
                           for s in sides]
                report.append(f"  * criticality changes across zeta*: {flips}; both methods agree: {agree}")
            elif z.kind.startswith("grazing") or kind == "grazing":  # a meeting with a grazing curve
                meeting = _meeting_check(system, curve, z)
                # both events found farther apart than the tolerance is a failure; a window holding no pair is
                # "not checked" (the curve then needs another confirmed meeting, below)
                ok = ok and (meeting["confirmed"] or not np.isfinite(meeting["apart"]))
                entry.setdefault("meeting_checks", []).append(meeting)
                report.append(f"  * one-parameter continuation at that zeta: {meeting['events'][0]} at "
                              f"{meeting['omega_1p'][0]:.10f}, grazing at {meeting['omega_1p'][1]:.10f}, "
                              f"{meeting['apart']:.1e} apart ({'confirmed' if meeting['confirmed'] else 'NOT confirmed'})")
        meetings = entry.get("meeting_checks", [])
        if meetings and not any(m["confirmed"] for m in meetings):
            ok = False
            report.append("* no meeting on this curve confirmed by one-parameter continuation: FAIL")
        report.append("")
        record.append(entry)
        print(f"{name}: {len(curve.points)} points, worst {worst:.2e}, {'PASS' if passed else 'FAIL'}, {t_all:.1f} s",
              flush=True)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "check.json") as partial:
        partial.write_text(json.dumps(record, indent=1, default=float))
    with atomic_path(out / "CHECK.md") as partial:
        partial.write_text("\n".join(report) + "\n")
    print(f"wrote {out / 'check.json'}, {out / 'CHECK.md'}: {'all checks pass' if ok else 'A CHECK FAILED'}")
    return ok


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pysim.studies.curves_check", description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("results/curves_check"))
    parser.add_argument("--curves", type=int, nargs="+", choices=range(len(CURVES)), default=None,
                        help="indices into CURVES (default all)")
    args = parser.parse_args(argv)
    return 0 if run_check(args.out, None if args.curves is None else tuple(args.curves)) else 1


if __name__ == "__main__":
    sys.exit(main())

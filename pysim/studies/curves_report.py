"""Which chart boundaries the bifurcation curves explain: the report section of ``make curves``.

A chart boundary is a pair of neighbouring cells (along x or along y) with different motion labels. It is
explained by a curve when the curve passes between or through the two cells: within one cell of the
boundary's midpoint, distances measured in cells (each axis divided by its cell size). A boundary no curve
explains is where the zero-start run changes attractor without a bifurcation of these families' orbits: an
attractor crisis, a change of basin (the start at rest falls into another attractor's basin), a
bifurcation of a family not continued (period >= 5, or a grazing of a local extreme), or a label of the
brute-force classifier (chaos / unresolved / transient) that no orbit's curve bounds.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pysim.dynamics.curves.follow import Curve
from pysim.plots.chart import motion_labels

#: A boundary within this many cells of a curve is explained by it.
EXPLAINS_WITHIN = 1.0


@dataclass(frozen=True)
class Boundary:
    """Two neighbouring cells with different labels: the midpoint and the two labels (sorted)."""

    x: float
    y: float
    labels: tuple[str, str]


def chart_boundaries(ds: xr.Dataset) -> tuple[list[Boundary], tuple[float, float]]:
    """Every boundary of the chart's motion labels, and the cell sizes ``(dx, dy)``."""
    y_name, x_name = ds["motion"].dims
    xs, ys = ds[x_name].values, ds[y_name].values
    labels = motion_labels(ds)
    found = []
    for i in range(len(ys)):
        for j in range(len(xs)):
            here = labels[i, j]
            if not here:
                continue
            for di, dj in ((0, 1), (1, 0)):
                ii, jj = i + di, j + dj
                if ii < len(ys) and jj < len(xs) and labels[ii, jj] and labels[ii, jj] != here:
                    found.append(Boundary(0.5 * (xs[j] + xs[jj]), 0.5 * (ys[i] + ys[ii]),
                                          tuple(sorted((here, labels[ii, jj])))))
    return found, (float(np.diff(xs).mean()), float(np.diff(ys).mean()))


def _distance(curve: Curve, point: np.ndarray, cell: np.ndarray) -> float:
    line = curve.values() / cell
    if len(line) == 1:
        return float(np.linalg.norm(line[0] - point))
    a, b = line[:-1], line[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(a + t[:, None] * d - point, axis=1).min())


def curve_name(k: int, curve: Curve) -> str:
    """``"#k PD of P2"``-style short name of curve ``k`` (the index in ``curves.json``)."""
    short = {"period-doubling": "PD", "fold": "fold", "grazing": "grazing"}[curve.spec.kind]
    extra = f" ({curve.spec.grazing})" if curve.spec.grazing else ""
    return f"#{k} {short}{extra} of P{curve.spec.period}"


def explained_boundaries(ds: xr.Dataset, curves: list[Curve]) -> tuple[dict[int, Counter], Counter, int]:
    """Per curve the label pairs of the boundaries it explains; the pairs no curve explains; all boundaries."""
    boundaries, (dx, dy) = chart_boundaries(ds)
    cell = np.array([dx, dy])
    per_curve: dict[int, Counter] = {k: Counter() for k in range(len(curves))}
    unexplained: Counter = Counter()
    for b in boundaries:
        point = np.array([b.x, b.y]) / cell
        near = [k for k, c in enumerate(curves) if _distance(c, point, cell) <= EXPLAINS_WITHIN]
        for k in near:
            per_curve[k][" | ".join(b.labels)] += 1
        if not near:
            unexplained[" | ".join(b.labels)] += 1
    return per_curve, unexplained, len(boundaries)


def _pairs(counter: Counter, limit: int = 6) -> str:
    return ", ".join(f"{pair} ({n})" for pair, n in counter.most_common(limit)) or "none"


def curves_section(ds: xr.Dataset, curves: list[Curve], chart_name: str) -> str:
    """Markdown: the curves, their codim-2 points, what boundaries each explains and what is left."""
    per_curve, unexplained, total = explained_boundaries(ds, curves)
    lines = ["## Bifurcation curves over the chart", "",
             f"Chart: `{chart_name}`, {total} boundaries between neighbouring cells of different labels. A curve "
             f"explains a boundary that it passes within {EXPLAINS_WITHIN:g} cell of.", "",
             "| curve | points | parameter span | stops | boundaries explained (label pairs) | codimension-two points |",
             "| --- | --- | --- | --- | --- | --- |"]
    for k, c in enumerate(curves):
        v = c.values()
        span = (f"{c.spec.params[0]} {v[:, 0].min():.4f}-{v[:, 0].max():.4f}, "
                f"{c.spec.params[1]} {v[:, 1].min():.5f}-{v[:, 1].max():.5f}")
        codim2 = "; ".join(f"{z.kind} at ({z.values[0]:.8f}, {z.values[1]:.8f})" for z in c.codim2) or "none"
        lines.append(f"| {curve_name(k, c)} | {len(c.points)} | {span} | {'; '.join(s.value for s in c.stops)} | "
                     f"{sum(per_curve[k].values())}: {_pairs(per_curve[k])} | {codim2} |")
    explained = total - sum(unexplained.values())
    lines += ["", f"Explained by at least one curve: {explained} of {total} boundaries. Explained by none: "
                  f"{sum(unexplained.values())}, by label pair: {_pairs(unexplained, 12)}. These are changes of the "
                  "attractor that a run from rest reaches without a bifurcation of a continued orbit: attractor "
                  "crises (chaos appearing or vanishing), basin changes between coexisting attractors, "
                  "bifurcations of families not continued (period 5 and up, grazings of a local extreme), and "
                  "labels of long transients.", ""]
    return "\n".join(lines)

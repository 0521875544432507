"""Figure of continued branches over the brute-force Poincaré cloud.

In the style of the bifurcation diagram (:func:`pysim.plots.figures.bifurcation`):
the Poincaré ``X`` of every point of every orbit against the parameter,
stable stretches solid, unstable ones dashed, coloured by period, with the
located events marked (period doublings by criticality); the brute-force cloud (zero initial conditions)
is drawn in light grey underneath. Every computed branch is inside the limits of the first panel; a second
panel zooms where one branch dwarfs the others, and says what it clips.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pysim.dynamics.continuation.branch import Branch
from pysim.plots.figures import _save, axis_label, label_colours, plt

#: Marker per event kind (merges are the doublings of the lower-period branch, marked there).
EVENT_MARKERS = {"period-doubling": ("v", "period doubling, supercritical"), "fold": ("s", "fold"),
                 "neimark-sacker": ("D", "Neimark-Sacker"), "grazing": ("x", "grazing")}
#: Marker of a subcritical period doubling (criticality from the normal-form coefficient).
SUBCRITICAL_MARKER = "^"


def _stretches(stable: np.ndarray) -> list[slice]:
    """Index ranges of equal stability, each sharing its end point with the next (no gaps in the lines)."""
    cuts = np.flatnonzero(stable[1:] != stable[:-1]) + 1
    edges = [0, *cuts.tolist(), len(stable)]
    return [slice(a, min(b + 1, len(stable))) for a, b in zip(edges, edges[1:])]


#: A figure gets a second, zoomed panel when the branches span more than this many times the core view.
ZOOM_RATIO = 3.0


def _span(lo: float, hi: float, pad_fraction: float = 0.05) -> tuple[float, float]:
    """Limits that contain ``[lo, hi]`` with a margin relative to its width (so a zeta range of 0.015 keeps
    its scale)."""
    pad = pad_fraction * (hi - lo) if hi > lo else 0.05 * max(1.0, abs(lo))
    return lo - pad, hi + pad


def _core_range(branch_x: list[np.ndarray], cloud: tuple[np.ndarray, np.ndarray] | None) -> tuple[float, float]:
    """Where most of the picture is: the cloud (0.5 to 99.5 percentile) with the branches of ordinary size
    (those whose X span is at most :data:`ZOOM_RATIO` times the median span)."""
    spans = np.array([np.ptp(x) for x in branch_x]) if branch_x else np.empty(0)
    ordinary = [x for x, span in zip(branch_x, spans) if span <= ZOOM_RATIO * max(float(np.median(spans)), 1e-12)]
    parts = [np.array([x.min(), x.max()]) for x in ordinary]
    if cloud is not None and len(cloud[1]):
        parts.append(np.percentile(cloud[1], [0.5, 99.5]))
    if not parts:
        parts = [np.array([x.min(), x.max()]) for x in branch_x] or [np.array([-1.0, 1.0])]
    joined = np.concatenate(parts)
    return float(joined.min()), float(joined.max())


def _draw(ax, branches: list[Branch], colours: dict, cloud) -> None:
    if cloud is not None and len(cloud[0]):
        ax.plot(cloud[0], cloud[1], ".", color="0.6", ms=1.2, mew=0, zorder=4)
    for branch in branches:
        if len(branch.points) < 2:
            continue
        values = np.array(branch.values)
        xs = np.array([p.points[:, 0] for p in branch.points])  # (n_points, period)
        stable = np.array([p.stable for p in branch.points])
        colour = colours[f"P{branch.period}"]
        for part in _stretches(stable):
            style = "-" if stable[part.start] else "--"
            ax.plot(values[part], xs[part], style, color=colour, lw=1.1 if style == "-" else 0.7, zorder=2)
        for event in branch.events:
            if event.kind in EVENT_MARKERS:
                marker, _ = EVENT_MARKERS[event.kind]
                if event.kind == "period-doubling" and event.criticality == "subcritical":
                    marker = SUBCRITICAL_MARKER
                ax.plot(np.full(len(event.point.points), event.value), event.point.points[:, 0], marker,
                        ms=5 if branch.period <= 4 else 3, mew=0.8, mfc="none" if marker != "x" else None,
                        color="k", zorder=3)


def branch_figure(branches: list[Branch], param: str, title: str = "",
                  cloud: tuple[np.ndarray, np.ndarray] | None = None):
    """The branch diagram as a matplotlib figure (not saved); see :func:`branch_diagram`.

    The first panel's limits contain every computed branch point (and the cloud). When the branches span
    more than :data:`ZOOM_RATIO` times the core of the picture (e.g. a P1 branch running to X = -16 beside
    branches within -1..2), a second panel zooms on the core, and its title says which branches it clips
    and how far they reach.
    """
    drawn = [b for b in branches if len(b.points) >= 2]
    periods = sorted({b.period for b in drawn})
    colours = label_colours([f"P{n}" for n in periods])
    branch_x = [np.array([p.points[:, 0] for p in b.points]).ravel() for b in drawn]
    branch_v = [np.array(b.values) for b in drawn]
    all_x = np.concatenate(branch_x + ([cloud[1]] if cloud is not None and len(cloud[1]) else []) or [np.zeros(1)])
    all_p = np.concatenate(branch_v + ([cloud[0]] if cloud is not None and len(cloud[0]) else []) or [np.zeros(1)])
    full = (float(all_x.min()), float(all_x.max()))
    core = _core_range(branch_x, cloud)
    zoom = (full[1] - full[0]) > ZOOM_RATIO * max(core[1] - core[0], 1e-12)
    fig, axes = plt.subplots(2 if zoom else 1, 1, figsize=(11, 10 if zoom else 7), squeeze=False, sharex=True)
    axes = axes[:, 0]
    for ax in axes:
        _draw(ax, drawn, colours, cloud)
        ax.set_xlim(*_span(float(all_p.min()), float(all_p.max()), 0.02))
        ax.set_ylabel("Poincaré $X$ at $\\tau = nT$ (dimensionless)")
    axes[0].set_ylim(*_span(*full))
    axes[0].set_title(title + (" (all branches)" if zoom else ""))
    if zoom:
        lo, hi = _span(*core)
        axes[1].set_ylim(lo, hi)
        outside = [f"P{b.period} #{k} (X {x.min():.3g} to {x.max():.3g})" for k, (b, x) in enumerate(zip(drawn, branch_x))
                   if x.min() < lo or x.max() > hi]
        shown = "; ".join(outside[:4]) + (f"; and {len(outside) - 4} more" if len(outside) > 4 else "")
        axes[1].set_title(f"zoom on X in [{lo:.3g}, {hi:.3g}]; clipped here, shown in full above: {shown}",
                          fontsize=8)
    handles = [plt.Line2D([], [], color=colours[f"P{n}"], label=f"period {n}") for n in periods]
    handles += [plt.Line2D([], [], color="k", ls="-", label="stable"),
                plt.Line2D([], [], color="k", ls="--", lw=0.7, label="unstable")]
    handles += [plt.Line2D([], [], ls="", marker=m, mfc="none" if m != "x" else None, color="k", label=name)
                for m, name in EVENT_MARKERS.values()]
    handles.append(plt.Line2D([], [], ls="", marker=SUBCRITICAL_MARKER, mfc="none", color="k",
                              label="period doubling, subcritical"))
    if cloud is not None:
        handles.append(plt.Line2D([], [], ls="", marker=".", color="0.6", label="brute force (zero start)"))
    axes[0].legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel(axis_label(param))
    return fig


def branch_diagram(branches: list[Branch], param: str, path: Path, title: str = "",
                   cloud: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """Draw the branches (and the cloud) into ``path`` (:func:`branch_figure`).

    Parameters
    ----------
    branches : list of Branch
    param : str
        The continuation parameter (x axis).
    path : Path
        Output file (format from the suffix).
    title : str
    cloud : (values, X) arrays, optional
        Brute-force Poincaré points: parameter value and ``X`` per point.

    Returns
    -------
    Path
    """
    return _save(branch_figure(branches, param, title, cloud), path)

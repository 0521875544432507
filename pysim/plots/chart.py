"""Figures of a two-parameter chart: motion type, LLE and impact type maps.

Each figure reads the chart file (:mod:`pysim.studies.chart`) through xarray and
draws the seed's one-dimensional cuts on it where the chart's axes hold them:
Table 2's Omega sweep at ``zeta = 0.02`` and Table 3's zeta sweep at
``Omega = 0.7``, with ticks at the seed's row boundaries.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import ListedColormap, TwoSlopeNorm
from matplotlib.patches import Patch

from pysim.dynamics.classify import MOTION_TYPES
from pysim.dynamics.impact import IMPACT_NAMES, IMPACT_TYPES
from pysim.plots.figures import IMPACT_COLOURS, _save, axis_label, label_colours, label_order, overlay_colours
from pysim.seed import OMEGA_RANGE, TABLE2_BOUNDARIES, TABLE2_ZETA, TABLE3_BOUNDARIES, TABLE3_OMEGA, ZETA_RANGE

#: Colour of cells not computed (an interrupted chart).
MISSING_COLOUR = "#ffffff"


@dataclass(frozen=True)
class SeedCut:
    """One of the seed's one-dimensional sweeps: ``swept`` over ``span`` at ``fixed = value``."""

    swept: str
    span: tuple[float, float]
    fixed: str
    value: float
    boundaries: tuple[float, ...]
    name: str


SEED_CUTS = (
    SeedCut("Omega", OMEGA_RANGE, "zeta", TABLE2_ZETA, TABLE2_BOUNDARIES, "seed Table 2"),
    SeedCut("zeta", ZETA_RANGE, "Omega", TABLE3_OMEGA, TABLE3_BOUNDARIES, "seed Table 3"),
)


def motion_labels(ds: xr.Dataset, brute_force: bool = False) -> np.ndarray:
    """Per cell ``'P<n>'``, ``'chaos'``, ``'quasi-periodic'``, ``'unresolved'``, ``'unbounded'`` or ``''`` (not computed).

    The labels after the shooting check (variables ``motion``, ``period``), or with ``brute_force`` those of
    the brute-force runs before it (``brute_motion``, ``brute_period``).
    """
    prefix = "brute_" if brute_force else ""
    motion, period = ds[prefix + "motion"].values, ds[prefix + "period"].values
    out = np.full(motion.shape, "", dtype="<U16")
    done = np.isfinite(motion)
    for code, name in enumerate(MOTION_TYPES):
        out[done & (motion == code)] = name
    periodic = done & (motion == MOTION_TYPES.index("periodic"))
    out[periodic] = np.char.add("P", period[periodic].astype(int).astype(str))
    return out


def _axes_names(ds: xr.Dataset) -> tuple[str, str]:
    y_name, x_name = ds["motion"].dims
    return x_name, y_name


def _draw_cuts(ax, x_name: str, y_name: str, used=()) -> None:
    """The seed's cuts, in colours far from every colour in ``used`` (the map's labels)."""
    swept_x, swept_y = overlay_colours(used, 2)
    for cut in SEED_CUTS:
        if {cut.swept, cut.fixed} != {x_name, y_name}:
            continue
        line = np.array(cut.span)
        ticks = np.array(cut.boundaries)
        const = np.full(2, cut.value)
        if cut.swept == x_name:
            ax.plot(line, const, color=swept_x, lw=1.4, label=f"{cut.name} ({cut.fixed} = {cut.value:g})")
            ax.plot(ticks, np.full(len(ticks), cut.value), "|", color=swept_x, ms=9, mew=1.4)
        else:
            ax.plot(const, line, color=swept_y, lw=1.4, label=f"{cut.name} ({cut.fixed} = {cut.value:g})")
            ax.plot(np.full(len(ticks), cut.value), ticks, "_", color=swept_y, ms=9, mew=1.4)


def _category_map(ds: xr.Dataset, categories: np.ndarray, names: list[str], colours: list[str],
                  legend: list[str], title: str):
    """The map figure (not saved): one colour per category, the seed's cuts over it."""
    x_name, y_name = _axes_names(ds)
    index = {name: k for k, name in enumerate(names)}
    codes = np.vectorize(lambda c: index.get(c, -1), otypes=[float])(categories)
    codes[codes < 0] = np.nan
    fig, ax = plt.subplots(figsize=(8, 5.2))
    ax.pcolormesh(ds[x_name].values, ds[y_name].values, codes, cmap=ListedColormap(colours),
                  vmin=-0.5, vmax=len(names) - 0.5, shading="nearest")
    ax.set_facecolor(MISSING_COLOUR)
    _draw_cuts(ax, x_name, y_name, colours)
    handles = [Patch(facecolor=c, edgecolor="#555555", label=lab) for c, lab in zip(colours, legend)]
    handles += ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.set(xlabel=axis_label(x_name), ylabel=axis_label(y_name), title=title)
    return fig


def motion_figure(ds: xr.Dataset, title: str = "motion type"):
    """The motion map (not saved): one colour per label present (periods after the shooting check, chaos,
    quasi-periodic, unresolved, unbounded), each far in CIELAB from the others
    (:func:`pysim.plots.figures.label_colours`), the seed's cuts in colours no label uses."""
    labels = motion_labels(ds)
    present = set(labels.ravel()) - {""}
    names = label_order(present)
    colours = list(label_colours(names).values())
    counts = [f"{n} ({int((labels == n).sum())})" for n in names]
    return _category_map(ds, labels, names, colours, counts, title)


def motion_map(ds: xr.Dataset, path: Path, title: str = "motion type") -> Path:
    """:func:`motion_figure` written to ``path``."""
    return _save(motion_figure(ds, title), path)


def impact_map(ds: xr.Dataset, path: Path, title: str = "impact type") -> Path:
    """Impact type per cell (seed Fig. 7 colours)."""
    impact = ds["impact"].values
    labels = np.full(impact.shape, "", dtype="<U10")
    for code, name in enumerate(IMPACT_TYPES):
        labels[np.isfinite(impact) & (impact == code)] = name
    legend = [f"{t}: {IMPACT_NAMES[t]} ({int((labels == t).sum())})" for t in IMPACT_TYPES]
    return _save(_category_map(ds, labels, list(IMPACT_TYPES), [IMPACT_COLOURS[t] for t in IMPACT_TYPES], legend,
                               title), path)


def lle_map(ds: xr.Dataset, path: Path, title: str = "largest Lyapunov exponent") -> Path:
    """The LLE on a diverging scale centred on zero (red: positive, chaos)."""
    x_name, y_name = _axes_names(ds)
    lle = ds["lle"].values
    finite = lle[np.isfinite(lle)]
    span = float(np.abs(finite).max()) if finite.size else 1.0
    fig, ax = plt.subplots(figsize=(8, 5.2))
    mesh = ax.pcolormesh(ds[x_name].values, ds[y_name].values, lle, cmap="RdBu_r",
                         norm=TwoSlopeNorm(0.0, -span or -1.0, span or 1.0), shading="nearest")
    fig.colorbar(mesh, ax=ax, label=r"LLE per unit of dimensionless time $\tau$ (dimensionless)")
    _draw_cuts(ax, x_name, y_name, ("#b2182b", "#2166ac", "#f7f7f7"))  # RdBu_r's ends and centre
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize=8)
    ax.set(xlabel=axis_label(x_name), ylabel=axis_label(y_name), title=title)
    return _save(fig, path)


def chart_figures(chart_path: Path, out: Path, fmt: str = "png") -> list[Path]:
    """The three maps of a chart file, written beside each other in ``out``."""
    with xr.open_dataset(chart_path) as ds:
        ds = ds.load()
    x_name, y_name = _axes_names(ds)
    tag = f"{x_name} x {y_name}" + ("" if int(ds.attrs.get("complete", 0)) else " (incomplete)")
    return [
        motion_map(ds, out / f"chart_motion.{fmt}", f"motion type over {tag}"),
        lle_map(ds, out / f"chart_lle.{fmt}", f"largest Lyapunov exponent over {tag}"),
        impact_map(ds, out / f"chart_impact.{fmt}", f"impact type over {tag}"),
    ]

"""Bifurcation curves in two parameters drawn over a chart's motion-type map (the axes of
``chart_motion.png``: the chart's x and y parameters, the same cells and label colours)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from pysim.plots.chart import MISSING_COLOUR, motion_labels
from pysim.plots.figures import SYMBOL, _save, label_colours, label_order

#: Line style per curve kind; every curve is drawn black over a white halo, colours no label uses.
KIND_STYLES = {"period-doubling": "-", "fold": "--", "grazing": ":"}
#: Line width per period (P1 thinnest), so the four families stay apart where curves run close.
PERIOD_WIDTHS = {1: 0.9, 2: 1.5, 3: 2.1, 4: 2.7}
#: Marker of codimension-two points (not a label colour either).
CODIM2_MARKER = {"marker": "*", "color": "#ffffff", "markeredgecolor": "#000000", "markersize": 11}


def curves_over_chart(ds: xr.Dataset, curves: list, path: Path, title: str) -> Path:
    """The motion map of ``ds`` with each curve (``pysim.dynamics.curves.follow.Curve``) and its codim-2 points.

    Curves whose parameters are not the chart's axes are refused (ValueError), not drawn elsewhere.
    """
    y_name, x_name = ds["motion"].dims
    labels = motion_labels(ds)
    names = label_order(set(labels.ravel()) - {""})
    colours = list(label_colours(names).values())
    index = {name: k for k, name in enumerate(names)}
    codes = np.vectorize(lambda c: index.get(c, -1), otypes=[float])(labels)
    codes[codes < 0] = np.nan
    fig, ax = plt.subplots(figsize=(9, 5.6))
    ax.pcolormesh(ds[x_name].values, ds[y_name].values, codes, cmap=ListedColormap(colours or ["#ffffff"]),
                  vmin=-0.5, vmax=max(len(names), 1) - 0.5, shading="nearest", alpha=0.75)
    ax.set_facecolor(MISSING_COLOUR)
    x_lim = (float(ds[x_name].min()), float(ds[x_name].max()))
    y_lim = (float(ds[y_name].min()), float(ds[y_name].max()))
    for curve in curves:
        if tuple(curve.spec.params) != (x_name, y_name):
            raise ValueError(f"a curve in {curve.spec.params} cannot be drawn on a chart of ({x_name}, {y_name})")
        v = curve.values()
        width = PERIOD_WIDTHS.get(curve.spec.period, 3.0)
        ax.plot(v[:, 0], v[:, 1], color="#ffffff", lw=width + 1.6, solid_capstyle="round")
        ax.plot(v[:, 0], v[:, 1], color="#000000", lw=width, ls=KIND_STYLES[curve.spec.kind])
        for point in curve.codim2:
            ax.plot(*point.values, ls="none", **CODIM2_MARKER)
    ax.set(xlim=x_lim, ylim=y_lim, xlabel=SYMBOL.get(x_name, x_name) + " (dimensionless)",
           ylabel=SYMBOL.get(y_name, y_name) + " (dimensionless)", title=title)
    handles = [Patch(facecolor=c, edgecolor="#555555", label=n) for c, n in zip(colours, names)]
    handles += [Line2D([], [], color="#000000", ls=s, lw=1.5, label=k) for k, s in KIND_STYLES.items()]
    handles += [Line2D([], [], color="#000000", lw=w, label=f"period {p} (line width)") for p, w in PERIOD_WIDTHS.items()]
    handles.append(Line2D([], [], ls="none", label="codimension-two point", **CODIM2_MARKER))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    return _save(fig, path)

"""Figures that never hide a result: limits that contain every branch (or a zoom that says what it clips),
distinct colours for the periods present, overlays in colours no label uses, dimensionless axes named so.

Checked on the figure objects (axis limits, line colours, titles), not on pixels. Oracle for colours: CIE76
distances computed from the sRGB values here, independent of the palette code.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import to_hex, to_rgb

from pysim.dynamics.continuation.branch import Branch
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.params import GearParams
from pysim.plots.branches import branch_figure
from pysim.plots.chart import motion_figure
from pysim.plots.figures import label_colours, overlay_colours, plt
from pysim.studies.chart import Axis, ChartSpec, run_chart
from pysim.system import GearSystem, OrbitSettings

#: Colours at least this far apart (CIE76 Delta E; about 2.3 is just noticeable) count as distinct.
DISTINCT = 20.0


def delta_e(a: str, b: str) -> float:
    """CIE76 distance of two sRGB colours (D65), written out here as the test's own oracle."""
    def to_lab(c):
        rgb = np.array(to_rgb(c))
        lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
        x, y, z = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ lin
        f = [t ** (1 / 3) if t > 0.008856 else 7.787 * t + 16 / 116 for t in (x / 0.95047, y, z / 1.08883)]
        return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])
    return float(np.linalg.norm(to_lab(a) - to_lab(b)))


def _orbit(omega: float, x: float, period: int, stable: bool = True) -> PeriodicOrbit:
    mu = 0.5 if stable else 2.0
    points = np.column_stack((x + 0.1 * np.arange(period), np.zeros(period)))
    return PeriodicOrbit(GearParams(Omega=omega), period, points, np.diag([mu, 0.1]), x - 1, x + 1, 2, 0, (), "fmu")


def _branch(period: int, omegas, xs) -> Branch:
    return Branch("Omega", period, points=[_orbit(o, x, period) for o, x in zip(omegas, xs)])


def _all_branch_x(branches):
    return np.concatenate([[p.points[:, 0] for p in b.points] for b in branches], axis=None)


def test_a_branch_beside_the_cloud_is_inside_the_limits():
    """The zeta case of the issue: a P1 branch at X = -2.0 ... -2.5 beside a zero-start cloud in -1 ... 2."""
    omegas = np.linspace(0.01, 0.025, 20)
    branches = [_branch(1, omegas, np.linspace(-2.0, -2.5, 20)), _branch(2, omegas, np.linspace(0.5, 1.5, 20))]
    cloud = (np.repeat(omegas, 5), np.tile(np.linspace(-1, 2, 5), 20))
    fig = branch_figure(branches, "Omega", "t", cloud)
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    x = _all_branch_x(branches)
    assert lo < x.min() and hi > x.max() and lo < cloud[1].min() and hi > cloud[1].max()
    assert ax.get_xlim()[0] <= omegas.min() and ax.get_xlim()[1] >= omegas.max()
    assert ax.get_xlim()[1] - ax.get_xlim()[0] < 1.1 * np.ptp(omegas)  # the parameter range fills the axis
    assert "(dimensionless)" in ax.get_ylabel() and "(dimensionless)" in fig.axes[-1].get_xlabel()
    plt.close(fig)


def test_a_branch_that_dwarfs_the_others_gets_a_full_panel_and_a_zoom_that_says_what_it_clips():
    omegas = np.linspace(0.7, 0.885, 30)
    big = _branch(1, omegas, np.linspace(-1.0, -16.2, 30))
    small = [_branch(2, omegas, np.linspace(0.2, 1.2, 30)), _branch(4, omegas, np.linspace(-0.5, 0.8, 30))]
    fig = branch_figure([big, *small], "Omega", "t")
    full, zoom = [ax for ax in fig.axes if ax.get_ylabel()]
    x = _all_branch_x([big, *small])
    assert full.get_ylim()[0] < x.min() and full.get_ylim()[1] > x.max()
    lo, hi = zoom.get_ylim()
    assert hi - lo < 0.3 * (x.max() - x.min())  # the zoom shows the small branches at a readable scale
    small_x = _all_branch_x(small)
    assert lo < small_x.min() and hi > small_x.max()
    assert "P1" in zoom.get_title() and "-16.2" in zoom.get_title() and "clipped" in zoom.get_title()
    plt.close(fig)


def test_periods_present_get_distinct_colours():
    names = ["P1", "P2", "P3", "P4", "P6", "P8", "P9", "P10", "P12", "P16", "P18", "quasi-periodic", "chaos",
             "unresolved", "unbounded"]
    colours = label_colours(names)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1:]]
    worst = min(pairs, key=lambda ab: delta_e(colours[ab[0]], colours[ab[1]]))
    assert delta_e(colours[worst[0]], colours[worst[1]]) >= DISTINCT, worst
    for overlay in overlay_colours(colours.values(), 2):
        assert min(delta_e(overlay, c) for c in colours.values()) >= DISTINCT


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    path = tmp_path_factory.mktemp("figs") / "chart.nc"
    spec = ChartSpec(Axis("Omega", 0.7, 1.7, 5), Axis("zeta", 0.0, 0.025, 3))
    assert run_chart(GearSystem(), OrbitSettings(n_transient=150, n_sample=40), spec, path, progress=False).complete
    return path


def test_chart_overlays_use_colours_no_label_uses_and_axes_say_dimensionless(chart):
    with xr.open_dataset(chart) as ds:
        fig = motion_figure(ds.load())
    ax = fig.axes[0]
    legend = ax.get_legend()
    patches = [to_hex(h.get_facecolor()) for h in legend.get_patches()]
    lines = [to_hex(line.get_color()) for line in ax.get_lines()]
    assert patches and lines
    for line in lines:
        assert min(delta_e(line, p) for p in patches) >= DISTINCT
    assert "(dimensionless)" in ax.get_xlabel() and "(dimensionless)" in ax.get_ylabel()
    plt.close(fig)

"""Charts: an xarray-readable file on the right grid, identical after an interruption and a resume."""

from __future__ import annotations

import re

import numpy as np
import pytest
import xarray as xr

from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.classify import MOTION_TYPES
from pysim.params import ParameterError
from pysim.plots.chart import chart_figures, motion_labels
from pysim.runs.store import PointStore, use_store
from pysim.studies.chart import Axis, ChartSpec, chart_cell, run_chart
from pysim.system import GearSystem, OrbitSettings

#: The UTC time stamp of a chart file's CF ``history`` line: the one part of two runs' files that differs.
TIME_STAMP = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ")


def assert_same_chart(a, b) -> None:
    """Two chart files hold the same values, variables, attributes and encodings; only the time stamp of
    their CF ``history`` line may differ (it changes the HDF5 checksums, so the bytes are not compared)."""
    with xr.open_dataset(a) as one, xr.open_dataset(b) as two:
        assert TIME_STAMP.sub("T", one.attrs.pop("history")) == TIME_STAMP.sub("T", two.attrs.pop("history"))
        xr.testing.assert_identical(one, two)
        for name in one.variables:
            np.testing.assert_array_equal(one[name].encoding.get("_FillValue"), two[name].encoding.get("_FillValue"))
            assert one[name].dtype == two[name].dtype


SHORT = GearSystem()
SHORT_RUN = OrbitSettings(n_transient=150, n_sample=40)
SPEC = ChartSpec(Axis("Omega", 0.7, 1.7, 6), Axis("zeta", 0.0, 0.025, 4))


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    path = tmp_path_factory.mktemp("chart") / "chart.nc"
    result = run_chart(SHORT, SHORT_RUN, SPEC, path, progress=False)
    assert result.complete and result.cells == 24
    return path


def test_file_read_by_xarray_on_the_parameter_grid(chart):
    with xr.open_dataset(chart) as ds:
        assert ds["motion"].dims == ("zeta", "Omega")
        np.testing.assert_array_equal(ds["Omega"].values, np.linspace(0.7, 1.7, 6).round(12))
        np.testing.assert_array_equal(ds["zeta"].values, np.linspace(0.0, 0.025, 4).round(12))
        assert ds.attrs["complete"] == 1
        assert set(ds.data_vars) == {"motion", "period", "lle", "k01", "impact", "x_min", "x_max", "sensitive",
                                     "brute_motion", "brute_period", "label_check", "refined_period",
                                     "refined_stability", "mu1_re", "mu1_im", "mu2_re", "mu2_im"}
        # one cell against the same point analysed directly
        j, i = 2, 4
        point = analyse_point(SHORT.with_value("Omega", float(ds["Omega"][i])).with_value("zeta", float(ds["zeta"][j])),
                              SHORT_RUN)
        cell = ds.isel(zeta=j, Omega=i)
        assert float(cell["lle"]) == point.orbit.lle
        assert float(cell["x_min"]) == point.orbit.x_min and float(cell["x_max"]) == point.orbit.x_max
        assert motion_labels(ds, brute_force=True)[j, i] == point.label
        assert ds["motion"].attrs["flag_meanings"].split() == [m.replace("-", "_") for m in MOTION_TYPES]


def test_interrupted_chart_resumes_to_the_identical_file(chart, tmp_path):
    path = tmp_path / "chart.nc"
    settings = {"command": "chart-test"}
    seen = 0
    with use_store(PointStore(tmp_path / "points.sqlite", settings)):
        import pysim.studies.chart as chart_module

        original = chart_module._ChartFile.write

        def write_then_stop(self, j, i, records):
            nonlocal seen
            original(self, j, i, records)
            seen += 1
            if seen == 9:
                raise KeyboardInterrupt

        chart_module._ChartFile.write = write_then_stop
        try:
            partial = run_chart(SHORT, SHORT_RUN, SPEC, path, progress=False)
        finally:
            chart_module._ChartFile.write = original
    assert not partial.complete and partial.cells == 8
    with xr.open_dataset(path) as ds:
        assert ds.attrs["complete"] == 0 and int(np.isfinite(ds["motion"].values).sum()) == 9
    with use_store(PointStore(tmp_path / "points.sqlite", settings)):
        assert run_chart(SHORT, SHORT_RUN, SPEC, path, progress=False).complete
    assert_same_chart(path, chart)


def test_continuation_rows_start_each_cell_from_its_left_neighbour(tmp_path):
    spec = ChartSpec(Axis("Omega", 0.7, 0.8, 3), Axis("zeta", 0.01, 0.02, 2), start="continuation")
    path = tmp_path / "rows.nc"
    assert run_chart(SHORT, SHORT_RUN, spec, path, progress=False).complete
    with xr.open_dataset(path) as ds:
        row = SHORT.with_value("zeta", 0.02)
        first = analyse_point(row.with_value("Omega", 0.7), SHORT_RUN)
        second = analyse_point(row.with_value("Omega", 0.75), SHORT_RUN, *first.orbit.final_state)
        assert float(ds["x_max"].sel(zeta=0.02, Omega=0.75)) == second.orbit.x_max
        assert chart_cell(SHORT, SHORT_RUN, "Omega", 0.75, "zeta", 0.02, False).x_max != second.orbit.x_max


def test_figures_written(chart, tmp_path):
    paths = chart_figures(chart, tmp_path)
    assert [p.name for p in paths] == ["chart_motion.png", "chart_lle.png", "chart_impact.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)


@pytest.mark.parametrize("make, match", [
    (lambda: Axis("Omega", 1.0, 0.5, 10), "empty or reversed"),
    (lambda: Axis("speed", 0.0, 1.0, 10), "not a model parameter"),
    (lambda: Axis("Omega", 0.5, 1.0, 1), ">= 2"),
    (lambda: ChartSpec(Axis("zeta", 0, 0.02, 3), Axis("zeta", 0, 0.02, 3)), "two different parameters"),
])
def test_bad_grids_refused(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_corner_outside_the_model_refused_before_any_work(tmp_path):
    spec = ChartSpec(Axis("Omega", 0.7, 1.7, 3), Axis("zeta", -0.01, 0.02, 3))
    with pytest.raises(ParameterError, match="zeta"):
        run_chart(SHORT, SHORT_RUN, spec, tmp_path / "c.nc", progress=False)
    assert not (tmp_path / "c.nc").exists()


# ------------------------------------------------------------------ the command line
import json  # noqa: E402
import os  # noqa: E402
import signal  # noqa: E402
import sqlite3  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

from pysim.cli.main import main  # noqa: E402

CHART_ARGS = ["chart", "--x", "Omega", "0.7", "1.7", "--nx", "8", "--y", "zeta", "0", "0.025", "--ny", "5",
              "--transient", "150", "--sample", "40", "--jobs", "2"]


def stored_points(path) -> int:
    try:
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
            return db.execute("SELECT COUNT(*) FROM points").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_killed_client_resumed_by_the_same_command_writes_the_identical_file(tmp_path):
    # 80 cells of ~40 ms each on an idle core (a 300-period transient finished all 80 within one
    # 0.25 s store commit), so the client is still running when the first points are stored
    args = [*CHART_ARGS, "--ny", "10", "--transient", "12000"]
    assert main([*args, "--out", str(tmp_path / "whole")]) == 0
    run = tmp_path / "killed"
    client = subprocess.Popen([sys.executable, "-m", "pysim", *args, "--out", str(run)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 60
    while stored_points(run / "points.sqlite") < 5 and client.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(client.pid, signal.SIGKILL)  # the client and its workers, no clean-up
    client.wait()
    kept = stored_points(run / "points.sqlite")
    assert 5 <= kept < 80, f"the kill came too late or too early to test a resume ({kept} of 80 points)"
    assert main([*args, "--out", str(run)]) == 0
    assert_same_chart(run / "chart.nc", tmp_path / "whole" / "chart.nc")


def test_rerun_with_other_settings_refused_in_one_line_naming_the_option(tmp_path, capsys):
    assert main([*CHART_ARGS, "--out", str(tmp_path)]) == 0
    before = (tmp_path / "chart.nc").read_bytes()
    capsys.readouterr()
    assert main([*CHART_ARGS, "--Fm", "0.12", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "Fm: stored 0.1, now 0.12" in err
    assert (tmp_path / "chart.nc").read_bytes() == before
    assert main([*CHART_ARGS, "--Fm", "0.12", "--out", str(tmp_path), "--restart"]) == 0


@pytest.mark.parametrize("extra, named", [
    (["--cluster", "local:0"], "--cluster"),
    (["--cluster", "local:2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler and --cluster"),
    (["--nx", "1"], "--x"),
])
def test_bad_engine_or_grid_options_exit_2_before_any_work(tmp_path, capsys, extra, named):
    assert main([*CHART_ARGS, *extra, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert named in err and err.count("\n") == 1
    assert not (tmp_path / "chart.nc").exists()


def test_the_store_and_the_chart_file_record_one_run_identity(tmp_path):
    """Issue 20: the store kept the command's options, the file its own settings; now both keep one identity."""
    assert main([*CHART_ARGS, "--out", str(tmp_path)]) == 0
    with sqlite3.connect(tmp_path / "points.sqlite") as db:
        stored = json.loads(db.execute("SELECT value FROM meta WHERE name = 'settings'").fetchone()[0])
    with xr.open_dataset(tmp_path / "chart.nc") as ds:
        in_file = json.loads(ds.attrs["settings"])
    assert stored == in_file
    assert in_file["command"] == "chart" and in_file["Omega"] == 0.7 and in_file["x"]["name"] == "Omega"
    assert len(in_file["fmu_sha256"]) == len(in_file["pysim_sha256"]) == 16

"""Chart labels confirmed by shooting, and a chart file a scientist can cite (CF-1.10 attributes, provenance).

Oracles: for the Omega = 1.0, zeta = 0.02 cell, a brute-force run three times longer (3000 transient
periods: the transient that repeats every 8 periods has died out) and the multipliers from central
differences of the map (not the FMU's monodromy); for the file, the CF-1.10 rules on attributes checked
one by one through xarray and netCDF4, and again by the IOOS compliance-checker's cf:1.10 suite (strict
criteria, units through UDUNITS-2), and the FMU's SHA-256 computed here from its bytes.
"""

from __future__ import annotations

import hashlib
import json
import subprocess

import netCDF4
import numpy as np
import pytest
import xarray as xr
from compliance_checker.runner import CheckSuite, ComplianceChecker

from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.classify import MOTION_TYPES
from pysim.dynamics.label_check import near_repeat
from pysim.dynamics.shooting import refine_orbit
from pysim.fmu.session import fmu_file
from pysim.plots.chart import motion_labels
from pysim.studies.chart import LABEL_CHECKS, Axis, ChartSpec, chart_cell, run_chart
from pysim.system import GearSystem, OrbitSettings

CELL = GearSystem().with_value("Omega", 1.0).with_value("zeta", 0.02)


def test_the_omega_1_cell_is_the_stable_p4_not_the_transient_p8():
    record = chart_cell(GearSystem(), OrbitSettings(), "Omega", 1.0, "zeta", 0.02, False)
    assert (record.brute_motion, record.brute_period) == (MOTION_TYPES.index("periodic"), 8)
    assert (record.motion, record.period) == (MOTION_TYPES.index("periodic"), 4)
    assert LABEL_CHECKS[record.label_check] == "corrected" and record.refined_period == 4
    # oracle 1: a longer brute-force run finds P4 itself
    long_run = analyse_point(CELL, OrbitSettings(n_transient=3000, n_sample=512))
    assert long_run.label == "P4"
    # oracle 2: the multipliers from central differences of the map, from the long run's last point
    fd = refine_orbit(CELL, long_run.orbit.poincare[-1], 4, jacobian="fd")
    assert np.allclose(sorted([record.mu1_re, record.mu2_re]), sorted(fd.multipliers.real), atol=1e-6)
    assert np.allclose(sorted([record.mu1_re, record.mu2_re]), [-0.9688, -0.3777], atol=1e-4)
    assert record.mu1_im == record.mu2_im == 0.0


def test_near_repeat_finds_the_smallest_repeating_period():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]] * 5)
    assert near_repeat(pts) == 3
    assert near_repeat(np.cumsum(np.ones((40, 2)), axis=0)) is None


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    path = tmp_path_factory.mktemp("cf") / "chart.nc"
    spec = ChartSpec(Axis("Omega", 0.9, 1.0, 2), Axis("zeta", 0.015, 0.02, 2))
    assert run_chart(GearSystem(), OrbitSettings(n_transient=150, n_sample=40), spec, path, progress=False).complete
    return path


def test_chart_file_follows_cf_1_10(chart):
    with xr.open_dataset(chart, decode_cf=False) as ds:
        assert ds.attrs["Conventions"] == "CF-1.10"
        for attr in ("title", "institution", "source", "history", "references", "comment"):
            assert isinstance(ds.attrs[attr], str) and ds.attrs[attr].strip()
        for name, var in ds.variables.items():
            assert var.attrs.get("long_name"), name
            if "flag_values" in var.attrs:  # CF: flags carry meanings, no units, of the variable's type
                assert "units" not in var.attrs
                assert len(var.attrs["flag_meanings"].split()) == len(var.attrs["flag_values"])
                assert np.asarray(var.attrs["flag_values"]).dtype == var.dtype
            else:
                assert var.attrs.get("units") in ("1", "rad"), name
        for coord in ("Omega", "zeta"):
            assert ds[coord].attrs["units"] == "1" and "dimensionless" in ds[coord].attrs["long_name"]
            assert "model parameter" not in ds[coord].attrs["long_name"]
        assert "per unit of dimensionless time" in ds["lle"].attrs["long_name"]


def cf_check(path, report):
    """The cf:1.10 suite of the IOOS compliance-checker on one file: (passed, the failed checks' messages)."""
    CheckSuite.load_all_available_checkers()
    passed, errors = ComplianceChecker.run_checker(
        str(path), ["cf:1.10"], 0, "strict", output_filename=str(report), output_format="json"
    )
    assert not errors, f"compliance-checker could not check {path}"
    result = json.loads(report.read_text())["cf:1.10"]
    failed = [
        (check["name"], check["msgs"])
        for priority in ("high_priorities", "medium_priorities", "low_priorities")
        for check in result[priority]
        if check["value"][0] != check["value"][1]
    ]
    return passed, failed


def test_chart_file_passes_the_cf_checker(chart, tmp_path):
    passed, failed = cf_check(chart, tmp_path / "cf.json")
    assert passed and not failed, failed
    # the checker reads units: a unit UDUNITS-2 does not know fails it
    broken = tmp_path / "broken.nc"
    broken.write_bytes(chart.read_bytes())
    with netCDF4.Dataset(broken, "a") as ds:
        ds["lle"].units = "no_such_unit"
    passed, failed = cf_check(broken, tmp_path / "broken.json")
    assert not passed and [name for name, _ in failed] == ["§3.1 Units"]


def test_chart_file_provenance(chart):
    with netCDF4.Dataset(chart) as ds:
        record = json.loads(ds.provenance)
        source, history = ds.source, ds.history
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    digest = hashlib.sha256(fmu_file().read_bytes()).hexdigest()
    assert record["git_commit"].startswith(commit) and record["fmu_sha256"] == digest
    assert commit in source and digest in source and "pysim" in source and '"x"' in source
    assert history.split(": ", 1)[1].startswith("pysim chart")
    assert record["settings"]["x"]["name"] == "Omega" and record["command"] == "chart"


def test_brute_force_labels_kept_beside_the_refined_ones(chart):
    with xr.open_dataset(chart) as ds:
        refined, brute = motion_labels(ds), motion_labels(ds, brute_force=True)
        checks = ds["label_check"].values
    corrected = checks == LABEL_CHECKS.index("corrected")
    assert np.all((refined == brute) | corrected)

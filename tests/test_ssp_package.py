"""The ready SSP package build/Drivetrain.ssp (issue 18 item 5; ssp/Drivetrain/README.md).

The committed SystemStructure.ssd must be what pysim writes for the drivetrain's start-up case, the package
must pass fmpy's SSP reader (which validates against the SSP 1.0 schema), and every engine must run the
package exactly as it runs the package pysim writes itself: the same engine on the same FMUs and the same
bindings gives the same bits, so any difference is one of the package's.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from pysim.drivetrain.cases import startup
from pysim.drivetrain.drivetrain import SIGNALS, drivetrain_system
from pysim.drivetrain.engines import run
from pysim.drivetrain.ssp import SspPackage, write_ssp

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "build" / "Drivetrain.ssp"
SOURCE = ROOT / "ssp" / "Drivetrain" / "SystemStructure.ssd"
CASE = startup()
STEP = CASE.params.gear.mesh_period / 16
STOP = 8 * CASE.params.gear.mesh_period


@pytest.fixture(scope="module")
def packages(tmp_path_factory):
    assert PACKAGE.exists(), f"{PACKAGE} is missing: `make ssp` builds it"
    ready = tmp_path_factory.mktemp("ready")
    zipfile.ZipFile(PACKAGE).extractall(ready)
    # a copy of the archive: the container route writes its FMU beside the archive, which must not be build/
    archive = tmp_path_factory.mktemp("archive") / PACKAGE.name
    archive.write_bytes(PACKAGE.read_bytes())
    own = write_ssp(drivetrain_system(CASE, "exact"), tmp_path_factory.mktemp("pysim") / "pkg")
    return SspPackage(ready, archive), own


def test_committed_ssd_is_the_drivetrain_pysim_writes(packages):
    _, own = packages
    assert SOURCE.read_bytes() == own.ssd.read_bytes(), \
        "ssp/Drivetrain/SystemStructure.ssd differs from write_ssp's: regenerate it (ssp/Drivetrain/README.md)"


def test_package_passes_fmpys_ssp_reader():
    ssd = read_ssd(str(PACKAGE), validate=True)
    assert sorted(c.name for c in ssd.system.elements) == ["gear", "motor", "shaft"]
    assert len(ssd.system.connections) == 4
    assert {u.name for u in ssd.units} >= {"N.m", "rad/s"}


@pytest.mark.parametrize("engine", ["libcosim", "ecos", "container"])
def test_engine_runs_the_ready_package_like_pysims(packages, engine):
    ready, own = packages
    a = run(engine, ready, SIGNALS, STEP, STOP)
    b = run(engine, own, SIGNALS, STEP, STOP)
    assert len(a.time) == round(STOP / STEP)
    for key in b.values:
        assert np.array_equal(a[key], b[key]), f"{engine} {key}: the ready package runs differently"
    assert a["gear.w1"][-1] > a["gear.w1"][0]  # the motor spins the gear up: the run is not trivial

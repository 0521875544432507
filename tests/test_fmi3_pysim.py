"""pysim on the FMI 3.0 SpurGearPair FMU (issue 19 item 5): the same results as on the FMI 2.0 FMU, bit for bit.

The oracle is the FMI 2.0 FMU through pysim's FMI 2.0 adapter: the two FMUs share the model code
(fmu_build/), so the same steps must give the same doubles, while everything between pysim and the
model (fmpy's FMI 3.0 API, the array variables kLevel, levelFraction, stepJacobian, fmi3DoStep and
fmi3GetFloat64 on the fast path, the plain path where FMI 2.0 takes the batch entry point) differs.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pysim.cli.main import main
from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.orbit import integrate_orbit
from pysim.dynamics.shooting import stroboscopic_map
from pysim.fmu.contract import BATCH_SYMBOL
from pysim.fmu.session import get_session
from pysim.mesh.levels import StiffnessLevels
from pysim.records import CSV_COMMENT
from pysim.params import GearParams
from pysim.system import GearSystem, OrbitSettings, SolverSettings

ROOT = Path(__file__).resolve().parents[1]
FMI2 = ROOT / "build" / "SpurGearPair.fmu"
FMI3 = ROOT / "build" / "fmi3" / "SpurGearPair.fmu"


@pytest.fixture(scope="module", autouse=True)
def _fmus_exist():
    for fmu in (FMI2, FMI3):
        assert fmu.is_file(), f"{fmu} is missing: build it with `make fmu`"


def _both(system: GearSystem) -> tuple[GearSystem, GearSystem]:
    return replace(system, fmu_path=FMI2), replace(system, fmu_path=FMI3)


def test_the_sessions_speak_each_version():
    s2, s3 = get_session(FMI2), get_session(FMI3)
    assert (s2.fmi_version, s3.fmi_version) == ("2.0", "3.0")
    # pysim's one vocabulary: FMI 2.0 names, arrays element by element on FMI 3.0
    for name in ("kLevel[1]", "kLevel[64]", "levelFraction[64]", "dX_dX0", "dV_dV0", "X", "nLevels"):
        assert s2.has(name) and s3.has(name), name
    assert not s3.has("kLevel[65]")


def test_the_fmi3_binary_has_no_batch_entry_point_and_pysim_steps_it_plainly():
    """The batch entry point takes an FMI 2.0 instance; t19's FMI 3.0 build leaves batch.c out."""
    s2, s3 = get_session(FMI2), get_session(FMI3)
    assert s2.uses_batch and not s3.uses_batch
    with pytest.raises(AttributeError):
        getattr(s3.slave.dll, BATCH_SYMBOL)


@pytest.mark.parametrize("solver", ["exact", "cvode"])
def test_orbit_is_bit_identical(solver):
    system = GearSystem(GearParams(Omega=1.3), SolverSettings(solver))
    lengths = OrbitSettings(100 if solver == "exact" else 20, 64)
    o2, o3 = (integrate_orbit(s, lengths, 0.1, -0.2) for s in _both(system))
    np.testing.assert_array_equal(o3.poincare, o2.poincare)
    assert (o3.x_min, o3.x_max, o3.lle, o3.contact_changes) == (o2.x_min, o2.x_max, o2.lle, o2.contact_changes)


def test_fmpy_model_exchange_is_bit_identical():
    """``--solver fmpy-me``: fmpy's CVode over the FMI 3.0 Model Exchange interface (event indicators, time
    events at the switches) gives the FMI 2.0 run's Poincaré points bit for bit."""
    system = GearSystem(GearParams(Omega=1.3), SolverSettings("fmpy-me", 1e-10))
    o2, o3 = (integrate_orbit(s, OrbitSettings(10, 16), 0.0, 0.0) for s in _both(system))
    np.testing.assert_array_equal(o3.poincare, o2.poincare)
    assert np.abs(o2.poincare).max() > 0.5  # a real orbit through the contacts, not the rest state


def test_orbit_with_a_stiffness_profile_is_bit_identical():
    """kLevel and levelFraction reach the FMI 3.0 arrays: the 5-level profile gives the FMI 2.0 doubles."""
    levels = StiffnessLevels((0.2, 0.25, 0.15, 0.3, 0.1), (1.1, 0.8, 1.3, 0.9, 1.0))
    system = GearSystem(GearParams(Omega=0.9), stiffness=levels)
    o2, o3 = (integrate_orbit(s, OrbitSettings(50, 64, 4), 0.0, 0.0) for s in _both(system))
    np.testing.assert_array_equal(o3.poincare, o2.poincare)
    np.testing.assert_array_equal(o3.x, o2.x)
    np.testing.assert_array_equal(o3.v, o2.v)
    s3 = get_session(FMI3)
    assert s3.read([f"kLevel[{i}]" for i in range(1, 6)]) == list(levels.values)
    assert s3.read_integers(["nLevels"]) == [5]


def test_step_jacobian_array_reads_as_the_four_scalars():
    """stepJacobian (FMI 3.0, 2 x 2 row-major) is dX_dX0, dX_dV0, dV_dX0, dV_dV0: the monodromy agrees bit for bit."""
    system = GearSystem(GearParams(Omega=1.3))
    m2, m3 = (stroboscopic_map(s, np.array([0.3, 0.1]), 3, "fmu") for s in _both(system))
    np.testing.assert_array_equal(m3.monodromy, m2.monodromy)
    np.testing.assert_array_equal(m3.points, m2.points)
    assert not np.allclose(m2.monodromy, np.eye(2))  # a real Jacobian, not the identity


def test_classify_is_bit_identical():
    system = GearSystem(GearParams(Omega=1.3))
    p2, p3 = (analyse_point(s, OrbitSettings(200, 128), 0.0, 0.0) for s in _both(system))
    assert p3.label == p2.label == "P3"
    assert p3.orbit.lle == p2.orbit.lle and p3.impact == p2.impact
    np.testing.assert_array_equal(p3.orbit.poincare, p2.orbit.poincare)


def _sweep(tmp: Path, monkeypatch, *fmu: str) -> dict[str, bytes]:
    out = tmp / ("fmi3" if fmu else "fmi2")
    monkeypatch.setenv("SPURGEAR_FMU", str(FMI2))  # restored after the test: --fmu sets it for the process
    status = main(["sweep", "--param", "Omega", "--start", "1.2", "--stop", "1.4", "--points", "3", "--transient",
                   "50", "--sample", "64", "--jobs", "1", "--out", str(out), *fmu])
    assert status == 0
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.suffix in (".csv", ".npz")}


def test_sweep_command_with_fmu_option_is_bit_identical(tmp_path, monkeypatch):
    """`pysim sweep --fmu build/fmi3/SpurGearPair.fmu` writes the same files, byte for byte."""
    fmi2 = _sweep(tmp_path, monkeypatch)
    fmi3 = _sweep(tmp_path, monkeypatch, "--fmu", str(FMI3))
    assert {"poincare.npz"} <= fmi2.keys() and fmi2.keys() == fmi3.keys()
    for name in fmi2:
        assert _without_fmu_identity(fmi3[name]) == _without_fmu_identity(fmi2[name]), name


def _without_fmu_identity(data: bytes) -> bytes:
    """The file without its provenance lines that name the FMU (its path and SHA-256 differ by design)."""
    comment = CSV_COMMENT.encode()
    return b"\n".join(line for line in data.split(b"\n") if not (line.startswith(comment) and b"fmu" in line.lower()))


@pytest.mark.parametrize("value, says", [("no/such.fmu", "no such file"), ("README.md", "not an FMU")])
def test_a_bad_fmu_option_is_one_usage_line(value, says, monkeypatch, capsys):
    monkeypatch.setenv("SPURGEAR_FMU", str(FMI2))
    assert main(["classify", "--fmu", value]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pysim: error: --fmu {value}: {says}"), lines
    assert Path(os.environ["SPURGEAR_FMU"]) == FMI2  # a refused --fmu changes nothing

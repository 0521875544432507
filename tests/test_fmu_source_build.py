"""The shipped sources/ rebuild as a third party would (issue 9).

Without SUNDIALS (no -DFMU_WITH_CVODE) the binary has the exact solver only
and refuses solver = 1 with a message; gcc's defaults, strict C11 and fmpy's
own build_platform_binary must all give a loadable FMU.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave

from conftest import MODEL_IDENTIFIER, SOLVER_CVODE, GearSlave, LogCapture
from test_drivetrain_fmus import Slave

SO = f"binaries/linux64/{MODEL_IDENTIFIER}.so"
COMPILERS = {"gcc defaults": [], "strict C11": ["-std=c11", "-pedantic", "-Wall", "-Wextra", "-Werror"]}


@pytest.fixture(scope="module")
def unpacked_without_binary(fmu_path, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("source-build")
    with zipfile.ZipFile(fmu_path) as zf:
        zf.extractall(root)
    shutil.rmtree(root / "binaries")
    return root


def _unpacked_build(model: str, tmp_path: Path) -> tuple[Path, Path]:
    """``build/<model>.fmu`` (a missing one fails the test) and its contents unpacked under ``tmp_path``."""
    path = Path(__file__).resolve().parents[1] / "build" / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `make fmu`", pytrace=False)
    root = tmp_path / model
    with zipfile.ZipFile(path) as zf:
        zf.extractall(root)
    return path, root


def _copy_tree(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    (dst / "binaries" / "linux64").mkdir(parents=True, exist_ok=True)
    return dst


def _three_periods(unzip_dir: Path) -> np.ndarray:
    md = read_model_description(str(unzip_dir / "modelDescription.xml"))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    s = GearSlave(str(unzip_dir), md, vrs, kind="CS")
    try:
        s.initialize({"Omega": 1.3}, 0.0, 0.0)
        for _ in range(3):
            s.step(s.period)
        return s.state()
    finally:
        s.close()


def _solver_one_is_refused(unzip_dir: Path) -> str:
    md = read_model_description(str(unzip_dir / "modelDescription.xml"))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    s = GearSlave(str(unzip_dir), md, vrs, kind="CS")
    try:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.set(solver=SOLVER_CVODE)
        assert s.get("solver") == 2
        return "\n".join(s.log.errors())
    finally:
        s.close()


def test_sources_use_only_c11_names(unpacked_without_binary):
    text = "\n".join(p.read_text() for p in (unpacked_without_binary / "sources").glob("*.c"))
    for name in ("sincos", "strdup", "M_SQRT1_2", "M_PI", "_GNU_SOURCE"):
        assert not re.search(rf"\b{name}\b", text), f"{name} is not C11"


@pytest.fixture(scope="module")
def reference_end(unzip_dir) -> np.ndarray:
    return _three_periods(Path(unzip_dir))


@pytest.mark.parametrize("flags", COMPILERS)
def test_plain_gcc_build_runs_the_exact_solver_and_refuses_cvode(unpacked_without_binary, tmp_path, reference_end,
                                                                  flags):
    root = _copy_tree(unpacked_without_binary, tmp_path / "fmu")
    sources = sorted(str(p) for p in (root / "sources").glob("*.c"))
    cmd = ["gcc", *COMPILERS[flags], "-shared", "-fPIC", *sources, "-lm", "-o", str(root / SO)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    np.testing.assert_allclose(_three_periods(root), reference_end, rtol=0, atol=1e-12)
    errors = _solver_one_is_refused(root)
    assert "without CVODE" in errors and "FMU_WITH_CVODE" in errors, errors


def test_fmpy_build_platform_binary_gives_a_working_fmu(unpacked_without_binary, tmp_path, reference_end):
    from fmpy.build import build_platform_binary

    if shutil.which("cmake") is None:
        pytest.fail("cmake is needed for fmpy's build_platform_binary")
    root = _copy_tree(unpacked_without_binary, tmp_path / "fmu")
    build_platform_binary(str(root.resolve()))
    assert (root / SO).is_file()
    np.testing.assert_allclose(_three_periods(root), reference_end, rtol=0, atol=1e-12)
    assert "without CVODE" in _solver_one_is_refused(root)


def test_states_are_outputs_that_tools_see(model_description):
    """X and V are continuous states with causality output, so tools that connect only outputs can use them."""
    outputs = {u.variable.name: u.variable for u in model_description.outputs}
    assert {"X", "V"} <= set(outputs)
    assert {d.variable.derivative.name for d in model_description.derivatives} == {"X", "V"}
    assert all(outputs[n].causality == "output" for n in ("X", "V"))


# ----------------------------------- issue 17 item 7a: every model with a solver choice refuses at the set

FMUS_WITH_SOLVER = ("SpurGearPair", "SpurGearTorsional")


@pytest.mark.parametrize("model", FMUS_WITH_SOLVER)
def test_an_exact_only_build_refuses_solver_1_at_the_set_in_every_model(model, tmp_path):
    """Under an importer that ignores a failing doStep (Ecos) a refusal only at the first step froze silently."""
    _, root = _unpacked_build(model, tmp_path)
    so = root / "binaries" / "linux64" / f"{model}.so"
    so.unlink()
    sources = sorted(str(p) for p in (root / "sources").glob("*.c"))
    done = subprocess.run(["gcc", "-std=c11", "-shared", "-fPIC", *sources, "-lm", "-o", str(so)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    md = read_model_description(str(root / "modelDescription.xml"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for kind in ("CS", "ME"):
        log = LogCapture()
        if kind == "CS":
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(root), modelIdentifier=model, instanceName="exact-only")
        else:
            fmu = FMU2Model(guid=md.guid, unzipDirectory=str(root), modelIdentifier=model, instanceName="exact-only")
        fmu.instantiate(callbacks=log.callbacks, loggingOn=False)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            fmu.setInteger([vr["solver"]], [SOLVER_CVODE])
        errors = "\n".join(log.errors())
        assert "solver = 1 is outside the allowed range" in errors and "built without CVODE" in errors, errors
        assert fmu.getInteger([vr["solver"]]) == [2]
        fmu.exitInitializationMode()  # and the exact solver runs
        if kind == "CS":
            fmu.doStep(0.0, 1e-3)
        fmu.terminate()
        fmu.freeInstance()


#: the drivetrain FMUs and a few outputs after three default steps (what each is checked on)
DRIVETRAIN_OUTPUTS = {"DriveMotor": ("i", "tau"), "ShaftLoad": ("twist", "wL", "tau"),
                      "TorsionalCoupling": ("twist", "tau1"), "SpeedController": ("xi", "U")}
#: inputs that make the default parameters move
DRIVETRAIN_INPUTS = {"DriveMotor": {}, "ShaftLoad": {"w": 100.0}, "TorsionalCoupling": {"w1": 100.0, "w2": 99.5},
                     "SpeedController": {"wRef": 100.0, "w": 90.0}}


@pytest.mark.parametrize("model", sorted(DRIVETRAIN_OUTPUTS))
def test_a_drivetrain_fmu_built_from_its_listed_sources_links_and_runs(model, tmp_path):
    """An importer compiles the modelDescription's SourceFiles: DriveMotor and ShaftLoad did not list
    fmu_build/shared/lti.c, so their listed sources did not link (lti_step undefined).  The oracle: the
    shipped binary (built by `make fmu` with musl's math) over three default steps, to 1e-12 (the build from
    sources uses the platform's libm)."""
    path, root = _unpacked_build(model, tmp_path)
    xml = ElementTree.parse(root / "modelDescription.xml").getroot()
    names = {kind: [f.get("name") for f in xml.findall(f"{kind}/SourceFiles/File")]
             for kind in ("ModelExchange", "CoSimulation")}
    assert names["ModelExchange"] == names["CoSimulation"] and names["CoSimulation"], names
    listed = [str(root / "sources" / name) for name in names["CoSimulation"]]
    so = root / "binaries" / "linux64" / f"{model}.so"
    so.unlink()
    done = subprocess.run(["gcc", "-std=c11", "-shared", "-fPIC", f"-I{root / 'sources'}", *listed, "-lm",
                           "-Wl,--no-undefined", "-o", str(so)], capture_output=True, text=True)
    assert done.returncode == 0, f"the listed SourceFiles {names['CoSimulation']} do not link: {done.stderr}"
    rebuilt = tmp_path / f"{model}.fmu"
    shutil.make_archive(str(rebuilt.with_suffix("")), "zip", root)
    shutil.move(str(rebuilt.with_suffix(".zip")), rebuilt)
    results = []
    for fmu in (path, rebuilt):
        s = Slave(fmu, model).start(**DRIVETRAIN_INPUTS[model])
        for _ in range(3):
            s.step(1e-3)
        results.append(np.array(s.get(*DRIVETRAIN_OUTPUTS[model]), float))
    np.testing.assert_allclose(results[1], results[0], rtol=1e-12, atol=0)
    assert np.any(results[0] != 0.0), results  # the default run moves

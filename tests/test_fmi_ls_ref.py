"""The reference results inside the FMUs (FMI-LS-REF; issue 18 item 4): SpurGearPair's, the drivetrain FMUs'
(DriveMotor, ShaftLoad, TorsionalCoupling, SpeedController) and SpurGearTorsional's.

The FMU carries extra/org.fmi-standard.fmi-ls-ref/ (tools/write_fmi_ls_ref.py): the manifest, checked here by
hand against the layered standard's rules (the project ships no copy of its schema), the parameter set (SSP 1.0 .ssv)
and the result CSV, computed by pysim's scipy DOP853 oracle, not by the FMU. The test reads only what the FMU
ships, re-simulates it with fmpy (Co-Simulation, both solvers) and compares. The drivetrain FMUs'
(tools/write_drivetrain_ref.py) are exact solutions (mpmath: expm of the linear equations, the controller's
piecewise-linear closed form); the FMU's run is compared with them, and they with a second oracle (closed form,
scipy DOP853), also in the FMI cross-check layout. SpurGearTorsional's (tools/write_torsional_ref.py) is pysim's
DOP853 drivetrain reference with constant flange torques; the FMU's run with both solvers is compared with it.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from lxml import etree

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "build" / "SpurGearPair.fmu"
LS_DIR = "extra/org.fmi-standard.fmi-ls-ref/"
LS = "http://fmi-standard.org/fmi-ls-manifest"
#: the roles FMI-LS-REF 1.0.0-alpha.1 gives a related file
ROLES = {"parameter", "result", "input", "documentation"}
SSV = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
#: largest |X|, |V| difference from the oracle over the 10 periods, by solver (measured: 2.3e-10 exact,
#: 4.2e-7 CVODE at its default rtol = 1e-10; the transient from rest amplifies errors about tenfold a period)
TOLERANCE = {2: 1e-9, 1: 1e-6}


@pytest.fixture(scope="module")
def shipped() -> dict[str, bytes]:
    assert FMU.exists(), f"{FMU} is missing: `make fmu` builds it"
    with zipfile.ZipFile(FMU) as z:
        return {n.removeprefix(LS_DIR): z.read(n) for n in z.namelist() if n.startswith(LS_DIR) and not n.endswith("/")}


def _manifest(shipped) -> etree._Element:
    assert "fmi-ls-manifest.xml" in shipped, f"the FMU has no {LS_DIR}fmi-ls-manifest.xml"
    return etree.fromstring(shipped["fmi-ls-manifest.xml"])


def _manifest_problems(manifest: etree._Element, shipped) -> list[str]:
    """What breaks FMI-LS-REF's manifest rules: the root, the three fmi-ls attributes, and every
    Related file with a MIME type, a known role and a source the FMU ships."""
    problems = []
    if manifest.tag != "fmiReferences":
        problems.append(f"root {manifest.tag}")
    if manifest.get(f"{{{LS}}}fmi-ls-name") != "org.fmi-standard.fmi-ls-ref":
        problems.append("fmi-ls-name")
    for attribute in ("fmi-ls-version", "fmi-ls-description"):
        if not manifest.get(f"{{{LS}}}{attribute}"):
            problems.append(attribute)
    for related in manifest.findall("Related"):
        if related.get("role") not in ROLES or not related.get("type") or related.get("source") not in shipped:
            problems.append(f"Related {dict(related.attrib)}")
    return problems


def test_manifest_follows_the_standard_and_names_files_the_fmu_ships(shipped):
    manifest = _manifest(shipped)
    assert _manifest_problems(manifest, shipped) == []
    roles = {r.get("role"): r.get("source") for r in manifest.findall("Related")}
    assert set(roles) == {"parameter", "result"}
    # the check can fail: a role the standard does not know is refused
    broken = etree.fromstring(shipped["fmi-ls-manifest.xml"])
    broken.find("Related").set("role", "golden")
    assert _manifest_problems(broken, shipped)


@pytest.mark.parametrize("solver", [2, 1], ids=["exact", "cvode"])
def test_fmu_reproduces_its_reference_result(shipped, solver):
    roles = {r.get("role"): r.get("source") for r in _manifest(shipped).findall("Related")}
    params = _parameter_set(shipped[roles["parameter"]])
    lines = shipped[roles["result"]].decode().split()
    assert lines[0] == "time,X,V"
    ref = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    interval = ref[1, 0] - ref[0, 0]
    res = simulate_fmu(str(FMU), fmi_type="CoSimulation", start_values={**params, "solver": solver},
                       stop_time=ref[-1, 0], output_interval=interval, output=["X", "V"])
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref[:, 0], rtol=1e-12, atol=1e-12)
    error = max(np.max(np.abs(res["X"] - ref[:, 1])), np.max(np.abs(res["V"] - ref[:, 2])))
    assert error < TOLERANCE[solver], f"solver {solver}: {error:.3g} from the shipped reference"
    assert np.ptp(ref[:, 1]) > 0.5  # the reference moves through contact: the comparison means something


# ---------------------------------------------------------------- the FMI cross-check layout
CROSS_CHECK = ROOT / "build" / "cross-check" / "fmus" / "2.0" / "cs"


@pytest.mark.parametrize("platform", ["linux64", "win64"])
def test_cross_check_layout_passes_fmpys_validator_and_reruns(shipped, platform):
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu
    from fmpy.util import read_ref_opt_file

    model_dir = CROSS_CHECK / platform / "pysim" / "0.1" / "SpurGearPair"
    assert model_dir.is_dir(), f"{model_dir} is missing: `make cross-check` assembles it (mk/crosscheck.mk)"
    assert validate_test_fmu(str(model_dir)) == []
    assert (model_dir / "SpurGearPair_ref.csv").read_bytes() == shipped["SpurGearPair_ref.csv"]
    opts = read_ref_opt_file(str(model_dir / "SpurGearPair_ref.opt"))
    ref = np.loadtxt(model_dir / "SpurGearPair_ref.csv", delimiter=",", skiprows=1)
    assert opts["StopTime"] == ref[-1, 0] and opts["StepSize"] == ref[1, 0] - ref[0, 0]
    # a cross-check run knows only the .opt file: the FMU's start values must give the reference
    res = simulate_fmu(str(model_dir / "SpurGearPair.fmu"), fmi_type="CoSimulation", start_time=opts["StartTime"],
                       stop_time=opts["StopTime"], output_interval=opts["StepSize"], output=["X", "V"])
    assert max(np.max(np.abs(res["X"] - ref[:, 1])), np.max(np.abs(res["V"] - ref[:, 2]))) < TOLERANCE[2]


# ---------------------------------------------------------------- the drivetrain FMUs (tools/write_drivetrain_ref.py)
#: FMUs whose reference is the exact solution of their linear equations (mpmath expm), with the largest
#: difference of the FMU's own run from it, relative to each column's largest magnitude. Measured
#: (fmpy Co-Simulation at the CSV's interval): DriveMotor 5.6e-16, ShaftLoad 6.5e-14,
#: TorsionalCoupling 3.4e-16, SpeedController 4.4e-16.
LINEAR = {"DriveMotor": 1e-14, "ShaftLoad": 1e-12, "TorsionalCoupling": 1e-14, "SpeedController": 1e-14}
#: the CSV against a second oracle: DriveMotor's closed form (numpy, expm1); the others' scipy DOP853 at rtol = 1e-13,
#: SpeedController's with an event where the command reaches Umax (measured, relative to each column's largest
#: magnitude: DriveMotor 1.4e-16, ShaftLoad 2.2e-13, TorsionalCoupling 1.1e-15, SpeedController 1.0e-15)
ORACLE_TOLERANCE = {"DriveMotor": 1e-14, "ShaftLoad": 2e-12, "TorsionalCoupling": 1e-14, "SpeedController": 1e-12}


def _shipped_by(model: str) -> dict[str, bytes]:
    fmu = ROOT / "build" / f"{model}.fmu"
    assert fmu.exists(), f"{fmu} is missing: `make fmu` builds it"
    with zipfile.ZipFile(fmu) as z:
        return {n.removeprefix(LS_DIR): z.read(n) for n in z.namelist() if n.startswith(LS_DIR) and not n.endswith("/")}


def _parameter_set(ssv: bytes) -> dict[str, float]:
    """The values of an SSP 1.0 parameter set, each element one of ssv:Real, ssv:Integer, ssv:Boolean."""
    values = {}
    for p in etree.fromstring(ssv).iterfind(".//ssv:Parameter", SSV):
        (element,) = list(p)
        text = element.get("value")
        values[p.get("name")] = float(text == "true") if element.tag.endswith("Boolean") else float(text)
    return values


def test_parameter_sets_type_every_value_as_the_model_description_does():
    """An SSP importer applies a parameter set by type: ssv:Real for an Integer variable (solver, nLevels)
    is refused or misread, so each element's type must be its variable's."""
    checked = 0
    for ssv in sorted(ROOT.glob("fmu_build/*/extra/org.fmi-standard.fmi-ls-ref/parameters.ssv")):
        md = etree.parse(str(ssv.parents[2] / "modelDescription.xml"))
        types = {v.get("name"): v[0].tag for v in md.iterfind("ModelVariables/ScalarVariable")}
        for p in etree.parse(str(ssv)).iterfind(".//ssv:Parameter", SSV):
            (element,) = list(p)
            assert element.tag == f"{{{SSV['ssv']}}}{types[p.get('name')]}", (ssv, p.get("name"), element.tag)
            checked += 1
    assert checked > 50


def _result_csv(text: str) -> tuple[list[str], np.ndarray]:
    """A reference result CSV: its column names and its rows."""
    lines = text.split()
    return lines[0].split(","), np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


def _reference(shipped) -> tuple[dict[str, float], list[str], np.ndarray]:
    """The run's parameter set, the result's column names and its rows, from what the FMU ships."""
    roles = {r.get("role"): r.get("source") for r in _manifest(shipped).findall("Related")}
    return (_parameter_set(shipped[roles["parameter"]]), *_result_csv(shipped[roles["result"]].decode()))


def _cross_check_rerun(model_dir: Path, model: str, columns: list[str], ref: np.ndarray, extra: tuple[str, ...] = ()):
    """A model's cross-check folder as a cross-check run sees it: fmpy's validator accepts it, the .opt file
    matches the reference's span and interval, the _in.csv names every input of the FMU; the FMU run from
    those files alone. Returns (its largest relative difference from ``ref``, the run's result)."""
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu
    from fmpy.util import read_csv, read_ref_opt_file

    assert model_dir.is_dir(), f"{model_dir} is missing: `make cross-check` assembles it (mk/crosscheck.mk)"
    assert validate_test_fmu(str(model_dir)) == []
    opts = read_ref_opt_file(str(model_dir / f"{model}_ref.opt"))
    assert opts["StopTime"] == ref[-1, 0] and opts["StepSize"] == ref[1, 0] - ref[0, 0]
    inputs = read_csv(str(model_dir / f"{model}_in.csv"))
    md_inputs = [v.name for v in read_model_description(str(model_dir / f"{model}.fmu")).modelVariables
                 if v.causality == "input"]
    assert list(inputs.dtype.names[1:]) == md_inputs
    res = simulate_fmu(str(model_dir / f"{model}.fmu"), fmi_type="CoSimulation", start_time=opts["StartTime"],
                       stop_time=opts["StopTime"], output_interval=opts["StepSize"], input=inputs,
                       output=columns[1:] + list(extra))
    return _relative_error(np.column_stack([res[c] for c in columns[1:]])[1:], ref[1:, 1:]), res


def _relative_error(got: np.ndarray, ref: np.ndarray) -> float:
    """Largest difference over the rows, each column relative to its largest magnitude."""
    return float(np.max(np.abs(got - ref) / np.max(np.abs(ref), axis=0)))


def test_the_fmus_that_ship_a_reference_are_all_checked():
    shipped = {p.parents[2].name for p in (ROOT / "fmu_build").glob("*/extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml")}
    assert shipped == {"SpurGearPair", "SpurGearTorsional", *LINEAR}


@pytest.mark.parametrize("model", sorted(LINEAR))
def test_drivetrain_manifest_follows_the_standard(model):
    shipped = _shipped_by(model)
    assert _manifest_problems(_manifest(shipped), shipped) == []
    params, columns, ref = _reference(shipped)
    assert columns[0] == "time" and len(ref) > 50
    assert f"{model}_ref.csv" in shipped


@pytest.mark.parametrize("model", sorted(LINEAR))
def test_drivetrain_fmu_reproduces_its_reference_result(model):
    params, columns, ref = _reference(_shipped_by(model))
    interval = ref[1, 0] - ref[0, 0]
    res = simulate_fmu(str(ROOT / "build" / f"{model}.fmu"), fmi_type="CoSimulation", start_values=params,
                       stop_time=ref[-1, 0], output_interval=interval, output=columns[1:])
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref[:, 0], rtol=1e-12, atol=1e-15)
    got = np.column_stack([res[c] for c in columns[1:]])
    error = _relative_error(got[1:], ref[1:, 1:])
    print(f"{model}: FMU {error:.3g} from the shipped reference")
    assert error < LINEAR[model], f"{model}: {error:.3g} from the shipped reference"


def _oracle(model: str, params: dict[str, float], t: np.ndarray) -> np.ndarray:
    """The reference run by a method other than the generator's expm."""
    if model == "DriveMotor":  # L i' = U - R i - kt w, J = 0: i(t) = i0 e^(-R t/L) + (U - kt w)/R (1 - e^(-R t/L))
        assert params["J"] == 0
        a = params["R"] / params["L"]
        i = params["i_start"] * np.exp(-a * t) - (params["U"] - params["kt"] * params["w"]) / params["R"] * np.expm1(-a * t)
        return np.column_stack([i, params["kt"] * i])
    from scipy.integrate import solve_ivp

    if model == "TorsionalCoupling":  # twist' = w1 - w2, tau2 = c twist + d (w1 - w2) = -tau1
        slip = params["w1"] - params["w2"]
        sol = solve_ivp(lambda _, x: [slip], (0.0, t[-1]), [params["twist_start"]], method="DOP853", t_eval=t,
                        rtol=1e-13, atol=1e-16)
        tau2 = params["c"] * sol.y[0] + params["d"] * slip
        return np.column_stack([sol.y[0], -tau2, tau2])
    if model == "SpeedController":  # xi' = e until kp e + ki xi reaches Umax (an event), then xi' = 0
        kp, ki, Umax, e = params["kp"], params["ki"], params["Umax"], params["wRef"] - params["w"]
        hit = lambda _, x: kp * e + ki * x[0] - Umax  # noqa: E731
        hit.terminal = True
        sol = solve_ivp(lambda _, x: [e], (0.0, t[-1]), [params["xi_start"]], method="DOP853", events=hit,
                        rtol=1e-13, atol=1e-16, dense_output=True)
        t_hit = sol.t_events[0][0]
        xi = np.where(t < t_hit, sol.sol(np.minimum(t, t_hit))[0], sol.y_events[0][0][0])
        return np.column_stack([xi, np.minimum(kp * e + ki * xi, Umax)])

    c, d, J, w, TL = (params[k] for k in ("c", "d", "J", "w", "TL"))
    sol = solve_ivp(lambda _, x: [w - x[1], (c * x[0] - d * x[1] - TL) / J], (0.0, t[-1]),
                    [params["twist_start"], params["wL_start"]], method="DOP853", t_eval=t, rtol=1e-13, atol=1e-16)
    assert sol.success
    return np.column_stack([sol.y[0], sol.y[1], -c * sol.y[0]])


@pytest.mark.parametrize("model", sorted(LINEAR))
def test_drivetrain_reference_agrees_with_an_independent_oracle(model):
    params, columns, ref = _reference(_shipped_by(model))
    error = _relative_error(_oracle(model, params, ref[:, 0])[1:], ref[1:, 1:])
    print(f"{model}: reference {error:.3g} from the oracle")
    assert error < ORACLE_TOLERANCE[model], f"{model}: the shipped reference is {error:.3g} from the oracle"
    assert np.all(np.ptp(ref[:, 1:], axis=0) > 0)  # every column moves: the comparison means something


@pytest.mark.parametrize("platform", ["linux64", "win64"])
@pytest.mark.parametrize("model", sorted(LINEAR))
def test_drivetrain_cross_check_layout_passes_fmpys_validator_and_reruns(model, platform):
    model_dir = CROSS_CHECK / platform / "pysim" / "0.1" / model
    shipped = _shipped_by(model)
    assert (model_dir / f"{model}_ref.csv").read_bytes() == shipped[f"{model}_ref.csv"]
    _, columns, ref = _reference(shipped)
    error, _ = _cross_check_rerun(model_dir, model, columns, ref)
    assert error < LINEAR[model]


# ---------------------------------------------------------------- SpurGearTorsional (tools/write_torsional_ref.py)
#: largest difference of the FMU's run from its reference (pysim's DOP853 drivetrain reference at rtol = 1e-12,
#: itself 8.9e-12 from the same at rtol = 1e-13), relative to each column's largest magnitude, by solver.
#: Measured: 8.9e-12 with the exact solver, 6.2e-9 with CVODE at its default rtol = 1e-10.
TORSIONAL_TOLERANCE = {2: 5e-11, 1: 3e-8}
#: the cross-check run (from the start state, 19 contact changes) with the default exact solver against its
#: reference (DOP853 at rtol = 1e-12, itself 1.5e-11 from the same at rtol = 1e-13; measured 1.6e-11, and the FMU is 1.3e-12
#: from the rtol = 1e-13 run)
CROSS_CHECK_TORSIONAL_TOLERANCE = 1e-10


def test_torsional_manifest_follows_the_standard():
    shipped = _shipped_by("SpurGearTorsional")
    assert _manifest_problems(_manifest(shipped), shipped) == []
    params, columns, ref = _reference(shipped)
    assert columns == ["time", "phi1", "w1", "phi2", "w2", "x"]
    assert params["tau2"] == -params["rb2"] / params["rb1"] * params["tau1"]


@pytest.mark.parametrize("solver", [2, 1], ids=["exact", "cvode"])
def test_torsional_fmu_reproduces_its_reference_result(solver):
    fmu = ROOT / "build" / "SpurGearTorsional.fmu"
    params, columns, ref = _reference(_shipped_by("SpurGearTorsional"))
    res = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_values={**params, "solver": solver},
                       stop_time=ref[-1, 0], output_interval=ref[1, 0] - ref[0, 0], output=columns[1:] + ["nContact"])
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref[:, 0], rtol=1e-12, atol=1e-15)
    error = _relative_error(np.column_stack([res[c] for c in columns[1:]])[1:], ref[1:, 1:])
    print(f"SpurGearTorsional solver {solver}: FMU {error:.3g} from the shipped reference")
    assert error < TORSIONAL_TOLERANCE[solver], f"solver {solver}: {error:.3g} from the shipped reference"
    assert res["nContact"][-1] >= 2  # the run leaves contact and comes back: the events are compared too


@pytest.mark.parametrize("platform", ["linux64", "win64"])
def test_torsional_cross_check_layout_passes_fmpys_validator_and_reruns(platform):
    """The cross-check run starts at the FMU's start state (no start values in a cross-check run), so it has
    its own reference, fmu_build/SpurGearTorsional/cross-check/SpurGearTorsional_ref.csv, by the same DOP853
    drivetrain reference; the FMU's exact solver is compared with it from the .opt and _in.csv alone."""
    model = "SpurGearTorsional"
    model_dir = CROSS_CHECK / platform / "pysim" / "0.1" / model
    committed = ROOT / "fmu_build" / model / "cross-check" / f"{model}_ref.csv"
    assert (model_dir / f"{model}_ref.csv").read_bytes() == committed.read_bytes()
    columns, ref = _result_csv(committed.read_text())
    error, res = _cross_check_rerun(model_dir, model, columns, ref, extra=("nContact",))
    print(f"SpurGearTorsional cross-check run: FMU {error:.3g} from the reference")
    assert error < CROSS_CHECK_TORSIONAL_TOLERANCE, f"{error:.3g} from the cross-check reference"
    assert ref[0, 5] == 0.0 and res["nContact"][-1] >= 2  # from inside the backlash, through contact changes

"""The flange terminals of the shaft FMUs (issue 18 item 3), terminalsAndIcons/terminalsAndIcons.xml.

Checked as shipped in build/<Model>.fmu: against the FMI 3.0 schema fmpy installs
(fmi3TerminalsAndIcons.xsd), against the FMU's own modelDescription.xml (every member is a variable,
a flange's torque and speed have opposite causalities, the members are the OSP AngularMechanicalPort
pairs of <Model>_OspModelDescription.xml), and by use: fmu_manipulation_toolbox's plug matcher,
joining the drivetrain's flanges terminal to terminal, must give exactly the variable connections of
the committed ssp/Drivetrain/SystemStructure.ssd, each joining an "outflow" torque to an "inflow" one, and a
toolbox container wired by terminal names must run bit-identically to one wired variable by variable.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmu_manipulation_toolbox.terminals import Terminals
from lxml import etree

ROOT = Path(__file__).resolve().parents[1]
ENTRY = "terminalsAndIcons/terminalsAndIcons.xml"
SCHEMA = Path(fmpy.__file__).parent / "schema" / "fmi3" / "fmi3TerminalsAndIcons.xsd"
OSP_NS = {"osp": "https://open-simulation-platform.com/OspModelDescription/1.0.1"}
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
FLANGE_KIND = "Modelica.Mechanics.Rotational.Interfaces.Flange"
#: every FMU with a shaft (SpeedController has signals only)
MODELS = ("DriveMotor", "ShaftLoad", "SpurGearTorsional", "TorsionalCoupling")


def _text(model: str) -> bytes:
    fmu = ROOT / "build" / f"{model}.fmu"
    assert fmu.exists(), f"{fmu} is missing: run `make fmu`"
    with zipfile.ZipFile(fmu) as archive:
        assert ENTRY in archive.namelist(), f"{fmu} has no {ENTRY} (mk/fmu.mk, FMU_OPTIONAL_FOLDERS)"
        return archive.read(ENTRY)


def _schema() -> etree.XMLSchema:
    assert SCHEMA.exists(), f"fmpy's FMI 3.0 schema {SCHEMA} is missing"
    return etree.XMLSchema(etree.parse(str(SCHEMA)))


def test_every_shaft_fmu_ships_terminals():
    shipped = {p.parent.parent.name for p in (ROOT / "fmu_build").glob("*/terminalsAndIcons/terminalsAndIcons.xml")}
    assert shipped == set(MODELS)


@pytest.mark.parametrize("model", MODELS)
def test_validates_against_fmpys_fmi3_schema(model):
    schema = _schema()
    document = etree.fromstring(_text(model))
    assert schema.validate(document), f"{model}: {schema.error_log}"


def test_the_schema_check_fails_on_a_broken_file():
    """The check above can fail: a terminal without its required matchingRule is refused."""
    document = etree.fromstring(_text("ShaftLoad"))
    del document.find("Terminals/Terminal").attrib["matchingRule"]
    assert not _schema().validate(document)


@pytest.mark.parametrize("model", MODELS)
def test_members_are_the_osp_ports_with_opposite_causalities(model):
    variables = {v.name: v for v in read_model_description(str(ROOT / "build" / f"{model}.fmu")).modelVariables}
    terminals = etree.fromstring(_text(model)).findall("Terminals/Terminal")
    found = {}
    for terminal in terminals:
        assert terminal.get("matchingRule") == "plug" and terminal.get("terminalKind") == FLANGE_KIND
        members = {m.get("memberName"): m for m in terminal.findall("TerminalMemberVariable")}
        assert sorted(members) == ["tau", "w"], f"{model} {terminal.get('name')}: members {sorted(members)}"
        for member in members.values():
            assert member.get("variableName") in variables, f"{model}: {member.get('variableName')} is not a variable"
        torque, speed = (variables[members[k].get("variableName")] for k in ("tau", "w"))
        assert {torque.causality, speed.causality} == {"input", "output"}
        assert (torque.unit, speed.unit) == ("N.m", "rad/s")
        assert members["w"].get("variableKind") == "signal"
        assert members["tau"].get("variableKind") in ("inflow", "outflow")
        found[terminal.get("name")] = (torque.name, speed.name)
    osp = etree.parse(str(ROOT / "fmu_build" / model / f"{model}_OspModelDescription.xml"))
    ports = {
        port.get("name"): (port.find("osp:Torque/osp:Variable", OSP_NS).get("ref"),
                           port.find("osp:AngularVelocity/osp:Variable", OSP_NS).get("ref"))
        for port in osp.findall(".//osp:AngularMechanicalPort", OSP_NS)
    }
    assert found == ports


def _terminals(model: str, tmp_path: Path) -> Terminals:
    folder = tmp_path / model
    (folder / "terminalsAndIcons").mkdir(parents=True)
    (folder / ENTRY).write_bytes(_text(model))
    return Terminals(folder)


def test_plug_connecting_the_drivetrain_gives_the_ssd_connections(tmp_path):
    """motor.flange to gear.flange1 and shaft.flange to gear.flange2 (the drivetrain of
    ssp/Drivetrain, motor with J = 0), joined by the toolbox's plug rule, are the .ssd's four
    connections; each joins an outflow torque (what one FMU applies) to an inflow (what the other
    receives), so that the plain assignment of the .ssd is the torque balance."""
    elements = {"motor": "DriveMotor", "gear": "SpurGearTorsional", "shaft": "ShaftLoad"}
    terminals = {name: _terminals(model, tmp_path) for name, model in elements.items()}
    kinds = {
        (name, m.get("variableName")): m.get("variableKind")
        for name, model in elements.items()
        for m in etree.fromstring(_text(model)).iter("TerminalMemberVariable")
    }
    links = set()
    for (a, ta), (b, tb) in ((("motor", "flange"), ("gear", "flange1")), (("shaft", "flange"), ("gear", "flange2"))):
        for va, vb in terminals[a][ta].connect(terminals[b][tb]):
            links.add(frozenset({(a, va), (b, vb)}))
    ssd = etree.parse(str(ROOT / "ssp" / "Drivetrain" / "SystemStructure.ssd"))
    expected = {
        frozenset({(c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector"))})
        for c in ssd.findall(".//ssd:Connection", SSD_NS)
    }
    assert links == expected
    for link in links:
        link_kinds = sorted(kinds[end] for end in link)
        assert link_kinds in (["signal", "signal"], ["inflow", "outflow"]), f"{sorted(link)}: {link_kinds}"


def test_plug_refuses_a_flange_with_other_members(tmp_path):
    """The plug rule the terminals rely on joins only equal member sets (why no angle is a member)."""
    gear = _terminals("SpurGearTorsional", tmp_path)
    shaft = _terminals("ShaftLoad", tmp_path)
    shaft["flange"].members["phi"] = "twist"
    assert gear["flange2"].connect(shaft["flange"]) == []


#: the signals compared between the two containers (embedded FMU, variable)
CONTAINER_SIGNALS = (("DriveMotor", "i"), ("SpurGearTorsional", "w1"), ("SpurGearTorsional", "w2"),
                     ("SpurGearTorsional", "x"), ("ShaftLoad", "twist"), ("ShaftLoad", "wL"))


def _container(directory: Path, name: str, by_terminals: bool) -> Path:
    """The drivetrain (motor with J = 0, gear pair, shaft and load, at their start values) as an
    fmu-manipulation-toolbox container, its flanges joined by terminal names or variable by variable."""
    import contextlib
    import io
    import logging

    from fmu_manipulation_toolbox.assembly import AssemblyNode

    logging.getLogger("fmu_manipulation_toolbox").setLevel(logging.CRITICAL)
    node = AssemblyNode(name, step_size=1e-4, auto_link=False, auto_input=False, auto_output=False)
    for model in ("DriveMotor", "SpurGearTorsional", "ShaftLoad"):
        node.add_fmu(f"{model}.fmu")
    if by_terminals:
        node.add_link("DriveMotor.fmu", "flange", "SpurGearTorsional.fmu", "flange1")
        node.add_link("ShaftLoad.fmu", "flange", "SpurGearTorsional.fmu", "flange2")
    else:
        node.add_link("DriveMotor.fmu", "tau", "SpurGearTorsional.fmu", "tau1")
        node.add_link("SpurGearTorsional.fmu", "w1", "DriveMotor.fmu", "w")
        node.add_link("ShaftLoad.fmu", "tau", "SpurGearTorsional.fmu", "tau2")
        node.add_link("SpurGearTorsional.fmu", "w2", "ShaftLoad.fmu", "w")
    for model, variable in CONTAINER_SIGNALS:
        node.add_output(f"{model}.fmu", variable, f"{model}_{variable}")
    with contextlib.redirect_stdout(io.StringIO()):
        node.make_fmu(directory)
    return directory / name


def test_a_container_wired_by_terminals_runs_as_one_wired_by_variables(tmp_path):
    """The issue's check: fmu-manipulation-toolbox joins two flanges given by terminal name (its plug
    rule), and the container runs bit-identically to the one wired by the four variable links."""
    from fmpy import simulate_fmu

    for model in ("DriveMotor", "SpurGearTorsional", "ShaftLoad"):
        (tmp_path / f"{model}.fmu").write_bytes((ROOT / "build" / f"{model}.fmu").read_bytes())
    keys = [f"{model}_{variable}" for model, variable in CONTAINER_SIGNALS]
    runs = [simulate_fmu(str(_container(tmp_path, name, by_terminals)), stop_time=0.02, output_interval=1e-4, output=keys)
            for name, by_terminals in (("ByTerminals.fmu", True), ("ByVariables.fmu", False))]
    for key in keys:
        assert runs[0][key].tobytes() == runs[1][key].tobytes(), f"{key} differs"
        assert np.ptp(runs[0][key]) > 0, f"{key} does not move: the comparison means nothing"

"""SSP 1.0 packages of a :class:`~pysim.drivetrain.system.System`.

:func:`write_ssp` writes ``SystemStructure.ssd`` beside a ``resources/`` folder
holding the FMUs (the layout libcosim reads as a directory) and zips the same
files into ``<name>.ssp`` (the archive Ecos, fmpy and fmu-manipulation-toolbox
read).  Parameters are bound inline (``ssd:ParameterBindings`` with an
``ssv:ParameterSet``), and ``ssd:Units`` defines every unit a connector carries (from the
FMUs' UnitDefinitions).  Every connection joins two components: libcosim 0.x
refuses a connection to the system boundary (no ``endElement``), so engines
read results from the components' variables, not from system connectors.

:func:`check_ssp` reads the archive back with fmpy's SSP reader, which
validates it against the SSP 1.0 schema.
"""

from __future__ import annotations

import shutil
import zipfile
from dataclasses import dataclass
from pathlib import Path

from fmpy import read_model_description
from lxml import etree

from pysim.drivetrain.system import System

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NSMAP = {"ssd": SSD_NS, "ssc": SSC_NS, "ssv": SSV_NS}
SSD_FILE = "SystemStructure.ssd"
RESOURCES = "resources"
#: Name of every component's inline parameter set: Ecos applies bound values
#: only for the parameter set named at initialisation, so all share one name.
PARAMETER_SET = "parameters"

#: FMI causality -> SSP connector kind.
_KIND = {"input": "input", "output": "output", "parameter": "parameter",
         "calculatedParameter": "calculatedParameter"}


@dataclass(frozen=True)
class SspPackage:
    """Where :func:`write_ssp` put a system.

    Attributes
    ----------
    directory : pathlib.Path
        Folder with ``SystemStructure.ssd`` and ``resources/``.
    archive : pathlib.Path
        The same content as an ``.ssp`` zip archive.
    """

    directory: Path
    archive: Path

    @property
    def ssd(self) -> Path:
        """The ``SystemStructure.ssd`` file."""
        return self.directory / SSD_FILE


def _ssd(tag: str) -> str:
    return f"{{{SSD_NS}}}{tag}"


def _ssc(tag: str) -> str:
    return f"{{{SSC_NS}}}{tag}"


def _ssv(tag: str) -> str:
    return f"{{{SSV_NS}}}{tag}"


#: SSP 1.0 knows the FMI 2.0 type names: an FMI 3.0 variable's type as SSP 1.0 writes it.
SSP_TYPE = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer", "Int16": "Integer",
            "Int8": "Integer", "UInt32": "Integer", "UInt16": "Integer", "UInt8": "Integer"}


def _value_element(parent: etree._Element, namespace_tag, type_name: str, value=None, unit: str | None = None) -> None:
    type_name = SSP_TYPE.get(type_name, type_name)
    e = etree.SubElement(parent, namespace_tag(type_name))
    if value is not None:
        e.set("value", str(int(value)) if type_name == "Integer" else
              ("true" if value else "false") if type_name == "Boolean" else repr(float(value)))
    if unit:
        e.set("unit", unit)


def write_ssp(system: System, directory: Path) -> SspPackage:
    """Write ``system`` as an SSP package in ``directory`` (created or emptied).

    Parameters
    ----------
    system : System
        The system to write.
    directory : pathlib.Path
        Output folder; ``<directory>/<system.name>.ssp`` is the archive.

    Returns
    -------
    SspPackage
        The written files.
    """
    directory = Path(directory)
    if directory.exists():
        shutil.rmtree(directory)
    (directory / RESOURCES).mkdir(parents=True)
    variables, unit_definitions = {}, {}
    for comp in system.components:
        md = read_model_description(str(comp.fmu))
        variables[comp.name] = {v.name: v for v in md.modelVariables}
        unit_definitions.update({u.name: u for u in md.unitDefinitions})
        shutil.copyfile(comp.fmu, directory / RESOURCES / Path(comp.fmu).name)

    def variable(component: str, name: str):
        try:
            return variables[component][name]
        except KeyError:
            raise ValueError(f"component {component!r} ({system.component(component).fmu.name}) "
                             f"has no variable {name!r}") from None

    root = etree.Element(_ssd("SystemStructureDescription"), nsmap=NSMAP, version="1.0", name=system.name)
    sys_el = etree.SubElement(root, _ssd("System"), name=system.name)
    elements = etree.SubElement(sys_el, _ssd("Elements"))
    for comp in system.components:
        el = etree.SubElement(elements, _ssd("Component"), name=comp.name,
                              type="application/x-fmu-sharedlibrary", source=f"{RESOURCES}/{Path(comp.fmu).name}")
        used = [c.source_variable for c in system.connections if c.source == comp.name]
        used += [c.target_variable for c in system.connections if c.target == comp.name]
        if used:
            conns = etree.SubElement(el, _ssd("Connectors"))
            for name in dict.fromkeys(used):
                v = variable(comp.name, name)
                c = etree.SubElement(conns, _ssd("Connector"), name=name, kind=_KIND[v.causality])
                _value_element(c, _ssc, v.type, unit=v.unit)
        if comp.parameters:
            binding = etree.SubElement(etree.SubElement(el, _ssd("ParameterBindings")), _ssd("ParameterBinding"))
            pset = etree.SubElement(etree.SubElement(binding, _ssd("ParameterValues")), _ssv("ParameterSet"),
                                    version="1.0", name=PARAMETER_SET)
            params = etree.SubElement(pset, _ssv("Parameters"))
            for name, value in comp.parameters.items():
                v = variable(comp.name, name)
                p = etree.SubElement(params, _ssv("Parameter"), name=name)
                _value_element(p, _ssv, v.type, value=value)
    if system.connections:
        conn_el = etree.SubElement(sys_el, _ssd("Connections"))
        for c in system.connections:
            etree.SubElement(conn_el, _ssd("Connection"), startElement=c.source, startConnector=c.source_variable,
                             endElement=c.target, endConnector=c.target_variable)
    _write_units(root, sys_el, unit_definitions)
    etree.ElementTree(root).write(str(directory / SSD_FILE), xml_declaration=True, encoding="UTF-8",
                                  pretty_print=True)
    archive = directory / f"{system.name}.ssp"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(directory / SSD_FILE, SSD_FILE)
        for fmu_name in dict.fromkeys(Path(comp.fmu).name for comp in system.components):  # once per FMU file
            z.write(directory / RESOURCES / fmu_name, f"{RESOURCES}/{fmu_name}")
    return SspPackage(directory, archive)


#: SI base units of an FMI/SSP BaseUnit element, in the schema's attribute order.
_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _write_units(root: etree._Element, system_element: etree._Element, definitions: dict) -> None:
    """``ssd:Units``: every unit a connector of the system carries, defined as in its FMU (SSP 1.0
    requires a definition for each unit referenced)."""
    used = sorted({c.get("unit") for c in system_element.iter(_ssc("Real")) if c.get("unit")})
    if not used:
        return
    units = etree.Element(_ssd("Units"))
    system_element.addnext(units)
    for name in used:
        if name not in definitions:
            raise ValueError(f"unit {name!r} of a connector has no UnitDefinition in its FMU")
        base = definitions[name].baseUnit
        unit = etree.SubElement(units, _ssc("Unit"), name=name)
        attributes = {k: str(getattr(base, k)) for k in _BASE_UNITS if base is not None and getattr(base, k)}
        if base is not None and base.factor != 1.0:
            attributes["factor"] = repr(base.factor)
        if base is not None and base.offset != 0.0:
            attributes["offset"] = repr(base.offset)
        etree.SubElement(unit, _ssc("BaseUnit"), **attributes)


def check_ssp(archive: Path):
    """Read an SSP archive with fmpy, validating it against the SSP 1.0 schema.

    Returns
    -------
    fmpy.ssp.ssd.SystemStructureDescription
        fmpy's view of the package (raises when the file is not valid SSP).
    """
    from fmpy.ssp.ssd import read_ssd

    return read_ssd(str(archive), validate=True)

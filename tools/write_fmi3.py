"""Write a model's FMI 3.0 description from its FMI 2.0 one, so that the two cannot drift.

Usage: python tools/write_fmi3.py MODEL_DIR OUT_DIR [EXTRA.c ...]

EXTRA.c: C files the build adds to every model (fmu_build/shared/), listed in the build description too.

MODEL_DIR is fmu_build/<Model>/ with the FMI 2.0 ``modelDescription.xml`` (the one variable
table: every name, value reference, causality, variability, initial, unit, start, min, max and
description) and ``fmi3.json``, the FMI 3.0 supplement: which FMI 2.0 scalars become one array
(``arrays``: name, description, dimensions and the element names, or a ``prefix`` whose
elements are ``prefix[1]`` ... in order), the event-indicator array (``event_indicators``:
name and description; FMI 3.0 lists event indicators as variables), the Co-Simulation
capabilities (``co_simulation``: attributes added to the FMI 3.0 CoSimulation element) and the
FMI 2.0 source files that are not part of the FMI 3.0 FMU (``exclude_sources``).

OUT_DIR receives
- ``modelDescription.xml``: FMI 3.0, Real -> Float64, Integer -> Int32, every scalar with its
  FMI 2.0 value reference and attributes; an array takes its first element's value reference,
  the event-indicator array the first free one (N_VALUE_REFERENCES);
- ``sources/buildDescription.xml``: the C files of the FMI 3.0 build (the FMI 2.0 SourceFiles
  with fmi2Functions.c replaced by fmi3Functions.c, less ``exclude_sources``);
- ``sources/fmi3_variables.h``: the arrays' value references and element value references and
  the event-indicator array's value reference, for common/fmi3Functions.c;
- ``sources.txt``: the C files, one per line, for the Makefile.
"""
from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

TYPE_NAMES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
# what each FMI 2.0 interface attribute is called in FMI 3.0 (absent: dropped)
INTERFACE_ATTRIBUTES = {
    "modelIdentifier": "modelIdentifier",
    "canGetAndSetFMUstate": "canGetAndSetFMUState",
    "canSerializeFMUstate": "canSerializeFMUState",
    "providesDirectionalDerivative": "providesDirectionalDerivatives",
    "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize",
    "maxOutputDerivativeOrder": "maxOutputDerivativeOrder",
    "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess",
}
VARIABLE_ATTRIBUTES = ("name", "valueReference", "description", "causality", "variability", "initial")
TYPE_ATTRIBUTES = ("unit", "start", "min", "max", "nominal")


@dataclass(frozen=True)
class Scalar:
    """One FMI 2.0 ScalarVariable."""

    index: int
    vr: int
    type_name: str
    attributes: dict
    type_attributes: dict


@dataclass(frozen=True)
class Array:
    """One FMI 3.0 array made of FMI 2.0 scalars (row-major)."""

    name: str
    description: str
    dimensions: tuple
    elements: tuple  # Scalar, in row-major order


def read_scalars(root: ET.Element) -> list[Scalar]:
    scalars = []
    for index, sv in enumerate(root.find("ModelVariables").findall("ScalarVariable"), start=1):
        (typed,) = list(sv)
        scalars.append(Scalar(index, int(sv.get("valueReference")), typed.tag, dict(sv.attrib), dict(typed.attrib)))
    return scalars


def read_arrays(supplement: dict, by_name: dict) -> list[Array]:
    arrays = []
    for spec in supplement.get("arrays", []):
        dims = tuple(int(d) for d in spec["dimensions"])
        count = 1
        for d in dims:
            count *= d
        names = spec.get("elements") or [f"{spec['prefix']}[{i}]" for i in range(1, count + 1)]
        if len(names) != count:
            raise SystemExit(f"array {spec['name']}: {len(names)} elements for dimensions {dims}")
        elements = tuple(by_name[n] for n in names)
        first = elements[0]
        for e in elements[1:]:
            for key in ("causality", "variability", "initial"):
                if e.attributes.get(key) != first.attributes.get(key):
                    raise SystemExit(f"array {spec['name']}: {e.attributes['name']} differs in {key}")
            for key in ("unit", "min", "max"):
                if e.type_attributes.get(key) != first.type_attributes.get(key):
                    raise SystemExit(f"array {spec['name']}: {e.attributes['name']} differs in {key}")
        arrays.append(Array(spec["name"], spec["description"], dims, elements))
    return arrays


def attrs(pairs: list[tuple[str, str]]) -> str:
    return "".join(f" {k}={quoteattr(v)}" for k, v in pairs if v is not None)


def variable_xml(s: Scalar, vr_of_index: dict) -> str:
    tag = TYPE_NAMES[s.type_name]
    pairs = [(k, s.attributes.get(k)) for k in VARIABLE_ATTRIBUTES]
    pairs += [(k, s.type_attributes.get(k)) for k in TYPE_ATTRIBUTES]
    if "derivative" in s.type_attributes:
        pairs.append(("derivative", str(vr_of_index[int(s.type_attributes["derivative"])])))
    return f"    <{tag}{attrs(pairs)}/>"


def array_xml(a: Array) -> str:
    first = a.elements[0]
    tag = TYPE_NAMES[first.type_name]
    pairs = [("name", a.name), ("valueReference", str(first.vr)), ("description", a.description)]
    pairs += [(k, first.attributes.get(k)) for k in ("causality", "variability", "initial")]
    pairs += [(k, first.type_attributes.get(k)) for k in ("unit", "min", "max")]
    starts = [e.type_attributes.get("start") for e in a.elements]
    if any(v is not None for v in starts):
        pairs.append(("start", " ".join(starts)))
    dims = "".join(f'<Dimension start="{d}"/>' for d in a.dimensions)
    return f"    <{tag}{attrs(pairs)}>{dims}</{tag}>"


def interface_xml(tag: str, fmi2: ET.Element, extra: dict) -> str:
    pairs = [(INTERFACE_ATTRIBUTES[k], v) for k, v in fmi2.attrib.items() if k in INTERFACE_ATTRIBUTES]
    if fmi2.get("providesDirectionalDerivative") == "true":
        pairs.append(("providesAdjointDerivatives", "true"))
    if tag == "ModelExchange":
        pairs.append(("needsCompletedIntegratorStep", "false"))
    pairs += [(k, "true" if v is True else "false" if v is False else str(v)) for k, v in extra.items()]
    return f"  <{tag}{attrs(pairs)}/>"


def main(model_dir: Path, out_dir: Path, extra_sources: list[str]) -> None:
    root = ET.parse(model_dir / "modelDescription.xml").getroot()
    supplement = json.loads((model_dir / "fmi3.json").read_text())
    scalars = read_scalars(root)
    by_name = {s.attributes["name"]: s for s in scalars}
    vr_of_index = {s.index: s.vr for s in scalars}
    arrays = read_arrays(supplement, by_name)
    array_of_vr = {e.vr: a for a in arrays for e in a.elements}
    n_value_references = max(s.vr for s in scalars) + 1
    n_event_indicators = int(root.get("numberOfEventIndicators", "0"))
    indicators = supplement.get("event_indicators")
    if n_event_indicators and not indicators:
        raise SystemExit(f"{model_dir}: {n_event_indicators} event indicators, fmi3.json names none")

    # the FMI 3.0 value reference standing for an FMI 2.0 index in ModelStructure
    def unknown_vr(index: int) -> int:
        vr = vr_of_index[index]
        return array_of_vr[vr].elements[0].vr if vr in array_of_vr else vr

    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    head = [(k, root.get(k)) for k in ("modelName",)]
    head += [("instantiationToken", root.get("guid")), ("description", root.get("description"))]
    head += [("generationTool", "tools/write_fmi3.py from the FMI 2.0 modelDescription.xml and fmi3.json")]
    head += [("variableNamingConvention", root.get("variableNamingConvention"))]
    lines.append(f'<fmiModelDescription fmiVersion="3.0"{attrs(head)}>')
    me, cs = root.find("ModelExchange"), root.find("CoSimulation")
    if me is not None:
        lines.append(interface_xml("ModelExchange", me, supplement.get("model_exchange", {})))
    if cs is not None:
        lines.append(interface_xml("CoSimulation", cs, supplement.get("co_simulation", {})))
    for section in ("UnitDefinitions", "LogCategories", "DefaultExperiment"):
        element = root.find(section)
        if element is not None:
            ET.indent(element, space="  ", level=1)
            lines.append("  " + ET.tostring(element, encoding="unicode").strip())
    lines.append("  <ModelVariables>")
    done = set()
    for s in scalars:
        if s.vr in array_of_vr:
            a = array_of_vr[s.vr]
            if a.name not in done:
                lines.append(array_xml(a))
                done.add(a.name)
            continue
        lines.append(variable_xml(s, vr_of_index))
    if n_event_indicators:
        pairs = [("name", indicators["name"]), ("valueReference", str(n_value_references)),
                 ("description", indicators["description"]), ("causality", "local"), ("variability", "continuous")]
        lines.append(f'    <Float64{attrs(pairs)}><Dimension start="{n_event_indicators}"/></Float64>')
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    structure = root.find("ModelStructure")
    for fmi2_tag, fmi3_tag in (("Outputs", "Output"), ("Derivatives", "ContinuousStateDerivative"),
                               ("InitialUnknowns", "InitialUnknown")):
        element = structure.find(fmi2_tag)
        seen = []
        for unknown in (element.findall("Unknown") if element is not None else []):
            vr = unknown_vr(int(unknown.get("index")))
            if vr in seen:
                continue
            seen.append(vr)
            pairs = [("valueReference", str(vr))]
            if unknown.get("dependencies") is not None:
                deps = []
                for i in unknown.get("dependencies").split():
                    d = unknown_vr(int(i))
                    if d not in deps:
                        deps.append(d)
                pairs.append(("dependencies", " ".join(str(d) for d in deps)))
            lines.append(f"    <{fmi3_tag}{attrs(pairs)}/>")
    if n_event_indicators:
        lines.append(f'    <EventIndicator valueReference="{n_value_references}"/>')
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "modelDescription.xml").write_text("\n".join(lines) + "\n")

    # the C files of the FMI 3.0 build
    fmi2_sources = [f.get("name") for f in (cs if cs is not None else me).find("SourceFiles").findall("File")]
    exclude = set(supplement.get("exclude_sources", []))
    sources = ["fmi3Functions.c" if f == "fmi2Functions.c" else f for f in fmi2_sources if f not in exclude]
    sources += [f for f in extra_sources if f not in sources]
    identifier = (cs if cs is not None else me).get("modelIdentifier")
    files = "\n".join(f'      <SourceFile name="{f}"/>' for f in sources)
    (out_dir / "sources").mkdir(exist_ok=True)
    (out_dir / "sources" / "buildDescription.xml").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
        f'  <BuildConfiguration modelIdentifier="{identifier}" description="all C files of sources/, flat; '
        'link SUNDIALS CVODE and define FMU_WITH_CVODE for solver = 1">\n'
        f'    <SourceFileSet language="C11">\n{files}\n    </SourceFileSet>\n'
        "  </BuildConfiguration>\n</fmiBuildDescription>\n")
    (out_dir / "sources.txt").write_text("\n".join(sources) + "\n")

    # the value-reference map of common/fmi3Functions.c (each table ends with a sentinel)
    heads = [a.elements[0].vr for a in arrays]
    firsts, counts, elements = [], [], []
    for a in arrays:
        firsts.append(len(elements))
        counts.append(len(a.elements))
        elements += [e.vr for e in a.elements]

    def table(name: str, values: list[int]) -> str:
        return f"static const unsigned {name}[] = {{{', '.join(str(v) for v in values + [0])}}};"

    header = [
        f"/* {identifier}'s FMI 3.0 value references, written by tools/write_fmi3.py from",
        " * modelDescription.xml and fmi3.json: do not edit. Arrays: "
        + (", ".join(f"{a.name} (vr {a.elements[0].vr}, {'x'.join(map(str, a.dimensions))})" for a in arrays)
           or "none") + ". */",
        "#ifndef FMI3_VARIABLES_H", "#define FMI3_VARIABLES_H",
        table("fmi3_array_vr", heads), table("fmi3_array_first", firsts), table("fmi3_array_count", counts),
        table("fmi3_array_elements", elements),
    ]
    if n_event_indicators:
        header.append(f"#define FMI3_EVENT_INDICATORS_VR {n_value_references}u")
    header += ["#endif", ""]
    (out_dir / "sources" / "fmi3_variables.h").write_text("\n".join(header))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]), Path(sys.argv[2]), [Path(f).name for f in sys.argv[3:]])

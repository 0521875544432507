"""The C importer checks' own plumbing (the checks themselves run in `make ctest`).

The variable list the C harness reads is compared with the modelDescription.xml
read independently (ElementTree, not fmpy), and the harness must hold a case
for every item of issue 12 for the project's FMU.
"""

import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "c"))

import write_vars  # noqa: E402

#: every model's FMU as make fmu builds it (named from fmu_build/, so a missing one fails instead of dropping out)
FMUS = [ROOT / "build" / f"{p.parent.name}.fmu" for p in sorted((ROOT / "fmu_build").glob("*/modelDescription.xml"))]
HARNESS = ROOT / "build" / "ctest" / "bin" / "harness"
TYPE_CODES = {"Real": "R", "Integer": "I", "Boolean": "B", "String": "S", "Enumeration": "E"}


def xml_variables(fmu: Path) -> list[dict[str, str]]:
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = []
    for sv in root.find("ModelVariables"):
        typed = next(iter(sv))
        out.append(
            {
                "vr": sv.get("valueReference"),
                "type": TYPE_CODES[typed.tag],
                "causality": sv.get("causality", "local"),
                "variability": sv.get("variability", "continuous"),
                "start": typed.get("start"),
                "min": typed.get("min"),
                "max": typed.get("max"),
                "name": sv.get("name"),
            }
        )
    return out


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_variable_list_matches_model_description(fmu: Path) -> None:
    assert fmu.exists(), f"{fmu} is missing: `make fmu` builds it"
    rows = [line.split(" ", 10) for line in write_vars.lines(str(fmu)) if line.startswith("var ")]
    expected = xml_variables(fmu)
    assert len(rows) == len(expected)
    for row, ref in zip(rows, expected):
        _, vr, code, causality, variability, _initial, start, vmin, vmax, _der, name = row
        assert (vr, code, causality, variability, name) == (
            ref["vr"], ref["type"], ref["causality"], ref["variability"], ref["name"]
        )
        for got, want in ((start, ref["start"]), (vmin, ref["min"]), (vmax, ref["max"])):
            if want is None:
                assert got == "-"
            elif code in "RIE":
                assert float(got) == float(want)


def test_harness_has_a_case_for_every_issue_12_item() -> None:
    if not HARNESS.exists():
        pytest.fail(f"{HARNESS} is not built: run `make ctest-build` (make test does)", pytrace=False)
    names = subprocess.run(
        [str(HARNESS), "--vars", str(ROOT / "build/SpurGearPair.vars"), "--fmu-dir",
         str(ROOT / "build/ctest/SpurGearPair"), "--list"],
        check=True, capture_output=True, text=True,
    ).stdout
    for item in range(1, 8):
        assert f"issue 12.{item}" in names, item


def test_the_one_accepted_non_finite_read_is_exactly_inf_with_a_logged_warning(tmp_path: Path) -> None:
    """The rule of tests/c/README.md: +-inf with fmi2Warning and a logged warning passes, nothing looser."""
    import fmpy

    fmi_include = Path(fmpy.__file__).parent / "c-code"
    program = tmp_path / "rule_check"
    c = ROOT / "tests" / "c"
    subprocess.run(["gcc", "-std=c11", "-D_GNU_SOURCE", "-Wall", "-Wextra", "-Werror", f"-I{c}", f"-I{fmi_include}",
                    "-o", str(program), str(c / "rule_check.c"), str(c / "importer.c"), str(c / "vars.c"),
                    str(c / "platform.c"), "-ldl",
                    "-lm"], check=True)
    out = subprocess.run([str(program)], capture_output=True, text=True)
    print(out.stdout)
    assert out.returncode == 0 and out.stdout.count("ok ") == 6, out.stdout


@pytest.mark.parametrize("model, items", [
    ("SpurGearPair", ("23.1", "23.2", "23.7", "23.8", "23.9")),
    ("SpurGearTorsional", ("23.2", "23.6", "23.7", "23.8", "23.9")),
    ("DriveMotor", ("23.3", "23.6", "23.8")),
    ("ShaftLoad", ("23.4", "23.5", "23.6")),
])
def test_harness_has_the_issue_23_cases(model: str, items: tuple[str, ...]) -> None:
    if not HARNESS.exists():
        pytest.fail(f"{HARNESS} is not built: run `make ctest-build` (make test does)", pytrace=False)
    names = subprocess.run(
        [str(HARNESS), "--vars", str(ROOT / f"build/{model}.vars"), "--fmu-dir", str(ROOT / f"build/ctest/{model}"),
         "--list"], check=True, capture_output=True, text=True,
    ).stdout
    for item in items:
        assert f"issue {item}" in names, (model, item)

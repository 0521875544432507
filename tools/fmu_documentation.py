"""Write an FMU's documentation/index.html at build time (issue 18 item 4).

Usage: python tools/fmu_documentation.py <Model> <out-dir>   (mk/fmu.mk runs it for every FMU)

The page is the committed prose fmu_build/<Model>/documentation/index.html (what the model is) with two
sections generated before its </body>, so that they cannot drift from what the FMU ships:

- "Variables": a table of every variable of fmu_build/<Model>/modelDescription.xml (name, causality,
  variability, unit, start, min, max, description), read with fmpy;
- "Reference result", where the model ships one (extra/org.fmi-standard.fmi-ls-ref/<Model>_ref.csv):
  a plot of every column of the CSV over time, reference_result.svg, drawn with matplotlib, and a link
  to the CSV inside the FMU.

The SVG is reproducible (fixed hash salt, no date), so a rebuild writes the same bytes.
"""

from __future__ import annotations

import csv
import html
import sys
from pathlib import Path

from fmpy import read_model_description

ROOT = Path(__file__).resolve().parents[1]
#: where a model's FMI-LS-REF files live, in fmu_build/<Model>/ and in the FMU
REF_DIR = Path("extra") / "org.fmi-standard.fmi-ls-ref"
PLOT_NAME = "reference_result.svg"
COLUMNS = ("name", "causality", "variability", "unit", "start", "min", "max", "description")
END_OF_BODY = "</body>"


def _cell(value) -> str:
    return "" if value is None else html.escape(str(value))


def variables_table(model_description: Path) -> str:
    """The HTML table of every variable of ``model_description``, in its order."""
    md = read_model_description(str(model_description))
    header = "".join(f"<th>{c}</th>" for c in COLUMNS)
    rows = []
    for variable in md.modelVariables:
        declared = variable.declaredType
        unit = variable.unit or (declared.unit if declared is not None else None)
        values = (variable.name, variable.causality, variable.variability, unit, variable.start,
                  variable.min, variable.max, variable.description)
        rows.append("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in values) + "</tr>")
    return (f"<h2>Variables</h2>\n<p>Generated from this FMU's modelDescription.xml ({len(rows)} variables).</p>\n"
            f'<table border="1" cellspacing="0" cellpadding="2">\n<tr>{header}</tr>\n' + "\n".join(rows) + "\n</table>\n")


def plot_reference(csv_path: Path, svg_path: Path, model: str) -> list[str]:
    """Plot every column of the reference CSV over its first column (time) into ``svg_path``;
    returns the plotted column names."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = model  # reproducible ids
    import matplotlib.pyplot as plt

    with csv_path.open() as f:
        rows = list(csv.reader(f))
    names, data = rows[0], [[float(x) for x in row] for row in rows[1:]]
    columns = list(zip(*data))
    fig, axes = plt.subplots(len(names) - 1, 1, sharex=True, figsize=(7, 1.8 * (len(names) - 1) + 0.6), squeeze=False)
    for axis, name, values in zip(axes[:, 0], names[1:], columns[1:]):
        axis.plot(columns[0], values, ".-", lw=0.8, ms=3)
        axis.set_ylabel(name)
        axis.grid(True, lw=0.3)
    axes[-1, 0].set_xlabel(names[0])
    axes[0, 0].set_title(f"{model}: reference result ({csv_path.name})")
    fig.tight_layout()
    fig.savefig(svg_path, format="svg", metadata={"Date": None})
    plt.close(fig)
    return names[1:]


def write_index(model: str, out_dir: Path) -> Path:
    """Write ``out_dir``/index.html (and the reference plot where a reference exists) for ``model``."""
    source = ROOT / "fmu_build" / model
    prose = (source / "documentation" / "index.html").read_text()
    if prose.count(END_OF_BODY) != 1:
        raise SystemExit(f"fmu_documentation: {source}/documentation/index.html must have one {END_OF_BODY}")
    generated = variables_table(source / "modelDescription.xml")
    ref_csv = source / REF_DIR / f"{model}_ref.csv"
    out_dir.mkdir(parents=True, exist_ok=True)
    if ref_csv.exists():
        plotted = plot_reference(ref_csv, out_dir / PLOT_NAME, model)
        generated += (f"<h2>Reference result</h2>\n<p>{', '.join(html.escape(n) for n in plotted)} over time from "
                      f"<code>{REF_DIR.as_posix()}/{ref_csv.name}</code> in this FMU (its manifest there names the "
                      f'parameters of the run).</p>\n<p><img src="{PLOT_NAME}" alt="reference result of {model}"></p>\n')
    index = out_dir / "index.html"
    index.write_text(prose.replace(END_OF_BODY, generated + END_OF_BODY))
    return index


def main(argv: list[str]) -> int:
    if len(argv) != 2 or not (ROOT / "fmu_build" / argv[0] / "modelDescription.xml").exists():
        print("usage: fmu_documentation.py <Model> <out-dir>, <Model> a folder of fmu_build/ with a modelDescription.xml",
              file=sys.stderr)
        return 2
    write_index(argv[0], Path(argv[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

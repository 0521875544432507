"""Write the command-line arguments of tests/c/fmi3_check.c for one FMI 3.0 FMU: the
instantiation token, the default experiment's stop time and step size, and VR:COUNT for every
Float64 variable (arrays with their number of values), from the FMU's modelDescription.xml.

Usage: python tests/c/write_fmi3_args.py FMU OUT
"""
import sys

import numpy as np
from fmpy import read_model_description

md = read_model_description(sys.argv[1])
experiment = md.defaultExperiment
stop = float(experiment.stopTime) if experiment and experiment.stopTime else 1.0
step = float(experiment.stepSize) if experiment and experiment.stepSize else stop / 100.0
stop = min(stop, 100 * step)  # a hundred communication steps: seconds under valgrind
counts = [f"{v.valueReference}:{int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1}"
          for v in md.modelVariables if v.type == "Float64"]
with open(sys.argv[2], "w") as out:
    out.write(f"'{md.guid}' {stop!r} {step!r} " + " ".join(counts) + "\n")

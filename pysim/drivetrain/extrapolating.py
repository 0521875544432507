"""A minimal Jacobi master with first-order input extrapolation, to exercise the FMUs' input derivatives.

None of the three engines sets input derivatives in fixed-step runs (their
results agree to the digit with held inputs), so the first-order-hold
accuracy of ``canInterpolateInputs`` is measured with this master: at each
communication point it reads every output, sets each input to the connected
output and its derivative to the backward difference of that output over the
last step (zero on the first step), then steps every FMU (Jacobi).  It reads
the same :class:`~pysim.drivetrain.system.System` the SSP file is written
from.  ``hold=True`` gives the same master without derivatives.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from pysim.drivetrain.engines import RunResult, Signal, _n_steps, end_instances
from pysim.drivetrain.system import System


class _Instance:
    def __init__(self, component) -> None:
        md = read_model_description(str(component.fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(component.fmu)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in component.parameters.items():
            if self.types[name] == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.fmu.exitInitializationMode()

    def get(self, name: str) -> float:
        if self.types[name] == "Integer":
            return float(self.fmu.getInteger([self.vr[name]])[0])
        return self.fmu.getReal([self.vr[name]])[0]


def run_extrapolating(system: System, signals: Sequence[Signal], step: float, stop: float,
                      hold: bool = False) -> RunResult:
    """Run ``system`` with the Jacobi master (first-order extrapolation unless ``hold``)."""
    n = _n_steps(step, stop)
    inst = {c.name: _Instance(c) for c in system.components}
    links = [(inst[c.source], c.source_variable, inst[c.target], c.target_variable) for c in system.connections]
    previous = [src.get(sv) for src, sv, _, _ in links]
    times, rows = [], []
    wall = time.perf_counter()
    t = 0.0
    for k in range(n):
        for j, (src, sv, dst, dv) in enumerate(links):
            value = src.get(sv)
            dst.fmu.setReal([dst.vr[dv]], [value])
            if not hold and k > 0:
                dst.fmu.setRealInputDerivatives([dst.vr[dv]], [1], [(value - previous[j]) / step])
            previous[j] = value
        for i in inst.values():
            i.fmu.doStep(t, step)
        t = (k + 1) * step
        times.append(t)
        rows.append([inst[c].get(v) for c, v in signals])
    wall = time.perf_counter() - wall
    end_instances(inst.values())
    return RunResult.from_rows("jacobi-hold" if hold else "jacobi-extrapolating", times, rows, signals, wall)

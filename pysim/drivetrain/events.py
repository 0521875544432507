"""A minimal FMI 3.0 Co-Simulation master with event mode and early return (issue 19 item 4).

No third-party engine here steps FMI 3.0 FMUs with early return in a system of several FMUs
(fmpy's ``simulate_fmu`` drives one FMU; libcosim does not import FMI 3.0), so this master
shows what the standard's call sequence does for the drivetrain. It reads the same
:class:`~pysim.drivetrain.system.System` the SSP file is written from (with FMI 3.0 FMUs, e.g.
``drivetrain_system(case, build=BUILD / "fmi3")``), holds the exchanged values over a step
(Jacobi, as the engines do) and, per communication step ``t -> t + h``
(FMI 3.0, section 4.2 "Co-Simulation", the state machine's Step Mode and Event Mode):

1. every input is set to its connected output at ``t`` (Step Mode);
2. the FMUs with ``hasEventMode`` (instantiated with ``eventModeUsed`` and
   ``earlyReturnAllowed``) step first: one that returns ``earlyReturn`` sets the step's end to
   its ``lastSuccessfulTime``; an event FMU that had already stepped past that end is set back
   to its FMU state at ``t`` and steps again to it (``canGetAndSetFMUState``);
3. every other FMU steps to the same end, so all stand at ``lastSuccessfulTime``;
4. the FMUs that reported ``eventHandlingNeeded`` call ``fmi3EnterEventMode``; the values are
   exchanged there (inputs set in Event Mode); ``fmi3UpdateDiscreteStates`` is called until it
   reports no further update, then ``fmi3EnterStepMode``;
5. the samples are taken at the step's end, and the next step goes on to the next point of the
   regular grid ``n h`` (a step ended early does not shift the grid).

With ``events=False`` the same master steps every FMU over the whole step with event mode and
early return off: the held-input Jacobi master of :mod:`pysim.drivetrain.extrapolating` on
FMI 3.0 (its results equal the FMI 2.0 master's bit for bit, ``tests/test_drivetrain_events.py``).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from pysim.drivetrain.engines import RunResult, Signal, _n_steps, end_instances
from pysim.drivetrain.system import System
from pysim.fmu.logging import FmuLog

#: A step end this close to the next grid point (fraction of the step) is that grid point: the next
#: step would not advance the time representably.
GRID_SNAP = 1e-9


@dataclass(frozen=True)
class EventLog:
    """What the event master saw: the step ends at which an FMU reported an event, per FMU.

    Attributes
    ----------
    times : dict
        Component name -> times (s) at which its ``fmi3DoStep`` reported ``eventHandlingNeeded``.
    early_returns : dict
        Component name -> times at which it returned early (``lastSuccessfulTime`` before the step's end).
    """

    times: dict[str, list[float]]
    early_returns: dict[str, list[float]]


class _Instance:
    """One FMI 3.0 Co-Simulation instance with its variables by name."""

    def __init__(self, component, events: bool) -> None:
        md = read_model_description(str(component.fmu))
        if not str(md.fmiVersion).startswith("3."):
            raise ValueError(f"{component.fmu} is an FMI {md.fmiVersion} FMU; the event master drives FMI 3.0")
        self.name = component.name
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.event_mode = bool(events and md.coSimulation.hasEventMode)
        self.log = FmuLog()
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(component.fmu)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
        self.fmu.instantiate(eventModeUsed=self.event_mode, earlyReturnAllowed=self.event_mode,
                             logMessage=self._log)
        self.fmu.enterInitializationMode(startTime=0.0)
        for name, value in component.parameters.items():
            self.set(name, value)
        self.fmu.exitInitializationMode()
        if self.event_mode:  # after initialization an FMU with eventModeUsed is in Event Mode
            self.update_discrete_states()
            self.fmu.enterStepMode()

    def _log(self, env, status, category, message) -> None:
        self.log._log(status, category, message)

    def set(self, name: str, value: float) -> None:
        if self.types[name] in ("Int32", "Int64", "Enumeration"):
            getattr(self.fmu, "setInt32" if self.types[name] == "Int32" else "setInt64")([self.vr[name]], [int(value)])
        elif self.types[name] == "Boolean":
            self.fmu.setBoolean([self.vr[name]], [bool(value)])
        else:
            self.fmu.setFloat64([self.vr[name]], [float(value)])

    def get(self, name: str) -> float:
        if self.types[name] == "Int32":
            return float(self.fmu.getInt32([self.vr[name]])[0])
        return self.fmu.getFloat64([self.vr[name]])[0]

    def step(self, t: float, h: float) -> tuple[bool, bool, float]:
        """``fmi3DoStep``: (eventHandlingNeeded, earlyReturn, lastSuccessfulTime)."""
        event, terminate, early, last = self.fmu.doStep(t, h)
        if terminate:
            raise RuntimeError(f"{self.name} asked to terminate at t = {last!r}: {self.log.last()}")
        return event, early, last

    def update_discrete_states(self) -> None:
        for _ in range(100):  # the standard's loop; a model that never settles is an error, not a hang
            need_update, terminate, *_ = self.fmu.updateDiscreteStates()
            if terminate:
                raise RuntimeError(f"{self.name} asked to terminate in Event Mode: {self.log.last()}")
            if not need_update:
                return
        raise RuntimeError(f"{self.name}: fmi3UpdateDiscreteStates still asks for an update after 100 calls")


def run_events(system: System, signals: Sequence[Signal], step: float, stop: float,
               events: bool = True) -> tuple[RunResult, EventLog]:
    """Run ``system`` (FMI 3.0 FMUs) with the event master, communication step ``step`` up to ``stop``.

    Returns
    -------
    RunResult
        Samples after every step, at the regular points ``n step`` and at every step end an event
        set (engine ``"fmi3-events"``; ``"fmi3-hold"`` with ``events=False``).
    EventLog
        The event and early-return times per component.
    """
    n = _n_steps(step, stop)
    inst = {c.name: _Instance(c, events) for c in system.components}
    event_fmus = [i for i in inst.values() if i.event_mode]
    plain_fmus = [i for i in inst.values() if not i.event_mode]
    links = [(inst[c.source], c.source_variable, inst[c.target], c.target_variable) for c in system.connections]
    log = EventLog({i.name: [] for i in event_fmus}, {i.name: [] for i in event_fmus})

    def exchange() -> None:
        values = [src.get(sv) for src, sv, _, _ in links]  # all read first: Jacobi
        for (_, _, dst, dv), value in zip(links, values):
            dst.set(dv, value)

    times, rows = [], []
    wall = time.perf_counter()
    t, k, on_grid = 0.0, 0, True
    while k < n:
        t_grid = (k + 1) * step
        exchange()
        # from a grid point the step is `step` itself, as the engines take it (not t_grid - t, which
        # can differ in the last bit); after an early return, the rest of the way to the grid point
        h = step if on_grid else t_grid - t
        end, raised = t_grid, {}
        saved = {i.name: i.fmu.getFMUState() for i in event_fmus} if len(event_fmus) > 1 else {}
        pending = list(event_fmus)
        reached: dict[str, float] = {}
        while pending:
            inst_ = pending.pop(0)
            event, early, last = inst_.step(t, h if end == t_grid else end - t)
            reached[inst_.name] = last if early else end
            raised[inst_.name] = event
            if early and last < end:
                log.early_returns[inst_.name].append(last)
                end = last
                for other in event_fmus:  # set back those that went past the new end, and step them again
                    if other.name in reached and reached[other.name] > end and other is not inst_:
                        other.fmu.setFMUState(saved[other.name])
                        del reached[other.name]
                        pending.append(other)
        for i in plain_fmus:
            i.step(t, h if end == t_grid else end - t)
        for name, state in saved.items():
            inst[name].fmu.freeFMUState(state)
        t = end
        handling = [i for i in event_fmus if raised.get(i.name)]
        for i in handling:
            log.times[i.name].append(t)
            i.fmu.enterEventMode()
        if handling:
            exchange()  # the values at the event, inputs set in Event Mode
            for i in handling:
                i.update_discrete_states()
                i.fmu.enterStepMode()
        on_grid = t_grid - t <= GRID_SNAP * step
        if on_grid:
            t, k = t_grid, k + 1
        times.append(t)
        rows.append([inst[c].get(v) for c, v in signals])
    wall = time.perf_counter() - wall
    end_instances(inst.values())
    return RunResult.from_rows("fmi3-events" if events else "fmi3-hold", times, rows, signals, wall), log

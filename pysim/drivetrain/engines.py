"""Run an SSP package on third-party co-simulation engines.

Each adapter loads the package the engine's own way, steps it with a fixed
communication step and samples the requested component variables after every
step (libcosim's observers hold no values before the first step, so no engine
reports the initial point):

``libcosim``
    DNV's libcosim through ``libcosimpy`` (reads the ``.ssd`` directory).
    libcosim counts time in integer nanoseconds, so the step is rounded to
    1 ns; the returned times are the engine's own.
``ecos``
    The Ecos engine through ``ecospy`` (reads the ``.ssp`` archive).
``container``
    fmu-manipulation-toolbox builds an FMU container from the ``.ssp``
    archive; fmpy simulates the container as one Co-Simulation FMU.

Driven inputs (:data:`Inputs`, e.g. a speed set-point schedule) go in each engine's own way:
a libcosim override manipulator, Ecos's ``set_real``, a container input fed by fmpy's input
table (one row per communication point, so its linear interpolation returns the sample).

No master algorithm is written here: the engines decide the order of the
``doStep`` calls and the exchange of values.

Before any engine runs, :func:`preflight` instantiates every component with
fmpy and applies its bound parameters: an FMU that refuses a value then
gives an :class:`EngineError` with the FMU's own message.  Measured without
it: libcosim 0.0.6 aborts the whole process on such a refusal (an uncaught
C++ exception), the fmu-manipulation-toolbox container crashes it
(segmentation fault), and Ecos carries on and returns results of an FMU that
was never given its parameters.
"""

from __future__ import annotations

import contextlib
import io
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pysim.drivetrain.ssp import PARAMETER_SET, SspPackage
from pysim.fmu.logging import FmuLog

#: A sampled variable: (component name, variable name).
Signal = tuple[str, str]

#: Called with the simulated time after each chunk of steps (progress bars).
Progress = Callable[[float], None] | None

#: Inputs the engine drives (the master's signals): component input -> its value at time t.
#: Each is set to its value at the communication point before every step and held over the
#: step, the way each engine here holds every exchanged value.
Inputs = dict[Signal, Callable[[float], float]] | None


class EngineError(RuntimeError):
    """An engine refused the system or failed during the run (its message included)."""


@dataclass(frozen=True)
class RunResult:
    """Samples of one co-simulation run.

    Attributes
    ----------
    engine : str
        Engine name.
    time : numpy.ndarray
        Communication points after each step (the start time 0 excluded).
    values : dict
        ``"component.variable"`` -> samples at ``time``.
    wall : float
        Wall-clock seconds of the stepping (set-up excluded).
    """

    engine: str
    time: np.ndarray
    values: dict[str, np.ndarray]
    wall: float

    def __getitem__(self, key: str) -> np.ndarray:
        return self.values[key]

    @classmethod
    def from_rows(cls, engine: str, times: Sequence[float], rows: Sequence[Sequence[float]],
                  signals: Sequence[Signal], wall: float) -> "RunResult":
        """The result of a master's loop: one row of ``signals`` samples per communication point."""
        data = np.asarray(rows, float)
        return cls(engine, np.asarray(times), {signal_key(s): data[:, j] for j, s in enumerate(signals)}, wall)


def end_instances(instances) -> None:
    """Terminate and free the fmpy instances of a Python master (objects with an ``fmu`` attribute)."""
    for i in instances:
        i.fmu.terminate()
        i.fmu.freeInstance()


def signal_key(signal: Signal) -> str:
    """Column name of a sampled signal."""
    return f"{signal[0]}.{signal[1]}"


def _n_steps(step: float, stop: float) -> int:
    if not (step > 0.0 and np.isfinite(step)):
        raise ValueError(f"step = {step!r} must be a positive finite number")
    if not (stop > 0.0 and np.isfinite(stop)):
        raise ValueError(f"stop = {stop!r} must be a positive finite number")
    n = round(stop / step)
    if n < 1 or abs(n * step - stop) > 1e-9 * stop:
        raise ValueError(f"stop = {stop!r} must be a whole number of steps of {step!r}")
    return n


def _chunks(n: int, parts: int = 100) -> list[int]:
    """Split ``n`` steps into about ``parts`` chunks (for progress reports)."""
    size = max(1, n // parts)
    return [size] * (n // size) + ([n % size] if n % size else [])


def run_libcosim(package: SspPackage, signals: Sequence[Signal], step: float, stop: float,
                 progress: Progress = None, inputs: Inputs = None) -> RunResult:
    """Run ``package`` on libcosim with a fixed step (rounded to 1 ns)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message

    log_output_level(CosimLogLevel.ERROR)
    n = _n_steps(step, stop)
    step_ns = round(step * 1e9)
    if step_ns < 1:  # libcosim counts time in whole nanoseconds; a zero step it refuses without a message
        raise EngineError(f"--step {step:g} is not allowed with libcosim, which steps in whole nanoseconds: "
                          "use --step >= 1e-9")
    try:
        ex = CosimExecution.from_ssp_file(str(package.directory), step_size=step_ns)
    except AssertionError:
        raise EngineError(f"libcosim refused {package.ssd}: {get_last_error_message()}") from None
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    readers = []
    for comp, name in signals:
        index = ex.slave_index_from_instance_name(comp)
        desc = {v.name.decode(): v for v in ex.slave_variables(index)}
        if name not in desc:
            raise EngineError(f"libcosim: component {comp!r} has no variable {name!r}")
        vtype = CosimVariableType(desc[name].type)
        get = observer.last_integer_values if vtype == CosimVariableType.INTEGER else observer.last_real_values
        readers.append((get, index, desc[name].reference))

    def sample():
        return [get(index, [ref])[0] for get, index, ref in readers]

    drivers = []
    if inputs:
        manipulator = CosimManipulator.create_override()
        ex.add_manipulator(manipulator)
        for (comp, name), value_at in inputs.items():
            index = ex.slave_index_from_instance_name(comp)
            desc = {v.name.decode(): v for v in ex.slave_variables(index)}
            if name not in desc:
                raise EngineError(f"libcosim: component {comp!r} has no variable {name!r}")
            drivers.append((index, desc[name].reference, value_at))

    times, rows = [], []
    wall = time.perf_counter()
    for k, chunk in enumerate(_chunks(n)):
        for _ in range(chunk):
            now = ex.status().current_time * 1e-9
            for index, ref, value_at in drivers:
                manipulator.slave_real_values(index, [ref], [float(value_at(now))])
            if not ex.step():
                raise EngineError(f"libcosim step failed at t = {ex.status().current_time * 1e-9}: "
                                  f"{get_last_error_message()}")
            times.append(ex.status().current_time * 1e-9)
            rows.append(sample())
        if progress:
            progress(times[-1])
    wall = time.perf_counter() - wall
    return _result("libcosim", times, rows, signals, wall)


def run_ecos(package: SspPackage, signals: Sequence[Signal], step: float, stop: float,
             progress: Progress = None, inputs: Inputs = None) -> RunResult:
    """Run ``package`` on Ecos with a fixed step."""
    from ecospy import EcosLib, EcosSimulation

    n = _n_steps(step, stop)
    EcosLib.set_log_level("err")
    ids = [f"{comp}::{name}" for comp, name in signals]
    integer = {}
    try:
        sim = EcosSimulation(ssp_path=str(package.archive), step_size=step)
    except Exception as e:  # ecospy raises a bare Exception with the engine's message
        raise EngineError(f"Ecos refused {package.archive}: {e}") from None
    with sim:
        if not sim.init(parameter_set=PARAMETER_SET):
            raise EngineError(f"Ecos could not initialise {package.archive}: {EcosLib.get_last_error()}")

        def read(i: str) -> float:
            if i not in integer:  # Ecos types a variable by the getter that succeeds
                try:
                    value = sim.get_real(i)
                    integer[i] = False
                    return value
                except Exception:
                    integer[i] = True
            return float(sim.get_integer(i)) if integer[i] else sim.get_real(i)

        drivers = [(f"{comp}::{name}", value_at) for (comp, name), value_at in (inputs or {}).items()]
        times, rows = [], []
        wall = time.perf_counter()
        now = 0.0
        for chunk in _chunks(n):
            for _ in range(chunk):
                for identifier, value_at in drivers:
                    sim.set_real(identifier, float(value_at(now)))
                now = sim.step()
                times.append(now)
                rows.append([read(i) for i in ids])
            if progress:
                progress(times[-1])
        wall = time.perf_counter() - wall
    return _result("ecos", times, rows, signals, wall)


def build_container(package: SspPackage, signals: Sequence[Signal], step: float,
                    inputs: Sequence[Signal] = ()) -> Path:
    """Build an FMU container of ``package`` with fmu-manipulation-toolbox.

    The toolbox's SSP reader takes the components and connections; it ignores
    parameter bindings, so the bound values (read with fmpy's SSP reader) are
    given to the container as start values, and the sampled signals are
    exposed as container outputs named ``component.variable``, the driven ``inputs`` as
    container inputs of the same form.
    """
    from fmpy.ssp.ssd import read_ssd
    from fmu_manipulation_toolbox.assembly import Assembly

    ssd = read_ssd(str(package.archive), validate=True)
    logging.getLogger("fmu_manipulation_toolbox").setLevel(logging.ERROR)
    with contextlib.redirect_stdout(io.StringIO()):
        assembly = Assembly(package.archive.name, fmu_directory=package.archive.parent, default_step_size=step)
    root = assembly.root
    fmu_of = dict(zip((e.name for e in ssd.system.elements), root.fmu_names_list))
    for element in ssd.system.elements:
        for binding in element.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    root.add_start_value(fmu_of[element.name], p.name, p.value)
    for comp, name in signals:
        root.add_output(fmu_of[comp], name, signal_key((comp, name)))
    for comp, name in inputs:
        root.add_input(signal_key((comp, name)), fmu_of[comp], name)
    with contextlib.redirect_stdout(io.StringIO()):
        assembly.make_fmu()
    return package.archive.with_suffix(".fmu")


def run_container(package: SspPackage, signals: Sequence[Signal], step: float, stop: float,
                  progress: Progress = None, inputs: Inputs = None) -> RunResult:
    """Run ``package`` as an FMU container simulated by fmpy."""
    from fmpy import simulate_fmu

    n = _n_steps(step, stop)
    driven = list((inputs or {}).items())
    container = build_container(package, signals, step, [s for s, _ in driven])
    keys = [signal_key(s) for s in signals]
    table = None
    if driven:  # one row per communication point: fmpy's interpolation returns the sample there
        grid = np.arange(n + 1) * step
        table = np.zeros(n + 1, dtype=[("time", np.float64)] + [(signal_key(s), np.float64) for s, _ in driven])
        table["time"] = grid
        for s, value_at in driven:
            table[signal_key(s)] = [value_at(t) for t in grid]
    every = max(1, n // 100)
    counter = {"k": 0}

    def step_finished(t, recorder):
        counter["k"] += 1
        if progress and counter["k"] % every == 0:
            progress(t)
        return True

    said: list[str] = []

    def logger(environment, instance, status, category, message) -> None:
        # the container's and its FMUs' own messages (warnings and worse): what a failure quotes
        if status >= 1:
            text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
            name = instance.decode(errors="replace") if isinstance(instance, bytes) else str(instance)
            said.append(f"{name}: {text.strip()}")

    wall = time.perf_counter()
    try:
        res = simulate_fmu(str(container), stop_time=stop, output_interval=step, output=keys,
                           step_finished=step_finished, input=table, logger=logger)
    except Exception as e:  # fmpy raises FMICallException or a plain Exception with the FMU's status
        engine = f"\n  the engine said: {said[-1]}" if said else ""
        raise EngineError(f"container run of {package.archive} failed: {e}{engine}") from None
    wall = time.perf_counter() - wall
    return RunResult("container", np.asarray(res["time"][1:], float),
                     {k: np.asarray(res[k][1:], float) for k in keys}, wall)


def _result(engine: str, times, rows, signals, wall) -> RunResult:
    data = np.asarray(rows, float).reshape(len(rows), len(signals))
    return RunResult(engine, np.asarray(times, float),
                     {signal_key(s): data[:, j] for j, s in enumerate(signals)}, wall)


#: Engine name -> the smallest communication step (s) it runs: libcosim counts time in whole nanoseconds
#: (a zero step it refuses without a message); fmu-manipulation-toolbox's container runtime refuses a time
#: step below its tolerance, 1e-8 unless the importer sets one (its container.c, read_conf_time_step:
#: "Cannot read container configuration"; measured: 1e-8 runs, 9e-9 is refused).  Ecos takes any step.
MIN_STEP: dict[str, float] = {"libcosim": 1e-9, "container": 1e-8}

#: Engine name -> adapter.
ENGINES: dict[str, Callable[..., RunResult]] = {
    "libcosim": run_libcosim,
    "ecos": run_ecos,
    "container": run_container,
}


def preflight(package: SspPackage) -> None:
    """Instantiate every component with fmpy and apply its bound parameters through initialization.

    Raises
    ------
    EngineError
        With the FMU's message when it refuses a value or its initialization.
    """
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    from fmpy.ssp.ssd import read_ssd


    ssd = read_ssd(str(package.archive), validate=True)
    for element in ssd.system.elements:
        path = package.directory / element.source
        md = read_model_description(str(path))
        variables = {v.name: v for v in md.modelVariables}
        log = FmuLog()  # pysim's routed logger: safe beside fmpy's process-wide logger proxy
        fmi3 = str(md.fmiVersion).startswith("3.")
        fmu = (FMU3Slave if fmi3 else FMU2Slave)(guid=md.guid, unzipDirectory=extract(str(path)),
                                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                                 instanceName=element.name)
        if fmi3:  # FMI 3.0 passes the message formatted: no logger proxy
            fmu.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                            log._log(status, category, message))
        else:
            fmu.instantiate(callbacks=log.callbacks, loggingOn=True)
        set_integer, set_real = (fmu.setInt32, fmu.setFloat64) if fmi3 else (fmu.setInteger, fmu.setReal)
        try:
            if fmi3:
                fmu.enterInitializationMode(startTime=0.0)
            else:
                fmu.setupExperiment(startTime=0.0)
                fmu.enterInitializationMode()
            for binding in element.parameterBindings:
                for pset in binding.parameterValues:
                    for p in pset.parameters:
                        v = variables[p.name]
                        if v.type in ("Integer", "Int32"):
                            set_integer([v.valueReference], [int(p.value)])
                        else:
                            set_real([v.valueReference], [float(p.value)])
            fmu.exitInitializationMode()
        except Exception:
            detail = log.last()
            raise EngineError(f"component {element.name!r} ({Path(element.source).name}) refused its "
                              f"parameters: {detail}") from None
        finally:
            fmu.freeInstance()


def run(engine: str, package: SspPackage, signals: Sequence[Signal], step: float, stop: float,
        progress: Progress = None, inputs: Inputs = None) -> RunResult:
    """Run ``package`` on the engine called ``engine`` (one of :data:`ENGINES`) after :func:`preflight`.

    ``inputs`` are the component inputs the engine drives (:data:`Inputs`).
    """
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r} is not one of {sorted(ENGINES)}")
    _n_steps(step, stop)
    preflight(package)
    return ENGINES[engine](package, signals, step, stop, progress, inputs)

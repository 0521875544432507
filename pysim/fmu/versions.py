"""One adapter per FMI version over a loaded FMU, so that the rest of pysim speaks one variable vocabulary.

pysim names variables as the FMI 2.0 FMUs do (``"X"``, ``"kLevel[3]"``, ``"dX_dX0"``). An FMI 3.0 FMU
holds some of them as arrays (``kLevel``, ``levelFraction``: 64 elements; the step Jacobian
``stepJacobian``, 2 x 2 row-major, :data:`~pysim.fmu.contract.ARRAY_ELEMENTS`); its adapter maps each
vocabulary name onto ``(array value reference, element)`` and sets an array as a whole (FMI 3.0 sets
arrays, not elements), from a copy it keeps of the array's values since the last reset. The version
is read from the model description (:func:`adapter_for`); nothing above this module knows it.

Each adapter gives the session the fast path it binds (plain ctypes functions with the FMI 2.0 C
signatures ``doStep(c, t, h, flag)`` and ``getReal(c, vrs, n, values)``; for FMI 3.0 thin closures
over ``fmi3DoStep`` / ``fmi3GetFloat64`` / ``fmi3GetInt32``), valid for the scalar outputs it reads there.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Callable

import numpy as np
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from pysim.fmu.contract import ARRAY_ELEMENTS, BATCH_SYMBOL
from pysim.fmu.logging import FmuLog

#: FMI versions pysim drives, as the modelDescription's ``fmiVersion`` starts.
FMI_VERSIONS = ("2.0", "3.0")


@dataclass(frozen=True)
class Element:
    """Where one vocabulary name lives in the FMU: a scalar (``index`` -1) or an array element."""

    vr: int
    index: int
    size: int
    type: str  # "Real" or "Integer" (FMI 2.0) / "Float64" or "Int32" (FMI 3.0)


def element_names(name: str, shape: tuple[int, ...]) -> tuple[str, ...]:
    """The FMI 2.0 names of an FMI 3.0 array's elements, row-major: the contract's aliases
    (:data:`ARRAY_ELEMENTS`), else ``name[i]`` (one dimension) or ``name[i,j]``, 1-based."""
    if name in ARRAY_ELEMENTS:
        names = ARRAY_ELEMENTS[name]
        if len(names) != int(np.prod(shape)):
            raise ValueError(f"the FMU's array {name} has shape {shape}; pysim expects {len(names)} elements")
        return names
    return tuple(f"{name}[{','.join(str(i + 1) for i in index)}]" for index in np.ndindex(*shape))


class _Adapter:
    """What both versions share: the vocabulary table and grouped reads and writes."""

    version: str
    real_type: str
    integer_type: str

    def __init__(self, model_description, unzip_dir: str, log: FmuLog) -> None:
        self.model_description = model_description
        self.unzip_dir = unzip_dir
        self.log = log
        self.elements: dict[str, Element] = {}
        self._array_start: dict[int, np.ndarray] = {}
        for v in model_description.modelVariables:
            shape = tuple(v.shape or ())
            if not shape:
                self.elements[v.name] = Element(v.valueReference, -1, 1, v.type)
                continue
            size = int(np.prod(shape))
            for i, element in enumerate(element_names(v.name, shape)):
                self.elements[element] = Element(v.valueReference, i, size, v.type)
            start = np.zeros(size) if v.start is None else np.array(str(v.start).split(), float)
            self._array_start[v.valueReference] = start if start.size == size else np.full(size, start[0])
        self._arrays: dict[int, np.ndarray] = {}
        self.forget_arrays()
        # scalar_vrs's answers
        self._scalar_vrs: dict[tuple[str, ...], list[int] | None] = {}

    def has(self, name: str) -> bool:
        return name in self.elements

    def scalar_vr(self, name: str) -> int:
        """Value reference of a scalar, for the fast path."""
        element = self.elements[name]
        if element.index >= 0:
            raise ValueError(f"{name} is an array element in this FMU; the fast path reads scalars only")
        return element.vr

    def scalar_vrs(self, names: tuple[str, ...]) -> list[int] | None:
        """Value references of ``names`` when every one is a scalar, else None (made once per tuple:
        every run's start sets the same list, and a short run's steps read the same one)."""
        if names not in self._scalar_vrs:
            elements = [self.elements[name] for name in names]
            self._scalar_vrs[names] = [e.vr for e in elements] if all(e.index < 0 for e in elements) else None
        return self._scalar_vrs[names]

    def forget_arrays(self) -> None:
        """After a reset: the arrays hold their start values again."""
        self._arrays = {vr: start.copy() for vr, start in self._array_start.items()}

    def _set(self, names: list[str], values: list, setter: Callable) -> None:
        scalar_vrs = self.scalar_vrs(tuple(names))
        if scalar_vrs is not None:  # the frequent case (every run's start): no array to merge
            setter(scalar_vrs, list(values))
            return
        vrs, flat, arrays = [], [], {}
        for name, value in zip(names, values):
            element = self.elements[name]
            if element.index < 0:
                vrs.append(element.vr)
                flat.append(value)
            else:
                arrays.setdefault(element.vr, self._arrays[element.vr].copy())[element.index] = value
        for vr, array in arrays.items():
            vrs.append(vr)
            flat.extend(array.tolist())
        if vrs:
            setter(vrs, flat)
        self._arrays.update(arrays)  # only once the FMU took them

    def _get(self, names: list[str], getter: Callable) -> list:
        vrs, offsets, total = [], {}, 0
        for name in names:
            element = self.elements[name]
            if element.vr not in offsets:
                offsets[element.vr] = total
                vrs.append(element.vr)
                total += element.size
        values = getter(vrs, total)
        return [values[offsets[self.elements[n].vr] + max(self.elements[n].index, 0)] for n in names]

    def start_values(self, values: dict[str, float]) -> dict[str, object]:
        """``values`` by vocabulary name as fmpy's ``simulate_fmu`` start values (arrays whole)."""
        out, arrays = {}, {}
        by_vr = {v.valueReference: v.name for v in self.model_description.modelVariables}
        for name, value in values.items():
            element = self.elements[name]
            if element.index < 0:
                out[name] = value
            else:
                arrays.setdefault(element.vr, self._array_start[element.vr].copy())[element.index] = value
        out.update({by_vr[vr]: array.tolist() for vr, array in arrays.items()})
        return out


class Fmi2Adapter(_Adapter):
    """FMI 2.0: every vocabulary name is a ScalarVariable."""

    version = "2.0"

    def new_slave(self, name: str) -> FMU2Slave:
        md = self.model_description
        slave = FMU2Slave(guid=md.guid, unzipDirectory=self.unzip_dir,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        slave.instantiate(callbacks=self.log.callbacks, loggingOn=False)
        self.slave = slave
        return slave

    def new_model(self, name: str) -> FMU2Model:
        md = self.model_description
        model = FMU2Model(guid=md.guid, unzipDirectory=self.unzip_dir,
                          modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name)
        model.instantiate(callbacks=self.log.callbacks, loggingOn=False)
        return model

    def set_reals(self, names: list[str], values: list[float]) -> None:
        self._set(names, values, self.slave.setReal)

    def set_integers(self, names: list[str], values: list[int]) -> None:
        self._set(names, values, self.slave.setInteger)

    def get_reals(self, names: list[str]) -> list[float]:
        return self._get(names, lambda vrs, n: self.slave.getReal(vrs))

    def get_integers(self, names: list[str]) -> list[int]:
        return self._get(names, lambda vrs, n: self.slave.getInteger(vrs))

    def initialize(self, start_time: float) -> None:
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def fast_path(self) -> tuple[Callable, Callable, Callable]:
        dll = self.slave.dll
        return (_DO_STEP2(("fmi2DoStep", dll)), _GET2(("fmi2GetReal", dll)),
                _GET2(("fmi2GetInteger", dll)))  # same C signature, int values

    def batch_entry_point(self):
        """The binary's :data:`BATCH_SYMBOL` (it takes the fmi2Component), or None."""
        try:
            return _BATCH((BATCH_SYMBOL, self.slave.dll))
        except AttributeError:
            return None


class Fmi3Adapter(_Adapter):
    """FMI 3.0 through fmpy's FMU3Slave / FMU3Model (no event mode, no early return: plain steps)."""

    version = "3.0"

    def _logger(self):
        log = self.log

        def log_message(env, status, category, message) -> None:
            log._log(status, category, message)
        return log_message

    def new_slave(self, name: str) -> FMU3Slave:
        md = self.model_description
        slave = FMU3Slave(guid=md.guid, unzipDirectory=self.unzip_dir,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        slave.instantiate(loggingOn=False, logMessage=self._logger())
        self.slave = slave
        return slave

    def new_model(self, name: str) -> FMU3Model:
        md = self.model_description
        model = FMU3Model(guid=md.guid, unzipDirectory=self.unzip_dir,
                          modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name)
        model.instantiate(loggingOn=False, logMessage=self._logger())
        return model

    def set_reals(self, names: list[str], values: list[float]) -> None:
        self._set(names, values, self.slave.setFloat64)

    def set_integers(self, names: list[str], values: list[int]) -> None:
        self._set(names, values, self.slave.setInt32)

    def get_reals(self, names: list[str]) -> list[float]:
        return self._get(names, self.slave.getFloat64)

    def get_integers(self, names: list[str]) -> list[int]:
        return self._get(names, self.slave.getInt32)

    def initialize(self, start_time: float) -> None:
        self.slave.enterInitializationMode(startTime=start_time)
        self.slave.exitInitializationMode()

    def fast_path(self) -> tuple[Callable, Callable, Callable]:
        dll = self.slave.dll
        do_step3 = _DO_STEP3(("fmi3DoStep", dll))
        get_float64, get_int32 = _GET3(("fmi3GetFloat64", dll)), _GET3(("fmi3GetInt32", dll))
        # doStep's four results, kept alive with the adapter: the FMU writes them on every step
        self._step_flags = flags = (ctypes.c_bool * 3)()
        self._step_last = last = ctypes.c_double()
        event, terminate, early = (ctypes.addressof(flags) + i * ctypes.sizeof(ctypes.c_bool) for i in range(3))
        last_ref = ctypes.addressof(last)

        def do_step(component, t, h, no_set_state):
            return do_step3(component, t, h, bool(no_set_state), event, terminate, early, last_ref)

        def get_real(component, vrs, n, values):
            return get_float64(component, vrs, n, values, n)

        def get_integer(component, vrs, n, values):
            return get_int32(component, vrs, n, values, n)
        return do_step, get_real, get_integer

    def batch_entry_point(self):
        """None: the batch entry point takes an FMI 2.0 instance, and the FMI 3.0 binary does not export it."""
        return None


def fmi_version(model_description) -> str:
    """The model description's FMI version as one of :data:`FMI_VERSIONS`.

    Raises
    ------
    ValueError
        For another version.
    """
    version = str(model_description.fmiVersion)
    for known in FMI_VERSIONS:
        if version.startswith(known.split(".")[0] + "."):
            return known
    raise ValueError(f"fmiVersion = {version!r} is not supported; pysim drives FMI {' and '.join(FMI_VERSIONS)}")


def adapter_for(model_description, unzip_dir: str, log: FmuLog) -> Fmi2Adapter | Fmi3Adapter:
    """The adapter of the model description's FMI version."""
    return {"2.0": Fmi2Adapter, "3.0": Fmi3Adapter}[fmi_version(model_description)](model_description,
                                                                                      unzip_dir, log)


_DO_STEP2 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
_GET2 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
_DO_STEP3 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                             ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
_GET3 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                         ctypes.c_size_t)
_BATCH = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int64, ctypes.c_void_p, ctypes.c_size_t,
                          ctypes.c_void_p)

"""One loaded SpurGearPair FMU per process, reused for every run.

The FMU (FMI 2.0 or 3.0, read from its model description; the version's
adapter in :mod:`pysim.fmu.versions` maps pysim's variable names onto it)
is extracted, its model description read and a Co-Simulation
instance created once; every run resets that instance with ``fmi2Reset``.
The per-period hot path calls the FMU's ``fmi2DoStep`` and ``fmi2GetReal``
through ctypes with preallocated buffers, so a Poincaré point costs two
foreign calls and no Python object construction beyond the results; when the
FMU exports the optional batch entry point ``spurgear_run_periods``
(``fmu_build/SpurGearPair/INTERFACE.md``), whole runs of excitation periods
cost one foreign call, with results identical bit for bit.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np

from pysim.fmu.contract import (
    BATCH_RECORD,
    BATCH_SYMBOL,
    FMI2_DISCARD,
    FMI2_WARNING,
    STEP_COUNTERS,
    STEP_OUTPUTS,
    FmuError,
    UnboundedResponse,
)
from pysim.fmu.logging import FmuLog, claim_logger_proxy
from pysim.fmu.versions import adapter_for
from pysim.mesh.levels import StiffnessLevels
from pysim.params import GearParams
from pysim.system import SOLVERS, SolverSettings

#: Where ``make fmu`` puts the FMU; override with the environment variable.
DEFAULT_FMU = Path(__file__).resolve().parents[2] / "build" / "SpurGearPair.fmu"

#: Fewest periods sent through the batch entry point: a batch call has a fixed cost
#: (buffers, the time read back) of about 20 us, the plain path saves about 3 us a period.
BATCH_MIN_PERIODS = 8


#: Longest doStep pysim takes, in excitation periods, within the FMU's own limit ``communicationStepSizeMax``
#: (time units, read after every start): the default transient (1000 periods) is one step wherever the
#: FMU accepts that, and the transients of earlier releases are cut at the same points.
LONGEST_STEP_PERIODS = 1000

@dataclass(frozen=True)
class SessionRun:
    """The recorded window of one :meth:`FmuSession.run`.

    Attributes
    ----------
    rows : numpy.ndarray
        ``(n_steps, len(STEP_OUTPUTS))``: the :data:`STEP_OUTPUTS` after each recorded step.
    start_state : tuple of float
        ``(X, V)`` at the start of the window (after the transient).
    contact_changes, grazings : int
        Changes of the FMU's counters ``nContact`` and ``nGrazing`` over the window.
    extra : numpy.ndarray or None
        The ``read_each_step`` outputs after each step, when asked for.
    """

    rows: np.ndarray
    start_state: tuple[float, float]
    contact_changes: int
    grazings: int
    extra: np.ndarray | None = None


class FmuSession:
    """A loaded FMU with one reusable Co-Simulation instance.

    Parameters
    ----------
    fmu_path : str or Path, optional
        The ``.fmu`` file; default ``build/SpurGearPair.fmu`` or ``$SPURGEAR_FMU``.
    """

    def __init__(self, fmu_path: str | os.PathLike | None = None) -> None:
        path = fmu_file(fmu_path)
        if not path.is_file():
            raise FileNotFoundError(f"FMU not found at {path}; build it with `make fmu`")
        self.fmu_path = path
        self.unzip_dir = fmpy.extract(str(path))
        atexit.register(shutil.rmtree, self.unzip_dir, True)
        self.model_description = fmpy.read_model_description(self.unzip_dir)
        self.log = FmuLog()
        self.fmi = adapter_for(self.model_description, self.unzip_dir, self.log)
        self.slave = self.fmi.new_slave("pysim")
        self._me_model = None
        self._time = 0.0
        self._bind_fast_path()

    # ------------------------------------------------------------------ set-up
    @property
    def fmi_version(self) -> str:
        """The loaded FMU's FMI version, ``"2.0"`` or ``"3.0"``."""
        return self.fmi.version

    def has(self, name: str) -> bool:
        """Whether the FMU has the variable pysim calls ``name`` (FMI 2.0 names, e.g. ``"kLevel[3]"``)."""
        return self.fmi.has(name)

    def _bind_fast_path(self) -> None:
        # Own prototypes of the hot entry points, taking plain addresses (the version adapter's):
        # cheaper to call than fmpy's checked wrappers, and the getter can write straight into a numpy row.
        self._do_step, self._get_real, self._get_integer = self.fmi.fast_path()
        self._component = self.slave.component
        vr = self.fmi.scalar_vr
        n_real = len(STEP_OUTPUTS)
        self._real_vrs = (ctypes.c_uint * n_real)(*(vr(n) for n in STEP_OUTPUTS))
        self._read_vrs: dict[tuple[str, ...], ctypes.Array | None] = {}
        # the counters and the state read around every run, on the same plain-address path as the steps
        self._counter_vrs = (ctypes.c_uint * len(STEP_COUNTERS))(*(vr(n) for n in STEP_COUNTERS))
        self._counter_values = (ctypes.c_int * len(STEP_COUNTERS))()
        self._state_vrs = (ctypes.c_uint * 2)(vr("X"), vr("V"))
        self._state_values = (ctypes.c_double * 2)()
        self._n_real = n_real
        self._one_step = np.empty((1, n_real))
        self._batch = self.fmi.batch_entry_point()
        self._period = float("nan")  # of the started run: the batch's step
        self._time_vr = (ctypes.c_uint * 1)(vr("time"))
        if not self.has("communicationStepSizeMax"):
            raise FmuError(f"{self.fmu_path} has no communicationStepSizeMax (the run contract of "
                           "fmu_build/SpurGearPair/INTERFACE.md): rebuild it with `make fmu`")
        self._step_max_vr = (ctypes.c_uint * 1)(vr("communicationStepSizeMax"))
        self._step_max = float("nan")

    # ------------------------------------------------------------------ runs
    def _fail(self, what: str, status: int | None = None) -> FmuError:
        message = self.log.last()
        unbounded = status == FMI2_DISCARD and self.fmi.get_integers(["unbounded"])[0] == 1
        return (UnboundedResponse if unbounded else FmuError)(f"{what}: {message}")

    def start(
        self,
        params: GearParams,
        x0: float = 0.0,
        v0: float = 0.0,
        settings: SolverSettings = SolverSettings(),
        start_time: float = 0.0,
        stiffness: StiffnessLevels | None = None,
    ) -> None:
        """Reset the instance and initialise it at ``start_time`` from ``(x0, v0)``.

        ``stiffness`` (optional) is a piecewise-constant mesh stiffness profile that
        replaces the rectangle ``a, b, eps`` (the FMU's ``nLevels``, ``kLevel[i]``,
        ``levelFraction[i]``); None leaves the FMU's default ``nLevels = 0``.

        Raises
        ------
        FmuError
            When the FMU refuses a value (the message names it and its range).
        """
        if settings.solver not in SOLVERS:
            raise ValueError(f"start() runs the Co-Simulation instance; solver {settings.solver!r} is not one of "
                             f"its integrators ({', '.join(SOLVERS)}); use simulate_me for Model Exchange")
        slave = self.slave
        claim_logger_proxy()
        self.log.clear()
        fmi = self.fmi
        try:
            slave.reset()
            fmi.forget_arrays()
            values = params.as_dict()
            fmi.set_reals([*values, "X", "V", "rtol", "atol"], [*values.values(), x0, v0, settings.rtol, settings.atol])
            fmi.set_integers(["solver"], [SOLVERS[settings.solver]])
            if stiffness is not None:
                self._set_stiffness(stiffness)
            fmi.initialize(start_time)
        except Exception as exc:  # fmpy raises a bare exception type per status
            raise self._fail("the FMU refused the run set-up") from exc
        step_max = ctypes.c_double()
        if self._get_real(self._component, ctypes.addressof(self._step_max_vr), 1,
                          ctypes.addressof(step_max)) > FMI2_WARNING:
            raise self._fail("fmi2GetReal of communicationStepSizeMax")
        self._time = start_time
        self._period = params.period
        self._step_max = step_max.value

    def _set_stiffness(self, stiffness: StiffnessLevels) -> None:
        # nLevels first: the FMU refuses kLevel[i], levelFraction[i] beyond the level count it holds
        values = stiffness.fmu_parameters()
        self.fmi.set_integers(["nLevels"], [int(values.pop("nLevels"))])
        self.fmi.set_reals(list(values), [float(v) for v in values.values()])

    def step(self, h: float) -> tuple[float, ...]:
        """Advance by ``h`` and return the :data:`STEP_OUTPUTS` values."""
        return tuple(self.run_steps(1, h, self._one_step)[0])

    @property
    def step_size_max(self) -> float:
        """The started run's longest step: the FMU's ``communicationStepSizeMax`` (time units)."""
        return self._step_max

    def periods_per_step(self) -> int:
        """Whole excitation periods one step of the started run may take: at most
        :data:`LONGEST_STEP_PERIODS`, and within the FMU's ``communicationStepSizeMax``."""
        chunk = min(LONGEST_STEP_PERIODS, int(self._step_max // self._period))
        while chunk > 1 and chunk * self._period > self._step_max:  # the product rounded up past the limit
            chunk -= 1
        if chunk < 1:
            raise FmuError(f"the FMU's communicationStepSizeMax = {self._step_max:.17g} is shorter than one "
                           f"excitation period {self._period:.17g}")
        return chunk

    def advance_periods(self, n: int) -> tuple[float, ...]:
        """Advance ``n`` excitation periods in steps of :meth:`periods_per_step`; the last step's outputs."""
        outputs = ()
        chunk = self.periods_per_step() if n > 0 else 0
        while n > 0:
            step = min(n, chunk)
            outputs = self.step(step * self._period)
            n -= step
        return outputs

    def run(
        self,
        params: GearParams,
        x0: float,
        v0: float,
        settings: SolverSettings,
        n_transient: int = 0,
        n_steps: int = 0,
        steps_per_period: int = 1,
        start_time: float = 0.0,
        read_each_step: tuple[str, ...] = (),
        stiffness: StiffnessLevels | None = None,
    ) -> SessionRun:
        """The one run sequence over the FMU: start, transient, counters, recorded steps, counters.

        Parameters
        ----------
        params, x0, v0, settings, start_time, stiffness
            As in :meth:`start`.
        n_transient : int
            Excitation periods run before the recorded window (in steps the FMU accepts, see
            :meth:`periods_per_step`).
        n_steps : int
            Recorded steps of ``T / steps_per_period`` each.
        read_each_step : tuple of str
            Further Real outputs read after every recorded step (the slow path, one step at a time).

        Returns
        -------
        SessionRun
        """
        self.start(params, x0, v0, settings, start_time, stiffness)
        if n_transient:
            self.advance_periods(n_transient)
        x_start, v_start = self.state()
        before = self.counters()
        h = self._period if steps_per_period == 1 else self._period / steps_per_period
        vrs = self._outputs_with(read_each_step) if read_each_step else None
        if vrs is not None:
            # the further outputs read with the step's outputs, in one fmi2GetReal per step
            both = self._step_loop(n_steps, h, np.empty((n_steps, len(vrs))), vrs)
            rows, extra = both[:, :self._n_real], both[:, self._n_real:]
        elif read_each_step:  # some are array elements (FMI 3.0): read by name
            rows, extra = np.empty((n_steps, self._n_real)), np.empty((n_steps, len(read_each_step)))
            for i in range(n_steps):
                rows[i] = self.step(h)
                extra[i] = self.read(list(read_each_step))
        else:
            rows, extra = self.run_steps(n_steps, h), None
        after = self.counters()
        return SessionRun(rows, (x_start, v_start), after[1] - before[1], after[2] - before[2], extra)

    def run_steps(self, n: int, h: float, out: np.ndarray | None = None) -> np.ndarray:
        """Take ``n`` steps of size ``h``; row ``i`` holds :data:`STEP_OUTPUTS` after step ``i``.

        Parameters
        ----------
        n : int
            Number of steps.
        h : float
            Step size (one excitation period for Poincaré points).
        out : numpy.ndarray, optional
            A C-contiguous ``(n, len(STEP_OUTPUTS))`` float array to fill.

        Runs of at least :data:`BATCH_MIN_PERIODS` steps of exactly one excitation
        period go through the batch entry point when the FMU exports it
        (:attr:`uses_batch`), others through
        ``fmi2DoStep`` and ``fmi2GetReal`` per step; the results are the same.
        """
        if out is None:
            out = np.empty((n, self._n_real))
        if self._batch is not None and h == self._period and n >= BATCH_MIN_PERIODS:
            return self._run_periods(n, out)
        return self._step_loop(n, h, out, self._real_vrs)

    def _outputs_with(self, names: tuple[str, ...]) -> ctypes.Array | None:
        """The value references of :data:`STEP_OUTPUTS` followed by ``names`` (made once per tuple), or None
        when one of ``names`` is an array element (the plain-address read takes scalars only)."""
        if names not in self._read_vrs:
            extra = self.fmi.scalar_vrs(names)
            self._read_vrs[names] = None if extra is None else (
                (ctypes.c_uint * (self._n_real + len(names)))(*self._real_vrs, *extra))
        return self._read_vrs[names]

    def _step_loop(self, n: int, h: float, out: np.ndarray, vrs: ctypes.Array) -> np.ndarray:
        """``n`` steps of ``h``, each followed by one read of ``vrs`` into the next row of ``out``."""
        do_step, get_real, component = self._do_step, self._get_real, self._component
        n_real, vrs = len(vrs), ctypes.addressof(vrs)
        row, stride = out.ctypes.data, out.strides[0]
        t = self._time
        for i in range(n):
            status = do_step(component, t, h, 1)
            if status > FMI2_WARNING:
                self._time = t
                raise self._fail(f"fmi2DoStep at tau = {t:.17g}", status)
            t += h
            if get_real(component, vrs, n_real, row) > FMI2_WARNING:
                self._time = t
                raise self._fail(f"fmi2GetReal after the step to tau = {t:.17g}")
            row += stride
        self._time = t
        if not np.isfinite(out[:n]).all():
            bad = int(np.argwhere(~np.isfinite(out[:n]))[0, 0])
            raise FmuError(f"the FMU returned a non-finite output with status OK after the step to "
                           f"tau = {self._time - (n - 1 - bad) * h:.17g}")
        return out

    @property
    def uses_batch(self) -> bool:
        """Whether the loaded FMU exports :data:`BATCH_SYMBOL` (whole periods in one call)."""
        return self._batch is not None

    def _run_periods(self, n: int, out: np.ndarray) -> np.ndarray:
        records = np.empty(n, BATCH_RECORD)
        done = ctypes.c_int64(0)
        status = self._batch(self._component, n, records.ctypes.data, n, ctypes.byref(done))
        done = done.value
        # the record's doubles, in STEP_OUTPUTS order, are its first six of seven 8-byte words
        out[:done] = records.view("<f8").reshape(n, BATCH_RECORD.itemsize // 8)[:done, :self._n_real]
        now = ctypes.c_double()
        if self._get_real(self._component, self._time_vr, 1, ctypes.addressof(now)) > FMI2_WARNING:
            raise self._fail("fmi2GetReal of the time after a batch of periods")
        self._time = now.value
        if status > FMI2_WARNING:
            raise self._fail(f"{BATCH_SYMBOL}: period {done + 1} of {n}, at tau = {self._time:.17g}", status)
        # one test of the whole window first: finding the row (a test per row) costs three times as much
        if done < n or not np.isfinite(out[:done]).all():  # a record read with fmi2Warning ends the batch
            bad = np.flatnonzero(~np.isfinite(out[:done]).all(axis=1))
            row = int(bad[0]) if bad.size else done - 1
            raise FmuError(f"the FMU returned a non-finite output with status OK after the step to "
                           f"tau = {self._time - (done - 1 - row) * self._period:.17g}")
        return out

    def simulate_me(self, params: GearParams, x0: float, v0: float, stop_time: float, output_interval: float,
                    rtol: float, stiffness: StiffnessLevels | None = None) -> np.ndarray:
        """Model Exchange run through ``fmpy.simulate_fmu`` (fmpy's CVode), on one reused instance.

        Returns
        -------
        numpy.ndarray
            Structured array with fields ``time``, ``X``, ``V`` at the output points.
        """
        md = self.model_description
        if self._me_model is None:
            self._me_model = self.fmi.new_model("pysim-me")
        else:
            self._me_model.reset()
        claim_logger_proxy()
        self.log.clear()
        try:
            return fmpy.simulate_fmu(
                self.unzip_dir, model_description=md, fmu_instance=self._me_model, fmi_type="ModelExchange",
                start_values=self.fmi.start_values({**(stiffness.fmu_parameters() if stiffness is not None else {}),
                                                    **params.as_dict(), "X": x0, "V": v0}), stop_time=stop_time,
                output_interval=output_interval, relative_tolerance=rtol, output=["X", "V"],
                record_events=False, validate=False)
        except Exception as exc:
            # the instance may be in any state now: start the next run on a new one
            self._me_model = None
            raise self._fail("fmpy's Model Exchange run failed") from exc

    def counters(self) -> tuple[int, ...]:
        """Current :data:`STEP_COUNTERS` values (contact, nContact, nGrazing)."""
        if self._get_integer(self._component, ctypes.addressof(self._counter_vrs), len(self._counter_vrs),
                             ctypes.addressof(self._counter_values)) > FMI2_WARNING:
            raise self._fail("fmi2GetInteger of the counters")
        return tuple(self._counter_values)

    def state(self) -> tuple[float, float]:
        """The current ``(X, V)``."""
        if self._get_real(self._component, ctypes.addressof(self._state_vrs), 2,
                          ctypes.addressof(self._state_values)) > FMI2_WARNING:
            raise self._fail("fmi2GetReal of the state")
        return self._state_values[0], self._state_values[1]

    def read(self, names: list[str]) -> list[float]:
        """Read Real variables by name (slow path, for outputs not in the hot loop)."""
        return self.fmi.get_reals(names)

    def read_integers(self, names: list[str]) -> list[int]:
        """Read Integer variables by name (slow path)."""
        return self.fmi.get_integers(names)

    @property
    def time(self) -> float:
        return self._time


_SESSIONS: dict[str, FmuSession] = {}


def _chosen(fmu_path: str | os.PathLike | None) -> str | os.PathLike:
    """``fmu_path``, else ``$SPURGEAR_FMU``, else :data:`DEFAULT_FMU`, as given."""
    return fmu_path or os.environ.get("SPURGEAR_FMU") or DEFAULT_FMU


def fmu_file(fmu_path: str | os.PathLike | None = None) -> Path:
    """The FMU a session loads: ``fmu_path``, else ``$SPURGEAR_FMU``, else :data:`DEFAULT_FMU`."""
    return Path(_chosen(fmu_path))


#: The resolved FMU path of each path as given, per working directory (a chart cell asks for its session
#: several times, a continuation tens of thousands, and resolving the path is most of the cost of asking).
_RESOLVED: dict[tuple[str, object], str] = {}


def get_session(fmu_path: str | os.PathLike | None = None) -> FmuSession:
    """The per-process FMU session for ``fmu_path`` (created on first use)."""
    given = (os.getcwd(), os.fspath(_chosen(fmu_path)))
    key = _RESOLVED.get(given)
    if key is None:
        key = _RESOLVED[given] = str(Path(given[1]).resolve())
    if key not in _SESSIONS:
        _SESSIONS[key] = FmuSession(key)
    return _SESSIONS[key]

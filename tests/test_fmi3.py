"""The FMI 3.0 FMUs (issue 19, the C side): validation, bit-identity with the FMI 2.0 FMUs, the
arrays, and early return at events against independently computed event times.

Oracles: the FMI 2.0 FMU (a different adapter and entry points on the same model code: results
must agree bit for bit), fmpy's validate_fmu, the closed form of the gear pair's free flight in
the backlash (X'' + 2 zeta X' = Fm + Fah Omega^2 sin(Omega tau + phi), solved by hand below and
its crossing of X = 1 found with scipy's brentq) and the schedule's switch time (eps - 1) T.
"""
from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
FMI3 = ROOT / "build" / "fmi3"
MODELS = ["SpurGearPair", "SpurGearTorsional", "DriveMotor", "ShaftLoad", "TorsionalCoupling", "SpeedController"]
# stop times: a few hundred steps of the default experiment's kind, seconds of wall time
STOP = {"SpurGearPair": 100.0, "SpurGearTorsional": 0.02, "DriveMotor": 2.0, "ShaftLoad": 2.0,
        "TorsionalCoupling": 2.0, "SpeedController": 2.0}


def fmu3(model: str) -> Path:
    path = FMI3 / f"{model}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is not built: run `make fmu`", pytrace=False)
    return path


@pytest.mark.parametrize("model", MODELS)
def test_validate_fmu_is_clean(model):
    assert validate_fmu(str(fmu3(model))) == []


def test_fmi3_layout():
    import zipfile

    for model in ["SpurGearPair", "SpurGearTorsional", "DriveMotor", "ShaftLoad"]:
        names = zipfile.ZipFile(fmu3(model)).namelist()
        assert f"binaries/x86_64-linux/{model}.so" in names
        assert f"binaries/x86_64-windows/{model}.dll" in names
        assert "sources/buildDescription.xml" in names and "sources/fmi3Functions.c" in names
        assert "sources/fmi2Functions.c" not in names


def same_columns(a: np.ndarray, b: np.ndarray) -> list[str]:
    """Columns of the FMI 3.0 result a that differ from the FMI 2.0 result b (the step Jacobian
    array against its four FMI 2.0 scalars)."""
    different = []
    for name in a.dtype.names:
        if name == "stepJacobian":
            fmi2 = np.stack([b["dX_dX0"], b["dX_dV0"], b["dV_dX0"], b["dV_dV0"]], axis=-1).reshape(-1, 2, 2)
            if not np.array_equal(a[name], fmi2):
                different.append(name)
        elif name not in b.dtype.names or not np.array_equal(a[name], b[name]):
            different.append(name)
    return different


CASES = [(m, "CoSimulation", {}) for m in MODELS] + [(m, "ModelExchange", {}) for m in MODELS] + [
    ("SpurGearPair", "CoSimulation", {"solver": 1}), ("SpurGearTorsional", "CoSimulation", {"solver": 1})]


@pytest.mark.parametrize("model, fmi_type, start", CASES)
def test_bit_identical_to_fmi2(model, fmi_type, start):
    kw = dict(fmi_type=fmi_type, stop_time=STOP[model], start_values=start)
    a = simulate_fmu(str(fmu3(model)), **kw)
    b = simulate_fmu(str(ROOT / "build" / f"{model}.fmu"), **kw)
    assert len(a) == len(b) > 10
    assert same_columns(a, b) == []


def test_event_mode_without_early_return_is_fmi2():
    """Event mode alone: the FMU handles the events inside the step as FMI 2.0 does."""
    kw = dict(fmi_type="CoSimulation", stop_time=100.0)
    a = simulate_fmu(str(fmu3("SpurGearPair")), use_event_mode=True, **kw)
    b = simulate_fmu(str(ROOT / "build" / "SpurGearPair.fmu"), **kw)
    assert same_columns(a, b) == []


class Slave3:
    """An FMI 3.0 Co-Simulation instance of an unpacked FMU, initialised."""

    def __init__(self, model: str, event_mode: bool, early_return: bool, start: dict | None = None):
        self.dir = tempfile.mkdtemp()
        extract(str(fmu3(model)), self.dir)
        self.md = read_model_description(self.dir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=model, instanceName="t")
        self.fmu.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return)
        self.fmu.enterInitializationMode(startTime=0.0)
        for name, value in (start or {}).items():
            values = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value]
            if isinstance(values[0], int):
                self.fmu.setInt32([self.vr[name]], values)
            else:
                self.fmu.setFloat64([self.vr[name]], values)
        self.fmu.exitInitializationMode()
        if event_mode:
            self.fmu.updateDiscreteStates()
            self.fmu.enterStepMode()

    def get(self, name: str, n: int = 1) -> list[float]:
        return list(self.fmu.getFloat64([self.vr[name]], n))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def free_flight_x(tau: float, zeta=0.02, omega=0.7, fm=0.1, fah=0.2, phi=0.0) -> float:
    """X(tau) of X'' + 2 zeta X' = Fm + Fah Omega^2 sin(Omega tau + phi) from X = V = 0 (the
    gear pair inside the backlash, f(X) = 0), in closed form."""
    c, a = 2.0 * zeta, fah * omega ** 2
    p = -a / (omega ** 2 + c ** 2)
    q = c * p / omega
    c2 = (fm / c + omega * (p * math.cos(phi) - q * math.sin(phi))) / c
    c1 = -c2 - p * math.sin(phi) - q * math.cos(phi)
    th = omega * tau + phi
    return c1 + c2 * math.exp(-c * tau) + fm / c * tau + p * math.sin(th) + q * math.cos(th)


@pytest.mark.parametrize("solver, tol", [(2, 1e-12), (1, 1e-7)])
def test_early_return_at_contact_and_switch(solver, tol):
    """From rest the pair flies freely until X reaches 1 (closed form above), then the first
    stiffness switch at (eps - 1) T follows; one doStep over both returns early at each."""
    t_contact = brentq(lambda t: free_flight_x(t) - 1.0, 1.0, 5.0, xtol=1e-15, rtol=1e-15)
    assert all(free_flight_x(t) < 1.0 for t in np.linspace(0.0, t_contact - 1e-6, 1000))
    t_switch = 0.68 * 2.0 * math.pi / 0.7
    s = Slave3("SpurGearPair", True, True, {"solver": solver})
    try:
        event, terminate, early, t = s.fmu.doStep(0.0, 8.0)
        assert (event, terminate, early) == (True, False, True)
        assert abs(t - t_contact) < tol
        # the exact solver keeps the located state as computed (within a few ulp of the boundary, not moved onto it)
        assert abs(s.get("X")[0] - 1.0) <= 8 * 2.0 ** -52 and s.fmu.getInt32([s.vr["contact"]]) == [1]
        s.fmu.enterEventMode()
        need_update = s.fmu.updateDiscreteStates()[0]
        assert not need_update
        s.fmu.enterStepMode()
        event, terminate, early, t2 = s.fmu.doStep(t, 8.0 - t)
        assert (event, early) == (True, True)
        assert abs(t2 - t_switch) < 1e-12 * t_switch
        assert s.get("k") == [1.0 - 0.414]
    finally:
        s.close()


def test_early_return_not_without_flags():
    """earlyReturnAllowed without event mode (and the reverse): the step runs to its end."""
    for event_mode, early in [(False, True), (True, False)]:
        s = Slave3("SpurGearPair", event_mode, early)
        try:
            event, _, early_return, t = s.fmu.doStep(0.0, 8.0)
            assert (event, early_return, t) == (False, False, 8.0)
        finally:
            s.close()


def test_torsional_early_return_at_contact_change():
    """SpurGearTorsional: a step returns early just after the first contact change (bisection
    to the clock's resolution): a step to 0.99 of that time has not changed nContact yet."""
    start = {"tau1": 0.0, "tau2": 0.0, "w1_start": 10.0}  # gear 1 spun up: it closes the backlash at once
    s = Slave3("SpurGearTorsional", True, True, start)
    try:
        t, n0 = 0.0, s.fmu.getInt32([s.vr["nContact"]])[0]
        for _ in range(20):
            event, _, early, t_new = s.fmu.doStep(t, 0.0005)
            if s.fmu.getInt32([s.vr["nContact"]])[0] != n0:
                break
            s.fmu.enterEventMode(), s.fmu.updateDiscreteStates(), s.fmu.enterStepMode()
            t = t_new
        else:
            pytest.fail("no contact change in 20 steps")
        assert early and event
    finally:
        s.close()
    # the same step cut at 1 - 1e-9 of its length has no contact change: the change is at its end
    s = Slave3("SpurGearTorsional", False, False, start)
    try:
        if t > 0.0:
            s.fmu.doStep(0.0, t)
        s.fmu.doStep(t, (t_new - t) * (1.0 - 1e-9))
        assert s.fmu.getInt32([s.vr["nContact"]])[0] == n0
    finally:
        s.close()


def test_torsional_angle_clock_returns_early_at_every_switch_and_contact_change():
    """meshClock = 1: the mesh phase is z1 phi1, so a stiffness switch is where z1 phi1 / (2 pi) crosses
    n or n + eps - 1 (the rectangle's switch phases, from the parameters, not from the FMU). Steps of 1 ms
    over 20 ms with early return stop at each such crossing, at the phase to 1e-12 turns, and at each
    contact change; the run ends where the same run without early return ends (CVODE's tolerance)."""
    z1, eps = 30, 1.68
    start = {"meshClock": 1, "solver": 1, "tau1": 0.0, "tau2": 0.0, "w1_start": 100.0, "w2_start": 74.0}

    def run(early_return: bool):
        s = Slave3("SpurGearTorsional", True, early_return, start)
        t, returns = 0.0, []
        try:
            n_contact = s.fmu.getInt32([s.vr["nContact"]])[0]
            while t < 0.02 - 1e-15:
                event, _, early, t = s.fmu.doStep(t, min(1e-3, 0.02 - t))
                turns = z1 * s.get("phi1")[0] / (2.0 * math.pi)
                n_before, n_contact = n_contact, s.fmu.getInt32([s.vr["nContact"]])[0]
                contact_changed = n_contact != n_before
                if early:
                    returns.append((turns, contact_changed))
                if event:
                    s.fmu.enterEventMode(), s.fmu.updateDiscreteStates(), s.fmu.enterStepMode()
            return returns, turns, s.get("w1") + s.get("w2") + s.get("phi1")
        finally:
            s.close()

    returns, turns_end, final = run(True)
    at_switches = [turns for turns, contact_changed in returns if not contact_changed]
    switches = [k + f for k in range(int(turns_end) + 1) for f in (0.0, eps - 1.0) if 0.0 < k + f <= turns_end]
    assert len(switches) == 18 and len(at_switches) == len(switches)
    np.testing.assert_allclose(at_switches, switches, rtol=0.0, atol=1e-12)
    assert sum(contact_changed for _, contact_changed in returns) == 4  # the teeth meet and part, too
    _, _, final_without = run(False)
    np.testing.assert_allclose(final, final_without, rtol=1e-9)


def test_arrays_equal_fmi2_scalars():
    """A stiffness profile set as FMI 3.0 arrays gives the FMI 2.0 run of its scalars, bit for bit;
    the array's elements' own FMI 2.0 value references are not FMI 3.0 variables."""
    rng = np.random.default_rng(1)
    n = 8
    k = np.ones(64)
    k[:n] = rng.uniform(0.5, 1.5, n)
    frac = np.zeros(64)
    frac[:n] = rng.uniform(0.5, 1.5, n)
    frac[:n] /= frac[:n].sum()
    frac[n - 1] = 1.0 - frac[: n - 1].sum()
    s = Slave3("SpurGearPair", False, False, {"nLevels": n, "kLevel": k, "levelFraction": frac})
    d = tempfile.mkdtemp()
    try:
        extract(str(ROOT / "build" / "SpurGearPair.fmu"), d)
        md = read_model_description(d)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        f2 = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SpurGearPair", instanceName="t2")
        f2.instantiate()
        f2.setupExperiment(startTime=0.0)
        f2.enterInitializationMode()
        f2.setInteger([vr["nLevels"]], [n])
        f2.setReal([vr[f"kLevel[{i + 1}]"] for i in range(64)], list(k))
        f2.setReal([vr[f"levelFraction[{i + 1}]"] for i in range(64)], list(frac))
        f2.exitInitializationMode()
        names = ["X", "V", "Xmin", "Xmax", "tanLog"]
        for step in range(20):
            s.fmu.doStep(step * 3.0, 3.0)
            f2.doStep(step * 3.0, 3.0)
            assert [s.get(x)[0] for x in names] == f2.getReal([vr[x] for x in names])
            assert s.get("stepJacobian", 4) == f2.getReal([vr[x] for x in ["dX_dX0", "dX_dV0", "dV_dX0", "dV_dV0"]])
        assert s.get("kLevel", 64) == list(k)
        f2.terminate()
        f2.freeInstance()
        for bad in (vr["kLevel[2]"], vr["dX_dV0"]):
            with pytest.raises(Exception):
                s.fmu.getFloat64([bad], 1)
        with pytest.raises(Exception):
            s.fmu.getFloat64([s.vr["kLevel"]], 63)  # nValues must be the array's 64
    finally:
        s.close()
        shutil.rmtree(d, ignore_errors=True)


@pytest.mark.parametrize("model", MODELS)
def test_every_fmi2_variable_kept(model):
    """Every FMI 2.0 variable is in the FMI 3.0 description with its name, value reference, unit,
    min, max and start (Real -> Float64, Integer -> Int32), or is an element of an FMI 3.0 array
    whose value reference is its first element's, in order."""
    md2 = read_model_description(str(ROOT / "build" / f"{model}.fmu"))
    md3 = read_model_description(str(fmu3(model)))
    by_vr3 = {v.valueReference: v for v in md3.modelVariables}
    arrays = {v.valueReference: v for v in md3.modelVariables if v.dimensions}
    element_of = {}
    for vr, a in arrays.items():
        n = int(np.prod([int(d.start) for d in a.dimensions]))
        for k in range(n):
            element_of[vr + k] = (a, k)
    for v in md2.modelVariables:
        if v.valueReference in element_of and element_of[v.valueReference][0].name != v.name:
            a, k = element_of[v.valueReference]
            assert (a.unit, a.min, a.max) == (v.unit, v.min, v.max), v.name
            if v.start is not None:
                assert float(a.start.split()[k]) == float(v.start), v.name
            continue
        w = by_vr3[v.valueReference]
        assert w.name == v.name
        assert w.type == {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}[v.type]
        assert (w.causality, w.variability, w.unit, w.min, w.max) == (v.causality, v.variability, v.unit, v.min, v.max)
        assert (w.start is None) == (v.start is None) and (v.start is None or float(w.start) == float(v.start))

"""pysim's stiffness profile: the GearSystem field, the FMU parameters it becomes, the command line, the levels'
convergence to the continuous waveform (issue 16 items 3 and 4).

Oracles: the FMU's own variables read back after pysim set them (round trip);
:mod:`pysim.dynamics.reference` for the oracle's self-check; :mod:`pysim.dynamics.profile_reference`
(scipy ``solve_ivp`` on the continuous geometric waveform, restarted at its
jump and at every contact crossing) for the levels' convergence.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pysim.dynamics import reference
from pysim.cli.main import main as cli_main
from pysim.mesh.levels import StiffnessLevels, StiffnessProfile, sample_levels, write_profile_csv
from pysim.dynamics.orbit import integrate_orbit
from pysim.params import GearParams, ParameterError
from pysim.mesh.standard import geometric_levels, geometric_profile
from pysim.dynamics.profile_reference import poincare_points
from pysim.fmu.session import get_session
from pysim.system import GearSystem, OrbitSettings

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "pysim", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=timeout)


# ------------------------------------------------------------ GearSystem -> FMU parameters


def test_profile_reaches_the_fmu_parameters():
    """What session.start sets is what the FMU holds: nLevels, kLevel[i], levelFraction[i] read back exactly."""
    levels = geometric_levels(34, 34, 64)
    system = GearSystem(GearParams(Omega=1.3), stiffness=levels)
    integrate_orbit(system, OrbitSettings(0, 1))
    session = get_session(system.fmu_path)
    assert session.read_integers(["nLevels"]) == [64]
    k = session.read([f"kLevel[{i}]" for i in range(1, 65)])
    f = session.read([f"levelFraction[{i}]" for i in range(1, 65)])
    assert tuple(k) == levels.values and tuple(f) == levels.fractions
    # the next run without a profile is the rectangle again (the reset clears it)
    integrate_orbit(replace(system, stiffness=None), OrbitSettings(0, 1))
    assert session.read_integers(["nLevels"]) == [0]


def test_two_level_profile_equal_to_the_rectangle_is_bit_identical():
    params = GearParams(Omega=1.3)
    rect, periods = GearSystem(params), OrbitSettings(0, 60)
    two = replace(rect, stiffness=StiffnessLevels((params.eps - 1, 2 - params.eps), (1 + params.a, 1 - params.b)))
    a, b = integrate_orbit(rect, periods), integrate_orbit(two, periods)
    assert np.array_equal(a.poincare, b.poincare) and (a.x_min, a.x_max, a.lle) == (b.x_min, b.x_max, b.lle)


def test_profile_changes_the_orbit():
    """Negative control for the test above: the geometric waveform is another model."""
    system, periods = GearSystem(GearParams(Omega=1.3)), OrbitSettings(0, 20)
    a = integrate_orbit(system, periods).poincare
    b = integrate_orbit(replace(system, stiffness=geometric_levels(34, 34, 8)), periods).poincare
    assert np.abs(a - b).max() > 1e-3


@pytest.mark.parametrize("name, value", [("a", 0.2), ("b", 0.3), ("eps", 1.5)])
def test_system_refuses_rectangle_settings_a_profile_would_ignore(name, value):
    system = GearSystem(stiffness=geometric_levels(34, 34, 4))
    with pytest.raises(ParameterError, match=rf"^{name} = .*would be ignored"):
        system.with_value(name, value)
    with pytest.raises(ParameterError, match=rf"^{name} = .*would be ignored"):
        GearSystem(GearParams().with_value(name, value), stiffness=system.stiffness)
    GearSystem(GearParams().with_value(name, value))  # without a profile it is the model's parameter


def test_system_refuses_a_stiffness_that_is_not_levels():
    with pytest.raises(TypeError, match="stiffness"):
        GearSystem(stiffness={"nLevels": 2})


# ------------------------------------------------------------ command line


def test_cli_geometry_route_gives_the_levels_of_the_waveform():
    """classify --stiffness-geometry 34,34 --stiffness-levels 8 labels the same orbit as the Python route."""
    proc = run_cli("classify", "--Omega", 0.75, "--stiffness-geometry", "34,34", "--stiffness-levels", 8,
                   "--transient", 200, "--sample", 64, "--json")
    assert proc.returncode == 0, proc.stderr
    import json

    record = json.loads(proc.stdout)
    orbit = integrate_orbit(GearSystem(GearParams(Omega=0.75),
                                       stiffness=geometric_levels(34, 34, 8)), OrbitSettings(200, 64))
    assert (record["x_min"], record["x_max"]) == (orbit.x_min, orbit.x_max)


def test_cli_profile_csv_route_equals_the_levels_of_the_file(tmp_path):
    profile = geometric_profile(34, 44)
    path = write_profile_csv(tmp_path / "p.csv", profile)
    proc = run_cli("orbit", "--Omega", 1.3, "--stiffness-profile", path, "--stiffness-levels", 16, "--transient", 0,
                   "--sample", 5, "--show", 1)
    assert proc.returncode == 0, proc.stderr
    orbit = integrate_orbit(GearSystem(GearParams(Omega=1.3),
                                       stiffness=sample_levels(profile, 16)), OrbitSettings(0, 5))
    x, v = orbit.poincare[-1]
    assert f"{x: .12f} {v: .12f}" in proc.stdout


REFUSED = {
    "--a with a profile": (["classify", "--stiffness-geometry", "34,34", "--a", 0.2], "--a 0.2: would be ignored"),
    "--eps with a profile": (["orbit", "--stiffness-geometry", "34,34", "--eps", 1.5], "--eps 1.5: would be ignored"),
    "levels without a profile": (["classify", "--stiffness-levels", 8], "--stiffness-levels 8: would be ignored"),
    "both routes": (["classify", "--stiffness-geometry", "34,34", "--stiffness-profile", "x.csv"],
                    "not allowed with argument"),
    "65 levels": (["classify", "--stiffness-geometry", "34,34", "--stiffness-levels", 65], "--stiffness-levels 65"),
    "0 levels": (["classify", "--stiffness-geometry", "34,34", "--stiffness-levels", 0], "--stiffness-levels 0"),
    "one tooth number": (["classify", "--stiffness-geometry", "34"], "--stiffness-geometry '34'"),
    "too few teeth": (["classify", "--stiffness-geometry", "3,34"], "--stiffness-geometry 3,34: pinion.teeth"),
    "missing file": (["classify", "--stiffness-profile", "/nonexistent.csv"],
                     "--stiffness-profile /nonexistent.csv: does not exist"),
    "sweep of a": (["sweep", "--param", "a", "--start", 0.1, "--stop", 0.2, "--points", 3,
                    "--stiffness-geometry", "34,34"], "--param a: would be ignored"),
}


def main_in_process(capsys, *args):
    """``pysim ARGS`` in this process (the refusals come before any computation): status, stdout, stderr."""
    status = cli_main([str(a) for a in args])
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.mark.parametrize("case", REFUSED)
def test_cli_refuses_with_one_line_naming_the_option(case, capsys):
    args, expected = REFUSED[case]
    status, out, err = main_in_process(capsys, *args)
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], err
    assert not out


@pytest.mark.parametrize("text, expected", [
    ("phase,k_over_km\n0,1\n0.5,-1\n", "k_over_km must be > 0"),
    ("phase,k\n0,1\n0.5,1\n", "header phase,k_over_km"),
    ("phase,k_over_km\n0.1,1\n0.5,1\n", "phase must start at 0"),
    ("phase,k_over_km\n0,1\n0.5,abc\n", "could not convert"),
])
def test_cli_refuses_a_bad_profile_file(tmp_path, text, expected, capsys):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    status, _, err = main_in_process(capsys, "classify", "--stiffness-profile", path)
    assert status == 2
    line = err.strip()
    assert "\n" not in line and line.startswith(f"pysim: error: --stiffness-profile {path}: ") and expected in line


# ------------------------------------------------------------ the oracle and the levels' convergence


def test_oracle_reproduces_the_rectangle_reference():
    """The continuous-waveform oracle with a two-level profile is pysim.dynamics.reference's rectangle (3e-12 measured).

    The oracle takes a profile over its own mean (as sample_levels does), so the rectangle here has mean 1:
    (eps - 1) a = (2 - eps) b.
    """
    params = GearParams(Omega=1.3, a=0.2, b=0.425)
    e = params.eps - 1
    assert e * params.a == pytest.approx((1 - e) * params.b, abs=1e-15)
    rectangle = StiffnessProfile(np.array([0, e, e, 1.0]), np.array([1 + params.a, 1 + params.a, 1 - params.b,
                                                                      1 - params.b]))
    ours = poincare_points(params, rectangle, 0.0, 0.0, 20)
    ref = reference.integrate_orbit(params, 0.0, 0.0, 20).poincare
    assert np.abs(ours - ref).max() < 1e-9


#: The Omega of the convergence claim (zeta = 0.02).
CONVERGENCE_OMEGA = 0.75
#: Periods from rest compared: later in the transient its sensitivity amplifies every difference (over 40
#: periods the 64-level error grows to 5e-2), so the first ones measure the waveform's approximation.
CONVERGENCE_PERIODS = 3


def test_levels_converge_monotonically_to_the_continuous_waveform():
    """The levels table's claim: the Poincaré error against the continuous waveform falls with every doubling.

    Over the first 3 periods from rest (with contact changes), the largest
    distance of the FMU's Poincaré points with n levels from the oracle's falls
    monotonically for n = 2 .. 64, and by at least a factor 3 per doubling
    from 4 levels on (measured: 1.6e-1, 1.5e-1, 4.2e-2, 9.3e-3, 2.3e-3,
    5.7e-4: second order, as level means of a smooth waveform give).
    """
    params = GearParams(Omega=CONVERGENCE_OMEGA)
    profile = geometric_profile(34, 34)
    oracle = poincare_points(params, profile, 0.0, 0.0, CONVERGENCE_PERIODS)[1:]
    errors = {}
    for n in (2, 4, 8, 16, 32, 64):
        orbit = integrate_orbit(GearSystem(params, stiffness=sample_levels(profile, n)),
                                OrbitSettings(0, CONVERGENCE_PERIODS))
        errors[n] = float(np.abs(orbit.poincare - oracle).max())
    print(f"\nlevels vs continuous waveform, max Poincaré error over {CONVERGENCE_PERIODS} periods:",
          ", ".join(f"{n}: {e:.2e}" for n, e in errors.items()))
    ns = sorted(errors)
    assert all(errors[a] > errors[b] for a, b in zip(ns, ns[1:])), errors
    assert all(errors[a] > 3 * errors[b] for a, b in zip(ns[1:], ns[2:])), errors
    assert orbit.contact_changes >= 2  # the crossings were exercised


# ------------------------------------------------------------ the report section


def test_dynamics_section_writes_both_diagrams_and_resumes(tmp_path):
    """A coarse run: both figures, the comparison, the levels table; a rerun takes every point from the store."""
    import re
    import sqlite3

    from pysim.studies.stiffness_dynamics import (LEVEL_COUNTS, LEVEL_OMEGAS, STORE_FILE, WAVEFORMS, Resolution,
                                          dynamics_section)

    coarse = Resolution(omega_points=5, orbit=OrbitSettings(n_transient=50, n_sample=64), probe=False)
    first = dynamics_section(tmp_path, coarse, jobs=1)
    assert set(WAVEFORMS) == {"rectangle", "geometry", "geometry_seed_mean"}
    for name in WAVEFORMS:
        assert (tmp_path / f"stiffness_{name}_bifurcation.png").stat().st_size > 10_000
        assert f"(stiffness_{name}_bifurcation.png)" in first
    assert first.count(" of 5;") + first.count(" of 5.") == 2  # agreement counts of both geometric readings
    assert all(f"Omega = {o:g}" in first for o in LEVEL_OMEGAS)
    with sqlite3.connect(tmp_path / STORE_FILE) as db:
        stored = db.execute("SELECT COUNT(*) FROM points").fetchone()[0]
    assert stored == 3 * 5 + len(LEVEL_OMEGAS) * len(LEVEL_COUNTS) + 3 * 6
    second = dynamics_section(tmp_path, coarse, jobs=1)
    with sqlite3.connect(tmp_path / STORE_FILE) as db:
        assert db.execute("SELECT COUNT(*) FROM points").fetchone()[0] == stored
    strip = lambda text: re.sub(r"; \d+ s here", "", text)  # noqa: E731 - the elapsed time differs
    assert strip(first) == strip(second)


def test_the_geometric_readings_have_the_means_they_claim():
    """Own mean: mean k 1; the seed's km: the rectangle's mean, (eps - 1)(1 + a) + (2 - eps)(1 - b) = 0.9464."""
    from pysim.studies.stiffness_dynamics import seed_rectangle_mean, waveform_system

    assert seed_rectangle_mean() == pytest.approx(0.68 * 1.116 + 0.32 * 0.586, abs=1e-15)
    for name, mean in (("geometry", 1.0), ("geometry_seed_mean", seed_rectangle_mean())):
        levels = waveform_system(name).stiffness
        assert sum(f * v for f, v in zip(levels.fractions, levels.values)) == pytest.approx(mean, rel=1e-12)
    assert waveform_system("rectangle").stiffness is None


def test_label_differences_are_runs_of_disagreeing_points():
    from pysim.studies.stiffness_dynamics import Difference, label_differences

    values = [0.1, 0.2, 0.3, 0.4, 0.5]
    found = label_differences(values, ["P1", "P2", "P2", "P1", "chaos"], ["P1", "P1", "P3", "P1", "P2"])
    assert found == [Difference(0.2, 0.3, 2, ("P2",), ("P1", "P3")), Difference(0.5, 0.5, 1, ("chaos",), ("P2",))]


# ------------------------------------------------------------ SpurGearTorsional from gear data


def test_torsional_fmu_takes_its_mesh_from_gear_data():
    """The route of pysim.mesh.torsional: kh(t) of SpurGearTorsional is km kLevel[i] on level i of the period."""
    import fmpy

    from pysim.mesh.geometry import Gear, GearPair
    from pysim.fmu.logging import claim_logger_proxy
    from pysim.mesh.torsional import torsional_mesh_parameters

    pair = GearPair(Gear(teeth=34), Gear(teeth=44))
    start = torsional_mesh_parameters(pair, 16)
    assert start["nLevels"] == 16 and start["rb1"] == pair.pinion_geometry.base_radius
    omega_h = 4000.0
    period = 2 * np.pi / omega_h
    try:
        result = fmpy.simulate_fmu(str(ROOT / "build" / "SpurGearTorsional.fmu"), fmi_type="CoSimulation",
                                   start_values={**start, "omega_h": omega_h}, stop_time=3 * period,
                                   output_interval=period / 97, output=["kh"])
    finally:
        claim_logger_proxy()
    edges = np.concatenate(([0.0], np.cumsum([start[f"levelFraction[{i}]"] for i in range(1, 17)])))
    checked = 0
    for t, kh in zip(result["time"], result["kh"]):
        phase = t / period - np.floor(t / period)
        if np.min(np.abs(edges - phase)) < 1e-6 or t == 0:  # an output at a switch may show either side
            continue
        level = int(np.searchsorted(edges, phase, side="right"))
        assert kh == pytest.approx(start["km"] * start[f"kLevel[{level}]"], rel=1e-14), (t, level)
        checked += 1
    assert checked > 250

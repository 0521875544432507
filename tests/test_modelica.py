"""Checks of the Modelica package modelica/SpurGear.

* every .mo file parses with pymoca's parser and every class flattens with
  ``pymoca.tree.flatten`` (no CasADi back end is used anywhere);
* layout (within clauses, package.order), documentation and experiment
  annotations;
* GearPairDimensionless, run through the evaluator of tests/modelica_eval.py
  (which interprets the flattened expression tree), against an independent
  hand-written scipy implementation of the seed equations, and against the
  FMU build/SpurGearPair.fmu;
* names, defaults, units and descriptions: Modelica model vs
  fmu_build/modelDescription.xml;
* GearPairTorsional reduces to GearPairDimensionless (normalisation).

Run with ``-s`` to see the measured disagreements.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pymoca.ast as mast
import pymoca.parser

from modelica_eval import (PACKAGE_DIR, FlatModel, annotation_value, find_class,
                           flatten, iter_classes, load_package, mo_files)

ROOT = Path(__file__).resolve().parents[1]
FMU_FILE = ROOT / "build" / "SpurGearPair.fmu"
MODEL_DESCRIPTION = ROOT / "fmu_build" / "modelDescription.xml"

DEFAULTS = dict(zeta=0.02, Omega=0.7, Fm=0.1, Fah=0.2, a=0.116, b=0.414, eps=1.68, phi=0.0)
N_PERIODS = 50
#: Excitation frequencies compared at 1e-8.  They are chosen (and checked in
#: test_compared_points_are_periodic) to give a motion from zero initial
#: conditions that is insensitive to perturbations over 50 periods and settles
#: on a periodic orbit; chaotic points cannot be compared pointwise.
COMPARE_OMEGAS = (0.5, 0.6, 0.7, 1.8)
REL_TOL = 1e-8
#: Integrator tolerance (rtol = atol) of the scipy runs.  With 1e-12 the
#: DOP853 error at Omega = 0.6 is amplified to ~3e-8 of the extent during the
#: transient (measured against the FMU's exact piecewise-linear solver); 1e-13
#: brings it to ~6e-10.
TOL = 1e-13
#: Length of the run used to verify that the compared points are periodic.
N_LONG = 200


@lru_cache(maxsize=None)
def tree():
    return load_package()


def mesh_breaks(T: float, eps: float, n_periods: int) -> list[float]:
    """Stiffness switch times n T and (n + eps - 1) T."""
    out = []
    for n in range(n_periods + 1):
        out += [n * T, (n + eps - 1.0) * T]
    return out


# ---------------------------------------------------------------------------
# Independent reference: the seed equations written out by hand.
# ---------------------------------------------------------------------------

def reference(Omega, n_periods=N_PERIODS, zeta=0.02, Fm=0.1, Fah=0.2, a=0.116, b=0.414,
              eps=1.68, phi=0.0, X0=0.0, V0=0.0, tol=TOL):
    """X'' + 2 zeta X' + k f(X) = Fm + Fah Omega^2 sin(Omega tau + phi).

    Integrates interval by interval of constant stiffness and stops at every
    contact boundary X = +-1.  Returns the Poincare points (X, V) at tau = n T
    and the (X, V) extent of the trajectory.
    """
    T = 2.0 * math.pi / Omega
    y = np.array([X0, V0], float)
    points = [y.copy()]
    lo, hi = y.copy(), y.copy()
    for n in range(n_periods):
        for k, t_from, t_to in ((1.0 + a, n * T, (n + eps - 1.0) * T),
                                (1.0 - b, (n + eps - 1.0) * T, (n + 1) * T)):
            t = t_from
            while True:
                X, V = y
                # On a contact boundary the sign of V decides the side entered.
                if abs(X - 1.0) < 1e-12:
                    side = 1 if V > 0 else 0
                elif abs(X + 1.0) < 1e-12:
                    side = -1 if V < 0 else 0
                else:
                    side = 1 if X > 1.0 else (-1 if X < -1.0 else 0)

                def rhs(tt, yy, k=k, side=side):
                    f = yy[0] - side if side else 0.0
                    return (yy[1], Fm + Fah * Omega**2 * math.sin(Omega * tt + phi)
                            - k * f - 2.0 * zeta * yy[1])

                events = []
                if side >= 0:
                    upper = lambda tt, yy: yy[0] - 1.0  # noqa: E731
                    upper.terminal, upper.direction = True, (-1.0 if side == 1 else 1.0)
                    events.append(upper)
                if side <= 0:
                    lower = lambda tt, yy: yy[0] + 1.0  # noqa: E731
                    lower.terminal, lower.direction = True, (1.0 if side == -1 else -1.0)
                    events.append(lower)
                sol = solve_ivp(rhs, (t, t_to), y, method="DOP853", rtol=tol, atol=tol,
                                events=events)
                assert sol.status >= 0, sol.message
                lo = np.minimum(lo, sol.y.min(axis=1))
                hi = np.maximum(hi, sol.y.max(axis=1))
                if sol.status == 1:
                    te = min(ev[0] for ev in sol.t_events if len(ev))
                    i = next(j for j, ev in enumerate(sol.t_events) if len(ev) and ev[0] == te)
                    t, y = te, sol.y_events[i][0].copy()
                    continue
                y = sol.y[:, -1].copy()
                break
        points.append(y.copy())
    return np.array(points), hi - lo


@lru_cache(maxsize=None)
def reference_run(Omega):
    return reference(Omega)


@lru_cache(maxsize=None)
def modelica_run(Omega, n_periods=N_PERIODS, X0=0.0, tol=TOL, **params):
    """Poincare points and result of GearPairDimensionless via modelica_eval."""
    model = FlatModel(tree(), "SpurGear.GearPairDimensionless",
                      parameters=dict(Omega=Omega, **params), start={"X": X0})
    T = 2.0 * math.pi / Omega
    eps = model.parameter_values["eps"]
    res = model.simulate(n_periods * T, mesh_breaks(T, eps, n_periods), rtol=tol, atol=tol)
    return np.array([res.at(n * T) for n in range(n_periods + 1)]), res


def relative_disagreement(points, ref_points, size):
    """max |difference| over the Poincare points, per component, / extent."""
    return np.abs(np.asarray(points) - ref_points).max(axis=0) / size


# ---------------------------------------------------------------------------
# Parsing, flattening, layout, documentation
# ---------------------------------------------------------------------------

def test_every_file_parses_and_is_placed_correctly():
    files = mo_files()
    assert len(files) >= 15
    for path in files:
        text = path.read_text()
        parsed = pymoca.parser.parse(text)      # raises ModelicaSyntaxError
        rel = path.relative_to(PACKAGE_DIR.parent)
        pkg = ".".join(rel.parts[:-1])
        within = re.search(r"^\s*within\s*([\w.]*)\s*;", text, re.M)
        assert within, f"{rel}: no within clause"
        name = rel.parts[-2] if path.name == "package.mo" else path.stem
        expected_within = ".".join(rel.parts[:-2]) if path.name == "package.mo" else pkg
        assert within.group(1) == expected_within, f"{rel}: within {within.group(1)}"
        node = parsed
        for part in (expected_within.split(".") if expected_within else []):
            node = node.classes[part]
        assert name in node.classes, f"{rel} does not define {name}"


def test_package_order_lists_every_class():
    for order in PACKAGE_DIR.rglob("package.order"):
        pkg_dir = order.parent
        listed = order.read_text().split()
        dotted = ".".join(pkg_dir.relative_to(PACKAGE_DIR.parent).parts)
        pkg = find_class(tree(), dotted)
        present = set(pkg.classes) | {n for n, s in pkg.symbols.items() if "constant" in s.prefixes}
        assert sorted(listed) == sorted(present), f"{order}: {listed} vs {sorted(present)}"
        for child in pkg_dir.iterdir():
            if child.suffix == ".mo" and child.name != "package.mo":
                assert child.stem in listed, f"{child} missing from {order}"
            if child.is_dir():
                assert child.name in listed, f"{child} missing from {order}"


def _all_classes():
    return [(n, c) for n, c in iter_classes(tree()) if n.startswith("SpurGear")]


def test_every_model_and_connector_flattens():
    flattened = []
    for name, cls in _all_classes():
        if cls.type in ("model", "block", "connector") and not cls.partial:
            flat = flatten(tree(), name)
            assert flat.symbols, name
            flattened.append(name)
    assert "SpurGear.GearPairDimensionless" in flattened
    assert "SpurGear.GearPairTorsional" in flattened
    assert len(flattened) >= 15


def test_every_class_is_documented():
    for name, cls in _all_classes():
        if cls.is_short_class_definition or cls.type == "type":
            continue
        info = annotation_value(cls, "Documentation", "info")
        assert isinstance(info, str) and len(info) > 40, f"{name}: no Documentation(info)"


def test_no_noevent_hides_discontinuities():
    for path in mo_files():
        code = re.sub(r'"(?:\\.|[^"\\])*"', '""', path.read_text())   # drop strings
        assert "noEvent" not in code, path


def test_discontinuities_are_event_generating():
    """Stiffness: floor() and a time-only relation; contact: two state relations."""
    model = FlatModel(tree(), "SpurGear.GearPairDimensionless")
    kinds = sorted((n.kind, n.op, sd) for n, sd in zip(model.nodes, model._state_dep))
    assert kinds == [("fun", "floor", False), ("rel", "<", False),
                     ("rel", "<", True), ("rel", ">", True)]
    assert model.states == ["X", "V"]
    # The stiffness phase: k = 1 + a on [0, (eps-1) T), 1 - b on [(eps-1) T, T).
    T = 2 * math.pi / 0.7
    for tau, k in ((0.0, 1.116), (0.679 * T, 1.116), (0.681 * T, 0.586), (0.999 * T, 0.586),
                   (1.0001 * T, 1.116), (7.5 * T, 1.116), (7.9 * T, 0.586)):
        R = [0.0] * len(model.nodes)
        for _ in range(3):
            R = [float(v) for v in model._live(tau, np.zeros(2), R)]
        assert model.variables(tau, np.zeros(2), R)["k"] == pytest.approx(k, abs=1e-15), tau
    # Dead zone and contact flag.
    for X, f, c in ((1.5, 0.5, 1), (1.0, 0.0, 0), (0.3, 0.0, 0), (-1.0, 0.0, 0), (-2.0, -1.0, -1)):
        y = np.array([X, 0.0])
        R = [0.0] * len(model.nodes)
        for _ in range(3):
            R = [float(v) for v in model._live(0.1, y, R)]
        v = model.variables(0.1, y, R)
        assert (v["f"], v["contact"], v["Fmesh"]) == (pytest.approx(f), c, pytest.approx(1.116 * f))


SEED_POINTS = {
    "Omega0_7_Period1": (0.7, 0.02),
    "Omega0_9_Period4": (0.9, 0.02),
    "Omega1_219_Chaos": (1.219, 0.02),
    "Omega1_3_Period3": (1.3, 0.02),
    "Omega1_442_Period6": (1.442, 0.02),
    "Zeta0_Chaos": (0.7, 0.0),
    "Zeta0_01_Period3": (0.7, 0.01),
    "ImpactStates_Omega0_7": (0.7, 0.02),
}


@pytest.mark.parametrize("name", sorted(SEED_POINTS))
def test_examples_are_the_seed_study_points(name):
    full = f"SpurGear.Examples.{name}"
    flat = flatten(tree(), full)
    Omega, zeta = SEED_POINTS[name]
    assert flat.symbols["Omega"].value.value == pytest.approx(Omega)
    assert flat.symbols["zeta"].value.value == pytest.approx(zeta)
    for p in ("Fm", "Fah", "a", "b", "eps", "phi"):
        assert flat.symbols[p].value.value == pytest.approx(DEFAULTS[p]), p
    cls = find_class(tree(), full)
    stop = annotation_value(cls, "experiment", "StopTime")
    interval = annotation_value(cls, "experiment", "Interval")
    tol = annotation_value(cls, "experiment", "Tolerance")
    assert tol is not None and tol <= 1e-8
    T = 2 * math.pi / Omega
    # Whole number of excitation periods, 50 output points per period.
    assert stop / T == pytest.approx(round(stop / T), abs=1e-6) and round(stop / T) >= 100
    assert T / interval == pytest.approx(50, abs=1e-6)


def test_other_examples_have_experiments():
    for name in ("TorsionalStudyPoint", "Drivetrain"):
        cls = find_class(tree(), f"SpurGear.Examples.{name}")
        for key in ("StopTime", "Interval", "Tolerance"):
            assert annotation_value(cls, "experiment", key) > 0, (name, key)
    assert set(SEED_POINTS) | {"TorsionalStudyPoint", "Drivetrain"} == \
        set(find_class(tree(), "SpurGear.Examples").classes)


# ---------------------------------------------------------------------------
# Modelica model vs hand-written reference vs FMU
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("Omega", COMPARE_OMEGAS)
def test_compared_points_are_periodic(Omega):
    """Perturbations do not grow and the motion settles on a periodic orbit."""
    # A looser tolerance is enough here (the perturbation is 1e-7) and faster.
    points, _ = modelica_run(Omega, N_LONG, tol=1e-10)
    perturbed, _ = modelica_run(Omega, N_PERIODS, X0=1e-7, tol=1e-10)
    growth = np.abs(perturbed[N_PERIODS] - points[N_PERIODS]).max() / 1e-7
    periods = [p for p in range(1, 9)
               if np.abs(points[-1] - points[-1 - p]).max() < 1e-6
               and np.abs(points[-2] - points[-2 - p]).max() < 1e-6]
    print(f"\nOmega={Omega}: perturbation growth over {N_PERIODS} periods {growth:.3g}, "
          f"period after {N_LONG} periods: {periods[0] if periods else None}")
    assert growth < 100, "sensitive to perturbations: cannot be compared pointwise"
    assert periods, "Poincare points are not periodic with period <= 8"


@pytest.mark.parametrize("Omega", COMPARE_OMEGAS)
def test_modelica_matches_reference(Omega, record_property):
    ref_points, size = reference_run(Omega)
    points, res = modelica_run(Omega)
    rel = relative_disagreement(points, ref_points, size)
    final = np.abs(points[-1] - ref_points[-1]) / size
    print(f"\nModelica vs reference, Omega={Omega}: max over {N_PERIODS} Poincare points "
          f"X {rel[0]:.2e}, V {rel[1]:.2e}; at {N_PERIODS} T X {final[0]:.2e}, V {final[1]:.2e} "
          f"(extent X {size[0]:.3f}, V {size[1]:.3f}; {res.n_events} contact events)")
    record_property(f"modelica_vs_reference_{Omega}", rel.tolist())
    assert res.n_events > N_PERIODS          # impacting motion: events were exercised
    assert rel.max() < REL_TOL


def test_comparison_detects_a_small_model_change():
    """Negative control: the reference and the evaluator run the same arithmetic
    in the same order (so they agree to the last bit); a phase change of 1e-6
    rad must still show up far above REL_TOL."""
    ref_points, size = reference_run(0.7)
    points, _ = modelica_run(0.7, 10, phi=1e-6)
    rel = relative_disagreement(points, ref_points[:11], size)
    print(f"\nphi = 1e-6 vs phi = 0 after 10 periods: X {rel[0]:.2e}, V {rel[1]:.2e}")
    assert rel.max() > 100 * REL_TOL


@pytest.fixture(scope="module")
def fmu():
    if not FMU_FILE.is_file():
        pytest.skip(f"{FMU_FILE} not built (make fmu builds it; make test does so first)")
    return str(FMU_FILE)


@pytest.mark.parametrize("Omega", COMPARE_OMEGAS)
def test_fmu_matches_modelica_and_reference(Omega, fmu, record_property):
    from fmpy import simulate_fmu

    T = 2.0 * math.pi / Omega
    out = simulate_fmu(fmu, fmi_type="CoSimulation", start_values={"Omega": Omega},
                       stop_time=N_PERIODS * T, output_interval=T, output=["X", "V"])
    assert len(out) == N_PERIODS + 1
    assert out["time"][-1] == pytest.approx(N_PERIODS * T, rel=1e-12)
    fmu_points = np.column_stack([out["X"], out["V"]])
    ref_points, size = reference_run(Omega)
    points = modelica_run(Omega)[0]
    rel_ref = relative_disagreement(fmu_points, ref_points, size)
    rel_mo = relative_disagreement(fmu_points, points, size)
    print(f"\nFMU vs reference, Omega={Omega}: X {rel_ref[0]:.2e}, V {rel_ref[1]:.2e}; "
          f"FMU vs Modelica: X {rel_mo[0]:.2e}, V {rel_mo[1]:.2e}")
    record_property(f"fmu_vs_reference_{Omega}", rel_ref.tolist())
    record_property(f"fmu_vs_modelica_{Omega}", rel_mo.tolist())
    assert rel_ref.max() < REL_TOL
    assert rel_mo.max() < REL_TOL


# ---------------------------------------------------------------------------
# Interface: Modelica model vs fmu_build/modelDescription.xml
# ---------------------------------------------------------------------------

def _xml_variables():
    if not MODEL_DESCRIPTION.is_file():
        pytest.skip(f"{MODEL_DESCRIPTION} does not exist yet")
    root = ET.parse(MODEL_DESCRIPTION).getroot()
    types = {}
    for td in root.iter("SimpleType"):
        for child in td:
            types[td.get("name")] = child.attrib
    out = {}
    for sv in root.iter("ScalarVariable"):
        typ = next(iter(sv))
        attrs = dict(types.get(typ.get("declaredType"), {}))
        attrs.update(typ.attrib)
        out[sv.get("name")] = dict(sv.attrib, type=typ.tag, **{f"t_{k}": v for k, v in attrs.items()})
    return out


def _norm(text):
    return " ".join((text or "").split())


def test_modelica_variables_match_model_description():
    xml = _xml_variables()
    flat = flatten(tree(), "SpurGear.GearPairDimensionless")
    public = {n: s for n, s in flat.symbols.items()
              if s.visibility == mast.Visibility.PUBLIC}
    assert set(public) == {"zeta", "Omega", "Fm", "Fah", "a", "b", "eps", "phi",
                           "X", "V", "k", "f", "Fmesh", "contact"}
    for name, sym in public.items():
        assert name in xml, f"{name} missing in modelDescription.xml"
        var = xml[name]
        assert _norm(var.get("description")) == _norm(sym.comment), \
            f"{name}: description {var.get('description')!r} vs Modelica {sym.comment!r}"
        mtype = sym.type.name if hasattr(sym.type, "name") else str(sym.type)
        assert var["type"] == mtype, name
        unit = sym.unit.value if isinstance(sym.unit, mast.Primary) else sym.unit
        if mtype == "Real":
            assert var.get("t_unit") == unit, f"{name}: unit {var.get('t_unit')} vs {unit}"
        if "parameter" in sym.prefixes:
            assert var["causality"] == "parameter", name
            assert float(var["t_start"]) == pytest.approx(sym.value.value, abs=0, rel=1e-15), name
            assert float(var["t_start"]) == pytest.approx(DEFAULTS[name], abs=0, rel=1e-15), name
        elif "output" in sym.prefixes:
            assert var["causality"] == "output", name
        else:                                   # the states X, V (outputs of the FMU, issue 9)
            assert var["causality"] == "output" and var.get("initial") == "exact", name
            assert float(var["t_start"]) == sym.start.value == 0, name
            assert sym.fixed.value is True, name
    fmu_only = sorted(set(xml) - set(public))
    print(f"\nFMU-only variables (not in the Modelica model): {fmu_only}")


# ---------------------------------------------------------------------------
# Normalisation: GearPairTorsional reduces to GearPairDimensionless
# ---------------------------------------------------------------------------

PHYSICAL = dict(J1=0.043, J2=0.17, r1=0.037, r2=0.092, k_mean=3.3e8, b_half=3.7e-5)


def test_torsional_model_normalises_to_dimensionless_model():
    Omega, zeta, phi, n_periods = 0.6, 0.025, 0.4, 20
    params = dict(PHYSICAL, Omega_d=Omega, zeta_d=zeta, phi_d=phi, Fm_d=0.12, Fah_d=0.17)
    phys = FlatModel(tree(), "SpurGear.Examples.TorsionalStudyPoint", parameters=params)
    p = phys.parameter_values
    me = 1.0 / (PHYSICAL["r1"] ** 2 / PHYSICAL["J1"] + PHYSICAL["r2"] ** 2 / PHYSICAL["J2"])
    wn = math.sqrt(PHYSICAL["k_mean"] / me)
    # The gear pair's own final parameters reproduce the dimensionless point.
    assert p["pair.me"] == pytest.approx(me, rel=1e-14)
    assert p["pair.omega_n"] == pytest.approx(wn, rel=1e-14)
    assert p["pair.zeta"] == pytest.approx(zeta, rel=1e-14)
    assert p["pair.Omega"] == pytest.approx(Omega, rel=1e-14)
    assert p["pair.Fah"] == pytest.approx(0.17, rel=1e-14)

    bh, r1, r2 = PHYSICAL["b_half"], PHYSICAL["r1"], PHYSICAL["r2"]
    Tm = 2 * math.pi / p["pair.omega_h"]
    scale = {"pair.theta1": bh / r1, "pair.theta2": bh / r2,
             "pair.w1": bh * wn / r1, "pair.w2": bh * wn / r2}
    atol = np.array([1e-12 * scale[n] for n in phys.states])
    res = phys.simulate(n_periods * Tm, mesh_breaks(Tm, p["pair.eps"], n_periods),
                        rtol=1e-12, atol=atol)

    dim_points, dim_res = modelica_run(Omega, n_periods=n_periods, zeta=zeta, phi=phi,
                                       Fm=0.12, Fah=0.17)
    XV = []
    for n in range(n_periods + 1):
        y = res.at(n * Tm)
        R = phys._modes(n * Tm, (n + 0.5) * Tm, y, [0.0] * len(phys.nodes))
        v = phys.variables(n * Tm, y, R)
        XV.append((v["pair.x"] / bh, v["pair.v"] / (bh * wn)))
        assert v["X"] == pytest.approx(v["pair.x"] / bh, rel=1e-15)
        assert v["tau"] == pytest.approx(wn * n * Tm, rel=1e-15)
    XV = np.array(XV)
    assert XV[0] == pytest.approx([0.0, 0.0], abs=1e-14)
    size = np.ptp(dim_res.y, axis=0)
    rel = relative_disagreement(XV, dim_points, size)
    print(f"\nTorsional (x/bh, v/(bh omega_n)) vs dimensionless over {n_periods} periods: "
          f"X {rel[0]:.2e}, V {rel[1]:.2e}; contact events {res.n_events} vs {dim_res.n_events}")
    assert res.n_events == dim_res.n_events
    assert rel.max() < 1e-8
    # No rigid-body drift: the zero-momentum start keeps the angles of order bh/rb.
    assert np.abs(res.state("pair.theta1")).max() < 100 * bh / r1


def test_drivetrain_example_runs():
    model = FlatModel(tree(), "SpurGear.Examples.Drivetrain")
    p = model.parameter_values
    Tm = 2 * math.pi / p["gears.omega_h"]
    n = 40
    res = model.simulate(n * Tm, mesh_breaks(Tm, p["gears.eps"], n), rtol=1e-10, atol=1e-12)
    assert np.all(np.isfinite(res.y))
    assert res.n_events > 0                      # the backlash is crossed
    y = res.y[-1]
    R = model._modes(n * Tm, (n + 0.5) * Tm, y, [0.0] * len(model.nodes))
    v = model.variables(n * Tm, y, R)
    # Kinematics through the gear pair: rb1 w1 = rb2 w2 up to the mesh deflection rate.
    assert abs(p["gears.rb1"] * v["gears.w1"] - p["gears.rb2"] * v["gears.w2"]) < 1.0
    assert v["gears.contact"] in (-1, 0, 1)

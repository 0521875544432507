"""Two-parameter curves (pysim.dynamics.curves, pysim continue2) against one-parameter continuation.

Oracle: :func:`pysim.dynamics.continuation.branch.follow_branch` at a held zeta, its own corrector on
``P^n(x) = x`` in (X, V, Omega) and its own event location (Brent on the chord between branch points);
the curve's points solve the 4-unknown defining system instead. Start: the P2 orbit at the period
doubling near Omega = 0.7660 at zeta = 0.02 (README), refined here; the expected values are the oracle's.
The full check (>= 5 zeta values, fold and grazing curves too) is ``make curves-check``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from pysim.cli import main as cli_main
from pysim.dynamics.curves.check import check_curve
from pysim.dynamics.curves.follow import CurveSettings, CurveStart, follow_curve
from pysim.dynamics.curves.problem import CurveProblem, CurveSpec, condition
from pysim.dynamics.shooting import refine_orbit
from pysim.params import GearParams
from pysim.system import GearSystem

BASE = GearSystem(GearParams())
#: Near the P2 -> P4 period doubling at zeta = 0.02 (a start guess; Newton refines it).
PD_GUESS = ((0.4484478, -0.2698686), 0.7660120)
SPEC = CurveSpec("period-doubling", 2, ("Omega", "zeta"), (1.0, 0.025))
#: A short piece of the curve around zeta = 0.02.
BOX = ((0.7, 0.9), (0.0185, 0.0215))


@pytest.fixture(scope="module")
def pd_curve():
    orbit = refine_orbit(BASE.with_value("Omega", PD_GUESS[1]), PD_GUESS[0], 2)
    return follow_curve(BASE, SPEC, orbit, BOX, CurveSettings(ds=0.01, ds_max=0.02, max_steps=20))


def test_pd_curve_points_solve_the_defining_system(pd_curve):
    values = pd_curve.values()
    assert values[:, 1].min() < 0.019 and values[:, 1].max() > 0.021  # the curve spans the box in zeta
    problem = CurveProblem(BASE, SPEC, "fmu")
    for orbit in pd_curve.points:
        flip = condition(SPEC, problem.map(np.array([*orbit.fixed_point, orbit.value("Omega"),
                                                     orbit.value("zeta") / 0.025])))
        assert abs(flip) < 1e-9
        assert np.min(np.abs(orbit.multipliers + 1.0)) < 1e-8  # a multiplier -1 at every point


def test_pd_curve_agrees_with_one_parameter_continuation(pd_curve):
    checks = check_curve(BASE, pd_curve, (0.019, 0.021))
    for c in checks:
        assert np.isfinite(c.one_parameter), c
        assert c.difference < 1e-8, c
    # the curve moves: the two checks are not the same point
    assert abs(checks[0].on_curve - checks[1].on_curve) > 1e-3


def test_continue2_refuses_a_missing_branches_file(tmp_path, capsys):
    status = cli_main.main(["continue2", "--branches", str(tmp_path / "none.json"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "--branches" in err[0], err


def test_continue2_refuses_an_empty_box(tmp_path, capsys):
    branches = _branches_file(tmp_path)
    status = cli_main.main(["continue2", "--branches", str(branches), "--box", "0.8", "0.8", "0", "0.025",
                            "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "--box" in err[0], err


def _branches_file(tmp_path):
    """A branches.json as `pysim continue` writes it, with one period-doubling event (the README's)."""
    data = {"meta": {"param": "Omega", "base": GearParams().as_dict()},
            "branches": [{"param": "Omega", "period": 2, "events": [
                {"kind": "period-doubling", "value": PD_GUESS[1], "detail": "a real multiplier crosses -1",
                 "orbit": {"points": [list(PD_GUESS[0]), [0.0, 0.0]]}}]}]}
    path = tmp_path / "branches.json"
    path.write_text(json.dumps(data))
    return path


def test_continue2_rerun_gives_the_same_files(tmp_path, capsys):
    branches, out = _branches_file(tmp_path), tmp_path / "curves"
    command = ["continue2", "--branches", str(branches), "--box", "0.7", "0.9", "0.0195", "0.0205",
               "--max-steps", "3", "--jobs", "1", "--out", str(out)]
    assert cli_main.main(command) == 0
    first = {name: (out / name).read_bytes() for name in ("curves.csv", "curves.json")}
    (out / "curves.csv").unlink()
    assert cli_main.main(command) == 0  # from the point store
    assert {name: (out / name).read_bytes() for name in first} == first
    rows = (out / "curves.csv").read_text().splitlines()
    assert rows[0].startswith("curve,kind,period") and len(rows) >= 3


def test_curve_start_vector_scales_the_parameters():
    start = CurveStart((1.0, 2.0), (0.8, 0.02))
    assert np.allclose(start.vector(SPEC), [1.0, 2.0, 0.8, 0.8])

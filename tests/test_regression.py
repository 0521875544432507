"""The regression subset against tests/golden/regression.json.

The subset is computed once per module, by the real command line
(``python -m pysim regression --update --golden <tmp>``), which writes the
current record to a temporary golden directory; the other tests reuse that
file, and the exit-status test runs the command's code in-process with the
computation replaced by the cached record.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

from pysim.cli import main as cli
from pysim.studies import regression
from pysim.studies.regression import GOLDEN_NAME, TOLERANCES, compare, load_golden

ROOT = Path(__file__).resolve().parents[1]
GOLDEN_DIR = ROOT / "tests" / "golden"


@pytest.fixture(scope="module")
def current(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("regression_now")
    proc = subprocess.run([sys.executable, "-m", "pysim", "regression", "--update", "--golden", str(out)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "created" in proc.stdout
    return load_golden(out)


@pytest.fixture
def golden() -> dict:
    data = load_golden(GOLDEN_DIR)
    assert data is not None, f"{GOLDEN_DIR / GOLDEN_NAME} is missing: create it with `python -m pysim regression --update`"
    return data


def test_golden_file_is_self_describing(golden):
    assert "not an independent reference" in golden["about"]
    assert golden["settings"]["check_points"]["orbit"]["n_sample"] == 512
    assert golden["tolerances"] == TOLERANCES
    assert len(golden["labels"]) >= 24 and len(golden["poincare"]) >= 3
    assert abs(sum(golden["impact_percentages"].values()) - 100.0) < 1e-6


def test_golden_passes(golden, current):
    assert compare(golden, current) == []


def test_identical_records_have_no_differences(current):
    assert compare(current, copy.deepcopy(current)) == []


def _robust_periodic(current) -> str:
    return next(n for n, r in current["labels"].items() if r["robust"] and r["period"])


def test_changed_label_is_reported(current):
    bad = copy.deepcopy(current)
    name = _robust_periodic(current)
    now = current["labels"][name]["label"]
    bad["labels"][name]["label"] = "P6" if now != "P6" else "P3"
    diffs = compare(bad, current)
    assert len(diffs) == 1
    assert name in diffs[0] and f"golden {bad['labels'][name]['label']}" in diffs[0] and f"now {now}" in diffs[0]


def test_changed_impact_type_and_period_are_reported(current):
    bad = copy.deepcopy(current)
    bad["labels"]["zeta=0.02"]["impact"] = "III"
    bad["labels"]["Omega=0.7"]["period"] = 7
    diffs = compare(bad, current)
    assert any("zeta=0.02" in d and "impact golden III" in d for d in diffs)
    assert any("Omega=0.7" in d and "period golden 7" in d for d in diffs)


def test_label_change_at_a_point_that_was_not_robust_is_a_note(current):
    bad = copy.deepcopy(current)
    name = _robust_periodic(current)
    bad["labels"][name].update(robust=False, label="chaos", period=None)
    notes = []
    assert compare(bad, current, notes) == []
    assert any(name in n and "not robust" in n for n in notes)


@pytest.mark.parametrize("field, values", [("label", ("unresolved", "chaos")), ("impact", ("II", "III"))])
def test_aperiodic_label_and_impact_type_changes_are_notes(current, field, values):
    """Between aperiodic labels the label and the impact type are statistics of the window."""
    name, row = next((n, r) for n, r in current["labels"].items() if r["robust"] and not r["period"])
    bad = copy.deepcopy(current)
    bad["labels"][name][field] = values[0] if row[field] != values[0] else values[1]
    notes = []
    assert compare(bad, current, notes) == []
    assert any(name in n and f"{field} golden" in n and "aperiodic" in n for n in notes)


def test_periodic_lle_beyond_the_direction_term_is_reported(current):
    name = _robust_periodic(current)
    bad = copy.deepcopy(current)
    bad["labels"][name]["lle"] += 0.01
    diffs = compare(bad, current)
    assert len(diffs) == 1 and name in diffs[0] and "lle" in diffs[0]


def test_percentage_beyond_tolerance_is_reported(current):
    bad = copy.deepcopy(current)
    bad["impact_percentages"]["II"] += 1.0
    diffs = compare(bad, current)
    assert len(diffs) == 1 and "impact % II" in diffs[0]
    ok = copy.deepcopy(current)
    ok["impact_percentages"]["II"] += 0.4
    assert compare(ok, current) == []


def test_poincare_coordinate_off_by_1e5_is_reported(current):
    name = next(iter(current["poincare"]))
    bad = copy.deepcopy(current)
    bad["poincare"][name][0][1] += 1e-5
    diffs = compare(bad, current)
    assert len(diffs) == 1 and name in diffs[0] and "V golden" in diffs[0]
    ok = copy.deepcopy(current)
    ok["poincare"][name][0][1] += 1e-7
    assert compare(ok, current) == []


def test_missing_check_point_and_other_settings_are_reported(current):
    bad = copy.deepcopy(current)
    bad["labels"]["Omega=9.99"] = dict(bad["labels"]["Omega=0.7"], value=9.99)
    bad["settings"]["check_points"]["orbit"]["n_sample"] = 256
    diffs = compare(bad, current)
    assert any("Omega=9.99" in d and "not computed now" in d for d in diffs)
    assert any(d.startswith("settings:") for d in diffs)


def _write(directory: Path, data: dict) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / GOLDEN_NAME).write_text(json.dumps(data))
    return directory


def test_command_exits_1_with_a_readable_diff(current, tmp_path, monkeypatch, capsys):
    bad = copy.deepcopy(current)
    bad["labels"]["Omega=1.3"]["label"] = "chaos"
    bad["poincare"]["Omega=0.7"][0][0] += 1e-5
    bad["impact_percentages"]["III"] -= 2.0
    golden_dir = _write(tmp_path / "golden", bad)
    monkeypatch.setattr(regression, "compute_current", lambda jobs=None, progress=None: current)
    assert cli.main(["regression", "--golden", str(golden_dir)]) == 1
    out = capsys.readouterr().out
    assert "REGRESSION: 3 difference(s)" in out
    assert "labels Omega=1.3: label golden chaos, now P3" in out
    assert "poincare Omega=0.7: cycle point 0 X golden" in out
    assert "impact % III" in out
    assert "Traceback" not in out

    # --update accepts the change, says what changed, and the check then passes
    assert cli.main(["regression", "--update", "--golden", str(golden_dir)]) == 0
    out = capsys.readouterr().out
    assert "3 change(s)" in out and "Omega=1.3" in out
    assert cli.main(["regression", "--golden", str(golden_dir)]) == 0
    assert "regression OK" in capsys.readouterr().out


def test_missing_golden_file_fails_before_computing(tmp_path, monkeypatch, capsys):
    def must_not_run(jobs=None, progress=None):
        raise AssertionError("the subset was computed although there is nothing to compare it with")

    monkeypatch.setattr(regression, "compute_current", must_not_run)
    assert cli.main(["regression", "--golden", str(tmp_path / "nowhere")]) == 1
    assert "--update" in capsys.readouterr().err

"""The command line (`python -m pysim`, `pysim`): outputs, files and one-line errors."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pysim.sweep import load_clouds

ROOT = Path(__file__).resolve().parents[1]
CONSOLE = ROOT / ".venv" / "bin" / "pysim"


def run(*args, timeout=120, exe=None):
    cmd = [str(exe)] if exe else [sys.executable, "-m", "pysim"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=ROOT, timeout=timeout)


def test_classify_json():
    proc = run("classify", "--Omega", 1.0, "--zeta", 0.02, "--json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    record = json.loads(lines[0])
    assert {"motion", "period", "lle", "impact"} <= set(record)
    assert record["period"] is None or isinstance(record["period"], int)
    assert isinstance(record["lle"], float) and record["impact"] in ("I", "II", "III", "no-contact")


BAD = {
    "unknown option": ["classify", "--bogus"],
    "unknown --param": ["sweep", "--param", "foo", "--start", 0.8, "--stop", 1.0, "--points", 3],
    "reversed range": ["sweep", "--param", "Omega", "--start", 1.0, "--stop", 0.8, "--points", 3],
    "empty range": ["sweep", "--param", "Omega", "--start", 1.0, "--stop", 1.0, "--points", 3],
    "--points 0": ["sweep", "--param", "Omega", "--start", 0.8, "--stop", 1.0, "--points", 0],
    "negative --transient": ["classify", "--transient", -1],
    "Omega=0": ["classify", "--Omega", 0],
    "eps=2.5": ["classify", "--eps", 2.5],
    "NaN value": ["classify", "--zeta", "nan"],
    "--solver foo": ["classify", "--solver", "foo"],
}


@pytest.mark.parametrize("args", BAD.values(), ids=BAD.keys())
def test_bad_argument_exits_2_with_one_line(args, tmp_path):
    proc = run(*args, "--out", tmp_path) if args[0] == "sweep" else run(*args)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pysim: error:"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_console_script_exists_and_works():
    assert CONSOLE.is_file() and os.access(CONSOLE, os.X_OK)
    proc = run("classify", "--transient", 100, "--sample", 64, "--json", exe=CONSOLE)
    assert proc.returncode == 0, proc.stderr
    assert "motion" in json.loads(proc.stdout)
    assert run("classify", "--Omega", 0, exe=CONSOLE).returncode == 2


def test_sweep_writes_csv_clouds_and_figure(tmp_path):
    out = tmp_path / "sweep"
    proc = run("sweep", "--param", "Omega", "--start", 0.8, "--stop", 1.2, "--points", 5, "--transient", 200,
               "--sample", 64, "--jobs", 1, "--out", out)
    assert proc.returncode == 0, proc.stderr
    rows = (out / "sweep.csv").read_text().strip().splitlines()
    assert len(rows) == 6 and rows[0].startswith("param,value")
    data = load_clouds(out / "poincare.npz")
    assert len(data["values"]) == 5 and data["offsets"][-1] == len(data["points"]) == 5 * 64
    meta = data["meta"]
    assert meta["param"] == "Omega" and meta["orbit"]["n_sample"] == 64 and meta["columns"] == ["X", "V"]
    assert meta["solver"]["solver"] == "exact" and meta["base"]["zeta"] == 0.02 and meta["complete"] is True
    assert (out / "bifurcation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_impact_map_writes_files_and_prints_percentages(tmp_path):
    out = tmp_path / "imap"
    proc = run("impact-map", "--nx", 4, "--nv", 3, "--transient", 50, "--sample", 32, "--jobs", 1, "--out", out)
    assert proc.returncode == 0, proc.stderr
    for name in ("impact_map.npz", "impact_map.png", "attractors.png"):
        assert (out / name).is_file(), name
    line = next(l for l in proc.stdout.splitlines() if l.startswith("impact types:"))
    pct = [float(p.split()[-1].rstrip("%")) for p in line.split(":", 1)[1].split(",")]
    assert abs(sum(pct) - 100.0) < 0.5


def test_plot_orbit_writes_four_figures(tmp_path):
    proc = run("plot", "orbit", "--transient", 100, "--sample", 16, "--dense", 32, "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in ("phase", "poincare", "spectrum", "time"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000, name


def test_interrupted_sweep_keeps_its_rows(tmp_path):
    out = tmp_path / "long"
    csv_path = out / "sweep.csv"
    proc = subprocess.Popen([sys.executable, "-m", "pysim", "sweep", "--param", "Omega", "--start", "0.7", "--stop",
                             "1.7", "--points", "3000", "--jobs", "1", "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if csv_path.exists() and len(csv_path.read_text().splitlines()) > 4:
                break
            time.sleep(0.1)
        rows_before = csv_path.read_text().splitlines()
        assert len(rows_before) > 4
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    assert "Traceback" not in stderr and "Traceback" not in stdout
    rows_after = csv_path.read_text().splitlines()
    assert rows_after[:len(rows_before)] == rows_before
    assert len(rows_after) < 3001
    assert "INTERRUPTED" in stdout


def test_impact_map_and_sweep_outputs_do_not_depend_on_completion_order(tmp_path):
    """Two parallel runs give identical attractor numbering and identical CSV files."""
    from pysim.impactmap import impact_map
    from pysim.orbit import OrbitSettings
    from pysim.system import GearSystem

    maps = [impact_map(GearSystem(orbit=OrbitSettings(200, 64)), shape=(6, 5), jobs=2, progress=False)
            for _ in range(2)]
    assert np.array_equal(maps[0].attractor, maps[1].attractor)
    assert maps[0].attractors == maps[1].attractors
    texts = []
    for attempt in range(2):
        out = tmp_path / f"run{attempt}"
        proc = run("sweep", "--param", "Omega", "--start", "0.8", "--stop", "1.2", "--points", "9", "--transient",
                   "100", "--sample", "64", "--jobs", "2", "--out", out)
        assert proc.returncode == 0, proc.stderr
        texts.append((out / "sweep.csv").read_text())
    assert texts[0] == texts[1]
    values = [float(line.split(",")[1]) for line in texts[0].splitlines()[1:]]
    assert values == sorted(values)

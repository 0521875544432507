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

from pysim.cli import classify as classify_command
from pysim.cli import main as cli_main
from pysim.dynamics.impact import impact_type
from pysim.params import GearParams
from pysim.studies.sweep import load_clouds, read_rows

ROOT = Path(__file__).resolve().parents[1]
CONSOLE = ROOT / ".venv" / "bin" / "pysim"


def run(*args, timeout=120, exe=None):
    cmd = [str(exe)] if exe else [sys.executable, "-m", "pysim"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=ROOT, timeout=timeout)


def test_classify_json_gives_the_orbit_of_the_options():
    """Omega = 1.3, zeta = 0.03: the period-3 orbit, whose LLE is -zeta.

    The stable periodic orbit of the damped gear has a complex pair of Floquet
    multipliers, so both Lyapunov exponents equal half the trace of the flow's
    generator, -zeta: an independent check that --zeta reached the model.
    The run starts on the orbit (--x0, --v0): from rest it coexists with a
    chaotic attractor, and which of them a run from rest ends on changes with
    the integrator's last bits (of 40 random starts in |X|, |V| <= 0.5, 7 reached
    it within 3000 periods before the cell walk of issue 21, 8 after).
    """
    proc = run("classify", "--Omega", 1.3, "--zeta", 0.03, "--x0", -1.2300192, "--v0", -0.1502045, "--json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1
    record = json.loads(lines[0])
    assert record["params"] == GearParams(Omega=1.3, zeta=0.03).as_dict()
    assert (record["motion"], record["period"]) == ("P3", 3)
    assert record["lle"] == pytest.approx(-0.03, abs=1e-3)
    # the impact type follows from the printed extremes by the seed's definition
    assert record["impact"] == impact_type(record["x_min"], record["x_max"])
    assert record["x_min"] < record["x_max"] and record["sensitive"] is None


BAD = {
    "--sample below the 0-1 test's 30": ["classify", "--sample", 29],
    "--rtol 0": ["classify", "--rtol", 0],
    "--x-range reversed": ["impact-map", "--x-range", 1, -1],
    "--start out of range": ["sweep", "--param", "zeta", "--start", -0.1, "--stop", 0.01, "--points", 3],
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


OPTION_NAMED = {"--sample below the 0-1 test's 30": "--sample", "--rtol 0": "--rtol", "--x-range reversed": "--x-range",
                "--start out of range": "--start", "Omega=0": "--Omega", "eps=2.5": "--eps", "--points 0": "--points",
                "negative --transient": "--transient", "--solver foo": "--solver", "unknown --param": "--param"}


def assert_usage_error(proc, option: str | None = None) -> str:
    """Exit 2, one line on stderr naming the option, nothing computed (no output, no progress bar)."""
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pysim: error:"), proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    if option:
        assert option in err[0], err[0]
    return err[0]


@pytest.mark.parametrize("name", list(BAD), ids=list(BAD))
def test_bad_argument_exits_2_with_one_line(name, tmp_path):
    args = BAD[name]
    proc = run(*args, "--out", tmp_path) if args[0] in ("sweep", "impact-map") else run(*args)
    assert_usage_error(proc, OPTION_NAMED.get(name))


@pytest.fixture
def read_only_folder(tmp_path) -> Path:
    """A folder this process cannot write to (as root a chmod does not stop writes: the sysfs
    mount /sys then, where not even root creates files)."""
    if os.geteuid() != 0:
        folder = tmp_path / "read-only"
        folder.mkdir()
        folder.chmod(0o555)
        return folder
    assert os.path.ismount("/sys"), "running as root with no sysfs on /sys: no folder that refuses writes"
    return Path("/sys")


def test_unusable_paths_are_usage_errors_found_before_computing(tmp_path, read_only_folder):
    """The cases of issue 13: each one line, exit 2, before any computation."""
    sweep = ["sweep", "--param", "Omega", "--start", 0.8, "--stop", 1.0, "--points", 3, "--jobs", 1]
    cases = [
        (["orbit", "--out", tmp_path], "--out", "is a folder"),
        (["plot", "bifurcation", "--input", tmp_path], "--input", "is a folder"),
        (["plot", "bifurcation", "--input", tmp_path / "missing.npz"], "--input", "does not exist"),
        ([*sweep, "--out", read_only_folder], "--out", "cannot write"),
        (["plot", "orbit", "--out", read_only_folder / "plots"], "--out", "cannot write"),
        (["impact-map", "--out", "/dev/null/x"], "--out", "cannot write"),
        (["reproduce", "--out", "/dev/null/x"], "--out", "cannot write"),
    ]
    not_npz = tmp_path / "table.npz"
    not_npz.write_text("value,label\n")
    cases.append((["plot", "bifurcation", "--input", not_npz], "--input", "not a poincare.npz"))
    for args, option, text in cases:
        line = assert_usage_error(run(*args), option)
        assert text in line, line


def test_a_failure_inside_the_computation_is_a_program_error_with_a_log(tmp_path, monkeypatch, capsys):
    """Not disguised as a usage error: exit 1, one line saying so, the traceback in the named log file."""
    def broken(*args, **kwargs):
        raise ValueError("a bug deep inside")

    monkeypatch.setattr(classify_command, "analyse_point", broken)
    monkeypatch.setattr(cli_main, "LOG_DIR", tmp_path / "logs")
    assert cli_main.main(["classify", "--transient", "10", "--sample", "32"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "program error" in err[0] and "ValueError: a bug deep inside" in err[0]
    log = Path(err[0].rsplit("details in ", 1)[1])
    assert log.parent == tmp_path / "logs"
    assert "Traceback" in log.read_text() and "a bug deep inside" in log.read_text()


def test_model_exchange_sweep_then_bifurcation_plot(tmp_path):
    """fmpy-me has no LLE: the sweep writes empty LLE cells and the plot still works (exit 0)."""
    out = tmp_path / "me"
    proc = run("sweep", "--param", "Omega", "--start", 0.8, "--stop", 0.9, "--points", 2, "--transient", 20,
               "--sample", 32, "--solver", "fmpy-me", "--jobs", 1, "--out", out)
    assert proc.returncode == 0, proc.stderr
    rows = read_rows(out / "sweep.csv")
    assert [r.lle for r in rows] == [None, None]
    (out / "sweep.csv").unlink()  # the figure needs only the clouds file
    proc = run("plot", "bifurcation", "--input", out / "poincare.npz", "--out", tmp_path / "plots")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "plots" / "bifurcation.png").read_bytes()[:4] == b"\x89PNG"


def test_jobs_beyond_the_cores_are_capped(tmp_path):
    from pysim.runs.parallel import default_jobs, worker_count

    assert worker_count(1000, 3) == min(3, default_jobs())
    assert worker_count(1000, 10**6) == default_jobs()
    assert worker_count(None, 1) == 1 and worker_count(1, 50) == 1
    proc = run("sweep", "--param", "Omega", "--start", 0.8, "--stop", 0.9, "--points", 2, "--transient", 20,
               "--sample", 32, "--jobs", 1000, "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr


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
    lines = [line for line in (out / "sweep.csv").read_text().strip().splitlines() if not line.startswith("#")]
    assert len(lines) == 6 and lines[0].startswith("param,value")
    assert (out / "sweep.csv").read_text().startswith("# software: pysim")  # provenance above the header
    rows = read_rows(out / "sweep.csv")
    assert [r.value for r in rows] == [0.8, 0.9, 1.0, 1.1, 1.2]
    data = load_clouds(out / "poincare.npz")
    # the rows agree with the clouds file point by point: label, LLE, and the final state is the last cloud point
    off = data["offsets"]
    for k, row in enumerate(rows):
        assert data["values"][k] == row.value and data["labels"][k] == row.label and data["lle"][k] == row.lle
        assert (row.x_final, row.v_final) == tuple(data["points"][off[k + 1] - 1])
        assert row.impact == impact_type(row.x_min, row.x_max)
    # the printed label counts are those of the file
    counts = {}
    for row in rows:
        counts[row.label] = counts.get(row.label, 0) + 1
    assert "labels: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) in proc.stdout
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
    printed = {p.split()[0]: float(p.split()[-1].rstrip("%")) for p in line.split(":", 1)[1].split(",")}
    with np.load(out / "impact_map.npz") as data:
        impact = data["impact"]
        assert impact.shape == (3, 4) and np.allclose(data["x0"], [-2.0, -2 / 3, 2 / 3, 2.0], rtol=0, atol=1e-15)
    for kind, share in printed.items():
        assert share == pytest.approx(100.0 * (impact == kind).sum() / impact.size, abs=0.05), kind


def test_plot_orbit_writes_four_figures(tmp_path):
    proc = run("plot", "orbit", "--transient", 100, "--sample", 16, "--dense", 32, "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in ("phase", "poincare", "spectrum", "time"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000, name


#: ``python -m pysim`` with Ctrl-C's default handler: a test run started with SIGINT ignored (a background job of
#: a non-interactive shell) passes that on to its children, and the interrupt a test sends would be lost.
PYSIM_WITH_SIGINT = ("import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
                     "runpy.run_module('pysim', run_name='__main__', alter_sys=True)")


def test_interrupted_sweep_keeps_its_rows(tmp_path):
    out = tmp_path / "long"
    csv_path = out / "sweep.csv"
    proc = subprocess.Popen([sys.executable, "-c", PYSIM_WITH_SIGINT, "sweep", "--param", "Omega", "--start", "0.7",
                             "--stop", "1.7", "--points", "3000", "--jobs", "1", "--out", str(out)], cwd=ROOT,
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
    """Two parallel runs give identical attractor numbering and identical CSV files.

    The maps run through the command line too: a pool forked from this test
    process, after other in-process tests, was seen to hang in the engine's
    pool shutdown (see the closing report of issue 13).
    """
    maps = []
    for attempt in range(2):
        out = tmp_path / f"map{attempt}"
        proc = run("impact-map", "--nx", 6, "--nv", 5, "--transient", 200, "--sample", 64, "--jobs", 2, "--out", out)
        assert proc.returncode == 0, proc.stderr
        with np.load(out / "impact_map.npz") as data:
            maps.append((data["attractor"], json.loads(str(data["meta"]))["attractors"]))
    assert np.array_equal(maps[0][0], maps[1][0]) and maps[0][1] == maps[1][1]
    assert len(maps[0][1]) >= 1 and sum(a["count"] for a in maps[0][1]) == 30
    texts = []
    for attempt in range(2):
        out = tmp_path / f"run{attempt}"
        proc = run("sweep", "--param", "Omega", "--start", "0.8", "--stop", "1.2", "--points", "9", "--transient",
                   "100", "--sample", "64", "--jobs", "2", "--out", out)
        assert proc.returncode == 0, proc.stderr
        texts.append((out / "sweep.csv").read_text())
    assert texts[0] == texts[1]
    rows = [line for line in texts[0].splitlines() if not line.startswith("#")]  # below the provenance lines
    values = [float(line.split(",")[1]) for line in rows[1:]]
    assert values == sorted(values)

"""User mistakes that the first release reported as program errors (issue 23, item 17): each is now exit
status 2 with one line naming the option (the oracle: the option's name and the refused value in the
line, no "program error"), found before any FMU run."""

from __future__ import annotations

import pytest

from pysim.cli.main import main


@pytest.mark.parametrize("argv, option, text", [
    (["classify", "--x0", "2e6"], "--x0", "[-1e6, 1e6]"),
    (["classify", "--v0=-2e6"], "--v0", "[-1e6, 1e6]"),
    (["orbit", "--refine", "--x0", "1e300"], "--x0", "state range"),
])
def test_start_values_outside_the_fmu_range_name_the_option(capsys, argv, option, text):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err and text in err and "program error" not in err, err


def test_an_empty_input_file_is_a_usage_error(tmp_path, capsys):
    empty = tmp_path / "poincare.npz"
    empty.write_bytes(b"")
    assert main(["plot", "bifurcation", "--input", str(empty)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--input" in err and "not a poincare.npz" in err, err


def test_a_device_as_input_is_not_called_a_folder(capsys):
    assert main(["plot", "bifurcation", "--input", "/dev/zero"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--input /dev/zero" in err and "not a regular file" in err and "folder" not in err, err


@pytest.mark.parametrize("argv, option", [
    (["sweep", "--param", "Omega", "--start", "0.7", "--stop", "1.7", "--points", "1000000000"], "--points"),
    (["impact-map", "--nx", "100000", "--nv", "100000"], "--nx/--nv"),
    (["chart", "--x", "Omega", "0.7", "1.7", "--nx", "100000", "--y", "zeta", "0", "0.025", "--ny", "100000"],
     "--nx/--ny"),
])
def test_absurd_requests_are_refused_with_the_estimate(tmp_path, capsys, argv, option):
    """Issue 23.16: the lower bound of the kept results alone exceeds this machine's memory (the oracle:
    1e9 points x 16 B x 1000 sampled periods, 1e10 cells x 8 B, against /proc/meminfo)."""
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"pysim: error: {option}:") and "--force" in err, err
    assert "GiB of memory" in err and "days" in err
    assert not (tmp_path / "out").exists(), "refused before anything was written"


def test_a_libcosim_step_below_its_nanosecond_resolution_names_the_option(tmp_path, capsys):
    """Issue 23.17: libcosim counts time in whole nanoseconds and refused a 0 ns step with an empty message."""
    assert main(["drivetrain", "--step", "1e-300", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines()[-1].startswith("pysim: error: --step 1e-300") and "1e-9" in err, err


@pytest.mark.parametrize("engine, step, smallest", [("container", "1e-9", "1e-8"), ("container", "9e-9", "1e-8"),
                                                   ("libcosim", "5e-10", "1e-9")])
def test_a_step_below_the_engines_smallest_is_a_usage_error(tmp_path, capsys, engine, step, smallest):
    """Issue 23.17: `--engine container --step 1e-9` exited 1 with the engine's "Cannot read container
    configuration".  The oracle: fmu-manipulation-toolbox's container runtime refuses a time step below its
    tolerance 1e-8 (measured: 1e-8 runs, 9e-9 is refused); libcosim steps in whole nanoseconds."""
    assert main(["drivetrain", "--engine", engine, "--step", step, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"pysim: error: --step {float(step):g} ") and \
        f"--step >= {smallest}" in err and engine in err, err
    assert not (tmp_path / "out").exists(), "refused before anything was written"


@pytest.mark.parametrize("engine", ["ecos", "container"])
def test_a_step_of_1e_300_is_refused_with_the_estimate(tmp_path, capsys, engine):
    """Issue 23.17: `--step 1e-300` on Ecos ran 1e299 steps (a hang).  The oracle: stop / step steps x 16 B
    (the time and one signal per communication point) against /proc/meminfo."""
    argv = ["drivetrain", "--step", "1e-300", "--out", str(tmp_path / "out")]
    if engine == "ecos":
        argv += ["--engine", "ecos"]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith("pysim: error: --step 1e-300: ") and \
            "communication steps" in err and "GiB of memory" in err and "--force" in err, err
    else:
        assert main(argv + ["--engine", "container"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("pysim: error: --step 1e-300 is not allowed with --engine container"), err


def test_a_container_run_the_engine_refuses_quotes_the_engine_on_its_own_line(tmp_path):
    """Issue 23.17: an engine failure ended with an empty or misleading message.  The oracle: the container
    FMU's own logged message (fmu-manipulation-toolbox's reader of its container.txt) for a step it refuses,
    9e-9 < its 1e-8 (the CLI refuses that step before the run: here the engine is driven directly), quoted
    alone on the last line of the error, after the line naming the engine run."""
    from pysim.drivetrain.cases import CASES
    from pysim.drivetrain.engines import EngineError
    from pysim.drivetrain.runner import run_case

    with pytest.raises(EngineError) as failure:
        run_case(CASES["startup"](), "container", 9e-9, 3.6e-8, tmp_path / "ssp", "exact", None)
    lines = str(failure.value).splitlines()
    assert lines[0].startswith("container run of ") and "failed" in lines[0], lines
    assert lines[-1] == "  the engine said: Drivetrain: Cannot read container configuration.", lines

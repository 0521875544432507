"""The win64 build of the C importer (mk/win64_ctest.mk): its in-process time limit and crash
report, and the comparison of the two platforms' digests.

win64 has no fork, so ``tests/c/platform.c`` runs each case under a watchdog thread and reports
an unhandled exception. ``tests/c/watchdog_probe.c`` provokes both under wine: a hang must end
with a FAIL line naming the case, the hang's exit status and no lost output, a crash likewise,
and a disarmed watchdog must not fire. ``tests/c/compare_digests.py`` must fail on one changed
digest and on a missing case.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBE = ROOT / "build" / "ctest" / "win64" / "watchdog_probe.exe"
WINE_ENV = {"WINEARCH": "win64", "WINEPREFIX": str(ROOT / "build" / "win64" / "wineprefix"), "WINEDEBUG": "-all"}
sys.path.insert(0, str(ROOT / "tests" / "c"))

import compare_digests  # noqa: E402

#: tests/c/importer.h: KIND_EXIT_BASE + V_HANG; platform.c's exit status after a crash
HANG_STATUS, CRASH_STATUS = 42, 3


def _probe(mode: str) -> tuple[int, list[str], float]:
    wine = shutil.which("wine")
    assert wine, "wine is missing: `make setup` installs wine64 (mk/win64.mk)"
    assert PROBE.exists(), f"{PROBE} is missing: `make ctest-win64-build` builds it (make test does)"
    t0 = time.monotonic()
    proc = subprocess.run([wine, str(PROBE), mode], capture_output=True, text=True, timeout=60,
                          env={**os.environ, **WINE_ENV})
    return proc.returncode, [line.rstrip("\r") for line in proc.stdout.splitlines()], time.monotonic() - t0


@pytest.mark.parametrize("mode, status, last", [
    ("hang", HANG_STATUS, "  FAIL [hang] probe case: no answer within 1 s"),
    ("crash", CRASH_STATUS, "  FAIL [crash] probe case: exception 0xc0000005"),
    ("pass", 0, "probe passed"),
])
def test_win64_watchdog_ends_a_hang_and_reports_a_crash(mode: str, status: int, last: str) -> None:
    code, lines, seconds = _probe(mode)
    assert code == status, (code, lines[-3:])
    # the 100 buffered lines printed before the case are flushed, the FAIL line comes last
    assert lines[:100] == [f"line {i}" for i in range(100)] and lines[100:] == [last], lines[-3:]
    assert seconds < 30


def _write(path: Path, rows: dict[str, str]) -> Path:
    path.write_text("".join(f"digest {v} {k}\r\n" for k, v in rows.items()) + "7 passed, 0 failed\n")
    return path


def test_compare_digests_fails_on_one_changed_digest_and_on_a_missing_case(tmp_path: Path) -> None:
    ref = {"0 CS: a case": "0123456789abcdef", "1 CS: a case": "fedcba9876543210", "seed 3": "0000000000000001"}
    same = _write(tmp_path / "same", ref)
    reference = _write(tmp_path / "ref", ref)
    run = lambda other, *flags: compare_digests.main(["compare", str(reference), str(other), "label", *flags])  # noqa: E731
    assert run(same, "--all") == 0
    changed = _write(tmp_path / "changed", {**ref, "1 CS: a case": "fedcba9876543211"})
    assert run(changed) == 1
    fewer = _write(tmp_path / "fewer", {k: v for k, v in ref.items() if k != "seed 3"})
    assert run(fewer) == 0 and run(fewer, "--all") == 1
    extra = _write(tmp_path / "extra", {**ref, "seed 4": "0000000000000002"})
    assert run(extra) == 1
    assert run(_write(tmp_path / "empty", {})) == 1

"""Where a result file comes from: one provenance record for every file pysim writes for others to cite.

:func:`provenance` gives the software (pysim's version, the git commit of its checkout, the digest of its
sources), the FMU file's SHA-256 and the run's settings. ``chart.nc`` carries it in its CF ``source`` and
``history`` attributes (:func:`source_text`, :func:`history_line`), ``branches.json`` and ``study.json`` as a
``provenance`` object, CSV files as ``#`` comment lines above the column header (:func:`csv_header_lines`).
Everything in the record but ``created`` is a function of the code, the FMU and the settings, so two runs of
the same command write the same CSV header.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import subprocess
from collections.abc import Mapping
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from pysim.fmu.session import fmu_file
from pysim.records import CSV_COMMENT

#: The pysim package whose sources are part of a run's identity.
PACKAGE_ROOT = Path(__file__).resolve().parents[1]
#: The software name in ``source`` attributes.
SOFTWARE = "pysim"


@lru_cache(maxsize=1)
def pysim_version() -> str:
    """The installed pysim's version (``pyproject.toml``), or ``unknown`` when it runs from an uninstalled tree."""
    try:
        return metadata.version(SOFTWARE)
    except metadata.PackageNotFoundError:
        return "unknown"


@lru_cache(maxsize=1)
def git_commit() -> str:
    """The commit of the checkout pysim runs from, ``+changes`` when its tracked files differ from it;
    ``unknown`` outside a git checkout."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=PACKAGE_ROOT, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "."], cwd=PACKAGE_ROOT,
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+changes" if dirty else "")


def fmu_digest(fmu_path: Path | None = None) -> str:
    """SHA-256 of the FMU's bytes: a rebuilt FMU is another setting."""
    return hashlib.sha256(fmu_file(fmu_path).read_bytes()).hexdigest()[:16]


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 of pysim's sources: results of other code are other results.

    Read once per process, as :func:`git_commit` is: the code a process runs is the code it started with,
    and each chart asked twice for the hash of every source file (about 10 ms each time).
    """
    digest = hashlib.sha256()
    for source in sorted(PACKAGE_ROOT.rglob("*.py")):
        digest.update(source.relative_to(PACKAGE_ROOT).as_posix().encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]


def fmu_sha256(fmu_path=None) -> str:
    """SHA-256 (64 hex digits) of the FMU file the run loads."""
    return hashlib.sha256(fmu_file(fmu_path).read_bytes()).hexdigest()


def provenance(command: str, settings: Mapping[str, object], fmu_path=None) -> dict:
    """The provenance record of a result: software, FMU and settings (JSON-ready).

    Parameters
    ----------
    command : str
        The pysim command or study that wrote the file (e.g. ``"continue"``, ``"chart"``).
    settings : mapping
        What determines the result (parameters, grid, budgets), JSON-serialisable.
    fmu_path : path, optional
        The FMU (default the session's, :func:`pysim.fmu.session.fmu_file`).
    """
    return {"software": SOFTWARE, "pysim_version": pysim_version(), "git_commit": git_commit(),
            "pysim_sha256": code_digest(), "fmu": fmu_file(fmu_path).name, "fmu_sha256": fmu_sha256(fmu_path),
            "command": command, "settings": json.loads(json.dumps(dict(settings), sort_keys=True, default=str))}


def source_text(record: Mapping[str, object]) -> str:
    """The CF ``source`` attribute: the software and FMU that made the file, and the run settings."""
    return (f"{record['software']} {record['pysim_version']} (git commit {record['git_commit']}, sources sha256 "
            f"{record['pysim_sha256']}), {record['command']} on {record['fmu']} (sha256 {record['fmu_sha256']}); "
            f"settings: {json.dumps(record['settings'], sort_keys=True)}")


def history_line(record: Mapping[str, object], when: datetime.datetime | None = None) -> str:
    """One CF ``history`` line: UTC time stamp and what ran."""
    when = when or datetime.datetime.now(datetime.timezone.utc)
    return f"{when.strftime('%Y-%m-%dT%H:%M:%SZ')}: {record['software']} {record['command']} " \
           f"(pysim {record['pysim_version']}, git {record['git_commit']})"


def csv_header_lines(record: Mapping[str, object]) -> list[str]:
    """``#`` comment lines for the top of a CSV file (no time stamp: the same run writes the same bytes)."""
    return [f"{CSV_COMMENT} {key}: {value if isinstance(value, str) else json.dumps(value, sort_keys=True)}"
            for key, value in record.items()]

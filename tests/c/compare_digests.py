"""Compare the digest lines of two runs of the C importer on two platforms' binaries of one FMU.

    compare_digests.py REFERENCE OTHER LABEL [--all]

Both files hold the output of ``harness --digest`` or ``fuzz --digest`` (other lines are
ignored; wine's ``\\r`` is stripped): ``digest <16 hex digits> <key>``, where the key is the
case's number and name or ``seed N``. Every key of OTHER must be in REFERENCE with the same digest (the
fuzzer's reference may hold more seeds than the other run), and OTHER must hold at least one;
with ``--all`` (the harness) every key of REFERENCE must be in OTHER too.
Prints one line, ``LABEL: N of N bit-identical``, or each key that differs or is missing.
Exit status 0 when all agree, 1 otherwise, 2 on a bad command line.
"""

from __future__ import annotations

import sys
from pathlib import Path


def digests(path: Path) -> dict[str, str]:
    """The digest of each key in a run's output."""
    out: dict[str, str] = {}
    for line in path.read_text(errors="replace").splitlines():
        parts = line.rstrip("\r").split(" ", 2)
        if len(parts) == 3 and parts[0] == "digest":
            out[parts[2]] = parts[1]
    return out


def compare(reference: dict[str, str], other: dict[str, str], every_key: bool = False) -> list[str]:
    """One message per key of other that is missing from reference or has another digest (and with
    every_key, per key of reference missing from other)."""
    problems = [f"{key}: in the first run only" for key in reference if every_key and key not in other]
    for key, value in other.items():
        if key not in reference:
            problems.append(f"{key}: in the second run only")
        elif reference[key] != value:
            problems.append(f"{key}: digest {reference[key]} against {value}")
    return problems


def main(argv: list[str]) -> int:
    every_key = argv[4:] == ["--all"]
    if len(argv) != 4 + every_key:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    reference, other = digests(Path(argv[1])), digests(Path(argv[2]))
    label = argv[3]
    if not other:
        print(f"{label}: no digest lines in {argv[2]} (did the run end early?)")
        return 1
    problems = compare(reference, other, every_key)
    for p in problems[:20]:
        print(f"  DIFFER {label}: {p}")
    same = sum(1 for key, value in other.items() if reference.get(key) == value)
    print(f"{label}: {same} of {len(other)} bit-identical" + (f", {len(problems)} problems" if problems else ""))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

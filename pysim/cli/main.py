"""Entry point of ``pysim`` / ``python -m pysim``: parse, run the command's module, map the outcome to
the exit status.

Exit status: 0 done; 2 a user mistake (:class:`pysim.cli.options.UsageError`: one line naming the
option and what is allowed, found before any computation); 1 a program error (one line that says so,
the traceback in a log file under ``$PYSIM_LOG_DIR``); 130 interrupted.

The parser names each command's module (:mod:`pysim.cli.parser`); only that module is imported, by
name, once the options are read, so a command loads what it uses and nothing else (``classify`` never
loads matplotlib).
"""

from __future__ import annotations

import datetime
import errno
import importlib
import os
import sys
import tempfile
import traceback
from pathlib import Path

from pysim.cli.options import UsageError
from pysim.cli.parser import build_parser

#: Where program-error logs go (override with $PYSIM_LOG_DIR).
LOG_DIR = Path(os.environ.get("PYSIM_LOG_DIR") or Path(tempfile.gettempdir()) / "pysim-logs")


def _log_program_error(argv: list[str]) -> Path | None:
    """Write the current exception's traceback to a new log file; its path, or None if that failed too."""
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S")
    try:
        LOG_DIR.mkdir(parents=True, exist_ok=True)
        path = LOG_DIR / f"pysim-{stamp}-{os.getpid()}.log"
        path.write_text(f"pysim {' '.join(argv)}\n\n{traceback.format_exc()}")
        return path
    except OSError:
        return None


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (0 ok, 1 program error, 2 usage error, 3 incomplete: a wall-clock
    safety stop ended the run, its files written and flagged, 130 interrupted)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser().parse_args(argv)
        return importlib.import_module(args.command_module).run(args)
    except UsageError as exc:
        print(f"pysim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pysim: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT):
            return _program_error(argv, exc)
        # a full disk is the machine's state, not our bug: one line; finished points stay in the store
        where = f" writing {exc.filename}" if exc.filename else ""
        print(f"pysim: error: no space left on the device{where}; free some space and run the same command "
              "again (it resumes from the points already stored)", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - everything that is not a user mistake is reported as ours
        return _program_error(argv, exc)


def _program_error(argv: list[str], exc: Exception) -> int:
    log = _log_program_error(argv)
    where = f"details in {log}" if log else "the log file could not be written"
    print(f"pysim: program error (not a usage mistake): {type(exc).__name__}: {exc}; {where}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())

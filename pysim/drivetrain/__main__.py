"""``python -m pysim.drivetrain``: the drivetrain command (:mod:`pysim.drivetrain.cli`)."""

import sys

from pysim.drivetrain.cli import main

if __name__ == "__main__":
    sys.exit(main())

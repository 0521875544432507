"""The FMU <-> pysim contract: the variables pysim reads, the batch entry point, the FMI status codes
and the errors a refused call becomes (fmu_build/SpurGearPair/INTERFACE.md).
"""

from __future__ import annotations

import numpy as np

#: Outputs read after every step, in this order.
STEP_OUTPUTS = ("X", "V", "Xmin", "Xmax", "tanLog", "tContact")
STEP_COUNTERS = ("contact", "nContact", "nGrazing")

#: FMI 3.0 arrays whose elements pysim names as the FMI 2.0 FMU's scalars (row-major); every other array
#: ``name`` of the FMI 3.0 FMU has the elements ``name[1]`` ... (``kLevel[1..64]``, ``levelFraction[1..64]``).
ARRAY_ELEMENTS = {"stepJacobian": ("dX_dX0", "dX_dV0", "dV_dX0", "dV_dV0")}

#: The FMU's optional batch entry point and its per-period record (``SpurGearPeriod``
#: in ``fmu_build/SpurGearPair/batch.h``: six doubles, two int32, 56 bytes).
BATCH_SYMBOL = "spurgear_run_periods"
BATCH_RECORD = np.dtype([(name, "<f8") for name in ("X", "V", "Xmin", "Xmax", "tanLog", "tContact")]
                        + [("nContact", "<i4"), ("nGrazing", "<i4")])
#: fmi2Status values above this one (fmi2Discard, fmi2Error, fmi2Fatal) mean the call failed.
FMI2_WARNING = 1
#: fmi2Discard: with the FMU's Integer output ``unbounded`` = 1, a step whose state left the allowed
#: range (fmu_build/SpurGearPair/INTERFACE.md, "Run contract").
FMI2_DISCARD = 2
FMI2_ERROR = 3
#: The FMU's state range (fmu_build/SpurGearPair/INTERFACE.md): |X|, |V| <= 1e6; a start state beyond it
#: is refused by the FMU, a step that leaves it ends the run (UnboundedResponse).
STATE_LIMIT = 1e6


class FmuError(RuntimeError):
    """The FMU refused a call; the message is the FMU's own explanation."""


class UnboundedResponse(FmuError):
    """The response left the FMU's state range |X|, |V| <= 1e6 during a step.

    A property of the parameter point, not a failure: inside a parametric-resonance
    tongue of the large-amplitude (linear) equation the response can grow without bound.
    """

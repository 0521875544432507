"""Write SpurGearTorsional's reference result in the FMI-LS-REF layout (issue 18 item 4).

Usage: python tools/write_torsional_ref.py   (writes fmu_build/SpurGearTorsional/extra/org.fmi-standard.fmi-ls-ref/)

The FMI cross-check layout (fmu_build/SpurGearTorsional/cross-check/) holds a second run, with its own
_ref.csv: a cross-check run sets inputs (_in.csv) but no start values, so it starts at the FMU's start state
(both gears at rest, the teeth centred in the backlash) with the same flange torques held; the teeth close the
backlash and then rattle, leaving and regaining contact, over the same 20 mesh periods.

Run on purpose, like a golden file, not by the build. The run: every parameter at its start value, the flange
torques held at tau1 = 1000 N.m and tau2 = -(rb2/rb1) tau1 (the pair's static balance), the gears at rest
with the teeth in contact at the static deflection x = bh + tau1/(rb1 km) (phi1_start) of the mean
stiffness; the switching stiffness (mesh frequency 0.69 of the mesh's natural frequency, near its
parametric resonance) and the transmission error make the mesh vibrate strongly, with 4 contact changes;
20 mesh periods, 8 samples a period. (From rest inside the backlash with a small torque the
teeth rattle, and the run's sensitivity to the impacts leaves the reference itself uncertain at 1e-7.)

The reference is not the FMU's output: pysim's monolithic drivetrain reference with constant flange torques
(pysim.drivetrain.reference.simulate, scipy DOP853 at rtol = 1e-12 with the contact changes as events and the
stiffness switches as integration boundaries; measured 8.9e-12 from the same at rtol = 1e-13, relative to the
largest |w1|). tests/test_fmi_ls_ref.py re-simulates the FMU with both
solvers from what it ships and compares.
"""

from __future__ import annotations

import math

from write_drivetrain_ref import LS_REF, ROOT, SSV_HEAD, SSV_TAIL, ssv_parameters, start_values, write_cross_check_run

from pysim.drivetrain.parameters import DrivetrainParameters
from pysim.drivetrain.reference import DELTA, PHI1, W1, simulate
from pysim.drivetrain.reference import U as RATE

MODEL = "SpurGearTorsional"
TAU1 = 1000.0
N_PERIODS, PER_PERIOD = 20, 8
RTOL = 1e-12
COLUMNS = ("phi1", "w1", "phi2", "w2", "x")

MANIFEST = """<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1"
    fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">
  <Related type="application/x-ssp-parameter-set" source="parameters.ssv" role="parameter"
      description="Parameters of the reference run: every parameter and input (start values, except tau1 = {tau1!r} and tau2 = {tau2!r}, the static balance, and phi1_start = {phi1!r}, the static deflection), the inputs held for the whole run"/>
  <Related type="text/csv" source="{model}_ref.csv" role="result"
      description="Reference result of the run with parameters.ssv from time 0 to {stop!r} ({n} mesh periods, {per} samples a period): {columns} from scipy's DOP853 at rtol = {rtol} with the contact changes as events (pysim's drivetrain reference, not this FMU)"/>
</fmiReferences>
"""


def main() -> None:
    setting = start_values(MODEL)
    tau2 = -setting["rb2"] / setting["rb1"] * TAU1
    phi1_start = (setting["bh"] + TAU1 / (setting["rb1"] * setting["km"])) / setting["rb1"]
    setting.update(tau1=TAU1, tau2=tau2, phi1_start=phi1_start)
    params = DrivetrainParameters()
    gear = params.gear
    for name in ("I1", "I2", "rb1", "rb2", "km", "a", "b", "eps", "ch", "bh", "ea", "omega_h", "phi"):
        if getattr(gear, name) != setting[name]:
            raise SystemExit(f"write_torsional_ref: pysim's {name} = {getattr(gear, name)} is not the FMU's start value {setting[name]}")
    rows, n_contact = reference_rows(params, phi1_start, (TAU1, tau2))
    out = ROOT / "fmu_build" / MODEL / LS_REF
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / f"{MODEL}_ref.csv", rows)
    (out / "fmi-ls-manifest.xml").write_text(MANIFEST.format(
        model=MODEL, tau1=TAU1, tau2=tau2, phi1=phi1_start, stop=rows[-1][0], n=N_PERIODS, per=PER_PERIOD, columns=", ".join(COLUMNS), rtol=RTOL))
    (out / "parameters.ssv").write_text(SSV_HEAD + ssv_parameters(MODEL, setting) + SSV_TAIL)
    print(f"wrote {out.relative_to(ROOT)} ({len(rows)} samples, {n_contact} contact changes)")
    # the cross-check run: the FMU's start state, the same torques held by _in.csv
    rows, n_contact = reference_rows(params, 0.0, (TAU1, tau2))
    out = write_cross_check_run(MODEL, rows[-1][0], rows[1][0], {**start_values(MODEL), "tau1": TAU1, "tau2": tau2})
    write_csv(out / f"{MODEL}_ref.csv", rows)
    print(f"wrote {out.relative_to(ROOT)} ({len(rows)} samples, {n_contact} contact changes)")


def reference_rows(params: DrivetrainParameters, phi1_start: float, torques: tuple[float, float]):
    """The reference run from rest at gear 1's angle ``phi1_start`` (gear 2 at 0) with the flange torques
    held: the CSV rows (time and COLUMNS) every 1/PER_PERIOD mesh period for N_PERIODS, and the number of
    contact changes."""
    gear = params.gear
    step = 2 * math.pi / gear.omega_h / PER_PERIOD
    times = [k * step for k in range(N_PERIODS * PER_PERIOD + 1)]
    y0 = [0.0, phi1_start, 0.0, gear.rb1 * phi1_start, 0.0, 0.0, 0.0]  # i, phi1, w1, delta, u, twist, wL
    run = simulate(params, y0, times[-1], times, torques=torques, rtol=RTOL)
    x = run.signals()["x"]
    rows = []
    for k, t in enumerate(run.time):
        y = run.states[k]
        phi2 = (gear.rb1 * y[PHI1] - y[DELTA]) / gear.rb2
        w2 = (gear.rb1 * y[W1] - y[RATE]) / gear.rb2
        rows.append((float(t), float(y[PHI1]), float(y[W1]), float(phi2), float(w2), float(x[k])))
    return rows, run.n_contact


def write_csv(path, rows) -> None:
    path.write_text("\n".join([",".join(("time",) + COLUMNS)] + [",".join(repr(v) for v in row) for row in rows]) + "\n")


if __name__ == "__main__":
    main()

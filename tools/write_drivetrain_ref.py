"""Write the drivetrain FMUs' reference results in the FMI-LS-REF layout (issue 18 item 4).

Usage: python tools/write_drivetrain_ref.py   (writes fmu_build/<Model>/extra/org.fmi-standard.fmi-ls-ref/
and the run's files of the FMI cross-check layout, fmu_build/<Model>/cross-check/<Model>_ref.opt and _in.csv)

Run on purpose, like a golden file, not by the build; mk/fmu.mk ships the folder in the FMU. Each run is
the FMU at its start values (parameters, start state, and the inputs held at their start values for the
whole run, except an input named in REFERENCES, as the parameter set parameters.ssv states), from time 0:

- DriveMotor (J = 0, locked flange w = 0, U = 81 V): the armature current rising to U/R over about five
  time constants L/R = 1 ms; columns i, tau.
- ShaftLoad (w = 0, load torque TL = 40 N.m): the shaft winding up against the load and ringing at
  sqrt(c/J) = 316 rad/s, lightly damped; columns twist, wL, tau.
- TorsionalCoupling (end 1 turning at w1 = 10 rad/s, end 2 at rest): the twist growing linearly; columns
  twist, tau1, tau2.
- SpeedController (set-point wRef = 45 rad/s, speed w = 0): the command kp e + ki xi rising from 90 V into
  the limit Umax = 150 V at t = 1/30 s, where the integrator stops; columns xi, U (not limited: at the
  limit the held command equals Umax, so whether it is "above" is a question of the last bit).

The reference is not the FMU's output: the first three are linear with constant inputs, x' = A x + b, and
each sample is the exact solution x(t) = expm(M t) [x0; 1], M = [[A, b], [0, 0]], in mpmath at 40 digits,
rounded to double; SpeedController's is its piecewise-linear closed form in mpmath. tests/test_fmi_ls_ref.py re-simulates the FMU with fmpy from what it ships, and checks
the CSV against a second, independent oracle (closed form for DriveMotor, scipy's DOP853 for the others).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mpmath as mp
from lxml import etree

ROOT = Path(__file__).resolve().parents[1]
LS_REF = Path("extra") / "org.fmi-standard.fmi-ls-ref"
DIGITS = 40

MANIFEST = """<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1"
    fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">
  <Related type="application/x-ssp-parameter-set" source="parameters.ssv" role="parameter"
      description="Parameters of the reference run: every parameter and input ({changed}), the inputs held for the whole run"/>
  <Related type="text/csv" source="{model}_ref.csv" role="result"
      description="Reference result of the run with parameters.ssv from time 0 to {stop!r}, {n} samples: {columns} of the exact solution ({method}, not this FMU), rounded to double"/>
</fmiReferences>
"""
SSV_HEAD = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="reference">
  <ssv:Parameters>
"""
SSV_TAIL = """  </ssv:Parameters>
</ssv:ParameterSet>
"""


@dataclass(frozen=True)
class Reference:
    """One model's reference run: sampled every ``step`` for ``samples`` intervals."""

    model: str
    step: float
    samples: int
    columns: tuple[str, ...]
    #: inputs held at another value than their start value (name, value), for a run that moves
    inputs: tuple[tuple[str, float], ...] = ()


REFERENCES = (
    Reference("DriveMotor", 1e-4, 100, ("i", "tau")),
    Reference("ShaftLoad", 5e-4, 200, ("twist", "wL", "tau")),
    Reference("TorsionalCoupling", 1e-4, 100, ("twist", "tau1", "tau2"), (("w1", 10.0),)),
    Reference("SpeedController", 1e-3, 60, ("xi", "U"), (("wRef", 45.0),)),
)


def start_values(model: str) -> dict[str, float]:
    """Start values of every parameter and input of ``model``'s modelDescription.xml (the run's setting)."""
    md = etree.parse(str(ROOT / "fmu_build" / model / "modelDescription.xml"))
    values = {}
    for variable in md.iterfind("ModelVariables/ScalarVariable"):
        if variable.get("causality") in ("parameter", "input"):
            values[variable.get("name")] = float(variable[0].get("start"))
    return values


def ssv_parameters(model: str, values: dict[str, float]) -> str:
    """The ``ssv:Parameter`` elements of ``values``, each typed as the modelDescription types the variable
    (an SSP importer refuses a Real value for an Integer or Boolean variable)."""
    md = etree.parse(str(ROOT / "fmu_build" / model / "modelDescription.xml"))
    types = {v.get("name"): v[0].tag for v in md.iterfind("ModelVariables/ScalarVariable")}
    lines = []
    for name, value in values.items():
        kind = types[name]
        if kind == "Real":
            text = repr(float(value))
        elif kind == "Integer" and float(value).is_integer():
            text = str(int(value))
        elif kind == "Boolean" and value in (0.0, 1.0):
            text = "true" if value else "false"
        else:
            raise SystemExit(f"write_drivetrain_ref: {model}'s {name} is {kind}, not a value {value!r}")
        lines.append(f'    <ssv:Parameter name="{name}"><ssv:{kind} value="{text}"/></ssv:Parameter>\n')
    return "".join(lines)


def setting(ref: Reference) -> dict[str, float]:
    """Every parameter and input of the run: start values, and ``ref.inputs`` where given."""
    values = start_values(ref.model)
    for name, value in ref.inputs:
        if name not in values:
            raise SystemExit(f"write_drivetrain_ref: {ref.model} has no input {name}")
        values[name] = value
    return values


def _system(model: str, p: dict[str, float]):
    """x0, M (augmented with the constant input) and the outputs of ``model`` at the setting ``p``."""
    v = {k: mp.mpf(x) for k, x in p.items()}
    if model == "DriveMotor":
        if p["J"] != 0:
            raise SystemExit("write_drivetrain_ref: DriveMotor's reference is the J = 0 form (one state)")
        # L i' = U - R i - kt w
        M = mp.matrix([[-v["R"] / v["L"], (v["U"] - v["kt"] * v["w"]) / v["L"]], [0, 0]])
        x0 = mp.matrix([v["i_start"], 1])
        return x0, M, lambda x: (x[0], v["kt"] * x[0])
    if model == "ShaftLoad":
        # twist' = w - wL; J wL' = c twist - d wL - TL; tau = -c twist
        M = mp.matrix([[0, -1, v["w"]], [v["c"] / v["J"], -v["d"] / v["J"], -v["TL"] / v["J"]], [0, 0, 0]])
        x0 = mp.matrix([v["twist_start"], v["wL_start"], 1])
        return x0, M, lambda x: (x[0], x[1], -v["c"] * x[0])
    if model == "TorsionalCoupling":
        # twist' = w1 - w2; tau2 = c twist + d (w1 - w2) = -tau1
        M = mp.matrix([[0, v["w1"] - v["w2"]], [0, 0]])
        x0 = mp.matrix([v["twist_start"], 1])
        tau2 = lambda x: v["c"] * x[0] + v["d"] * (v["w1"] - v["w2"])  # noqa: E731
        return x0, M, lambda x: (x[0], -tau2(x), tau2(x))
    raise SystemExit(f"write_drivetrain_ref: no equations for {model}")


def _controller(p: dict[str, float], t) -> tuple:
    """xi, U of the PI controller at time t with the error e = wRef - w held, e >= 0 and the
    command starting inside the limits: xi = xi0 + e t until kp e + ki xi reaches Umax, then held."""
    v = {k: mp.mpf(x) for k, x in p.items()}
    e = v["wRef"] - v["w"]
    if e < 0 or not v["Umin"] < v["kp"] * e + v["ki"] * v["xi_start"] < v["Umax"]:
        raise SystemExit("write_drivetrain_ref: SpeedController's reference is the run into the upper limit")
    xi = min(v["xi_start"] + e * t, (v["Umax"] - v["kp"] * e) / v["ki"])
    return xi, min(v["kp"] * e + v["ki"] * xi, v["Umax"])


def solve(ref: Reference) -> list[tuple[float, ...]]:
    """Rows (time, outputs...) of ``ref``'s run, exact to the double rounding."""
    if ref.model == "SpeedController":
        with mp.workdps(DIGITS):
            return [(k * ref.step, *(float(y) for y in _controller(setting(ref), mp.mpf(k * ref.step))))
                    for k in range(ref.samples + 1)]
    with mp.workdps(DIGITS):
        x0, M, outputs = _system(ref.model, setting(ref))
        rows = []
        for k in range(ref.samples + 1):
            t = k * ref.step  # the double an importer's k-th communication point is
            x = mp.expm(M * mp.mpf(t)) * x0
            rows.append((t, *(float(y) for y in outputs(x))))
    return rows


def write(ref: Reference) -> Path:
    out = ROOT / "fmu_build" / ref.model / LS_REF
    out.mkdir(parents=True, exist_ok=True)
    rows = solve(ref)
    (out / f"{ref.model}_ref.csv").write_text(
        "\n".join([",".join(("time",) + ref.columns)] + [",".join(repr(x) for x in row) for row in rows]) + "\n")
    changed = ", ".join(f"{name} = {value!r}" for name, value in ref.inputs)
    method = (f"closed form in mpmath at {DIGITS} digits: the integral runs until the command reaches Umax, then holds"
              if ref.model == "SpeedController" else f"mpmath expm of the linear equations at {DIGITS} digits")
    (out / "fmi-ls-manifest.xml").write_text(MANIFEST.format(
        model=ref.model, stop=rows[-1][0], n=len(rows), columns=", ".join(ref.columns), method=method,
        changed=f"start values, except {changed}" if changed else "start values"))
    (out / "parameters.ssv").write_text(SSV_HEAD + ssv_parameters(ref.model, setting(ref)) + SSV_TAIL)
    return out


def write_cross_check(ref: Reference) -> Path:
    """<Model>_ref.opt and <Model>_in.csv of the FMI cross-check layout (mk/crosscheck.mk adds the FMU,
    the _ref.csv above and the committed ReadMe.md): the same run, every input held at its start value."""
    return write_cross_check_run(ref.model, ref.samples * ref.step, ref.step, setting(ref))


def write_cross_check_run(model: str, stop: float, step: float, run: dict[str, float]) -> Path:
    """fmu_build/<model>/cross-check/<model>_ref.opt (from 0 to ``stop``, communication step ``step``) and
    <model>_in.csv (every input of the modelDescription held at its value in ``run``)."""
    out = ROOT / "fmu_build" / model / "cross-check"
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{model}_ref.opt").write_text(
        f"StartTime, 0.0\nStopTime, {stop!r}\nStepSize, {step!r}\nRelTol, 1e-10\n")
    md = etree.parse(str(ROOT / "fmu_build" / model / "modelDescription.xml"))
    inputs = {v.get("name"): run[v.get("name")] for v in md.iterfind("ModelVariables/ScalarVariable")
              if v.get("causality") == "input"}
    rows = [",".join(("time", *inputs))] + [",".join(repr(x) for x in (t, *inputs.values())) for t in (0.0, stop)]
    (out / f"{model}_in.csv").write_text("\n".join(rows) + "\n")
    return out


def main() -> None:
    for ref in REFERENCES:
        out = write(ref)
        write_cross_check(ref)
        print(f"wrote {out.relative_to(ROOT)} ({ref.samples + 1} samples)")


if __name__ == "__main__":
    main()

"""The drivetrain runs this project studies.

``startup``
    The drivetrain of ``SpurGear.Examples.Drivetrain`` (load torque 40 N.m,
    gear pair at its defaults) driven by the DC motor, starting at the static
    operating point (torques balanced, springs statically loaded, no mesh
    vibration).  The mesh excitation then sets in with tooth separations and
    impacts in the first few milliseconds before the motion settles into
    permanent contact; the default horizon, 64 mesh periods (0.1 s), shows
    both.  Its response through the impacts depends sensitively on every
    error, which is why the convergence study uses the periodic case.
``periodic``
    A heavier load (200 N.m) with the motor voltage raised to keep about
    150 rad/s: the mean mesh force is then large enough that the teeth stay in
    contact (the mesh deflection stays above the backlash), the system is
    linear with a periodic stiffness and all its modes are damped, so it has
    one periodic orbit of one mesh period, which every run starts on.  Errors
    therefore do not grow with the horizon: the convergence study runs it
    over many mesh periods.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pysim.drivetrain.parameters import DrivetrainParameters, MotorParameters, ShaftLoadParameters
from pysim.drivetrain.reference import periodic_orbit, static_operating_point

#: Nominal motor speed of the studied operating points (rad/s).
NOMINAL_SPEED = 150.0


@dataclass(frozen=True)
class Case:
    """A drivetrain run: parameters, initial state at t = 0 and horizon.

    Attributes
    ----------
    name : str
    params : DrivetrainParameters
    initial_state : numpy.ndarray
        i, phi1, w1, delta, u, twist, wL (see :mod:`pysim.drivetrain.reference`).
    mesh_periods : int
        Default horizon in mesh periods.
    """

    name: str
    params: DrivetrainParameters
    initial_state: np.ndarray
    mesh_periods: int

    @property
    def stop(self) -> float:
        """Default horizon (s)."""
        return self.mesh_periods * self.params.gear.mesh_period


def _loaded(load_torque: float) -> DrivetrainParameters:
    """Parameters with load torque ``load_torque`` and the motor voltage that holds the nominal speed."""
    base = DrivetrainParameters()
    g, m = base.gear, base.motor
    r = g.rb1 / g.rb2
    tau1 = r * (load_torque + base.shaft.d * r * NOMINAL_SPEED)
    motor = MotorParameters(U=m.kt * NOMINAL_SPEED + m.R * tau1 / m.kt, R=m.R, L=m.L, kt=m.kt)
    return DrivetrainParameters(gear=g, motor=motor, shaft=ShaftLoadParameters(TL=load_torque))


def startup() -> Case:
    """The Modelica example's drivetrain from its static operating point."""
    params = DrivetrainParameters()
    return Case("startup", params, static_operating_point(params), 64)


@lru_cache(maxsize=1)
def _periodic_state() -> tuple[float, ...]:
    params = _loaded(200.0)
    return tuple(periodic_orbit(params, static_operating_point(params)))


def periodic() -> Case:
    """The 200 N.m operating point, on its periodic orbit."""
    return Case("periodic", _loaded(200.0), np.array(_periodic_state()), 64)


#: Case name -> constructor.
CASES = {"startup": startup, "periodic": periodic}

"""Parameter sets of the dimensionless spur-gear pair.

The names are the FMU's public variable names; the defaults are the seed
study's Table 1 (``zeta = 0.02``, ``Omega = 0.7``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

#: Model parameters that can be swept, in the FMU's order.
MODEL_PARAMETERS = ("zeta", "Omega", "Fm", "Fah", "a", "b", "eps", "phi")
#: Long names (what each is, for file metadata) and UDUNITS units ("1": dimensionless) of the model parameters.
PARAMETER_LONG_NAMES = {
    "zeta": "damping ratio zeta of the mesh (dimensionless)",
    "Omega": "mesh frequency ratio Omega: excitation frequency over the natural frequency (dimensionless)",
    "Fm": "mean mesh force Fm over the backlash force scale (dimensionless)",
    "Fah": "amplitude Fah of the static transmission error excitation (dimensionless)",
    "a": "relative stiffness rise a of the double-tooth contact (dimensionless)",
    "b": "relative stiffness drop b of the single-tooth contact (dimensionless)",
    "eps": "contact ratio eps (dimensionless)",
    "phi": "phase phi of the excitation",
}
PARAMETER_UNITS = {name: "1" for name in MODEL_PARAMETERS} | {"phi": "rad"}


class ParameterError(ValueError):
    """A setting outside its allowed range.

    Attributes
    ----------
    name : str
        The setting (a model parameter, or a field of the solver or run-length settings).
    value : object
        The value refused.
    allowed : str
        What is allowed, in words.
    """

    def __init__(self, name: str, value: object, allowed: str, message: str | None = None) -> None:
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(message or f"{name} = {value!r} is outside the allowed range: {allowed}")


@dataclass(frozen=True)
class GearParams:
    """Dimensionless gear-pair parameters.

    Attributes
    ----------
    zeta : float
        Damping ratio, ``zeta >= 0``.
    Omega : float
        Mesh (excitation) frequency over the natural frequency, ``> 0``.
    Fm : float
        Mean external force over ``km * bh``.
    Fah : float
        Transmission-error amplitude over ``bh``.
    a : float
        Stiffness increment in double-tooth contact, ``a > -1``.
    b : float
        Stiffness decrement in single-tooth contact, ``b < 1``.
    eps : float
        Contact ratio, ``1 < eps < 2``.
    phi : float
        Phase of the transmission error (rad).
    """

    zeta: float = 0.02
    Omega: float = 0.7
    Fm: float = 0.1
    Fah: float = 0.2
    a: float = 0.116
    b: float = 0.414
    eps: float = 1.68
    phi: float = 0.0

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(field.name, value, "a finite number", f"{field.name} = {value!r} is not a finite number")
        checks = (
            ("zeta", self.zeta >= 0, "zeta >= 0"),
            ("Omega", self.Omega > 0, "Omega > 0"),
            ("a", self.a > -1, "a > -1 (double-tooth stiffness 1 + a must be positive)"),
            ("b", self.b < 1, "b < 1 (single-tooth stiffness 1 - b must be positive)"),
            ("eps", 1 < self.eps < 2, "1 < eps < 2"),
        )
        for name, ok, allowed in checks:
            if not ok:
                raise ParameterError(name, getattr(self, name), allowed)

    @property
    def period(self) -> float:
        """Excitation (mesh) period ``2 pi / Omega`` in dimensionless time."""
        return 2.0 * math.pi / self.Omega

    @property
    def switch_offset(self) -> float:
        """Time within a mesh period at which stiffness drops to ``1 - b``."""
        return (self.eps - 1.0) * self.period

    def stiffness(self, tau: float) -> float:
        """Mesh stiffness ``k(tau)`` (seed convention: double-tooth part first)."""
        offset = tau - math.floor(tau / self.period) * self.period
        double, single = stiffness_levels(self.a, self.b)
        return double if offset < self.switch_offset else single

    def with_value(self, name: str, value: float) -> "GearParams":
        """Copy with one parameter changed (validated)."""
        if name not in MODEL_PARAMETERS:
            raise ParameterError("parameter", name, f"one of {', '.join(MODEL_PARAMETERS)}",
                                 f"unknown parameter {name!r}; allowed: {', '.join(MODEL_PARAMETERS)}")
        return replace(self, **{name: float(value)})

    def as_dict(self) -> dict[str, float]:
        """Mapping of FMU variable name to value."""
        # the fields are plain floats: a shallow mapping is asdict's, without its recursive copy (a tenth
        # of the cost of starting a short FMU run)
        return {name: getattr(self, name) for name in _PARAMETER_NAMES}


_PARAMETER_NAMES = tuple(f.name for f in fields(GearParams))


def contact_region(x: float) -> int:
    """Contact state of ``X`` (the FMU's ``contact``): 1 drive flank (``X > 1``), -1 back flank (``X < -1``), 0 apart."""
    return 1 if x > 1.0 else (-1 if x < -1.0 else 0)


def dead_zone(x: float) -> float:
    """Backlash function ``f(X)``: ``X - 1`` above 1, ``0`` inside, ``X + 1`` below -1."""
    if x > 1.0:
        return x - 1.0
    if x < -1.0:
        return x + 1.0
    return 0.0


def stiffness_levels(a: float, b: float) -> tuple[float, float]:
    """The rectangular mesh stiffness relative to its mean level ``km``: ``1 + a`` while two tooth pairs
    are in contact (first in each mesh period), ``1 - b`` while one is."""
    return 1.0 + a, 1.0 - b


def rectangle_stiffness(phase, a: float, b: float, eps: float):
    """``k / km`` at ``phase`` in [0, 1) of the mesh period (phase 0: a new tooth pair comes into contact):
    the double-tooth level on ``[0, eps - 1)``, the single-tooth level after; elementwise on arrays."""
    double, single = stiffness_levels(a, b)
    return np.where(phase < eps - 1.0, double, single)


def mean_stiffness(a: float, b: float, eps: float) -> float:
    """The rectangle's mean over one mesh period, relative to ``km``."""
    double, single = stiffness_levels(a, b)
    return (eps - 1) * double + (2 - eps) * single

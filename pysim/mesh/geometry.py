"""Involute spur-gear geometry: radii, tooth angles, the contact path, refusals.

Both gears are cut by the same basic rack (ISO 53): module ``m``, pressure
angle ``alpha``, addendum ``ha* m``, dedendum ``hf* m`` and rack tip (root
fillet) radius ``rho* m``. Gear ``i`` has ``z_i`` teeth and profile shift
``x_i``. All lengths are in metres, angles in radians, moduli in pascals.

Closed forms used (standard gear geometry, e.g. ISO 21771):

* pitch radius ``r = m z / 2``, base radius ``rb = r cos(alpha)``;
* tip radius ``ra = r + (ha* + x) m`` (no tip shortening), root radius
  ``rf = r - (hf* - x) m``;
* half tooth angle on the base circle ``(pi/2 + 2 x tan(alpha)) / z + inv(alpha)``;
* working pressure angle ``inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2)``
  and centre distance ``a_w = (r1 + r2) cos(alpha) / cos(alpha_w)`` (no backlash);
* transverse contact ratio
  ``eps = (sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a_w sin(alpha_w)) / (pi m cos(alpha))``.

Refusals (:class:`MeshInputError`, naming the input, its value and what is
allowed): non-positive module, width or modulus, Poisson's ratio outside
(0, 0.5), undercut (the rack's straight flank reaching below the base-circle
tangent point), a pointed tooth, interference (contact outside the generated
involute of either gear), a bore reaching the root circle, and a contact
ratio outside (1, 2).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from functools import cached_property


#: Defaults: ISO 53 profile A basic rack, the seed's 34-tooth pinion, steel.
DEFAULT_MODULE = 3e-3            # m (the seed gives no module: 3 mm chosen, stated)
DEFAULT_PRESSURE_ANGLE_DEG = 20.0
DEFAULT_ADDENDUM = 1.0           # ha*
DEFAULT_DEDENDUM = 1.25          # hf*
DEFAULT_TIP_RADIUS = 0.38        # rho* (ISO 53 profile A)
DEFAULT_WIDTH = 20e-3            # m
DEFAULT_BORE_RADIUS = 15e-3      # m
STEEL_E = 206e9                  # Pa (also ISO 6336-1's reference modulus)
STEEL_NU = 0.3


class MeshInputError(ValueError):
    """A gear input (or a combination) outside what the model allows.

    Attributes
    ----------
    name : str
        The input's name as in :class:`Gear` / :class:`GearPair`
        (``"pinion.teeth"``, ``"width"``, ...; ``"contact_ratio"`` etc. for a
        refused combination).
    value : float
        The offending value.
    allowed : str
        What is allowed, in words.
    """

    def __init__(self, name: str, value: float, allowed: str, why: str = "") -> None:
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name} = {value:g}: {why + '; ' if why else ''}allowed: {allowed}")


def involute(angle: float) -> float:
    """``inv(angle) = tan(angle) - angle``."""
    return math.tan(angle) - angle


@dataclass(frozen=True)
class Gear:
    """One gear of the pair (its own inputs; the rack is the pair's).

    Attributes
    ----------
    teeth : int
        Number of teeth ``z``.
    shift : float
        Profile shift coefficient ``x``.
    bore_radius : float
        Radius of the bore (or hub), m: the inner boundary of Sainsot's gear body.
    youngs_modulus : float
        ``E``, Pa.
    poisson : float
        ``nu``.
    """

    teeth: int = 34
    shift: float = 0.0
    bore_radius: float = DEFAULT_BORE_RADIUS
    youngs_modulus: float = STEEL_E
    poisson: float = STEEL_NU

    def check(self, prefix: str) -> None:
        """Refuse inputs that are impossible on their own (prefix names the gear)."""
        if not isinstance(self.teeth, numbers.Integral) or isinstance(self.teeth, bool) or self.teeth < 5:
            raise MeshInputError(f"{prefix}.teeth", float(self.teeth), "a whole number >= 5")
        for name, value in (("shift", self.shift), ("bore_radius", self.bore_radius),
                            ("youngs_modulus", self.youngs_modulus), ("poisson", self.poisson)):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise MeshInputError(f"{prefix}.{name}", float("nan"), "a finite number")
        if not -1.0 <= self.shift <= 1.5:
            raise MeshInputError(f"{prefix}.shift", self.shift, "-1 <= x <= 1.5")
        if self.bore_radius <= 0:
            raise MeshInputError(f"{prefix}.bore_radius", self.bore_radius, "> 0")
        if self.youngs_modulus <= 0:
            raise MeshInputError(f"{prefix}.youngs_modulus", self.youngs_modulus, "E > 0")
        if not 0 < self.poisson < 0.5:
            raise MeshInputError(f"{prefix}.poisson", self.poisson, "0 < nu < 0.5")


@dataclass(frozen=True)
class GearGeometry:
    """Derived geometry of one gear cut by the pair's rack (all lengths in m)."""

    teeth: int
    pitch_radius: float
    base_radius: float
    tip_radius: float
    root_radius: float
    #: Lowest point of the generated involute (where the rack's straight flank ends).
    form_radius: float
    #: Half tooth angle on the base circle (rad), measured from the tooth centreline.
    base_half_angle: float
    #: Half tooth angle on the root circle (rad) between the two fillets' ends: half the angular
    #: pitch less the arc the rack's flat tip generates, ``pi/z - xi_tip / r``.
    root_half_angle: float

    def half_angle(self, radius: float) -> float:
        """Half tooth angle (rad) of the involute flank at ``radius >= base_radius``."""
        return self.base_half_angle - involute(math.acos(self.base_radius / radius))


@dataclass(frozen=True)
class GearPair:
    """A spur-gear pair cut by one basic rack; ``pinion`` drives.

    Attributes
    ----------
    pinion, wheel : Gear
        The driving and the driven gear.
    module : float
        ``m``, m (default 3 mm).
    pressure_angle : float
        ``alpha``, rad (default 20 degrees).
    addendum, dedendum, tip_radius : float
        Rack coefficients ``ha*``, ``hf*``, ``rho*`` (defaults 1, 1.25, 0.38: ISO 53 A).
    width : float
        Face width ``L``, m (default 20 mm).
    """

    pinion: Gear = field(default_factory=Gear)
    wheel: Gear = field(default_factory=Gear)
    module: float = DEFAULT_MODULE
    pressure_angle: float = math.radians(DEFAULT_PRESSURE_ANGLE_DEG)
    addendum: float = DEFAULT_ADDENDUM
    dedendum: float = DEFAULT_DEDENDUM
    tip_radius: float = DEFAULT_TIP_RADIUS
    width: float = DEFAULT_WIDTH

    def __post_init__(self) -> None:
        for name in ("module", "pressure_angle", "addendum", "dedendum", "tip_radius", "width"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise MeshInputError(name, float("nan"), "a finite number")
        if self.module <= 0:
            raise MeshInputError("module", self.module, "> 0")
        if not math.radians(10) <= self.pressure_angle <= math.radians(35):
            raise MeshInputError("pressure_angle", math.degrees(self.pressure_angle), "10 to 35 degrees")
        if not 0.5 <= self.addendum <= 1.5:
            raise MeshInputError("addendum", self.addendum, "0.5 <= ha* <= 1.5")
        if not self.addendum < self.dedendum <= 2.0:
            raise MeshInputError("dedendum", self.dedendum, f"ha* ({self.addendum:g}) < hf* <= 2")
        # the two tip fillets of one rack tooth must not overlap (the contact staying on the
        # straight flank is the interference check's job)
        rho_max = ((math.pi / 4 - self.dedendum * math.tan(self.pressure_angle)) * math.cos(self.pressure_angle)
                   / (1 - math.sin(self.pressure_angle)))
        if not 0 <= self.tip_radius <= rho_max:
            raise MeshInputError("tip_radius", self.tip_radius, f"0 <= rho* <= {rho_max:.4f} for this rack")
        if self.width <= 0:
            raise MeshInputError("width", self.width, "> 0")
        self.pinion.check("pinion")
        self.wheel.check("wheel")
        for name, gear in (("pinion", self.pinion), ("wheel", self.wheel)):
            self._check_gear(name, gear, self.gear_geometry(gear))
        self._check_mesh()

    # ---------------------------------------------------------------- per gear
    def gear_geometry(self, gear: Gear) -> GearGeometry:
        """The derived geometry of ``gear`` (one of this pair's gears)."""
        m, alpha, z, x = self.module, self.pressure_angle, gear.teeth, gear.shift
        r = m * z / 2
        rb = r * math.cos(alpha)
        # depth of the end of the rack's straight flank below the reference line, over m
        flank_end = self.dedendum - self.tip_radius * (1 - math.sin(alpha)) - x
        roll = r * math.sin(alpha) - flank_end * m / math.sin(alpha)
        form = math.hypot(rb, roll) if roll >= 0 else float("nan")
        # half width of the rack tip's flat part: the centre of its tip rounding, tangent to the flank
        # and to the tip line, sits rho / cos(alpha) inside the flank at depth hf* m - rho
        flat_tip = m * (math.pi / 4 - (self.dedendum - self.tip_radius) * math.tan(alpha)) - (
            self.tip_radius * m / math.cos(alpha))
        return GearGeometry(
            teeth=z, pitch_radius=r, base_radius=rb,
            tip_radius=r + (self.addendum + x) * m,
            root_radius=r - (self.dedendum - x) * m,
            form_radius=form,
            base_half_angle=(math.pi / 2 + 2 * x * math.tan(alpha)) / z + involute(alpha),
            root_half_angle=math.pi / z - flat_tip / r,
        )

    def _check_gear(self, name: str, gear: Gear, g: GearGeometry) -> None:
        alpha = self.pressure_angle
        flank_end = self.dedendum - self.tip_radius * (1 - math.sin(alpha))
        if not math.isfinite(g.form_radius):  # undercut: z < 2 (flank_end - x) / sin^2(alpha)
            x_min = flank_end - gear.teeth * math.sin(alpha) ** 2 / 2
            raise MeshInputError(f"{name}.shift", gear.shift, f"x >= {x_min:.4f} for z = {gear.teeth}",
                                 "the rack undercuts the tooth")
        if g.half_angle(g.tip_radius) <= 0:
            raise MeshInputError(f"{name}.shift", gear.shift, "a smaller shift or addendum", "the tooth is pointed")
        if gear.bore_radius >= 0.9 * g.root_radius:
            raise MeshInputError(f"{name}.bore_radius", gear.bore_radius,
                                 f"< {0.9 * g.root_radius:.6g} m (0.9 x the root radius)")

    # ---------------------------------------------------------------- the mesh
    @cached_property
    def pinion_geometry(self) -> GearGeometry:
        return self.gear_geometry(self.pinion)

    @cached_property
    def wheel_geometry(self) -> GearGeometry:
        return self.gear_geometry(self.wheel)

    @cached_property
    def working_pressure_angle(self) -> float:
        """``alpha_w`` from ``inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2)``."""
        alpha = self.pressure_angle
        target = involute(alpha) + 2 * math.tan(alpha) * (self.pinion.shift + self.wheel.shift) / (
            self.pinion.teeth + self.wheel.teeth)
        if target == involute(alpha):
            return alpha
        from scipy.optimize import brentq  # here, not at the top: the CLI's option checks import this module

        return brentq(lambda a: involute(a) - target, 1e-6, math.radians(60), xtol=1e-15, rtol=1e-15)

    @cached_property
    def centre_distance(self) -> float:
        """Working centre distance (no backlash), m."""
        p, w = self.pinion_geometry, self.wheel_geometry
        return (p.pitch_radius + w.pitch_radius) * math.cos(self.pressure_angle) / math.cos(
            self.working_pressure_angle)

    @cached_property
    def base_pitch(self) -> float:
        """``pb = pi m cos(alpha)``, m: the line-of-action travel of one mesh period."""
        return math.pi * self.module * math.cos(self.pressure_angle)

    @cached_property
    def line_of_action(self) -> float:
        """Length ``T1 T2`` of the line of action between the base-circle tangent points, m."""
        return self.centre_distance * math.sin(self.working_pressure_angle)

    @cached_property
    def contact_start(self) -> float:
        """Point A (a new pair enters contact), as the distance from ``T1``, m."""
        w = self.wheel_geometry
        return self.line_of_action - math.sqrt(w.tip_radius ** 2 - w.base_radius ** 2)

    @cached_property
    def contact_end(self) -> float:
        """Point E (a pair leaves contact), as the distance from ``T1``, m."""
        p = self.pinion_geometry
        return math.sqrt(p.tip_radius ** 2 - p.base_radius ** 2)

    @cached_property
    def contact_ratio(self) -> float:
        """Transverse contact ratio ``eps = AE / pb``."""
        return (self.contact_end - self.contact_start) / self.base_pitch

    def _check_mesh(self) -> None:
        p, w = self.pinion_geometry, self.wheel_geometry
        if self.centre_distance <= p.tip_radius + w.root_radius or self.centre_distance <= w.tip_radius + p.root_radius:
            raise MeshInputError("addendum", self.addendum, "tip clearance > 0 (a smaller ha* or shift sum)",
                                 "a tip reaches the mating root circle")
        start, end = self.contact_start, self.contact_end
        # interference: contact must stay on each gear's generated involute (above its form circle)
        if start <= 0 or math.hypot(p.base_radius, start) < p.form_radius:
            raise MeshInputError("pinion.teeth", p.teeth, "a larger z1, a positive x1 or a smaller ha*",
                                 "the wheel's tip meets the pinion below its involute (interference)")
        if end >= self.line_of_action or math.hypot(w.base_radius, self.line_of_action - end) < w.form_radius:
            raise MeshInputError("wheel.teeth", w.teeth, "a larger z2, a positive x2 or a smaller ha*",
                                 "the pinion's tip meets the wheel below its involute (interference)")
        eps = self.contact_ratio
        if not 1 < eps < 2:
            raise MeshInputError("contact_ratio", eps, "1 < eps < 2 (one double- and one single-tooth zone)",
                                 "from the teeth numbers, addendum and shifts")

    # ---------------------------------------------------------------- positions
    def rolls(self, position: float) -> tuple[float, float]:
        """Roll parameters ``u = tan(pressure angle at the contact)`` of pinion and wheel.

        ``position`` is the contact point on the line of action as the distance
        from ``T1``, m; ``u1 = position / rb1`` and ``u2 = (T1T2 - position) / rb2``.
        """
        return (position / self.pinion_geometry.base_radius,
                (self.line_of_action - position) / self.wheel_geometry.base_radius)

    def hertz_modulus(self) -> float:
        """``E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2)``, Pa."""
        a, b = self.pinion, self.wheel
        return 1.0 / ((1 - a.poisson ** 2) / a.youngs_modulus + (1 - b.poisson ** 2) / b.youngs_modulus)
